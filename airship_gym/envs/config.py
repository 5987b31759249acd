"""The environments' keyword arguments, validated once, here: :class:`EnvConfig`.

Every kwarg of ``gymnasium.make(id, **kwargs)`` / ``make_vec`` (but ``render_mode`` and the
vector env's own ``num_envs``/``autoreset_mode``) passes through :meth:`EnvConfig.from_kwargs`,
which checks its type and bounds and raises ``TypeError`` (wrong type) or ``ValueError`` (out
of range, unknown name) naming the argument. Nothing is coerced silently: ``"0.01"`` is not a
number, ``2.5`` is not a mode count, ``"false"`` is not a boolean.

### Episode length
The episode ends at the first of two limits: ``episode_seconds`` (x ``control_rate``; 60 s
unless set) and the ``max_episode_steps`` kwarg (the vector env's, which ``make_vec`` fills
with the registered 600 steps or its own; a directly constructed env's). ``gymnasium.make``
keeps its own ``max_episode_steps`` for the ``TimeLimit`` it wraps around the single env,
which the environment cannot see: there the environment's length is ``episode_seconds``
alone, and a shorter ``TimeLimit`` truncates without the episode metrics (the env warns at a
reset, naming the ``episode_seconds`` to set). An ``episode_seconds`` longer than the limit
warns, naming both and the ``max_episode_steps`` to pass.

Bounds are tagged: [bound] a limit of the code or of memory, [E] an engineering range.
"""

from __future__ import annotations

import math
import numbers
import os
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from airship_gym.envs.tasks import (
    DEFAULT_REWARD_WEIGHTS,
    DOMAIN_RANDOMISATION,
    REWARD_VERSION,
    REWARD_VERSIONS,
)
from airship_gym.model.constants import TERMS, VARIANTS

__all__ = ["EnvConfig", "VARIANTS", "ELASTIC_OBS", "MAX_EPISODE_STEPS", "DEFAULT_EPISODE_SECONDS",
           "episode_steps"]

ELASTIC_OBS = ("bending", "modal", "none")
DEFAULT_EPISODE_SECONDS = 60.0
# [bound] the metrics keep every step's tracking errors (24 bytes a step per airship): 10^6
# steps (28 h at 10 Hz) is 24 MB an airship
MAX_EPISODE_STEPS = 1_000_000
MAX_HISTORY_BYTES = 4 * 2**30   # [bound] all airships' error histories together (4 GiB)
MAX_N_MODES = 8                 # [bound] structure.beam_modes computes 1..8 modes per plane
MAX_SENSORS = 64                # [bound] fewer than the load stations of any mesh used here
MAX_CONTROL_RATE = 1000.0       # [bound] Hz; the physics step is at most dt = 1 ms here anyway
MAX_WIND = 40.0                 # [E] m/s steady wind: above any airship's airspeed envelope
MAX_W20 = 30.0                  # [E] m/s: above MIL-F-8785C "severe" (W20 = 45 kt = 23 m/s)
MAX_COST_BUDGET = 1.0e6         # [bound] above any episode's cost (<= 1 a step, 10^6 steps)


