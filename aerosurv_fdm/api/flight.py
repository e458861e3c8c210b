"""Flight files: one record of a flown flight, written for Tacview, Google Earth, a browser and QGroundControl."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from aerosurv_fdm.api.missions import default_seed, make_policy
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.parallel import Workers

if TYPE_CHECKING:
    from aerosurv_fdm.flightfiles.files import FlightFiles
    from aerosurv_fdm.flightfiles.record import FlightRecord
    from aerosurv_fdm.flylog import FlownEpisode
    from aerosurv_fdm.mavlink.config import MavlinkConfig
    from aerosurv_fdm.mavlink.session import FlyOptions
    from aerosurv_fdm.mavlink.tlog_episodes import Episode
    from aerosurv_fdm.policies import Policy


# flight files ----------------------------------------------------------------------------------------------
# One record of a flown flight (flightfiles.record), filled from any source, written in any viewer's format:
# Tacview ACMI, KML, a browser replay; and a mission as a QGroundControl plan (docs/flight-files.md).


def flight_record(mission: Mission, policy: Policy | str | Path, *, episodes: int = 1, seed: int | None = None,
                  backend: str = "kinematic", workers: int = 1) -> FlightRecord:
    """Fly the first `episodes` seeded episodes on `backend` ('kinematic' or 'jsbsim') and keep them as a record."""

    name = _name(policy)
    files = flight_files(mission, f"{mission.name}, policy {name}")
    fly_logged(mission, policy, backend=backend, episodes=episodes, seed=seed, workers=Workers(workers), files=files,
               name=name)
    return files.record


def flight_files(mission: Mission, title: str, acmi: str | Path | None = None, kml: str | Path | None = None,
                 html: str | Path | None = None) -> FlightFiles:
    """The flight files a flight of `mission` writes as it goes (any path None: that file is not written)."""
    from aerosurv_fdm.flightfiles.build import empty_record
    from aerosurv_fdm.flightfiles.files import FlightFiles

    return FlightFiles(empty_record(mission, title), acmi, kml, html)


def read_tlog(path: str | Path, mission: Mission | None = None) -> FlightRecord:
    """A tlog's flight as a record (the area from `mission`, else from the flight; see flightfiles.from_tlog)."""
    episodes, _, cfg = replay_episodes(path, mission)
    return replay_record(episodes, cfg, mission.name if mission else Path(path).name, mission)


def write_acmi(record: FlightRecord, path: str | Path) -> Path:
    """The record as Tacview ACMI 2.2 text, every episode one after another."""
    from aerosurv_fdm.flightfiles.acmi import write_acmi as write

    return write(path, record)


def write_kml(record: FlightRecord, path: str | Path) -> Path:
    """The record as KML: a folder per episode, a gx:Track per aircraft."""
    from aerosurv_fdm.flightfiles.kml import write_kml as write

    return write(path, record)


def write_html(record: FlightRecord, path: str | Path) -> Path:
    """The record as one self-contained HTML replay."""
    from aerosurv_fdm.flightfiles.html_replay import write_html as write

    return write(path, record)


def check_path(path: str | Path) -> Path:
    """An output file's path, refused in one line (AerosurvError) if it is a folder or its folder is missing."""
    from aerosurv_fdm.flightfiles.files import check_path as check

    return check(path)


def write_plan(mission: Mission, path: str | Path) -> Path:
    """The mission as a QGroundControl .plan: fence, rally points, every searcher's mission items."""
    from aerosurv_fdm.flightfiles.qgc_plan import write_plan as write

    return write(path, mission)


def fly_logged(mission: Mission, policy: Policy | str | Path, *, backend: str = "jsbsim", episodes: int = 1,
               seed: int | None = None, workers: Any = None, out: str | Path | None = None,
               files: FlightFiles | None = None, on_episode: Callable[[FlownEpisode], None] | None = None,
               name: str | None = None, ufv_policy: Any = None) -> tuple[list[FlownEpisode], Any]:
    """`aerosurv fly` without MAVLink: the episodes flown directly on `backend`, a CSV per searcher and a picture
    per episode in `out`, the flight `files`; (the episodes, the Ray runner or None). `name` names the policy in
    the pictures' titles (default: the spec given); `ufv_policy` a trained evader's run folder or checkpoint
    (`api.make_evader`) that flies the UFV instead of the force law."""
    from aerosurv_fdm.api.evaluation import make_evader
    from aerosurv_fdm.flylog import fly_direct

    return fly_direct(mission, _policy(mission, policy), name or _name(policy), backend, episodes,
                      default_seed(mission, seed), workers or Workers(1),
                      Path(out) if out is not None else None, files, on_episode, make_evader(ufv_policy))


