"""--workers N: the per-episode results of the serial run for any worker count, retries after a killed
worker, Ray imported only when asked for, and one-line errors for a missing Ray or a bad address.

One local Ray instance (2 CPUs) is shared by the module: started by the runner itself, as the CLI does.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from support.ports import free_tcp_port
from support.raycluster import descendants

from aerosurv_fdm import evaluate, mission, parallel
from aerosurv_fdm.cli import main
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.recorders import DecisionLog
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.jsbsim.errors import FlightError
from aerosurv_fdm.world.kinematic import KinematicWorld

SERIAL, TWO = parallel.Workers(1), parallel.Workers(2)
SHORT_JSBSIM = ("failures.t_max=2",)  # two decision steps per JSBSim episode keep these tests quick


@pytest.fixture(scope="module")
def ray_session():
    """The module's local Ray instance; Runners opened meanwhile use it and leave it running."""
    with parallel.Runner(TWO) as runner:
        yield runner


def task_of(name: str, backend: str, policy: str, n: int, overrides: tuple[str, ...] = (), seed: int = 5,
            **kw) -> evaluate.EvalTask:
    m = mission.load(name, overrides)
    return evaluate.EvalTask(m, backend, make_policy(policy, m), draw_episodes(rng(seed, "episodes"), n), seed, **kw)


def assert_same(a: evaluate.Evaluation, b: evaluate.Evaluation) -> None:
    np.testing.assert_array_equal(a.outcomes, b.outcomes)
    np.testing.assert_array_equal(a.steps, b.steps)
    assert len(a.trajectories) == len(b.trajectories)
    for ta, tb in zip(a.trajectories, b.trajectories):
        np.testing.assert_array_equal(ta.searcher_xy, tb.searcher_xy)
        np.testing.assert_array_equal(ta.ufv_xy, tb.ufv_xy)
    assert a.errors == b.errors


class Ticks:
    def __init__(self) -> None:
        self.seen: list[int] = []

    def update(self, done: int, note: str = "") -> None:
        self.seen.append(done)


def test_chunk_size_keeps_the_overhead_in_budget_and_every_worker_busy():
    assert parallel.chunk_size(10_000, 1, 1.0) == 10_000  # in-process: one piece
    assert parallel.chunk_size(10_000, 64, 1.1, overhead_s=0.002) == 1  # JSBSim: 2 ms is 0.2 % of an episode
    k = parallel.chunk_size(10**8, 2, 3.5e-6, overhead_s=0.002)
    assert 0.002 / (k * 3.5e-6) <= parallel.OVERHEAD_BUDGET < 0.002 / ((k - 1) * 3.5e-6)
    assert parallel.chunk_size(1000, 2, 3.5e-6, overhead_s=0.002) == 500  # too few episodes: one chunk each
    assert parallel.spans(10, 4) == [(0, 4), (4, 8), (8, 10)]


def test_one_worker_never_imports_ray(tmp_path):
    """evaluate, fly and sweep with the default --workers 1 run in-process without Ray."""
    script = (
        "import sys\n"
        "from aerosurv_fdm.cli import main\n"
        f"out = {str(tmp_path)!r}\n"
        "assert main(['evaluate', 'smoke', '--policy', 'random', '--episodes', '50', '--quiet']) == 0\n"
        "assert main(['fly', 'smoke', '--policy', 'pursuit', '--set', 'failures.t_max=1', '--quiet',"
        " '--out', out + '/fly']) == 0\n"
        "assert main(['sweep', 'smoke', '--seeds', '1', '--episodes', '100', '--eval-episodes', '50', '--quiet',"
        " '--out', out + '/sweep']) == 0\n"
        "assert 'ray' not in sys.modules, sorted(m for m in sys.modules if m.startswith('ray'))\n"
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]


def test_two_workers_give_the_serial_episodes_kinematic(ray_session):
    """A stochastic policy (it draws from the per-decision numbers) over 8 chunks: same episodes, in order."""
    task = task_of("smoke", "kinematic", "random", 4000, record=5)
    serial, _ = evaluate.run(task, SERIAL)
    ticks = Ticks()
    parallel_result, runner = evaluate.run(task, TWO, chunk=500, progress=ticks)
    assert_same(serial, parallel_result)
    assert runner.placement.tasks == 8
    assert ticks.seen == sorted(ticks.seen) and ticks.seen[-1] == 4000  # every finished episode counted once


def test_two_workers_give_the_serial_episodes_jsbsim(ray_session):
    """Random searchers in JSBSim: outcomes, tracks and every decision's record equal the serial run's."""
    task = task_of("smoke", "jsbsim", "random", 4, SHORT_JSBSIM, record=4, recorder=DecisionLog)
    serial, _ = evaluate.run(task, SERIAL)
    spread, runner = evaluate.run(task, TWO)
    assert_same(serial, spread)
    assert runner.placement.tasks == 4  # one JSBSim episode per task (Ray's overhead is far below 5 % of it)
    for a, b in zip(serial.records, spread.records):
        assert a["sim_s"] == b["sim_s"] > 0
        assert len(a["decisions"]) == len(b["decisions"]) > 0
        for da, db in zip(a["decisions"], b["decisions"]):
            for key in ("xy0", "h0", "a", "xy1"):
                np.testing.assert_array_equal(da[key], db[key])


