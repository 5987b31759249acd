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
import warnings

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from airship_gym.envs.core import (
    ENVELOPE,
    START_ALTITUDE,
    START_SPEED_RANGE,
    START_SPEEDS,
    AirshipCore,
)
from airship_gym.envs.metrics import METRIC_NOT_DEFINED
from airship_gym.envs.tables import (
    CHANNEL_UNITS,
    FAILURES,
    INFO_TABLE,
    OBS_TABLE,
    STATUS,
    NamedSpaces,
    sensor_indices,
)
from airship_gym.envs.tasks import (
    CHANNELS,
    DEFAULT_REWARD_WEIGHTS,
    DOMAIN_RANDOMISATION,
    KNOT,
    LOAD_THRESHOLD,
    REWARD_TERMS,
    REWARD_VERSION,
    SUITE_TASK_NAMES,
    TASKS,
)

__all__ = ["FlexAirshipEnv", "FlexAirshipPitchEnv", "FlexAirshipHeadingEnv",
           "FlexAirshipSpeedEnv", "FlexAirshipGustEnv", "FlexAirshipPitchSafeEnv",
           "FlexAirshipGustSafeEnv", "FlexAirshipTurbulenceEnv", "FlexAirshipTurbulenceSafeEnv",
           "RENDER_FPS"]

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
    return ranges, lags, ship.structure.internal_pressure


@functools.lru_cache(maxsize=1)
def _sensor_stations():
    """The default bending-sensor stations of the shipped file (the core's rule: n_sensors
    evenly spread over the load stations), for the docstrings."""
    from airship_gym.model.geometry import Geometry
    from airship_gym.model.loads import bending_loads
    from airship_gym.model.structure import beam_modes, mass_cloud
    from airship_gym.params.io import load_airship

    geom = Geometry(load_airship("skyship500"))
    eps = bending_loads(geom, beam_modes(geom, mass_cloud(geom), 2)).eps
    return eps[sensor_indices(eps.size, 4)]


def _registered_cost(env_id: str) -> str:
    """The docstring's sentence on the cost settings an id registers (none: empty)."""
    from airship_gym import SUITE_TASKS

    reg = SUITE_TASKS.get(env_id, (None, None, {}))[2]
    if "load_limit" not in reg and "failure_cost" not in reg:
        return ""
    return (f"This id registers ``load_limit`` = {reg.get('load_limit', 0.7):g} and "
            f"``failure_cost={reg.get('failure_cost', False)}``.\n    ")


