"""The published baseline results: rliable statistics, tables and figures from run folders.

    python scripts/results.py --runs runs/published --episodes 20 --out docs/results \
        --readme docs/results.md
    python scripts/results.py --runs docs/results/runs ...   # the archived numbers, no models

Reads every run folder ``<runs>/<env>/<algo>_s<seed>/`` (a training run or a search trial),
evaluates its final ``model.zip`` on the first ``--episodes`` episodes of the *test* split
(:func:`airship_gym.benchmark.episodes.evaluate`; cached per run in
``suite_eval_v<version>_<episodes>.json``; a folder with that cache and no model, as in the
archive, is read from the cache), evaluates the classical controllers (zero, PID, LQR on the
rigid and on the flexible model) on the same episodes, and writes to ``--out``:

* ``results.md``: per task, the normalised score of every learner (zero-action = 0, LQR = 1
  on the same episodes, per training seed) as the interquartile mean over the seeds with a
  stratified-bootstrap 95 % confidence interval (rliable, Agarwal et al. 2021), the
  probability of improvement over PID, the per-seed scores, the suite metrics, and the
  compute (samples and wall-clock per run, the machine: each host with its seeds and its
  own wall-clock when the seeds ran on several); on the constrained ids also the
  episode cost against the budget, per seed. Classical rows: their suite means.
* ``results.json``: every number of the tables, per run and per controller.
* ``performance_profiles.png``: rliable's performance profiles (fraction of runs above each
  normalised score) per task, with 95 % bands.
* ``learning_curves.png``: mean evaluation return against training steps, mean and min-max
  band over the seeds, per task and algorithm, with the classical controllers' suite means as
  horizontal lines.
A run trained from a tree with uncommitted changes (``meta.json``: ``git_dirty``) is refused
unless ``allow_dirty``: a published row comes from a commit anyone can check out. A row below
the protocol's minimums (:mod:`airship_gym.benchmark.splits`: 10 seeds for the PPO class, 5
for off-policy learners, 20 test episodes per seed, 5 validation episodes per training-time
evaluation) is refused unless ``draft``, which tabulates it under a heading that names it.

* ``runs/<env>/<algo>_s<seed>/`` (with ``--archive``): the raw per-seed numbers of every run
  (``meta.json``, ``config.json``, the suite evaluation, the evaluation log as JSON), from
  which this script reproduces everything above without the models, and the final weights
  with their normalisation statistics (``model.zip``, ``vecnormalize.json``), from which
  ``evaluate`` re-scores the row (the archive is not a sealed run folder: its model loads
  without unpickling anything, its pickled entries rebuilt from ``config.json``).

``--readme docs/results.md`` replaces the part of that page between ``<!-- results:begin -->``
and ``<!-- results:end -->`` with ``results.md``, so the published table is never typed by
hand.

``--search runs/search16`` tabulates a Ray Tune search (``sweep.py --search``: trial
folders ``<env>/<algo>_s<seed>_t<trial>/``) into ``search.md``: every trial's sampled values,
the last validation return Tune ranked it by and its normalised score on the
``--episodes`` test episodes, best first, with the compute; with ``--readme``, between
``<!-- search:begin -->`` and ``<!-- search:end -->``; with ``--archive``, the trials' raw
numbers go to ``<archive>/../search/``. ``--runs ""`` skips the main tables.
"""

from __future__ import annotations

import contextlib
import json
import warnings
from pathlib import Path

import numpy as np

from airship_gym.benchmark.episodes import evaluate
from airship_gym.benchmark.report import TABLE_COLUMNS
from airship_gym.benchmark.scores import normalised, table_score
from airship_gym.benchmark.splits import (
    MIN_TEST_EPISODES,
    MIN_VALIDATION_EPISODES,
    SUITE_VERSION,
    min_seeds,
)
from airship_gym.benchmark.zoo import InputError, split_top_level
from airship_gym.numerics import mode as numerics_mode

__all__ = ["BEGIN", "END", "FRONT_BEGIN", "FRONT_END", "SEARCH_BEGIN", "SEARCH_END",
           "aggregate", "common_grid", "find_runs", "first_above", "front_table",
           "learning_curve", "make_results", "profile_figure", "protocol_problems",
           "rliable_stats", "search_table", "suite_aggregate", "suite_table"]

BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"
FRONT_BEGIN, FRONT_END = "<!-- front:begin -->", "<!-- front:end -->"   # the README's table
SEARCH_BEGIN, SEARCH_END = "<!-- search:begin -->", "<!-- search:end -->"


def _summary(policy: str, env_id: str, episodes: int) -> dict:
    """A policy's test-split summary with its normalised score."""
    t = evaluate(policy, env_id, "test", episodes)
    return dict(t.summary(), normalised_score=table_score(t))


def _cache(run: Path, episodes: int) -> Path:
    return run / f"suite_eval_v{SUITE_VERSION}_{episodes}.json"


def find_runs(root: Path, episodes: int) -> dict:
    """{env: {algo: [run folder, ...]}} of the finished runs under root: a ``model.zip``, or
    (archived) a suite evaluation of ``episodes`` episodes beside the ``meta.json``."""
    out: dict = {}
    for meta in sorted(root.glob("*/*/meta.json")):
        run = meta.parent
        if not ((run / "model.zip").exists() or _cache(run, episodes).exists()):
            continue
        algo = run.name.split("_s")[0]
        out.setdefault(run.parent.name, {}).setdefault(algo, []).append(run)
    return out


def run_eval(run: Path, env_id: str, episodes: int) -> dict:
    """Suite summary of a run's final model (cached in the run folder; an archived run has
    only the cache)."""
    cache = _cache(run, episodes)
    model = run / "model.zip"
    if cache.exists() and (not model.exists() or cache.stat().st_mtime >= model.stat().st_mtime):
        try:
            cached = json.loads(cache.read_text())
            cached["mean_return"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            if not model.exists():
                raise ValueError(f"{cache}: unreadable ({exc}) and no model.zip beside it "
                                 "to score again") from None
            warnings.warn(f"{cache}: unreadable ({exc}); scoring the run again", stacklevel=2)
        else:
            # a score made in native numerics on an AVX-512 CPU is not the tables' bits
            # (airship_gym.numerics): scored again where this process is portable
            native = str(cached.get("numerics", "portable")).startswith("native")
            if not (native and model.exists() and numerics_mode() == "portable"):
                return cached
    s = _summary(str(model), env_id, episodes)
    tmp = cache.with_name(cache.name + ".tmp")
    tmp.write_text(json.dumps(s, indent=1))
    tmp.replace(cache)
    return s


def learning_curve(run: Path):
    """(timesteps, mean evaluation return) of a run's EvalCallback log (``eval/
    evaluations.npz``, or the archive's ``evaluations.json``), or None."""
    f = run / "eval" / "evaluations.npz"
    if f.exists():
        z = np.load(f)
        return z["timesteps"], z["results"].mean(axis=1)
    j = run / "evaluations.json"
    if j.exists():
        d = json.loads(j.read_text())
        return np.array(d["timesteps"]), np.array(d["mean_return"])
    return None


ARCHIVED = ("meta.json", "config.json")
# the final weights and their normalisation statistics (JSON, no pickle): what the
# evaluation loads, so that an archived row can be re-scored (a few hundred kB per run)
ARCHIVED_WEIGHTS = ("model.zip", "vecnormalize.json")


def archive_run(run: Path, dest: Path, episodes: int) -> None:
    """Copy a run's raw numbers, its final weights and their statistics (no pickle file) to
    ``dest`` (module docstring); the suite evaluation last, so that it is newer than the
    model it scores."""
    dest.mkdir(parents=True, exist_ok=True)
    if run.resolve() == dest.resolve():
        return
    for name in ARCHIVED_WEIGHTS:
        if (run / name).exists():
            (dest / name).write_bytes((run / name).read_bytes())
    for name in ARCHIVED + (_cache(run, episodes).name,):
        if (run / name).exists():
            (dest / name).write_text((run / name).read_text())
    c = learning_curve(run)
    if c is not None:
        (dest / "evaluations.json").write_text(json.dumps(
            {"timesteps": [int(t) for t in c[0]], "mean_return": [float(r) for r in c[1]]}))


def _metric_keys(summaries):
    return [k for k, *_ in TABLE_COLUMNS if all(k in s for s in summaries)]


def _machine(meta: dict) -> str:
    """A run's host as train.py recorded it: CPU model, architecture, cores, threads."""
    th = meta.get("threads", {})
    return (f"{meta.get('cpu') or 'CPU model not recorded'} ({meta.get('machine', '')}, "
            f"threads torch {th.get('torch', '?')}, numba {th.get('numba', '?')})")


def _minutes(metas: list[dict]) -> float:
    secs = [m["train_seconds"] for m in metas if "train_seconds" in m]
    return float(np.mean(secs) / 60.0) if secs else float("nan")


def _eval_episodes(run: Path) -> int:
    """Episodes per training-time evaluation of a run (its config.json's arguments)."""
    try:
        return int(json.loads((run / "config.json").read_text())["args"]["eval_episodes"])
    except (OSError, ValueError, KeyError, TypeError):
        return 0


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
    row["train_minutes"] = _minutes(metas)
    # the machine of every seed: a row whose seeds ran on different hosts says so, with the
    # wall-clock on each (the minutes of one host do not carry to another)
    hosts: dict = {}
    for m in metas:
        hosts.setdefault(_machine(m), []).append(m)
    row["machine"] = "; ".join(hosts)
    each = "; ".join(f"{_minutes(ms):.1f} min on {h} for seed{'s' if len(ms) > 1 else ''} "
                     + ", ".join(str(m.get("seed")) for m in ms) for h, ms in hosts.items())
    row["compute"] = f"{row['train_minutes']:.1f} min wall-clock per run " + (
        f"on {row['machine']}" if len(hosts) == 1 else f"({each})")
    row["git"] = sorted({m.get("git", "")[:10] for m in metas})
    row["eval_episodes"] = sorted({_eval_episodes(r) for r in runs})[0]
    row["per_seed"] = [{"run": r.name, "seed": m.get("seed"), **e}
                       for r, m, e in zip(runs, metas, evals, strict=True)]
    return row


def common_grid(curves: list) -> tuple[np.ndarray, np.ndarray]:
    """The runs' learning curves on one grid of steps, (steps, returns per run): the steps of
    the run with the most evaluations within the range every run covers, each curve linearly
    interpolated onto them. Runs on the same grid are taken as they are (cut to the
    shortest); a run resumed by an older train.py evaluated on other steps."""
    lo = max(float(c[0][0]) for c in curves)
    hi = min(float(c[0][-1]) for c in curves)
    t = max((c[0] for c in curves), key=len)
    t = t[(t >= lo) & (t <= hi)]
    return t, np.array([np.interp(t, c[0], c[1]) for c in curves])


def first_above(curves: list, level: float) -> int | None:
    """The first evaluation step at which the mean over the runs' learning curves exceeds
    ``level`` (None if it never does; on ``common_grid``)."""
    curves = [c for c in curves if c is not None and len(c[0])]
    if not curves:
        return None
    t, Y = common_grid(curves)
    above = np.flatnonzero(Y.mean(axis=0) > level)
    return int(t[above[0]]) if above.size else None


BOOTSTRAP_REPS = 20000      # stratified-bootstrap resamples (rliable recommends >= 2000)
CI = 0.95


@contextlib.contextmanager
def _global_rng_seeded_0():
    """numpy's global generator seeded 0 inside, restored after. rliable's bootstraps
    (``StratifiedBootstrap`` of the intervals, the performance profiles' bands) draw with
    ``np.random`` (rliable 1.2), not with the ``random_state`` they are given, so that
    argument alone repeats nothing."""
    saved = np.random.get_state()
    np.random.seed(0)
    try:
        yield
    finally:
        np.random.set_state(saved)


def _iqm_intervals(mats: dict[str, np.ndarray]) -> tuple[dict, dict]:
    """rliable's IQM and stratified-bootstrap CI of each (runs, tasks) matrix, each from
    numpy's global generator seeded 0: a row's interval is the same in every run and depends
    on its own scores only, not on which other rows are tabulated."""
    from rliable import library as rly
    from rliable import metrics

    point, ci = {}, {}
    for a, m in mats.items():
        with _global_rng_seeded_0():
            p, c = rly.get_interval_estimates(
                {a: m}, lambda x: np.array([metrics.aggregate_iqm(x)]), reps=BOOTSTRAP_REPS,
                confidence_interval_size=CI)
        point[a], ci[a] = p[a], c[a]
    return point, ci


def rliable_stats(scores: dict[str, np.ndarray], pid: float) -> dict:
    """Per algorithm, from its (n_seeds,) normalised scores on one task: the IQM with its
    stratified-bootstrap 95 % CI, and the probability of improvement over PID (PID's suite
    score as its one run; P(X > Y) by the Mann-Whitney statistic, ties counted 1/2)."""
    from rliable import metrics

    mats = {a: np.asarray(v, float).reshape(-1, 1) for a, v in scores.items()}
    point, ci = _iqm_intervals(mats)
    out = {}
    for a, m in mats.items():
        poi = metrics.probability_of_improvement(m, np.array([[pid]]))
        out[a] = {"iqm": float(point[a][0]), "ci_low": float(ci[a][0, 0]),
                  "ci_high": float(ci[a][1, 0]), "p_improve_over_pid": float(poi),
                  "n_seeds": int(m.shape[0])}
    return out


def suite_aggregate(profiles: dict, reference: dict) -> dict:
    """The aggregate over the suite's tasks (rliable, Agarwal et al. 2021): per algorithm
    run on every suite task in ``profiles`` (env -> {algo: normalised scores per seed}), the
    IQM over tasks x seeds with its stratified-bootstrap 95 % CI (the first n seeds of each
    task, n the fewest any task has) and the probability of improvement over ``reference``
    (env -> the normalised score of one reference policy, e.g. the MPC). {} when no
    algorithm ran on every suite task present."""
    from rliable import metrics

    from airship_gym.benchmark.suite import SUITE

    tasks = [e for e in SUITE if e in profiles]
    if not tasks:
        return {}
    algos = [a for a in profiles[tasks[0]] if all(a in profiles[e] for e in tasks)]
    mats = {}
    for a in algos:
        n = min(len(profiles[e][a]) for e in tasks)
        mats[a] = np.stack([np.asarray(profiles[e][a][:n], float) for e in tasks], axis=1)
    if not mats:
        return {}
    point, ci = _iqm_intervals(mats)
    ref = np.array([[reference[e] for e in tasks]])
    return {a: {"iqm": float(point[a][0]), "ci_low": float(ci[a][0, 0]),
                "ci_high": float(ci[a][1, 0]),
                "p_improve_over_reference": float(metrics.probability_of_improvement(m, ref)),
                "tasks": tasks, "n_seeds": int(m.shape[0])} for a, m in mats.items()}


def suite_table(agg: dict, reference: str) -> str:
    """The Markdown of :func:`suite_aggregate`."""
    lines = ["**The suite** (normalised score over tasks x seeds: IQM and its 95 % "
             f"stratified-bootstrap CI; P(> {reference.upper()}): the probability that a "
             f"run scores above the {reference.upper()} on a task, averaged over the tasks)",
             "", f"| learner | IQM [95 % CI] | P(> {reference.upper()}) | tasks x seeds |",
             "|---|---|---|---|"]
    for a, st in agg.items():
        lines.append(f"| {a.upper()} | {st['iqm']:.2f} [{st['ci_low']:.2f}, "
                     f"{st['ci_high']:.2f}] | {st['p_improve_over_reference']:.2f} | "
                     f"{len(st['tasks'])} x {st['n_seeds']} |")
    return "\n".join(lines) + "\n"


LEARNER_NAMES = {"ppo": "PPO", "ppo_res": "PPO as a residual on the LQR",
                 "ppo_lag": "PPO-Lagrangian", "sac": "SAC", "tqc": "TQC", "crossq": "CrossQ"}
REFERENCE_NAMES = {"zero": "zero-action", "pid": "PID", "lqr": "LQR (rigid design)",
                   "lqr_flex": "LQG (flexible design)", "mpc": "MPC (load-constrained)",
                   "oracle": "oracle (upper reference)"}


def front_table(data: dict) -> str:
    """The front page's table from ``results.json`` (``data``): per task, every reference and
    every learner on the normalised scale (a learner: IQM [95 % CI] over its seeds), the
    wrinkled episodes and the mean episode cost (a constrained task: how many seeds or
    references are within the budget); the suite aggregate last."""
    lines = ["| task | policy | normalised | wrinkled episodes | episode cost |",
             "|---|---|---|---|---|"]
    for env_id, d in data.items():
        if env_id in ("suite", "draft"):
            continue
        budget = d["classical"][0].get("cost_budget")
        for row in d["learned"]:
            st = d["rliable"][row["algo"]]
            name = (f"{LEARNER_NAMES.get(row['algo'], row['algo'].upper())} ({row['seeds']} "
                    f"seeds x {row['timesteps']:,} steps)")
            costs = [e["mean_episode_cost"] for e in row["per_seed"]]
            cost = f"{np.mean(costs):.3f}" + (
                f" ({sum(c <= budget for c in costs)} of {len(costs)} seeds within "
                f"{budget:g})" if budget is not None else "")
            lines.append(f"| `{env_id}` | {name} | {st['iqm']:.2f} [{st['ci_low']:.2f}, "
                         f"{st['ci_high']:.2f}] | {row['structural_failures']} of "
                         f"{row['episodes'] * row['seeds']} | {cost} |")
        for c in d["classical"]:
            name = REFERENCE_NAMES.get(c["policy"], c["policy"])
            cost = f"{c['mean_episode_cost']:.3f}" + (
                (" (within)" if c["mean_episode_cost"] <= budget else " (over)")
                if budget is not None else "")
            lines.append(f"| `{env_id}` | {name} | {c['normalised_score']:.2f} | "
                         f"{c['structural_failures']} of {c['episodes']} | {cost} |")
    for algo, st in data.get("suite", {}).items():
        lines.append(f"| the suite | {LEARNER_NAMES.get(algo, algo.upper())} over "
                     f"{len(st['tasks'])} tasks x {st['n_seeds']} seeds | {st['iqm']:.2f} "
                     f"[{st['ci_low']:.2f}, {st['ci_high']:.2f}] | | |")
    return "\n".join(lines) + "\n"


def plot_profiles(profiles: dict, path: Path) -> Path | None:
    """rliable performance profiles per task (``profiles``: env -> {algo: scores})."""
    import matplotlib.pyplot as plt

    fig = profile_figure(profiles)
    if fig is None:
        return None
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def profile_figure(profiles: dict):
    """The figure of :func:`plot_profiles` (None without scores): one axis per task, a line
    and a 95 % band per learner, the legend naming each line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from rliable import library as rly
    from rliable import plot_utils

    ids = [e for e in profiles if profiles[e]]
    if not ids:
        return None
    fig, axes = plt.subplots(1, len(ids), figsize=(4.6 * len(ids), 3.4), squeeze=False)
    for ax, env_id in zip(axes[0], ids, strict=True):
        mats = {a.upper(): np.asarray(v, float).reshape(-1, 1)
                for a, v in sorted(profiles[env_id].items())}
        hi = max(1.5, max(float(m.max()) for m in mats.values()) + 0.1)
        lo = min(0.0, min(float(m.min()) for m in mats.values()) - 0.1)
        tau = np.linspace(lo, hi, 121)
        with _global_rng_seeded_0():
            prof, prof_ci = rly.create_performance_profile(mats, tau, reps=2000)
        plot_utils.plot_performance_profiles(
            prof, tau, performance_profile_cis=prof_ci, ax=ax,
            colors=dict(zip(mats, [f"C{i}" for i in range(len(mats))], strict=True)),
            xlabel="normalised score (zero-action 0, LQR 1)", ylabel="fraction of runs > score",
            labelsize="small", ticklabelsize="small")
        ax.axvline(1.0, color="k", lw=0.8, ls="--")
        ax.set_title(env_id, fontsize=9)
        # the labelled lines only: a list of names would be matched to the artists in drawing
        # order (line, band, line, ...) and name the bands
        ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    return fig


def table(env_id: str, learned: list[dict], classical: list[dict], stats: dict) -> str:
    """One task's Markdown: the rliable row per learner, the classical rows, the compute."""
    episodes = classical[0]["episodes"]
    from airship_gym.benchmark.suite import SUITE

    safe = any("cost_budget" in c for c in classical)
    budget = classical[0].get("cost_budget")
    cost = safe or env_id in SUITE          # a suite task shows the cost without a budget
    head = (f"**{env_id}** ({episodes} test episodes, suite v{SUITE_VERSION}; "
            "normalised score: zero-action 0, LQR 1" +
            (f"; episode cost budget {budget:g}" if safe else "") + ")")
    cols = ["policy", "normalised: IQM [95 % CI]", "P(> PID)", "per seed", "return",
            "peak M/M_w", "wrinkled"] + (["episode cost"] if cost else []) + ["effort"]
    lines = [head, "", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for row in learned:
        st = stats[row["algo"]]
        per = ", ".join(f"{e['normalised_score']:.2f}" for e in row["per_seed"])
        cells = [row["policy"], f"{st['iqm']:.2f} [{st['ci_low']:.2f}, {st['ci_high']:.2f}]",
                 f"{st['p_improve_over_pid']:.2f}", per,
                 f"{row['mean_return']:.1f} ± {row['std_return']:.1f}",
                 f"{row['mean_peak_load_ratio']:.3f}", f"{row['structural_failures']:d}"]
        if safe:
            costs = [e["mean_episode_cost"] for e in row["per_seed"]]
            within = sum(c <= budget for c in costs)
            cells.append(f"{np.mean(costs):.3f} (per seed {', '.join(f'{c:.2f}' for c in costs)};"
                         f" {within}/{len(costs)} within)")
        elif cost:
            cells.append(f"{np.mean([e['mean_episode_cost'] for e in row['per_seed']]):.3f}")
        cells.append(f"{row['mean_control_effort']:.3f}")
        lines.append("| " + " | ".join(cells) + " |")
    for c in classical:
        label = c["policy"] + (" (upper reference)" if c["policy"] == "oracle" else "")
        cells = [label, f"{c['normalised_score']:.2f}", "", "",
                 f"{c['mean_return']:.1f} ± {c['std_return']:.1f}",
                 f"{c['mean_peak_load_ratio']:.3f}", f"{c['structural_failures']:d}"]
        if cost:
            cells.append(f"{c['mean_episode_cost']:.3f}")
        cells.append(f"{c['mean_control_effort']:.3f}")
        lines.append("| " + " | ".join(cells) + " |")
    notes = [f"{row['policy']}: {row['timesteps']:,} training steps per seed, "
             f"{row['compute']}; "
             + (f"mean evaluation return over the seeds first above zero-action's at "
                f"{row['beats_zero_at']:,} steps" if row.get("beats_zero_at") is not None
                else "mean evaluation return never above zero-action's")
             + f" (training-time evaluation, {row['eval_episodes']} episodes each)"
             for row in learned]
    return "\n".join(lines) + "\n\n" + "\n".join(f"- {n}" for n in notes) + "\n"


def plot_curves(envs: dict, classical: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ids = list(envs)
    fig, axes = plt.subplots(1, len(ids), figsize=(4.6 * len(ids), 3.4), squeeze=False)
    for ax, env_id in zip(axes[0], ids, strict=True):
        for j, (algo, runs) in enumerate(sorted(envs[env_id].items())):
            curves = [c for c in (learning_curve(r) for r in runs)
                      if c is not None and len(c[0])]
            if not curves:
                continue
            t, Y = common_grid(curves)
            ax.plot(t, Y.mean(axis=0), color=f"C{j}", lw=1.2,
                    label=f"{algo.upper()} (mean of {len(curves)})")
            ax.fill_between(t, Y.min(axis=0), Y.max(axis=0), color=f"C{j}", alpha=0.25,
                            lw=0)
        for k, s in enumerate(classical.get(env_id, [])):
            ax.axhline(s["mean_return"], color=f"C{k + 3}", lw=0.8, ls="--", label=s["policy"])
        ax.set_title(env_id, fontsize=9)
        ax.set_xlabel("training steps", fontsize=8)
        ax.set_ylabel("evaluation return", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=6.5, loc="lower right")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _sampled(run: Path) -> dict[str, str]:
    """The values a search trial was given (its ``--set``, in config.json), as written."""
    text = json.loads((run / "config.json").read_text())["args"].get("set", "")
    return dict(item.partition("=")[::2] for item in split_top_level(text)) if text else {}


def search_table(root: Path, episodes: int, archive: str = "") -> str:
    """Markdown of the search trials under ``root`` (module docstring), per task best first
    by the normalised suite score."""
    trials: dict = {}
    for meta in sorted(root.glob("*/*_t*/meta.json")):
        run = meta.parent
        if (run / "model.zip").exists() or _cache(run, episodes).exists():
            trials.setdefault(run.parent.name, []).append(run)
    if not trials:
        raise InputError(f"no finished search trials (<env>/<algo>_s<seed>_t<trial>/) "
                         f"under {root}")
    parts = []
    for env_id, runs in sorted(trials.items()):
        ref = {c: evaluate(c, env_id, "test", episodes).returns().mean()
               for c in ("zero", "lqr")}
        rows = []
        for r in runs:
            e = run_eval(r, env_id, episodes)
            meta = json.loads((r / "meta.json").read_text())
            curve = learning_curve(r)
            rows.append({"run": r.name, "sampled": _sampled(r),
                         "last_eval": float(curve[1][-1]) if curve is not None else
                         float("nan"), "score": normalised(e["mean_return"], ref),
                         "return": e["mean_return"], "wrinkled": e["structural_failures"],
                         "steps": int(meta.get("timesteps", 0)),
                         "minutes": meta.get("train_seconds", float("nan")) / 60.0,
                         "cpu": meta.get("cpu", "CPU model not recorded")})
            if archive:
                archive_run(r, Path(archive).parent / "search" / env_id / r.name, episodes)
        rows.sort(key=lambda x: -x["score"])
        keys = sorted({k for row in rows for k in row["sampled"]})
        cols = ["rank", *keys, "last eval return (3 ep., Tune's metric)",
                f"normalised ({episodes} test ep.)", "return", "wrinkled", "trial"]
        steps = sorted({row["steps"] for row in rows})
        lines = [f"**{env_id}**: {len(rows)} trials, "
                 + (f"{steps[0]:,}" if len(steps) == 1 else f"{steps[0]:,}-{steps[-1]:,}")
                 + " steps each "
                 f"(zero-action {ref['zero']:.1f}, LQR {ref['lqr']:.1f} on the same "
                 "episodes)", "", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
        for i, row in enumerate(rows, 1):
            cells = [str(i), *(f"`{row['sampled'].get(k, '')}`" for k in keys),
                     f"{row['last_eval']:.1f}", f"{row['score']:.2f}", f"{row['return']:.1f}",
                     f"{row['wrinkled']:d}", row["run"].rsplit("_t", 1)[1]]
            lines.append("| " + " | ".join(cells) + " |")
        minutes = [row["minutes"] for row in rows]
        lines += ["", f"- Compute: {sum(minutes):.0f} min of training in all "
                      f"({np.median(minutes):.1f} min per trial, median; two trials at once) "
                      f"on {rows[0]['cpu']}."]
        parts.append("\n".join(lines) + "\n")
    return "\n".join(parts)


def _into_readme(readme: Path, text: str, begin: str, end: str) -> None:
    """Replace the part of ``readme`` between the ``begin`` and ``end`` markers by ``text``."""
    s = readme.read_text()
    if begin not in s or end not in s:
        raise InputError(f"{readme} has no {begin} ... {end} markers")
    a, rest = s.split(begin, 1)
    _, b = rest.split(end, 1)
    readme.write_text(a + begin + "\n" + text + end + b)


def _refuse_dirty(envs: dict) -> None:
    """InputError naming the runs trained from a tree with uncommitted changes."""
    dirty = [str(r) for algos in envs.values() for runs in algos.values() for r in runs
             if json.loads((r / "meta.json").read_text()).get("git_dirty")]
    if dirty:
        raise InputError(f"{len(dirty)} run(s) were trained from a tree with uncommitted "
                         f"changes (meta.json git_dirty), e.g. {dirty[0]}: a published row "
                         "comes from a commit; pass --allow_dirty to tabulate them anyway")


def protocol_problems(envs: dict, episodes: int) -> list[str]:
    """What keeps the rows of ``envs`` ({env: {algo: [run, ...]}}) scored on ``episodes`` test
    episodes from being published (the protocol's minimums, module docstring); [] when
    nothing does."""
    out = []
    if episodes < MIN_TEST_EPISODES:
        out.append(f"{episodes} test episodes per seed (the protocol asks "
                   f"{MIN_TEST_EPISODES})")
    for env_id, algos in sorted(envs.items()):
        for algo, runs in sorted(algos.items()):
            need = min_seeds(algo)
            if len(runs) < need:
                out.append(f"{env_id} {algo}: {len(runs)} seed{'s' if len(runs) != 1 else ''} "
                           f"(the protocol asks {need})")
            few = [r.name for r in runs if _eval_episodes(r) < MIN_VALIDATION_EPISODES]
            if few:
                out.append(f"{env_id} {algo}: fewer than {MIN_VALIDATION_EPISODES} validation "
                           f"episodes per training evaluation in {', '.join(few)}")
    return out


def make_results(args) -> str:
    """The tables, figures and archive of the module docstring from ``args`` (the options
    of the results command)."""
    out = Path(args.out)
    done = ""
    pages = [(args.readme, SEARCH_BEGIN, SEARCH_END)] if args.search else []
    if args.runs:
        pages += [(args.readme, BEGIN, END), (args.front, FRONT_BEGIN, FRONT_END)]
    for page, begin, end in pages:          # before any work: a page it cannot fill
        if page and (not Path(page).is_file() or begin not in Path(page).read_text()
                     or end not in Path(page).read_text()):
            raise InputError(f"{page} is not a page with the {begin} ... {end} markers")
    if args.search:
        search = Path(args.search)
        done = search_table(search, args.episodes, args.archive)
        out.mkdir(parents=True, exist_ok=True)
        (out / "search.md").write_text(done)
        if args.readme:
            _into_readme(Path(args.readme), done, SEARCH_BEGIN, SEARCH_END)
        if not args.runs:
            return done
    root = Path(args.runs)
    envs = find_runs(root, args.episodes)
    if not envs:
        raise InputError(f"no finished runs (model.zip or a suite evaluation) under {root}")
    if not args.allow_dirty:
        _refuse_dirty(envs)
    under = protocol_problems(envs, args.episodes)
    if under and not args.draft:
        raise InputError("rows below the protocol's minimums: " + "; ".join(under)
                         + "; pass --draft to tabulate them as a draft")
    ctrls = [c.strip() for c in args.controllers.split(",") if c.strip()]
    for needed in ("zero", "lqr", "pid"):
        if needed not in ctrls:
            ctrls.append(needed)          # the score's 0 and 1, and the PID comparison
    from airship_gym.benchmark.suite import REFERENCES, SUITE
    out.mkdir(parents=True, exist_ok=True)
    parts, data, classical, profiles = [], {}, {}, {}
    for env_id in sorted(envs, key=lambda e: ("Safe" in e, "Gust" not in e, e)):
        # a suite task's table shows all six references (the MPC and the oracle too)
        names = ctrls + [c for c in REFERENCES if env_id in SUITE and c not in ctrls]
        classical[env_id] = [_summary(c, env_id, args.episodes) for c in names]
        ref = {c["policy"]: c["mean_return"] for c in classical[env_id]}
        learned, scores = [], {}
        for algo, runs in sorted(envs[env_id].items()):
            evals = [run_eval(r, env_id, args.episodes) for r in runs]
            for e in evals:
                e["normalised_score"] = normalised(e["mean_return"], ref)
            row = aggregate(algo, runs, evals)
            row["algo"] = algo
            row["beats_zero_at"] = first_above([learning_curve(r) for r in runs],
                                               ref["zero"])
            learned.append(row)
            scores[algo] = [e["normalised_score"] for e in evals]
            if args.archive:
                for r in runs:
                    archive_run(r, Path(args.archive) / env_id / r.name, args.episodes)
        pid = normalised(ref["pid"], ref)
        stats = rliable_stats(scores, pid)
        profiles[env_id] = scores
        parts.append(table(env_id, learned, classical[env_id], stats))
        data[env_id] = {"learned": learned, "classical": classical[env_id], "rliable": stats,
                        "normalisation": {"zero": ref["zero"], "lqr": ref["lqr"]}}
    mpc = {e: c["normalised_score"] for e, cs in classical.items() for c in cs
           if c["policy"] == "mpc" and e in SUITE}
    agg = suite_aggregate(profiles, mpc) if mpc else {}
    if agg:
        data["suite"] = agg
        parts.insert(0, suite_table(agg, "mpc"))
    text = ("Normalised score per training seed = (R - R_zero) / (R_LQR - R_zero) on the same "
            "test episodes; IQM and its 95 % stratified-bootstrap CI over the seeds "
            f"(rliable, {BOOTSTRAP_REPS} resamples); P(> PID): the probability that a seed "
            "scores above PID (Mann-Whitney). Figures: `docs/results/performance_profiles.png`, "
            "`docs/results/learning_curves.png`; raw per-seed numbers: "
            "`docs/results/runs/`.\n\n" + "\n".join(parts))
    if under:
        text = ("**Draft, not for publication: below the protocol's minimums: "
                + "; ".join(under) + ".**\n\n" + text)
        data["draft"] = under
    (out / "results.md").write_text(text)
    (out / "results.json").write_text(json.dumps(data, indent=1))
    plot_curves({e: envs[e] for e in data if e in envs}, classical, out / "learning_curves.png")
    plot_profiles(profiles, out / "performance_profiles.png")
    if args.readme:
        _into_readme(Path(args.readme), text, BEGIN, END)
    if args.front:
        _into_readme(Path(args.front), front_table(data), FRONT_BEGIN, FRONT_END)
    return done + text
