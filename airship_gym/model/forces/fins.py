"""Fin forces (Eqs. 25-28) and the force on the hull due to the fins (Eqs. 29-30)."""

from __future__ import annotations

import numpy as np

from airship_gym._jit import njit
from airship_gym.model.accessors import (
    I_F,
    I_HF,
    dpsic4,
    fin_lift,
    fin_s1,
    fin_x1,
    hf0,
    hf1,
    lift_ratio,
    n_f,
    n_modes,
    n_v,
    nF,
    psic4,
    rc4,
    rho,
)
from airship_gym.model.kinematics import add_wrench

# columns of the per-fin state filled by fin_incidence_into
F_Q0, F_ALPHA, F_UX, F_UY, F_UZ = range(5)


@njit(cache=True, inline="always")
def fin_incidence_into(fs, vrel, omega, q, qd, c):
    """Local velocity, q0 and alpha_F of every fin at its quarter-chord centre (Eqs. 11, 26).

    ``vrel`` (n_wind, 3): air-relative body velocity at the wind points (the fins' rows follow
    the viscous stations). Fills ``fs`` (n_f, 5): columns q0, alpha_F, v_d (3). alpha_F is
    signed so that alpha_F > 0 gives a normal force along +n_F: the air meets the fin from the
    side the fin moves away from, alpha_F = atan(-v_nd / u_d) (the paper does not print the
    sign convention of v_nd). |u_d| keeps the law continuous through hover; the linear lift law
    has no stall (as in the paper). Computed once per evaluation and shared by the fin,
    hull-due-to-fin, axial-drag and control-surface terms. Constants: n_F, r(c/4) (n_f, 3);
    psi_i and dpsi_i/dx at the quarter-chord station (N,).
    """
    N = n_modes(c)
    w0 = 1 + n_v(c)
    n, r, ps, dps = nF(c), rc4(c), psic4(c), dpsic4(c)
    rho_ = rho(c)
    p_, q_, r_ = omega[0], omega[1], omega[2]
    ty = tz = sy = sz = 0.0
    for i in range(N):
        ty += qd[i] * ps[i]
        tz += qd[N + i] * ps[i]
        sy += q[i] * dps[i]
        sz += q[N + i] * dps[i]
    for k in range(n_f(c)):
        rx, ry, rz = r[k, 0], r[k, 1], r[k, 2]
        u0 = vrel[w0 + k, 0]
        vx = u0 + q_ * rz - r_ * ry
        vy = vrel[w0 + k, 1] + r_ * rx - p_ * rz + ty - u0 * sy
        vz = vrel[w0 + k, 2] + p_ * ry - q_ * rx + tz - u0 * sz
        vn = vx * n[k, 0] + vy * n[k, 1] + vz * n[k, 2]
        fs[k, F_Q0] = 0.5 * rho_ * (vx * vx + vy * vy + vz * vz)
        fs[k, F_ALPHA] = np.arctan2(-vn, np.abs(vx))
        fs[k, F_UX], fs[k, F_UY], fs[k, F_UZ] = vx, vy, vz


@njit(cache=True, inline="always")
def _fin_term(out, row, fs, coef, modal, q, c):
    """Sum over fins of a normal force ``factor q0_k alpha_k force_int n_k`` whose first
    moments are x1 (along x) and s1 (along the span e_s = [0, -n_z, n_y]), with
    ``coef = (factor, force_int, x1, s1)``, and whose modal integrals are ``modal`` (N,):
    F, M = (x1 e_x + s1 e_s) x n + sum q_i modal_i d_i x n, Q_i = modal_i d_i.n.
    Scalar code; the shape directions are e_y (i < N) and e_z (i >= N)."""
    factor, force_int, x1, s1 = coef
    N = n_modes(c)
    n = nF(c)
    Fy = Fz = Mx = My = Mz = 0.0
    cy = cz = 0.0          # sum_k coef_k n_k (y, z): the modal forces are modal_i times these
    for k in range(n_f(c)):
        coef = factor * fs[k, F_Q0] * fs[k, F_ALPHA]
        ny, nz = n[k, 1], n[k, 2]
        # r1 = (x1, -s1 nz, s1 ny); r1 x n with n = (0, ny, nz)
        Mx += coef * (-s1 * nz * nz - s1 * ny * ny)
        My += coef * (-x1 * nz)
        Mz += coef * (x1 * ny)
        Fy += coef * force_int * ny
        Fz += coef * force_int * nz
        cy += coef * ny
        cz += coef * nz
    for i in range(N):
        md = modal[i]
        # lateral: e_y x n = (nz, 0, 0); vertical: e_z x n = (-ny, 0, 0)
        Mx += q[i] * md * cz - q[N + i] * md * cy
        out[row, 6 + i] += md * cy
        out[row, 6 + N + i] += md * cz
    add_wrench(out, row, 0.0, Fy, Fz, Mx, My, Mz)


@njit(cache=True, inline="always")
def fins(out, row, fs, q, c):
    """Eqs. (25)-(28), every fin: F = q0 (C_La/C_la) alpha_F int int DCp_a (1+R^2/s^2) n_F,
    moment of (r + u) x f over the planform, Q_F,i = q0 (C_La/C_la) alpha_F I_F,i . n_F."""
    _fin_term(out, row, fs, (lift_ratio(c), fin_lift(c), fin_x1(c), fin_s1(c)), I_F(c), q, c)


@njit(cache=True, inline="always")
def hull_due_to_fins(out, row, fs, q, c):
    """Eqs. (29)-(30), every fin: f_H(F) = 2 q0 alpha_F pi R^2 C_H(F) n_F along the hull, with
    q0 and alpha_F of that fin (Eq. 26); the force acts on the centreline (s = 0)."""
    _fin_term(out, row, fs, (2.0, hf0(c), hf1(c), 0.0), I_HF(c), q, c)
