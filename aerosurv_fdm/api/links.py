"""The MAVLink pilot process and signing keys."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from aerosurv_fdm.api.missions import default_seed, make_policy
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.results import PilotRun

if TYPE_CHECKING:
    from aerosurv_fdm.policies import Policy


# --- MAVLink pilot and signing keys ----------------------------------------------------------------------------


def run_pilot(mission: Mission, policy: Policy | str | Path, link: str, *, seed: int | None = None,
              signing_key: str | Path | None = None, greedy: bool = False, idle_timeout_s: float = 30.0,
              on_ready: Any = None, link_loss: float | str = 0.0) -> PilotRun:
    """Fly a MAVLink fleet (`aerosurv fly --guidance mavlink --pilot-link`) from its telemetry alone, with
    `policy`, until the fleet announces the end of its run. `on_ready()` is called once the link is open.

    `seed` (default `default_seed`) must be the fleet's: the policy's per-decision numbers come from it.
    `link_loss` in [0, 1): the pilot's own link drops each datagram, each way, with this probability (to test
    a pilot over a lossy radio when the fleet's link is clean; `aerosurv fly --link-loss` is the fleet's).
    """
    from aerosurv_fdm.api.flight import check_link_loss
    from aerosurv_fdm.geodesy import LocalFrame
    from aerosurv_fdm.mavlink import link as links
    from aerosurv_fdm.mavlink.session import lossy, make_pilot

    key = load_signing_key(signing_key) if signing_key else None
    if isinstance(policy, (str, Path)):
        policy = make_policy(policy, mission, greedy=greedy)
    loss = check_link_loss(link_loss)
    seed = default_seed(mission, seed)
    transport = links.open_link(link)
    frame = LocalFrame(mission.jsbsim.ref_lat_deg, mission.jsbsim.ref_lon_deg)
    pilot = make_pilot(mission, policy, lossy(transport, loss, seed, end=1), seed, key, frame)
    if on_ready is not None:
        on_ready()
    try:
        pilot.run(idle_timeout_s=idle_timeout_s, what=f"the fleet at {link}")
    finally:
        transport.close()
    return PilotRun(decisions=pilot.stats["decisions"], outcomes=tuple(pilot.outcomes), counters=dict(pilot.stats))


def make_signing_key(path: str | Path, *, force: bool = False, parents: bool = False) -> str:
    """Write a new MAVLink2 signing key file (mode 0600) for `--signing-key`; returns its MAVProxy passphrase.

    `parents` creates a missing folder; without it a missing folder is an AerosurvError, as an existing file
    is without `force`.
    """
    from aerosurv_fdm.mavlink.signing import generate

    path = Path(path)
    if path.is_dir():
        raise AerosurvError(f"{path} is a folder; give the key file's name")
    if not path.parent.is_dir():
        if not parents:
            raise AerosurvError(f"{path.parent}: no such folder; pass --parents to create it")
        path.parent.mkdir(parents=True)
    return generate(path, force=force)


def load_signing_key(path: str | Path) -> bytes:
    """The key in a passphrase file from `make_signing_key` (AerosurvError if unusable or readable by others)."""
    from aerosurv_fdm.mavlink.signing import load_key

    return load_key(Path(path))
