"""Control-surface forces (Eq. 32)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def controls(u, q0s, vd_fins, q, c):
    """Flap k deflects delta_k = mix_k . (delta_E, delta_R). Its force, at the flap centroid
    r_delta (the rule of [7] was not reachable; README), is::

        F_delta = q0 S_F (dC_L/ddelta delta_k n_F - dC_D sin^2(delta_k) u_d/|v_d| e_x)
        dC_L/ddelta = C_L_alpha tau eta_d k_3D,  tau = 1 - (theta_f - sin theta_f)/pi
        dC_D = 1.7 (c_f/c)^1.38 S_f/S_F                                   (sheet sec. 5)

    with q0 at the fin's quarter chord. M_delta = (r_delta + u(r_delta)) x F_delta and
    Q_delta,i = F_delta . Psi_i(r_delta) (Eq. 32)."""
    N = c.N
    out = np.zeros(6 + 2 * N)
    dy = dz = 0.0
    for i in range(N):
        dy += q[i] * c.psid[i]
        dz += q[N + i] * c.psid[i]
    for k in range(c.nF.shape[0]):
        delta = c.mix[k, 0] * u[0] + c.mix[k, 1] * u[1]
        vx, vy, vz = vd_fins[k, 0], vd_fins[k, 1], vd_fins[k, 2]
        speed = np.sqrt(vx * vx + vy * vy + vz * vz)
        ux = vx / speed if speed > 0.0 else 0.0
        qs = q0s[k] * c.fin_area
        Fx = -qs * c.dCD_flap * np.sin(delta) ** 2 * ux
        Fy = qs * c.dCL_ddelta * delta * c.nF[k, 1]
        Fz = qs * c.dCL_ddelta * delta * c.nF[k, 2]
        rx, ry, rz = c.rd[k, 0], c.rd[k, 1] + dy, c.rd[k, 2] + dz
        out[0] += Fx
        out[1] += Fy
        out[2] += Fz
        out[3] += ry * Fz - rz * Fy
        out[4] += rz * Fx - rx * Fz
        out[5] += rx * Fy - ry * Fx
        for i in range(N):
            out[6 + i] += c.psid[i] * Fy
            out[6 + N + i] += c.psid[i] * Fz
    return out
