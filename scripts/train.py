"""Train PPO, SAC (Stable-Baselines3), TQC, CrossQ (sb3-contrib) or PPO-Lagrangian
(``agents/lagrangian.py``) on an airship_gym id, on the native vector env.

    python scripts/train.py --algo ppo --env FlexAirshipPitch-v0 --seed 0 --timesteps 200000

Hyperparameters come from ``configs/train/<algo>.yml`` (rl-baselines3-zoo format, keyed by env
id), or from the file ``--config`` names (e.g. ``configs/train/ppo_tuned.yml``, the Ray Tune
search's pick); ``--timesteps`` overrides ``n_timesteps``. Training runs on ``n_envs`` airships
of the native vector env through the SB3 adapter (``airship_gym.envs.sb3``), with
``VecNormalize`` when the config says ``normalize: true`` (its statistics are saved beside the
model and reloaded for evaluation), an ``EvalCallback`` on a separate evaluation env (seeds of
``scripts/evaluate.SUITE_SEEDS``), checkpoints, TensorBoard logs and a progress bar.

Every run folder (``runs/<env>/<algo>_s<seed>_<time>/`` or ``--out``) holds: ``config.json``
(the resolved hyperparameters and arguments), ``airship.toml`` (the airship file used),
``meta.json`` (git hash, seed, command line, versions), ``model.zip``, ``vecnormalize.pkl``,
``checkpoints/`` (with the VecNormalize statistics of each, the off-policy learners' latest
replay buffer and PPO-Lagrangian's multiplier, ``lagrange_<steps>_steps.json``),
``eval/`` (the evaluations, ``best_model.zip`` and, with normalisation, the
``vecnormalize.pkl`` it was evaluated with) and ``tb/``.

``ppo_lag`` trains PPO on ``(r - lambda cost) / (1 + lambda)`` with lambda learned from the
episode cost against the id's ``cost_budget`` (``lambda_lr`` in the config; the constrained
ids ``FlexAirshipPitchSafe-v0``, ``FlexAirshipGustSafe-v0``); the final multiplier is in
``lagrange.json``. ``--resume DIR`` continues a run from its latest checkpoint, with that
checkpoint's statistics and replay buffer and the hyperparameters in its ``config.json`` (those
it was started with, ``--set`` and ``--config`` included; ``--timesteps`` and ``--set`` given
with ``--resume`` still override them), and with its evaluation and checkpoint schedule
(``--eval_freq``, ``--eval_episodes``, ``--checkpoint_freq`` unless given again), counted from
the run's start: the evaluations stay on multiples of ``--eval_freq``.

``--set`` overrides hyperparameters, ``"key=value,key=value"``, split at the commas outside
brackets and quotes (``--set "policy_kwargs=dict(net_arch=[64, 64]),learning_starts=200"``);
values are read as YAML. The zoo's expression strings (``policy_kwargs``, ``env_kwargs``,
``normalize``, from the config or ``--set``) are parsed, never evaluated
(``scripts/_safety.py``: literals, lists, dicts, ``dict(...)`` and classes such as
``nn.ReLU``); anything else stops with a one-line error and exit status 2 before a run folder
is made. Checkpoints are pickles, which run code when loaded: ``--resume`` loads only a run
folder whose ``meta.json`` was written by this script (``"airship_gym_run"``, or the fields of
earlier versions), unless ``--trust_files``.
"""

from __future__ import annotations

import json
import os
import platform
import shutil
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))


@dataclass
class Args:
    """Command-line arguments (one per field)."""

    algo: str = "ppo"
    """ppo, sac, tqc, crossq or ppo_lag"""
    env: str = "FlexAirshipPitch-v0"
    """registered environment id"""
    seed: int = 0
    """seed of the policy, the training airships (seed + i) and the evaluation env"""
    timesteps: int = 0
    """training steps (0: the config's n_timesteps)"""
    n_envs: int = 0
    """airships trained in parallel (0: the config's n_envs)"""
    eval_freq: int = 0
    """environment steps between evaluations (0: 20000, or with --resume the run's own)"""
    eval_episodes: int = 0
    """episodes per evaluation, from the evaluation suite (0: 3, or with --resume the run's)"""
    checkpoint_freq: int = 0
    """environment steps between checkpoints (0: 50000, or with --resume the run's own)"""
    out: str = ""
    """run folder (default runs/<env>/<algo>_s<seed>_<time>)"""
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
    """--resume: load the pickled checkpoints of a folder not written by this script (pickles
    run code when loaded)"""


