"""Gymnasium environments of the flexible Skyship-500: one class per task of the family.

The classes are thin: the airships, actuators, wind, loads, rewards and observations live in
:class:`airship_gym.envs.core.AirshipCore` (shared with the vector environment). Their
docstrings follow Gymnasium's template and are generated from the task tables, so the tables
below always match the code.
"""

from __future__ import annotations

import copy
import functools
import math
import sys

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.wrappers import TimeLimit

from airship_gym.envs.config import episode_steps
from airship_gym.envs.core import (
    ENVELOPE,
    START_ALTITUDE,
    START_SPEEDS,
    AirshipCore,
)
from airship_gym.envs.metrics import METRIC_NOT_DEFINED
from airship_gym.envs.tables import CHANNEL_UNITS, FAILURES, OBS_TABLE, STATUS, NamedSpaces
from airship_gym.envs.tasks import (
    CHANNELS,
    DEFAULT_REWARD_WEIGHTS,
    DOMAIN_RANDOMISATION,
    REWARD_TERMS,
    TASKS,
    failure_floor,
)

__all__ = ["FlexAirshipEnv", "FlexAirshipPitchEnv", "FlexAirshipHeadingEnv",
           "FlexAirshipSpeedEnv", "FlexAirshipGustEnv", "RENDER_FPS"]

RENDER_FPS = 10

_ACTION_DOC = {     # meaning of each channel; the ranges come from the shipped airship file
    "elevator": "elevator delta_E (+ trailing edge down)",
    "rudder": "rudder delta_R (+ trailing edge left)",
    "thrust": "thrust of each propulsor",
    "vector": "thrust-vector angle (+ tilts the thrust up)",
}


@functools.lru_cache(maxsize=1)
def _shipped():
    """(physical range per channel, actuator text) of the shipped Skyship-500 file, for the
    docstrings (read once, when the first environment class is defined)."""
    from airship_gym.params.io import load_airship

    ship = load_airship("skyship500")
    d = ship.fins.max_deflection_deg
    t = min(th.max_thrust for th in ship.thrusters)
    mu = min(th.max_vector_angle_deg for th in ship.thrusters)
    ranges = {"elevator": f"a * {d:g} deg (file's max deflection)", "rudder": f"a * {d:g} deg",
              "thrust": f"(a + 1) / 2 * {t:g} N", "vector": f"a * {mu:g} deg"}
    a = ship.actuators
    lags = (f"surfaces {a.surface_time_constant:g} s, {a.surface_rate_deg_s:g} deg/s; thrust "
            f"{a.thrust_time_constant:g} s, {a.thrust_rate:g} N/s; vector\n    "
            f"{a.vector_time_constant:g} s, {a.vector_rate_deg_s:g} deg/s")
    return ranges, lags


