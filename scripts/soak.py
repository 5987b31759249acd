"""Soak test: random actions over every environment id, counting NaNs, exceptions and memory.

Runs ``--steps`` env-steps in all, split evenly over the five ids, each through its native
vector env (``gymnasium.make_vec(id, num_envs=--num-envs)``, next-step autoreset). Actions are
drawn uniformly from [-1.5, 1.5] (a third of them outside the action box, which the envs clip),
with one step in 50 saturated at +-1 on every channel (bang-bang); episodes end as they do
(structural failure, envelope, time limit) and restart. Each step's observations and rewards
must be finite. An exception is counted, its first traceback kept, and the env reset.
Memory: the resident set size after each id's first 5 % of steps (warm-up: compiled code,
trims) and at its end.

    python scripts/soak.py --steps 1000000            (make soak; ~20-30 min on 2 cores)
    python scripts/soak.py --steps 100000 --json out.json

Exit status 1 if any step gave a non-finite value or raised.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
import traceback
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import airship_gym  # noqa: E402, F401  (registers the ids)
from airship_gym.envs import ENV_IDS, SAFE_ENV_IDS  # noqa: E402

IDS = ENV_IDS + SAFE_ENV_IDS          # the current ids


def _rss_mb() -> float:
    """Resident set size now [MB] (Linux /proc; 0 where unavailable)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6
    except (OSError, ValueError):
        return 0.0


def soak_id(env_id: str, steps: int, num_envs: int, seed: int, progress=None) -> dict:
    """Soak one id for ``steps`` env-steps (rounded up to whole vector steps)."""
    env = gym.make_vec(env_id, num_envs=num_envs)
    rng = np.random.default_rng(seed)
    n_act = env.single_action_space.shape[0]
    env.reset(seed=seed)
    vsteps = -(-steps // num_envs)
    warm = max(1, vsteps // 20)
    out = {"id": env_id, "env_steps": 0, "nonfinite": 0, "exceptions": 0, "episodes": 0,
           "terminations": {}, "first_exception": None}
    rss0 = None
    t0 = time.perf_counter()
    for i in range(vsteps):
        a = rng.uniform(-1.5, 1.5, (num_envs, n_act)).astype(np.float32)
        if i % 50 == 0:
            a = np.sign(a)
        try:
            obs, r, term, trunc, info = env.step(a)
        except Exception:                      # noqa: BLE001 (counted and reported)
            out["exceptions"] += 1
            if out["first_exception"] is None:
                out["first_exception"] = traceback.format_exc()
            env.reset(seed=int(rng.integers(2**31)))
            continue
        out["env_steps"] += num_envs
        if not (np.all(np.isfinite(obs)) and np.all(np.isfinite(r))):
            out["nonfinite"] += 1
        ended = term | trunc
        out["episodes"] += int(ended.sum())
        if "termination" in info:
            for k in info["termination"][info["_termination"]]:
                out["terminations"][k] = out["terminations"].get(k, 0) + 1
        if i + 1 == warm:
            rss0 = _rss_mb()
        if progress is not None:
            progress(num_envs)
    out["seconds"] = time.perf_counter() - t0
    out["rss_after_warmup_mb"] = rss0
    out["rss_end_mb"] = _rss_mb()
    env.close()
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=1_000_000, help="env-steps over all ids")
    ap.add_argument("--num-envs", type=int, default=16, help="airships per vector env")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path, default=None, help="write the results here")
    args = ap.parse_args(argv)
    if args.steps < len(IDS) or args.num_envs < 1:
        ap.error("--steps must be >= 5 and --num-envs >= 1")
    per = -(-args.steps // len(IDS))
    print(f"soak: {per * len(IDS):,} random-action env-steps over {len(IDS)} ids, "
          f"{args.num_envs} airships per vector env", file=sys.stderr)
    try:
        from tqdm import tqdm
        bar = tqdm(total=per * len(IDS), unit="step", file=sys.stderr, mininterval=5.0)
        progress = bar.update
    except ImportError:
        bar, progress = None, None
    results = []
    for k, env_id in enumerate(IDS):
        if bar is None:
            print(f"soak: {env_id}", file=sys.stderr)
        results.append(soak_id(env_id, per, args.num_envs, args.seed + 1000 * k, progress))
    if bar is not None:
        bar.close()
    total = {"env_steps": sum(r["env_steps"] for r in results),
             "nonfinite": sum(r["nonfinite"] for r in results),
             "exceptions": sum(r["exceptions"] for r in results),
             "episodes": sum(r["episodes"] for r in results),
             "seconds": sum(r["seconds"] for r in results),
             "rss_growth_mb": max((r["rss_end_mb"] - (r["rss_after_warmup_mb"] or 0.0))
                                  for r in results)}
    report = {"total": total, "per_id": results, "num_envs": args.num_envs, "seed": args.seed}
    for r in results:
        print(f"{r['id']:24s} {r['env_steps']:>9,} steps  {r['episodes']:>6,} episodes  "
              f"nonfinite {r['nonfinite']}  exceptions {r['exceptions']}  "
              f"rss {r['rss_after_warmup_mb'] or 0:.0f} -> {r['rss_end_mb']:.0f} MB  "
              f"{r['seconds']:.0f} s")
        if r["first_exception"]:
            print(r["first_exception"], file=sys.stderr)
    print(f"total: {total['env_steps']:,} env-steps, {total['episodes']:,} episodes, "
          f"{total['nonfinite']} non-finite, {total['exceptions']} exceptions, "
          f"{total['seconds']:.0f} s")
    if args.json is not None:
        args.json.write_text(json.dumps(report, indent=1))
    return 0 if total["nonfinite"] == 0 and total["exceptions"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
