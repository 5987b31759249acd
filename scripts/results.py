"""The published baseline results: tables and learning curves from run folders.

    python scripts/results.py --runs runs/baselines --episodes 20 --out docs/results \
        --readme README.md

Reads every run folder ``<runs>/<env>/<algo>_s<seed>/`` (scripts/train.py or
scripts/sweep.py), evaluates its final ``model.zip`` on the first ``--episodes`` episodes of
the fixed evaluation suite (scripts/evaluate.py; cached per run in
``suite_eval_v<version>_<episodes>.json``), evaluates the classical controllers (zero, PID,
LQR on the rigid and on the flexible model) on the same episodes, and writes to ``--out``:

* ``results.md``: one table per task. Learned rows: mean +- std *over training seeds* of the
  per-seed suite means (return; RMS errors, peak load and effort are means over seeds);
  training steps, wall-clock time per run and the machine from the run's ``meta.json``.
  Classical rows: mean +- std over the episodes.
* ``results.json``: every number of the tables, per run and per controller.
* ``learning_curves.png``: mean evaluation return against training steps, mean and min-max
  band over the seeds, per task and algorithm, with the classical controllers' suite means as
  horizontal lines.

``--readme README.md`` replaces the part of that file between ``<!-- results:begin -->`` and
``<!-- results:end -->`` with ``results.md``, so the README's table is never typed by hand.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

import evaluate  # noqa: E402

from agents.controllers import CLASSICAL  # noqa: E402

BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"


@dataclass
class Args:
    """Command-line arguments (one per field)."""

    runs: str = "runs/baselines"
    """folder of run folders <env>/<algo>_s<seed>/"""
    episodes: int = 20
    """suite episodes per evaluation"""
    out: str = "docs/results"
    """where results.md, results.json and learning_curves.png go"""
    readme: str = ""
    """also put results.md into this file (README.md) between the results markers"""
    controllers: str = ",".join(CLASSICAL)
    """classical controllers in the tables (comma-separated)"""


def find_runs(root: Path) -> dict:
    """{env: {algo: [run folder, ...]}} of the finished runs (a model.zip) under root."""
    out: dict = {}
    for model in sorted(root.glob("*/*/model.zip")):
        run = model.parent
        algo = run.name.split("_s")[0]
        out.setdefault(run.parent.name, {}).setdefault(algo, []).append(run)
    return out


def run_eval(run: Path, env_id: str, episodes: int) -> dict:
    """Suite summary of a run's final model (cached in the run folder)."""
    cache = run / f"suite_eval_v{evaluate.SUITE_VERSION}_{episodes}.json"
    model = run / "model.zip"
    if cache.exists() and cache.stat().st_mtime >= model.stat().st_mtime:
        return json.loads(cache.read_text())
    s, _ = evaluate.evaluate(str(model), env_id, episodes)
    cache.write_text(json.dumps(s, indent=1))
    return s


def learning_curve(run: Path):
    """(timesteps, mean evaluation return) of a run's EvalCallback log, or None."""
    f = run / "eval" / "evaluations.npz"
    if not f.exists():
        return None
    z = np.load(f)
    return z["timesteps"], z["results"].mean(axis=1)


def _metric_keys(summaries):
    return [k for k, *_ in evaluate.TABLE_COLUMNS if all(k in s for s in summaries)]


def aggregate(algo: str, runs: list[Path], evals: list[dict]) -> dict:
    """One learned row: over-seed mean and std of the per-seed suite means."""
    metas = [json.loads((r / "meta.json").read_text()) for r in runs]
    seeds = f"{len(runs)} seed" + ("s" if len(runs) != 1 else "")
    row = {"policy": f"{algo.upper()} ({seeds})", "seeds": len(runs),
           "episodes": evals[0]["episodes"]}
    R = np.array([e["mean_return"] for e in evals])
    row["mean_return"], row["std_return"] = float(R.mean()), float(R.std())
    for k in _metric_keys(evals):
        if k != "mean_return":
            row[k] = float(np.mean([e[k] for e in evals])) if k != "structural_failures" \
                else int(sum(e[k] for e in evals))
    row["timesteps"] = int(np.mean([m.get("timesteps", 0) for m in metas]))
    secs = [m["train_seconds"] for m in metas if "train_seconds" in m]
    row["train_minutes"] = float(np.mean(secs) / 60.0) if secs else float("nan")
    row["machine"] = (metas[0].get("cpu") or "CPU model not recorded") + \
        f" ({metas[0].get('machine', '')}, "
    row["machine"] += f"threads torch {metas[0].get('threads', {}).get('torch', '?')}, numba "
    row["machine"] += f"{metas[0].get('threads', {}).get('numba', '?')})"
    row["git"] = sorted({m.get("git", "")[:10] for m in metas})
    row["per_seed"] = [{"run": r.name, "seed": m.get("seed"), **e}
                       for r, m, e in zip(runs, metas, evals, strict=True)]
    return row