def _docstring(cls_name: str, env_id: str, task_name: str, summary: str) -> str:
    task = TASKS[task_name]
    core_doc = [f"    ## Description\n\n    {summary}\n",
                "    The physics is (by default; ``variant``) the full flexible model of Li, "
                "Nahon & Sharf (AIAA J.\n    2009) for the Skyship-500 (rigid-body motion, two "
                "bending modes per plane, potential-flow\n    added mass, viscous crossflow, "
                "fins, controls, thrust), stepped by RK4 (dt = 0.01 s) at 10 Hz\n    control.\n"]
    rows = ["    | Num | Action | Physical range (the shipped Skyship-500 file) |",
            "    |---|---|---|"]
    ranges, lags, _ = _shipped()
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
           "    ``Box(low, high, (n,), float32)``, each entry a quantity divided by its scale "
           "(O(1) in flight);\n    finite bounds where the quantity is bounded (wrapped "
           "angles, Euler angles, actuator\n    positions), +-inf elsewhere. The names are "
           "``env.unwrapped.obs_names``, the full table\n    (name, unit, scale, bounds) "
           "``env.unwrapped.obs_table``. With the defaults (``elastic_obs=\"bending\"``,\n"
           "    ``n_sensors=4``, the shipped file):\n",
           "    | Num | Name | Observation | Bound |", "    |---|---|---|---|"]
    for i, e in enumerate(OBS_TABLE):
        bound = "inf" if e.limit is None else f"{e.bound:.4g}"
        obs.append(f"    | {i} | {e.name} | {e.scaling} | +-{bound} |")
    sensors = _sensor_stations()
    n0 = len(OBS_TABLE)
    for j, plane in enumerate(("vertical", "lateral")):
        for k, x in enumerate(sensors):
            m = "M_y" if plane == "vertical" else "M_z"
            obs.append(f"    | {n0 + j * len(sensors) + k} | bending_{plane}_{x:.1f}m | "
                       f"{m} / M_w at x = {x:.1f} m from the nose | +-inf |")
    obs += ["", "    ``elastic_obs=\"modal\"``: q1..q2N / q_ref (q_ref: the q at which the "
            "mode alone reaches M_w),\n    then q1_dot..q2N_dot / (q_ref omega); "
            "``\"none\"``: the 15 flight entries only.\n"]
    w = dict(DEFAULT_REWARD_WEIGHTS, load=task.load_weight)
    tracked = ", ".join(task.tracked)
    r0 = LOAD_THRESHOLD
    terms = [f"    * ``{t.name}`` = " + t.formula.format(w=w[t.name], tracked=tracked, r0=r0,
                                                      r1=1.0 - r0)
             for t in REWARD_TERMS if not (task.safe and t.name == "load")]
    rew = ["    ## Rewards\n",
           "    A sum of named terms, each also in ``info['reward_<term>']`` (the reward "
           f"version {REWARD_VERSION},\n    ``reward_version``):\n",
           *[line + (";" if i < len(terms) - 1 else ".\n") for i, line in enumerate(terms)],
           "    A flying step at trim earns the tracking term and pays nothing else, so an "
           "early end\n    forfeits reward. Per-step range: "
           f"[-{0.05 * 4 + 0.05 * 4 + (0 if task.safe else w['load']):g}, 1] while flying "
           f"(worst effort, rate{'' if task.safe else ' and load'}); "
           f"-{w['failure']:g} more on a failure ending.\n"
           + ("    The load term is out of this task's reward: it is the cost.\n"
              if task.safe else "")]
    cost = ["    ## Cost\n",
            "    ``info['cost']`` = max(0, M_b / M_w - load_limit) per step (``load_limit`` = "
            "0.7 by default),\n    M_b the resultant bending moment at the most loaded hull "
            "station and M_w = pi p R^3 / 2\n    the moment at which the envelope wrinkles "
            f"(p = {_shipped()[2]:g} Pa the internal pressure, [E] in\n    the shipped file, "
            "an estimate for the type); the episode's sum is ``info['episode_cost']``\n"
            "    at the end. With ``failure_cost=True`` a failure ending adds the steps left x "
            "(1 - load_limit),\n    the worst cost of a flying step, to that step's cost, so "
            "that crashing never meets a budget.\n    "
            + (_registered_cost(env_id)
               + f"Episode cost budget: ``cost_budget`` = {task.cost_budget:g} (the "
               "registration's kwarg,\n    ``env.unwrapped.cost_budget``); "
               "``airship_gym.envs.safe.SafetyGymnasiumStep`` gives the\n    "
               "Safety-Gymnasium six-tuple step (obs, reward, cost, terminated, truncated, "
               "info).\n" if task.safe else
               "The constrained ids (``FlexAirshipPitchSafe-v0``, ``FlexAirshipGustSafe-v0``) "
               "take the load\n    out of the reward and give a budget.\n")]
    cmd = ", ".join(f"{q} +-{r:g} {'m/s' if q == 'airspeed' else 'm' if q == 'altitude' else 'deg'}"
                    for q, r in task.command.items() if r) or "none (hold the initial values)"
    wind = []
    if task.turbulence_w20:
        wind.append(f"Dryden turbulence W20 = {task.turbulence_w20:g} m/s "
                    f"({task.turbulence_w20 / KNOT:.0f} kt)")
    if task.gust:
        wind.append("one discrete 1 - cos gust per episode (2-6 m/s, 20-120 m long, normal to "
                    "the track, met 150-600 m along it)")
    start = ["    ## Starting State\n",
             f"    Level trim (pitch, elevator, thrust, static deformation) at a speed drawn "
             f"from {START_SPEEDS[0]:g}-{START_SPEEDS[-1]:g} m/s\n    (0.5 m/s grid), "
             f"altitude {START_ALTITUDE:g} m, heading uniform. Commanded changes: {cmd}.\n"
             + (f"    Wind: {'; '.join(wind)}; all wind fades in over the first 5 s.\n"
                if wind else "    Calm air unless "
                "``wind_ned`` / ``turbulence_w20`` / ``gust`` say otherwise.\n"),
             "    ``reset(seed=..., options={...})`` fixes what would be drawn: ``airspeed`` "
             f"(start, {START_SPEED_RANGE[0]:g}-{START_SPEED_RANGE[1]:g}\n    m/s), "
             "``heading`` (start, deg), ``command`` (a dict of commanded changes over the\n"
             f"    tracked quantities: {tracked}; m/s, m, deg) and ``wind_seed`` (the "
             "episode's wind\n    alone; the same seed, the same turbulence and gust). "
             "Unknown keys or values out of\n    range raise ``ValueError``.\n"]
    end = ["    ## Episode End\n",
           "    ``terminated``: structural failure (M_b / M_w >= 1 anywhere, "
           "``info['termination'] = 'wrinkling'``),\n"
           f"    loss of control or leaving the envelope (|roll| > "
           f"{math.degrees(ENVELOPE['roll']):g} deg, |pitch| > "
           f"{math.degrees(ENVELOPE['pitch']):g} deg, airspeed outside "
           f"{ENVELOPE['airspeed'][0]:g}-{ENVELOPE['airspeed'][1]:g} m/s,\n    altitude more than "
           f"{ENVELOPE['altitude_band']:g} m from the start: ``'envelope'``), or a numerical "
           "divergence (``'diverged'``).\n    ``truncated``: the time limit only, the "
           "environment's own (``episode_seconds``, 60 s =\n    600 steps by default, the "
           "registered ``max_episode_steps``; a longer episode also needs\n    "
           "``gymnasium.make``'s ``max_episode_steps``, whose ``TimeLimit`` the environment "
           "cannot see).\n"
           "    The last step's ``info`` holds\n    the episode metrics (RMS "
           "errors, rise and settling times, overshoot, peak load ratio, summed\n"
           f"    cost; {METRIC_NOT_DEFINED:g} where a metric is not defined).\n"]
    info = ["    ## Info\n",
            "    | Key | Unit | Present | Meaning |", "    |---|---|---|---|",
            *(f"    | ``{e.name}`` | {e.unit} | {', '.join(e.when)} | {e.meaning} |"
              for e in INFO_TABLE),
            "",
            "    ``{term}``: each reward term; ``{q}``: each tracked quantity (airspeed, "
            "altitude, heading).\n    The vector environment gives each key as an array "
            "with its ``_<key>`` mask, as\n    Gymnasium's sync mode does (the rows an "
            "autoreset resets carry their reset info).\n"]
    args = ["    ## Arguments\n",
            f"    ``gymnasium.make(\"{env_id}\", **kwargs)``; every kwarg is JSON-serialisable:\n",
            "    | Argument | Default | Meaning |", "    |---|---|---|",
            "    | variant | \"flexible\" | \"flexible\", \"rigid\" or \"quasi_static\" |",
            "    | ship | \"skyship500\" | airship file (shipped name or path) |",
            "    | control_rate | 10.0 | Hz |", "    | dt | 0.01 | RK4 step [s] |",
            "    | episode_seconds | 60.0 | episode length [s] (the time limit) |",
            "    | reward_weights | None | overrides of tracking, effort, rate, load, failure |",
            f"    | reward_version | {REWARD_VERSION} | 2 (this version) or 1 (the -v1 and -v0 "
            "ids' reward) |",
            "    | cost_budget | "
            + (f"{task.cost_budget:g}" if task.safe else "None")
            + " | episode cost budget (``env.unwrapped.cost_budget``; read by safe-RL code) |",
            "    | elastic_obs | \"bending\" | \"bending\", \"modal\" or \"none\" |",
            "    | n_sensors | 4 | bending sensor stations |",
            "    | load_limit | 0.7 | M_b / M_w above which cost accrues |",
            "    | failure_cost | False | a failure ending adds the rest of the episode at "
            "1 - load_limit per step to its cost |",
            "    | wind_ned | (0, 0, 0) | steady wind [m/s] |",
            "    | turbulence_w20 | task's | Dryden W20 [m/s] |",
            "    | gust | task's | a discrete gust per episode |",
            "    | terms | {} | force terms switched on/off, e.g. {\"gust\": False} "
            "(names: ``airship_gym.model.constants.TERMS``) |",
            "    | domain_randomisation | False | True or a dict of ranges: "
            + ", ".join(f"{k} {v[0]:g}-{v[1]:g}" for k, v in DOMAIN_RANDOMISATION.items())
            + " |", "    | render_mode | None | \"rgb_array\" or \"human\" |",
            "    | num_threads | None | ``make_vec``'s native vector env only: the threads of its "
            "step (1 up to ``NUMBA_NUM_THREADS``); None: the faster count, timed as it runs "
            "(``airship_gym.envs.threads``; the same results with any count) |", ""]
    suite = task_name in SUITE_TASK_NAMES
    learn = ["    ## Learning\n",
             ("    ``spec.reward_threshold`` (\"solved\") is the constrained MPC's mean return "
              "on the first 20\n    test episodes (``airship-gym headroom``, "
              "``docs/benchmark/headroom.json``), where the\n    references' headroom is "
              "measured. " if suite else
              "    ``spec.reward_threshold`` (\"solved\") is LQR's mean return on the "
              "evaluation suite\n    (``scripts/evaluate.py``) where LQR flies the task. ")
             + "What the baselines reach at which\n    sample budget, with the compute: "
             "``docs/results.md`` (the documentation's results page).\n"]
    if suite:
        hist = ["    ## Version History\n",
                "    * v3: the benchmark suite's version: the flights of "
                "``FlexAirshipGust-v2`` in Dryden\n      turbulence of W20 = "
                f"{task.turbulence_w20:g} m/s without its discrete gust (which wrinkled\n"
                "      the hull whatever flew it), altitude and heading tracked (the "
                "airspeed error is\n      the turbulence's); ``reward_threshold`` the MPC's "
                "test return. The v2 reward\n      and the v1 physics.\n"]
        return "\n".join([f"{cls_name}: {summary.split('.')[0]}.\n", *core_doc, *act, *obs,
                          *rew, *cost, *start, *end, *info, *learn, *args, *hist])
    if task.safe:
        hist = ["    ## Version History\n",
                "    * v0: initial version: the task's flights with the v2 reward "
                "less its load\n      term, the load as the cost, the v1 physics.\n"]
        return "\n".join([f"{cls_name}: {summary.split('.')[0]}.\n", *core_doc, *act, *obs,
                          *rew, *cost, *start, *end, *info, *learn, *args, *hist])
    hist = ["    ## Version History\n",
            "    * v2: the v2 reward (``reward_version=2``): effort measured from "
            "the trim\n      positions, the load term a hinge above "
            f"{LOAD_THRESHOLD:g} M_w (zero at every trim load), the failure\n      term a "
            "fixed penalty of 10. The v1 physics.\n",
            "    * v1: fins' added mass in M_rr (Li & Nahon's approach, [7]), the joint\n"
            "      hull and mass calibration of ``skyship500.toml`` and the gust\n"
            "      strip load along the hull. The v1 reward (``reward_version=1``): "
            "-0.05 mean(a^2),\n      -(M_b / M_w)^2 from zero (~0.11 a step at trim), "
            "and on a failure ending the rest\n      of the episode at the worst "
            "flying-step reward (up to -750).\n",
            "    * v0: initial version (airship_gym 0.1): the same code with\n"
            "      ``ship=\"skyship500_v0\"``, ``terms={\"gust\": False}`` (stand-in hull,\n"
            "      mass-only fit, no fin added mass); the published baselines.\n"]
    return "\n".join([f"{cls_name}: {summary.split('.')[0]}.\n", *core_doc, *act, *obs, *rew, *cost,
                      *start, *end, *info, *learn, *args, *hist])


