"""Hull bending loads from the elastic state, and the envelope's wrinkling moment.

Euler-Bernoulli bending (Sec. IV.A, EI = pi R^3 ET) of the two planes::

    M_z(eps) = EI(eps) sum_i q_i psi_i''(eps)          lateral plane   (q_1 .. q_N)
    M_y(eps) = EI(eps) sum_i q_{N+i} psi_i''(eps)      vertical plane  (q_{N+1} .. q_2N)
    M_b = sqrt(M_y^2 + M_z^2)

and the moment at which a pressurised thin-walled cylinder starts to wrinkle (the sheet's
estimate, [E]) M_w(eps) = (pi / 2) p R(eps)^3, p the internal overpressure of the airship file.
Their ratio M_b / M_w = 2 ET |kappa| / p depends only on the curvature kappa = sum q psi'':
wrinkling begins where the curvature reaches p / (2 ET).

The distributed gust strip load (:mod:`forces.gust_strip`) is available per station from
:func:`gust_strip_load`, and :func:`section_moments` integrates a distributed load into the
shear force and bending moment at hull sections (force summation over the part ahead of each
section: the loads of a restrained body, or of a free one before it responds; the modal
M_b above is what the environments report).

Stations: the midpoints of the finite elements (psi'' of the cubic elements is exact and
linear on each element, and most accurate at the midpoint), excluding the thin ends where
R < ``end_fraction`` R_max: there EI and M_w both vanish and the finite-element curvature
is not meaningful (the free ends carry no moment).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airship_gym.model.geometry import Geometry
from airship_gym.model.structure import BeamModes

__all__ = ["BendingLoads", "bending_loads", "GustStripLoad", "gust_strip_load",
           "section_moments"]


@dataclass(frozen=True)
class BendingLoads:
    """Precomputed load stations of one model.

    Attributes:
        eps: load stations from the nose [m], (n,).
        EI_psi2: EI(eps) psi_i''(eps), (N, n) [N m per unit q].
        M_w: wrinkling moment at each station [N m], (n,).
    """

    eps: np.ndarray
    EI_psi2: np.ndarray
    M_w: np.ndarray

    @property
    def n_modes(self) -> int:
        return self.EI_psi2.shape[0]

    def moments(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(M_y, M_z) at the stations for elastic coordinates q (..., 2N): (..., n) each."""
        q = np.asarray(q, dtype=float)
        N = self.n_modes
        if q.shape[-1] != 2 * N:
            raise ValueError(f"q must have 2N = {2 * N} entries in its last axis, got {q.shape}")
        M_z = q[..., :N] @ self.EI_psi2
        M_y = q[..., N:] @ self.EI_psi2
        return M_y, M_z

    def ratio(self, q) -> np.ndarray:
        """M_b / M_w at every station, (..., n)."""
        M_y, M_z = self.moments(q)
        return np.hypot(M_y, M_z) / self.M_w

    def peak(self, q):
        """(largest M_b / M_w, its station eps [m]) over the hull; batched over q's leading
        axes."""
        r = self.ratio(q)
        k = np.argmax(r, axis=-1)
        return np.take_along_axis(r, k[..., None], axis=-1)[..., 0], self.eps[k]


def bending_loads(geom: Geometry, modes: BeamModes, end_fraction: float = 0.1) -> BendingLoads:
    """Load stations, EI psi'' and M_w for a model (module docstring)."""
    if not 0.0 <= end_fraction < 1.0:
        raise ValueError(f"end_fraction must be in [0, 1), got {end_fraction}")
    nodes = geom.stations.nodes
    mid = 0.5 * (nodes[:-1] + nodes[1:])
    R = geom.hull.radius(mid)
    keep = end_fraction * R.max() <= R
    mid, R = mid[keep], R[keep]
    ET = geom.ship.structure.envelope_ET
    p = geom.ship.structure.internal_pressure
    EI = np.pi * R ** 3 * ET
    return BendingLoads(eps=mid, EI_psi2=modes.psi(mid, deriv=2) * EI,
                        M_w=0.5 * np.pi * p * R ** 3)


