"""Evaluate a policy on the fixed evaluation suite of a task: per-episode metrics and a summary.

    python scripts/evaluate.py --policy pid --env FlexAirshipPitch-v0 --episodes 5 --json
    python scripts/evaluate.py --policy zero --env FlexAirship-v0 --out out/eval_zero

``--policy``: ``zero`` or ``pid`` (``agents/controllers.py``), or the path of a saved
Stable-Baselines3 model (``.zip``; PPO, SAC or TD3, actions deterministic; the
``vecnormalize.pkl`` beside it, if any, normalises the observations). Episodes use the
suite's seeds ``SUITE_SEEDS`` (version ``SUITE_VERSION``): episode i of every policy meets the
same start, commands and wind. ``--json`` prints one object with ``mean_return``,
``std_return``, ``mean_peak_load_ratio``, ``structural_failures`` and the other means;
``--out DIR`` writes ``episodes.csv`` and ``summary.json`` there.
"""

from __future__ import annotations

import csv
import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _cli import parse_args  # noqa: E402

import airship_gym  # noqa: E402,F401  (registers the ids)
from agents.controllers import make_policy  # noqa: E402

SUITE_VERSION = 1
SUITE_SEEDS = tuple(10_000 + i for i in range(100))     # episode i uses SUITE_SEEDS[i]


@dataclass
class Args:
    """Command-line arguments (one per field)."""

    policy: str = "pid"
    """zero, pid, or the path of a saved SB3 model (.zip)"""
    env: str = "FlexAirshipPitch-v0"
    """registered environment id"""
    episodes: int = 5
    """episodes of the suite to run (at most len(SUITE_SEEDS))"""
    json: bool = False
    """print one JSON object instead of a table"""
    out: str = ""
    """directory for episodes.csv and summary.json (nothing written if empty)"""


class _SB3Policy:
    def __init__(self, path: str):
        import stable_baselines3 as sb3

        last = None
        for cls in (sb3.PPO, sb3.SAC, sb3.TD3):
            try:
                self.model = cls.load(path, device="cpu")
                break
            except Exception as exc:      # not this algorithm's file: try the next
                last = exc
        else:
            raise ValueError(f"{path}: not a PPO, SAC or TD3 model ({last})")
        self.name = Path(path).stem
        # VecNormalize statistics saved beside the model by scripts/train.py
        self.norm = None
        stats = Path(path).with_name("vecnormalize.pkl")
        if stats.exists():
            import pickle

            with open(stats, "rb") as fh:
                self.norm = pickle.load(fh)

    def reset(self, env):
        pass

    def act(self, obs):
        if self.norm is not None:
            obs = self.norm.normalize_obs(obs)
        return self.model.predict(obs, deterministic=True)[0]


def load_policy(spec: str):
    if spec.endswith(".zip") or Path(spec).exists():
        return _SB3Policy(spec)
    return make_policy(spec)


def run_episode(env, policy, seed: int) -> dict:
    obs, _ = env.reset(seed=seed)
    policy.reset(env)
    ret, effort, n = 0.0, 0.0, 0
    while True:
        a = policy.act(obs)
        obs, r, term, trunc, info = env.step(a)
        ret += r
        effort += float(np.mean(np.square(a)))
        n += 1
        if term or trunc:
            break
    out = {"seed": seed, "return": ret, "steps": n, "control_effort": effort / n,
           "termination": info.get("termination", "time_limit"),
           "structural_failure": info.get("termination") == "wrinkling"}
    out.update({k: v for k, v in info.items() if k.startswith(("rms_", "peak_", "episode_"))})
    return out


def evaluate(policy_spec: str, env_id: str, episodes: int) -> tuple[dict, list[dict]]:
    if not 1 <= episodes <= len(SUITE_SEEDS):
        raise ValueError(f"episodes must be in 1..{len(SUITE_SEEDS)}, got {episodes}")
    env = gym.make(env_id)
    policy = load_policy(policy_spec)
    rows = [run_episode(env, policy, s) for s in SUITE_SEEDS[:episodes]]
    R = np.array([r["return"] for r in rows])
    summary = {"policy": getattr(policy, "name", policy_spec), "env": env_id,
               "suite_version": SUITE_VERSION, "episodes": episodes,
               "mean_return": float(R.mean()), "std_return": float(R.std()),
               "mean_peak_load_ratio": float(np.mean([r["peak_load_ratio"] for r in rows])),
               "structural_failures": int(sum(r["structural_failure"] for r in rows)),
               "mean_control_effort": float(np.mean([r["control_effort"] for r in rows])),
               "mean_steps": float(np.mean([r["steps"] for r in rows]))}
    for k in rows[0]:
        if k.startswith("rms_"):
            summary[f"mean_{k}"] = float(np.mean([r[k] for r in rows]))
    return summary, rows


def main(argv=None) -> int:
    args = parse_args(Args, argv, __doc__.splitlines()[0])
    summary, rows = evaluate(args.policy, args.env, args.episodes)
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        keys = sorted({k for r in rows for k in r})
        with open(out / "episodes.csv", "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=keys)
            w.writeheader()
            w.writerows(rows)
        (out / "summary.json").write_text(json.dumps(summary, indent=1))
    if args.json:
        print(json.dumps(summary))
    else:
        for k, v in summary.items():
            print(f"{k:<28} {v:.4g}" if isinstance(v, float) else f"{k:<28} {v}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