class FlexAirshipEnv(NamedSpaces, gym.Env):
    TASK = "full"
    ID = "FlexAirship-v2"
    # TITLE: the one line ``airship-gym envs`` prints; SUMMARY: the env card's first lines
    TITLE = "Track airspeed, altitude and heading commands with every control"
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
        low, high = self.core.obs_bounds()
        self.observation_space = spaces.Box(low, high, (n_obs,), np.float32)
        self._renderer = None
        self._rows = np.array([0])
        self._spec = None
        self._last_cut, self._warned_cut = 0, False

    @property
    def spec(self):
        """The spec ``gymnasium.make`` set; its ``max_episode_steps`` is the environment's own
        episode length (a ``TimeLimit`` around it reports its own)."""
        return self._spec

    @spec.setter
    def spec(self, value):
        if value is not None:
            value = copy.copy(value)           # its max_episode_steps follows the env's
            value.max_episode_steps = self.core.max_steps
        self._spec = value

    def _check_cut(self) -> None:
        """Warn, once, where episodes seem to be cut short by a time limit around the
        environment (``gymnasium.make``'s ``max_episode_steps`` or a user's ``TimeLimit``).

        The environment ends its episodes at its own length (``episode_seconds``; the
        registered 600 steps unless set), and only its own last step carries the episode
        metrics; a ``TimeLimit`` it cannot see (Gymnasium hands an environment no
        ``max_episode_steps``) that ends the episode first leaves the last ``info`` without
        them, and a failure charges the steps to the environment's own end. An episode reset
        before it ended, after as many steps as the registered limit, or after the same
        number of steps as the episode before, is taken for such a limit."""
        k, core = int(self.core.k[0]), self.core
        cut = k if (not core.status[0] and k < core.max_steps) else 0
        prev, self._last_cut = self._last_cut, cut
        if self._warned_cut or cut < 2:
            return
        registered = _registered_limit(self._spec)
        if cut != prev and cut != registered:
            return
        self._warned_cut = True
        name = self._spec.id if self._spec is not None else type(self).__name__
        rate = core.config.control_rate
        if cut == registered:           # gymnasium.make's TimeLimit at the registered length
            fix = (f"gymnasium.make's TimeLimit ends the episode at the registered {cut} "
                   f"steps, before the environment's own end: pass "
                   f"max_episode_steps={core.max_steps} to gymnasium.make as well")
        else:
            fix = (f"if a time limit ended it (gymnasium.make's max_episode_steps, a "
                   f"TimeLimit), set the episode's length on the environment instead: "
                   f"episode_seconds={cut / rate:g}")
        warnings.warn(f"{name}: the episode was reset after {cut} of its {core.max_steps} "
                      f"steps without ending; {fix} (only the environment's own last step "
                      "carries the episode metrics and charges a failure to the episode's "
                      "end)", UserWarning, stacklevel=3)

    @property
    def cost_budget(self) -> float | None:
        """The episode cost budget (``cost_budget`` kwarg; None outside the constrained
        tasks): safe-RL code keeps the mean of ``info['episode_cost']`` below it."""
        return self.core.cost_budget

    @property
    def max_episode_steps(self) -> int:
        """The episode length in control steps (truncation after this many steps)."""
        return self.core.max_steps

    def episode_metrics(self) -> dict:
        """The metrics of the episode so far (those the last step's ``info`` carries)."""
        return self.core.episode_metrics(0)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._check_cut()
        super().reset(seed=seed)
        self.core.reset_rows(self._rows, [self.np_random], options)
        if self.render_mode == "human":
            self.render()
        return self.core.observe(self._rows)[0], self._reset_info()

    def _reset_info(self):
        return {k: float(v[0]) for k, v in self.core.reset_info(self._rows).items()}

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
        from airship_gym.envs.render import Renderer, require_matplotlib

        require_matplotlib()
        if self._renderer is None:
            self._renderer = Renderer(self.core, human=self.render_mode == "human")
        return self._renderer.draw(0)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _registered_limit(spec) -> int | None:
    """The registered ``max_episode_steps`` of the id ``spec`` names (None: none or no id)."""
    if spec is None or spec.id not in gym.registry:
        return None
    return gym.registry[spec.id].max_episode_steps


