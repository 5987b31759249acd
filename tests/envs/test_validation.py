"""The environments' input: episode length (one rule for single and vector envs), stepping
before reset, and named errors for bad kwargs, seeds and actions (with property-based tests
over kwargs and actions)."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import TimeLimit
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import airship_gym  # noqa: F401  (registers the ids)
from airship_gym.envs.config import MAX_EPISODE_STEPS, EnvConfig
from airship_gym.envs.core import AirshipCore

ID = "FlexAirshipSpeed-v0"       # one action (thrust): the cheapest task to step


def _run(env, limit=5000):
    """Steps until the episode ends: (steps, the last info)."""
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    for i in range(limit):
        _, _, term, trunc, info = env.step(zero)
        if term or trunc:
            return i + 1, trunc, info
    raise AssertionError("episode did not end")


# ------------------------------------------------------------------ episode length
@pytest.mark.parametrize("kwargs, steps, limit", [
    ({}, 600, 600),
    ({"episode_seconds": 2.0}, 20, 600),             # ends before the registered limit
    ({"episode_seconds": 100.0, "max_episode_steps": 1000}, 1000, 1000),
    ({"episode_seconds": 30.0, "max_episode_steps": 1000}, 300, 1000),
])
def test_single_env_episode_ends_at_its_own_length(kwargs, steps, limit):
    """The environment ends the episode (with its metrics) at its own length,
    ``episode_seconds``, inside make's TimeLimit; ``spec.max_episode_steps`` is the
    TimeLimit's, as Gymnasium reports it."""
    env = gym.make(ID, **kwargs)
    assert env.spec.max_episode_steps == limit
    n, trunc, info = _run(env)
    assert (n, trunc) == (steps, True) and env.unwrapped.max_episode_steps == steps
    assert info["episode_steps"] == steps      # the last step carries the metrics
    assert "rms_airspeed_error" in info and "peak_load_ratio" in info


def test_the_registry_advertises_the_limit_make_applies():
    for env_id in gym.registry:
        if env_id.startswith("FlexAirship"):
            spec = gym.spec(env_id)
            assert spec.max_episode_steps == 600, env_id
            env = gym.make(env_id)
            assert isinstance(env, TimeLimit) and env.spec.max_episode_steps == 600
            assert env.unwrapped.max_episode_steps == 600


def test_the_environment_reads_no_call_frames():
    """The episode length comes from the environment's own configuration, not from the
    wrappers on the call path (no frame inspection anywhere in the environments)."""
    from pathlib import Path

    import airship_gym.envs as envs

    for f in Path(envs.__file__).parent.glob("*.py"):
        src = f.read_text()
        assert "_getframe" not in src and "f_back" not in src and "inspect.stack" not in src, f


@pytest.mark.parametrize("make, cut, fix", [
    (lambda: gym.make(ID, max_episode_steps=40), 40, "episode_seconds=4 "),
    (lambda: TimeLimit(gym.make(ID), 25), 25, "episode_seconds=2.5 "),
])
def test_a_shorter_time_limit_cuts_the_episode_and_warns_once(make, cut, fix):
    """A TimeLimit shorter than the episode (the environment cannot see it) truncates without
    the episode metrics; once two episodes in a row are cut at the same step, the reset warns,
    naming the episode_seconds to set, and only once."""
    env = make()
    n, trunc, info = _run(env)
    assert (n, trunc) == (cut, True) and "episode_steps" not in info
    assert env.unwrapped.max_episode_steps == 600
    n, _, _ = _run(env)                          # the first cut alone: a reset like any other
    assert n == cut
    with pytest.warns(UserWarning, match=f"reset after {cut} of its 600 steps without "
                                         f"ending; .*{fix}"):
        env.reset(seed=0)
    for _ in range(cut):
        env.step(np.zeros(env.action_space.shape, dtype=np.float32))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env.reset(seed=0)
    short = gym.make(ID, max_episode_steps=cut, episode_seconds=cut / 10)
    for _ in range(3):                           # the same length set on the environment
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            n, trunc, info = _run(short)
        assert (n, trunc, info["episode_steps"]) == (cut, True, cut)


def test_resets_mid_episode_at_other_steps_do_not_warn():
    env = gym.make(ID)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for k in (1, 5, 9, 3, 0, 7):
            env.reset(seed=k)
            for _ in range(k):
                env.step(np.zeros(env.action_space.shape, dtype=np.float32))


