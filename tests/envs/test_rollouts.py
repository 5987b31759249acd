"""Determinism, single vs vector equality, long random rollouts, and the physics of the load
term, the actuators, the metrics and the domain randomisation."""

import math

import gymnasium as gym
import numpy as np
import pytest

import airship_gym  # noqa: F401
from airship_gym.envs import ENV_IDS
from airship_gym.envs.core import STATUS, AirshipCore, randomised_constants
from airship_gym.envs.tasks import DOMAIN_RANDOMISATION
from airship_gym.model.constants import build

REASONS = set(STATUS[1:4])


def _rollout(env, seed, n, action_seed):
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(n):
        obs, r, te, tr, info = env.step(rng.uniform(-1, 1, env.action_space.shape)
                                        .astype(np.float32) * 0.4)
        out.append(np.concatenate([obs, [r, te, tr, info["load_ratio"]]]))
        if te or tr:
            obs, _ = env.reset()
            out.append(obs)
    return out


def test_same_seed_same_rollout_bit_for_bit():
    a = _rollout(gym.make("FlexAirship-v0"), 11, 1000, 0)
    b = _rollout(gym.make("FlexAirship-v0"), 11, 1000, 0)
    assert len(a) == len(b)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    c = _rollout(gym.make("FlexAirship-v0"), 12, 50, 0)
    assert not np.array_equal(a[0], c[0])


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_vector_rows_equal_single_envs_bit_for_bit(mode):
    """Row i of make_vec(reset(seed=s)) equals a single env reset with seed s + i, for 1000
    steps through episode ends (short episodes and large actions force resets)."""
    B, seed = 3, 5
    kw = {"episode_seconds": 20.0}
    venv = gym.make_vec("FlexAirshipGust-v0", num_envs=B, vectorization_mode="vector_entry_point",
                        autoreset_mode=mode, **kw)
    assert venv.metadata["autoreset_mode"].name == mode.upper()
    envs = [gym.make("FlexAirshipGust-v0", max_episode_steps=200, **kw) for _ in range(B)]
    obs, _ = venv.reset(seed=seed)
    single = [e.reset(seed=seed + i)[0] for i, e in enumerate(envs)]
    assert np.array_equal(obs, np.stack(single))
    rng = np.random.default_rng(1)
    pending = [False] * B
    n_done = 0
    for _ in range(1000):
        a = rng.uniform(-1, 1, (B, 3)).astype(np.float32)
        o, r, te, tr, info = venv.step(a)
        for i, e in enumerate(envs):
            if pending[i]:
                oi, _ = e.reset()
                ri, tei, tri = 0.0, False, False
            else:
                oi, ri, tei, tri, ii = e.step(a[i])
                if tei or tri:
                    n_done += 1
                    if mode == "same_step":
                        assert np.array_equal(info["final_obs"][i], oi)
                        oi, _ = e.reset()
            if mode == "next_step":
                pending[i] = tei or tri
            assert np.array_equal(o[i], oi) and r[i] == ri and te[i] == tei and tr[i] == tri
    assert n_done >= 5


def _random_rollouts(num_envs, steps):
    """``steps`` random-action steps of a vector env of ``num_envs`` per id: observations and
    rewards finite, episodes end only by the documented reasons or the time limit."""
    total = 0
    for env_id in ENV_IDS:
        venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
        venv.action_space.seed(0)
        obs, _ = venv.reset(seed=0)
        done_steps = 0
        for _ in range(steps):
            obs, r, te, tr, info = venv.step(venv.action_space.sample())
            done_steps += num_envs
            assert np.isfinite(obs).all() and np.isfinite(r).all()
            for i in np.flatnonzero(te):
                assert info["termination"][i] in REASONS
            for i in np.flatnonzero(tr):        # the time limit, with or without an end
                assert info["episode_steps"][i] == 600
        total += done_steps
    return total


