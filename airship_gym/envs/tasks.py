"""The task family: which actuators the agent drives, what it tracks, which wind it meets.

Everything here is run configuration, not physics: the tasks share one environment core
(:mod:`airship_gym.envs.core`) and differ only in these tables.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CHANNELS", "TRACKED", "Task", "TASKS", "RewardTerm", "REWARD_TERMS",
           "DEFAULT_REWARD_WEIGHTS", "TRACK_SCALES", "DOMAIN_RANDOMISATION"]

# actuator channels of the physics input (state.py): elevator, rudder, thrust (both
# propulsors together), thrust-vector angle (both together)
CHANNELS = ("elevator", "rudder", "thrust", "vector")
# tracked quantities; the reward's tracking term and the metrics use these scales
TRACKED = ("airspeed", "altitude", "heading")
TRACK_SCALES = {"airspeed": 1.0, "altitude": 5.0, "heading": 0.0872664626}  # m/s, m, rad (5 deg)

@dataclass(frozen=True)
class RewardTerm:
    """One term of the per-step reward: its ``name`` (``info['reward_<name>']``, the key of
    ``reward_weights``), default ``weight`` and ``formula`` for the docs (``{w}`` the weight,
    ``{tracked}`` the task's tracked quantities, ``{floor}`` the worst flying-step reward)."""

    name: str
    weight: float
    formula: str


# The reward's terms, in the column order of the core's ``terms`` array (the order
# kernels.measure writes them in; tests/envs/test_tables.py checks it). The formulas are
# computed in kernels._reward and (failure) kernels._status.
REWARD_TERMS = (
    # mean over tracked channels of exp(-(e / scale)^2), in [0, 1]
    RewardTerm("tracking", 1.0, "{w:g} * mean over ({tracked}) of exp(-(e / s)^2), "
                                "s = 1 m/s, 5 m, 5 deg"),
    RewardTerm("effort", 0.05, "-{w:g} * mean(a^2)"),                 # a the action in [-1, 1]
    RewardTerm("rate", 0.05, "-{w:g} * mean((a - a_prev)^2)"),
    RewardTerm("load", 1.0, "-{w:g} * (M_b / M_w)^2 at the most loaded hull station"),
    # on a failure ending (wrinkling, envelope, divergence): - weight x the steps left x the
    # worst reward of a flying step (effort + 4 rate + load weights), so that ending an
    # episode early never pays better than flying on (without it, a negative per-step
    # reward - the static bending alone costs ~0.18 - taught PPO to crash the airship)
    RewardTerm("failure", 1.0, "-{w:g} * steps left * {floor:g} (the worst reward of a flying "
                               "step), only on a ``terminated``\n      step, so that ending an "
                               "episode early never pays better than flying on"),
)
DEFAULT_REWARD_WEIGHTS = {t.name: t.weight for t in REWARD_TERMS}


# ranges of the domain randomisation (off by default; each factor uniform in its range)
DOMAIN_RANDOMISATION = {
    "envelope_ET": (0.7, 1.3),   # x file value: fabric stiffness scatter and temperature
    "mass_scale": (0.98, 1.02),  # x every mass integral: a 2 % heavy or light ship (fuel, ballast)
    "air_density": (0.95, 1.05),  # x file value: +-5 % (about +-500 m pressure altitude or
                                  # +-15 K); with the gas mass fixed, the ship flies light/heavy
    "wind_w20": (0.0, 10.3),     # m/s W20 of the Dryden model: calm to 20 kt
}


@dataclass(frozen=True)
class Task:
    """One task of the family.

    Attributes:
        name: short name (``full``, ``pitch``, ``heading``, ``speed``, ``gust``).
        actions: the actuator channels the agent drives (the others hold their trim values).
        tracked: the quantities in the tracking reward and the metrics.
        command: the half-range of the commanded change per tracked quantity, drawn uniformly
            per episode (m/s, m, deg); 0 means hold the initial value.
        turbulence_w20: W20 [m/s] of Dryden turbulence (0: none).
        gust: whether a discrete (1 - cos) gust is met in each episode.
        load_weight: the task's weight of the load term (overrides the default 1.0).
    """

    name: str
    actions: tuple[str, ...]
    tracked: tuple[str, ...]
    command: dict
    turbulence_w20: float = 0.0
    gust: bool = False
    load_weight: float = 1.0


TASKS = {
    "full": Task("full", ("elevator", "rudder", "thrust", "vector"),
                 ("airspeed", "altitude", "heading"),
                 {"airspeed": 3.0, "altitude": 30.0, "heading": 45.0}),
    "pitch": Task("pitch", ("elevator", "thrust"), ("airspeed", "altitude"),
                  {"airspeed": 0.0, "altitude": 30.0}),
    "heading": Task("heading", ("rudder",), ("heading",), {"heading": 45.0}),
    "speed": Task("speed", ("thrust",), ("airspeed",), {"airspeed": 4.0}),
    # light turbulence at low altitude: W20 = 15 kt (MIL-F-8785C), sigma_w = 0.77 m/s; the
    # hull is close to wrinkling at a few degrees of incidence (README), so moderate
    # turbulence (30 kt, turbulence_w20=15.4) wrinkles it within seconds without control
    "gust": Task("gust", ("elevator", "rudder", "thrust"), ("airspeed", "altitude", "heading"),
                 {"airspeed": 0.0, "altitude": 0.0, "heading": 0.0},
                 turbulence_w20=7.72, gust=True, load_weight=3.0),
}
