"""The benchmark's command lines: ``evaluate``, ``train``, ``results``, ``sweep`` and
``headroom``.

    python -m airship_gym.benchmark evaluate --policy pid,lqr --env FlexAirshipGust-v2
    airship-gym evaluate --policy runs/.../model.zip --env FlexAirshipGust-v2 --json
    python scripts/train.py --algo ppo --env FlexAirshipPitch-v2 --seed 0

Each command is an arguments dataclass (one option per field, its docstring the help) and a
``main(argv) -> exit code``; ``scripts/<name>.py`` and ``python -m airship_gym.benchmark
<name>`` call the same ``main``. Input the protocol refuses (an unknown id, a test split in
training, an untrusted pickle, an output folder that cannot be written or would lose a run)
is one line on stderr and exit status 2, before any long work.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass

from airship_gym.benchmark.args import parse_args
from airship_gym.benchmark.training import DEFAULT_ENV, TrainArgs
from airship_gym.benchmark.zoo import InputError

__all__ = ["COMMANDS", "EvaluateArgs", "HeadroomArgs", "ResultsArgs", "SweepArgs",
           "evaluate_main", "headroom_main", "results_main", "sweep_main", "train_main"]


def _about(fn) -> str:
    """The first paragraph of a command's docstring, for its --help."""
    return " ".join(fn.__doc__.split("\n\n")[0].split())


def _guarded(name: str, fn) -> int:
    try:
        return fn()
    except InputError as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 2


# ---------------------------------------------------------------------------------------------
# evaluate

@dataclass
class EvaluateArgs:
    """Options of ``evaluate``."""

    policy: str = "pid"
    """zero, pid, lqr, lqr_flex or the path of a saved SB3 model (.zip); several: comma-separated"""
    env: str = DEFAULT_ENV
    """registered environment id"""
    split: str = "test"
    """episodes of this split: test (published scores) or validation"""
    episodes: int = 20
    """episodes of the split to run (the first ones)"""
    json: bool = False
    """print one JSON object instead of a table"""
    out: str = ""
    """folder for the per-episode CSV, summaries, table and plot (nothing written if empty)"""
    plot_episode: int = 0
    """episode of the split whose time histories are plotted (with --out)"""
    trust_files: bool = False
    """load model zips and their statistics without their run folder's seal (pickles run code
    when loaded)"""


def evaluate_main(argv=None) -> int:
    """Evaluate policies on the episodes of a split: a Markdown table, or ``--json`` (one
    object per policy: ``mean_return``, ``std_return``, ``normalised_score`` (zero-action 0,
    LQR 1 on the same episodes), ``mean_episode_cost`` (``cost_budget`` on a constrained id),
    ``mean_peak_load_ratio``, ``structural_failures`` and the other means; several policies:
    ``{"env", "split", "suite_version", "results": [...]}``)."""
    from airship_gym.benchmark.report import compare, comparison_table
    from airship_gym.benchmark.splits import SUITE_VERSION

    args = parse_args(EvaluateArgs, argv, _about(evaluate_main),
                      prog="evaluate")
    specs = [p.strip() for p in args.policy.split(",") if p.strip()]

    def run() -> int:
        if not specs:
            raise InputError("--policy names no policy")
        try:
            results = compare(specs, args.env, args.episodes, args.out or None,
                              args.plot_episode, args.trust_files, args.split)
        except ValueError as exc:      # a split, episode count or policy name out of range
            if isinstance(exc, InputError):
                raise
            raise InputError(str(exc)) from None
        if args.json:
            print(json.dumps(results[0] if len(results) == 1 else
                             {"env": args.env, "split": args.split,
                              "suite_version": SUITE_VERSION, "results": results}))
        else:
            print(comparison_table(results))
        return 0

    return _guarded("evaluate", run)


# ---------------------------------------------------------------------------------------------
# train

