"""Control-surface forces (Eq. 32)."""

from __future__ import annotations

import numpy as np

from airship_gym._jit import njit
from airship_gym.model.accessors import (
    dCD_flap,
    dCL_ddelta,
    fin_area,
    mix,
    n_f,
    n_modes,
    nF,
    psid,
    rd,
)
from airship_gym.model.forces.fins import F_Q0, F_UX, F_UY, F_UZ
from airship_gym.model.kinematics import add_wrench


@njit(cache=True, inline="always")
def controls(out, row, u, fs, q, c):
    """Flap k deflects delta_k = mix_k . (delta_E, delta_R). Its force, at the flap centroid
    r_delta (the rule of [7] was not reachable; README), is::

        F_delta = q0 S_F (dC_L/ddelta delta_k n_F - dC_D sin^2(delta_k) u_d/|v_d| e_x)
        dC_L/ddelta = C_L_alpha tau eta_d k_3D,  tau = 1 - (theta_f - sin theta_f)/pi
        dC_D = 1.7 (c_f/c)^1.38 S_f/S_F                                   (sheet sec. 5)

    with q0 and v_d at the fin's quarter chord (``fs`` of :func:`fin_incidence`).
    M_delta = (r_delta + u(r_delta)) x F_delta and Q_delta,i = F_delta . Psi_i(r_delta)
    (Eq. 32). Constants: mix (n_f, 2), r_delta (n_f, 3), psi_i at the flap station (N,)."""
    N = n_modes(c)
    mx, r, ps, n = mix(c), rd(c), psid(c), nF(c)
    dCL, dCD, S_F = dCL_ddelta(c), dCD_flap(c), fin_area(c)
    dy = dz = 0.0
    for i in range(N):
        dy += q[i] * ps[i]
        dz += q[N + i] * ps[i]
    for k in range(n_f(c)):
        delta = mx[k, 0] * u[0] + mx[k, 1] * u[1]
        vx, vy, vz = fs[k, F_UX], fs[k, F_UY], fs[k, F_UZ]
        speed = np.sqrt(vx * vx + vy * vy + vz * vz)
        ux = vx / speed if speed > 0.0 else 0.0
        qs = fs[k, F_Q0] * S_F
        Fx = -qs * dCD * np.sin(delta) ** 2 * ux
        Fy = qs * dCL * delta * n[k, 1]
        Fz = qs * dCL * delta * n[k, 2]
        rx, ry, rz = r[k, 0], r[k, 1] + dy, r[k, 2] + dz
        add_wrench(out, row, Fx, Fy, Fz, ry * Fz - rz * Fy, rz * Fx - rx * Fz, rx * Fy - ry * Fx)
        for i in range(N):
            out[row, 6 + i] += ps[i] * Fy
            out[row, 6 + N + i] += ps[i] * Fz
