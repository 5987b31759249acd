"""The -v0 ids keep the physics of issues 2-13 bit for bit (Gymnasium's versioning rule: the
issue 14 changes are -v1). The hashes were made with the code before issue 14 (commit bee95aa)
by exactly this rollout."""

import hashlib

import gymnasium as gym
import numpy as np
import pytest

import airship_gym  # noqa: F401  (registers the ids)

BEFORE_ISSUE_14 = {
    "FlexAirshipGust-v0": "9ecc839902e9b383d5f820767aacb45688ebb39ae2f95444c14a948cdb2c958c",
    "FlexAirship-v0": "f11a0f5e096321505e2b7eed4c642c9e5c4488eb3fb188201f6afcbf95b6c701",
}


def rollout_hash(env_id: str, steps: int = 300) -> str:
    """sha256 of a seeded rollout: observations, rewards, flags and the peak load ratio."""
    env = gym.make(env_id)
    rng = np.random.default_rng(7)
    h = hashlib.sha256()
    obs, _ = env.reset(seed=3)
    h.update(np.asarray(obs, dtype=np.float64).tobytes())
    for _ in range(steps):
        a = rng.uniform(-0.5, 0.5, env.action_space.shape).astype(np.float32)
        obs, r, term, trunc, info = env.step(a)
        h.update(np.asarray(obs, dtype=np.float64).tobytes())
        h.update(np.float64(r).tobytes())
        h.update(bytes([term, trunc]))
        h.update(np.float64(info["load_ratio"]).tobytes())
        if term or trunc:
            obs, _ = env.reset()
    env.close()
    return h.hexdigest()


@pytest.mark.filterwarnings("ignore:.*out of date.*")
@pytest.mark.parametrize("env_id", sorted(BEFORE_ISSUE_14))
def test_v0_rollouts_bit_identical_to_before_issue_14(env_id):
    assert rollout_hash(env_id) == BEFORE_ISSUE_14[env_id]
