"""Thrust with vectoring (Eq. 9)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def thrust(u, q, c):
    """Each propulsor k: F_T = T_k [cos mu_k, 0, -sin mu_k] at r_T,k displaced by the elastic
    deflection there: M_T = (r_T + sum q_i Psi_i(r_T)) x F_T, Q_T,i = F_T . Psi_i(r_T) (Eq. 9;
    the paper's F_T = [F_T, 0, 0] is mu = 0). Psi_i = psi_i e_y (i < N), psi_i e_z (i >= N)."""
    N = c.N
    out = np.zeros(6 + 2 * N)
    nt = c.rT.shape[0]
    for k in range(nt):
        T = u[2 + k]
        mu = u[2 + nt + k]
        Fx, Fz = T * np.cos(mu), -T * np.sin(mu)
        rx, ry, rz = c.rT[k, 0], c.rT[k, 1], c.rT[k, 2]
        for i in range(N):
            ps = c.psiT[i, k]
            ry += q[i] * ps
            rz += q[N + i] * ps
            out[6 + N + i] += ps * Fz        # F_y = 0: lateral modes get nothing
        out[0] += Fx
        out[2] += Fz
        out[3] += ry * Fz
        out[4] += rz * Fx - rx * Fz
        out[5] += -ry * Fx
    return out
