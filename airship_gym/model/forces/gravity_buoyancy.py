"""Gravity (Eqs. 5-6) and aerostatics (Eqs. 7-8)."""

from __future__ import annotations

import numpy as np
from numba import njit

from airship_gym.model.kinematics import cross, dot


@njit(cache=True, inline="always")
def gravity(g_hat, q, c):
    """F_G = m g g_hat; M_G = (r_G + u_G) x F_G with m u_G = sum q_i p_i (Eq. 5);
    Q_G,i = g g_hat . p_i (Eq. 6). ``g_hat``: gravity direction in the body frame."""
    n2 = 2 * c.N
    out = np.zeros(6 + n2)
    F = c.m * c.g * g_hat
    S = c.S0.copy()
    for i in range(n2):
        S += q[i] * c.P[i]
    out[0:3] = F
    out[3:6] = cross(S / c.m, F)
    for i in range(n2):
        out[6 + i] = c.g * dot(g_hat, c.P[i])
    return out


@njit(cache=True, inline="always")
def buoyancy(g_hat, q, c):
    """F_AS = -rho g V_B g_hat; M_AS = sum q_i I_AS,i x F_AS; Q_AS,i = F_AS . I_AS,i (Eqs. 7-8)."""
    n2 = 2 * c.N
    out = np.zeros(6 + n2)
    F = -c.rho * c.g * c.V * g_hat
    uV = np.zeros(3)
    for i in range(n2):
        uV += q[i] * c.I_AS[i]
    out[0:3] = F
    out[3:6] = cross(uV, F)
    for i in range(n2):
        out[6 + i] = dot(F, c.I_AS[i])
    return out