def test_a_longer_episode_seconds_than_the_limit_warns_naming_both():
    """The vector env knows make_vec's limit and warns at once; the single env meets make's
    TimeLimit only when it cuts the episode at the registered length, and warns at the next
    reset, naming the max_episode_steps to pass."""
    with pytest.warns(UserWarning, match="episode_seconds=100.0 asks for 1000 steps.*"
                                         "max_episode_steps=1000"):
        venv = gym.make_vec(ID, num_envs=2, episode_seconds=100.0)
    assert venv.spec.max_episode_steps == 600
    env = gym.make(ID, episode_seconds=100.0)
    assert env.spec.max_episode_steps == 600 and env.unwrapped.max_episode_steps == 1000
    n, trunc, info = _run(env)
    assert (n, trunc) == (600, True) and "episode_steps" not in info
    with pytest.warns(UserWarning, match="reset after 600 of its 1000 steps without ending; "
                                         "gymnasium.make's TimeLimit ends the episode at the "
                                         "registered 600 steps.*max_episode_steps=1000"):
        env.reset(seed=0)


@pytest.mark.parametrize("kwargs, steps", [({}, 600), ({"max_episode_steps": 1000}, 1000),
                                           ({"episode_seconds": 2.0}, 20)])
def test_vector_env_episode_ends_at_the_first_limit(kwargs, steps):
    env = gym.make_vec(ID, num_envs=2, **kwargs)
    assert env.spec.max_episode_steps == steps
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, dtype=np.float32)
    n = 0
    while n < steps + 1:
        _, _, term, trunc, info = env.step(zero)
        n += 1
        assert not term.any()
        if trunc.any():
            break
    assert n == steps and trunc.all()
    assert np.all(info["episode_steps"] == steps) and info["_episode_steps"].all()


def test_episode_length_bounds_are_named():
    with pytest.raises(ValueError, match="episode_seconds=1e\\+12"):
        gym.make(ID, episode_seconds=1e12)                # was a MemoryError
    with pytest.raises(ValueError, match="max_episode_steps"):
        gym.make_vec(ID, num_envs=2, max_episode_steps=MAX_EPISODE_STEPS + 1)
    with pytest.raises(ValueError, match="GiB"):
        AirshipCore(30000, "speed", max_episode_steps=MAX_EPISODE_STEPS)


# ------------------------------------------------------------------ step before reset
def test_vector_env_step_before_reset_raises():
    env = gym.make_vec(ID, num_envs=2)
    with pytest.raises(RuntimeError, match="reset"):        # was a reward of -747.75
        env.step(np.zeros((2, 1), dtype=np.float32))


def test_unwrapped_step_before_reset_raises():
    env = gym.make(ID).unwrapped
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(1, dtype=np.float32))


# ------------------------------------------------------------------ named errors
@pytest.mark.parametrize("kw, exc, name", [
    ({"gust": "false"}, TypeError, "gust"),                  # was: gusts on
    ({"dt": "0.01"}, TypeError, "dt"),                       # was: unnamed isfinite error
    ({"n_sensors": 10**7}, ValueError, "n_sensors"),         # was accepted
    ({"n_modes": 2.5}, TypeError, "n_modes"),                # was: 2
    ({"n_modes": 0}, ValueError, "n_modes"),
    ({"control_rate": float("inf")}, ValueError, "control_rate"),
    ({"dt": 0.5}, ValueError, "dt"),                         # above the control step
    ({"load_limit": 1.5}, ValueError, "load_limit"),
    ({"wind_ned": (1.0, 2.0)}, ValueError, "wind_ned"),
    ({"wind_ned": "north"}, TypeError, "wind_ned"),
    ({"turbulence_w20": -1.0}, ValueError, "turbulence_w20"),
    ({"reward_weights": {"load": float("nan")}}, ValueError, "load"),
    ({"reward_weights": {"speed": 1.0}}, ValueError, "speed"),
    ({"domain_randomisation": {"mass_scale": (2.0, 1.0)}}, ValueError, "mass_scale"),
    ({"domain_randomisation": "yes"}, TypeError, "domain_randomisation"),
    ({"variant": "stiff"}, ValueError, "variant"),
    ({"elastic_obs": 3}, TypeError, "elastic_obs"),
    ({"wingspan": 3}, TypeError, "wingspan"),
])
def test_bad_kwargs_are_named(kw, exc, name):
    with pytest.raises(exc, match=name):
        gym.make(ID, **kw)