@dataclass(frozen=True)
class GustStripLoad:
    """The gust strip load of :mod:`forces.gust_strip` at its stations (strip stations from
    the nose to eps_V, then the viscous stations), body frame.

    Attributes:
        x: body x of the stations [m], (n,).
        w: quadrature weights [m], (n,).
        f: lateral and vertical load per unit length (f_y, f_z) [N/m], (n, 2).
        psi: psi_i at the stations, (N, n).
    """

    x: np.ndarray
    w: np.ndarray
    f: np.ndarray
    psi: np.ndarray

    def generalised(self) -> np.ndarray:
        """[F, M, Q] (6 + 2N,) of the load on the undeformed hull: at q = 0, the compiled
        "gust" row (strip stations) plus the change of the "viscous" row (the viscous
        stations' share, added there)."""
        fw = self.f * self.w[:, None]
        N = self.psi.shape[0]
        out = np.zeros(6 + 2 * N)
        out[1], out[2] = fw[:, 0].sum(), fw[:, 1].sum()
        out[4], out[5] = -(self.x * fw[:, 1]).sum(), (self.x * fw[:, 0]).sum()
        out[6:6 + N] = self.psi @ fw[:, 0]
        out[6 + N:] = self.psi @ fw[:, 1]
        return out


def gust_strip_load(c, x, wind) -> GustStripLoad:
    """The per-station load f_g = u rho (k2 - k1) dS/deps R^T (w_j - w_cv) of
    :mod:`forces.gust_strip` for model constants ``c``, state ``x`` and the wind ``wind``
    (n_wind, 3) at the wind points (:func:`airship_gym.wind.wind_points_x`); NumPy, for
    plots and tests."""
    from airship_gym.model.kinematics import dcm_body_to_ned

    wind = np.asarray(wind, dtype=float)
    R = dcm_body_to_ned(np.asarray(x[3:7], dtype=float))
    vrel = np.asarray(x[7:10], dtype=float)[None, :] - wind @ R     # rows: v0 - R^T w_j
    nv, nf = c.xv.shape[0], c.nF.shape[0]
    rows = np.concatenate([1 + nv + nf + np.arange(c.xg.shape[0]), 1 + np.arange(nv)])
    xs = np.concatenate([c.xg, c.xv])
    ws = np.concatenate([c.wg, c.wv])
    dS = np.concatenate([c.dSg, c.dSv])
    g = vrel[0, 1:3][None, :] - vrel[rows, 1:3]
    f = (c.rho * c.k21 * dS * vrel[rows, 0])[:, None] * g
    return GustStripLoad(x=xs, w=ws, f=f, psi=np.concatenate([c.psig, c.psiv], axis=1))


def section_moments(x, w, f, x_sections) -> tuple[np.ndarray, np.ndarray]:
    """Shear force and bending moment at hull sections from a distributed lateral load.

    ``x``, ``w``: body x [m] and quadrature weights [m] of the load stations; ``f`` (n, 2)
    the (y, z) load per unit length [N/m]. At each section x_s the loads ahead of it
    (x > x_s) give the shear V = sum w f, (n_s, 2) [N], and the moment about the section
    M = sum w (x - x_s) e_x x f = (M_y, M_z) = (-sum w (x - x_s) f_z, sum w (x - x_s) f_y),
    (n_s, 2) [N m]. Exact quadrature only at sections on element ends of the rule."""
    x, w, f = np.asarray(x, float), np.asarray(w, float), np.asarray(f, float)
    xs = np.atleast_1d(np.asarray(x_sections, dtype=float))
    ahead = (x[None, :] > xs[:, None]) * w[None, :]               # (n_s, n)
    arm = ahead * (x[None, :] - xs[:, None])
    V = ahead @ f
    M = np.stack([-(arm @ f[:, 1]), arm @ f[:, 0]], axis=1)
    return V, M
