"""Control-surface forces (Eq. 32)."""

from __future__ import annotations

import numpy as np
from numba import njit

from airship_gym.model.kinematics import cross, displacement, dot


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
    n2 = 2 * N
    out = np.zeros(6 + n2)
    for k in range(c.nF.shape[0]):
        delta = c.mix[k, 0] * u[0] + c.mix[k, 1] * u[1]
        q0 = q0s[k]
        vd = vd_fins[k]
        speed = np.sqrt(dot(vd, vd))
        ux = vd[0] / speed if speed > 0.0 else 0.0
        F = q0 * c.fin_area * (c.dCL_ddelta * delta * c.nF[k]
                               - c.dCD_flap * np.sin(delta) ** 2 * ux
                               * np.array([1.0, 0.0, 0.0]))
        arm = c.rd[k] + displacement(c.psid, q, c.d, N)
        out[0:3] += F
        out[3:6] += cross(arm, F)
        for i in range(n2):
            out[6 + i] += c.psid[i % N] * dot(F, c.d[i])
    return out
