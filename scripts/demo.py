"""The project's main job (``make demo``): train PPO on FlexAirship-v0, evaluate it against the
classical controllers, write the comparison table and plots.

    python scripts/demo.py                      # ~5 min on 2 cores (first run: + compile)
    python scripts/demo.py --timesteps 1000000 --episodes 20

Steps: (1) ``scripts/train.py`` trains PPO with ``configs/train/ppo.yml`` for
``--timesteps`` steps (default 200,000, a short budget: the published baselines train
500,000, README) on the native vector env, with a progress bar; (2) ``scripts/evaluate.py``
runs the trained agent, the zero-action reference, the PID and both LQRs on the first
``--episodes`` episodes of the fixed evaluation suite; (3) writes to ``--out``: the run folder
``ppo/``, ``comparison.md`` (the table printed at the end), ``history.png`` (time histories of
suite episode 0 of every policy) and ``learning_curve.png`` (the agent's evaluations during
training).
"""

from __future__ import annotations

import os
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))


@dataclass
class Args:
    """Command-line arguments (one per field)."""

    env: str = "FlexAirship-v0"
    """registered environment id"""
    timesteps: int = 200_000
    """PPO training steps"""
    episodes: int = 5
    """evaluation-suite episodes per policy"""
    seed: int = 0
    """training seed"""
    out: str = "out/demo"
    """output folder (relative to the repository; replaced if it exists)"""
    progress: bool = True
    """progress bar during training"""


def demo(args: Args) -> str:
    import evaluate
    import results
    import train

    out = Path(args.out)
    out = out if out.is_absolute() else ROOT / out
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    t0 = time.perf_counter()
    print(f"[1/3] training PPO on {args.env} for {args.timesteps:,} steps ...", flush=True)
    # ten evaluations over the run, but none more often than once per PPO rollout (the policy
    # changes only between rollouts: a short run, e.g. the test's 1,024 steps inside one
    # 4,096-step rollout, evaluated the same policy 42 times, 90 % of its time)
    cfg = train.load_config("ppo", args.env)
    rollout = int(cfg.get("n_steps", 2048)) * int(cfg.get("n_envs", 1))   # SB3's default n_steps
    run = train.train(train.Args(algo="ppo", env=args.env, seed=args.seed,
                                 timesteps=args.timesteps,
                                 eval_freq=max(args.timesteps // 10, rollout),
                                 checkpoint_freq=args.timesteps, out=str(out / "ppo"),
                                 progress=args.progress))
    t1 = time.perf_counter()
    print(f"      trained in {t1 - t0:.0f} s", flush=True)
    print(f"[2/3] evaluating PPO, zero, PID, LQR and flexible LQR on {args.episodes} suite "
          "episodes ...", flush=True)
    specs = [str(run / "model.zip"), "zero", "pid", "lqr", "lqr_flex"]
    res = evaluate.compare(specs, args.env, args.episodes, out)
    print("[3/3] writing the table and plots ...", flush=True)
    curve = results.learning_curve(run)
    if curve is not None:
        _plot_curve(curve, res, out / "learning_curve.png", args.env)
    table = (out / "comparison.md").read_text()
    print(f"\n{args.env}, {args.episodes} suite episodes, PPO trained {args.timesteps:,} steps "
          f"({t1 - t0:.0f} s):\n\n{table}")
    print(f"wrote {out}/comparison.md, history.png, learning_curve.png and the run folder "
          f"{run.relative_to(out.parent) if run.is_relative_to(out.parent) else run}")
    return table


def _plot_curve(curve, res, path, env_id):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.5, 2.8))
    ax.plot(curve[0], curve[1], "o-", ms=3, label="PPO (evaluation during training)")
    for k, s in enumerate(res[1:]):
        ax.axhline(s["mean_return"], color=f"C{k + 1}", ls="--", lw=0.8, label=s["policy"])
    ax.set_xlabel("training steps", fontsize=8)
    ax.set_ylabel("evaluation return", fontsize=8)
    ax.set_title(env_id, fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv=None) -> int:
    from _cli import parse_args

    demo(parse_args(Args, argv, __doc__.splitlines()[0]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