def _docstring(cls_name: str, env_id: str, task_name: str, summary: str) -> str:
    task = TASKS[task_name]
    core_doc = [f"    ## Description\n\n    {summary}\n",
                "    The physics is (by default; ``variant``) the full flexible model of Li, "
                "Nahon & Sharf (AIAA J.\n    2009) for the Skyship-500 (rigid-body motion, two "
                "bending modes per plane, potential-flow\n    added mass, viscous crossflow, "
                "fins, controls, thrust), stepped by RK4 (dt = 0.01 s) at 10 Hz\n    control.\n"]
    rows = ["    | Num | Action | Physical range (the shipped Skyship-500 file) |",
            "    |---|---|---|"]
    ranges, lags = _shipped()
    for i, ch in enumerate(ch for ch in CHANNELS if ch in task.actions):
        rows.append(f"    | {i} | {_ACTION_DOC[ch]} [{CHANNEL_UNITS[ch]}] | {ranges[ch]} |")
    held = [ch for ch in CHANNELS if ch not in task.actions]
    act = ["    ## Action Space\n",
           f"    ``Box(-1, 1, ({len(task.actions)},), float32)``; actions are clipped to "
           "[-1, 1], a non-finite\n    action raises ``ValueError``. Each channel goes "
           "through a first-order lag and a rate\n    limit (airship file ``[actuators]``: "
           f"{lags})"
           + (f"; {', '.join(held)} held at trim.\n" if held else ".\n"), *rows, ""]
    obs = ["    ## Observation Space\n",
           "    ``Box(-inf, inf, (n,), float32)``, each entry scaled to O(1):\n",
           "    | Num | Observation | Scaling |", "    |---|---|---|"]
    for i, e in enumerate(OBS_TABLE):
        obs.append(f"    | {i} | {e.name} | {e.scaling} |")
    obs += [f"    | {len(OBS_TABLE)}.. | elastic (``elastic_obs``): ``bending`` (default): "
            "M_y / M_w, then M_z / M_w at ``n_sensors`` stations; ``modal``: q_i / q_ref,i and "
            "qdot_i / (q_ref,i omega_i); ``none``: nothing | see README |", ""]
    w = dict(DEFAULT_REWARD_WEIGHTS, load=task.load_weight)
    tracked = ", ".join(task.tracked)
    floor = failure_floor(w, REWARD_TERMS)
    terms = [f"    * ``{t.name}`` = " + t.formula.format(w=w[t.name], tracked=tracked, floor=floor)
             for t in REWARD_TERMS]
    rew = ["    ## Rewards\n",
           "    A sum of named terms, each also in ``info['reward_<term>']``:\n",
           *[line + (";" if i < len(terms) - 1 else ".\n") for i, line in enumerate(terms)],
           "    ``info['cost']`` = max(0, M_b / M_w - load_limit) for safe RL.\n"]
    cmd = ", ".join(f"{q} +-{r:g} {'m/s' if q == 'airspeed' else 'm' if q == 'altitude' else 'deg'}"
                    for q, r in task.command.items() if r) or "none (hold the initial values)"
    wind = []
    if task.turbulence_w20:
        wind.append(f"Dryden turbulence W20 = {task.turbulence_w20:g} m/s (light, 15 kt)")
    if task.gust:
        wind.append("one discrete 1 - cos gust per episode (2-6 m/s, 20-120 m long, normal to "
                    "the track, met 150-600 m along it)")
    start = ["    ## Starting State\n",
             f"    Level trim (pitch, elevator, thrust, static deformation) at a speed drawn "
             f"from {START_SPEEDS[0]:g}-{START_SPEEDS[-1]:g} m/s\n    (0.5 m/s grid), "
             f"altitude {START_ALTITUDE:g} m, heading uniform. Commanded changes: {cmd}.\n"
             + (f"    Wind: {'; '.join(wind)}; all wind fades in over the first 5 s.\n"
                if wind else "    Calm air unless "
                "``wind_ned`` / ``turbulence_w20`` / ``gust`` say otherwise.\n")]
    end = ["    ## Episode End\n",
           "    ``terminated``: structural failure (M_b / M_w >= 1 anywhere, "
           "``info['termination'] = 'wrinkling'``),\n"
           f"    loss of control or leaving the envelope (|roll| > "
           f"{math.degrees(ENVELOPE['roll']):g} deg, |pitch| > "
           f"{math.degrees(ENVELOPE['pitch']):g} deg, airspeed outside "
           f"{ENVELOPE['airspeed'][0]:g}-{ENVELOPE['airspeed'][1]:g} m/s,\n    altitude more than "
           f"{ENVELOPE['altitude_band']:g} m from the start: ``'envelope'``), or a numerical "
           "divergence (``'diverged'``).\n    ``truncated``: the time limit only (600 steps = "
           "60 s by default; ``episode_seconds`` or\n    ``gymnasium.make``'s "
           "``max_episode_steps``, whichever is set; both and different is an error).\n"
           "    The last step's ``info`` holds\n    the episode metrics (RMS "
           "errors, rise and settling times, overshoot, peak load ratio, summed\n"
           f"    cost; {METRIC_NOT_DEFINED:g} where a metric is not defined).\n"]
    args = ["    ## Arguments\n",
            f"    ``gymnasium.make(\"{env_id}\", **kwargs)``; every kwarg is JSON-serialisable:\n",
            "    | Argument | Default | Meaning |", "    |---|---|---|",
            "    | variant | \"flexible\" | \"flexible\", \"rigid\" or \"quasi_static\" |",
            "    | ship | \"skyship500\" | airship file (shipped name or path) |",
            "    | control_rate | 10.0 | Hz |", "    | dt | 0.01 | RK4 step [s] |",
            "    | episode_seconds | 60.0 | time limit [s] (or make's max_episode_steps) |",
            "    | reward_weights | None | overrides of tracking, effort, rate, load |",
            "    | elastic_obs | \"bending\" | \"bending\", \"modal\" or \"none\" |",
            "    | n_sensors | 4 | bending sensor stations |",
            "    | load_limit | 0.7 | M_b / M_w above which cost accrues |",
            "    | wind_ned | (0, 0, 0) | steady wind [m/s] |",
            "    | turbulence_w20 | task's | Dryden W20 [m/s] |",
            "    | gust | task's | a discrete gust per episode |",
            "    | terms | {} | force terms switched on/off, e.g. {\"gust\": False} "
            "(names: ``airship_gym.model.constants.TERMS``) |",
            "    | domain_randomisation | False | True or a dict of ranges: "
            + ", ".join(f"{k} {v[0]:g}-{v[1]:g}" for k, v in DOMAIN_RANDOMISATION.items())
            + " |", "    | render_mode | None | \"rgb_array\" or \"human\" |", ""]
    hist = ["    ## Version History\n",
            "    * v1: fins' added mass in M_rr (Li & Nahon's approach, [7]), the joint\n"
            "      hull and mass calibration of issue 14 (``skyship500.toml``) and the gust\n"
            "      strip load along the hull.\n",
            "    * v0: initial version (airship_gym 0.1): the same code with\n"
            "      ``ship=\"skyship500_v0\"``, ``terms={\"gust\": False}`` (stand-in hull,\n"
            "      mass-only fit, no fin added mass); the published baselines.\n"]
    return "\n".join([f"{cls_name}: {summary.split('.')[0]}.\n", *core_doc, *act, *obs, *rew,
                      *start, *end, *args, *hist])