def test_random_actions_all_ids_no_nan():
    """1.2 x 10^4 airship-steps: 610 steps of 4 airships per id, past the 600-step limit."""
    assert _random_rollouts(4, 610) >= 12_000


@pytest.mark.slow   # ~1 min; CI's slow stage
def test_random_actions_1e5_steps_all_ids_no_nan():
    assert _random_rollouts(16, 1250) >= 100_000


def _hold_trim_peak(env_id, **kw):
    env = gym.make(env_id, **kw)
    env.reset(seed=3)
    core = env.unwrapped.core
    hold = core.trim_a[0, core.active]          # hold the trim positions
    peak = 0.0
    for _ in range(600):
        _, _, te, tr, info = env.step(hold)
        peak = max(peak, info["load_ratio"])
        if te or tr:
            break
    return peak, core


def test_gust_raises_peak_bending_and_rigid_has_none():
    calm, core = _hold_trim_peak("FlexAirshipGust-v0", turbulence_w20=0.0, gust=False)
    gusty, _ = _hold_trim_peak("FlexAirshipGust-v0")
    assert gusty > calm + 0.05          # measured: docs/benchmark.md (loads table)
    rigid, rcore = _hold_trim_peak("FlexAirshipGust-v0", variant="rigid")
    assert rigid == 0.0 and np.all(rcore.last_moments == 0.0)
    qs, _ = _hold_trim_peak("FlexAirshipGust-v0", variant="quasi_static", turbulence_w20=0.0,
                            gust=False)
    assert qs > 0.2                   # the static aeroelastic deflection does bend the hull


def test_actuator_lag_and_rate_limit():
    """A 10 deg elevator command: the position follows y+ = c + (y - c) exp(-T/tau), capped
    at rate * T per step (airship file: 0.15 s, 20 deg/s): rate-limited first, then the lag.
    (A full 25 deg command wrinkles the hull within a second at these speeds.)"""
    env = gym.make("FlexAirshipPitch-v0")
    env.reset(seed=0)
    core = env.unwrapped.core
    y = core.act[0, 0]
    c = float(np.float32(0.4)) * core.limits[0]      # the action arrives as float32
    lag = math.exp(-0.1 / 0.15)
    limited = 0
    for _ in range(12):
        env.step(np.array([0.4, core.trim_a[0, 2]], dtype=np.float32))
        free = c + (y - c) * lag - y
        limited += abs(free) > math.radians(2.0)
        want = y + np.clip(free, -math.radians(2.0), math.radians(2.0))
        assert core.act[0, 0] == pytest.approx(want, rel=1e-12)
        y = want
    assert limited >= 2 and y == pytest.approx(c, rel=1e-3)


def test_episode_metrics_of_a_first_order_response():
    """Rise time 10-90 % of a first-order response is tau ln 9; no overshoot; settling
    (5 % band) tau ln 20 (to one step)."""
    core = AirshipCore(1, "speed", episode_seconds=30.0)
    core.reset_rows([0], [np.random.default_rng(0)])
    tau, n = 3.0, 300
    t = np.arange(n + 1) * core.T
    core.start[0, 0], core.cmd[0, 0] = 20.0, 24.0
    core.err_hist[0, :n + 1, 0] = -4.0 * np.exp(-t / tau)
    core.k[0] = n
    m = core.episode_metrics(0)
    assert m["rise_time_airspeed"] == pytest.approx(tau * math.log(9.0), abs=core.T)
    assert m["overshoot_airspeed"] == 0.0
    assert m["settling_time_airspeed"] == pytest.approx(tau * math.log(4.0 / 1.0), abs=core.T)


