"""Fin forces (Eqs. 25-28) and the force on the hull due to the fins (Eqs. 29-30)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def fin_incidence(v_rel_fins, omega, q, qd, c):
    """Local velocity, q0 and alpha_F of every fin at its quarter-chord centre (Eqs. 11, 26).

    Returns (q0 (n_f,), alpha (n_f,), v_d (n_f, 3)). alpha_F is signed so that alpha_F > 0 gives
    a normal force along +n_F: the air meets the fin from the side the fin moves away from,
    alpha_F = atan(-v_nd / u_d) (the paper does not print the sign convention of v_nd). |u_d|
    keeps the law continuous through hover; the linear lift law has no stall (as in the paper).
    Computed once per evaluation and shared by the fin, hull-due-to-fin, axial-drag and
    control-surface terms.
    """
    N = c.N
    nf = c.nF.shape[0]
    q0 = np.empty(nf)
    alpha = np.empty(nf)
    vd = np.empty((nf, 3))
    p_, q_, r_ = omega[0], omega[1], omega[2]
    ty = tz = 0.0
    for i in range(N):
        ty += qd[i] * c.psic4[i]
        tz += qd[N + i] * c.psic4[i]
    for k in range(nf):
        vr = v_rel_fins[k]
        rx, ry, rz = c.rc4[k, 0], c.rc4[k, 1], c.rc4[k, 2]
        u0 = vr[0]
        sy = sz = 0.0
        for i in range(N):
            sy += q[i] * c.dpsic4[i]
            sz += q[N + i] * c.dpsic4[i]
        vx = vr[0] + q_ * rz - r_ * ry
        vy = vr[1] + r_ * rx - p_ * rz + ty - u0 * sy
        vz = vr[2] + p_ * ry - q_ * rx + tz - u0 * sz
        vd[k, 0], vd[k, 1], vd[k, 2] = vx, vy, vz
        vn = vx * c.nF[k, 0] + vy * c.nF[k, 1] + vz * c.nF[k, 2]
        q0[k] = 0.5 * c.rho * (vx * vx + vy * vy + vz * vz)
        alpha[k] = np.arctan2(-vn, np.abs(vx))
    return q0, alpha, vd


@njit(cache=True, inline="always")
def _fin_term(scale, force_int, x1, s1, modal, q, c):
    """Sum over fins of a normal force ``scale_k force_int n_k`` whose first moments are
    x1 (along x) and s1 (along the span e_s = [0, -n_z, n_y]) and whose modal integrals are
    ``modal`` (N,): F, M = (x1 e_x + s1 e_s) x n + sum q_i modal_i d_i x n, Q_i = modal_i d_i.n.
    Scalar code; the shape directions are e_y (i < N) and e_z (i >= N)."""
    N = c.N
    out = np.zeros(6 + 2 * N)
    for k in range(c.nF.shape[0]):
        coef = scale[k]
        ny, nz = c.nF[k, 1], c.nF[k, 2]
        # r1 = (x1, -s1 nz, s1 ny); r1 x n with n = (0, ny, nz)
        r1y, r1z = -s1 * nz, s1 * ny
        mx = r1y * nz - r1z * ny
        my = -x1 * nz
        mz = x1 * ny
        for i in range(N):
            # lateral: e_y x n = (nz, 0, 0); vertical: e_z x n = (-ny, 0, 0)
            mx += q[i] * modal[i] * nz - q[N + i] * modal[i] * ny
            out[6 + i] += coef * modal[i] * ny
            out[6 + N + i] += coef * modal[i] * nz
        out[1] += coef * force_int * ny
        out[2] += coef * force_int * nz
        out[3] += coef * mx
        out[4] += coef * my
        out[5] += coef * mz
    return out


@njit(cache=True, inline="always")
def fins(q0s, alphas, q, c):
    """Eqs. (25)-(28), every fin: F = q0 (C_La/C_la) alpha_F int int DCp_a (1+R^2/s^2) n_F,
    moment of (r + u) x f over the planform, Q_F,i = q0 (C_La/C_la) alpha_F I_F,i . n_F."""
    return _fin_term(q0s * alphas * c.lift_ratio, c.fin_lift, c.fin_x1, c.fin_s1, c.I_F, q, c)


@njit(cache=True, inline="always")
def hull_due_to_fins(q0s, alphas, q, c):
    """Eqs. (29)-(30), every fin: f_H(F) = 2 q0 alpha_F pi R^2 C_H(F) n_F along the hull, with
    q0 and alpha_F of that fin (Eq. 26); the force acts on the centreline (s = 0)."""
    return _fin_term(2.0 * q0s * alphas, c.hf0, c.hf1, 0.0, c.I_HF, q, c)