def _is_real(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _real(name: str, v, lo: float | None = None, hi: float | None = None, *,
          lo_open: bool = False) -> float:
    if not _is_real(v):
        raise TypeError(f"{name} must be a number, got {type(v).__name__} {v!r}")
    x = float(v)
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {v!r}")
    if lo is not None and (x <= lo if lo_open else x < lo):
        raise ValueError(f"{name} must be {'>' if lo_open else '>='} {lo:g}, got {v!r}")
    if hi is not None and x > hi:
        raise ValueError(f"{name} must be <= {hi:g}, got {v!r}")
    return x


def _int(name: str, v, lo: int, hi: int) -> int:
    if not isinstance(v, numbers.Integral) or isinstance(v, bool):
        raise TypeError(f"{name} must be a whole number, got {type(v).__name__} {v!r}")
    i = int(v)
    if not lo <= i <= hi:
        raise ValueError(f"{name} must be in {lo}..{hi}, got {v!r}")
    return i


def _choice(name: str, v, options: Sequence[str]) -> str:
    if not isinstance(v, str):
        raise TypeError(f"{name} must be one of {list(options)}, got {type(v).__name__} {v!r}")
    if v not in options:
        raise ValueError(f"{name} must be one of {list(options)}, got {v!r}")
    return v


def _opt_bool(name: str, v) -> bool | None:
    if v is None:
        return None
    if isinstance(v, np.bool_):
        return bool(v)
    if not isinstance(v, bool):
        raise TypeError(f"{name} must be True, False or None, got {type(v).__name__} {v!r}")
    return v


def episode_steps(episode_seconds, control_rate, max_episode_steps) -> int:
    """The episode length in control steps (module docstring). ``episode_seconds`` and
    ``max_episode_steps`` are None where nobody set them."""
    rate = float(control_rate)
    if max_episode_steps is not None:
        n = _int("max_episode_steps", max_episode_steps, 1, MAX_EPISODE_STEPS)
        if episode_seconds is not None:
            m = round(float(episode_seconds) * rate)
            if m > n:
                warnings.warn(
                    f"episode_seconds={episode_seconds!r} asks for {m} steps at {rate:g} Hz, "
                    f"but the time limit max_episode_steps={n} ends the episode first: pass "
                    f"max_episode_steps={m} to gymnasium.make / make_vec as well",
                    UserWarning, stacklevel=2)
            return min(n, max(m, 1))
        return n
    secs = DEFAULT_EPISODE_SECONDS if episode_seconds is None else float(episode_seconds)
    n = round(secs * rate)
    if not 1 <= n <= MAX_EPISODE_STEPS:
        raise ValueError(f"episode_seconds={secs:g} at control_rate={rate:g} Hz gives {n} steps; "
                         f"it must give 1..{MAX_EPISODE_STEPS}")
    return n


@dataclass(frozen=True)
class EnvConfig:
    """The validated configuration of one environment (module docstring; the meaning of each
    field is in the environments' docstring, ``help(FlexAirshipEnv)``)."""

    variant: str = "flexible"
    ship: str = "skyship500"
    n_modes: int = 2
    control_rate: float = 10.0
    dt: float = 0.01
    episode_seconds: float | None = None
    max_episode_steps: int | None = None
    reward_weights: Mapping[str, float] = field(default_factory=dict)
    reward_version: int = REWARD_VERSION
    cost_budget: float | None = None
    elastic_obs: str = "bending"
    n_sensors: int = 4
    load_limit: float = 0.7
    failure_cost: bool = False
    wind_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)
    turbulence_w20: float | None = None
    gust: bool | None = None
    domain_randomisation: bool | Mapping[str, tuple[float, float]] = False
    terms: Mapping[str, bool] = field(default_factory=dict)

    @property
    def steps(self) -> int:
        """Episode length in control steps."""
        return episode_steps(self.episode_seconds, self.control_rate, self.max_episode_steps)

    @classmethod
    def from_kwargs(cls, **kw) -> EnvConfig:
        """Validate the kwargs (module docstring); unknown names are an error."""
        known = {f for f in cls.__dataclass_fields__}
        unknown = sorted(set(kw) - known)
        if unknown:
            raise TypeError(f"unknown environment argument(s) {unknown}; known: {sorted(known)}")
        d = dict(kw)
        out: dict = {}
        out["variant"] = _choice("variant", d.get("variant", "flexible"), VARIANTS)
        ship = d.get("ship", "skyship500")
        if not isinstance(ship, str | os.PathLike):
            raise TypeError(f"ship must be a shipped name or a path, got {type(ship).__name__}")
        out["ship"] = os.fspath(ship)
        out["n_modes"] = _int("n_modes", d.get("n_modes", 2), 1, MAX_N_MODES)
        out["control_rate"] = _real("control_rate", d.get("control_rate", 10.0), 0.0,
                                    MAX_CONTROL_RATE, lo_open=True)
        out["dt"] = _real("dt", d.get("dt", 0.01), 0.0, lo_open=True)
        if out["dt"] > 1.0 / out["control_rate"]:
            raise ValueError(f"dt={out['dt']:g} s is longer than the control step "
                             f"1 / control_rate = {1.0 / out['control_rate']:g} s")
        es = d.get("episode_seconds")
        out["episode_seconds"] = None if es is None else _real("episode_seconds", es, 0.0,
                                                               lo_open=True)
        mes = d.get("max_episode_steps")
        out["max_episode_steps"] = (None if mes is None else
                                    _int("max_episode_steps", mes, 1, MAX_EPISODE_STEPS))
        out["reward_weights"] = {
            k: _real(f"reward_weights[{k!r}]", v)
            for k, v in _known_items("reward_weights", d.get("reward_weights") or {},
                                     DEFAULT_REWARD_WEIGHTS, "reward term")}
        rv = d.get("reward_version", REWARD_VERSION)
        if not isinstance(rv, numbers.Integral) or isinstance(rv, bool):
            raise TypeError(f"reward_version must be one of {sorted(REWARD_VERSIONS)}, got "
                            f"{type(rv).__name__} {rv!r}")
        if int(rv) not in REWARD_VERSIONS:
            raise ValueError(f"reward_version must be one of {sorted(REWARD_VERSIONS)}, got "
                             f"{rv!r}")
        out["reward_version"] = int(rv)
        cb = d.get("cost_budget")
        out["cost_budget"] = None if cb is None else _real("cost_budget", cb, 0.0,
                                                           MAX_COST_BUDGET)
        out["elastic_obs"] = _choice("elastic_obs", d.get("elastic_obs", "bending"), ELASTIC_OBS)
        out["n_sensors"] = _int("n_sensors", d.get("n_sensors", 4), 1, MAX_SENSORS)
        out["load_limit"] = _real("load_limit", d.get("load_limit", 0.7), 0.0, 1.0, lo_open=True)
        fc = d.get("failure_cost", False)
        if not isinstance(fc, bool | np.bool_):
            raise TypeError(f"failure_cost must be True or False, got {type(fc).__name__} {fc!r}")
        out["failure_cost"] = bool(fc)
        w = d.get("wind_ned", (0.0, 0.0, 0.0))
        if isinstance(w, str | bytes | Mapping) or not hasattr(w, "__len__"):
            raise TypeError(f"wind_ned must be 3 numbers (north, east, down) [m/s], got {w!r}")
        w = tuple(w)
        if len(w) != 3:
            raise ValueError(f"wind_ned must be 3 numbers (north, east, down) [m/s], got {w!r}")
        out["wind_ned"] = tuple(_real(f"wind_ned[{i}]", v, -MAX_WIND, MAX_WIND)
                                for i, v in enumerate(w))
        t = d.get("turbulence_w20")
        out["turbulence_w20"] = None if t is None else _real("turbulence_w20", t, 0.0, MAX_W20)
        out["gust"] = _opt_bool("gust", d.get("gust"))
        out["domain_randomisation"] = _domain_randomisation(d.get("domain_randomisation", False))
        out["terms"] = {}
        for k, v in _known_items("terms", d.get("terms") or {}, dict.fromkeys(TERMS),
                                 "force term"):
            if not isinstance(v, bool | np.bool_):
                raise TypeError(f"terms[{k!r}] must be True or False, got {type(v).__name__} "
                                f"{v!r}")
            out["terms"][k] = bool(v)
        cfg = cls(**out)
        cfg.steps                                   # noqa: B018 (validates the episode length)
        return cfg