class FlexAirshipEnv(NamedSpaces, gym.Env):
    TASK = "full"
    ID = "FlexAirship-v1"
    SUMMARY = ("Track commanded changes of airspeed, altitude and heading with elevator, rudder, "
               "thrust and thrust vectoring, while keeping the hull's bending loads low.")
    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": RENDER_FPS}

    def __init__(self, render_mode: str | None = None, **kwargs):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or "
                             f"None, got {render_mode!r}")
        self.render_mode = render_mode
        self.core = AirshipCore(1, self.TASK, **kwargs)
        n_obs = len(self.core.obs_names)
        self.action_space = spaces.Box(-1.0, 1.0, (self.core.n_act,), np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (n_obs,), np.float32)
        self._renderer = None
        self._rows = np.array([0])
        self._spec = None

    @property
    def spec(self):
        """The spec ``gymnasium.make`` set; its ``max_episode_steps`` is the environment's own
        episode length (a ``TimeLimit`` around it reports its own, which the environment takes
        on at ``reset``)."""
        return self._spec

    @spec.setter
    def spec(self, value):
        if value is not None:
            value = copy.copy(value)           # its max_episode_steps follows the env's
            value.max_episode_steps = self.core.max_steps
        self._spec = value

    def _follow_time_limit(self) -> None:
        """Take on the ``max_episode_steps`` of a ``TimeLimit`` around the environment (the
        shortest, if several), so that the environment's last step is the one it truncates;
        a contradiction with an ``episode_seconds`` the user set is a ``ValueError`` naming
        both."""
        limits = _time_limits_around(self)
        if limits:
            cfg = self.core.config
            self.core.set_max_steps(episode_steps(cfg.episode_seconds, cfg.control_rate,
                                                  min(limits)))
            if self._spec is not None:
                self._spec.max_episode_steps = self.core.max_steps

    @property
    def max_episode_steps(self) -> int:
        """The episode length in control steps (truncation after this many steps)."""
        return self.core.max_steps

    def episode_metrics(self) -> dict:
        """The metrics of the episode so far (those the last step's ``info`` carries)."""
        return self.core.episode_metrics(0)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._follow_time_limit()
        super().reset(seed=seed)
        self.core.reset_rows(self._rows, [self.np_random])
        if self.render_mode == "human":
            self.render()
        return self.core.observe(self._rows)[0], self._reset_info()

    def _reset_info(self):
        c = self.core
        return {"airspeed_cmd": float(c.cmd[0, 0]), "altitude_cmd": float(c.cmd[0, 1]),
                "heading_cmd": float(c.cmd[0, 2]), "load_ratio": float(c.last_ratio[0])}

    def step(self, action):
        core = self.core
        core.advance(action)
        status = int(core.status[0])
        info = core.info_row(0)
        terminated = status in FAILURES
        truncated = bool(core.k[0] >= core.max_steps)    # as TimeLimit: with or without
        #                                                   a termination in the same step
        if terminated:
            info["termination"] = STATUS[status]
        if status:
            info.update(core.episode_metrics(0))
        if self.render_mode == "human":
            self.render()
        return core.obs[0].copy(), float(core.reward[0]), terminated, truncated, info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode")
            return None
        from airship_gym.envs.render import Renderer

        if self._renderer is None:
            self._renderer = Renderer(self.core, human=self.render_mode == "human")
        return self._renderer.draw(0)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _time_limits_around(env: gym.Env) -> list[int]:
    """``max_episode_steps`` of every ``TimeLimit`` wrapped around ``env`` on the current call
    path (the ``reset`` in progress).

    Gymnasium gives an environment no way to learn the ``max_episode_steps`` that
    ``gymnasium.make`` (or a user's own ``TimeLimit``) truncates at (its maintainers declined
    to pass it on, Gymnasium issue #615), yet the environment must end the episode on that
    step to put the episode metrics in its ``info``. A wrapper's ``reset`` calls the wrapped
    ``reset`` from its own frame, so the ``TimeLimit`` instances around this environment are
    the ``self`` of the calling frames; their public ``spec`` says the limit."""
    out = []
    f = sys._getframe(2)
    while f is not None:
        w = f.f_locals.get("self")
        if isinstance(w, TimeLimit) and w.unwrapped is env:
            spec = w.spec
            out.append(int(spec.max_episode_steps if spec is not None
                           else w._max_episode_steps))
        f = f.f_back
    return out


