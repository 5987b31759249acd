"""Axial drag of the hull and the fins (Eq. 31)."""

from __future__ import annotations

import numpy as np

from airship_gym._jit import njit
from airship_gym.model.accessors import (
    CDF0,
    I_AS,
    axial_H,
    fin_area,
    n_f,
    n_modes,
    psic4,
    rc4,
    rho,
)
from airship_gym.model.forces.fins import F_UX
from airship_gym.model.kinematics import add_wrench


@njit(cache=True, inline="always")
def axial_drag(out, row, vrel, fs, q, c):
    """Hull: F = -q0 V^(2/3) C_DH0 cos^2(alpha) e_x = -rho/2 V^(2/3) C_DH0 u|u| e_x at the c.v.
    (sheet sec. 6 form), moment (sum q_i I_AS,i) x F (Eq. 31). Fin k: F = -rho/2 S_F C_DF0
    u_d|u_d| e_x at its quarter-chord centre, moment (r(c/4) + u(c/4)) x F. Q = 0 (bending
    only). ``vrel[0]``: air-relative velocity at the c.v.; ``fs``: of :func:`fin_incidence`."""
    N = n_modes(c)
    ias, ps, r = I_AS(c), psic4(c), rc4(c)
    rho_ = rho(c)
    u = vrel[0, 0]
    Fx = -0.5 * rho_ * axial_H(c) * u * np.abs(u)
    uy = uz = 0.0
    for i in range(2 * N):
        uy += q[i] * ias[i, 1]
        uz += q[i] * ias[i, 2]
    My = uz * Fx
    Mz = -uy * Fx
    dy = dz = 0.0
    for i in range(N):
        dy += q[i] * ps[i]
        dz += q[N + i] * ps[i]
    kf = -0.5 * rho_ * fin_area(c) * CDF0(c)
    for k in range(n_f(c)):
        ud = fs[k, F_UX]
        Ff = kf * ud * np.abs(ud)
        Fx += Ff
        My += (r[k, 2] + dz) * Ff
        Mz += -(r[k, 1] + dy) * Ff
    add_wrench(out, row, Fx, 0.0, 0.0, 0.0, My, Mz)