@pytest.mark.parametrize("learner", ["psev", "mappo"])
def test_a_trained_policy_runs_on_workers_as_in_process(ray_session, capsys, tmp_path, learner):
    """The weights reach the workers through Ray's object store (read-only shared memory)."""
    assert main(["train", "smoke", "--learner", learner, "--episodes", "200", "--out", str(tmp_path), "--quiet"]) == 0
    capsys.readouterr()
    m = mission.load(tmp_path / "mission.yaml")
    task = evaluate.EvalTask(m, "kinematic", make_policy(str(tmp_path), m), draw_episodes(rng(9, "episodes"), 1500),
                             9)
    serial, _ = evaluate.run(task, SERIAL)
    spread, _ = evaluate.run(task, TWO, chunk=500)
    assert_same(serial, spread)


def test_evaluate_command_with_two_workers_reports_the_serial_rates(ray_session, capsys, tmp_path):
    base = ["evaluate", "smoke", "--policy", "random", "--episodes", "3000", "--seed", "4", "--json", "--quiet"]
    assert main([*base, "--per-episode", str(tmp_path / "one.csv")]) == 0
    one = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert main([*base, "--per-episode", str(tmp_path / "two.csv"), "--workers", "2", "--chunk", "1000"]) == 0
    two = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    rates = ("success_rate", "reached_rate", "escaped_rate", "timeout_rate", "mean_steps")
    assert [one[k] for k in rates] == [two[k] for k in rates]
    assert "ray" not in one and two["ray"]["tasks"] == 3 and two["ray"]["workers"] == 2
    assert (tmp_path / "one.csv").read_text() == (tmp_path / "two.csv").read_text()


def test_fly_with_two_workers_writes_the_serial_files(ray_session, capsys, tmp_path):
    base = ["fly", "smoke", "--policy", "random", "--episodes", "3", "--seed", "2", "--json", "--quiet",
            "--set", "failures.t_max=1"]
    assert main([*base, "--out", str(tmp_path / "one")]) == 0
    one = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert main([*base, "--out", str(tmp_path / "two"), "--workers", "2"]) == 0
    two = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    pairs = [[(e["outcome"], e["steps"]) for e in r["episodes"]] for r in (one, two)]
    assert pairs[0] == pairs[1]
    csvs = sorted(p.name for p in (tmp_path / "one").glob("*.csv"))
    assert len(csvs) == 9 and csvs == sorted(p.name for p in (tmp_path / "two").glob("*.csv"))
    for name in csvs:
        assert (tmp_path / "one" / name).read_bytes() == (tmp_path / "two" / name).read_bytes()


def test_plain_fly_reports_each_episode_as_it_lands(capsys, tmp_path):
    assert main(["fly", "smoke", "--policy", "pursuit", "--episodes", "2", "--set", "failures.t_max=1",
                 "--out", str(tmp_path)]) == 0
    lines = [line for line in capsys.readouterr().err.splitlines() if line.startswith("episode ")]
    assert [line.split(":")[0] for line in lines] == ["episode 1/2", "episode 2/2"]


def test_compare_backends_with_two_workers_records_the_serial_flights(ray_session, tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(Path(__file__).resolve().parents[1] / "tools"))
    import compare_backends

    base = ["smoke", "--policy", "random", "--episodes", "4", "--seed", "6", "--set", "failures.t_max=2"]
    records = []
    for workers in ("1", "2"):
        assert compare_backends.main([*base, "--out", str(tmp_path / workers), "--workers", workers]) == 0
        records.append(json.loads(next((tmp_path / workers).glob("*.json")).read_text()))
    one, two = records
    assert one["outcomes"] == two["outcomes"] and one["deviation_km"] == two["deviation_km"]
    assert sum(len(v) for v in one["deviation_km"]["instant"].values()) > 0
    assert two["speed"]["ray"]["tasks"] == 4 and "ray" not in one["speed"]


def _busy_workers() -> list[int]:
    """Ray workers of this test process's Ray instance that are running a task right now."""
    mine = descendants({os.getpid()})
    busy = []
    for pid in mine - {os.getpid()}:
        try:
            title = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")[0].decode()
        except OSError:
            continue
        if title.startswith("ray::run_task"):
            busy.append(pid)
    return busy


def test_a_worker_killed_mid_run_costs_only_its_chunk(ray_session):
    """kill -9 on a busy worker: Ray runs its chunk again elsewhere, the result is the serial one."""
    task = task_of("smoke", "jsbsim", "random", 6, SHORT_JSBSIM, seed=8)
    serial, _ = evaluate.run(task, SERIAL)
    killed: list[int] = []

    def killer() -> None:
        deadline = time.monotonic() + 120
        while not killed and time.monotonic() < deadline:
            busy = _busy_workers()
            if busy:
                os.kill(busy[0], signal.SIGKILL)
                killed.append(busy[0])
            time.sleep(0.02)

    thread = threading.Thread(target=killer)
    thread.start()
    try:
        spread, runner = evaluate.run(task, TWO, chunk=1)
    finally:
        killed.append(0)  # stops the killer if the run ended first
        thread.join()
    assert killed[0] != 0, "no busy worker was found to kill"
    assert_same(serial, spread)
    assert runner.placement.tasks == 6


