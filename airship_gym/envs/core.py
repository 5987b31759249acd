"""The environment core: B airships, their actuators, wind, loads, rewards and observations.

One implementation serves both the single environment (B = 1) and the native vector
environment (B = num_envs), so the two cannot drift apart; the physics underneath is the one
compiled right-hand side, stepped by the simulator's RK4 loop inside
``kernels.advance``. Every random draw of airship ``b`` comes
from its own ``numpy.random.Generator`` (``rngs[b]``), in the same order in both, so a vector
row seeded ``s + b`` reproduces a single environment seeded ``s + b`` bit for bit.

### Actuators
Each channel is a first-order lag with a rate limit, advanced once per control step (the
command is held over the step; exact discretisation of the lag, then the rate limit)::

    y+ = c + (y - c) exp(-T / tau),   |y+ - y| <= rate T

with tau and rate from the airship file's ``[actuators]`` table. The physics holds the
resulting position over the step's RK4 substeps (zero-order hold).

### Action mapping ([-1, 1] -> physical)
elevator, rudder: a delta_max (the file's fin max_deflection); thrust: (a + 1) / 2 T_max per
propulsor (both propulsors alike); vector: a mu_max. Channels a task does not drive hold their
trim values. Out-of-range actions are clipped; a non-finite action raises ``ValueError``.
"""

from __future__ import annotations

import functools
import math
import numbers
from dataclasses import dataclass

import numpy as np

from airship_gym._jit import entry_point
from airship_gym.analysis.trim import TrimError, trim_level
from airship_gym.envs import kernels
from airship_gym.envs.config import (
    ELASTIC_OBS,
    MAX_HISTORY_BYTES,
    EnvConfig,
    _real,
)
from airship_gym.envs.core_state import RowDims, allocate, row_arrays
from airship_gym.envs.episode_wind import episode_wind
from airship_gym.envs.metrics import tracking_metrics
from airship_gym.envs.tables import (
    FAILURES,
    OBS_SCALES,
    OBS_TABLE,
    STATUS,
    Status,
    Variant,
    physical_to_action,
    sensor_indices,
)
from airship_gym.envs.tasks import (
    CHANNELS,
    DEFAULT_REWARD_WEIGHTS,
    DOMAIN_RANDOMISATION,
    REWARD_TERMS,
    REWARD_VERSIONS,
    TASKS,
    TRACK_SCALES,
    TRACKED,
    failure_floor,
)
from airship_gym.envs.threads import StepThreads
from airship_gym.model.blas import one_blas_thread
from airship_gym.model.constants import build
from airship_gym.model.dynamics import term_forces
from airship_gym.model.geometry import Geometry
from airship_gym.model.kinematics import dcm_body_to_ned
from airship_gym.model.loads import bending_loads
from airship_gym.model.state import euler_from_quat, quat_from_euler
from airship_gym.model.structure import beam_modes, mass_cloud
from airship_gym.params.io import load_airship
from airship_gym.sim import SimulationError, Simulator
from airship_gym.wind import (
    SteadyWind,
    wind_points_x,
)

__all__ = ["AirshipCore", "ELASTIC_OBS", "OBS_SCALES", "START_ALTITUDE", "START_SPEEDS",
           "STATUS", "RESET_OPTIONS", "START_SPEED_RANGE", "COMMAND_LIMITS"]

# STATUS (kernels.measure's status codes -> info['termination']) and OBS_SCALES live in
# envs/tables.py with the observation table; re-exported here for older imports

START_ALTITUDE = 300.0                           # m (about 1000 ft)
# m/s, trim speeds 18-28 m/s [E]: cruise speeds of the type, below the paper's 30 m/s cases
# (the stand-in fin and thrust data are least certain at the extremes)
START_SPEEDS = tuple(18.0 + 0.5 * k for k in range(21))
# flight envelope [E]: leaving it ends the episode (loss of control); attitude limits well
# beyond normal airship manoeuvring (a few degrees of pitch, ~10 deg of bank in turns)
ENVELOPE = {"roll": math.radians(45.0), "pitch": math.radians(30.0), "airspeed": (5.0, 50.0),
            "altitude_band": 300.0}
