"""Policies the protocol evaluates: the reference controllers of ``agents/`` by name, and
Stable-Baselines3 models saved by a training run.

**Without unpickling anything** where the run allows it: an SB3 model zip holds JSON
(``data``), tensors read by ``torch.load(weights_only=True)`` and, inside the JSON, a few
cloudpickled objects. :func:`load_model` gives SB3 each of those objects itself
(``custom_objects``, which SB3 then does not unpickle): the policy class, the spaces (from
the env), the schedules, the buffer classes, ``train_freq``, ``target_entropy`` and
``policy_kwargs`` (parsed from the run's ``config.json``, never evaluated); the
VecNormalize statistics come from the JSON the training writes beside each ``.pkl``. So an
archived run, or one copied from another machine, is scored with no trust needed. A model
with another pickled entry, or statistics only as a pickle, falls back to the pickles, read
through :func:`airship_gym.benchmark.runs.read_verified` (symlinks resolved, the bytes
checked against the run's sealed manifest, then loaded from those bytes). The statistics are
looked up beside the model's *resolved* location, so a link to a genuine model cannot pair
it with foreign statistics. An sbx model (``train --backend sbx``) pickles its whole flax
policy, so it loads only through the seal (or ``trust_files``).
"""

from __future__ import annotations

import io
import json
import pickle
import re
import zipfile
from pathlib import Path

import numpy as np

from airship_gym.benchmark.runs import read_verified
from airship_gym.benchmark.zoo import InputError, normalize_kwargs, residual_setting

__all__ = ["JSONNormalizer", "SB3Policy", "is_model", "load_model", "load_policy",
           "norm_stats_file", "run_normalises", "save_stats_json"]

# the cloudpickled entries of a model zip that load_model rebuilds itself
_NONE_KEYS = ("_last_obs", "_last_episode_starts", "_last_original_obs", "ep_info_buffer",
              "ep_success_buffer", "rollout_buffer_class", "replay_buffer_class")
_SCHEDULES = ("lr_schedule", "clip_range", "clip_range_vf")


def _run_config(real: Path) -> dict | None:
    """The run's config.json (``args`` and ``hyperparameters``) of a model file: in its
    folder, or the one above (``eval/``, ``checkpoints/``); None without one. It is read as
    data only (the settings are parsed, never evaluated), so it needs no seal."""
    f = next((d / "config.json" for d in (real.parent, real.parent.parent)
              if (d / "config.json").is_file()), None)
    if f is None:
        return None
    try:
        cfg = json.loads(f.read_text())
        return cfg if isinstance(cfg.get("args"), dict) and isinstance(
            cfg.get("hyperparameters"), dict) else None
    except (OSError, UnicodeDecodeError, ValueError, AttributeError):
        return None


def load_model(data: bytes, real: Path):
    """The SB3 model in the zip ``data`` (the file at ``real``) loaded without unpickling
    (module docstring), or None where that cannot be done (no run config, another pickled
    entry, an algorithm or policy outside the known ones)."""
    import gymnasium as gym

    from airship_gym.benchmark.zoo import ALGOS, algo_class, parse_kwargs

    cfg = _run_config(real)
    if cfg is None or cfg["args"].get("algo") not in ALGOS \
            or cfg["args"].get("backend", "sb3") != "sb3":
        return None        # sbx pickles its whole policy: only the verified pickle loads it
    hp = cfg["hyperparameters"]
    try:
        entries = json.loads(zipfile.ZipFile(io.BytesIO(data)).read("data"))
    except (zipfile.BadZipFile, KeyError, ValueError) as exc:
        raise InputError(f"{real}: not a Stable-Baselines3 model zip ({exc})") from None
    cls = algo_class(cfg["args"]["algo"])
    custom: dict = {}
    env = None

    def spaces():
        nonlocal env
        if env is None:
            import airship_gym  # noqa: F401  (registers the ids)
            from airship_gym.benchmark.zoo import zoo_settings

            env = gym.make(cfg["args"]["env"], **zoo_settings(dict(hp))[0])
        return env

    for k, v in entries.items():
        if not (isinstance(v, dict) and ":serialized:" in v):
            continue
        if k == "policy_class":
            policy = hp.get("policy", "MlpPolicy")
            if policy not in cls.policy_aliases:
                return None
            custom[k] = cls.policy_aliases[policy]
        elif k in ("observation_space", "action_space"):
            custom[k] = getattr(spaces(), k)
        elif k in _SCHEDULES:
            custom[k] = _constant
        elif k in _NONE_KEYS:
            custom[k] = None
        elif k == "train_freq":
            tf = hp.get("train_freq", 1)
            custom[k] = tuple(tf) if isinstance(tf, list) else int(tf)
        elif k == "target_entropy":    # SAC's "auto" value (prediction never reads it)
            custom[k] = float(-np.prod(spaces().action_space.shape))
        elif k == "policy_kwargs":
            custom[k] = parse_kwargs(hp.get("policy_kwargs") or {}, "policy_kwargs")
        else:
            return None
    return cls.load(io.BytesIO(data), device="cpu", custom_objects=custom)