def train_main(argv=None) -> int:
    """Train a learner on an id into a sealed run folder (airship_gym.benchmark.training);
    prints the folder."""
    from airship_gym.benchmark.training import train

    args = parse_args(TrainArgs, argv, _about(train_main), prog="train")

    def run() -> int:
        print(train(args))
        return 0

    return _guarded("train", run)


# ---------------------------------------------------------------------------------------------
# results

@dataclass
class ResultsArgs:
    """Options of ``results``."""

    runs: str = "runs/published"
    """folder of run folders <env>/<algo>_s<seed>/ ('' with --search: the search only)"""
    episodes: int = 20
    """test-split episodes per evaluation"""
    out: str = "docs/results"
    """where results.md, results.json and the figures go"""
    readme: str = ""
    """also put results.md into this Markdown page between the results markers (the published
    page: docs/results.md)"""
    front: str = ""
    """also put the compact table (every reference and learner per task, normalised, with
    wrinkled episodes and episode cost) into this page between the front markers (README.md)"""
    controllers: str = "zero,pid,lqr,lqr_flex"
    """reference controllers in the tables (comma-separated; zero, LQR and PID always)"""
    archive: str = ""
    """also copy every run's raw numbers (no model) to this folder"""
    search: str = ""
    """folder of a Ray Tune search's trials (sweep --search): writes search.md"""
    allow_dirty: bool = False
    """tabulate runs trained from a tree with uncommitted changes"""
    draft: bool = False
    """tabulate rows below the protocol's minimums (seeds per row, test episodes, validation
    episodes per training evaluation), headed as a draft"""


def results_main(argv=None) -> int:
    """Tables (rliable statistics), figures and the archive of the published runs."""
    from airship_gym.benchmark.results import make_results

    args = parse_args(ResultsArgs, argv, _about(results_main), prog="results")

    def run() -> int:
        print(make_results(args))
        return 0

    return _guarded("results", run)


# ---------------------------------------------------------------------------------------------
# sweep

@dataclass
class SweepArgs:
    """Options of ``sweep``."""

    algos: str = "ppo,sac"
    """comma-separated algorithms"""
    envs: str = "FlexAirshipPitch-v2,FlexAirship-v2"
    """comma-separated environment ids"""
    seeds: str = "0,1,2"
    """comma-separated seeds"""
    root: str = "runs/sweep"
    """folder of the run folders"""
    timesteps: int = 0
    """training steps per trial (0: each config's n_timesteps)"""
    n_envs: int = 0
    """airships per trial (0: the config's)"""
    eval_freq: int = 20000
    """environment steps between evaluations"""
    search: str = ""
    """hyperparameter search space, "key=fn(args),..." (Tune sampling functions)"""
    samples: int = 1
    """samples of the search space per grid point"""
    cpus_per_trial: float = 1.0
    """CPUs Ray reserves for each trial"""
    address: str = ""
    """address of an existing Ray cluster (default: start Ray in this process)"""
    max_concurrent: int = 0
    """trials at once (0: as many as the CPUs allow)"""


def sweep_main(argv=None) -> int:
    """Seeds x algorithms x tasks, and hyperparameter searches, on Ray Tune."""
    from airship_gym.benchmark.search import sweep

    args = parse_args(SweepArgs, argv, _about(sweep_main), prog="sweep")

    def run() -> int:
        grid = sweep(args)
        errors = [r.error for r in grid if r.error]
        for r in grid:
            m = r.metrics or {}
            cfg = r.config
            print(f"{cfg['env']:<24} {cfg['algo']:<4} seed {cfg['seed']}  eval_return "
                  f"{m.get('eval_return', float('nan')):.1f}"
                  + (f"  niceness {m['niceness']}" if "niceness" in m else "")
                  + (f"  {cfg['hyperparameters']}" if "hyperparameters" in cfg else ""))
        if errors:
            print(f"{len(errors)} trial(s) failed; first error: {errors[0]}", file=sys.stderr)
            return 1
        return 0

    return _guarded("sweep", run)


