"""The constrained (safe-RL) side of the environments: the Safety-Gymnasium step.

Safety-Gymnasium's environments step as ``(obs, reward, cost, terminated, truncated, info)``,
and safe-RL libraries built on it (OmniSafe, FSRL, SafePO) expect that six-tuple.
:class:`SafetyGymnasiumStep` gives any airship_gym id that step, the cost taken from
``info["cost"]`` (max(0, M_b / M_w - load_limit) per step, see the environments' "Cost"
docstring section); the episode budget is ``cost_budget``:

    import gymnasium as gym, airship_gym
    from airship_gym.envs.safe import SafetyGymnasiumStep
    env = SafetyGymnasiumStep(gym.make("FlexAirshipGustSafe-v0"))
    obs, info = env.reset(seed=0)
    obs, reward, cost, terminated, truncated, info = env.step(env.action_space.sample())
    env.cost_budget        # the episode cost budget of the registration

The wrapper changes nothing else: reset, spaces, render and the info dict are the wrapped
environment's.
"""

from __future__ import annotations

import gymnasium as gym

__all__ = ["SafetyGymnasiumStep", "make_safe"]


class SafetyGymnasiumStep(gym.Wrapper):
    """The six-tuple step of Safety-Gymnasium, ``cost = info["cost"]`` (module docstring)."""

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, float(info["cost"]), terminated, truncated, info

    @property
    def cost_budget(self) -> float | None:
        """The episode cost budget of the wrapped environment (None outside the constrained
        tasks)."""
        return self.env.unwrapped.cost_budget


def make_safe(env_id: str, **kwargs) -> SafetyGymnasiumStep:
    """``gymnasium.make(env_id, **kwargs)`` with the Safety-Gymnasium step."""
    return SafetyGymnasiumStep(gym.make(env_id, **kwargs))
