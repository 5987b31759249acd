"""Thrust with vectoring (Eq. 9)."""

from __future__ import annotations

import numpy as np

from airship_gym._jit import njit
from airship_gym.model.accessors import n_modes, n_t, psiT, rT
from airship_gym.model.kinematics import add_wrench


@njit(cache=True, inline="always")
def thrust(out, row, u, q, c):
    """Each propulsor k: F_T = T_k [cos mu_k, 0, -sin mu_k] at r_T,k displaced by the elastic
    deflection there: M_T = (r_T + sum q_i Psi_i(r_T)) x F_T, Q_T,i = F_T . Psi_i(r_T) (Eq. 9;
    the paper's F_T = [F_T, 0, 0] is mu = 0). Psi_i = psi_i e_y (i < N), psi_i e_z (i >= N).
    Constants: rT (n_t, 3), psiT (N, n_t). Inputs u = [dE, dR, T_1..T_nt, mu_1..mu_nt]."""
    N = n_modes(c)
    n_thr = n_t(c)
    r_T, psi_T = rT(c), psiT(c)
    for k in range(n_thr):
        T = u[2 + k]
        mu = u[2 + n_thr + k]
        Fx, Fz = T * np.cos(mu), -T * np.sin(mu)
        rx, ry, rz = r_T[k, 0], r_T[k, 1], r_T[k, 2]
        for i in range(N):
            ps = psi_T[i, k]
            ry += q[i] * ps
            rz += q[N + i] * ps
            out[row, 6 + N + i] += ps * Fz        # F_y = 0: lateral modes get nothing
        add_wrench(out, row, Fx, 0.0, Fz, ry * Fz, rz * Fx - rx * Fz, -ry * Fx)
