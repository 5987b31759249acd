"""Potential-flow nonlinear terms, Eqs. (18)-(20) (the M_AT acceleration terms of Eq. 16 are in
the mass matrix, :func:`added_mass_matrix`)."""

from __future__ import annotations

import numpy as np
from numba import njit

from airship_gym.model.kinematics import cross, dot, mv


@njit(cache=True, inline="always")
def added_mass_matrix(q, c):
    """M_AT(q) of Eq. (17), (6+2N, 6+2N): the q-terms fill the u0 row and column."""
    n2 = 2 * c.N
    n = 6 + n2
    M = np.zeros((n, n))
    M[0:6, 0:6] = c.M_rr
    M[0:6, 6:] = c.M_rq
    M[6:, 0:6] = c.M_rq.T
    M[6:, 6:] = c.M_qq
    col = np.zeros(n)
    col[0:6] = mv(c.M_rs, q)
    col[6:] = mv(c.M_qs, q)
    for i in range(n):
        M[i, 0] += col[i]
        M[0, i] += col[i]
    M[0, 0] += dot(q, mv(c.M_ss, q))
    return M


@njit(cache=True, inline="always")
def potential_nonlinear(v0, omega, q, qd, c):
    """[F_P,non, M_P,non, Q_P,non] of Eqs. (18)-(20), literally; v0 relative to the air at the
    c.v., u0 = v0[0] its instantaneous forward component. The first term of M_P,non is the Munk
    moment."""
    n2 = 2 * c.N
    out = np.zeros(6 + n2)
    u0 = v0[0]
    v = np.zeros(6)
    v[0:3] = v0
    v[3:6] = omega
    A11, A12, A21, A22 = c.Mrr11, c.Mrr12, c.Mrr21, c.Mrr22
    rq1, rq2, rs1, rs2 = c.Mrq1, c.Mrq2, c.Mrs1, c.Mrs2
    Msq = c.M_sq
    e1 = np.zeros(3)
    a = dot(v, mv(c.M_rs, qd)) + dot(qd, mv(Msq, qd)) + 2.0 * u0 * dot(qd, mv(c.M_ss, q))
    b = dot(v, mv(c.M_rs, q)) + dot(q, mv(Msq, qd)) + u0 * dot(q, mv(c.M_ss, q))
    e1[0] = a
    eb = np.zeros(3)
    eb[0] = b
    F = (-cross(omega, mv(A11, v0)) - cross(omega, mv(A12, omega)) - cross(omega, mv(rq1, qd))
         - u0 * cross(omega, mv(rs1, q)) - u0 * mv(rs1, qd) - e1 - cross(omega, eb))
    M = (-cross(v0, mv(A11, v0)) - cross(v0, mv(A12, omega)) - cross(omega, mv(A21, v0))
         - cross(omega, mv(A22, omega)) - cross(v0, mv(rq1, qd)) - cross(omega, mv(rq2, qd))
         - u0 * mv(rs2, qd) - u0 * cross(omega, mv(rs2, q)) - cross(v0, u0 * mv(rs1, q) + eb))
    Q = -u0 * mv(c.M_qs, qd) + u0 * mv(Msq, qd) + u0 * u0 * mv(c.M_ss, q) + u0 * mv(c.M_sr, v)
    out[0:3] = F
    out[3:6] = M
    out[6:] = Q
    return out