def test_numpy_scalars_are_accepted():
    cfg = EnvConfig.from_kwargs(n_modes=np.int64(2), dt=np.float64(0.01), gust=np.bool_(True),
                                control_rate=np.float32(10.0))
    assert (cfg.n_modes, cfg.dt, cfg.gust) == (2, 0.01, True)


def test_vector_seeds_and_action_shapes():
    env = gym.make_vec(ID, num_envs=2)
    obs, _ = env.reset(seed=np.int64(5))                    # was a TypeError
    ref = gym.make_vec(ID, num_envs=2)
    np.testing.assert_array_equal(obs, ref.reset(seed=5)[0])
    for bad in ("5", 1.5, [1, 2, 3]):
        with pytest.raises((TypeError, ValueError), match="seed"):
            env.reset(seed=bad)
    with pytest.raises(ValueError, match=r"\(2, 1\).*got shape \(4,\)"):   # said (4, 1)
        env.step(np.zeros(4))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.full((2, 1), np.nan))
    with pytest.raises(TypeError, match="real numbers"):      # was numpy's float() error
        env.step(np.array([["up"], ["down"]]))
    env.step(np.zeros(2))                      # one channel: (num_envs,) is taken


def test_single_env_action_shapes():
    env = gym.make(ID)
    env.reset(seed=0)
    for ok in (np.zeros(1), np.zeros((1, 1)), np.float32(0.0)):   # one channel
        env.step(ok)
    with pytest.raises(ValueError, match=r"must have shape \(1,\) \(thrust\), got shape "
                                         r"\(2,\)"):
        env.step(np.zeros(2))


# ------------------------------------------------------------------ property-based
_ANY = st.one_of(st.none(), st.booleans(), st.integers(-10**9, 10**9),
                 st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8),
                 st.lists(st.floats(allow_nan=True), max_size=4),
                 st.dictionaries(st.text(max_size=8), st.floats(allow_nan=True), max_size=3))
_KEYS = sorted(EnvConfig.__dataclass_fields__) + ["not_an_argument"]


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.sampled_from(_KEYS), _ANY, max_size=4))
def test_any_kwargs_validate_or_raise_a_named_error(kw):
    """Whatever the kwargs, EnvConfig returns a config or raises TypeError/ValueError naming
    one of the arguments given (or the episode length they make)."""
    try:
        cfg = EnvConfig.from_kwargs(**kw)
    except (TypeError, ValueError) as exc:
        msg = str(exc)
        assert any(k in msg for k in kw) or "steps" in msg, msg
        return
    assert 1 <= cfg.steps <= MAX_EPISODE_STEPS
    assert math.isfinite(cfg.dt) and cfg.dt > 0 and cfg.n_modes >= 1


_ENV: dict = {}


def _speed_env():
    if "env" not in _ENV:
        env = gym.make("FlexAirshipPitch-v0").unwrapped
        env.reset(seed=1)
        _ENV["env"] = env
    return _ENV["env"]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), min_size=2,
                max_size=2))
def test_any_action_steps_finitely_or_raises(a):
    """Any action: a finite observation and reward (out-of-range values clipped), or a
    ValueError for a non-finite one; never NaN."""
    env = _speed_env()
    act = np.array(a, dtype=np.float32)
    if not np.all(np.isfinite(act)):
        with pytest.raises(ValueError, match="finite"):
            env.step(act)
        return
    obs, r, term, trunc, _ = env.step(act)
    assert np.all(np.isfinite(obs)) and math.isfinite(r)
    if term or trunc:
        env.reset()


def test_terms_switch_force_terms_by_name():
    """``terms`` switches force terms of the model (the -v0 ids turn the gust strip load off)."""
    cfg = EnvConfig.from_kwargs(terms={"gust": False, "viscous": np.bool_(True)})
    assert cfg.terms == {"gust": False, "viscous": True}
    with pytest.raises(ValueError, match="terms: unknown force term 'wings'"):
        EnvConfig.from_kwargs(terms={"wings": False})
    with pytest.raises(TypeError, match=r"terms\['gust'\] must be True or False, got str"):
        EnvConfig.from_kwargs(terms={"gust": "off"})
    with pytest.raises(TypeError, match="terms must be a dict"):
        EnvConfig.from_kwargs(terms=["gust"])
