"""Thrust with vectoring (Eq. 9)."""

from __future__ import annotations

import numpy as np
from numba import njit

from airship_gym.model.kinematics import cross, dot


@njit(cache=True, inline="always")
def thrust(u, q, c):
    """Each propulsor k: F_T = T_k [cos mu_k, 0, -sin mu_k] at r_T,k displaced by the elastic
    deflection there: M_T = (r_T + sum q_i Psi_i(r_T)) x F_T, Q_T,i = F_T . Psi_i(r_T) (Eq. 9;
    the paper's F_T = [F_T, 0, 0] is mu = 0)."""
    N = c.N
    n2 = 2 * N
    nt = c.rT.shape[0]
    out = np.zeros(6 + n2)
    for k in range(nt):
        T = u[2 + k]
        mu = u[2 + nt + k]
        F = np.array([T * np.cos(mu), 0.0, -T * np.sin(mu)])
        r = c.rT[k].copy()
        for i in range(n2):
            r += q[i] * c.psiT[i % N, k] * c.d[i]
        out[0:3] += F
        out[3:6] += cross(r, F)
        for i in range(n2):
            out[6 + i] += c.psiT[i % N, k] * dot(F, c.d[i])
    return out
