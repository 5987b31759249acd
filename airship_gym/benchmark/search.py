"""Seeds x algorithms x tasks (and hyperparameter searches) on Ray Tune, in the run-folder
format of the training (:mod:`airship_gym.benchmark.training`).

    python scripts/sweep.py --algos ppo,sac --envs FlexAirshipPitch-v2,FlexAirship-v2 \\
        --seeds 0,1,2 --root runs/baselines
    python scripts/sweep.py --algos ppo --envs FlexAirshipPitch-v2 --seeds 0 \\
        --search "learning_rate=loguniform(1e-4,1e-3),n_epochs=choice(5,10)" --samples 8
    python scripts/sweep.py ... --address ray://head-node:10001     # an existing cluster

Every trial is one ``training.train`` call with one CPU (``--cpus_per_trial``) and one thread
for torch, numba and BLAS, so trials run side by side without oversubscribing the cores. By
default Ray starts in this process, on this machine; ``--address`` connects to a running Ray
cluster instead (the workers need this repository and its install at the same path). Grid
trials land in ``<root>/<env>/<algo>_s<seed>/``, search trials in
``<root>/<env>/<algo>_s<seed>_t<trial>/`` (their sampled values in config.json); a folder that
already holds a ``model.zip`` is skipped and a grid folder with checkpoints but no
``model.zip`` (a run cut short) is resumed from its latest checkpoint, so a sweep can be
re-run to fill the gaps.
``scripts/results.py --runs <root>`` makes the tables and curves from the folders. Every trial
reports ``eval_return`` (the mean return of each training-time evaluation, on the validation
split: a search never sees a test episode) to Tune; searches rank trials by its last value.

``--search`` takes ``key=fn(args)`` with fn one of Tune's ``uniform``, ``loguniform``,
``choice``, ``randint``, or ``grid`` (Tune's ``grid_search``: every value in turn, so that
``grid`` keys give each combination once, where ``choice`` draws with repeats) (values read as
YAML, split at the commas outside brackets and quotes, as ``train.py --set`` does:
``"policy_kwargs=choice('dict(net_arch=[64, 64])', 'dict(net_arch=[256, 256])')"``; the sampled
values reach ``train.py`` through ``--set``, whose expression strings are parsed, never
evaluated). Ray is the optional ``sweep`` extra: ``pip install 'airship_gym[sweep]'``.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from airship_gym.benchmark import training
from airship_gym.benchmark.zoo import ALGOS, ROOT, ConfigError, InputError, split_top_level

__all__ = ["THREAD_VARS", "parse_search", "run_dir", "sweep", "trial_fn"]

# one thread per trial for every library; set before numba or torch are imported anywhere
THREAD_VARS = {"NUMBA_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
               "MKL_NUM_THREADS": "1"}


_FN = re.compile(r"^(uniform|loguniform|choice|randint|grid)\((.*)\)$")
# a float without a decimal point (1e-4), which PyYAML reads as a string
_EXP = re.compile(r"^[-+]?\d+[eE][-+]?\d+$")


def _value(text: str):
    """One argument of a search function: YAML, and 1e-4 as a float."""
    import yaml

    v = yaml.safe_load(text)
    return float(v) if isinstance(v, str) and _EXP.match(v.strip()) else v


def parse_search(text: str) -> dict:
    """``"lr=loguniform(1e-4,1e-3),n_epochs=choice(5,10)"`` -> Tune sampling objects."""
    import yaml
    from ray import tune

    space = {}
    for item in split_top_level(text):
        if not item.strip():
            continue
        k, sep, v = item.partition("=")
        m = _FN.match(v.strip())
        if not sep or not k.strip() or not m:
            raise ConfigError(f"--search wants key=fn(args) with fn in uniform, loguniform, "
                              f"choice, randint, grid; got {item!r}")
        try:
            vals = [_value(a) for a in split_top_level(m.group(2))]
        except yaml.YAMLError as exc:
            raise ConfigError(f"--search {k.strip()}: {m.group(2)!r} are not YAML values "
                              f"({str(exc).splitlines()[0]})") from None
        if m.group(1) == "grid":            # every value, once per sample
            space[k.strip()] = tune.grid_search(vals)
            continue
        fn = getattr(tune, m.group(1))
        space[k.strip()] = fn(vals) if m.group(1) == "choice" else fn(*vals)
    return space


def _set_value(v) -> str:
    """A sampled value as train.py's --set reads it back (YAML): floats with a decimal point
    (PyYAML reads 1e-05 as a string, 1.0e-05 as a float)."""
    text = repr(v) if isinstance(v, float) else str(v)
    return text.replace("e", ".0e", 1) if isinstance(v, float) and "e" in text \
        and "." not in text else text


def run_dir(root: Path, cfg: dict, trial: str | None) -> Path:
    name = f"{cfg['algo']}_s{cfg['seed']}" + (f"_t{trial}" if trial else "")
    return root / cfg["env"] / name


def trial_fn(cfg: dict) -> None:
    """One Tune trial: train one run into its folder and report the evaluations."""
    for k, v in THREAD_VARS.items():
        os.environ[k] = v
    from ray import tune

    hp = cfg.get("hyperparameters", {})
    trial = tune.get_context().get_trial_id() if hp else None
    out = run_dir(Path(cfg["root"]), cfg, trial)
    if (out / "model.zip").exists():
        tune.report({"eval_return": float("nan"), "skipped": True})
        return
    sets = ",".join(f"{k}={_set_value(v)}" for k, v in hp.items())
    # a folder with checkpoints but no model.zip is a run cut short: continue it
    resume = str(out) if not trial and any(out.glob("checkpoints/model_*_steps.zip")) else ""
    # a folder without a checkpoint holds only a start that failed: it is made again
    args = training.TrainArgs(algo=cfg["algo"], env=cfg["env"], seed=int(cfg["seed"]),
                              timesteps=int(cfg["timesteps"]), n_envs=int(cfg["n_envs"]),
                              eval_freq=int(cfg["eval_freq"]), out="" if resume else str(out),
                              overwrite=not resume and out.exists(), set=sets,
                              resume=resume)
    last = {"eval_return": float("nan")}

    def after_eval(steps, mean_return):
        last["eval_return"] = mean_return
        tune.report({"eval_return": mean_return, "timesteps": steps})

    training.train(args, after_eval=after_eval)
    tune.report({"eval_return": last["eval_return"], "done": True, "niceness": os.nice(0)})


def sweep(args):
    """Run the grid (and search) on Ray Tune (``args``: the options of the sweep command);
    the Tune result grid."""
    for k, v in THREAD_VARS.items():
        os.environ.setdefault(k, v)
    try:
        import ray
        from ray import tune
    except ImportError as exc:
        raise InputError("the sweep needs Ray Tune: pip install 'airship_gym[sweep]'") \
            from exc

    algos = [a.strip() for a in args.algos.split(",") if a.strip()]
    for a in algos:
        if a not in ALGOS:
            raise InputError(f"unknown algorithm {a!r}; known: {ALGOS}")
    envs = [e.strip() for e in args.envs.split(",") if e.strip()]
    import gymnasium as gym

    import airship_gym  # noqa: F401

    for e in envs:
        if e not in gym.registry:
            raise InputError(f"unknown environment id {e!r}")
    seeds = [int(s) for s in args.seeds.split(",") if s.strip()]
    if not (algos and envs and seeds):
        raise InputError("--algos, --envs and --seeds must each name at least one value")
    root = Path(args.root).resolve()
    space = {"algo": tune.grid_search(algos), "env": tune.grid_search(envs),
             "seed": tune.grid_search(seeds), "root": str(root),
             "timesteps": args.timesteps, "n_envs": args.n_envs, "eval_freq": args.eval_freq}
    if args.search:
        space["hyperparameters"] = parse_search(args.search)
    env_vars = dict(THREAD_VARS, PYTHONPATH=os.pathsep.join(
        [str(ROOT), os.environ.get("PYTHONPATH", "")]))
    # Ray starts its workers at nice 15 by default, so beside any other work on the same cores
    # the trials crawl; at 0 they share the cores fairly (in-process Ray; a cluster's nodes
    # take the variable from the environment of their `ray start`)
    os.environ.setdefault("RAY_worker_niceness", "0")
    if args.address:
        ray.init(address=args.address, runtime_env={"env_vars": env_vars})
    else:
        ray.init(num_cpus=os.cpu_count(), include_dashboard=False,
                 runtime_env={"env_vars": env_vars}, log_to_driver=False)
    try:
        tuner = tune.Tuner(
            tune.with_resources(trial_fn, {"cpu": args.cpus_per_trial}),
            param_space=space,
            tune_config=tune.TuneConfig(num_samples=args.samples, metric="eval_return",
                                        mode="max",
                                        max_concurrent_trials=args.max_concurrent or None),
            run_config=tune.RunConfig(name="sweep", storage_path=str(root / "_tune"),
                                      verbose=1))
        return tuner.fit()
    finally:
        ray.shutdown()
