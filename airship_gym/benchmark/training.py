"""Training on the protocol: a Stable-Baselines3 learner (PPO, SAC; TQC and CrossQ of
sb3-contrib; PPO-Lagrangian of ``agents/lagrangian.py``) on the native vector env, evaluated
during training on the *validation* split only, into a sealed run folder.

* **Backends.** ``--backend sbx`` trains sbx's PPO, SAC, TQC or CrossQ (SB3's JAX port, on
  SB3's base classes: the same callbacks, checkpoints, replay buffers and run folder) with
  the same config; torch activation classes of ``policy_kwargs`` become the flax functions
  of the same name, and XLA gets one thread as torch does (``XLA_FLAGS``, unless set). sbx
  pickles its flax policy inside the model zip, so its models load only through the run's
  seal (or ``--trust_files``); the folder is ``<algo>_jax_s<seed>_<time>``, a row of its own.

* **Seeds.** Airship ``i`` of the training vector env is reset with ``seed + i``, all in the
  train split (:func:`airship_gym.benchmark.splits.check_training_seeds` refuses a seed
  whose airships would reach the validation or test split). The training-time evaluation
  flies the first ``eval_episodes`` validation episodes, the same ones at every evaluation,
  so the best model is chosen on like-for-like flights and never on a test episode.
* **Hyperparameters** come from ``configs/train/<algo>.yml`` (rl-baselines3-zoo format,
  keyed by env id) or ``--config``, with ``--set`` overrides (:mod:`airship_gym.benchmark.zoo`:
  parsed, never evaluated). The envs and the learner are built, and so every value checked,
  before the run folder is made; SB3's own complaint about a value comes back as one line.
* **The run folder** (``runs/<env>/<algo>_s<seed>_<time>/`` or ``--out``; an existing one
  is refused unless ``--resume`` or ``--overwrite``) holds ``config.json`` (the resolved
  hyperparameters and arguments), ``airship.toml`` (the airship file), ``meta.json`` (git
  commit and whether the tree was clean, seed, command line, versions, host), ``model.zip``,
  ``vecnormalize.pkl`` (and its statistics as ``vecnormalize.json``, which the evaluation
  reads without unpickling), ``checkpoints/`` (with the statistics of each, the off-policy
  learners' latest replay buffer and PPO-Lagrangian's multiplier), ``eval/`` (the
  evaluations, ``best_model.zip`` and the statistics it was evaluated with), ``tb/`` and
  ``manifest.json``, the seal (:mod:`airship_gym.benchmark.runs`) rewritten whenever files
  are added, which ``--resume`` and the evaluation check before unpickling anything.
* ``--resume DIR`` continues a run from its latest checkpoint, with the hyperparameters of
  its ``config.json`` (``--timesteps`` and ``--set`` given with it still override them) and
  its evaluation and checkpoint schedule, counted from the run's start.
* A tree with uncommitted changes is recorded in ``meta.json`` (``git_dirty``) and named in
  one warning; the results refuse such a run unless told.
"""

from __future__ import annotations

import io
import json
import os
import pickle
import platform
import shutil
import subprocess
import sys
import time
import warnings
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import gymnasium as gym

from airship_gym.benchmark.policies import save_stats_json
from airship_gym.benchmark.runs import (
    check_out,
    check_trusted,
    prepare_out,
    read_verified,
    seal,
    sealed_files,
)
from airship_gym.benchmark.splits import check_training_seeds, seeds
from airship_gym.benchmark.zoo import (
    ALGOS,
    OFF_POLICY,
    ROOT,
    SBX_XLA_FLAGS,
    ConfigError,
    algo_class,
    apply_set,
    check_backend,
    load_config,
    residual_setting,
    rollout_steps,
    sbx_policy_kwargs,
    whole_rollouts,
    zoo_settings,
)
from airship_gym.numerics import mode as numerics_mode

__all__ = ["SCHEDULE", "SplitSeeds", "TrainArgs", "resumed_config", "train"]

DEFAULT_ENV = "FlexAirshipPitch-v2"


