"""LQR policies designed on the linearised airship of the stability analysis.

:class:`LQRPolicy` (``model="rigid"`` or ``"flexible"``) has the interface of the other
policies (``reset(env)``, ``act(obs) -> action``). At the first step of an episode it reads the
trim airspeed from the observation, trims the *design model* at that speed with the
environment's own trim (``analysis.trim.trim_level``: level flight on elevator and thrust),
linearises it (``analysis.linearize.linearize``, the paper's Sec. IV.D) and designs, per
plane, a discrete infinite-horizon LQR at the control rate. Designs are cached per airship,
model and speed.

Design model of each plane (deviations from the trim)::

    longitudinal: theta, u, w, q, [q_N+1.., q_dot..], h_err, int e_V, int h_err, delta_E, T
    lateral:      phi, v, p, r, [q_1..q_N, q_dot..], psi_err, delta_R

The continuous plant (A, B of the linearisation plus the kinematic rows h_dot = sin(theta0) u
- cos(theta0) w + V0 cos(gamma0) theta and psi_dot = r / cos(theta0)) is discretised exactly
for a zero-order hold of the *actuator positions* over a control step (the environment holds
them over its RK4 substeps); the actuators are the environment's first-order lags, exact in
discrete time (``lag = exp(-T / tau)``), whose input is the command; the integrators are
forward Euler sums of the tracking errors. Both propulsors get the same thrust (the env drives
them together), so the thrust column is the sum of the two. The thrust-vector channel is held
at 0, as the PID does. Only the channels a task drives are in the design; the tracked
quantities of the task choose the error states and integrators.

* ``model="rigid"``: designed on the rigid variant; the elastic states are not in the model
  (a design that ignores the flexibility, as a rigid-airship autopilot would be) and the
  policy is state feedback on the measured rigid states.
* ``model="flexible"``: designed on the flexible variant, with the bending moments at the
  sensor stations in the cost (Bryson weight at ``LOAD_DEVIATION`` of the wrinkling moment).
  The elastic coordinates are not measured directly, only the bending-moment ratios at the
  sensor stations, so the policy runs a steady-state Kalman filter (``scipy.linalg.
  solve_discrete_are`` on the dual problem) on the design model: LQG.

Weights (Bryson's rule: 1 / max acceptable deviation squared; [E], chosen from the tasks'
tracking scales and the PID's limits, not optimised): see ``MAX_DEV``. Commands are limited to
the PID's surface limit (+-10 deg) and the thrust range, and the integrators are clamped
against wind-up. The linearisations need no python-control; scipy's Riccati solvers do it.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm, solve_discrete_are

from airship_gym.analysis.linearize import linearize
from airship_gym.analysis.trim import trim_level
from airship_gym.envs.tables import (
    N_FLIGHT_OBS,
    OBS_SCALES,
    obs_index,
    thrust_from_action,
    thrust_to_action,
)
from airship_gym.envs.tasks import CHANNELS
from airship_gym.model.constants import build
from airship_gym.model.state import euler_from_quat
from airship_gym.sim import Simulator

__all__ = ["LQRPolicy", "MAX_DEV", "design"]

# observation indices (envs/tables.py OBS_TABLE)
O_EV, O_EH, O_EPSI, O_U, O_V, O_W, O_P, O_Q, O_R, O_PHI, O_THETA = obs_index(
    "airspeed_error", "altitude_error", "heading_error", "u", "v", "w", "p", "q", "r", "roll",
    "pitch")
O_ELEV, O_RUDDER, O_THRUST = obs_index("elevator", "rudder", "thrust")
O_ELASTIC = N_FLIGHT_OBS

SURFACE_LIMIT = math.radians(10.0)   # rad, the same controller surface limit as the PID
LOAD_DEVIATION = 0.1                 # [E] bending-moment ratio change worth one unit of cost
# Bryson's rule: the largest deviation accepted of each state / input [E]
MAX_DEV = {
    "theta": math.radians(5.0), "u": 1.0, "w": 1.0, "q": math.radians(2.0),
    "phi": math.radians(5.0), "v": 1.0, "p": math.radians(2.0), "r": math.radians(2.0),
    "h_err": 5.0,              # m: the altitude tracking scale of the reward
    "int_ev": 10.0,            # (m/s) s
    "int_h": 50.0,             # m s
    "psi_err": math.radians(5.0),   # the heading tracking scale of the reward
    "delta_E": SURFACE_LIMIT, "delta_R": SURFACE_LIMIT,
    "T": None,                 # set per airship: half the maximum thrust per propulsor
}
INT_LIMIT = {"int_ev": 20.0, "int_h": 200.0}   # clamp of the integrators (anti-wind-up)

_DESIGNS: dict = {}
_SIMS: dict = {}


def _is_elastic(name: str) -> bool:
    """q1, q2_dot, ... (not the pitch rate q)."""
    return name[0] == "q" and name[1:2].isdigit()


def _design_sim(core, model):
    """A simulator of the design model (the env's own constants when they are the same)."""
    key = (id(core.airship), model, core.N, core.T)
    if key not in _SIMS:
        c = core.c0 if model == core.variant else build(core.airship, model, core.N)
        _SIMS[key] = Simulator(c, dt=core.sim.dt, control_dt=core.T)
    return _SIMS[key]


class PlaneDesign:
    """One plane's discrete design: z+ = Ad z + Bd c, c = -K z (see the module docstring).

    Attributes: names (design states), inputs (channels), Ad, Bd, K, Q, R; for the Kalman
    filter Cm (measured outputs) and L (gain), or None (state feedback); set by ``_plane``:
    Cs (bending-sensor rows, or None), x0 (trim values of the design states: the elastic
    coordinates' static deformation), y0 = Cs x0 (the sensors at the trim) and non_el (indices
    of the measured, non-elastic design states)."""

    def __init__(self, names, inputs, Ad, Bd, Q, R, Cm=None, W=None, V=None):
        self.names, self.inputs = list(names), list(inputs)
        self.Ad, self.Bd, self.Q, self.R = Ad, Bd, Q, R
        P = solve_discrete_are(Ad, Bd, Q, R)
        self.K = np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad)
        self.Cm, self.L = Cm, None
        if Cm is not None:
            S = solve_discrete_are(Ad.T, Cm.T, W, V)
            self.L = S @ Cm.T @ np.linalg.inv(Cm @ S @ Cm.T + V)

    def closed_loop_radius(self) -> float:
        """Spectral radius of Ad - Bd K (< 1: the design model is stabilised)."""
        return float(np.max(np.abs(np.linalg.eigvals(self.Ad - self.Bd @ self.K))))


