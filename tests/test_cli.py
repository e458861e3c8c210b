"""The `aerosurv` command as a user types it: JSON last line, exit codes, clear errors, pictures."""

from __future__ import annotations

import pytest
from support.cli import json_tail as _json_tail

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.cli import main


@pytest.mark.parametrize("policy", ["random", "pursuit", "intercept"])
def test_evaluate_json_contract(capsys, policy):
    assert main(["evaluate", "smoke", "--policy", policy, "--episodes", "300", "--seed", "2", "--json",
                 "--quiet"]) == 0
    r = _json_tail(capsys.readouterr().out)
    assert r["episodes"] == 300
    rates = [r[k] for k in ("success_rate", "reached_rate", "escaped_rate", "timeout_rate")]
    assert all(0 <= x <= 1 for x in rates) and sum(rates) == pytest.approx(1.0)
    assert r["mean_steps"] > 0 and "wall_s" in r


def test_evaluate_is_deterministic_per_seed(capsys):
    args = ["evaluate", "smoke", "--policy", "random", "--episodes", "400", "--json", "--quiet"]
    runs = []
    for seed in ("1", "1", "2"):
        main(args + ["--seed", seed])
        r = _json_tail(capsys.readouterr().out)
        runs.append((r["success_rate"], r["reached_rate"], r["mean_steps"]))
    assert runs[0] == runs[1] and runs[0] != runs[2]


def test_set_override_reaches_the_world(capsys):
    base = ["evaluate", "smoke", "--policy", "pursuit", "--episodes", "500", "--json", "--quiet"]
    main(base)
    a = _json_tail(capsys.readouterr().out)
    main(base + ["--set", "detection.radius_km=100"])
    b = _json_tail(capsys.readouterr().out)
    assert b["success_rate"] > a["success_rate"]