def _known_items(name: str, value, known: Mapping, what: str):
    """The items of the dict ``value``, each key checked against ``known``."""
    if not isinstance(value, Mapping):
        raise TypeError(f"{name} must be a dict of {what} -> value, got "
                        f"{type(value).__name__} {value!r}")
    for k in value:
        if k not in known:
            raise ValueError(f"{name}: unknown {what} {k!r}; known: {sorted(known)}")
    return value.items()


def _domain_randomisation(dr):
    if dr is None or dr is False:
        return False
    if dr is True or isinstance(dr, np.bool_):
        return bool(dr)
    if not isinstance(dr, Mapping):
        raise TypeError(f"domain_randomisation must be True, False or a dict of ranges, got "
                        f"{type(dr).__name__} {dr!r}")
    ranges = {}
    for k, v in _known_items("domain_randomisation", dr, DOMAIN_RANDOMISATION, "range"):
        if isinstance(v, str | bytes) or not hasattr(v, "__len__") or len(v) != 2:
            raise ValueError(f"domain_randomisation[{k!r}] must be a range (lo, hi), got {v!r}")
        lo = _real(f"domain_randomisation[{k!r}] lo", v[0])
        hi = _real(f"domain_randomisation[{k!r}] hi", v[1])
        if lo > hi:
            raise ValueError(f"domain_randomisation[{k!r}] must be a range lo <= hi, got {v!r}")
        if k == "wind_w20":
            if lo < 0 or hi > MAX_W20:
                raise ValueError(f"domain_randomisation['wind_w20'] must lie in 0..{MAX_W20:g} m/s,"
                                 f" got {v!r}")
        elif lo <= 0:
            raise ValueError(f"domain_randomisation[{k!r}] factors must be > 0, got {v!r}")
        elif hi > 10.0:                  # [bound] a factor of 10 is no longer a scatter
            raise ValueError(f"domain_randomisation[{k!r}] factors must be <= 10, got {v!r}")
        ranges[k] = (lo, hi)
    return ranges