def design(core, model: str, airspeed: float):
    """Both planes' designs for the env core ``core`` at ``airspeed`` (cached)."""
    key = (id(core.airship), model, core.N, round(float(airspeed), 3), core.task.name,
           core.T, tuple(core.sensor_idx))
    if key not in _DESIGNS:
        _DESIGNS[key] = _design(core, model, float(airspeed))
    return _DESIGNS[key]


def _design(core, model, V0):
    if model not in ("rigid", "flexible"):
        raise ValueError(f"LQR design model must be 'rigid' or 'flexible', got {model!r}")
    sim = _design_sim(core, model)
    tr = trim_level(sim, V0)
    lin = linearize(sim, tr)
    T = core.T
    Tmax = float(core.limits[2])
    dev = dict(MAX_DEV, T=0.5 * Tmax)
    theta0 = float(euler_from_quat(tr.x[3:7])[1])
    u0, w0 = float(tr.x[7]), float(tr.x[9])
    tracked = set(core.task.tracked)
    active = set(core.task.actions)
    flex = model == "flexible"
    out = {"trim": tr, "theta0": theta0, "u0": u0, "w0": w0, "V0": V0}
    # ----------------------------------------------------------------- longitudinal
    chans = [ch for ch, name in (("elevator", "delta_E"), ("thrust", "T")) if ch in active]
    if chans:
        out["longitudinal"] = _plane(lin.plane("longitudinal"), chans, dev, core, flex, T,
                                     tracked, theta0, u0, w0, tr)
    if "rudder" in active:
        out["lateral"] = _plane(lin.plane("lateral"), ["rudder"], dev, core, flex, T,
                                tracked, theta0, u0, w0, tr)
    return out


