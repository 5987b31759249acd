"""Viscous crossflow on the hull, Eqs. (21)-(24), per station from eps_V to the tail."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def hull_viscous(v_rel_st, omega, q, qd, c):
    """Eq. (21) at every viscous station with its own local velocity (Eq. 11).

    ``v_rel_st`` (n_v, 3): body velocity relative to the air at each station (wind removed).
    With q0 = rho |v_d|^2 / 2 and gamma of Eq. (22), the normal force per unit length
    f_VN [0, -v/l, -w/l] (l = sqrt(v^2 + w^2)) simplifies to the smooth form::

        f = -[0, v_d, w_d] rho (-(k2 - k1) u_d dS/deps + eta C_DC R l)

    (q0 sin 2 gamma = rho l u_d, q0 sin^2 gamma = rho l^2 / 2), which has no 0/0 at l = 0.
    The paper evaluates v_d at eps_V only; the issue asks for each station. Force and moment
    integrate f and (r + u) x f; Q_V,i = int f . Psi_i (Eq. 23).

    Written with scalars (no temporaries per station): with Psi_i = psi_i e_y (lateral) and
    Psi_{N+i} = psi_i e_z (vertical), u = (0, u_y, u_z) and omega x r = (0, r x, -q x).
    """
    N = c.N
    n2 = 2 * N
    out = np.zeros(6 + n2)
    q_, r_ = omega[1], omega[2]
    Fy = Fz = Mx = My = Mz = 0.0
    for j in range(c.xv.shape[0]):
        x = c.xv[j]
        vr = v_rel_st[j]
        u0 = vr[0]
        uy = uz = ty = tz = 0.0
        for i in range(N):
            ps = c.psiv[i, j]
            dps = c.dpsiv[i, j]
            uy += q[i] * ps
            uz += q[N + i] * ps
            ty += qd[i] * ps - u0 * q[i] * dps
            tz += qd[N + i] * ps - u0 * q[N + i] * dps
        vx = u0
        vy = vr[1] + r_ * x + ty
        vz = vr[2] - q_ * x + tz
        lat = np.sqrt(vy * vy + vz * vz)
        s = c.rho * (-c.k21 * vx * c.dSv[j] + c.etaCDC * c.Rv[j] * lat) * c.wv[j]
        fy = -vy * s
        fz = -vz * s
        Fy += fy
        Fz += fz
        Mx += uy * fz - uz * fy
        My += -x * fz
        Mz += x * fy
        for i in range(N):
            out[6 + i] += c.psiv[i, j] * fy
            out[6 + N + i] += c.psiv[i, j] * fz
    out[1] = Fy
    out[2] = Fz
    out[3] = Mx
    out[4] = My
    out[5] = Mz
    return out
