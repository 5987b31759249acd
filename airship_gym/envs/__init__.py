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
           "FlexAirshipSpeedEnv", "FlexAirshipGustEnv", "FlexAirshipVectorEnv", "ENV_IDS",
           "LEGACY_ENV_IDS"]

# the current ids (issue 14 physics) and the v0 ids of the published baselines
ENV_IDS = ("FlexAirship-v1", "FlexAirshipPitch-v1", "FlexAirshipHeading-v1",
           "FlexAirshipSpeed-v1", "FlexAirshipGust-v1")
LEGACY_ENV_IDS = tuple(i.replace("-v1", "-v0") for i in ENV_IDS)