def table(env_id: str, learned: list[dict], classical: list[dict]) -> str:
    lines = [f"**{env_id}** ({classical[0]['episodes'] if classical else learned[0]['episodes']}"
             f" suite episodes, suite v{evaluate.SUITE_VERSION})", "",
             evaluate.comparison_table(learned + classical)]
    notes = []
    for row in learned:
        notes.append(f"{row['policy']}: {row['timesteps']:,} training steps per seed, "
                     f"{row['train_minutes']:.1f} min wall-clock per run on {row['machine']}")
    return "\n".join(lines) + "\n\n" + "\n".join(f"- {n}" for n in notes) + "\n"


def plot_curves(envs: dict, classical: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ids = list(envs)
    fig, axes = plt.subplots(1, len(ids), figsize=(3.6 * len(ids), 2.8), squeeze=False)
    for ax, env_id in zip(axes[0], ids, strict=True):
        for j, (algo, runs) in enumerate(sorted(envs[env_id].items())):
            curves = [c for c in (learning_curve(r) for r in runs) if c is not None]
            if not curves:
                continue
            n = min(len(c[0]) for c in curves)
            t = curves[0][0][:n]
            Y = np.array([c[1][:n] for c in curves])
            ax.plot(t, Y.mean(axis=0), color=f"C{j}", lw=1.2,
                    label=f"{algo.upper()} (mean of {len(curves)})")
            ax.fill_between(t, Y.min(axis=0), Y.max(axis=0), color=f"C{j}", alpha=0.25,
                            lw=0)
        for k, s in enumerate(classical.get(env_id, [])):
            ax.axhline(s["mean_return"], color=f"C{k + 3}", lw=0.8, ls="--", label=s["policy"])
        ax.set_title(env_id, fontsize=8)
        ax.set_xlabel("training steps", fontsize=7)
        ax.set_ylabel("evaluation return", fontsize=7)
        ax.tick_params(labelsize=6)
        ax.legend(fontsize=5.5, loc="lower right")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def make_results(args: Args) -> str:
    root = Path(args.runs)
    root = root if root.is_absolute() else ROOT / root
    envs = find_runs(root)
    if not envs:
        raise SystemExit(f"no finished runs (model.zip) under {root}")
    ctrls = [c.strip() for c in args.controllers.split(",") if c.strip()]
    out = Path(args.out)
    out = out if out.is_absolute() else ROOT / out
    out.mkdir(parents=True, exist_ok=True)
    parts, data, classical = [], {}, {}
    for env_id in sorted(envs, key=lambda e: (e != "FlexAirship-v0", e)):
        learned = []
        for algo, runs in sorted(envs[env_id].items()):
            evals = [run_eval(r, env_id, args.episodes) for r in runs]
            learned.append(aggregate(algo, runs, evals))
        classical[env_id] = [evaluate.evaluate(c, env_id, args.episodes)[0] for c in ctrls]
        parts.append(table(env_id, learned, classical[env_id]))
        data[env_id] = {"learned": learned, "classical": classical[env_id]}
    text = "\n".join(parts)
    (out / "results.md").write_text(text)
    (out / "results.json").write_text(json.dumps(data, indent=1))
    plot_curves({e: envs[e] for e in data}, classical, out / "learning_curves.png")
    if args.readme:
        readme = Path(args.readme)
        s = readme.read_text()
        if BEGIN not in s or END not in s:
            raise SystemExit(f"{readme} has no {BEGIN} ... {END} markers")
        a, rest = s.split(BEGIN, 1)
        _, b = rest.split(END, 1)
        readme.write_text(a + BEGIN + "\n" + text + END + b)
    return text


def main(argv=None) -> int:
    from _cli import parse_args

    print(make_results(parse_args(Args, argv, __doc__.splitlines()[0])))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