def _constant(_progress: float) -> float:
    """A schedule stand-in: prediction never reads the learning schedules."""
    return 0.0


def save_stats_json(vec_normalize, pkl_path: str | Path) -> Path | None:
    """The observation statistics of a VecNormalize as JSON beside its pickle (the same
    name, ``.json``), for evaluation without unpickling; None for a dict observation."""
    rms = vec_normalize.obs_rms
    if isinstance(rms, dict):
        return None
    out = Path(pkl_path).with_suffix(".json")
    out.write_text(json.dumps({
        "norm_obs": bool(vec_normalize.norm_obs), "clip_obs": float(vec_normalize.clip_obs),
        "epsilon": float(vec_normalize.epsilon), "mean": rms.mean.tolist(),
        "var": rms.var.tolist(), "count": float(rms.count)}))
    return out


class JSONNormalizer:
    """VecNormalize's observation normalisation from :func:`save_stats_json`'s file."""

    def __init__(self, path: Path):
        try:
            d = json.loads(path.read_text())
            self.mean = np.asarray(d["mean"], dtype=np.float64)
            self.var = np.asarray(d["var"], dtype=np.float64)
            self.clip, self.eps = float(d["clip_obs"]), float(d["epsilon"])
            self.norm_obs, self.count = bool(d["norm_obs"]), float(d["count"])
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise InputError(f"{path}: not VecNormalize statistics ({exc})") from None
        if not (self.mean.shape == self.var.shape and np.isfinite(self.mean).all()
                and np.isfinite(self.var).all() and (self.var >= 0).all()):
            raise InputError(f"{path}: statistics of mismatched shapes or not finite")

    def normalize_obs(self, obs):
        if not self.norm_obs:
            return obs
        return np.clip((obs - self.mean) / np.sqrt(self.var + self.eps), -self.clip,
                       self.clip).astype(np.float32)


def norm_stats_file(path: str | Path) -> Path:
    """The VecNormalize statistics that belong to a model file of a training run (both
    resolved): ``checkpoints/model_<N>_steps.zip`` has ``model_vecnormalize_<N>_steps.pkl``
    (SB3's CheckpointCallback), ``model.zip`` and ``eval/best_model.zip`` a
    ``vecnormalize.pkl`` beside them (the final statistics, and those of the best
    evaluation)."""
    p = Path(path).resolve()
    m = re.fullmatch(r"(.+)_(\d+)_steps\.zip", p.name)
    return p.with_name(f"{m[1]}_vecnormalize_{m[2]}_steps.pkl" if m else "vecnormalize.pkl")


def run_normalises(path: str | Path) -> str | None:
    """The ``normalize`` setting of the model's run (its ``config.json``, read as data:
    :func:`_run_config`; as text) when the run normalised the observations, else None (no
    run config, or no normalisation)."""
    cfg = _run_config(Path(path).resolve())
    if cfg is None:
        return None
    norm = cfg["hyperparameters"].get("normalize", False)
    kw = normalize_kwargs(norm)
    return repr(norm) if kw is not None and kw.get("norm_obs", True) else None


