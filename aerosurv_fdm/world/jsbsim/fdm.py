"""One searcher aircraft in JSBSim: loaded, engines running, fuel frozen, trimmed at cruise, guarded.

Why: every JSBSim pitfall the project met lives here once (see aircraft/README.md): dt set
before the model is loaded (FCS filters cache it), geodetic latitude, turbine engines started
after `run_ic`, `fuel_freeze` (feed tanks otherwise run dry within 1-1.6 h), a failed trim
raised as a `FlightError`, and guards because JSBSim happily flies an aircraft through the
ground. Wind is set after the trim (`do_trim` resets it and fails to trim in it). The gear is
retracted (the OV10 cannot trim at 300 km/h with it down). Hot-path properties are cached
`FGPropertyNode`s (a dict lookup per read otherwise).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import yaml

from aerosurv_fdm.errors import require
from aerosurv_fdm.resources import data_dir
from aerosurv_fdm.world.jsbsim.errors import FlightError

jsbsim = require("jsbsim", "the JSBSim backend")

AIRCRAFT_DIR = data_dir("aircraft")
FT = 0.3048
KT = 1852.0 / 3600.0
SPOOL_UP_S = 2.0
TURB_TUSTIN = 4  # atmosphere/turb-type: MIL-F-8785C, Tustin (bilinear) discretisation
# weather.turbulence -> (MIL-F-8785C probability-of-exceedance index, wind at 20 ft AGL in fps): the spec's
# light / moderate / severe (exceedance 1e-2 / 1e-3 / 1e-5, indexes 3 / 4 / 6; 15 / 30 / 45 kt at 20 ft). At the
# cruise altitudes (3000-4000 m, above 2000 ft) JSBSim takes the gust intensity from the index alone: sigma
# (MIL-F-8785C Fig. 7) 5.1 / 8.5 / 22.5 fps at 4000 m; the 20-ft wind only matters below 2000 ft (set anyway).
MILSPEC = {"light": (3, 15.0 * KT / FT), "moderate": (4, 30.0 * KT / FT), "severe": (6, 45.0 * KT / FT)}

jsbsim.FGJSBBase().debug_lvl = 0  # no start-up banner on stdout (it would corrupt --json output)


@dataclass(frozen=True)
class AircraftSpec:
    """A searcher configuration from aircraft/<name>.yaml: which shipped model and its limits."""

    name: str
    model: str
    throttle_start: float
    stall_guard_tas_ms: float

    @classmethod
    def load(cls, name: str) -> AircraftSpec:
        """Read aircraft/<name>.yaml; unknown or missing keys are errors, not silently defaulted."""
        path = AIRCRAFT_DIR / f"{name}.yaml"
        if not path.is_file():
            known = sorted(p.stem for p in AIRCRAFT_DIR.glob("*.yaml"))
            raise ValueError(f"no aircraft configuration {path.name} in aircraft/; known: {known}")
        data = yaml.safe_load(path.read_text())
        keys = {f.name for f in fields(cls)} - {"name"}
        if set(data) != keys:
            raise ValueError(f"{path.name}: expected keys {sorted(keys)}, got {sorted(data)}")
        return cls(name=name, **data)


class Props:
    """Cached property nodes of one FDM: reads and writes cost ~0.03 us instead of ~0.2 us."""

    def __init__(self, fdm: jsbsim.FGFDMExec, n_engines: int) -> None:
        pm = fdm.get_property_manager()

        def node(name: str) -> jsbsim.FGPropertyNode:
            found = pm.get_node(name, False)
            if found is None:
                raise KeyError(f"JSBSim property {name} does not exist")
            return found

        self.lat = node("position/lat-geod-deg")
        self.lon = node("position/long-gc-deg")
        self.h_sl_ft = node("position/h-sl-ft")
        self.h_agl_ft = node("position/h-agl-ft")
        self.vt_fps = node("velocities/vtrue-fps")
        self.vg_fps = node("velocities/vg-fps")
        self.hdot_fps = node("velocities/h-dot-fps")
        self.track = node("flight-path/psi-gt-rad")
        self.phi = node("attitude/phi-rad")
        self.theta = node("attitude/theta-rad")
        self.psi = node("attitude/psi-rad")
        self.p = node("velocities/p-rad_sec")
        self.q = node("velocities/q-rad_sec")
        self.beta = node("aero/beta-rad")
        self.t = node("simulation/sim-time-sec")
        self.aileron = node("fcs/aileron-cmd-norm")
        self.elevator = node("fcs/elevator-cmd-norm")
        self.rudder = node("fcs/rudder-cmd-norm")
        self.throttles = [node(f"fcs/throttle-cmd-norm[{i}]") for i in range(n_engines)]
        self.running = [node(f"propulsion/engine[{i}]/set-running") for i in range(n_engines)]


@dataclass(frozen=True)
class Trim:
    """The trimmed controls and attitude the autopilot starts from."""

    theta: float
    throttle: float
    aileron: float
    rudder: float


class SearcherFdm:
    """One trimmed JSBSim searcher at cruise; `run` advances it, `check` raises if it is lost."""

    def __init__(
        self,
        spec: AircraftSpec,
        label: str,
        *,
        rate_hz: float,
        lat_deg: float,
        lon_deg: float,
        alt_m: float,
        course_deg: float,
        tas_ms: float,
    ) -> None:
        self.spec, self.label = spec, label
        self.gusty = False  # set_turbulence: the stall guard then reads the speed through the steady air
        fdm = jsbsim.FGFDMExec(None)  # None: the jsbsim package's own data dir
        fdm.set_debug_level(0)
        fdm.set_dt(1.0 / rate_hz)  # before load_model, or the FCS components keep the 1/120 default
        if not fdm.load_model(spec.model):
            raise FlightError("model failed to load", label, 0.0, {})
        fdm.disable_output()
        fdm["ic/h-sl-ft"] = alt_m / FT
        fdm["ic/vt-kts"] = tas_ms / KT
        fdm["ic/gamma-deg"] = 0.0
        fdm["ic/psi-true-deg"] = course_deg
        fdm["ic/lat-geod-deg"] = lat_deg
        fdm["ic/long-gc-deg"] = lon_deg
        fdm.run_ic()
        n_engines = fdm.get_propulsion().get_num_engines()
        self.exec, self.props = fdm, Props(fdm, n_engines)
        fdm["gear/gear-cmd-norm"] = 0.0  # the shipped ICs have the gear down: udot is then not trimmable
        fdm["propulsion/set-running"] = -1
        fdm["propulsion/fuel_freeze"] = 1
        for node in self.props.throttles:
            node.set_double_value(spec.throttle_start)
        self.run(round(SPOOL_UP_S * rate_hz))
        try:
            fdm.do_trim(1)
        except jsbsim.TrimFailureError as exc:
            t_s = self.props.t.get_double_value()
            raise FlightError(f"trim failed ({exc})", label, t_s, self.state()) from exc
        p = self.props
        self.trim = Trim(
            theta=p.theta.get_double_value(),
            throttle=p.throttles[0].get_double_value(),
            aileron=p.aileron.get_double_value(),
            rudder=p.rudder.get_double_value(),
        )
        self.check()

    def set_wind(self, north_ms: float, east_ms: float) -> None:
        """Set the steady wind (the velocity the air moves with). Ramp it: a step can stall the aircraft."""
        self.exec["atmosphere/wind-north-fps"] = north_ms / FT
        self.exec["atmosphere/wind-east-fps"] = east_ms / FT

    def set_turbulence(self, severity: int, w20_fps: float, seed: int) -> None:
        """Fly in JSBSim's MIL-F-8785C turbulence (Dryden spectra, Tustin-discretised filters), seeded.

        Why its own generator: `atmosphere/randomseed` gives this aircraft's winds a generator of their own,
        so its gusts depend on nothing but `seed` (not on other models' draws). Set once, after the trim (the
        trim would fly in it); writing the seed again restarts the sequence. `severity` is the
        probability-of-exceedance index (sets the gust intensity above 2000 ft), `w20_fps` the wind at 20 ft
        (sets it below 1000 ft).
        """
        self.exec["atmosphere/randomseed"] = seed
        self.exec["atmosphere/turbulence/milspec/severity"] = severity
        self.exec["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = w20_fps
        self.exec["atmosphere/turb-type"] = TURB_TUSTIN
        self.gusty = True

    def run(self, steps: int) -> None:
        """Advance `steps` JSBSim steps with the controls as they are."""
        run = self.exec.run
        for _ in range(steps):
            run()

    def state(self) -> dict[str, float]:
        """The flight state in SI units and degrees (for error messages, logs and MAVLink)."""
        p = self.props
        return {
            "t_s": p.t.get_double_value(),
            "lat_deg": p.lat.get_double_value(),
            "lon_deg": p.lon.get_double_value(),
            "alt_m": p.h_sl_ft.get_double_value() * FT,
            "agl_m": p.h_agl_ft.get_double_value() * FT,
            "tas_ms": p.vt_fps.get_double_value() * FT,
            "groundspeed_ms": p.vg_fps.get_double_value() * FT,
            "climb_ms": p.hdot_fps.get_double_value() * FT,
            "track_true_deg": math.degrees(p.track.get_double_value()) % 360.0,
            "roll_deg": math.degrees(p.phi.get_double_value()),
            "pitch_deg": math.degrees(p.theta.get_double_value()),
            "yaw_deg": math.degrees(p.psi.get_double_value()) % 360.0,
            "engines_running": float(sum(n.get_double_value() > 0.0 for n in p.running)),
        }

    def _steady_air_fps(self) -> float:
        """The speed through the steady air mass (ground velocity minus the steady wind), fps.

        Why: in turbulence the true airspeed dips for seconds in every headwind-to-tailwind gust while the
        wing flies on; the stall guard asks whether the aircraft itself has slowed below flying speed.
        """
        x = self.exec
        return math.sqrt((x["velocities/v-north-fps"] - x["atmosphere/wind-north-fps"]) ** 2
                         + (x["velocities/v-east-fps"] - x["atmosphere/wind-east-fps"]) ** 2
                         + (x["velocities/v-down-fps"] - x["atmosphere/wind-down-fps"]) ** 2)

    def check(self) -> None:
        """Raise a FlightError if the aircraft is crashed, stalled, engine-out or NaN."""
        p = self.props
        agl_ft, vt_fps = p.h_agl_ft.get_double_value(), p.vt_fps.get_double_value()
        if self.gusty:
            vt_fps = self._steady_air_fps()
        what = None
        if math.isnan(agl_ft) or math.isnan(vt_fps) or math.isnan(p.track.get_double_value()):
            what = "NaN in the flight state"
        elif agl_ft <= 0.0 or p.h_sl_ft.get_double_value() <= 0.0:
            what = "crash (below the ground)"
        elif vt_fps * FT < self.spec.stall_guard_tas_ms:
            what = f"stall (TAS below {self.spec.stall_guard_tas_ms:g} m/s)"
        elif any(n.get_double_value() <= 0.0 for n in p.running):
            what = "engine stopped"
        if what is not None:
            raise FlightError(what, self.label, p.t.get_double_value(), self.state())
