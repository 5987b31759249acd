"""Small compiled helpers: cross products, rotations, the local velocity of Eq. (11)."""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["cross", "dcm_body_to_ned", "local_velocity", "displacement"]


@njit(cache=True, inline="always")
def cross(a, b):
    """a x b for 3-vectors."""
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@njit(cache=True, inline="always")
def dcm_body_to_ned(qt):
    """Rotation matrix R (3, 3) with v_ned = R v_body, from a unit quaternion (scalar first)."""
    q0, q1, q2, q3 = qt[0], qt[1], qt[2], qt[3]
    R = np.empty((3, 3))
    R[0, 0] = 1 - 2 * (q2 * q2 + q3 * q3)
    R[0, 1] = 2 * (q1 * q2 - q0 * q3)
    R[0, 2] = 2 * (q1 * q3 + q0 * q2)
    R[1, 0] = 2 * (q1 * q2 + q0 * q3)
    R[1, 1] = 1 - 2 * (q1 * q1 + q3 * q3)
    R[1, 2] = 2 * (q2 * q3 - q0 * q1)
    R[2, 0] = 2 * (q1 * q3 - q0 * q2)
    R[2, 1] = 2 * (q2 * q3 + q0 * q1)
    R[2, 2] = 1 - 2 * (q1 * q1 + q2 * q2)
    return R


@njit(cache=True, inline="always")
def displacement(psi, q, d, N):
    """u = sum_i q_i Psi_i at one station with scalar shapes psi (N,), (3,)."""
    u = np.zeros(3)
    for i in range(2 * N):
        u += q[i] * psi[i % N] * d[i]
    return u


@njit(cache=True, inline="always")
def local_velocity(v_rel, omega, r, psi, dpsi, q, qd, d, N):
    """Eq. (11): v_d = v0 + omega x r + sum qd_i Psi_i - u0 sum q_i Psi'_i, (3,).

    ``v_rel`` is the body velocity relative to the local air (wind already removed), ``r`` the
    point on the undeformed body, ``psi``/``dpsi`` the scalar shapes and slopes (d/dx) there.
    The slope term uses the instantaneous relative forward speed u0 (paper-notes.md).
    """
    v = v_rel + cross(omega, r)
    u0 = v_rel[0]
    for i in range(2 * N):
        v += (qd[i] * psi[i % N] - u0 * q[i] * dpsi[i % N]) * d[i]
    return v


@njit(cache=True, inline="always")
def mv(A, x):
    """A @ x by explicit loops (numba's @ calls BLAS, slow for the tiny matrices here)."""
    n, m = A.shape
    out = np.zeros(n)
    for i in range(n):
        s = 0.0
        for j in range(m):
            s += A[i, j] * x[j]
        out[i] = s
    return out


@njit(cache=True, inline="always")
def dot(a, b):
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * b[i]
    return s
