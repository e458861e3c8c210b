"""A third-party learner on the project's env: Stable-Baselines3 PPO through SuperSuit, then benchmarked as a policy.

Why an example: a researcher's own learner should train on exactly the world the project's learners use
(`aerosurv_fdm.env`, a PettingZoo parallel env) and be scored on the same held-out episodes as every other
policy. SuperSuit turns the multi-agent env into one vector env whose entries are the searchers of several
env copies (one shared policy, parameter sharing), which SB3's PPO trains as it would a single-agent task.

Seeding. `PPO(..., seed=S)` fails on SuperSuit's vector env: SB3 seeds its env through `env.seed(S)`, which
SuperSuit's wrapper hands to its ConcatVecEnv, and that has no `seed` method (AttributeError). The working
way is done here: seed SB3's own generators with `set_random_seed(S)` (python, numpy, torch) and start each
env copy's episode stream with the env's own seeding, `reset(seed=seeds.env_copy(mission.seed, k))` on copy
k; SB3's later seedless resets then take the next episodes of that stream. `seeds.env_copy` roots are never
a training seed or an evaluation seed of the project (docs/seeds.md), so the learner never sees a held-out
episode. With one torch thread a run is repeatable to the bit.

Run (needs `pip install 'aerosurv_fdm[sb3]'`; docs/third-party.md quotes what it measured):
  python examples/sb3_supersuit_ppo.py paper-cond2 --minutes 5 --out runs/sb3-ppo
  aerosurv evaluate paper-cond2 --policy examples.sb3_supersuit_ppo:Sb3Policy --episodes 3000 --json
`Sb3Policy` loads `runs/sb3-ppo/model.zip` (or the file in $AEROSURV_SB3_MODEL) and plays the argmax
action of SB3's policy network, in float64, so an episode plays the same however episodes are batched.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import time
from pathlib import Path
from typing import Any

import numpy as np
import supersuit as ss
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.utils import set_random_seed

from aerosurv_fdm import seeds
from aerosurv_fdm.env import parallel_env
from aerosurv_fdm.mission import Mission

MODEL = Path("runs/sb3-ppo/model.zip")  # where `train` writes by default and Sb3Policy reads from
MODEL_VARIABLE = "AEROSURV_SB3_MODEL"


def vector_env(mission: str, copies: int, overrides: tuple[str, ...] = ()) -> Any:
    """`copies` env copies as one SB3 vector env (searchers x copies entries), each copy's stream seeded."""
    env = parallel_env(mission, overrides=overrides, dtype="float32")
    vec = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(env), copies, num_cpus=0,
                                base_class="stable_baselines3")
    for k, markov in enumerate(vec.venv.vec_envs):  # the env's own seeding, one stream per copy
        markov.par_env.reset(seed=seeds.env_copy(env.mission.seed, k))
    return vec


class _Deadline(BaseCallback):
    """Stops learning after `seconds` of wall time (checked after every rollout step)."""

    def __init__(self, seconds: float | None) -> None:
        super().__init__()
        self.seconds, self.start = seconds, time.monotonic()

    def _on_step(self) -> bool:
        return self.seconds is None or time.monotonic() - self.start < self.seconds


def train(mission: str, out: Path, *, timesteps: int, minutes: float | None = None, copies: int = 8, seed: int = 1,
          overrides: tuple[str, ...] = (), n_steps: int = 256) -> dict[str, Any]:
    """Train PPO into `out`/model.zip; a record of what ran (also written as `out`/train.json)."""
    torch.set_num_threads(1)
    set_random_seed(seed)  # python, numpy, torch: instead of PPO(seed=...), which breaks on SuperSuit's env
    vec = vector_env(mission, copies, overrides)
    model = PPO("MlpPolicy", vec, n_steps=n_steps, batch_size=n_steps * vec.num_envs // 4, learning_rate=3e-4,
                gamma=0.99, ent_coef=0.01, verbose=0, device="cpu")
    start = time.monotonic()
    model.learn(total_timesteps=timesteps, callback=_Deadline(None if minutes is None else 60 * minutes))
    wall = time.monotonic() - start
    vec.close()
    out.mkdir(parents=True, exist_ok=True)
    model.save(out / "model.zip")
    record = {"mission": mission, "overrides": list(overrides), "seed": seed, "copies": copies,
              "timesteps": int(model.num_timesteps), "wall_s": round(wall, 1), "model": str(out / "model.zip")}
    (out / "train.json").write_text(json.dumps(record, indent=1) + "\n")
    return record


class Sb3Policy:
    """A trained SB3 PPO model as a project policy: `--policy examples.sb3_supersuit_ppo:Sb3Policy`."""

    def __init__(self, mission: Mission, path: str | Path | None = None) -> None:
        path = Path(path or os.environ.get(MODEL_VARIABLE) or MODEL)
        if not path.is_file():
            raise FileNotFoundError(f"no SB3 model at {path} (train one: python examples/sb3_supersuit_ppo.py "
                                    f"{mission.name}, or set ${MODEL_VARIABLE})")
        sb3 = PPO.load(path, device="cpu").policy
        self.extract, self.mlp, self.head = (copy.deepcopy(m).double().eval()
                                             for m in (sb3.pi_features_extractor, sb3.mlp_extractor, sb3.action_net))

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        """The argmax action (B, n) for states (B, n, k), from the float32 states it trained on."""
        flat = states.reshape(-1, states.shape[-1]).astype(np.float32).astype(np.float64)
        with torch.no_grad():
            logits = self.head(self.mlp.forward_actor(self.extract(torch.from_numpy(flat))))
        return logits.argmax(dim=1).numpy().astype(np.int64).reshape(states.shape[:2])


def main() -> int:
    ap = argparse.ArgumentParser(description="train SB3 PPO on the aerosurv env through SuperSuit")
    ap.add_argument("mission", nargs="?", default="paper-cond2")
    ap.add_argument("--timesteps", type=int, default=10**8, help="vector-env entry steps (default: no limit)")
    ap.add_argument("--minutes", type=float, default=None, help="stop after this much training wall time")
    ap.add_argument("--copies", type=int, default=8, help="env copies side by side")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--out", type=Path, default=MODEL.parent)
    args = ap.parse_args()
    if args.minutes is None and args.timesteps == ap.get_default("timesteps"):
        ap.error("give --minutes or --timesteps")
    print(json.dumps(train(args.mission, args.out, timesteps=args.timesteps, minutes=args.minutes,
                           copies=args.copies, seed=args.seed, overrides=tuple(args.overrides))))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
