"""Small compiled helpers: cross products, rotations, small matrix-vector products.

The local velocity of Eq. (11) is written out in scalars where it is used (hull_viscous,
fins.fin_incidence), to avoid temporaries in the hot loops."""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["cross", "dcm_body_to_ned", "mv", "dot"]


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
