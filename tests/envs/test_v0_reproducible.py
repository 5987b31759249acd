"""The -v0 ids keep the physics of issues 2-13 (Gymnasium's versioning rule: the issue 14
changes are -v1). ``data/v0_rollouts_before_issue_14.json`` was written with the code before
issue 14 (commit bee95aa) by exactly this rollout: every 50th observation, the summed reward,
the load ratios and the episode ends. On this machine the code of issue 14 reproduces it bit
for bit; the comparison allows round-off (1e-6 relative) because the hull's added mass comes
from a BEM solve whose last bits may differ on another machine or with a cold cache."""

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import airship_gym  # noqa: F401  (registers the ids)

BEFORE = json.loads((Path(__file__).parent / "data" / "v0_rollouts_before_issue_14.json")
                    .read_text())


def fingerprint(env_id: str, steps: int = 300) -> dict:
    env = gym.make(env_id)
    rng = np.random.default_rng(7)
    env.reset(seed=3)
    rows, rew, lr, ends = [], [], [], []
    for k in range(steps):
        a = rng.uniform(-0.5, 0.5, env.action_space.shape).astype(np.float32)
        obs, r, te, tr, info = env.step(a)
        rew.append(float(r))
        lr.append(float(info["load_ratio"]))
        if k % 50 == 49:
            rows.append([float(v) for v in obs])
        if te or tr:
            ends.append([k, bool(te), bool(tr)])
            env.reset()
    env.close()
    return {"obs_every_50": rows, "reward_sum": float(np.sum(rew)), "load_ratio_max": max(lr),
            "load_ratio_sum": float(np.sum(lr)), "ends": ends}


@pytest.mark.filterwarnings("ignore:.*out of date.*")
@pytest.mark.parametrize("env_id", sorted(BEFORE))
def test_v0_rollouts_unchanged_since_before_issue_14(env_id):
    now, before = fingerprint(env_id), BEFORE[env_id]
    assert now["ends"] == before["ends"]
    np.testing.assert_allclose(now["obs_every_50"], before["obs_every_50"], rtol=1e-6,
                               atol=1e-9)
    for k in ("reward_sum", "load_ratio_max", "load_ratio_sum"):
        assert now[k] == pytest.approx(before[k], rel=1e-6), k