# the wind fades in over the first seconds of an episode (half cosine): the episode starts
# from the calm-air trim, and a step into full turbulence would be a sharp-edged gust
WIND_FADE_IN = 5.0   # s
# reset(options=...): the keys, and the ranges they are checked against [E]: start speeds
# around the 18-28 m/s of the random starts (tested at 12.25 and 24 m/s,
# tests/envs/test_env_card.py; a speed without a level trim raises RuntimeError); commanded
# changes within the envelope (an airspeed change of 15 m/s, the altitude band, a half turn)
RESET_OPTIONS = {"airspeed": "start airspeed [m/s]",
                 "heading": "start heading [deg]",
                 "command": "commanded changes {quantity: change} over the tracked quantities "
                            "(airspeed m/s, altitude m, heading deg)",
                 "wind_seed": "seed of the episode's wind (turbulence and gust) alone"}
START_SPEED_RANGE = (10.0, 32.0)
COMMAND_LIMITS = {"airspeed": 15.0, "altitude": 300.0, "heading": 180.0}


@dataclass(frozen=True)
class HullDrawing:
    """What the renderer needs of the hull: stations eps [m] from the nose, radius R [m],
    mode shapes psi (N, n) at those stations, fin root/tip stations, the c.v. station."""

    eps: np.ndarray
    R: np.ndarray
    psi: np.ndarray
    fin_eps: tuple
    fin_span: float
    eps_cv: float


@functools.lru_cache(maxsize=8)
@one_blas_thread
def _model(ship: str, variant: str, n_modes: int, terms: tuple = ()):
    """(airship, constants, bending loads, hull drawing) of one model, built once per
    process; ``terms``: (name, on) pairs of force terms switched (``constants.TERMS``)."""
    airship = load_airship(ship)
    c = build(airship, variant, n_modes, terms=dict(terms))
    geom = Geometry(airship)
    modes = beam_modes(geom, mass_cloud(geom), n_modes)
    eps = np.linspace(0.0, airship.hull.length, 81)
    f = airship.fins
    draw = HullDrawing(eps=eps, R=geom.hull.radius(eps), psi=modes.psi(eps),
                       fin_eps=(f.root_le_station, f.root_le_station + f.root_chord,
                                f.root_le_station + f.tip_le_offset,
                                f.root_le_station + f.tip_le_offset + f.tip_chord),
                       fin_span=f.semispan, eps_cv=float(geom.eps_cv))
    return airship, c, bending_loads(geom, modes), draw


_MASS_FIELDS = ("m", "S0", "J0", "P", "A", "J1", "E", "H0", "C", "G", "M33")
_AIR_FIELDS = ("M_rr", "M_rq", "M_qq", "M_rs", "M_qs", "M_ss")


def randomised_constants(c, et: float, mass: float, rho: float):
    """Constants with the stiffness, every mass integral and the air density scaled.

    Exact for these uniform factors: EI = pi R^3 ET scales K and leaves the mode shapes; a
    uniform mass factor scales every mass integral (and M_sys) and leaves the shapes; the
    added-mass matrices and the viscous coefficients are proportional to rho (the viscous
    table is rebuilt from rho by ``replace``)."""
    f = {"K": c.K * et, "rho": c.rho * rho}
    for k in _MASS_FIELDS:
        f[k] = getattr(c, k) * mass
    for k in _AIR_FIELDS:
        f[k] = getattr(c, k) * rho
    return c.replace(**f)


# the error history's steps at reset: it grows with the episode (doubling) up to max_steps, so
# that its memory follows the episode's length, not max_episode_steps (1024 steps: 24.6 kB an
# airship; the default 600-step episode never grows it)
HISTORY_START = 1024


def _checked_history(num: int, steps: int) -> int:
    """``steps``, if the error histories of ``num`` airships over that many steps (24 bytes a
    step each) fit in ``MAX_HISTORY_BYTES``."""
    size = num * (steps + 1) * 24
    if size > MAX_HISTORY_BYTES:
        raise ValueError(f"{num} airships x {steps} steps would keep {size / 2**30:.1f} GiB of "
                         f"error history (limit {MAX_HISTORY_BYTES / 2**30:g} GiB): shorten the "
                         "episodes or use fewer airships")
    return steps


def _option_real(name, v, lo, hi) -> float:
    """A reset option checked as the env kwargs are (``config._real``: type, finite, range)."""
    return _real(f"options[{name!r}]", v, lo, hi)


def _wrap(a):
    return (a + np.pi) % (2.0 * np.pi) - np.pi