ALGOS = ("ppo", "sac", "tqc", "crossq", "ppo_lag")
OFF_POLICY = ("sac", "tqc", "crossq")   # with a replay buffer (saved with the checkpoints)
# the callbacks' schedule: its defaults (0 on the command line), or a resumed run's own
SCHEDULE = {"eval_freq": 20000, "eval_episodes": 3, "checkpoint_freq": 50000}
_RUN_KEYS = ("n_envs", "n_timesteps", "normalize", "policy", "env_kwargs", "lambda_lr")


def rollout_steps(algo: str, cfg: dict) -> int:
    """Environment steps per learner iteration: a PPO rollout (n_steps x n_envs; SB3's
    default n_steps 2048), else one step of every airship (n_envs)."""
    n = max(1, int(cfg.get("n_envs", 1)))
    return int(cfg.get("n_steps", 2048)) * n if algo in ("ppo", "ppo_lag") else n


def whole_rollouts(steps: int, rollout: int) -> int:
    """``steps`` rounded up to whole iterations: SB3 finishes the iteration it is in, so a
    count that is not a multiple ran past the request (and its progress bar past 100 %)."""
    return -(-int(steps) // rollout) * rollout


def algo_class(algo: str):
    """The SB3 / sb3-contrib class of ``algo`` (PPO for ppo_lag)."""
    import stable_baselines3 as sb3

    if algo in ("tqc", "crossq"):
        import sb3_contrib

        return {"tqc": sb3_contrib.TQC, "crossq": sb3_contrib.CrossQ}[algo]
    return {"ppo": sb3.PPO, "sac": sb3.SAC, "ppo_lag": sb3.PPO}[algo]


def load_config(algo: str, env_id: str, path: str | Path = "") -> dict:
    """The hyperparameters of ``env_id`` in ``path`` (default configs/train/<algo>.yml)."""
    import yaml
    from _safety import ConfigError

    path = Path(path) if path else ROOT / "configs" / "train" / f"{algo}.yml"
    if not path.is_file():
        raise ConfigError(f"--config {path}: no such file")
    try:
        cfg = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path} is not YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(cfg, dict) or env_id not in cfg:
        raise ConfigError(f"{path} has no entry for {env_id!r} "
                          f"(has {sorted(cfg) if isinstance(cfg, dict) else 'none'})")
    out = dict(cfg[env_id])
    for k, v in out.items():
        if isinstance(v, str) and v.replace(".", "", 1).replace("e-", "", 1).isdigit():
            raise ConfigError(f"{path}: {env_id}.{k} = {v!r} was read as a string; write "
                              "floats as 3.0e-4")
    return out


# the zoo's settings written as Python expressions (parsed by scripts/_safety.py)
EXPR_KEYS = ("env_kwargs", "policy_kwargs", "normalize")


def apply_set(cfg: dict, text: str) -> dict:
    """``cfg`` with the ``--set`` pairs ``"key=value,..."`` (split at top-level commas).
    Values are read as YAML, those of EXPR_KEYS as the zoo's expression strings (``normalize``
    also true/false); ConfigError on a malformed pair."""
    import yaml
    from _safety import MAX_CHARS, ConfigError, check_data, split_top_level

    if len(text) > 4 * MAX_CHARS:
        raise ConfigError(f"--set: {len(text)} characters, more than {4 * MAX_CHARS}")
    for item in split_top_level(text):
        k, sep, v = item.partition("=")
        k = k.strip()
        if not sep or not k.isidentifier():
            raise ConfigError(f"--set wants key=value pairs, got {item!r}")
        try:
            value = yaml.safe_load(v)
        except (yaml.YAMLError, RecursionError, ValueError) as exc:
            if k not in EXPR_KEYS:
                raise ConfigError(f"--set {k}: {v!r} is not a YAML value "
                                  f"({str(exc).splitlines()[0]})") from None
            value = v.strip()
        if k in EXPR_KEYS and not (value is None or isinstance(value, bool)):
            value = v.strip()     # as written: YAML would read "lambda: 1" as a mapping
        cfg[k] = check_data(value, f"--set {k}")
    return cfg


