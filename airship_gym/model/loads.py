"""Hull bending loads from the elastic state, and the envelope's wrinkling moment.

Euler-Bernoulli bending (Sec. IV.A, EI = pi R^3 ET) of the two planes::

    M_z(eps) = EI(eps) sum_i q_i psi_i''(eps)          lateral plane   (q_1 .. q_N)
    M_y(eps) = EI(eps) sum_i q_{N+i} psi_i''(eps)      vertical plane  (q_{N+1} .. q_2N)
    M_b = sqrt(M_y^2 + M_z^2)

and the moment at which a pressurised thin-walled cylinder starts to wrinkle (the sheet's
estimate, [E]) M_w(eps) = (pi / 2) p R(eps)^3, p the internal overpressure of the airship file.
Their ratio M_b / M_w = 2 ET |kappa| / p depends only on the curvature kappa = sum q psi'':
wrinkling begins where the curvature reaches p / (2 ET).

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

__all__ = ["BendingLoads", "bending_loads"]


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