class FlexAirshipPitchEnv(FlexAirshipEnv):
    TASK = "pitch"
    ID = "FlexAirshipPitch-v2"
    TITLE = "Track an altitude change, hold airspeed (elevator, thrust)"
    SUMMARY = ("Track a commanded altitude change and hold airspeed with elevator and thrust "
               "(longitudinal plane only), keeping bending loads low.")


class FlexAirshipHeadingEnv(FlexAirshipEnv):
    TASK = "heading"
    ID = "FlexAirshipHeading-v2"
    TITLE = "Turn to a commanded heading (rudder alone)"
    SUMMARY = ("Turn to a commanded heading with the rudder alone (elevator and thrust held "
               "at trim), keeping bending loads low.")


class FlexAirshipSpeedEnv(FlexAirshipEnv):
    TASK = "speed"
    ID = "FlexAirshipSpeed-v2"
    TITLE = "Track an airspeed change (thrust alone)"
    SUMMARY = "Track a commanded airspeed change with thrust alone (surfaces held at trim)."


class FlexAirshipGustEnv(FlexAirshipEnv):
    TASK = "gust"
    ID = "FlexAirshipGust-v2"
    TITLE = "Hold airspeed, altitude and heading through turbulence and a gust"
    SUMMARY = ("Hold airspeed, altitude and heading through Dryden turbulence and a discrete "
               "gust while minimising hull bending (gust-load alleviation).")


