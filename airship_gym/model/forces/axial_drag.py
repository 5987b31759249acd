"""Axial drag of the hull and the fins (Eq. 31)."""

from __future__ import annotations

import numpy as np
from numba import njit

from airship_gym.model.kinematics import cross, displacement


@njit(cache=True, inline="always")
def axial_drag(v_rel_cv, vd_fins, q, c):
    """Hull: F = -q0 V^(2/3) C_DH0 cos^2(alpha) e_x = -rho/2 V^(2/3) C_DH0 u|u| e_x at the c.v.
    (sheet sec. 6 form), moment (sum q_i I_AS,i) x F (Eq. 31). Fin k: F = -rho/2 S_F C_DF0
    u_d|u_d| e_x at its quarter-chord centre, moment (r(c/4) + u(c/4)) x F. Q = 0 (bending
    only)."""
    N = c.N
    n2 = 2 * N
    out = np.zeros(6 + n2)
    u = v_rel_cv[0]
    F = np.array([-0.5 * c.rho * c.axial_H * u * np.abs(u), 0.0, 0.0])
    uV = np.zeros(3)
    for i in range(n2):
        uV += q[i] * c.I_AS[i]
    out[0:3] += F
    out[3:6] += cross(uV, F)
    for k in range(c.nF.shape[0]):
        vd = vd_fins[k]
        Ff = np.array([-0.5 * c.rho * c.fin_area * c.CDF0 * vd[0] * np.abs(vd[0]), 0.0, 0.0])
        arm = c.rc4[k] + displacement(c.psic4, q, c.d, N)
        out[0:3] += Ff
        out[3:6] += cross(arm, Ff)
    return out
