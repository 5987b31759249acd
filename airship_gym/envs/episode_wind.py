"""The wind an episode meets: the models drawn at a reset (steady wind, Dryden turbulence, one
discrete gust), from the episode's own generator.

The draws, in this order (the order is part of the seeded-rollout contract): the Dryden
field's own draws (when W20 > 0), then for the gust its direction, amplitude, gradient length
and start distance. The gust ranges are estimates [E]: amplitude 2-6 m/s (2.6-8 sigma_w of the
gust task's light turbulence, sigma_w = 0.77 m/s: a strong isolated gust), gradient length
20-120 m (0.4-2.4 hull lengths, the range that loads the hull in bending), met after
150-600 m (6-30 s at these speeds), in a direction normal to the track.
"""

from __future__ import annotations

import math

import numpy as np

from airship_gym.wind import (
    DiscreteGust,
    DrydenTurbulence,
    SteadyWind,
    WindField,
    dryden_low_altitude,
)

__all__ = ["GUST_AMPLITUDE", "GUST_LENGTH", "GUST_START", "episode_wind"]

GUST_AMPLITUDE = (2.0, 6.0)      # m/s [E] (module docstring)
GUST_LENGTH = (20.0, 120.0)      # m   [E]
GUST_START = (150.0, 600.0)      # m   [E] distance flown before the gust front


def episode_wind(rng: np.random.Generator, psi0: float, altitude: float, steady: SteadyWind,
                 w20: float, gust: bool) -> WindField | None:
    """The wind field of one episode flown from heading ``psi0`` at ``altitude``, or None in
    calm air (module docstring)."""
    models = []
    if np.any(steady.velocity_ned):
        models.append(steady)
    if w20 > 0:
        sig, L = dryden_low_altitude(altitude, w20)
        models.append(DrydenTurbulence(sig, L, rng, ds=1.0))
    if gust:
        ang = rng.uniform(0.0, 2.0 * np.pi)        # direction normal to the track
        track_dir = np.array([-math.sin(psi0) * math.cos(ang),
                              math.cos(psi0) * math.cos(ang), math.sin(ang)])
        models.append(DiscreteGust(amplitude=float(rng.uniform(*GUST_AMPLITUDE)),
                                   length=float(rng.uniform(*GUST_LENGTH)),
                                   start=float(rng.uniform(*GUST_START)),
                                   direction=tuple(track_dir)))
    return WindField(models) if models else None
