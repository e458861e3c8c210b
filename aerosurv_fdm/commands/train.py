"""`aerosurv train MISSION [--learner NAME]`: learn the searchers' shared policy into a run folder;
`aerosurv train MISSION --side ufv --against POLICY`: learn a best-response evader (the UFV) against a team;
`aerosurv train MISSION --opponents pool`: learn a MAPPO team against a growing pool of evaders (docs/robust.md).

The folder (default runs/<mission>__s<seed>, an evader's ...__ufv, a pool's ...__pool) receives the resolved
mission, metrics.csv (one row per block of PSw/EV, per rollout of MAPPO and of the evader), the latest
checkpoint and the learning curve; --resume continues from that checkpoint to the same result an
uninterrupted run gives.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from aerosurv_fdm import api
from aerosurv_fdm.commands import common
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.progress import Progress


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("train", help="train the searchers' shared policy (PSw/EV or MAPPO) on a mission")
    common.add_mission_argument(p)
    add_learner_option(p)
    p.add_argument("--device", choices=api.training_devices(), default="cpu",
                   help="MAPPO: where the networks run (default cpu; auto = cuda when present)")
    p.add_argument("--out", type=common.out_folder, default=None, help="run folder (default runs/<mission>__s<seed>)")
    p.add_argument("--side", choices=("team", "ufv"), default="team",
                   help="team: the searchers (default); ufv: a learned evader against the fixed team --against")
    p.add_argument("--against", default=None, metavar="POLICY",
                   help="--side ufv: the team the evader learns to beat (any --policy spec)")
    p.add_argument("--greedy", action="store_true",
                   help="--side ufv: the --against team plays its argmax actions (as `evaluate --greedy` flies it)")
    p.add_argument("--if-blocked", choices=api.tie_breaks(), default=None,
                   help="--side ufv: what the evader prefers where it cannot get through: either (default: it is "
                   "paid for arriving only), leave (being detected costs it 1) or stay (leaving costs it 1)")
    p.add_argument("--opponents", choices=api.opponent_choices(), default="force-law",
                   help="the team's UFV: force-law (default) or pool (MAPPO against the force law and a growing "
                   "pool of best-response evaders, the mission's pool: schedule; docs/robust.md)")
    p.add_argument("--resume", action="store_true",
                   help="continue from the run folder's last checkpoint (a fresh start when it has none)")
    common.add_episode_options(p, episodes=None)
    p.set_defaults(func=main)


def add_learner_option(p: argparse.ArgumentParser) -> None:
    """--learner: one of the registered learners."""
    known = api.learners()
    p.add_argument("--learner", choices=list(known), default=None,
                   help="; ".join(f"{name}: {what}" for name, what in known.items())
                   + " (default: the mission's training.learner)")


def _check_side(args: argparse.Namespace) -> None:
    """--against belongs to --side ufv, which needs it (and trains no --learner)."""
    if args.side == "ufv" and not args.against:
        raise AerosurvError("--side ufv needs --against POLICY (the team the evader trains against)")
    if args.side != "ufv" and args.against:
        raise AerosurvError("--against is for --side ufv only (the team a learned evader trains against)")
    if args.side == "ufv" and args.learner:
        raise AerosurvError("--learner chooses the team's learner; --side ufv trains the evader (PPO)")
    if args.if_blocked and args.side != "ufv":
        why = (f"the pool's evaders take the mission's pool.if_blocked: --set pool.if_blocked={args.if_blocked}"
               if args.opponents == "pool" else "the learned evader's reward")
        raise AerosurvError(f"--if-blocked is for --side ufv ({why})")
    if args.greedy and args.side != "ufv":
        raise AerosurvError("--greedy is for --side ufv (how the --against team plays)")
    if args.opponents == "pool" and args.side == "ufv":
        raise AerosurvError("--opponents pool trains a team; --side ufv trains one evader against a fixed team")
    if args.opponents == "pool" and args.learner not in (None, "mappo"):
        raise AerosurvError(f"--opponents pool trains MAPPO, not --learner {args.learner}")


def main(args: argparse.Namespace) -> int:
    _check_side(args)
    if args.learner or args.opponents == "pool":
        args.overrides = [*args.overrides, f"training.learner={args.learner or 'mappo'}"]
    mission = api.with_seed(common.load_mission(args), args.seed)
    run_dir = Path(args.out) if args.out else api.default_run_dir(mission)
    if (args.side == "ufv" or args.opponents == "pool") and not args.out:
        run_dir = run_dir.with_name(run_dir.name + ("__ufv" if args.side == "ufv" else "__pool"))
    bar: Progress | None = None

    def progress(done: int, total: int, success: float) -> None:
        nonlocal bar
        if bar is None:
            bar = Progress(total, f"train {mission.name}", quiet=args.quiet)
        bar.update(done, f"{'reached' if args.side == 'ufv' else 'success'} {100 * success:5.1f}% (last block)")

    if args.side == "ufv":
        trainer = api.make_evader_trainer(mission, run_dir, args.against, episodes=args.episodes, progress=progress,
                                          greedy=args.greedy, if_blocked=args.if_blocked or "either")
    elif args.opponents == "pool":
        if args.episodes is not None:
            raise AerosurvError("--opponents pool: mappo.episodes and the mission's pool: section set every phase's "
                                "budget (--set pool.team_episodes=..., pool.evader_episodes=...), not --episodes")
        trainer = api.make_pool_trainer(mission, run_dir, progress=progress, device=args.device)
    else:
        trainer = api.make_trainer(mission, run_dir, episodes=args.episodes, progress=progress, device=args.device)
    intro = trainer.intro()
    if intro and not args.quiet:
        print(intro, flush=True)
    with common.resumable(args, run_dir, "--resume"):
        summary = trainer.run(resume=args.resume)
    if bar is not None:
        bar.close()
    common.emit(args, summary.to_dict(), training_text(summary))
    return 0


def training_text(summary: Any) -> str:
    """What a training call did, in words, and the success rate per block (long runs: both ends)."""
    held = f"{summary.run_dir} holds {common.plural(summary.episodes, 'episode')}"
    if summary.trained_now:
        head = (f"{summary.learner}: trained {common.plural(summary.trained_now, 'episode')} in {summary.wall_s:.1f} s "
                f"({summary.episodes_per_s:,.0f} episodes/s); {held}")
    else:
        head = f"{summary.learner}: nothing to train, {held} already"
    blocks = [f"{100 * s:.1f}" for s in summary.block_success]
    if len(blocks) > 30:
        blocks = [*blocks[:5], "...", *blocks[-5:], f"({len(blocks)} blocks)"]
    whose = "the team's success" if summary.learner == "evader" else "success"  # an evader's reached: metrics.csv
    return f"{head}\n{whose} % per block: {', '.join(blocks)}"
