"""Wind along the hull: steady wind, Dryden turbulence and discrete gusts, frozen in space.

The dynamics take the wind as an explicit argument, one NED velocity per wind point (the
c.v., the viscous stations, the fin quarter chords and the strip stations from the nose to
eps_V; :func:`wind_points_x`). The models here
are fields over the distance ``s`` flown along the mean track (Taylor's frozen turbulence): a
point at body x (positive toward the nose) sits at s_cv + x, so the nose meets every feature
x_nose / V before the c.v. and a gust runs down the hull from nose to tail. No random state is
created here: the turbulence takes a ``numpy.random.Generator`` from its caller (the
environment's ``np_random``).

### Dryden turbulence (MIL-F-8785C, MIL-HDBK-1797)
Spatial spectra (Omega [rad/m])::

    Phi_u = sigma_u^2 (2 L_u / pi) / (1 + (L_u Omega)^2)
    Phi_v = sigma_v^2 (L_v / pi) (1 + 3 (L_v Omega)^2) / (1 + (L_v Omega)^2)^2   (w alike)

u (along the track) is the Gauss-Markov process u_{k+1} = a u_k + sigma_u sqrt(1 - a^2) n_k,
a = exp(-ds / L_u), exact for its spectrum. v and w come from the shaping filter
(1 + sqrt(3) L p) / (1 + L p)^2 in the spatial Laplace variable p, discretised exactly
(matrix exponential; process noise by Van Loan's method) and scaled so that the stationary
variance is sigma^2 exactly. Scales and intensities at low altitude (h < 1000 ft, h in ft)::

    L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2
    sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4

W20: wind speed at 20 ft (15 kt light, 30 kt moderate, 45 kt severe). Above 2000 ft the
military forms use L_u = 2 L_v = 2 L_w = 1750 ft and intensities from exceedance tables; pass
``sigma`` and ``scale`` directly for those. (The military spec's v and w scales are the
half-scales L/2 in the 1797 form; the 8785C form used here takes L as written above.)

### Discrete gust (MIL-F-8785C "1 - cosine")
v(x) = V_m/2 (1 - cos(pi x / d_m)) for 0 <= x <= d_m, V_m beyond (``shape="ramp"``, the
specification's form), or the full gust of length 2 d_m that returns to zero
(``shape="full"``), x the distance a point has penetrated the gust front.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

__all__ = ["wind_points_x", "SteadyWind", "DrydenTurbulence", "DiscreteGust", "WindField",
           "dryden_low_altitude", "FT"]

FT = 0.3048   # m


def wind_points_x(c) -> np.ndarray:
    """Body x [m] of the wind points of model constants ``c``, in the order the dynamics take
    them: the c.v., the viscous stations, the fin quarter-chord centres, the strip stations of
    the gust term (nose to eps_V)."""
    return np.concatenate([[0.0], np.asarray(c.xv), np.asarray(c.rc4)[:, 0], np.asarray(c.xg)])


def _track_to_ned(comp, track):
    """(n, 3) along-track, right, down components -> NED for the track angle [rad]."""
    ct, st = np.cos(track), np.sin(track)
    out = np.empty_like(comp)
    out[:, 0] = ct * comp[:, 0] - st * comp[:, 1]
    out[:, 1] = st * comp[:, 0] + ct * comp[:, 1]
    out[:, 2] = comp[:, 2]
    return out


@dataclass
class SteadyWind:
    """The same NED wind [m/s] at every point."""

    velocity_ned: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        v = np.asarray(self.velocity_ned, dtype=float)
        if v.shape != (3,) or not np.isfinite(v).all():
            raise ValueError(f"steady wind must be 3 finite NED components, got {v!r}")
        self.velocity_ned = v

    def sample(self, s_cv: float, x_points, track: float = 0.0) -> np.ndarray:
        return np.tile(self.velocity_ned, (len(x_points), 1))


def dryden_low_altitude(altitude_m: float, w20_m_s: float):
    """(sigma_u, sigma_v, sigma_w) [m/s] and (L_u, L_v, L_w) [m] of MIL-F-8785C below
    1000 ft (module docstring); the altitude is clipped to 10-1000 ft as the spec's curves."""
    if not (np.isfinite(altitude_m) and np.isfinite(w20_m_s) and w20_m_s >= 0):
        raise ValueError("altitude and W20 must be finite, W20 >= 0")
    h = float(np.clip(altitude_m / FT, 10.0, 1000.0))
    k = 0.177 + 0.000823 * h
    L_w = h * FT
    L_u = L_v = h / k ** 1.2 * FT
    sw = 0.1 * w20_m_s
    su = sv = sw / k ** 0.4
    return (su, sv, sw), (L_u, L_v, L_w)