@dataclass
class TrainArgs:
    """The arguments of one training run (the command line's options, one per field)."""

    algo: str = "ppo"
    """ppo, sac, tqc, crossq, ppo_lag or ppo_res (PPO as a residual on a reference)"""
    backend: str = "sb3"
    """learner library: sb3 (Stable-Baselines3, PyTorch) or sbx (its JAX port; ppo, sac, tqc
    and crossq; pip install 'airship_gym[jax]')"""
    env: str = DEFAULT_ENV
    """registered environment id"""
    seed: int = 0
    """seed of the policy and of the training airships (seed + i, in the train split)"""
    timesteps: int = 0
    """training steps (0: the config's n_timesteps)"""
    n_envs: int = 0
    """airships trained in parallel (0: the config's n_envs)"""
    eval_freq: int = 0
    """environment steps between evaluations (0: 20000, or with --resume the run's own)"""
    eval_episodes: int = 0
    """validation episodes per evaluation (0: 5, or with --resume the run's own)"""
    checkpoint_freq: int = 0
    """environment steps between checkpoints (0: 50000, or with --resume the run's own)"""
    out: str = ""
    """run folder (default runs/<env>/<algo>_s<seed>_<time>); refused if it exists"""
    overwrite: bool = False
    """replace the run folder --out if it holds a run (its files are removed)"""
    resume: str = ""
    """continue the run in this folder from its latest checkpoint"""
    progress: bool = False
    """show a progress bar (tqdm and rich)"""
    set: str = ""
    """hyperparameter overrides, "key=value,key=value" (values read as YAML; commas inside
    brackets or quotes do not split)"""
    config: str = ""
    """zoo-format YAML of the hyperparameters (default configs/train/<algo>.yml)"""
    trust_files: bool = False
    """--resume: load the pickled checkpoints of a folder whose seal does not verify (pickles
    run code when loaded)"""


# the callbacks' schedule: its defaults (0 on the command line), or a resumed run's own
SCHEDULE = {"eval_freq": 20000, "eval_episodes": 5, "checkpoint_freq": 50000}


class SplitSeeds(gym.Wrapper):
    """Resets on the seeds of a split in turn, whatever seed the caller passes:
    :meth:`restart_split` goes back to the first, so every evaluation flies the same
    episodes. ``used`` lists the seeds it reset with."""

    def __init__(self, env, split_seeds):
        super().__init__(env)
        self.split_seeds = tuple(split_seeds)
        self.k = 0
        self.used: list[int] = []

    def restart_split(self) -> None:
        self.k = 0

    def reset(self, *, seed=None, options=None):
        s = self.split_seeds[self.k % len(self.split_seeds)]
        self.k += 1
        self.used.append(s)
        return self.env.reset(seed=s, options=options)

    def seeds_used(self) -> list[int]:
        return list(self.used)


def resumed_config(run: Path, args: TrainArgs) -> tuple[dict | None, dict]:
    """The hyperparameters a run folder was started with (its ``config.json``) and its
    evaluation and checkpoint schedule (``SCHEDULE``'s keys), or (None, {}) for a folder
    without one; ConfigError if it was another algorithm or id than ``args`` asks for."""
    f = run / "config.json"
    if not f.is_file():
        return None, {}
    try:
        saved = json.loads(f.read_text())
        cfg, was = dict(saved["hyperparameters"]), saved["args"]
    except (ValueError, KeyError, TypeError) as exc:
        raise ConfigError(f"--resume {run}: {f.name} is not a train.py config "
                          f"({type(exc).__name__}: {exc})") from None
    for key in ("algo", "env", "backend"):
        if was.get(key, "sb3" if key == "backend" else None) != getattr(args, key):
            raise ConfigError(f"--resume {run}: the run is --{key} {was.get(key)!r}, "
                              f"not {getattr(args, key)!r}")
    return cfg, {k: was[k] for k in SCHEDULE if isinstance(was.get(k), int) and was[k] > 0}


def _git_dirty() -> bool | None:
    """Whether tracked files differ from the commit (the hash alone would not repeat it)."""
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain",
                              "--untracked-files=normal"], capture_output=True, text=True,
                             check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    return bool(out.strip())


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _numba_threads() -> int:
    """The most threads the vector env's parallel kernel may use (it times its step and keeps
    the faster count, ``airship_gym.envs.threads``): ``NUMBA_NUM_THREADS`` (1 per concurrent
    run when several share a machine, as the sweep sets), else numba's default, the CPUs this
    process may run on. Read from the environment, not from numba: a module that imports
    numba counts as compiled code (``airship_gym._jit.source_files``)."""
    env = os.environ.get("NUMBA_NUM_THREADS")
    if env and env.strip().isdigit():
        return int(env)
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else \
        (os.cpu_count() or 1)