_CH_INPUT = {"elevator": "delta_E", "rudder": "delta_R", "thrust": "T"}


def _plane(sub, chans, dev, core, flex, T, tracked, theta0, u0, w0, tr):
    """The design of one plane from its linear subsystem ``sub`` (LinearModel.plane)."""
    plane = "longitudinal" if "theta" in sub.states else "lateral"
    sidx = [i for i, s in enumerate(sub.states) if flex or not _is_elastic(s)]
    elastic = [i for i in sidx if _is_elastic(sub.states[i])]
    names = [sub.states[i] for i in sidx]
    n = len(sidx)
    A = sub.A[np.ix_(sidx, sidx)]
    act_names = [_CH_INPUT[ch] for ch in chans]
    # both propulsors get the same thrust: the thrust column is the sum of theirs
    cols = {a: [j for j, u in enumerate(sub.inputs)
                if (u.startswith("thrust") if a == "T" else u == a)] for a in act_names}
    Bact = np.column_stack([sub.B[np.ix_(sidx, cols[a])].sum(axis=1) for a in act_names])
    # kinematic error states (continuous): altitude or heading
    kin = []
    if plane == "longitudinal" and "altitude" in tracked and "elevator" in chans:
        row = np.zeros(n)
        row[names.index("u")] = math.sin(theta0)
        row[names.index("w")] = -math.cos(theta0)
        row[names.index("theta")] = u0 * math.cos(theta0) + w0 * math.sin(theta0)
        kin.append(("h_err", row))
    if plane == "lateral" and "heading" in tracked:
        row = np.zeros(n)
        row[names.index("r")] = 1.0 / math.cos(theta0)
        kin.append(("psi_err", row))
    nk = len(kin)
    Ac = np.zeros((n + nk, n + nk))
    Ac[:n, :n] = A
    for j, (_, row) in enumerate(kin):
        Ac[n + j, :n] = row
    Bc = np.vstack([Bact, np.zeros((nk, len(chans)))])
    # exact zero-order-hold discretisation of the actuator positions over one step
    m = n + nk
    na = len(chans)
    E = np.zeros((m + na, m + na))
    E[:m, :m] = Ac * T
    E[:m, m:] = Bc * T
    Ed = expm(E)
    Phi, Gam = Ed[:m, :m], Ed[:m, m:]
    names = names + [k for k, _ in kin]
    # integrators of the tracking errors (forward Euler): e_V ~ u deviation, h_err
    ints = []
    if plane == "longitudinal":
        if "airspeed" in tracked and "thrust" in chans:
            ints.append(("int_ev", names.index("u")))
        if "altitude" in tracked and "elevator" in chans:
            ints.append(("int_h", names.index("h_err")))
    ni = len(ints)
    lag = {"delta_E": core.lag[0], "delta_R": core.lag[1], "T": core.lag[2]}
    nz = m + ni + na
    Ad = np.zeros((nz, nz))
    Bd = np.zeros((nz, na))
    Ad[:m, :m] = Phi
    Ad[:m, m + ni:] = Gam
    for j, (_, src) in enumerate(ints):
        Ad[m + j, m + j] = 1.0
        Ad[m + j, src] = T
    for j, a in enumerate(act_names):
        Ad[m + ni + j, m + ni + j] = lag[a]
        Bd[m + ni + j, j] = 1.0 - lag[a]
    names = names + [k for k, _ in ints] + act_names
    # Bryson weights; elastic states through the bending moments at the sensor stations
    Q = np.zeros((nz, nz))
    for j, s in enumerate(names):
        d = dev.get(s)
        if d:
            Q[j, j] = 1.0 / d ** 2
    R = np.diag([1.0 / dev[a] ** 2 for a in act_names])
    Cs = None
    if elastic:
        Cs = _sensor_rows(core, names)
        Q += Cs.T @ Cs / LOAD_DEVIATION ** 2
    # measurements (flexible design): every non-elastic design state, and the sensors
    Cm = W = V = None
    non_el = [j for j, s in enumerate(names) if not _is_elastic(s)]
    if elastic:
        Cm = np.vstack([np.eye(nz)[non_el], Cs])
        # [E] noise levels of the filter: measurements nearly exact (the env adds no noise;
        # 1e-4 of the wrinkling moment, 1e-4 in the other units), process noise mostly on
        # the elastic rates (unmodelled wind, nonlinearity; 0.1 per step), a little elsewhere
        V = np.eye(Cm.shape[0]) * 1e-8
        W = np.eye(nz) * 1e-8
        for j, s in enumerate(names):
            if s.endswith("_dot"):
                W[j, j] = 1e-2
    d = PlaneDesign(names, chans, Ad, Bd, Q, R, Cm, W, V)
    d.Ac, d.T = Ac, T             # the continuous plane and kinematic states (the first m names)
    d.W, d.V = W, V               # the filter's noise levels (None without a filter)
    d.Cs = Cs
    d.non_el = non_el
    # trim values of the design states (the deviations are taken from these)
    x0 = np.zeros(nz)
    if elastic:
        for j, s in enumerate(names):
            if _is_elastic(s):
                k = int(s[1:].removesuffix("_dot")) - 1
                x0[j] = 0.0 if s.endswith("_dot") else tr.x[13 + k]
    d.x0 = x0
    d.y0 = Cs @ x0 if Cs is not None else None
    return d


