"""The equations of motion, Eq. (3): ``derivatives(x, u, gen, wind_e, c) -> x_dot``.

The one right-hand side every caller uses (simulator, environments, trim, linearisation).
Compiled with numba; ``derivatives_batch`` runs many airships over the same function.

### Derivation of M_sys, F_I, M_I, Q_I
From the kinetic energy of the mass elements with the velocity field of Eq. (2), corrected as
in paper-notes.md (omega x u, not omega_dot x u)::

    v = v0 + omega x rho + sum_j qd_j Psi_j,   rho = r + u,  u = sum_i q_i Psi_i
    T = 1/2 int v.v dm
      = 1/2 m v0.v0 + v0.(omega x S) + v0.sum qd_j p_j + 1/2 omega^T J omega
        + omega.sum_j qd_j H_j + 1/2 qd^T M33 qd

    S(q) = m r_G + sum q_i p_i                       first moment, p_i = int Psi_i dm
    J(q) = J0 + sum_k q_k J1_k + (q^T M33 q) 1 - sum_ik q_i q_k E_ik
           J1_k = 2 tr(A_k) 1 - A_k - A_k^T,  A_k = int r Psi_k^T dm,  E_ik = int Psi_i Psi_k^T dm
    H_j(q) = h_j + sum_i q_i C_ij,  h_j = int r x Psi_j dm,  C_ij = int Psi_i x Psi_j dm

so that T = 1/2 w^T M_sys(q) w with w = [v0, omega, qd] and::

    M_sys = [[m 1, -S~, P^T], [S~, J, H], [P, H^T, M33]]    (S~ the cross-product matrix)

Kirchhoff's equations in the body frame for (v0, omega) and Lagrange's for q give
M_sys w_dot = [F_I, M_I, Q_I] + external forces, with::

    P_lin = m v0 + omega x S + sum qd_j p_j,   S_dot = sum qd_i p_i
    H_ang = S x v0 + J omega + sum qd_j H_j
    F_I   = -omega x P_lin - omega x S_dot
    M_I   = -omega x H_ang - v0 x P_lin - S_dot x v0 - J_dot omega - sum_ij qd_i qd_j C_ij
    Q_I,k = v0.(omega x p_k) + 1/2 omega^T dJ/dq_k omega + 2 omega.sum_j qd_j C_kj
    J_dot = sum qd_k J1_k + 2 (q^T M33 qd) 1 - sum_ik (qd_i q_k + q_i qd_k) E_ik

exact for the linear displacement field (1) (no small-q truncation). ``tests/model`` checks that
with every external force off the energy T + 1/2 q^T K q and the inertial momentum stay constant.

### Variants (Sec. V.C), one code
* flexible: (M_sys + M_AT(q)) w_dot = -[0, 0, K q] + [F_I, M_I, Q_I] + sum of the terms.
* rigid: q = qd = 0 in every term, the 6x6 rigid block only, q stays 0 (Li & Nahon).
* quasi_static: rigid inertia, gravity, buoyancy, thrust and controls; the aerodynamic terms
  (potential flow, viscous, fins, hull due to fins, axial drag) at the static deformation q_s
  of Eq. (34), solved at every evaluation (:func:`quasi_static_q`), with qd = 0.

``gen`` (6 + 2N) is a generalised control input added to the right-hand side (the paper's trim
input F_C, M_C, Q_C of Sec. IV.C); zeros otherwise. ``wind_e`` (n_wind, 3) is the wind
velocity (NED) at the points listed in :mod:`constants`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from airship_gym.model.forces.axial_drag import axial_drag
from airship_gym.model.forces.controls import controls
from airship_gym.model.forces.fins import fin_incidence, fins, hull_due_to_fins
from airship_gym.model.forces.gravity_buoyancy import buoyancy, gravity
from airship_gym.model.forces.hull_viscous import hull_viscous
from airship_gym.model.forces.potential_flow import added_mass_matrix, potential_nonlinear
from airship_gym.model.forces.thrust import thrust
from airship_gym.model.kinematics import dcm_body_to_ned, mv

__all__ = ["derivatives", "derivatives_batch", "term_forces", "quasi_static_q",
           "system_mass_matrix", "inertial", "n_wind_points"]

# rows of term_forces: TERMS of constants.py, then the inertial term
T_GRAV, T_BUOY, T_THRUST, T_POT, T_VISC, T_FINS, T_HF, T_AXIAL, T_CTRL, T_INERTIAL = range(10)
N_ROWS = 10


def n_wind_points(c) -> int:
    return 1 + c.xv.shape[0] + c.nF.shape[0]


@njit(cache=True, inline="always")
def _inertia_parts(q, c):
    """S(q), J(q), H(q) (3, 2N) of the module docstring (explicit loops: no temporaries)."""
    n2 = 2 * c.N
    S = c.S0.copy()
    J = c.J0.copy()
    H = np.empty((3, n2))
    qMq = 0.0
    for i in range(n2):
        for k in range(n2):
            qMq += q[i] * c.M33[i, k] * q[k]
    for k in range(n2):
        qk = q[k]
        for a in range(3):
            S[a] += qk * c.P[k, a]
            H[a, k] = c.H0[k, a]
            for b in range(3):
                J[a, b] += qk * c.J1[k, a, b]
        for i in range(n2):
            qi = q[i]
            for a in range(3):
                H[a, k] += qi * c.C[i, k, a]
                for b in range(3):
                    J[a, b] -= qi * qk * c.E[i, k, a, b]
    for a in range(3):
        J[a, a] += qMq
    return S, J, H


@njit(cache=True, inline="always")
def system_mass_matrix(q, c):
    """M_sys(q), (6+2N, 6+2N) (module docstring)."""
    n2 = 2 * c.N
    n = 6 + n2
    S, J, H = _inertia_parts(q, c)
    M = np.zeros((n, n))
    for a in range(3):
        M[a, a] = c.m
        for b in range(3):
            M[3 + a, 3 + b] = J[a, b]
        for k in range(n2):
            M[3 + a, 6 + k] = H[a, k]
            M[6 + k, 3 + a] = H[a, k]
            M[a, 6 + k] = c.P[k, a]
            M[6 + k, a] = c.P[k, a]
    # -S~ in the (v0, omega) block, S~ in (omega, v0)
    M[0, 4], M[0, 5], M[1, 3], M[1, 5], M[2, 3], M[2, 4] = S[2], -S[1], -S[2], S[0], S[1], -S[0]
    M[4, 0], M[5, 0], M[3, 1], M[5, 1], M[3, 2], M[4, 2] = S[2], -S[1], -S[2], S[0], S[1], -S[0]
    for i in range(n2):
        for k in range(n2):
            M[6 + i, 6 + k] = c.M33[i, k]
    return M


@njit(cache=True, inline="always")
def inertial(v0, omega, q, qd, c):
    """[F_I, M_I, Q_I] of the module docstring (inertial velocity v0, not air-relative).
    Scalar code for the 3-vectors (no temporaries)."""
    n2 = 2 * c.N
    out = np.zeros(6 + n2)
    S, J, H = _inertia_parts(q, c)
    wx, wy, wz = omega[0], omega[1], omega[2]
    vx, vy, vz = v0[0], v0[1], v0[2]
    sdx = sdy = sdz = 0.0
    hqx = hqy = hqz = 0.0
    for i in range(n2):
        sdx += qd[i] * c.P[i, 0]
        sdy += qd[i] * c.P[i, 1]
        sdz += qd[i] * c.P[i, 2]
        hqx += H[0, i] * qd[i]
        hqy += H[1, i] * qd[i]
        hqz += H[2, i] * qd[i]
    m = c.m
    Sx, Sy, Sz = S[0], S[1], S[2]
    # P_lin = m v0 + omega x S + S_dot
    px = m * vx + (wy * Sz - wz * Sy) + sdx
    py = m * vy + (wz * Sx - wx * Sz) + sdy
    pz = m * vz + (wx * Sy - wy * Sx) + sdz
    # H_ang = S x v0 + J omega + H qd
    hx = (Sy * vz - Sz * vy) + J[0, 0] * wx + J[0, 1] * wy + J[0, 2] * wz + hqx
    hy = (Sz * vx - Sx * vz) + J[1, 0] * wx + J[1, 1] * wy + J[1, 2] * wz + hqy
    hz = (Sx * vy - Sy * vx) + J[2, 0] * wx + J[2, 1] * wy + J[2, 2] * wz + hqz
    # J_dot omega and sum qd_i qd_k C_ik
    jdx = jdy = jdz = 0.0
    cqx = cqy = cqz = 0.0
    qMqd = 0.0
    w3 = (wx, wy, wz)
    for k in range(n2):
        for a in range(3):
            row = 0.0
            for b in range(3):
                row += c.J1[k, a, b] * w3[b]
            if a == 0:
                jdx += qd[k] * row
            elif a == 1:
                jdy += qd[k] * row
            else:
                jdz += qd[k] * row
        for i in range(n2):
            qMqd += q[i] * c.M33[i, k] * qd[k]
            f = qd[i] * qd[k]
            cqx += f * c.C[i, k, 0]
            cqy += f * c.C[i, k, 1]
            cqz += f * c.C[i, k, 2]
            wgt = qd[i] * q[k] + q[i] * qd[k]
            if c.G[i, k] != 0.0:
                E = c.E[i, k]
                jdx -= wgt * (E[0, 0] * wx + E[0, 1] * wy + E[0, 2] * wz)
                jdy -= wgt * (E[1, 0] * wx + E[1, 1] * wy + E[1, 2] * wz)
                jdz -= wgt * (E[2, 0] * wx + E[2, 1] * wy + E[2, 2] * wz)
    jdx += 2.0 * qMqd * wx
    jdy += 2.0 * qMqd * wy
    jdz += 2.0 * qMqd * wz
    # F_I = -omega x (P_lin + S_dot)
    ax, ay, az = px + sdx, py + sdy, pz + sdz
    out[0] = -(wy * az - wz * ay)
    out[1] = -(wz * ax - wx * az)
    out[2] = -(wx * ay - wy * ax)
    # M_I = -omega x H_ang - v0 x P_lin - S_dot x v0 - J_dot omega - sum qd qd C
    out[3] = (-(wy * hz - wz * hy) - (vy * pz - vz * py) - (sdy * vz - sdz * vy) - jdx - cqx)
    out[4] = (-(wz * hx - wx * hz) - (vz * px - vx * pz) - (sdz * vx - sdx * vz) - jdy - cqy)
    out[5] = (-(wx * hy - wy * hx) - (vx * py - vy * px) - (sdx * vy - sdy * vx) - jdz - cqz)
    ww = wx * wx + wy * wy + wz * wz
    for k in range(n2):
        Mq = 0.0
        for i in range(n2):
            Mq += c.M33[k, i] * q[i]
        wJw = 2.0 * Mq * ww
        for a in range(3):
            for b in range(3):
                dj = c.J1[k, a, b]
                for i in range(n2):
                    if c.G[i, k] != 0.0:
                        dj -= q[i] * (c.E[i, k, a, b] + c.E[k, i, a, b])
                wJw += w3[a] * dj * w3[b]
        cq = 0.0
        for j in range(n2):
            cq += qd[j] * (wx * c.C[k, j, 0] + wy * c.C[k, j, 1] + wz * c.C[k, j, 2])
        p0, p1, p2 = c.P[k, 0], c.P[k, 1], c.P[k, 2]
        vwp = vx * (wy * p2 - wz * p1) + vy * (wz * p0 - wx * p2) + vz * (wx * p1 - wy * p0)
        out[6 + k] = vwp + 0.5 * wJw + 2.0 * cq
    return out


@njit(cache=True, inline="always")
def _air_relative(v0, R, wind_e, nv, nf):
    """Body velocity relative to the air at the c.v., the viscous stations and the fins
    (v0 - R^T w at each wind point; scalar loops)."""
    v_cv = np.empty(3)
    v_st = np.empty((nv, 3))
    v_f = np.empty((nf, 3))
    for j in range(1 + nv + nf):
        w0, w1, w2 = wind_e[j, 0], wind_e[j, 1], wind_e[j, 2]
        for a in range(3):
            va = v0[a] - (R[0, a] * w0 + R[1, a] * w1 + R[2, a] * w2)
            if j == 0:
                v_cv[a] = va
            elif j <= nv:
                v_st[j - 1, a] = va
            else:
                v_f[j - 1 - nv, a] = va
    return v_cv, v_st, v_f


@njit(cache=True, inline="always")
def _aero_terms(out, v_cv, v_st, v_f, omega, q, qd, e, am, visc, fin):
    q0s, alphas, vdf = fin_incidence(v_f, omega, q, qd, fin)
    if e[T_POT] != 0.0:
        out[T_POT] = potential_nonlinear(v_cv, omega, q, qd, am)
    if e[T_VISC] != 0.0:
        out[T_VISC] = hull_viscous(v_st, omega, q, qd, visc)
    if e[T_FINS] != 0.0:
        out[T_FINS] = fins(q0s, alphas, q, fin)
    if e[T_HF] != 0.0:
        out[T_HF] = hull_due_to_fins(q0s, alphas, q, fin)
    if e[T_AXIAL] != 0.0:
        out[T_AXIAL] = axial_drag(v_cv, vdf, q, fin)
    return q0s, vdf


@njit(cache=True)
def quasi_static_q(v_cv, v_st, v_f, omega, g_hat, c):
    """Static deformation of Eq. (34) by fixed-point iteration on its nonlinear terms::

        (K - u0^2 M_ss) q_{n+1} = u0 M_sr v + Q_V(q_n) + Q_F(q_n) + Q_H(F)(q_n) + Q_G + Q_AS

    (qd = 0). Returns (q_s, converged). No static solution exists beyond a divergence speed;
    then the iteration does not converge and the caller gets NaN derivatives.
    """
    n2 = 2 * c.N
    zero = np.zeros(n2)
    q = np.zeros(n2)
    u0 = v_cv[0]
    pot = c.enabled[T_POT]
    Klin = c.K - pot * u0 * u0 * c.M_ss
    rows = np.zeros((N_ROWS, 6 + n2))
    Qfix = np.zeros(n2)
    if c.enabled[T_GRAV] != 0.0:
        Qfix += gravity(g_hat, zero, c.inert)[6:]
    if c.enabled[T_BUOY] != 0.0:
        Qfix += buoyancy(g_hat, zero, c.buoy)[6:]
    e, am, visc, fin = c.enabled, c.am, c.visc, c.fin
    for _ in range(c.qs_maxiter):
        rows[:] = 0.0
        _aero_terms(rows, v_cv, v_st, v_f, omega, q, zero, e, am, visc, fin)
        Q = Qfix.copy()
        for t in (T_POT, T_VISC, T_FINS, T_HF):
            Q += rows[t, 6:]
        Q -= pot * u0 * u0 * (c.M_ss @ q)
        q_new = np.linalg.solve(Klin, Q)
        dq = np.sqrt(np.sum((q_new - q) ** 2))
        q = q_new
        if dq <= c.qs_tol * (1.0 + np.sqrt(q @ q)):
            return q, True
    return q, False


@njit(cache=True, inline="always")
def term_forces(x, u, wind_e, c):
    """Every term's [F, M, Q] at state x, (10, 6+2N): rows in the order of constants.TERMS,
    then the inertial term. Also returns the elastic coordinates the aerodynamic terms used
    (q itself, zeros for rigid, q_s for quasi_static) and whether q_s converged."""
    N = c.N
    n2 = 2 * N
    out = np.zeros((N_ROWS, 6 + n2))
    R = dcm_body_to_ned(x[3:7])
    g_hat = R[2, :].copy()              # R^T [0, 0, 1]
    v0 = x[7:10]
    omega = x[10:13]
    zero = np.zeros(n2)
    if c.variant == 0:
        q = x[13:13 + n2]
        qd = x[13 + n2:13 + 2 * n2]
    else:
        q = zero
        qd = zero
    v_cv, v_st, v_f = _air_relative(v0, R, wind_e, c.xv.shape[0], c.nF.shape[0])
    ok = True
    q_aero = q
    if c.variant == 2:
        q_aero, ok = quasi_static_q(v_cv, v_st, v_f, omega, g_hat, c)
    e = c.enabled
    if e[T_GRAV] != 0.0:
        out[T_GRAV] = gravity(g_hat, q, c.inert)
    if e[T_BUOY] != 0.0:
        out[T_BUOY] = buoyancy(g_hat, q, c.buoy)
    if e[T_THRUST] != 0.0:
        out[T_THRUST] = thrust(u, q, c.thr)
    q0s, vdf = _aero_terms(out, v_cv, v_st, v_f, omega, q_aero, qd, e, c.am, c.visc, c.fin)
    if e[T_CTRL] != 0.0:
        if c.variant == 2:
            # q0 at each fin from its local velocity (Eq. 11) with the rigid-body q = 0
            q0s, _, vdf = fin_incidence(v_f, omega, q, qd, c.fin)
        out[T_CTRL] = controls(u, q0s, vdf, q, c.fin)
    out[T_INERTIAL] = inertial(v0, omega, q, qd, c.inert)
    return out, q_aero, ok


@njit(cache=True, inline="always")
def solve_spd(A, b):
    """Solve A x = b for a symmetric positive-definite A (Cholesky, in a copy; the mass matrix
    M_sys + M_AT is SPD: it is the kinetic-energy matrix). Falls back to LU if A is not SPD."""
    n = b.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if s <= 0.0:
            return np.linalg.solve(A, b)
        d = np.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, n):
            t = A[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / d
    y = np.empty(n)
    for i in range(n):
        t = b[i]
        for k in range(i):
            t -= L[i, k] * y[k]
        y[i] = t / L[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        t = y[i]
        for k in range(i + 1, n):
            t -= L[k, i] * x[k]
        x[i] = t / L[i, i]
    return x


@njit(cache=True)
def derivatives(x, u, gen, wind_e, c):
    """x_dot of the state layout in :mod:`state` (Eq. 3 and the kinematics)."""
    N = c.N
    n2 = 2 * N
    n = 6 + n2
    rows, q_aero, ok = term_forces(x, u, wind_e, c)
    xd = np.zeros(x.shape[0])
    if not ok:
        xd[:] = np.nan
        return xd
    rhs = gen.copy()
    for t in range(N_ROWS):
        rhs += rows[t]
    R = dcm_body_to_ned(x[3:7])
    v0 = x[7:10]
    omega = x[10:13]
    ### Kinematics
    xd[0:3] = mv(R, v0)
    q0, q1, q2, q3 = x[3], x[4], x[5], x[6]
    p, qq, r = omega[0], omega[1], omega[2]
    xd[3] = 0.5 * (-q1 * p - q2 * qq - q3 * r)
    xd[4] = 0.5 * (q0 * p + q2 * r - q3 * qq)
    xd[5] = 0.5 * (q0 * qq + q3 * p - q1 * r)
    xd[6] = 0.5 * (q0 * r + q1 * qq - q2 * p)
    ### Dynamics
    if c.variant == 0:
        q = x[13:13 + n2]
        rhs[6:] -= mv(c.K, q)
        M = system_mass_matrix(q, c.inert)
        if c.enabled[T_POT] != 0.0:
            M += added_mass_matrix(q, c.am)
        acc = solve_spd(M, rhs)
        xd[7:13] = acc[0:6]
        xd[13:13 + n2] = x[13 + n2:13 + 2 * n2]
        xd[13 + n2:13 + 2 * n2] = acc[6:n]
    else:
        M = system_mass_matrix(np.zeros(n2), c.inert)[0:6, 0:6]
        if c.enabled[T_POT] != 0.0:
            M += added_mass_matrix(q_aero, c.am)[0:6, 0:6]
        xd[7:13] = solve_spd(M, rhs[0:6])
    return xd


@njit(cache=True)
def derivatives_batch(X, U, GEN, WIND, c):
    """derivatives() for B airships at once: X (B, n), U (B, n_u), GEN (B, 6+2N),
    WIND (B, n_wind, 3). A serial loop in one compiled call: numba's parallel loops cannot
    take the grouped constants (nested tuples of arrays) as arguments."""
    out = np.empty_like(X)
    for b in range(X.shape[0]):
        out[b] = derivatives(X[b], U[b], GEN[b], WIND[b], c)
    return out
