"""The one error a JSBSim flight raises when a searcher cannot go on flying."""

from __future__ import annotations

from aerosurv_fdm.errors import AerosurvError


class FlightError(AerosurvError):
    """A searcher crashed, stalled, lost an engine, went NaN or failed to trim.

    Why: JSBSim itself never stops a flight; without this a lost aircraft falls through the
    ground silently and every later number is garbage. The message names the searcher, the
    simulated time and the aircraft state so the failing episode can be reproduced.
    """

    def __init__(self, what: str, searcher: str, t_s: float, state: dict[str, float]) -> None:
        self.what, self.searcher, self.t_s, self.state = what, searcher, t_s, state
        detail = ", ".join(f"{k}={v:.6g}" for k, v in state.items())
        super().__init__(f"{searcher}: {what} at t={t_s:.2f} s ({detail})")
