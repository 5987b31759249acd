"""Gravity (Eqs. 5-6) and aerostatics (Eqs. 7-8).

Every term of :mod:`airship_gym.model.forces` adds its body-frame [F, M, Q] (6 + 2N) into row
``row`` of ``out``; ``c`` is the constant buffer of :mod:`airship_gym.model.packed`, read
through the accessors of :mod:`airship_gym.model.accessors`.
"""

from __future__ import annotations

from airship_gym._jit import njit
from airship_gym.model.accessors import I_AS, S0, P, grav, mass, n_modes, rho, volume
from airship_gym.model.kinematics import add_wrench


@njit(cache=True, inline="always")
def gravity(out, row, gx, gy, gz, q, c):
    """F_G = m g g_hat; M_G = (r_G + u_G) x F_G with m u_G = sum q_i p_i (Eq. 5);
    Q_G,i = g g_hat . p_i (Eq. 6). (gx, gy, gz): gravity direction in the body frame.
    Constants: S0 = m r_G (3,), P = p_i (2N, 3)."""
    n2 = 2 * n_modes(c)
    m, g = mass(c), grav(c)
    S, p = S0(c), P(c)
    mg = m * g
    Fx, Fy, Fz = mg * gx, mg * gy, mg * gz
    Sx, Sy, Sz = S[0], S[1], S[2]
    for i in range(n2):
        p0, p1, p2 = p[i, 0], p[i, 1], p[i, 2]
        Sx += q[i] * p0
        Sy += q[i] * p1
        Sz += q[i] * p2
        out[row, 6 + i] += g * (gx * p0 + gy * p1 + gz * p2)
    add_wrench(out, row, Fx, Fy, Fz, (Sy * Fz - Sz * Fy) / m, (Sz * Fx - Sx * Fz) / m,
               (Sx * Fy - Sy * Fx) / m)


@njit(cache=True, inline="always")
def buoyancy(out, row, gx, gy, gz, q, c):
    """F_AS = -rho g V_B g_hat; M_AS = sum q_i I_AS,i x F_AS; Q_AS,i = F_AS . I_AS,i (Eqs. 7-8).
    Constants: I_AS (2N, 3)."""
    n2 = 2 * n_modes(c)
    ias = I_AS(c)
    b = -rho(c) * grav(c) * volume(c)
    Fx, Fy, Fz = b * gx, b * gy, b * gz
    ux = uy = uz = 0.0
    for i in range(n2):
        i0, i1, i2 = ias[i, 0], ias[i, 1], ias[i, 2]
        ux += q[i] * i0
        uy += q[i] * i1
        uz += q[i] * i2
        out[row, 6 + i] += Fx * i0 + Fy * i1 + Fz * i2
    add_wrench(out, row, Fx, Fy, Fz, uy * Fz - uz * Fy, uz * Fx - ux * Fz, ux * Fy - uy * Fx)
