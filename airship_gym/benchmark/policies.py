"""Policies the protocol evaluates: the reference controllers of ``agents/`` by name, and
Stable-Baselines3 models saved by a training run.

A model file and its VecNormalize statistics are pickles; both are read through
:func:`airship_gym.benchmark.runs.read_verified` (symlinks resolved, the bytes checked
against the run folder's sealed manifest, then loaded from those bytes), and the statistics
are looked up beside the model's *resolved* location, so a link to a genuine model cannot
pair it with foreign statistics.
"""

from __future__ import annotations

import io
import json
import pickle
import re
from pathlib import Path

from airship_gym.benchmark.runs import read_verified, run_folder
from airship_gym.benchmark.zoo import InputError, normalize_kwargs

__all__ = ["SB3Policy", "is_model", "load_policy", "norm_stats_file", "run_normalises"]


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
    """The ``normalize`` setting of the model's run (its ``config.json``, as text) when the
    run normalised the observations, else None (no run folder, or no normalisation)."""
    run = run_folder(path)
    cfg = run / "config.json" if run is not None else None
    if cfg is None or not cfg.is_file():
        return None
    try:
        norm = json.loads(cfg.read_text()).get("hyperparameters", {}).get("normalize", False)
    except (OSError, UnicodeDecodeError, ValueError, AttributeError) as exc:
        raise InputError(f"{cfg} is not readable JSON ({exc})") from None
    kw = normalize_kwargs(norm)
    return repr(norm) if kw is not None and kw.get("norm_obs", True) else None


class SB3Policy:
    """A saved SB3 model (PPO, SAC, TD3, TQC or CrossQ; PPO-Lagrangian saves a PPO model),
    acting deterministically on observations normalised with its own statistics."""

    def __init__(self, path: str, trust_files: bool = False):
        import stable_baselines3 as sb3

        data = read_verified(path, trust_files)
        classes = [sb3.PPO, sb3.SAC, sb3.TD3]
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
        if stats.exists():
            self.norm = pickle.loads(read_verified(stats, trust_files))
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


def is_model(spec: str) -> bool:
    """Whether a policy spec names a model file (not a reference controller)."""
    return spec.endswith(".zip") or Path(spec).exists()


def load_policy(spec: str, trust_files: bool = False):
    """A reference controller of ``agents/`` by name, or a saved SB3 model by path
    (``trust_files``: without its run folder's seal)."""
    if is_model(spec):
        return SB3Policy(spec, trust_files)
    from agents.controllers import make_policy

    return make_policy(spec)
