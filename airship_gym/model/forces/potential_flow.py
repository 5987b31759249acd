"""Potential-flow nonlinear terms, Eqs. (18)-(20) (the M_AT acceleration terms of Eq. 16 are in
the mass matrix, :func:`added_mass_matrix`)."""

from __future__ import annotations

import numpy as np
from numba import njit

from airship_gym.model.kinematics import dot, mv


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
def _mv3(A, x, out, k, scale):
    """out[k] += scale * A @ x for A (3, m) (no temporaries)."""
    for i in range(3):
        s = 0.0
        for j in range(x.shape[0]):
            s += A[i, j] * x[j]
        out[k, i] += scale * s


@njit(cache=True, inline="always")
def potential_nonlinear(v0, omega, q, qd, c):
    """[F_P,non, M_P,non, Q_P,non] of Eqs. (18)-(20); v0 relative to the air at the c.v., u0 =
    v0[0] its instantaneous forward component. The first term of M_P,non is the Munk moment.

    Eqs. (18)-(19) regrouped (e1 = [1, 0, 0])::

        g_F  = M_rr11 v0 + M_rr12 omega + M_rq1 qd + u0 M_rs1 q
        F    = -omega x g_F - u0 M_rs1 qd - a e1 - omega x (b e1)
        M    = -v0 x (g_F + b e1) - omega x g_M - u0 M_rs2 qd
        g_M  = M_rr21 v0 + M_rr22 omega + M_rq2 qd + u0 M_rs2 q
        a    = v^T M_rs qd + qd^T M_sq qd + 2 u0 qd^T M_ss q
        b    = v^T M_rs q + q^T M_sq qd + u0 q^T M_ss q
    """
    n2 = 2 * c.N
    out = np.zeros(6 + n2)
    u0 = v0[0]
    g = np.zeros((4, 3))        # rows: g_F, g_M, M_rs1 qd, M_rs2 qd
    _mv3(c.Mrr11, v0, g, 0, 1.0)
    _mv3(c.Mrr12, omega, g, 0, 1.0)
    _mv3(c.Mrq1, qd, g, 0, 1.0)
    _mv3(c.Mrs1, q, g, 0, u0)
    _mv3(c.Mrr21, v0, g, 1, 1.0)
    _mv3(c.Mrr22, omega, g, 1, 1.0)
    _mv3(c.Mrq2, qd, g, 1, 1.0)
    _mv3(c.Mrs2, q, g, 1, u0)
    _mv3(c.Mrs1, qd, g, 2, 1.0)
    _mv3(c.Mrs2, qd, g, 3, 1.0)
    # a and b; Q needs M_qs qd, M_sq qd, M_ss q, M_sr v
    a = b = 0.0
    for j in range(n2):
        rs_qd = rs_q = 0.0
        for i in range(3):
            rs_qd += v0[i] * c.M_rs[i, j] * qd[j] + omega[i] * c.M_rs[3 + i, j] * qd[j]
            rs_q += v0[i] * c.M_rs[i, j] * q[j] + omega[i] * c.M_rs[3 + i, j] * q[j]
        a += rs_qd
        b += rs_q
        sq_qd = ss_q = qs_qd = sr_v = 0.0
        for k in range(n2):
            sq_qd += c.M_sq[j, k] * qd[k]
            qs_qd += c.M_qs[j, k] * qd[k]
            ss_q += c.M_ss[j, k] * q[k]
        for k in range(3):
            sr_v += c.M_sr[j, k] * v0[k] + c.M_sr[j, 3 + k] * omega[k]
        a += qd[j] * sq_qd + 2.0 * u0 * qd[j] * ss_q
        b += q[j] * sq_qd + u0 * q[j] * ss_q
        out[6 + j] = -u0 * qs_qd + u0 * sq_qd + u0 * u0 * ss_q + u0 * sr_v
    wx, wy, wz = omega[0], omega[1], omega[2]
    vx, vy, vz = v0[0], v0[1], v0[2]
    gFx, gFy, gFz = g[0, 0], g[0, 1], g[0, 2]
    out[0] = -(wy * gFz - wz * gFy) - u0 * g[2, 0] - a
    out[1] = -(wz * gFx - wx * gFz) - u0 * g[2, 1] - b * wz
    out[2] = -(wx * gFy - wy * gFx) - u0 * g[2, 2] + b * wy
    hx, hy, hz = gFx + b, gFy, gFz
    gMx, gMy, gMz = g[1, 0], g[1, 1], g[1, 2]
    out[3] = -(vy * hz - vz * hy) - (wy * gMz - wz * gMy) - u0 * g[3, 0]
    out[4] = -(vz * hx - vx * hz) - (wz * gMx - wx * gMz) - u0 * g[3, 1]
    out[5] = -(vx * hy - vy * hx) - (wx * gMy - wy * gMx) - u0 * g[3, 2]
    return out