@row_arrays
class AirshipCore:
    """B airships of one task (see :mod:`airship_gym.envs.flex_airship` for the meaning of
    every argument)."""

    def __init__(self, num: int, task: str = "full", config: EnvConfig | None = None, *,
                 num_threads: int | None = None, **kwargs):
        """``config``, or the environment kwargs it is made of (validated by
        :meth:`EnvConfig.from_kwargs`). ``num_threads``: threads of the step kernel
        (:class:`~airship_gym.envs.threads.StepThreads`; None: chosen by timing)."""
        if task not in TASKS:
            raise ValueError(f"unknown task {task!r}; known: {sorted(TASKS)}")
        if config is not None and kwargs:
            raise TypeError("give either config or environment kwargs, not both")
        cfg = config if config is not None else EnvConfig.from_kwargs(**kwargs)
        self.config = cfg
        self.task = TASKS[task]
        self.num = int(num)
        self.threads = StepThreads(self.num, num_threads)
        self.max_steps = _checked_history(self.num, cfg.steps)
        variant, elastic_obs, n_sensors = cfg.variant, cfg.elastic_obs, cfg.n_sensors
        self.airship, c0, self.loads, self.drawing = _model(cfg.ship, variant, cfg.n_modes,
                                                       tuple(sorted(cfg.terms.items())))
        if n_sensors > self.loads.eps.size:
            raise ValueError(f"n_sensors must be at most the {self.loads.eps.size} load "
                             f"stations, got {n_sensors}")
        if not self.airship.thrusters:
            raise ValueError(f"airship file {cfg.ship!r} has no propulsor: the environments' "
                             "thrust channel needs at least one")
        self.variant = variant
        self.sim = Simulator(c0, dt=cfg.dt, control_dt=1.0 / cfg.control_rate)
        self.c0 = c0
        self.T = self.sim.control_dt
        rv = REWARD_VERSIONS[cfg.reward_version]
        self.reward_form = rv
        w = dict(DEFAULT_REWARD_WEIGHTS, **rv["weights"])
        w["load"] = self.task.load_weight
        w.update(cfg.reward_weights)
        self.weights = w
        # the constrained tasks' episode cost budget (None: not a constrained task)
        self.cost_budget = (self.task.cost_budget if cfg.cost_budget is None
                            else cfg.cost_budget)
        self.elastic_obs = elastic_obs
        self.load_limit = cfg.load_limit
        # a failure ending charges the rest of the episode at the worst cost of a flying step,
        # 1 - load_limit (a step at M_b / M_w >= 1 ends the episode), so that no crash meets a
        # cost budget that flying would not
        self.failure_cost = bool(cfg.failure_cost)
        self._failure_codes = np.array(sorted(FAILURES))
        self.steady = SteadyWind(cfg.wind_ned)
        self.w20 = self.task.turbulence_w20 if cfg.turbulence_w20 is None else cfg.turbulence_w20
        self.gust = self.task.gust if cfg.gust is None else cfg.gust
        self.dr = self._dr_ranges(cfg.domain_randomisation)
        self.calm = (not self.w20 and not self.gust and not np.any(self.steady.velocity_ned)
                     and not (self.dr and self.dr.get("wind_w20", (0, 0))[1] > 0))
        lay = self.sim.layout
        self.lay = lay
        self.N = c0.N
        self.n_thrusters = lay.n_thrusters
        self.x_wind = wind_points_x(c0)
        self.n_wind = self.x_wind.size
        # With the gust strip term off (the -v0 ids) its stations ahead of eps_V are not
        # sampled: nothing reads them, and the sampled points are those of the model without
        # the term (the turbulence field is drawn no further ahead than they reach, so the -v0
        # rollouts keep their bits, tests/envs/test_v0_reproducible.py). Their rows get the
        # c.v. wind (uniform: the term would be zero anyway).
        self._n_sampled = (self.n_wind if cfg.terms.get("gust", True)
                           else self.n_wind - int(c0.xg.size))
        # actuator limits and dynamics (airship file)
        act = self.airship.actuators
        self.limits = np.array([c0.max_deflection, c0.max_deflection,
                                float(np.min(c0.max_thrust)), float(np.min(c0.max_vector))])
        self.tau = np.array([act.surface_time_constant, act.surface_time_constant,
                             act.thrust_time_constant, act.vector_time_constant])
        self.rate = np.array([math.radians(act.surface_rate_deg_s),
                              math.radians(act.surface_rate_deg_s), act.thrust_rate,
                              math.radians(act.vector_rate_deg_s)])
        self.lag = np.exp(-self.T / self.tau)
        self.active = np.array([ch in self.task.actions for ch in CHANNELS])
        self.n_act = int(self.active.sum())
        self.tracked = np.array([q in self.task.tracked for q in TRACKED])
        self.track_scale = np.array([TRACK_SCALES[q] for q in TRACKED])
        # sensor stations for the "bending" observation: evenly spread over the load stations
        self.sensor_idx = sensor_indices(self.loads.eps.size, n_sensors)
        self.sensor_eps = self.loads.eps[self.sensor_idx]
        # modal-observation scales: q_i at which mode i alone reaches M_w somewhere; rates
        # scaled by the vacuum frequency sqrt(K_ii / M33_ii)
        qref = 1.0 / np.max(np.abs(self.loads.EI_psi2) / self.loads.M_w, axis=1)
        self.q_ref = np.concatenate([qref, qref])
        om = np.sqrt(np.diag(c0.K) / np.diag(c0.M33)) if self.N else np.zeros(0)
        self.qd_ref = self.q_ref * om
        self.obs_names = self._obs_names()
        self.act_names = [ch for ch in CHANNELS if ch in self.task.actions]
        self._trims: dict = {}
        self._alloc()

    # ------------------------------------------------------------------ setup
    @staticmethod
    def _dr_ranges(dr):
        """The randomisation ranges: none, all defaults (True), or the defaults updated by
        the (validated) ranges given."""
        if dr is False:
            return {}
        ranges = dict(DOMAIN_RANDOMISATION)
        if dr is not True:
            ranges.update(dr)
        return ranges

    def _obs_names(self):
        names = [e.name for e in OBS_TABLE]
        if self.elastic_obs == "bending":
            for plane in ("vertical", "lateral"):
                names += [f"bending_{plane}_{e:.1f}m" for e in self.sensor_eps]
        elif self.elastic_obs == "modal":
            names += [f"q{i + 1}" for i in range(2 * self.N)]
            names += [f"q{i + 1}_dot" for i in range(2 * self.N)]
        return names

    def obs_entries(self) -> list[dict]:
        """Every observation entry in order: name, unit, scale (the divisor), meaning, and
        the bounds of the observation box (``tables.OBS_TABLE``, then the elastic entries of
        ``elastic_obs``, which are unbounded: a wrinkling step's loads exceed M_w)."""
        out = [{"name": e.name, "unit": e.unit, "scale": e.divisor, "meaning": e.meaning,
                "low": -e.bound, "high": e.bound} for e in OBS_TABLE]
        inf = math.inf
        for name in self.obs_names[len(OBS_TABLE):]:
            if name.startswith("bending_"):
                plane, at = name.split("_")[1:]
                m = "M_y" if plane == "vertical" else "M_z"
                out.append({"name": name, "unit": "N m", "scale": "M_w(x)",
                            "meaning": f"{m} / M_w at x = {at} from the nose ({plane} plane)",
                            "low": -inf, "high": inf})
            else:
                i = int(name[1:].split("_")[0]) - 1
                rate = name.endswith("_dot")
                scale = float(self.qd_ref[i] if rate else self.q_ref[i])
                out.append({"name": name, "unit": "1/s" if rate else "1", "scale": scale,
                            "meaning": (f"modal rate qdot_{i + 1} / (q_ref omega)" if rate
                                        else f"modal coordinate q_{i + 1} / q_ref"),
                            "low": -inf, "high": inf})
        return out

    def obs_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) float32 of the observation box (:meth:`obs_entries`)."""
        e = self.obs_entries()
        return (np.array([d["low"] for d in e], np.float32),
                np.array([d["high"] for d in e], np.float32))

    def _alloc(self):
        B = self.num
        self.PK = None                        # (B, L) once domain randomisation tiles it
        self._pk_shared = self.c0.pk[None, :]
        dims = RowDims(
            rows=B, state=self.lay.n, inputs=self.lay.n_u, generalised=6 + 2 * self.N,
            wind_points=self.n_wind, actions=self.n_act, steps=self._history_start(),
            stations=self.loads.eps.size, observations=len(self.obs_names),
            reward_terms=len(REWARD_TERMS))
        self._S = allocate(dims, self._pk_shared)
        self._hist_bound = 0                 # >= every row's k (advance, _grow_history)
        self.start = np.zeros((B, 3))        # initial airspeed, altitude, heading
        self.fields: list = [None] * B
        self._started = np.zeros(B, dtype=bool)    # reset at least once
        self._all_started = False
        self._a_shape = (B, self.n_act)
        # shapes also taken (reshaped): one airship's (n,), one action channel's (B,)
        self._a_shapes = {self._a_shape}
        if B == 1:
            self._a_shapes |= {(self.n_act,)} | ({()} if self.n_act == 1 else set())
        if self.n_act == 1:
            self._a_shapes.add((B,))
        env_ = ENVELOPE
        self._envelope = np.array([env_["roll"], env_["pitch"], *env_["airspeed"],
                                   START_ALTITUDE, env_["altitude_band"]])
        self._all_mask = np.ones(B, dtype=bool)
        self._variant_id = int(Variant.of(self.variant))
        self._active_idx = np.flatnonzero(self.active).astype(np.int64)
        self.rate_step = self.rate * self.T    # rate limit x control step, per channel
        self._tracked_f = self.tracked.astype(float)
        self._weights = np.array([self.weights[t.name] for t in REWARD_TERMS])
        self._elastic_mode = ELASTIC_OBS.index(self.elastic_obs)
        # the divisor of each scaled flight entry, in the order the kernel writes them
        self._obs_div = np.array([OBS_SCALES[e.scale] for e in OBS_TABLE if e.scale is not None])
        self._records()

    def _records(self):
        """The kernels' records: EnvParams from this core's fixed arrays, and the row state
        (:mod:`core_state`, which owns the row arrays) pointed at the current constant
        buffers; rebuilt whenever an array is replaced (episode length, per-row constants)."""
        self._P = kernels.EnvParams(
            variant=self._variant_id, n_modes=self.N, n_thrusters=self.n_thrusters, dt=self.sim.dt,
            substeps=self.sim.substeps, max_steps=self.max_steps, active=self._active_idx,
            limits=self.limits, lag=self.lag, rate_step=self.rate_step,
            EI_psi2=self.loads.EI_psi2, M_w=self.loads.M_w, track_scale=self.track_scale,
            tracked=self._tracked_f, weights=self._weights,
            failure_floor=float(failure_floor(self.weights)),
            failure_fixed=self.reward_form["failure"] == "fixed",
            effort_trim=1.0 if self.reward_form["effort_from_trim"] else 0.0,
            load_free=float(self.reward_form["load_threshold"]),
            load_limit=float(self.load_limit),
            envelope=self._envelope, sensor_idx=self.sensor_idx,
            elastic_mode=self._elastic_mode, q_ref=self.q_ref, qd_ref=self.qd_ref,
            obs_div=self._obs_div)
        self._S = self._S._replace(PK=self._pk())
        # the kernels bound to these records (airship_gym._jit.entry_point: about 10 % of a
        # step saved; every call checked against these types and shapes): the records are
        # rebuilt, and the kernels bound again, whenever one of their arrays is replaced;
        # the masks are (B,) bool, the actions (B, n_act) float64 C arrays (as_actions)
        mask, a = self._all_mask, np.zeros((self.num, self.n_act))
        self._measure_k = entry_point(kernels.measure, self._P, self._S, mask, True, a)
        self._advance_k = entry_point(kernels.advance, self._P, self._S, mask, a)
        self._advance_parallel_k = (entry_point(kernels.advance_parallel, self._P, self._S,
                                                mask, a) if self.num > 1 else self._advance_k)

    @property
    def params(self) -> kernels.EnvParams:
        """The kernels' fixed inputs (read only: the core rebuilds them when it changes)."""
        return self._P

    def _history_start(self) -> int:
        """The steps the error history holds at first: the episode's, up to HISTORY_START
        (it grows with the episode, :meth:`_grow_history`)."""
        return min(self.max_steps, HISTORY_START)

    def _grow_history(self) -> None:
        """Room for the next step in the error history: its rows doubled (up to the episode's
        max_steps + 1), the steps so far kept, the kernels bound to the new record."""
        need = int(self.k.max()) + 2          # rows for every k after the coming step
        self._hist_bound = need - 1
        old = self._S.err_hist
        if need <= old.shape[1]:
            return
        rows = min(self.max_steps + 1, max(need, 2 * old.shape[1]))
        new = np.zeros((self.num, rows, 3))
        new[:, :old.shape[1]] = old
        self._S = self._S._replace(err_hist=new)
        self._records()

    # ------------------------------------------------------------------ reset
    def _trim(self, c, airspeed):
        key = (id(c), airspeed)
        tr = self._trims.get(key)
        if tr is None:
            sim = self.sim if c is self.c0 else Simulator(c, dt=self.sim.dt,
                                                          control_dt=self.sim.control_dt)
            try:
                tr = trim_level(sim, airspeed)
            except (TrimError, SimulationError) as exc:
                raise RuntimeError(f"no level trim at {airspeed} m/s for this model: {exc}") \
                    from exc
            if c is self.c0:
                self._trims[key] = tr
        return tr

    def reset_options(self, options) -> dict:
        """``reset(options=...)`` checked (:data:`RESET_OPTIONS`): a dict of the known keys,
        each of the right type and range, else a ``TypeError``/``ValueError`` naming it."""
        if options is None:
            return {}
        if not isinstance(options, dict):
            raise TypeError(f"options must be a dict (keys {sorted(RESET_OPTIONS)}) or None, "
                            f"got {type(options).__name__} {options!r}")
        unknown = sorted(set(options) - set(RESET_OPTIONS))
        if unknown:
            raise ValueError(f"unknown reset option(s) {unknown}; known: {sorted(RESET_OPTIONS)}")
        out = {}
        lo, hi = START_SPEED_RANGE
        if options.get("airspeed") is not None:
            out["airspeed"] = _option_real("airspeed", options["airspeed"], lo, hi)
        if options.get("heading") is not None:
            out["heading"] = _option_real("heading", options["heading"], -180.0, 180.0)
        cmd = options.get("command")
        if cmd is not None:
            if not isinstance(cmd, dict):
                raise TypeError(f"options['command'] must be a dict of commanded changes over "
                                f"{list(self.task.tracked)}, got {type(cmd).__name__} {cmd!r}")
            bad = sorted(set(cmd) - set(self.task.tracked))
            if bad:
                raise ValueError(f"options['command']: {bad} not tracked by the "
                                 f"{self.task.name!r} task (tracks {list(self.task.tracked)})")
            out["command"] = {q: _option_real(f"command[{q!r}]", v, -COMMAND_LIMITS[q],
                                              COMMAND_LIMITS[q]) for q, v in cmd.items()}
        ws = options.get("wind_seed")
        if ws is not None:
            if not isinstance(ws, numbers.Integral) or isinstance(ws, bool) or ws < 0:
                raise ValueError(f"options['wind_seed'] must be a non-negative int, got {ws!r}")
            out["wind_seed"] = int(ws)
        return out

    def reset_rows(self, rows, rngs, options=None):
        """Start new episodes in ``rows``, drawing from ``rngs`` (one Generator per row);
        ``options`` (checked by :meth:`reset_options`) fix the start airspeed and heading,
        the commanded changes and the wind's seed of every row reset."""
        opts = self.reset_options(options)
        for b, rng in zip(rows, rngs, strict=True):
            self._reset_row(int(b), rng, opts)

    def _reset_row(self, b, rng, opts=None):
        opts = opts or {}
        c = self.c0
        dr = self.dr
        w20 = self.w20
        if dr:
            f = {k: rng.uniform(*dr[k]) for k in ("envelope_ET", "mass_scale", "air_density",
                                                   "wind_w20")}
            c = randomised_constants(self.c0, f["envelope_ET"], f["mass_scale"],
                                     f["air_density"])
            self.et[b] = f["envelope_ET"]
            w20 = max(w20, f["wind_w20"])
            if self.PK is None:
                self.PK = np.tile(self.c0.pk, (self.num, 1))
                self._records()
            self.PK[b] = c.pk
        # the draws are made whatever the options, so that the options change only what they
        # name (the row's random stream is the same up to the wind)
        V0 = float(START_SPEEDS[rng.integers(len(START_SPEEDS))])
        psi0 = float(rng.uniform(-np.pi, np.pi))
        V0 = opts.get("airspeed", V0)
        if "heading" in opts:
            psi0 = math.radians(opts["heading"])
        tr = self._trim(c, V0)
        phi, theta, _ = euler_from_quat(tr.x[3:7])
        x = tr.x.copy()
        x[3:7] = quat_from_euler(phi, theta, psi0)
        x[0:3] = (0.0, 0.0, -START_ALTITUDE)
        self.X[b] = x
        self.GEN[b] = 0.0
        lay = self.lay
        trim_act = np.array([tr.u[0], tr.u[1], tr.u[lay.thrust].mean(), tr.u[lay.vector].mean()])
        self.act[b] = trim_act
        self._input_row(b)
        # the agent's previous action: the trim positions in action units
        self.trim_a[b] = self._to_action(trim_act)
        self.a_prev[b] = self.trim_a[b, self.active]
        d = np.zeros(3)
        for i, q in enumerate(TRACKED):
            r = self.task.command.get(q, 0.0)
            if r:
                d[i] = rng.uniform(-r, r)
            if q in opts.get("command", {}):
                d[i] = opts["command"][q]
        d[2] = math.radians(d[2])
        self.start[b] = (V0, START_ALTITUDE, psi0)
        self.cmd[b] = (V0 + d[0], START_ALTITUDE + d[1], _wrap(psi0 + d[2]))
        wind_rng = (np.random.default_rng(opts["wind_seed"]) if "wind_seed" in opts else rng)
        self.fields[b] = episode_wind(wind_rng, psi0, START_ALTITUDE, self.steady, w20,
                                      self.gust)
        self.k[b] = 0
        self.status[b] = Status.RUNNING
        self.done[b] = False
        self._started[b] = True
        self._all_started = bool(self._started.all())
        self.reward[b] = 0.0
        self.peak_load[b] = 0.0
        self.cost_sum[b] = 0.0
        self._wind_row(b)
        self.err_hist[b] = 0.0
        mask = np.zeros(self.num, dtype=bool)
        mask[b] = True
        self._measure(mask, False)

    # ------------------------------------------------------------------ pieces
    def _to_action(self, act):
        """Physical positions (…, 4) -> action units [-1, 1] (``tables.physical_to_action``)."""
        return physical_to_action(act, self.limits)

    def _input_row(self, b):
        a = self.act[b]
        u = self.U[b]
        u[0], u[1] = a[0], a[1]
        u[self.lay.thrust] = a[2]
        u[self.lay.vector] = a[3]

    def _wind_row(self, b):
        f = self.fields[b]
        if f is None:
            self.WIND[b] = 0.0
            return
        psi = euler_from_quat(self.X[b, 3:7])[2]
        t = self.k[b] * self.T
        fade = 1.0 if t >= WIND_FADE_IN else 0.5 * (1.0 - math.cos(math.pi * t / WIND_FADE_IN))
        n = self._n_sampled
        self.WIND[b, :n] = fade * f.sample(self.x_wind[:n], track=psi)
        self.WIND[b, n:] = self.WIND[b, 0]

    def _measure(self, mask, accumulate, a=None):
        """Loads, errors, reward terms, status and observations of the masked rows
        (kernels.measure)."""
        self._measure_k(self._P, self._S, mask, bool(accumulate),
                        self.a_prev if a is None else a)

    def _pk(self):
        return self._pk_shared if self.PK is None else self.PK

    def elastic_q(self, b):
        """The elastic coordinates behind row b's loads: the state's q (flexible), q_s of
        Eq. (34) (quasi-static), zeros (rigid)."""
        if self.variant == "flexible":
            return self.X[b, self.lay.q].copy()
        if self.variant == "quasi_static":
            pk = self.c0.pk if self.PK is None else self.PK[b]
            return term_forces(self.X[b], self.U[b], self.WIND[b], pk)[1]
        return np.zeros(2 * self.N)

    @property
    def last_station(self):
        return self.loads.eps[self.last_station_idx]

    def observe(self, rows=None):
        """Observations (float32) of ``rows`` (default all), as measured last."""
        return self.obs.copy() if rows is None else self.obs[rows]

    # ------------------------------------------------------------------ step
    def as_actions(self, actions) -> np.ndarray:
        """``actions`` as the (B, n_act) float64 array the kernels take; one airship's (n,)
        and one channel's (B,) are reshaped. A wrong shape or a non-numeric dtype raises,
        naming the expected shape and channels (values are checked by the kernel)."""
        B = self.num
        a = np.asarray(actions)
        if a.shape != self._a_shape:
            if a.shape not in self._a_shapes:
                n = self.n_act
                want = f"({n},)" if B == 1 else f"({B}, {n})"
                raise ValueError(f"{'action' if B == 1 else 'actions'} must have shape {want} "
                                 f"({', '.join(self.act_names)}), got shape {a.shape}")
            a = a.reshape(self._a_shape)
        if a.dtype.kind not in "iuf":
            raise TypeError(f"actions must be real numbers, got dtype {a.dtype}")
        return np.ascontiguousarray(a, dtype=np.float64)

    def _mask(self, mask) -> np.ndarray:
        mask = self._all_mask if mask is None else np.ascontiguousarray(mask, dtype=bool)
        if mask.shape != (self.num,):
            raise ValueError(f"mask must have shape ({self.num},), got {mask.shape}")
        if not self._all_started and not self._started[mask].all():
            raise RuntimeError("step() before reset(): call reset() to start an episode first")
        return mask

    @staticmethod
    def _refuse(code: int, a, mask):
        """The error of a step the kernel refused (``kernels._check_rows`` code)."""
        if code == 1:
            raise ValueError(f"action must be finite, got {a[mask].tolist()}")
        raise RuntimeError("this episode has ended (terminated or truncated): call reset() "
                           "before stepping again")

    def check_step(self, actions, mask=None) -> tuple[np.ndarray, np.ndarray]:
        """Every check of :meth:`advance`, changing nothing: the actions and mask as advance
        takes them, or the error it would raise (the first masked row that has ended its
        episode or has a non-finite action decides, as in the kernel)."""
        mask = self._mask(mask)
        a = self.as_actions(actions)
        bad = mask & (self.done | ~np.isfinite(a).all(axis=1))
        if bad.any():
            self._refuse(2 if self.done[int(np.argmax(bad))] else 1, a, mask)
        return a, mask

    def advance(self, actions, mask=None):
        """Advance the rows of ``mask`` (default: all) one control step; ``actions``
        (B, n_act) (rows outside the mask are ignored). Afterwards ``reward``, ``status``
        (STATUS codes), ``obs`` and the info arrays hold the new values of those rows. A
        refused step (:meth:`check_step`'s errors) changes nothing."""
        mask = self._mask(mask)
        a = self.as_actions(actions)
        self._hist_bound += 1               # an upper bound of every row's k after this step
        if self._hist_bound >= self._S.err_hist.shape[1]:
            self._grow_history()
        self._ok[:] = True
        code = self.threads(self._advance_k, self._advance_parallel_k, self._P, self._S, mask, a)
        if code:
            self._refuse(code, a, mask)
        if not self.calm:
            for b in np.flatnonzero(mask):
                f = self.fields[b]
                if f is not None:
                    R = dcm_body_to_ned(self.X[b, 3:7])
                    v = R @ self.X[b, 7:10]
                    f.advance(float(np.hypot(v[0], v[1])) * self.T)
                    self._wind_row(b)
        self._measure(mask, True, a)
        if self.failure_cost:
            failed = mask & np.isin(self.status, self._failure_codes)
            if failed.any():
                rest = (self.max_steps - self.k[failed]) * (1.0 - self.load_limit)
                self.cost[failed] += rest
                self.cost_sum[failed] += rest

    def _info_columns(self):
        """The step info, one (B,) array per key: the reward terms (``tasks.REWARD_TERMS``),
        then the loads, the cost, the flight quantities and the commands."""
        fl, cmd = self.flight, self.cmd
        cols = [(f"reward_{t.name}", self.terms[:, i]) for i, t in enumerate(REWARD_TERMS)]
        cols += [("load_ratio", self.last_ratio), ("load_station", self.last_station),
                 ("cost", self.cost), ("airspeed", fl[:, kernels.F_AIRSPEED]),
                 ("altitude", fl[:, kernels.F_ALTITUDE]), ("airspeed_cmd", cmd[:, 0]),
                 ("altitude_cmd", cmd[:, 1]), ("heading_cmd", np.degrees(cmd[:, 2]))]
        return cols

    def reset_info(self, rows) -> dict:
        """The reset info of ``rows`` as (len(rows),) arrays: the commands (heading in deg, as
        the options) and the start's load ratio (``tables.INFO_TABLE``)."""
        c = self.cmd[rows]
        return {"airspeed_cmd": c[:, 0].copy(), "altitude_cmd": c[:, 1].copy(),
                "heading_cmd": np.degrees(c[:, 2]), "load_ratio": self.last_ratio[rows].copy()}

    def info_row(self, b) -> dict:
        """The step info of row b as floats (the single environment's ``info``)."""
        return {k: float(v[b]) for k, v in self._info_columns()}

    def info_arrays(self) -> dict:
        """The step info of every row as (B,) arrays (the vector environment's ``info``)."""
        return {k: v.copy() for k, v in self._info_columns()}

    # ------------------------------------------------------------------ metrics
    def episode_metrics(self, b) -> dict:
        """End-of-episode metrics of row b: RMS tracking error, rise time (10-90 %), settling
        time (last exit from the band max(5 % of the change, the tracking scale)), overshoot
        [% of the change] per tracked quantity (:func:`metrics.tracking_metrics`), peak load
        ratio and summed cost."""
        n = int(self.k[b])
        out = {"episode_steps": n, "peak_load_ratio": float(self.peak_load[b]),
               "episode_cost": float(self.cost_sum[b])}
        for i, q in enumerate(TRACKED):
            if not self.tracked[i]:
                continue
            change = self.cmd[b, i] - self.start[b, i]
            if i == 2:
                change = _wrap(change)
            m = tracking_metrics(self.err_hist[b, :n + 1, i], change, self.track_scale[i],
                                 self.T)
            # the heading in deg, as the options and info['heading_cmd'] give it
            out[f"rms_{q}_error"] = math.degrees(m["rms"]) if i == 2 else m["rms"]
            out[f"rise_time_{q}"] = m["rise_time"]
            out[f"settling_time_{q}"] = m["settling_time"]
            out[f"overshoot_{q}"] = m["overshoot"]
        return out


