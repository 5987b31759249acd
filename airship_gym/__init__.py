"""airship_gym: a flexible-airship simulator (Li, Nahon & Sharf, AIAA J. 2009) for RL and analysis.

Importing the package registers the environments with Gymnasium (string entry points: the
environment modules, and with them numba's compiled physics, load only on ``gymnasium.make``).
It pulls in no torch or stable-baselines3 code.
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

_TASKS = {"FlexAirship": ("FlexAirshipEnv", "full"),
          "FlexAirshipPitch": ("FlexAirshipPitchEnv", "pitch"),
          "FlexAirshipHeading": ("FlexAirshipHeadingEnv", "heading"),
          "FlexAirshipSpeed": ("FlexAirshipSpeedEnv", "speed"),
          "FlexAirshipGust": ("FlexAirshipGustEnv", "gust")}
# A changed dynamics is a new version (Gymnasium's rule). v1: fin added mass in M_rr and the
# joint calibration of issue 14 (skyship500.toml), the gust strip load along the hull. v0: the
# physics of issues 2-13, kept for the published baselines (skyship500_v0.toml, same code: the
# fins out of M_rr, the gust strip term off).
VERSIONS = {"v1": {}, "v0": {"ship": "skyship500_v0", "terms": {"gust": False}}}
_TASK_IDS = {f"{name}-{v}": (cls, task, kw) for v, kw in VERSIONS.items()
             for name, (cls, task) in _TASKS.items()}
EPISODE_STEPS = 600      # 60 s at the default 10 Hz (the environments' episode_seconds)

# No TimeLimit is registered: the environments keep their own time limit (episode_seconds,
# default EPISODE_STEPS steps; their last step carries the episode metrics) and report it as
# spec.max_episode_steps. gymnasium.make's max_episode_steps (a TimeLimit) is taken on at
# reset, make_vec's is a vector-env argument (envs/config.py: one rule for both).
for _id, (_cls, _task, _kw) in _TASK_IDS.items():
    if _id not in registry:
        register(id=_id, entry_point=f"airship_gym.envs.flex_airship:{_cls}",
                 vector_entry_point=f"airship_gym.envs.vector:{_task}_vector",
                 max_episode_steps=None, kwargs=dict(_kw))

__all__ = ["__version__"]
