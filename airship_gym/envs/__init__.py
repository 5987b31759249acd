"""Gymnasium layer: the task environments, the native vector environment, the SB3 adapter
and rendering (matplotlib, imported only when rendering)."""

from airship_gym.envs.flex_airship import (
    FlexAirshipEnv,
    FlexAirshipGustEnv,
    FlexAirshipHeadingEnv,
    FlexAirshipPitchEnv,
    FlexAirshipSpeedEnv,
)
from airship_gym.envs.vector import FlexAirshipVectorEnv

__all__ = ["FlexAirshipEnv", "FlexAirshipPitchEnv", "FlexAirshipHeadingEnv",
           "FlexAirshipSpeedEnv", "FlexAirshipGustEnv", "FlexAirshipVectorEnv", "ENV_IDS"]

ENV_IDS = ("FlexAirship-v0", "FlexAirshipPitch-v0", "FlexAirshipHeading-v0",
           "FlexAirshipSpeed-v0", "FlexAirshipGust-v0")