@dataclass
class DrydenTurbulence:
    """Frozen Dryden turbulence sampled on a spatial grid of step ``ds`` [m] along the track.

    Args:
        sigma: (sigma_u, sigma_v, sigma_w) [m/s].
        scale: (L_u, L_v, L_w) [m].
        rng: numpy Generator (the caller's; nothing here seeds itself).
        ds: grid step [m]; points between grid samples are linearly interpolated.
    """

    sigma: tuple
    scale: tuple
    rng: np.random.Generator
    ds: float = 1.0
    _s0: float = field(default=0.0, init=False)        # s of the first buffered sample
    _buf: np.ndarray = field(default=None, init=False)  # (n, 3) along-track, right, down
    _state: list = field(default=None, init=False)
    _started: bool = field(default=False, init=False)

    def __post_init__(self):
        s = np.asarray(self.sigma, dtype=float)
        L = np.asarray(self.scale, dtype=float)
        if s.shape != (3,) or L.shape != (3,) or (s < 0).any() or (L <= 0).any() \
                or not (np.isfinite(s).all() and np.isfinite(L).all()):
            raise ValueError(f"Dryden sigma must be 3 values >= 0 and scale 3 values > 0, "
                             f"got {self.sigma!r}, {self.scale!r}")
        if not self.ds > 0:
            raise ValueError(f"ds must be > 0, got {self.ds}")
        self.sigma, self.scale = s, L
        self._au = np.exp(-self.ds / L[0])
        self._second = [self._second_order(L[i], s[i]) for i in (1, 2)]
        self._state = [self.sigma[0] * self.rng.standard_normal(),
                       *[self._stationary_draw(f) for f in self._second]]
        self._buf = np.zeros((0, 3))

    # -------------------------------------------------------------- filters
    def _second_order(self, L, sigma):
        """Exact discretisation of (1 + sqrt(3) L p)/(1 + L p)^2 (state space, unit white
        noise), scaled to stationary variance sigma^2. Returns (Phi, chol(Q), C, P): the state
        transition, the Cholesky factor of the process noise, the output row and the
        stationary state covariance (Q and P are positive definite: one noise input drives
        both states of this controllable pair)."""
        a = 1.0 / L
        A = np.array([[0.0, 1.0], [-a * a, -2.0 * a]])
        B = np.array([[0.0], [1.0]])
        C = np.array([a * a, np.sqrt(3.0) * a])
        n = 2
        M = np.zeros((2 * n, 2 * n))
        M[:n, :n] = -A
        M[:n, n:] = B @ B.T
        M[n:, n:] = A.T
        E = sla.expm(M * self.ds)
        Phi = E[n:, n:].T
        Q = Phi @ E[:n, n:]
        P = sla.solve_discrete_lyapunov(Phi, Q)
        var = float(C @ P @ C)
        k = sigma / np.sqrt(var) if var > 0 else 0.0
        Qs = 0.5 * (Q + Q.T) * k * k
        return Phi, np.linalg.cholesky(Qs), C, P * k * k

    def _stationary_draw(self, f):
        """A filter state drawn from its stationary distribution (no start-up transient)."""
        P = f[3]
        return np.linalg.cholesky(0.5 * (P + P.T)) @ self.rng.standard_normal(2)

    def _next(self):
        su = self.sigma[0]
        self._state[0] = self._au * self._state[0] + su * np.sqrt(1 - self._au ** 2) \
            * self.rng.standard_normal()
        out = [self._state[0]]
        for i, f in enumerate(self._second):
            Phi, Lq, C, _ = f
            self._state[1 + i] = Phi @ self._state[1 + i] + Lq @ self.rng.standard_normal(2)
            out.append(float(C @ self._state[1 + i]))
        return out

    # -------------------------------------------------------------- field
    def _extend_to(self, s_max):
        n_need = int(np.ceil((s_max - self._s0) / self.ds)) + 2 - self._buf.shape[0]
        if n_need > 0:
            new = np.array([self._next() for _ in range(n_need)])
            self._buf = np.vstack([self._buf, new])

    def sample(self, s_cv: float, x_points, track: float = 0.0) -> np.ndarray:
        """NED turbulence at the points s_cv + x (s only increases between calls: samples
        behind the tail are dropped)."""
        x = np.asarray(x_points, dtype=float)
        s = s_cv + x
        lo = s.min()
        if self._buf.shape[0] == 0 and not self._started:
            self._s0 = np.floor(lo / self.ds) * self.ds     # the field starts at the tail
            self._started = True
        if lo < self._s0 - 1e-9:
            raise ValueError(f"turbulence sampled behind its start ({lo:.2f} < "
                             f"{self._s0:.2f} m): the track distance must not decrease")
        drop = int((lo - self._s0) // self.ds)
        if drop > 0:
            keep = min(drop, self._buf.shape[0])
            self._buf = self._buf[keep:]
            self._s0 += keep * self.ds
            if drop > keep:         # jumped beyond the buffer: restart it there
                self._s0 += (drop - keep) * self.ds
        self._extend_to(s.max())
        t = (s - self._s0) / self.ds
        i = np.floor(t).astype(int)
        f = (t - i)[:, None]
        comp = (1 - f) * self._buf[i] + f * self._buf[i + 1]
        return _track_to_ned(comp, track)


@dataclass
class DiscreteGust:
    """A 1 - cosine gust of amplitude ``amplitude`` [m/s] along ``direction`` (NED unit
    vector), front at track distance ``start`` [m], gradient length ``length`` d_m [m]."""

    amplitude: float
    length: float
    start: float
    direction: tuple = (0.0, 0.0, -1.0)    # an up-gust
    shape: str = "full"

    def __post_init__(self):
        d = np.asarray(self.direction, dtype=float)
        if not (np.isfinite(self.amplitude) and self.length > 0 and np.isfinite(self.start)):
            raise ValueError("gust amplitude and start must be finite and length > 0")
        if d.shape != (3,) or not np.linalg.norm(d) > 0:
            raise ValueError(f"gust direction must be a non-zero 3-vector, got {d!r}")
        if self.shape not in ("full", "ramp"):
            raise ValueError(f"gust shape must be 'full' or 'ramp', got {self.shape!r}")
        self.direction = d / np.linalg.norm(d)

    def profile(self, x) -> np.ndarray:
        """Gust speed at penetration distance x [m] (module docstring)."""
        x = np.asarray(x, dtype=float)
        dm, vm = self.length, self.amplitude
        if self.shape == "ramp":
            v = np.where(x < 0, 0.0, np.where(x <= dm, 0.5 * vm * (1 - np.cos(np.pi * x / dm)),
                                              vm))
        else:
            v = np.where((x < 0) | (x > 2 * dm), 0.0,
                         0.5 * vm * (1 - np.cos(np.pi * x / dm)))
        return v

    def sample(self, s_cv: float, x_points, track: float = 0.0) -> np.ndarray:
        """NED gust at the points: the front moves from nose to tail (x_nose first)."""
        # the gust is fixed in space: a point at s_cv + x has penetrated s_cv + x - start
        v = self.profile(s_cv + np.asarray(x_points, dtype=float) - self.start)
        return v[:, None] * self.direction[None, :]


@dataclass
class WindField:
    """A sum of wind models, advanced by the distance flown."""

    models: list
    s_cv: float = 0.0

    def advance(self, ds: float):
        if not (np.isfinite(ds) and ds >= 0):
            raise ValueError(f"the distance flown must be finite and >= 0, got {ds}")
        self.s_cv += ds

    def sample(self, x_points, track: float = 0.0) -> np.ndarray:
        x = np.asarray(x_points, dtype=float)
        out = np.zeros((x.size, 3))
        for m in self.models:
            out += m.sample(self.s_cv, x, track)
        return out