def resumed_config(run: Path, args: Args) -> tuple[dict | None, dict]:
    """The hyperparameters a run folder was started with (its ``config.json``) and its
    evaluation and checkpoint schedule (``SCHEDULE``'s keys), or (None, {}) for a folder
    without one (not written by this script); ConfigError if it was another algorithm or id
    than ``args`` asks for."""
    from _safety import ConfigError

    f = run / "config.json"
    if not f.is_file():
        return None, {}
    try:
        saved = json.loads(f.read_text())
        cfg, was = dict(saved["hyperparameters"]), saved["args"]
    except (ValueError, KeyError, TypeError) as exc:
        raise ConfigError(f"--resume {run}: {f.name} is not a train.py config "
                          f"({type(exc).__name__}: {exc})") from None
    for key in ("algo", "env"):
        if was.get(key) != getattr(args, key):
            raise ConfigError(f"--resume {run}: the run is --{key} {was.get(key)!r}, "
                              f"not {getattr(args, key)!r}")
    return cfg, {k: was[k] for k in SCHEDULE if isinstance(was.get(k), int) and was[k] > 0}


def normalize_kwargs(norm) -> dict | None:
    """The zoo's ``normalize`` setting, parsed (never evaluated): VecNormalize's keyword
    arguments, or None without normalisation. ``norm``: true/false, or VecNormalize's
    arguments, e.g. "{'norm_obs': True, 'norm_reward': False}" (a string or, from --set, a
    YAML mapping)."""
    from _safety import ConfigError, parse_expr, parse_kwargs

    if isinstance(norm, str):
        norm = parse_expr(norm, "normalize")
    if not isinstance(norm, bool | dict | None):
        raise ConfigError(f"normalize: expected true/false or a dict, got {norm!r}")
    return parse_kwargs(norm, "normalize") if isinstance(norm, dict) else ({} if norm else None)


def zoo_settings(cfg: dict) -> tuple[dict, dict | None, dict]:
    """The zoo's expression settings of ``cfg``, parsed (scripts/_safety.py, never
    evaluated): (env_kwargs, VecNormalize keyword arguments or None without normalisation,
    the hyperparameters of the algorithm with ``policy_kwargs`` as a dict)."""
    from _safety import parse_kwargs

    # env_kwargs: a dict (or its expression) for gym.make of both envs
    env_kw = parse_kwargs(cfg.get("env_kwargs") or {}, "env_kwargs")
    norm_kw = normalize_kwargs(cfg.get("normalize", False))
    hp = {k: v for k, v in cfg.items() if k not in _RUN_KEYS}
    if isinstance(hp.get("policy_kwargs"), str | dict):
        hp["policy_kwargs"] = parse_kwargs(hp["policy_kwargs"], "policy_kwargs")
    return env_kw, norm_kw, hp


def _git_dirty() -> bool | None:
    """Whether tracked files differ from the commit (the hash alone would not repeat it)."""
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain",
                              "--untracked-files=no"], capture_output=True, text=True,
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
    """Threads of the vector env's parallel kernel (NUMBA_NUM_THREADS; 1 per concurrent run
    when several share a machine, as scripts/sweep.py sets)."""
    import numba

    return int(numba.config.NUMBA_NUM_THREADS)