def fly_options(guidance: str | None = None, gcs: Iterable[str] = (), speed: float | None = None,
                tlog: str | Path | None = None, signing_key: str | Path | None = None,
                pilot_link: str | None = None, link_loss: float | str = 0.0) -> FlyOptions:
    """How a MAVLink flight is wired (speed None: real time with a ground station, else as fast as possible).

    `link_loss` in [0, 1): the pilot's link drops each datagram, each way, with this probability (seeded by the
    flight's seed); it needs guidance 'mavlink', which it implies when `guidance` is None."""
    from dataclasses import replace

    from aerosurv_fdm.flylog import fly_options as options

    link_loss = check_link_loss(link_loss)
    if link_loss and guidance not in (None, "mavlink"):
        raise AerosurvError("--link-loss needs --guidance mavlink: the lossy link is the pilot's")
    if link_loss:
        guidance = "mavlink"
    opts = options(guidance, list(gcs), speed, Path(tlog) if tlog else None,
                   Path(signing_key) if signing_key else None, pilot_link)
    return replace(opts, link_loss=link_loss)


def check_link_loss(loss: float | str) -> float:
    """A datagram loss probability in [0, 1) (a number or its text), or an AerosurvError saying so."""
    try:
        value = float(loss)
    except (TypeError, ValueError):
        raise AerosurvError(f"--link-loss {loss!r}: expected a probability in [0, 1)") from None
    if not 0.0 <= value < 1.0:  # also refuses NaN
        raise AerosurvError(f"--link-loss {loss}: must be a probability in [0, 1)")
    return value


def fly_mavlink_logged(mission: Mission, policy: Policy | str | Path, opts: FlyOptions, *, backend: str = "jsbsim",
                       episodes: int = 1, seed: int | None = None, out: str | Path | None = None,
                       files: FlightFiles | None = None, on_episode: Callable[[int, int, int], None] | None = None,
                       notify: Callable[[str], None] | None = None, name: str | None = None) -> dict[str, Any]:
    """`aerosurv fly` over MAVLink (the fleet, its links, the pilot, the tlog) with the same logs and files."""
    from aerosurv_fdm.flylog import fly_mavlink

    return fly_mavlink(mission, _policy(mission, policy), name or _name(policy), opts, backend, episodes,
                       default_seed(mission, seed), Path(out) if out is not None else None, files,
                       on_episode, notify)


def replay_episodes(path: str | Path, mission: Mission | None = None) -> tuple[list[Episode], int, MavlinkConfig]:
    """A tlog cut into episodes: (episodes, frames read, the MAVLink identities used to name the vehicles)."""
    from aerosurv_fdm.mavlink.config import MavlinkConfig
    from aerosurv_fdm.mavlink.tlog_episodes import read_episodes

    cfg = mission.mavlink if mission else MavlinkConfig()
    episodes, frames = read_episodes(Path(path), cfg)
    return episodes, frames, cfg


def replay_record(episodes: list[Episode], cfg: MavlinkConfig, title: str, mission: Mission | None = None
                  ) -> FlightRecord:
    """Episodes read from a tlog as a flight record."""
    from aerosurv_fdm.flightfiles.from_tlog import record_from_tlog

    return record_from_tlog(episodes, cfg, title, mission)


def draw_replay(episodes: list[Episode], cfg: MavlinkConfig, heading: str, out: str | Path) -> None:
    """One panel per tlog episode as a PNG."""
    from aerosurv_fdm.plots import draw_replay as draw

    draw(episodes, cfg, heading, Path(out))


def stream_tlog(path: str | Path, url: str, speed: float = 1.0) -> int:
    """Send a tlog's vehicle frames to `url` at `speed` times the recorded pace; the number of frames sent."""
    from aerosurv_fdm.mavlink.playback import stream

    return stream(Path(path), url, speed)


def _name(policy: Policy | str | Path) -> str:
    return str(policy) if isinstance(policy, (str, Path)) else type(policy).__name__


def _policy(mission: Mission, policy: Policy | str | Path) -> Policy:
    return make_policy(policy, mission) if isinstance(policy, (str, Path)) else policy
