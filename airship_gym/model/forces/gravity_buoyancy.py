"""Gravity (Eqs. 5-6) and aerostatics (Eqs. 7-8)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def gravity(g_hat, q, c):
    """F_G = m g g_hat; M_G = (r_G + u_G) x F_G with m u_G = sum q_i p_i (Eq. 5);
    Q_G,i = g g_hat . p_i (Eq. 6). ``g_hat``: gravity direction in the body frame."""
    n2 = 2 * c.N
    out = np.zeros(6 + n2)
    mg = c.m * c.g
    Fx, Fy, Fz = mg * g_hat[0], mg * g_hat[1], mg * g_hat[2]
    Sx, Sy, Sz = c.S0[0], c.S0[1], c.S0[2]
    for i in range(n2):
        Sx += q[i] * c.P[i, 0]
        Sy += q[i] * c.P[i, 1]
        Sz += q[i] * c.P[i, 2]
        out[6 + i] = c.g * (g_hat[0] * c.P[i, 0] + g_hat[1] * c.P[i, 1] + g_hat[2] * c.P[i, 2])
    out[0], out[1], out[2] = Fx, Fy, Fz
    out[3] = (Sy * Fz - Sz * Fy) / c.m
    out[4] = (Sz * Fx - Sx * Fz) / c.m
    out[5] = (Sx * Fy - Sy * Fx) / c.m
    return out


@njit(cache=True, inline="always")
def buoyancy(g_hat, q, c):
    """F_AS = -rho g V_B g_hat; M_AS = sum q_i I_AS,i x F_AS; Q_AS,i = F_AS . I_AS,i (Eqs. 7-8)."""
    n2 = 2 * c.N
    out = np.zeros(6 + n2)
    b = -c.rho * c.g * c.V
    Fx, Fy, Fz = b * g_hat[0], b * g_hat[1], b * g_hat[2]
    ux = uy = uz = 0.0
    for i in range(n2):
        I = c.I_AS[i]
        ux += q[i] * I[0]
        uy += q[i] * I[1]
        uz += q[i] * I[2]
        out[6 + i] = Fx * I[0] + Fy * I[1] + Fz * I[2]
    out[0], out[1], out[2] = Fx, Fy, Fz
    out[3] = uy * Fz - uz * Fy
    out[4] = uz * Fx - ux * Fz
    out[5] = ux * Fy - uy * Fx
    return out
