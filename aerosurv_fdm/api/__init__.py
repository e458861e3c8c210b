"""The library's front door: load a mission, make a world and a policy, train, evaluate, fly, or run the whole job.

Why: everything the CLI does is reachable from Python with typed results (dataclasses with attributes and
`to_dict()`), so a notebook or another program never parses command output, and the commands stay a thin
face over these functions. Heavy parts (numba kernels, matplotlib, JSBSim, torch) load only when a function
that needs them is called.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from aerosurv_fdm.api.bench import bench_suites, bench_table, leaderboard, plan_bench, run_bench
from aerosurv_fdm.api.evaluation import draw_evaluation, evaluate_policy, fly, make_evader, write_per_episode
from aerosurv_fdm.api.flight import (
    check_path,
    draw_replay,
    flight_files,
    flight_record,
    fly_logged,
    fly_mavlink_logged,
    fly_options,
    read_tlog,
    replay_episodes,
    replay_record,
    stream_tlog,
    write_acmi,
    write_html,
    write_kml,
    write_plan,
)
from aerosurv_fdm.api.links import load_signing_key, make_signing_key, run_pilot
from aerosurv_fdm.api.missions import (
    DEFAULT_MISSION,
    default_seed,
    load_mission,
    make_policy,
    make_world,
    mission_path,
    mission_presets,
    mission_yaml,
    pretrained_card,
    pretrained_teams,
)
from aerosurv_fdm.api.training import (
    default_run_dir,
    learner_names,
    learners,
    make_evader_trainer,
    make_pool_trainer,
    make_trainer,
    opponent_choices,
    plan_sweep,
    run_pipeline,
    run_sweep,
    tie_breaks,
    train,
    training_devices,
    with_seed,
    write_sweep_report,
)
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.parallel import ClusterError, Workers
from aerosurv_fdm.results import outcome_name
from aerosurv_fdm.world.backends import BACKENDS  # the names only: no world is imported before one is made

if TYPE_CHECKING:  # named in the commands' annotations
    from aerosurv_fdm.flightfiles.files import FlightFiles  # noqa: F401
    from aerosurv_fdm.flylog import FlownEpisode  # noqa: F401

__all__ = [
    "BACKENDS", "ClusterError", "DEFAULT_MISSION", "Mission", "Workers", "check_path", "default_run_dir",
    "default_seed", "draw_evaluation", "draw_replay", "evaluate_policy", "flight_files", "flight_record", "fly",
    "fly_logged", "fly_mavlink_logged", "fly_options", "learner_names", "learners", "load_mission",
    "load_signing_key", "make_policy", "make_signing_key", "make_trainer", "make_world", "mission_path",
    "mission_presets", "mission_yaml", "outcome_name", "plan_sweep", "read_tlog", "replay_episodes",
    "replay_record", "run_pilot", "run_pipeline", "run_sweep", "stream_tlog", "train", "training_devices",
    "with_seed", "write_acmi", "write_html", "write_kml", "write_per_episode", "write_plan", "write_sweep_report",
    "bench_suites", "bench_table", "leaderboard", "plan_bench", "pretrained_card", "pretrained_teams", "run_bench",
    "make_evader", "make_evader_trainer", "make_pool_trainer", "opponent_choices", "tie_breaks",
]