def test_domain_randomisation_scalings_are_exact(sky_flex):
    """ET x f scales K exactly (EI = pi R^3 ET; the mode shapes do not change): equal to a
    model rebuilt with the scaled ET. Every randomised episode gets its own factors."""
    c = sky_flex
    c2 = build("skyship500", "flexible", envelope_ET=1.2 * 433440.0)
    r = randomised_constants(c, 1.2, 1.0, 1.0)
    # off-diagonal K entries are round-off of the modal orthogonality, ~3e-9 of the diagonal
    # in both models (measured), hence the absolute part
    np.testing.assert_allclose(r.K, c2.K, rtol=1e-9, atol=1e-8 * np.abs(c2.K).max())
    np.testing.assert_allclose(r.M33, c2.M33, rtol=1e-9, atol=1e-12)
    r2 = randomised_constants(c, 1.0, 1.02, 0.95)
    assert r2.m == pytest.approx(1.02 * c.m) and r2.rho == pytest.approx(0.95 * c.rho)
    np.testing.assert_allclose(r2.M_rr, 0.95 * c.M_rr)
    env = gym.make("FlexAirship-v0", domain_randomisation=True, episode_seconds=2.0)
    seen = []
    for s in range(4):
        env.reset(seed=s)
        core = env.unwrapped.core
        seen.append(core.et[0])
        lo, hi = DOMAIN_RANDOMISATION["envelope_ET"]
        assert lo <= core.et[0] <= hi
        for _ in range(20):
            o, *_ = env.step(np.zeros(4, dtype=np.float32))
            assert np.isfinite(o).all()
    assert len(set(seen)) == 4


class _VectorRow(gym.Env):
    """Row 0 of a one-airship native vector env, seen as a single env (for Gymnasium's
    check_environments_match; next-step autoreset never triggers because the checker resets
    both envs itself when an episode ends)."""

    def __init__(self, env_id, **kw):
        self.venv = gym.make_vec(env_id, num_envs=1, vectorization_mode="vector_entry_point",
                                 **kw)
        self.action_space = self.venv.single_action_space
        self.observation_space = self.venv.single_observation_space

    def reset(self, *, seed=None, options=None):
        obs, _ = self.venv.reset(seed=None if seed is None else [seed])
        return obs[0], {}

    def step(self, action):
        o, r, te, tr, _ = self.venv.step(np.asarray(action)[None])
        return o[0], float(r[0]), bool(te[0]), bool(tr[0]), {}


@pytest.mark.parametrize("env_id", ["FlexAirship-v0", "FlexAirshipGust-v0"])
def test_vector_env_matches_single_env_with_gymnasium_checker(env_id):
    from gymnasium.utils.env_match import check_environments_match

    check_environments_match(gym.make(env_id).unwrapped, _VectorRow(env_id), num_steps=300,
                             seed=3, skip_render=True, info_comparison="skip")


def test_reward_is_the_sum_of_its_terms_and_a_failure_costs_the_rest_of_the_episode():
    """Full elevator wrinkles the hull within a second (docs/model.md); the failure term is then
    -(steps left) x (effort + 4 rate + load weights), so crashing never pays."""
    env = gym.make("FlexAirshipPitch-v0")
    env.reset(seed=3)
    core = env.unwrapped.core
    w = core.weights
    floor = w["effort"] + 4 * w["rate"] + w["load"]
    terms = ("tracking", "effort", "rate", "load", "failure")
    k, term = 0, False
    while not term and k < 100:
        _, r, term, _, info = env.step(np.array([1.0, 1.0], dtype=np.float32))
        k += 1
        assert r == pytest.approx(sum(info[f"reward_{t}"] for t in terms), abs=1e-12)
        if not term:
            assert info["reward_failure"] == 0.0
    assert term and info["termination"] == "wrinkling"
    assert info["reward_failure"] == pytest.approx(-(core.max_steps - k) * floor)
    # no failure term when it is switched off
    env = gym.make("FlexAirshipPitch-v0", reward_weights={"failure": 0.0})
    env.reset(seed=3)
    for _ in range(k):
        _, r, term, _, info = env.step(np.array([1.0, 1.0], dtype=np.float32))
    assert term and info["reward_failure"] == 0.0
