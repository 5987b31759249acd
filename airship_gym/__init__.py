"""airship_gym: a flexible-airship simulator (Li, Nahon & Sharf, AIAA J. 2009) for RL and analysis.

Importing the package registers the environments with Gymnasium (string entry points: the
environment modules, and with them numba's compiled physics, load only on ``gymnasium.make``).
It pulls in no torch or stable-baselines3 code.
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

_TASK_IDS = {"FlexAirship-v0": ("FlexAirshipEnv", "full"),
             "FlexAirshipPitch-v0": ("FlexAirshipPitchEnv", "pitch"),
             "FlexAirshipHeading-v0": ("FlexAirshipHeadingEnv", "heading"),
             "FlexAirshipSpeed-v0": ("FlexAirshipSpeedEnv", "speed"),
             "FlexAirshipGust-v0": ("FlexAirshipGustEnv", "gust")}
EPISODE_STEPS = 600      # 60 s at the default 10 Hz (the environments' episode_seconds)

# No TimeLimit is registered: the environments keep their own time limit (episode_seconds,
# default EPISODE_STEPS steps; their last step carries the episode metrics) and report it as
# spec.max_episode_steps. gymnasium.make's max_episode_steps (a TimeLimit) is taken on at
# reset, make_vec's is a vector-env argument (envs/config.py: one rule for both).
for _id, (_cls, _task) in _TASK_IDS.items():
    if _id not in registry:
        register(id=_id, entry_point=f"airship_gym.envs.flex_airship:{_cls}",
                 vector_entry_point=f"airship_gym.envs.vector:{_task}_vector",
                 max_episode_steps=None)

__all__ = ["__version__"]