class SB3Policy:
    """A saved SB3 model (PPO, SAC, TD3, TQC or CrossQ; PPO-Lagrangian saves a PPO model),
    acting deterministically on observations normalised with its own statistics."""

    def __init__(self, path: str, trust_files: bool = False):
        import stable_baselines3 as sb3

        try:
            real = Path(path).resolve(strict=True)
        except (OSError, RuntimeError) as exc:
            raise InputError(f"{path}: cannot be read ({exc})") from None
        data = real.read_bytes()
        self.model = load_model(data, real)
        self.unpickled = self.model is None
        if self.model is None:                 # a pickled entry SB3 must unpickle itself
            data = read_verified(path, trust_files)
            classes = _sbx_class(real)
            classes = classes or [sb3.PPO, sb3.SAC, sb3.TD3]
            try:
                import sb3_contrib

                classes += [sb3_contrib.TQC, sb3_contrib.CrossQ]
            except ImportError:          # the [train] extra without sb3-contrib
                pass
            last = None
            for cls in classes:
                try:
                    self.model = cls.load(io.BytesIO(data), device="cpu")
                    break
                except Exception as exc:      # not this algorithm's file: try the next
                    last = exc
            else:
                raise InputError(f"{path}: not a PPO, SAC, TD3, TQC or CrossQ model ({last})")
        p = Path(path)
        # run folders hold model.zip (final) and eval/best_model.zip: name them by the run
        self.name = p.stem if p.stem not in ("model", "best_model") else (
            p.parent.name if p.stem == "model" else f"{p.parent.parent.name}_best")
        self.norm = None
        stats = norm_stats_file(path)
        if stats.with_suffix(".json").is_file():
            self.norm = JSONNormalizer(stats.with_suffix(".json"))
        elif stats.exists():
            self.norm = pickle.loads(read_verified(stats, trust_files))
            self.unpickled = True
        elif (how := run_normalises(path)) is not None:
            raise InputError(
                f"{path}: its run normalises the observations (config.json: normalize {how}), "
                f"but this model's VecNormalize statistics ({stats.name} beside it) are "
                "missing, and without them the policy would be scored on raw observations")

    def reset(self, env):
        pass

    def act(self, obs):
        if self.norm is not None:
            obs = self.norm.normalize_obs(obs)
        return self.model.predict(obs, deterministic=True)[0]


def _sbx_class(real: Path) -> list:
    """[sbx's class] of a model whose run trained it with ``--backend sbx`` (its config.json),
    else []."""
    cfg = _run_config(real)
    if cfg is None or cfg["args"].get("backend", "sb3") != "sbx":
        return []
    from airship_gym.benchmark.zoo import algo_class

    return [algo_class(cfg["args"].get("algo", ""), "sbx")]


def is_model(spec: str) -> bool:
    """Whether a policy spec names a model file (not a reference controller)."""
    return spec.endswith(".zip") or Path(spec).exists()


def run_residual(path: str | Path) -> tuple[str, float] | None:
    """(reference, scale) when the model's run (its ``config.json``, read as data:
    :func:`_run_config`) trained a residual on a reference controller (airship_gym.agents.residual),
    else None."""
    cfg = _run_config(Path(path).resolve())
    return None if cfg is None else residual_setting(cfg["hyperparameters"])


def load_policy(spec: str, trust_files: bool = False):
    """A reference controller of ``agents/`` by name, or a saved SB3 model by path
    (``trust_files``: without its run folder's seal; a residual run's model is flown on top
    of its reference controller)."""
    if is_model(spec):
        learned = SB3Policy(spec, trust_files)
        residual = run_residual(spec)
        if residual is None:
            return learned
        from airship_gym.agents.residual import ResidualPolicy

        return ResidualPolicy(learned, *residual)
    from airship_gym.agents.controllers import make_policy

    return make_policy(spec)
