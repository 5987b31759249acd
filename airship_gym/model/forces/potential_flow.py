"""Potential-flow nonlinear terms, Eqs. (18)-(20) (the M_AT acceleration terms of Eq. 16 are in
the mass matrix, :func:`add_added_mass_matrix`).

Constants (Table 1): M_rr (6, 6), M_rq (6, 2N), M_qq (2N, 2N), M_rs (6, 2N), M_qs (2N, 2N),
M_ss (2N, 2N); the others are transposes (M_sr = M_rs^T, M_sq = M_qs^T) and are read as such.
"""

from __future__ import annotations

import numpy as np

from airship_gym._jit import njit
from airship_gym.model.accessors import M_qq, M_qs, M_rq, M_rr, M_rs, M_ss, n_modes
from airship_gym.model.kinematics import add_wrench


@njit(cache=True, inline="always")
def add_added_mass_matrix(M, q, c):
    """M += M_AT(q) of Eq. (17), (6+2N, 6+2N): the q-terms fill the u0 row and column."""
    n2 = 2 * n_modes(c)
    rr, rq, m_qq = M_rr(c), M_rq(c), M_qq(c)
    rs, qs, ss = M_rs(c), M_qs(c), M_ss(c)
    for i in range(6):
        for k in range(6):
            M[i, k] += rr[i, k]
        for k in range(n2):
            M[i, 6 + k] += rq[i, k]
            M[6 + k, i] += rq[i, k]
    qMq = 0.0
    for i in range(n2):
        for k in range(n2):
            M[6 + i, 6 + k] += m_qq[i, k]
            qMq += q[i] * ss[i, k] * q[k]
    for i in range(6):
        col = 0.0
        for k in range(n2):
            col += rs[i, k] * q[k]
        M[i, 0] += col
        M[0, i] += col
    for i in range(n2):
        col = 0.0
        for k in range(n2):
            col += qs[i, k] * q[k]
        M[6 + i, 0] += col
        M[0, 6 + i] += col
    M[0, 0] += qMq


@njit(cache=True, inline="always")
def added_mass_matrix(q, c):
    """M_AT(q) of Eq. (17) as a new (6+2N, 6+2N) array."""
    n = 6 + 2 * n_modes(c)
    M = np.zeros((n, n))
    add_added_mass_matrix(M, q, c)
    return M


@njit(cache=True, inline="always")
def potential_nonlinear(out, row, vrel, omega, q, qd, c, g):
    """[F_P,non, M_P,non, Q_P,non] of Eqs. (18)-(20); v0 = vrel[0] relative to the air at the
    c.v., u0 = v0[0] its instantaneous forward component. The first term of M_P,non is the
    Munk moment. ``g`` (12,): scratch space (overwritten).

    Eqs. (18)-(19) regrouped (e1 = [1, 0, 0]; M_rr11 the upper-left 3x3 block of M_rr, M_rq1
    the upper three rows of M_rq, and so on)::

        g_F  = M_rr11 v0 + M_rr12 omega + M_rq1 qd + u0 M_rs1 q
        F    = -omega x g_F - u0 M_rs1 qd - a e1 - omega x (b e1)
        M    = -v0 x (g_F + b e1) - omega x g_M - u0 M_rs2 qd
        g_M  = M_rr21 v0 + M_rr22 omega + M_rq2 qd + u0 M_rs2 q
        a    = v^T M_rs qd + qd^T M_sq qd + 2 u0 qd^T M_ss q
        b    = v^T M_rs q + q^T M_sq qd + u0 q^T M_ss q
    """
    n2 = 2 * n_modes(c)
    rr, rq = M_rr(c), M_rq(c)
    rs, qs, ss = M_rs(c), M_qs(c), M_ss(c)
    vx, vy, vz = vrel[0, 0], vrel[0, 1], vrel[0, 2]
    wx, wy, wz = omega[0], omega[1], omega[2]
    u0 = vx
    vw = (vx, vy, vz, wx, wy, wz)
    # g[a] = g_F, g[3 + a] = g_M, g[6 + a] = M_rs1 qd, g[9 + a] = M_rs2 qd
    g[:] = 0.0
    for i in range(6):
        s = 0.0
        for b in range(6):
            s += rr[i, b] * vw[b]
        for k in range(n2):
            s += rq[i, k] * qd[k] + u0 * rs[i, k] * q[k]
            g[6 + i] += rs[i, k] * qd[k]
        g[i] += s
    # a and b; Q needs M_qs qd, M_sq qd, M_ss q, M_sr v
    a = b = 0.0
    for j in range(n2):
        sr_v = 0.0
        for i in range(6):
            sr_v += vw[i] * rs[i, j]
        a += sr_v * qd[j]
        b += sr_v * q[j]
        sq_qd = ss_q = qs_qd = 0.0
        for k in range(n2):
            sq_qd += qs[k, j] * qd[k]
            qs_qd += qs[j, k] * qd[k]
            ss_q += ss[j, k] * q[k]
        a += qd[j] * sq_qd + 2.0 * u0 * qd[j] * ss_q
        b += q[j] * sq_qd + u0 * q[j] * ss_q
        out[row, 6 + j] += -u0 * qs_qd + u0 * sq_qd + u0 * u0 * ss_q + u0 * sr_v
    gFx, gFy, gFz = g[0], g[1], g[2]
    hx, hy, hz = gFx + b, gFy, gFz
    gMx, gMy, gMz = g[3], g[4], g[5]
    add_wrench(out, row,
               -(wy * gFz - wz * gFy) - u0 * g[6] - a,
               -(wz * gFx - wx * gFz) - u0 * g[7] - b * wz,
               -(wx * gFy - wy * gFx) - u0 * g[8] + b * wy,
               -(vy * hz - vz * hy) - (wy * gMz - wz * gMy) - u0 * g[9],
               -(vz * hx - vx * hz) - (wz * gMx - wx * gMz) - u0 * g[10],
               -(vx * hy - vy * hx) - (wx * gMy - wy * gMx) - u0 * g[11])