class FlexAirshipPitchEnv(FlexAirshipEnv):
    TASK = "pitch"
    ID = "FlexAirshipPitch-v1"
    SUMMARY = ("Track a commanded altitude change and hold airspeed with elevator and thrust "
               "(longitudinal plane only), keeping bending loads low.")


class FlexAirshipHeadingEnv(FlexAirshipEnv):
    TASK = "heading"
    ID = "FlexAirshipHeading-v1"
    SUMMARY = ("Turn to a commanded heading with the rudder alone (elevator and thrust held "
               "at trim), keeping bending loads low.")


class FlexAirshipSpeedEnv(FlexAirshipEnv):
    TASK = "speed"
    ID = "FlexAirshipSpeed-v1"
    SUMMARY = "Track a commanded airspeed change with thrust alone (surfaces held at trim)."


class FlexAirshipGustEnv(FlexAirshipEnv):
    TASK = "gust"
    ID = "FlexAirshipGust-v1"
    SUMMARY = ("Hold airspeed, altitude and heading through Dryden turbulence and a discrete "
               "gust while minimising hull bending (gust-load alleviation).")


for _cls in (FlexAirshipEnv, FlexAirshipPitchEnv, FlexAirshipHeadingEnv, FlexAirshipSpeedEnv,
             FlexAirshipGustEnv):
    _cls.__doc__ = _docstring(_cls.__name__, _cls.ID, _cls.TASK, _cls.SUMMARY)