def _git_hash() -> str:
    try:
        return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _check_schedule(args: TrainArgs) -> None:
    for k in SCHEDULE:
        if getattr(args, k) < 0:
            raise ConfigError(f"--{k} must be >= 0, got {getattr(args, k)}")


def train(args: TrainArgs, after_eval=None) -> Path:
    """Train one run (module docstring); its folder. ``after_eval(timesteps, mean_return)``
    is called after every evaluation (the search reports it to Ray Tune). The config,
    ``--set``, the seeds, the output folder and a ``--resume`` folder's seal are checked,
    and the learner built, before anything is written or unpickled (InputError)."""
    if args.algo not in ALGOS:
        raise ConfigError(f"algo must be one of {ALGOS}, got {args.algo!r}")
    check_backend(args.backend, args.algo)
    _check_schedule(args)
    import airship_gym  # noqa: F401  (registers the ids)

    if args.env not in gym.registry:
        raise ConfigError(f"unknown environment id {args.env!r}")
    resume = Path(args.resume) if args.resume else None
    if resume is not None:
        if not resume.is_dir():
            raise ConfigError(f"--resume {resume}: no such run folder")
        # its checkpoints, statistics and replay buffer are pickles
        check_trusted(resume, args.trust_files)
        if args.out or args.overwrite:
            raise ConfigError("--resume continues the run in its own folder: no --out or "
                              "--overwrite with it")
    cfg, schedule = resumed_config(resume, args) if resume else (None, {})
    # a resumed run keeps its evaluation and checkpoint schedule unless it is given again
    args = replace(args, **{k: getattr(args, k) or schedule.get(k, v)
                            for k, v in SCHEDULE.items()})
    if cfg is None:
        cfg = load_config(args.algo, args.env, args.config)
    if args.timesteps:
        cfg["n_timesteps"] = args.timesteps
    if args.n_envs:
        cfg["n_envs"] = args.n_envs
    if args.set:
        apply_set(cfg, args.set)
    env_kw, norm_kw, hp = zoo_settings(cfg)
    if args.backend == "sbx":
        # one XLA thread, as torch gets one below (set before JAX is first imported)
        os.environ.setdefault("XLA_FLAGS", SBX_XLA_FLAGS)
        algo_class(args.algo, "sbx")          # ConfigError here if sbx is not installed
        hp["policy_kwargs"] = sbx_policy_kwargs(hp.get("policy_kwargs") or {})
    n = int(cfg.get("n_envs", 1))
    try:
        train_seeds = check_training_seeds(args.seed, n)
        val_seeds = seeds("validation", args.eval_episodes)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    budget = _cost_budget(args, env_kw) if args.algo == "ppo_lag" else None
    residual = residual_setting(cfg)
    if resume is None:
        run = Path(args.out) if args.out else (
            ROOT / "runs" / args.env / f"{run_name(args)}_s{args.seed}_"
                                         f"{time.strftime('%Y%m%d-%H%M%S')}")
        check_out(run, args.overwrite)
    else:
        run = resume

    import stable_baselines3 as sb3
    import torch
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor, VecNormalize

    from airship_gym.envs.sb3 import make_sb3_vec_env

    torch.set_num_threads(1)
    venv = make_sb3_vec_env(args.env, num_envs=n, seed=train_seeds[0], **env_kw)
    # the same wrapper chain as training, so EvalCallback can copy the VecNormalize statistics
    eval_env = DummyVecEnv([lambda: SplitSeeds(gym.make(args.env, **env_kw), val_seeds)])
    if residual is not None:                   # the learner corrects a reference controller
        from airship_gym.agents.residual import ResidualVecEnv

        venv, eval_env = (ResidualVecEnv(v, *residual) for v in (venv, eval_env))
    venv, eval_env = VecMonitor(venv), VecMonitor(eval_env)
    ck = run / "checkpoints"
    # the latest checkpoint (its step count names its model, statistics and replay buffer);
    # one the seal does not list yet (the run was stopped while writing it) is passed over
    listed = sealed_files(run) if resume and not args.trust_files else None
    last = max((_steps(p) for p in ck.glob("model_*_steps.zip")
                if listed is None or f"checkpoints/{p.name}" in listed), default=None) \
        if resume else None
    penalty = None
    if args.algo == "ppo_lag":
        from airship_gym.agents.lagrangian import CostTracker, load_state

        lam, adam = (load_state(ck / f"lagrange_{last}_steps.json") if last is not None
                     else (0.0, (0.0, 0.0, 0)))
        venv = penalty = CostTracker(venv, float(budget), lam, adam)
        # the same chain for the evaluations (EvalCallback syncs the VecNormalize statistics
        # wrapper by wrapper); the tracker leaves the reward as it is
        eval_env = CostTracker(eval_env, float(budget), 0.0)
    if norm_kw is not None:
        # resume with the checkpoint's statistics (they match its model, also when the run
        # was interrupted before writing vecnormalize.pkl), else the final ones
        saved = ck / f"model_vecnormalize_{last}_steps.pkl"
        if resume and not saved.exists():
            saved = run / "vecnormalize.pkl"
        if resume and saved.exists():
            venv_n = pickle.loads(read_verified(saved, args.trust_files))
            venv_n.set_venv(venv)
            venv = venv_n
        else:
            venv = VecNormalize(venv, **{"gamma": float(cfg.get("gamma", 0.99)), **norm_kw})
        eval_env = VecNormalize(eval_env, training=False, norm_reward=False,
                                gamma=float(cfg.get("gamma", 0.99)))
    cls = algo_class(args.algo, args.backend)
    if last is not None:
        model = cls.load(io.BytesIO(read_verified(ck / f"model_{last}_steps.zip",
                                                  args.trust_files)),
                         env=venv, device="cpu")
        done = model.num_timesteps
        # an off-policy learner continues from its replay buffer at that checkpoint (without
        # it, SAC would restart its updates on a nearly empty buffer)
        buf = ck / f"model_replay_buffer_{last}_steps.pkl"
        if args.algo in OFF_POLICY and buf.exists():
            model.load_replay_buffer(io.BytesIO(read_verified(buf, args.trust_files)))
    else:
        try:
            model = cls(cfg.get("policy", "MlpPolicy"), venv, seed=args.seed, device="cpu",
                        tensorboard_log=str(run / "tb"), verbose=0, **hp)
        except Exception as exc:      # SB3's own check of a value: one line, no folder made
            raise ConfigError(f"{args.algo} rejects the hyperparameters "
                              f"{sorted(hp)}: {type(exc).__name__}: {exc}") from None
        done = 0
    if resume is None:
        run = prepare_out(run, args.overwrite)
        _write_start(run, args, cfg)
    else:
        f = run / "config.json"
        if f.is_file():     # the hyperparameters this segment trains with, and its arguments
            saved = json.loads(f.read_text())
            saved["hyperparameters"] = cfg
            saved["resumes"] = [*saved.get("resumes", []), asdict(args)]
            f.write_text(json.dumps(saved, indent=1))
    seal(run)

    from stable_baselines3.common.callbacks import EvalCallback

    class ValidationEval(EvalCallback):
        """EvalCallback on the validation episodes, from the first at every evaluation."""

        def _on_step(self) -> bool:
            if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
                self.eval_env.env_method("restart_split")
            return super()._on_step()

    callbacks = [
        _Checkpoint(max(1, args.checkpoint_freq // n), str(ck), name_prefix="model",
                    save_vecnormalize=True, save_replay_buffer=args.algo in OFF_POLICY),
        *_lagrange_callbacks(penalty, cfg, ck, args.checkpoint_freq // n),
        ValidationEval(eval_env, n_eval_episodes=args.eval_episodes,
                       eval_freq=max(1, args.eval_freq // n), log_path=str(run / "eval"),
                       best_model_save_path=str(run / "eval"), deterministic=True,
                       callback_on_new_best=_SaveBestNorm(run),
                       callback_after_eval=_AfterEval(after_eval) if after_eval else None),
        _Seal(run, max(1, args.checkpoint_freq // n)),
    ]
    if last is not None:
        _keep_evaluations(callbacks[-2], run / "eval" / "evaluations.npz", done)
        # the schedule counts from the run's start, not the resume's: evaluations and
        # checkpoints stay on multiples of their frequencies, so that the seeds' learning
        # curves share one grid (the results average them step by step)
        for cb in callbacks:
            cb.n_calls = done // n
    # whole iterations, so that the run (and the progress bar) ends at the count it shows
    remaining = max(0, whole_rollouts(int(cfg["n_timesteps"]), rollout_steps(args.algo, cfg))
                    - done)
    t0 = time.perf_counter()
    model.learn(remaining, callback=callbacks, progress_bar=args.progress,
                reset_num_timesteps=last is None)
    model.save(run / "model.zip")
    if isinstance(venv, VecNormalize):
        venv.save(str(run / "vecnormalize.pkl"))
        save_stats_json(venv, run / "vecnormalize.pkl")
    if penalty is not None:
        from airship_gym.agents.lagrangian import LAMBDA_FILE, save_state

        save_state(run / LAMBDA_FILE, penalty, model.num_timesteps)
    # wall-clock time of training (summed over resumed segments) for the results table
    meta = json.loads((run / "meta.json").read_text()) if (run / "meta.json").exists() else {}
    meta["train_seconds"] = meta.get("train_seconds", 0.0) + time.perf_counter() - t0
    meta["timesteps"] = int(model.num_timesteps)
    meta["sb3"] = sb3.__version__
    meta.update(_backend_versions(args.backend))
    (run / "meta.json").write_text(json.dumps(meta, indent=1))
    seal(run)
    return run


def _write_start(run: Path, args: TrainArgs, cfg: dict) -> None:
    """config.json, airship.toml and meta.json of a new run."""
    import stable_baselines3 as sb3
    import torch

    (run / "config.json").write_text(json.dumps({"hyperparameters": cfg,
                                                 "args": asdict(args)}, indent=1))
    ship = gym.spec(args.env).kwargs.get("ship", "skyship500")
    src = ROOT / "airship_gym" / "params" / f"{ship}.toml"
    shutil.copy(src if src.exists() else ship, run / "airship.toml")
    dirty = _git_dirty()
    if dirty:
        warnings.warn(f"{ROOT} has uncommitted changes: the run records its commit with "
                      "git_dirty true, and the published results refuse it", stacklevel=3)
    (run / "meta.json").write_text(json.dumps({
        "git": _git_hash(), "git_dirty": dirty, "seed": args.seed, "command": sys.argv,
        "python": platform.python_version(), "sb3": sb3.__version__,
        "torch": torch.__version__, "machine": f"{platform.machine()}, "
                                              f"{os.cpu_count()} cores",
        "cpu": _cpu_model(), "threads": {"torch": 1, "numba": _numba_threads()},
        "numerics": numerics_mode(),
        **_backend_versions(args.backend)}, indent=1))


def _backend_versions(backend: str) -> dict:
    """The learner library of the run and, for sbx, the versions of sbx and JAX."""
    if backend != "sbx":
        return {"backend": backend}
    import jax
    import sbx

    return {"backend": backend, "sbx": sbx.__version__, "jax": jax.__version__,
            "xla_flags": os.environ.get("XLA_FLAGS", "")}


def run_name(args: TrainArgs) -> str:
    """The algorithm part of a run folder's name: ``<algo>``, ``<algo>_jax`` for sbx (the
    results group run folders by it, so the two libraries make separate rows)."""
    return args.algo if args.backend == "sb3" else f"{args.algo}_jax"


def _Seal(run: Path, every: int):
    """Rewrites the run's manifest after each checkpoint (the callbacks before it in the
    list have written theirs)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Seal(BaseCallback):
        def _on_step(self) -> bool:
            if self.n_calls % every == 0:
                seal(run)
            return True

    return Seal()


def _keep_evaluations(cb, log: Path, upto: int) -> None:
    """A resumed run's EvalCallback starts from the evaluations logged up to ``upto`` steps
    (the checkpoint) and their best mean, so that its ``evaluations.npz`` (the learning curve)
    keeps them: SB3's callback starts empty and rewrites the file at its first evaluation."""
    if not log.exists():
        return
    import numpy as np

    with np.load(log) as z:
        keep = z["timesteps"] <= upto
        cb.evaluations_timesteps = [int(t) for t in z["timesteps"][keep]]
        cb.evaluations_results = [list(r) for r in z["results"][keep]]
        cb.evaluations_length = [list(n) for n in z["ep_lengths"][keep]]
        if "successes" in z.files:
            cb.evaluations_successes = [list(x) for x in z["successes"][keep]]
    if cb.evaluations_results:        # eval/best_model.zip is replaced only by a better one
        cb.best_mean_reward = max(float(np.mean(r)) for r in cb.evaluations_results)


def _steps(path: Path) -> int:
    """The step count in a checkpoint file name, ``model[_<kind>]_<steps>_steps.<ext>``."""
    return int(path.stem.rsplit("_", 2)[1])


def _Checkpoint(*args, **kwargs):
    """SB3's CheckpointCallback keeping only the latest replay buffer (one buffer of 1e5
    transitions is ~20 MB; the older ones are never resumed from)."""
    from stable_baselines3.common.callbacks import CheckpointCallback

    class Checkpoint(CheckpointCallback):
        def _on_step(self) -> bool:
            out = super()._on_step()
            vn = self.model.get_vec_normalize_env()
            if self.save_vecnormalize and vn is not None and self.n_calls % self.save_freq == 0:
                save_stats_json(vn, self._checkpoint_path("vecnormalize_", extension="pkl"))
            if self.save_replay_buffer and self.n_calls % self.save_freq == 0:
                bufs = sorted(Path(self.save_path).glob(f"{self.name_prefix}_replay_buffer_*.pkl"),
                              key=_steps)
                for old in bufs[:-1]:
                    old.unlink()
            return out

    return Checkpoint(*args, **kwargs)


def _cost_budget(args: TrainArgs, env_kw: dict) -> float:
    """PPO-Lagrangian's episode cost budget: env_kwargs' ``cost_budget``, else the id's
    registration kwarg (ConfigError without either)."""
    spec = gym.spec(args.env)
    budget = env_kw.get("cost_budget", spec.kwargs.get("cost_budget"))
    if budget is None:
        raise ConfigError(f"ppo_lag needs a constrained id (a cost_budget); {args.env} has "
                          "none: use FlexAirshipPitchSafe-v0 or FlexAirshipGustSafe-v0, or set "
                          "env_kwargs cost_budget")
    return float(budget)


def _lagrange_callbacks(penalty, cfg: dict, ck: Path, save_every: int) -> list:
    """PPO-Lagrangian's multiplier update and its checkpoints (none without a penalty)."""
    if penalty is None:
        return []
    from stable_baselines3.common.callbacks import BaseCallback

    from airship_gym.agents.lagrangian import LagrangeUpdate, save_state

    class SaveLambda(BaseCallback):
        """lambda beside each model checkpoint (``lagrange_<steps>_steps.json``)."""

        def _on_step(self) -> bool:
            if self.n_calls % max(1, save_every) == 0:
                ck.mkdir(parents=True, exist_ok=True)
                save_state(ck / f"lagrange_{self.num_timesteps}_steps.json", penalty,
                           self.num_timesteps)
            return True

    return [LagrangeUpdate(penalty, lr=float(cfg.get("lambda_lr", 0.035))), SaveLambda()]


def _SaveBestNorm(run: Path):
    """Saves the evaluation's VecNormalize statistics beside ``eval/best_model.zip`` each time
    EvalCallback saves a new best model, so that the two are scored together (nothing without
    normalisation), and reseals the run folder."""
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecNormalize

    class SaveBestNorm(BaseCallback):
        def _on_step(self) -> bool:
            env = self.parent.eval_env
            if isinstance(env, VecNormalize):
                env.save(str(run / "eval" / "vecnormalize.pkl"))
                save_stats_json(env, run / "eval" / "vecnormalize.pkl")
            seal(run)
            return True

    return SaveBestNorm()


def _AfterEval(fn):
    from stable_baselines3.common.callbacks import BaseCallback

    class AfterEval(BaseCallback):
        """Calls fn(timesteps, mean evaluation return) after each EvalCallback evaluation."""

        def _on_step(self) -> bool:
            fn(int(self.num_timesteps), float(self.parent.last_mean_reward))
            return True

    return AfterEval()