def _git_hash() -> str:
    try:
        return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def train(args: Args, after_eval=None) -> Path:
    """Train one run (module docstring); its folder. ``after_eval(timesteps, mean_return)``
    is called after every evaluation (scripts/sweep.py reports it to Ray Tune). The config,
    ``--set`` and a ``--resume`` folder are checked before anything is written or loaded
    (InputError)."""
    from _safety import RUN_FORMAT, RUN_MARK, ConfigError, check_trusted

    if args.algo not in ALGOS:
        raise ConfigError(f"algo must be one of {ALGOS}, got {args.algo!r}")
    cfg, schedule = resumed_config(Path(args.resume), args) if args.resume else (None, {})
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
    budget = _cost_budget(args, env_kw) if args.algo == "ppo_lag" else None
    resume = Path(args.resume) if args.resume else None
    if resume:
        if not resume.is_dir():
            raise ConfigError(f"--resume {resume}: no such run folder")
        # its checkpoints, statistics and replay buffer are pickles
        check_trusted(resume, args.trust_files)

    import gymnasium as gym
    import stable_baselines3 as sb3
    import torch
    from evaluate import SUITE_SEEDS
    from stable_baselines3.common.callbacks import EvalCallback
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor, VecNormalize

    import airship_gym  # noqa: F401
    from airship_gym.envs.sb3 import make_sb3_vec_env

    if resume:
        run = resume
        f = run / "config.json"
        if f.is_file():     # the hyperparameters this segment trains with, and its arguments
            saved = json.loads(f.read_text())
            saved["hyperparameters"] = cfg
            saved["resumes"] = [*saved.get("resumes", []), asdict(args)]
            f.write_text(json.dumps(saved, indent=1))
    else:
        run = Path(args.out) if args.out else (
            ROOT / "runs" / args.env / f"{args.algo}_s{args.seed}_{time.strftime('%Y%m%d-%H%M%S')}")
        run.mkdir(parents=True, exist_ok=True)
        (run / "config.json").write_text(json.dumps({"hyperparameters": cfg,
                                                     "args": asdict(args)}, indent=1))
        spec = gym.spec(args.env)
        ship = spec.kwargs.get("ship", "skyship500")
        src = ROOT / "airship_gym" / "params" / f"{ship}.toml"
        shutil.copy(src if src.exists() else ship, run / "airship.toml")
        (run / "meta.json").write_text(json.dumps({
            RUN_MARK: RUN_FORMAT, "git": _git_hash(), "git_dirty": _git_dirty(),
            "seed": args.seed, "command": sys.argv,
            "python": platform.python_version(), "sb3": sb3.__version__,
            "torch": torch.__version__, "machine": f"{platform.machine()}, "
                                                  f"{os.cpu_count()} cores",
            "cpu": _cpu_model(), "threads": {"torch": 1, "numba": _numba_threads()}},
            indent=1))
    torch.set_num_threads(1)
    venv = VecMonitor(make_sb3_vec_env(args.env, num_envs=int(cfg["n_envs"]), seed=args.seed,
                                       **env_kw))
    # the same wrapper chain as training, so EvalCallback can copy the VecNormalize statistics
    eval_env = VecMonitor(DummyVecEnv([lambda: gym.make(args.env, **env_kw)]))
    eval_env.seed(SUITE_SEEDS[0])
    # the latest checkpoint (its step count names its model, statistics and replay buffer)
    ck = run / "checkpoints"
    last = max((_steps(p) for p in ck.glob("model_*_steps.zip")), default=None) \
        if resume else None
    penalty = None
    if args.algo == "ppo_lag":
        from agents.lagrangian import CostPenalty, load_state

        lam = load_state(ck / f"lagrange_{last}_steps.json") if last is not None else 0.0
        venv = penalty = CostPenalty(venv, float(budget), lam)
        # the same chain for the evaluations (EvalCallback syncs the VecNormalize statistics
        # wrapper by wrapper), with lambda held at 0: they score the unpenalised reward
        eval_env = CostPenalty(eval_env, float(budget), 0.0)
    if norm_kw is not None:
        # resume with the checkpoint's statistics (they match its model, also when the run
        # was interrupted before writing vecnormalize.pkl), else the final ones
        saved = ck / f"model_vecnormalize_{last}_steps.pkl"
        if resume and not saved.exists():
            saved = run / "vecnormalize.pkl"
        if resume and saved.exists():
            venv = VecNormalize.load(str(saved), venv)
        else:
            venv = VecNormalize(venv, **{"gamma": float(cfg.get("gamma", 0.99)), **norm_kw})
        eval_env = VecNormalize(eval_env, training=False, norm_reward=False,
                                gamma=float(cfg.get("gamma", 0.99)))
    cls = algo_class(args.algo)
    if last is not None:
        model = cls.load(ck / f"model_{last}_steps.zip", env=venv, device="cpu")
        done = model.num_timesteps
        # an off-policy learner continues from its replay buffer at that checkpoint (without
        # it, SAC would restart its updates on a nearly empty buffer)
        buf = ck / f"model_replay_buffer_{last}_steps.pkl"
        if args.algo in OFF_POLICY and buf.exists():
            model.load_replay_buffer(buf)
    else:
        model = cls(cfg.get("policy", "MlpPolicy"), venv, seed=args.seed, device="cpu",
                    tensorboard_log=str(run / "tb"), verbose=0, **hp)
        done = 0

    n = max(1, int(cfg["n_envs"]))
    callbacks = [
        _Checkpoint(max(1, args.checkpoint_freq // n), str(run / "checkpoints"),
                    name_prefix="model", save_vecnormalize=True,
                    save_replay_buffer=args.algo in OFF_POLICY),
        *_lagrange_callbacks(penalty, cfg, ck, args.checkpoint_freq // n),
        EvalCallback(eval_env, n_eval_episodes=args.eval_episodes,
                     eval_freq=max(1, args.eval_freq // n), log_path=str(run / "eval"),
                     best_model_save_path=str(run / "eval"), deterministic=True,
                     callback_on_new_best=_SaveBestNorm(run / "eval" / "vecnormalize.pkl"),
                     callback_after_eval=_AfterEval(after_eval) if after_eval else None),
    ]
    if last is not None:
        _keep_evaluations(callbacks[-1], run / "eval" / "evaluations.npz", done)
        # the schedule counts from the run's start, not the resume's: evaluations and
        # checkpoints stay on multiples of their frequencies, so that the seeds' learning
        # curves share one grid (scripts/results.py averages them step by step)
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
    if penalty is not None:
        from agents.lagrangian import LAMBDA_FILE, save_state

        save_state(run / LAMBDA_FILE, penalty, model.num_timesteps)
    # wall-clock time of training (summed over resumed segments) for the results table
    # (a folder resumed with --trust_files may have none; it gets none of train.py's fields)
    meta = json.loads((run / "meta.json").read_text()) if (run / "meta.json").exists() else {}
    meta["train_seconds"] = meta.get("train_seconds", 0.0) + time.perf_counter() - t0
    meta["timesteps"] = int(model.num_timesteps)
    (run / "meta.json").write_text(json.dumps(meta, indent=1))
    return run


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
            if self.save_replay_buffer and self.n_calls % self.save_freq == 0:
                bufs = sorted(Path(self.save_path).glob(f"{self.name_prefix}_replay_buffer_*.pkl"),
                              key=_steps)
                for old in bufs[:-1]:
                    old.unlink()
            return out

    return Checkpoint(*args, **kwargs)


def _cost_budget(args: Args, env_kw: dict) -> float:
    """PPO-Lagrangian's episode cost budget: env_kwargs' ``cost_budget``, else the id's
    registration kwarg (ConfigError without either)."""
    import gymnasium as gym
    from _safety import ConfigError

    import airship_gym  # noqa: F401  (registers the ids)

    try:
        spec = gym.spec(args.env)
    except gym.error.Error as exc:
        raise ConfigError(f"unknown environment id {args.env!r} ({exc})") from None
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

    from agents.lagrangian import LagrangeUpdate, save_state

    class SaveLambda(BaseCallback):
        """lambda beside each model checkpoint (``lagrange_<steps>_steps.json``)."""

        def _on_step(self) -> bool:
            if self.n_calls % max(1, save_every) == 0:
                ck.mkdir(parents=True, exist_ok=True)
                save_state(ck / f"lagrange_{self.num_timesteps}_steps.json", penalty,
                           self.num_timesteps)
            return True

    return [LagrangeUpdate(penalty, lr=float(cfg.get("lambda_lr", 0.05))), SaveLambda()]


def _SaveBestNorm(path: Path):
    """Saves the evaluation's VecNormalize statistics beside ``eval/best_model.zip`` each time
    EvalCallback saves a new best model, so that the two are scored together
    (scripts/evaluate.py); nothing without normalisation."""
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecNormalize

    class SaveBestNorm(BaseCallback):
        def _on_step(self) -> bool:
            env = self.parent.eval_env
            if isinstance(env, VecNormalize):
                env.save(str(path))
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


def main(argv=None) -> int:
    from _cli import parse_args
    from _safety import InputError

    try:
        run = train(parse_args(Args, argv, __doc__.splitlines()[0]))
    except InputError as exc:
        print(f"train.py: error: {exc}", file=sys.stderr)
        return 2
    print(run)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