def test_bad_mission_exits_2_with_a_located_message(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("searchers:\n  count: 0\n")
    assert main(["evaluate", str(bad), "--policy", "random", "--episodes", "5"]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:2" in err and "searchers.count" in err and "Traceback" not in err


def test_unknown_policy_is_a_clear_error(capsys):
    assert main(["evaluate", "smoke", "--policy", "nonsense", "--episodes", "5"]) == 2
    assert "not a baseline" in capsys.readouterr().err


def test_plot_episodes_writes_pngs(tmp_path, capsys):
    assert main(["evaluate", "smoke", "--policy", "pursuit", "--episodes", "20", "--plot-episodes", "2",
                 "--out", str(tmp_path), "--json", "--quiet"]) == 0
    plots = _json_tail(capsys.readouterr().out)["plots"]
    assert len(plots) == 2
    for p in plots:
        assert open(p, "rb").read(8) == b"\x89PNG\r\n\x1a\n"


def test_check_prints_the_resolved_mission(capsys):
    assert main(["check", "paper-cond3"]) == 0
    out = capsys.readouterr().out
    assert "valid" in out and "radius_km: 200" in out and "b1: 210" in out
    seed = mission_mod.load("paper-cond3").seed
    assert f"training draws from {seed}; evaluate and pilot without --seed from {seed + 2**32}\n" in out


# --- the newcomer defects (issue 10) ----------------------------------------------------------------

import os  # noqa: E402
import shlex  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import zipfile  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from aerosurv_fdm import compiled  # noqa: E402
from aerosurv_fdm.learn import checkpoint  # noqa: E402
from aerosurv_fdm.learn.checkpoint import CheckpointError  # noqa: E402
from aerosurv_fdm.learn.trainer import Trainer  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory) -> Path:
    """A finished training run of the smoke mission."""
    run = tmp_path_factory.mktemp("smoke") / "run"
    Trainer(mission_mod.load("smoke"), run).run()
    return run


def test_pictures_of_a_policy_given_by_path(smoke_run, tmp_path, capsys):
    """Defect 1: the slashes of --policy runs/x went into the PNG names."""
    policy = str(smoke_run)
    assert main(["evaluate", "smoke", "--policy", policy, "--episodes", "20", "--plot-episodes", "2",
                 "--out", str(tmp_path / "pics"), "--json", "--quiet"]) == 0
    plots = [Path(p) for p in _json_tail(capsys.readouterr().out)["plots"]]
    assert len(plots) == 2 and all(p.parent == tmp_path / "pics" and p.is_file() for p in plots)


@pytest.mark.parametrize("argv", [
    ["evaluate", "smoke", "--policy", "random", "--episodes", "0"],
    ["evaluate", "smoke", "--policy", "random", "--episodes", "-5"],
    ["evaluate", "smoke", "--policy", "random", "--seed", "-1"],
    ["evaluate", "smoke", "--policy", "random", "--episodes", "ten"],
    ["train", "smoke", "--episodes", "0"],
    ["run", "smoke", "--episodes", "0"],
    ["run", "smoke", "--eval-episodes", "0"],
    ["run", "smoke", "--fly-episodes", "-1"],
    ["fly", "smoke", "--policy", "pursuit", "--seed", "-3"],
])
def test_bad_numbers_are_rejected_before_anything_runs(argv, tmp_path, monkeypatch, capsys):
    """Defect 4: tracebacks, or rc 0 with empty results and a folder holding only mission.yaml."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "error: argument --" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv", [
    ["evaluate", "smoke", "--policy", "random", "--per-episode", "taken"],  # a folder where the CSV goes
    ["evaluate", "smoke", "--policy", "random", "--per-episode", "note.txt/rows.csv"],  # under a file
    ["evaluate", "smoke", "--policy", "random", "--plot-episodes", "1", "--out", "note.txt"],
    ["train", "smoke", "--out", "note.txt"],
    ["run", "smoke", "--out", "note.txt"],
    ["fly", "smoke", "--policy", "pursuit", "--out", "note.txt"],
    ["sweep", "smoke", "--seeds", "1", "--out", "note.txt"],
])
def test_an_output_path_of_the_wrong_kind_is_rejected_before_anything_runs(argv, tmp_path, monkeypatch, capsys):
    """A long run must not end in a traceback (and lose its results) because --out or --per-episode was wrong."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "taken").mkdir()
    (tmp_path / "note.txt").write_text("mine")
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "error: argument --" in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["note.txt", "taken"]
    assert not any((tmp_path / "taken").iterdir())


def test_a_path_that_cannot_be_written_is_one_line(tmp_path, monkeypatch, capsys):
    from aerosurv_fdm import api

    def refuse(path, result):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(api, "write_per_episode", refuse)
    out = tmp_path / "rows.csv"
    assert main(["evaluate", "smoke", "--policy", "random", "--episodes", "5", "--per-episode", str(out)]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [f"aerosurv evaluate: error: {out}: Permission denied"]


def test_keygen_refuses_a_folder(tmp_path, capsys):
    assert main(["keygen", str(tmp_path), "--force"]) == 2
    assert "is a folder" in capsys.readouterr().err and list(tmp_path.iterdir()) == []


def test_resume_with_another_mission_is_refused_naming_both(smoke_run, tmp_path, capsys):
    """Defect 5: `train paper-cond3 --resume --out <a paper-cond2 run>` continued silently."""
    run = tmp_path / "run"
    Trainer(mission_mod.load("smoke"), run).run()
    saved = (run / "mission.yaml").read_text()
    code = main(["train", "smoke", "--set", "name=smoke-flat", "--set",
                 "training.curriculum=[{radius_km: 300, episodes: 300}]", "--resume", "--out", str(run)])
    err = capsys.readouterr().err
    assert code == 2 and "'smoke'" in err and "'smoke-flat'" in err and "name, training.curriculum differ" in err
    assert (run / "mission.yaml").read_text() == saved


def test_resume_with_the_same_mission_may_extend_it(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["train", "smoke", "--out", str(run), "--quiet"]) == 0
    assert main(["train", "smoke", "--out", str(run), "--resume", "--episodes", "400", "--quiet", "--json"]) == 0
    summary = _json_tail(capsys.readouterr().out)
    assert summary["episodes"] == 400 and summary["trained_now"] == 100


def test_run_evaluates_on_held_out_episodes_and_the_same_on_ray_workers(tmp_path, capsys):
    """`run` scores the trained team on the held-out seed (never a training episode), through the evaluation
    task: `--workers 2` gives every policy the same outcomes as in this process."""
    from aerosurv_fdm import seeds

    argv = ["run", "smoke", "--eval-episodes", "300", "--plot-episodes", "0", "--fly-episodes", "0", "--json",
            "--quiet", "--out", str(tmp_path / "run")]
    assert main(argv) == 0
    alone = _json_tail(capsys.readouterr().out)
    assert alone["eval_seed"] == seeds.held_out(7) and seeds.purpose(alone["eval_seed"]) == "held-out"
    assert main([*argv, "--workers", "2"]) == 0
    spread = _json_tail(capsys.readouterr().out)
    assert spread["training"]["trained_now"] == 0  # the folder's run, resumed

    def outcomes(report):
        return {name: {k: v for k, v in ev.items() if k not in ("wall_s", "episodes_per_s")}
                for name, ev in report["evaluation"].items()}

    assert outcomes(spread) == outcomes(alone) and set(outcomes(alone)) == {"trained", "random", "pursuit",
                                                                             "intercept", "encircle"}


@pytest.mark.parametrize("content", ["text", "npz-without-meta", "pickled-meta"])
def test_a_file_that_is_not_a_checkpoint_says_so(content, tmp_path, capsys):
    """Defect 10: the error suggested loading the file 'unsafely using allow_pickle'."""
    path = tmp_path / "weights.npz"
    if content == "text":
        path.write_text("not weights\n")
    elif content == "npz-without-meta":
        np.savez(path, w=np.zeros(3))
    else:
        np.savez(path, meta=np.array([{"format": "x"}], dtype=object))
    with pytest.raises(CheckpointError, match="not a checkpoint|not a readable checkpoint") as caught:
        checkpoint.read_meta(path)
    assert "pickle" not in str(caught.value)
    assert main(["evaluate", "smoke", "--policy", str(path), "--episodes", "5"]) == 2
    assert "pickle" not in capsys.readouterr().err
    assert zipfile.is_zipfile(path) == (content != "text")


def test_help_of_mission_arguments(capsys):
    """Defect 11: `--help` said '(default: missions/quickstart.yaml)' for required mission arguments."""
    for command, optional in (("evaluate", False), ("train", False), ("check", False), ("run", True)):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        text = " ".join(capsys.readouterr().out.split())
        assert ("default: quickstart" in text) == optional
        assert "missions/quickstart.yaml" not in text


def test_summary_texts_are_plain(smoke_run, tmp_path, capsys):
    """Defect 12: 'trained 20000 episodes in 0.0 s (0 now)', '0.0 episodes/s', '1 episodes', a misaligned table."""
    assert main(["train", "smoke", "--out", str(smoke_run), "--resume"]) == 0
    out = capsys.readouterr().out
    assert f"\npsev: nothing to train, {smoke_run} holds 300 episodes already\n" in out and "episodes/s" not in out
    assert main(["evaluate", "smoke", "--policy", str(smoke_run), "--episodes", "1", "--seed", "4"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0] == "mission smoke, seed 4, 1 episode, kinematic world:"
    header, row = lines[1], lines[2]
    assert row.startswith(str(smoke_run)) and len(header) == len(row)
    assert header.index("success") + len("success") == row.index("%") + 1  # the first rate sits under its name


@pytest.mark.e2e
@pytest.mark.parametrize("command", ["train", "run"])
def test_ctrl_c_in_training_says_how_to_resume(command, tmp_path):
    """Defect 3: Ctrl-C in train/run gave numba's SystemError traceback and rc 1.

    Blocks of 20 000 episodes make each compiled call last about a second, so the signal lands inside one
    (the case that raised SystemError), not between two.
    """
    out = tmp_path / command
    extra = ["--eval-episodes", "200", "--plot-episodes", "0", "--fly-episodes", "1"] if command == "run" else []
    proc = subprocess.Popen([sys.executable, "-m", "aerosurv_fdm.cli", command, "smoke", "--episodes", "1000000",
                             "--set", "training.block=20000", "--out", str(out), "--quiet", *extra], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    while not (out / checkpoint.FILENAME).exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.3)  # inside the next block's compiled call
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "SystemError" not in err
    assert err.count("\n") == 1 and f"aerosurv {command}: interrupted, resume with: aerosurv {command}" in err
    resume = shlex.split(err.split("resume with: ")[1])
    assert resume[resume.index("--out") + 1] == str(out)
    assert ("--resume" in resume) == (command == "train")
    done = checkpoint.read_meta(out)["episodes_done"]
    assert 0 < done < 1_000_000 and done % 20_000 == 0
    resume[resume.index("--episodes") + 1] = str(done + 100)  # continue it, but not for a million
    finished = subprocess.run([sys.executable, "-m", "aerosurv_fdm.cli", *resume[1:], "--json"],
                              cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert finished.returncode == 0, finished.stderr
    training = _json_tail(finished.stdout)
    training = training.get("training", training)
    assert training["episodes"] == done + 100 and training["trained_now"] == 100


@pytest.mark.slow  # compiles every kernel into an empty cache (about 30 s); the next test covers the mechanism
def test_compile_notice_only_when_numba_compiles(tmp_path):
    """Defect 13: about 12 s of silence while the kernels compile on a first run."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    argv = [sys.executable, "-m", "aerosurv_fdm.cli", "evaluate", "smoke", "--policy", "random", "--episodes", "5"]
    first = subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    again = subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert first.returncode == again.returncode == 0
    assert first.stderr.count("compiling kernels (first run only)") == 1
    assert "compiling" not in again.stderr


def test_compile_notice_fires_once_and_only_for_a_compilation():
    import numba

    heard = []
    compiled.on_next_compile(lambda: heard.append(1))

    @numba.njit
    def twice(x: float) -> float:
        return 2.0 * x

    assert twice(1.5) == 3.0 and twice(2.0) == 4.0
    assert heard == [1]

    @numba.njit
    def thrice(x: float) -> float:
        return 3.0 * x

    thrice(1.0)
    assert heard == [1]


def test_deferred_interrupt_raises_after_the_block():
    # over Python's own handler, as in a terminal (a shell's background job inherits SIGINT ignored)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    ran = []
    try:
        with pytest.raises(KeyboardInterrupt):
            with compiled.deferred_interrupt():
                signal.raise_signal(signal.SIGINT)  # to this thread, so the handler runs before the next line
                time.sleep(0.01)  # the handler has run and only taken note
                ran.append("rest of the block")
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, previous)
    assert ran == ["rest of the block"]


def test_keygen_needs_parents_for_a_missing_folder(tmp_path, capsys):
    """Defect 14: keygen into a missing folder silently created it."""
    key = tmp_path / "new" / "dir" / "fleet.key"
    assert main(["keygen", str(key)]) == 2
    assert "--parents" in capsys.readouterr().err and not (tmp_path / "new").exists()
    assert main(["keygen", str(key), "--parents"]) == 0 and key.is_file()


def test_replay_draws_one_panel_per_episode(tmp_path, capsys):
    """Defect 15: overlaid episodes, the UFV called 'ADSB 00C0DE', a title of frame counts."""
    from aerosurv_fdm.mavlink.tlog_episodes import read_episodes, vehicle_name

    log = tmp_path / "flight.tlog"
    assert main(["fly", "smoke", "--policy", "pursuit", "--episodes", "2", "--guidance", "mavlink",
                 "--backend", "kinematic", "--tlog", str(log), "--json", "--quiet", "--out", str(tmp_path)]) == 0
    outcomes = _json_tail(capsys.readouterr().out)["outcomes"]
    assert main(["replay", str(log), "--mission", "smoke"]) == 0
    assert "2 episodes" in capsys.readouterr().out and log.with_suffix(".png").is_file()
    mission = mission_mod.load("smoke")
    episodes, _ = read_episodes(log, mission.mavlink)
    assert [e.title.split(":")[1].split()[0] for e in episodes] == [o.lower() for o in outcomes]
    assert all(e.ufv_name.startswith("UFV") and len(e.ufv) > 1 for e in episodes)
    names = {vehicle_name(s, mission.mavlink) for s in episodes[0].vehicles}
    assert names == {"searcher 1", "searcher 2", "searcher 3", "sentinel"}


def test_fly_writes_the_same_logs_with_a_tlog_and_a_speed(tmp_path, capsys):
    """Defect 6: with --gcs, --tlog or --speed, fly wrote no CSV/PNG and ignored --out."""
    names = []
    for tag, extra in (("plain", []), ("tlog", ["--tlog", str(tmp_path / "f.tlog"), "--speed", "max"])):
        out = tmp_path / tag
        assert main(["fly", "smoke", "--policy", "pursuit", "--backend", "kinematic", "--episodes", "1", "--quiet",
                     "--out", str(out), *extra]) == 0
        names.append(sorted(p.name for p in out.iterdir()))
    assert names[0] == names[1]
    assert any(n.endswith(".csv") for n in names[0]) and any(n.endswith(".png") for n in names[0])
    assert (tmp_path / "f.tlog").stat().st_size > 0