# ---------------------------------------------------------------------------------------------
# headroom

@dataclass
class HeadroomArgs:
    """Options of ``headroom``."""

    envs: str = ""
    """comma-separated ids to measure (default: every id of the suite)"""
    split: str = "test"
    """episodes of this split (the published table: test)"""
    episodes: int = 20
    """episodes of the split per reference"""
    out: str = "docs/benchmark/headroom.json"
    """JSON file of the measurements ('' : none); tasks already in it are kept unless measured"""
    readme: str = ""
    """also put the headroom table into this Markdown page between the headroom markers (the
    published page: docs/benchmark.md)"""


HEADROOM_BEGIN, HEADROOM_END = "<!-- headroom:begin -->", "<!-- headroom:end -->"


def headroom_main(argv=None) -> int:
    """Measure the suite's headroom: the six references (zero, PID, LQR, the flexible LQG,
    the constrained MPC and the oracle) on the same episodes, normalised, with the entry rule
    and, on a constrained id, whether its budget binds and is met
    (airship_gym.benchmark.suite). Exit 1 when a measured task fails either."""
    from pathlib import Path

    from airship_gym.benchmark import suite
    from airship_gym.benchmark.results import _into_readme
    from airship_gym.benchmark.runs import check_writable
    from airship_gym.benchmark.splits import SPLITS, SUITE_VERSION
    from airship_gym.benchmark.training import _git_dirty, _git_hash

    args = parse_args(HeadroomArgs, argv, _about(headroom_main), prog="headroom")

    def run() -> int:
        envs = [e.strip() for e in args.envs.split(",") if e.strip()] or list(suite.SUITE)
        unknown = [e for e in envs if e not in suite.SUITE]
        if unknown:
            raise InputError(f"{unknown} not in the suite {list(suite.SUITE)}")
        if args.split not in SPLITS or args.split == "train":
            raise InputError(f"--split must be validation or test, got {args.split!r}")
        out = Path(args.out) if args.out else None
        readme = Path(args.readme) if args.readme else None
        for f in (out, readme):
            if f is not None:
                check_writable(f.parent)
        if readme is not None and HEADROOM_BEGIN not in readme.read_text():
            raise InputError(f"{readme} has no {HEADROOM_BEGIN} ... {HEADROOM_END} markers")
        old = {}
        if out is not None and out.exists():
            data = json.loads(out.read_text())
            if (data.get("split"), data.get("episodes")) == (args.split, args.episodes):
                old = {m["env"]: m for m in data["tasks"]}
        problems = []
        commit, dirty = _git_hash(), _git_dirty()
        for env_id in envs:
            m = suite.measure(env_id, args.split, args.episodes)
            m.update(commit=commit, git_dirty=dirty)     # each task's own provenance
            old[env_id] = m
        tasks = [old[e] for e in suite.SUITE if e in old]
        for m in tasks:
            problems += suite.entry_problems(m)
            if m["cost_budget"] is not None:
                problems += suite.budget_problems(m, m["cost_budget"])
        table = suite.headroom_table(tasks)
        print(table)
        for p in problems:
            print(f"headroom: {p}", file=sys.stderr)
        if out is not None:
            doc = {"suite_version": SUITE_VERSION, "split": args.split,
                   "episodes": args.episodes, "tasks": tasks}
            tmp = out.with_suffix(".tmp")
            tmp.write_text(json.dumps(doc, indent=1) + "\n")
            tmp.replace(out)
        if readme is not None:
            _into_readme(readme, table + "\n", HEADROOM_BEGIN, HEADROOM_END)
        return 1 if problems else 0

    return _guarded("headroom", run)


COMMANDS = {"evaluate": evaluate_main, "train": train_main, "results": results_main,
            "sweep": sweep_main, "headroom": headroom_main}