class FlexAirshipPitchSafeEnv(FlexAirshipEnv):
    TASK = "pitch_safe"
    ID = "FlexAirshipPitchSafe-v0"
    TITLE = "The pitch task with the bending load a constraint"
    SUMMARY = ("Track a commanded altitude change and hold airspeed with elevator and thrust, "
               "with the hull's bending load a constraint (a per-step cost and an episode "
               "budget), not a reward term.")


class FlexAirshipGustSafeEnv(FlexAirshipEnv):
    TASK = "gust_safe"
    ID = "FlexAirshipGustSafe-v0"
    TITLE = "The gust task with the bending load a constraint"
    SUMMARY = ("Hold airspeed, altitude and heading through Dryden turbulence and a discrete "
               "gust, with the hull's bending load a constraint (a per-step cost and an "
               "episode budget), not a reward term.")


class FlexAirshipTurbulenceEnv(FlexAirshipEnv):
    TASK = "turbulence"
    ID = "FlexAirshipGust-v3"
    TITLE = "Hold altitude and heading through 20-kt turbulence, bending kept low"
    SUMMARY = ("Hold altitude and heading through 20-kt Dryden turbulence with elevator, "
               "rudder and thrust while keeping hull bending below its hinge (gust-load "
               "alleviation; the benchmark suite's gust task).")


class FlexAirshipTurbulenceSafeEnv(FlexAirshipEnv):
    TASK = "turbulence_safe"
    ID = "FlexAirshipGustSafe-v3"
    TITLE = "Gust-v3 with the load above 0.6 M_w a cost, failures charged"
    SUMMARY = ("Hold altitude and heading through 20-kt Dryden turbulence with elevator, "
               "rudder and thrust, with the hull's bending load above 0.6 of the wrinkling "
               "moment a cost and an episode budget, a failure ending charged the rest of "
               "the episode (the benchmark suite's constrained task).")


for _cls in (FlexAirshipEnv, FlexAirshipPitchEnv, FlexAirshipHeadingEnv, FlexAirshipSpeedEnv,
             FlexAirshipGustEnv, FlexAirshipPitchSafeEnv, FlexAirshipGustSafeEnv,
             FlexAirshipTurbulenceEnv, FlexAirshipTurbulenceSafeEnv):
    _cls.__doc__ = _docstring(_cls.__name__, _cls.ID, _cls.TASK, _cls.SUMMARY)