def _sensor_rows(core, names):
    """Rows mapping the design state to the env's bending observations of one plane
    (moment / M_w at the sensor stations; Eq. in kernels.measure)."""
    N = core.N
    k = core.sensor_idx
    EI = core.loads.EI_psi2[:, k] / core.loads.M_w[k]      # (N, n_sensors)
    rows = np.zeros((k.size, len(names)))
    for j, s in enumerate(names):
        if _is_elastic(s) and not s.endswith("_dot"):
            i = int(s[1:]) - 1                   # 0..2N-1; lateral i < N, vertical i >= N
            rows[:, j] = EI[i % N]
    return rows


class LQRPolicy:
    """LQR on the rigid or the flexible linear model (module docstring)."""

    def __init__(self, model: str = "rigid"):
        if model not in ("rigid", "flexible"):
            raise ValueError(f"LQR model must be 'rigid' or 'flexible', got {model!r}")
        self.model = model
        self.name = "lqr" if model == "rigid" else "lqr_flex"

    def reset(self, env):
        core = env.unwrapped.core
        self.core = core
        self.channels = [ch for ch in CHANNELS if ch in core.task.actions]
        self.limits = core.limits.copy()
        self.ns = core.sensor_idx.size
        self.bending_obs = core.elastic_obs == "bending"
        if self.model == "flexible" and not self.bending_obs:
            raise ValueError("the flexible LQR estimates the elastic states from the bending "
                             "observation: make the env with elastic_obs='bending'")
        self.T = core.T
        self._first = True

    def _start(self, obs):
        s = OBS_SCALES
        u, v, w = (float(obs[i]) * s[k] for i, k in ((O_U, "u"), (O_V, "v"), (O_W, "w")))
        V0 = math.sqrt(u * u + v * v + w * w)
        self.d = design(self.core, self.model, self.design_speed(V0))
        self.trim_u = self.d["trim"].u
        self.ints = {"int_ev": 0.0, "int_h": 0.0}
        self.xhat = {p: None for p in ("longitudinal", "lateral")}
        self._first = False

    def design_speed(self, V0: float) -> float:
        """The airspeed [m/s] the law is designed at, and holds where the airspeed is not
        tracked, for an episode started at ``V0``: ``V0``."""
        return V0

    def measured(self, obs, pd, plane):
        """The design state as measured (elastic entries: 0, estimated by the filter)."""
        s, d = OBS_SCALES, self.d
        val = {
            "theta": float(obs[O_THETA]) * s["angle"] - d["theta0"],
            # the airspeed error stands for the u deviation: the regulator then holds the
            # commanded speed (a reference shift; the integrator removes what remains)
            "u": float(obs[O_EV]) * s["airspeed_error"] if "airspeed" in self.core.task.tracked
            else float(obs[O_U]) * s["u"] - d["u0"],
            "w": float(obs[O_W]) * s["w"] - d["w0"],
            "q": float(obs[O_Q]) * s["rate"],
            "phi": float(obs[O_PHI]) * s["angle"], "v": float(obs[O_V]) * s["v"],
            "p": float(obs[O_P]) * s["rate"], "r": float(obs[O_R]) * s["rate"],
            "h_err": float(obs[O_EH]) * s["altitude_error"],
            "psi_err": float(obs[O_EPSI]) * s["heading_error"],
            "int_ev": self.ints["int_ev"], "int_h": self.ints["int_h"],
            "delta_E": float(obs[O_ELEV]) * self.limits[0] - self.trim_u[0],
            "delta_R": float(obs[O_RUDDER]) * self.limits[1] - self.trim_u[1],
            "T": thrust_from_action(float(obs[O_THRUST]), self.limits[2])
            - float(self.trim_u[self.core.lay.thrust].mean()),
        }
        return np.array([val.get(n, 0.0) for n in pd.names])

    def act(self, obs):
        obs = np.asarray(obs, dtype=np.float64)
        if self._first:
            self._start(obs)
        planes = [p for p in ("longitudinal", "lateral") if p in self.d]
        est = {p: self._estimate(obs, self.d[p], p) for p in planes}
        law = self.control({p: z for p, (z, _) in est.items()})
        cmds = {}
        for plane in planes:
            pd = self.d[plane]
            z, meas = est[plane]
            c = law[plane]
            if pd.L is not None:
                self.xhat[plane] = pd.Ad @ z + pd.Bd @ c
            for ch, v in zip(pd.inputs, c, strict=True):
                cmds[ch] = v
            for name, src in (("int_ev", "u"), ("int_h", "h_err")):
                if name in pd.names:
                    e = meas[pd.names.index(src)]
                    self.ints[name] = float(np.clip(self.ints[name] + self.T * e,
                                                    -INT_LIMIT[name], INT_LIMIT[name]))
        out = []
        tu = self.trim_u
        for ch in self.channels:
            if ch == "elevator":
                out.append((tu[0] + cmds.get(ch, 0.0)) / self.limits[0])
            elif ch == "rudder":
                out.append((tu[1] + cmds.get(ch, 0.0)) / self.limits[1])
            elif ch == "thrust":
                t = float(tu[self.core.lay.thrust].mean()) + cmds.get(ch, 0.0)
                out.append(thrust_to_action(t, self.limits[2]))
            else:                                   # vector: held at 0
                out.append(0.0)
        return np.asarray(out, dtype=np.float32)

    def _estimate(self, obs, pd, plane):
        """(design state, measured design state) of one plane: the measurement, and with a
        Kalman filter (the flexible design) its updated estimate."""
        z = meas = self.measured(obs, pd, plane)
        if pd.L is not None:
            ys = obs[O_ELASTIC:O_ELASTIC + 2 * self.ns]
            # the bending observation: vertical-plane sensors first, then lateral
            ys = ys[:self.ns] if plane == "longitudinal" else ys[self.ns:]
            y = np.concatenate([z[pd.non_el], ys - pd.y0])
            xh = self.xhat[plane]
            if xh is None:           # the episode starts at the trim
                xh = np.zeros(len(pd.names))
                xh[pd.non_el] = z[pd.non_el]
            z = xh + pd.L @ (y - pd.Cm @ xh)
        return z, meas

    def control(self, zs: dict) -> dict:
        """The commands (deviations from the trim, per plane) for the design states ``zs``:
        the LQR law ``-K z``, limited."""
        return {p: self._limit(self.d[p].inputs, -self.d[p].K @ z) for p, z in zs.items()}

    def _limit(self, inputs, c):
        tu = self.trim_u
        t0 = float(tu[self.core.lay.thrust].mean())
        out = c.copy()
        for j, ch in enumerate(inputs):
            if ch == "elevator":
                out[j] = np.clip(tu[0] + c[j], -SURFACE_LIMIT, SURFACE_LIMIT) - tu[0]
            elif ch == "rudder":
                out[j] = np.clip(tu[1] + c[j], -SURFACE_LIMIT, SURFACE_LIMIT) - tu[1]
            elif ch == "thrust":
                out[j] = np.clip(t0 + c[j], 0.0, self.limits[2]) - t0
        return out