def test_a_worker_running_other_code_is_refused(ray_session, monkeypatch):
    monkeypatch.setattr(parallel, "code_fingerprint", lambda: "0" * 16)
    with pytest.raises(parallel.ClusterError, match="other aerosurv_fdm code"):
        evaluate.run(task_of("smoke", "kinematic", "pursuit", 10), TWO)


def test_sweep_with_two_workers_gives_the_serial_table(ray_session, capsys, tmp_path):
    base = ["sweep", "smoke", "--seeds", "1-2", "--grid", "learner.temperature=0.5,2", "--eval-episodes", "300",
            "--json", "--quiet"]
    assert main([*base, "--out", str(tmp_path / "one")]) == 0
    one = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert main([*base, "--out", str(tmp_path / "two"), "--workers", "2"]) == 0
    two = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert one["points"] == two["points"] and len(one["points"]) == 2


class FailingWorld:
    """A kinematic world in which one episode's aircraft fails at its second step (or at reset), as a JSBSim
    searcher that stalls or cannot be trimmed does."""

    def __init__(self, m: mission.Mission, bad: int, at_reset: bool = False) -> None:
        self.world, self.bad, self.at_reset = KinematicWorld(m), bad, at_reset

    def reset(self, episodes):
        self.index = episodes.index
        if self.at_reset and self.bad in self.index:
            raise FlightError("failed to trim", "searcher 1", 0.0, {"alt_m": 4000.0})
        self.truth = self.world.reset(episodes)
        return self.truth

    def step(self, actions):
        if self.bad in self.index and self.truth.t.max() >= 1:
            raise FlightError("stalled", "searcher 0", 360.0, {"alt_m": 12.0})
        self.truth = self.world.step(actions)
        return self.truth


@pytest.mark.parametrize("at_reset", [False, True])
def test_a_flight_error_is_counted_for_its_episode_and_the_others_go_on(at_reset):
    m = mission.load("smoke", ("failures.t_max=5",))
    policy, episodes = make_policy("random", m), draw_episodes(rng(2, "episodes"), 6)
    clean = evaluate.evaluate(lambda: KinematicWorld(m), policy, Sentinel.for_mission(m), episodes, 2, batch=1)
    failed = evaluate.evaluate(lambda: FailingWorld(m, 3, at_reset), policy, Sentinel.for_mission(m), episodes, 2,
                               batch=1)
    assert clean.outcomes[3] != Outcome.FLIGHT_ERROR and clean.steps[3] >= 2  # it would have flown on
    others = np.arange(6) != 3
    np.testing.assert_array_equal(failed.outcomes[others], clean.outcomes[others])
    np.testing.assert_array_equal(failed.steps[others], clean.steps[others])
    assert failed.outcomes[3] == Outcome.FLIGHT_ERROR and failed.steps[3] == (0 if at_reset else 1)
    assert list(failed.errors) == [3] and ("trim" if at_reset else "stalled") in failed.errors[3]
    assert failed.rates()["flight_error_rate"] == pytest.approx(1 / 6)
    assert sum(failed.rates().values()) == pytest.approx(1.0)


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


def test_missing_ray_is_a_one_line_error(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now fails as on a machine without it
    assert main(["evaluate", "smoke", "--policy", "random", "--episodes", "10", "--workers", "2"]) == 2
    err = one_line_error(capsys)
    assert "--workers 2 needs ray" in err and "aerosurv_fdm[cluster]" in err


def test_an_unreachable_cluster_is_a_one_line_error(capsys):
    port = free_tcp_port()  # nothing listens there
    for address in (f"127.0.0.1:{port}", f"ray://127.0.0.1:{port}"):
        assert main(["evaluate", "smoke", "--policy", "random", "--episodes", "10", "--workers", "2",
                     "--ray-address", address]) == 2
        assert "no Ray cluster answers there" in one_line_error(capsys)


@pytest.mark.parametrize("argv, expected", [
    (["--ray-address", "auto"], "--ray-address needs --workers"),
    (["--workers", "2", "--gcs", "udpout:127.0.0.1:14550"], "a MAVLink session"),
])
def test_fly_options_that_cannot_be_spread_are_refused(capsys, tmp_path, argv, expected):
    assert main(["fly", "smoke", "--policy", "random", "--out", str(tmp_path), *argv]) == 2
    assert expected in one_line_error(capsys)


@pytest.mark.parametrize("argv", [["--workers", "0"], ["--workers", "two"], ["--ray-address", "nowhere"]])
def test_bad_worker_options_are_rejected_by_the_parser(capsys, argv):
    with pytest.raises(SystemExit) as exc:
        main(["evaluate", "smoke", "--policy", "random", *argv])
    assert exc.value.code == 2
