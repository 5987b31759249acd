"""Axial drag of the hull and the fins (Eq. 31)."""

from __future__ import annotations

import numpy as np

from airship_gym._jit import njit
from airship_gym.model.forces.fins import F_UX
from airship_gym.model.kinematics import add_wrench
from airship_gym.model.packed import (
    AXIAL_H,
    CDF0,
    FIN_AREA,
    N_F,
    N_MODES,
    O_I_AS,
    O_PSIC4,
    O_RC4,
    RHO,
)


@njit(cache=True, inline="always")
def axial_drag(out, row, vrel, fs, q, c):
    """Hull: F = -q0 V^(2/3) C_DH0 cos^2(alpha) e_x = -rho/2 V^(2/3) C_DH0 u|u| e_x at the c.v.
    (sheet sec. 6 form), moment (sum q_i I_AS,i) x F (Eq. 31). Fin k: F = -rho/2 S_F C_DF0
    u_d|u_d| e_x at its quarter-chord centre, moment (r(c/4) + u(c/4)) x F. Q = 0 (bending
    only). ``vrel[0]``: air-relative velocity at the c.v.; ``fs``: of :func:`fin_incidence`."""
    N = int(c[N_MODES])
    oI, oPs, oR = int(c[O_I_AS]), int(c[O_PSIC4]), int(c[O_RC4])
    rho = c[RHO]
    u = vrel[0, 0]
    Fx = -0.5 * rho * c[AXIAL_H] * u * np.abs(u)
    uy = uz = 0.0
    for i in range(2 * N):
        uy += q[i] * c[oI + 3 * i + 1]
        uz += q[i] * c[oI + 3 * i + 2]
    My = uz * Fx
    Mz = -uy * Fx
    dy = dz = 0.0
    for i in range(N):
        dy += q[i] * c[oPs + i]
        dz += q[N + i] * c[oPs + i]
    kf = -0.5 * rho * c[FIN_AREA] * c[CDF0]
    for k in range(int(c[N_F])):
        ud = fs[k, F_UX]
        Ff = kf * ud * np.abs(ud)
        Fx += Ff
        My += (c[oR + 3 * k + 2] + dz) * Ff
        Mz += -(c[oR + 3 * k + 1] + dy) * Ff
    add_wrench(out, row, Fx, 0.0, 0.0, 0.0, My, Mz)
