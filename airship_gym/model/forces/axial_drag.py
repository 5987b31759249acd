"""Axial drag of the hull and the fins (Eq. 31)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def axial_drag(v_rel_cv, vd_fins, q, c):
    """Hull: F = -q0 V^(2/3) C_DH0 cos^2(alpha) e_x = -rho/2 V^(2/3) C_DH0 u|u| e_x at the c.v.
    (sheet sec. 6 form), moment (sum q_i I_AS,i) x F (Eq. 31). Fin k: F = -rho/2 S_F C_DF0
    u_d|u_d| e_x at its quarter-chord centre, moment (r(c/4) + u(c/4)) x F. Q = 0 (bending
    only)."""
    N = c.N
    out = np.zeros(6 + 2 * N)
    u = v_rel_cv[0]
    Fx = -0.5 * c.rho * c.axial_H * u * np.abs(u)
    uy = uz = 0.0
    for i in range(2 * N):
        uy += q[i] * c.I_AS[i, 1]
        uz += q[i] * c.I_AS[i, 2]
    My = uz * Fx
    Mz = -uy * Fx
    dy = dz = 0.0
    for i in range(N):
        dy += q[i] * c.psic4[i]
        dz += q[N + i] * c.psic4[i]
    kf = -0.5 * c.rho * c.fin_area * c.CDF0
    for k in range(c.nF.shape[0]):
        ud = vd_fins[k, 0]
        Ff = kf * ud * np.abs(ud)
        Fx += Ff
        My += (c.rc4[k, 2] + dz) * Ff
        Mz += -(c.rc4[k, 1] + dy) * Ff
    out[0] = Fx
    out[4] = My
    out[5] = Mz
    return out
