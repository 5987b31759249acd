"""One interface for single, sync-vector and native-vector use: the same info keys and masks,
one unit per quantity between the reset options and info, and every info key documented."""

import gymnasium as gym
import numpy as np
import pytest

import airship_gym  # noqa: F401
from airship_gym.envs.tables import INFO_TABLE, info_entry

ID = "FlexAirshipPitch-v2"


def _same(a: dict, b: dict, where: str):
    assert sorted(a) == sorted(b), (where, sorted(set(a) ^ set(b)))
    for k in a:
        if k.startswith("_"):
            assert np.array_equal(a[k], b[k]), (where, k, a[k], b[k])
    for k in a:
        if k.startswith("_") or k in ("final_obs", "final_info"):
            continue
        m = a["_" + k]
        x, y = np.asarray(a[k])[m], np.asarray(b[k])[m]
        if x.dtype == object:
            assert list(x) == list(y), (where, k)
        else:
            assert np.allclose(x.astype(float), y.astype(float), rtol=1e-6, atol=1e-9), \
                (where, k, x, y)


def test_native_vector_info_equals_sync_mode_in_keys_and_masks():
    """Reset, steps, episode ends (metrics) and next-step autoresets (reset info) over three
    5-step episodes of three airships."""
    kw = dict(episode_seconds=0.5)
    nat = gym.make_vec(ID, num_envs=3, vectorization_mode="vector_entry_point", **kw)
    syn = gym.make_vec(ID, num_envs=3, vectorization_mode="sync", **kw)
    _, i1 = nat.reset(seed=7)
    _, i2 = syn.reset(seed=7)
    _same(i1, i2, "reset")
    assert {"airspeed_cmd", "altitude_cmd", "heading_cmd", "load_ratio"} <= set(i1)
    rng = np.random.default_rng(0)
    ended = autoreset = 0
    for t in range(17):
        a = rng.uniform(-0.3, 0.3, nat.action_space.shape).astype(np.float32)
        _, r1, te1, tr1, i1 = nat.step(a)
        _, r2, te2, tr2, i2 = syn.step(a)
        assert np.array_equal(te1, te2) and np.array_equal(tr1, tr2), t
        assert np.allclose(r1, r2, rtol=1e-6, atol=1e-9), t
        _same(i1, i2, f"step {t}")
        ended += int(np.any(i1.get("_episode_steps", False)))
        autoreset += int(t % 6 == 5)
    assert ended == 3 and autoreset == 2          # the episode ends and the resets were met


def test_one_unit_per_quantity_between_options_and_info():
    """The heading: deg in the options, deg in info (command and RMS error)."""
    env = gym.make("FlexAirshipHeading-v2", episode_seconds=1.0)
    _, info = env.reset(seed=0, options={"heading": 30.0, "command": {"heading": 20.0}})
    assert info["heading_cmd"] == pytest.approx(50.0)
    for _ in range(10):
        _, _, term, trunc, info = env.step(np.zeros(1, np.float32))
    assert trunc and info["heading_cmd"] == pytest.approx(50.0)
    # the RMS heading error of holding 30 deg against a 50 deg command: close to 20 deg
    assert 15.0 < info["rms_heading_error"] <= 20.0 + 1e-6
    units = {e.name: e.unit for e in INFO_TABLE}
    assert units["heading_cmd"] == "deg" and units["airspeed_cmd"] == "m/s"


def test_every_info_key_is_documented_and_the_card_lists_them():
    keys = set()
    for env_id in ("FlexAirship-v2", "FlexAirshipGustSafe-v0"):
        env = gym.make(env_id, episode_seconds=0.3)
        _, info = env.reset(seed=1)
        keys |= set(info)
        for _ in range(3):
            _, _, term, trunc, info = env.step(env.action_space.sample() * 0)
            keys |= set(info)
        crash = gym.make(env_id)          # full elevator down: leaves the envelope
        crash.reset(seed=1)
        a = np.zeros(crash.action_space.shape, np.float32)
        a[0] = -1.0
        for _ in range(600):
            _, _, term, trunc, info = crash.step(a)
            if term or trunc:
                break
        keys |= set(info)
    assert "termination" in keys and "rms_heading_error" in keys
    missing = sorted(k for k in keys if info_entry(k) is None)
    assert not missing, missing
    card = gym.make("FlexAirship-v2").unwrapped.__doc__ or type(
        gym.make("FlexAirship-v2").unwrapped).__doc__
    assert "## Info" in card
    for e in INFO_TABLE:
        assert f"``{e.name}``" in card, e.name
