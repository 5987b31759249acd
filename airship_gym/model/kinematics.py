"""Small compiled helpers: the body-to-NED rotation and adding a term's force and moment.

The local velocity of Eq. (11) is written out in scalars where it is used (hull_viscous,
fins.fin_incidence), to avoid temporaries in the hot loops."""

from __future__ import annotations

import numpy as np

from airship_gym._jit import njit

__all__ = ["dcm_body_to_ned", "dcm_into", "add_wrench"]


@njit(cache=True, inline="always")
def dcm_body_to_ned(qt):
    """Rotation matrix R (3, 3) with v_ned = R v_body, from a unit quaternion (scalar first)."""
    R = np.empty((3, 3))
    dcm_into(R, qt)
    return R


@njit(cache=True, inline="always")
def dcm_into(R, qt):
    """:func:`dcm_body_to_ned` into a given (3, 3) array."""
    q0, q1, q2, q3 = qt[0], qt[1], qt[2], qt[3]
    R[0, 0] = 1 - 2 * (q2 * q2 + q3 * q3)
    R[0, 1] = 2 * (q1 * q2 - q0 * q3)
    R[0, 2] = 2 * (q1 * q3 + q0 * q2)
    R[1, 0] = 2 * (q1 * q2 + q0 * q3)
    R[1, 1] = 1 - 2 * (q1 * q1 + q3 * q3)
    R[1, 2] = 2 * (q2 * q3 - q0 * q1)
    R[2, 0] = 2 * (q1 * q3 - q0 * q2)
    R[2, 1] = 2 * (q2 * q3 + q0 * q1)
    R[2, 2] = 1 - 2 * (q1 * q1 + q2 * q2)


@njit(cache=True, inline="always")
def add_wrench(out, row, Fx, Fy, Fz, Mx, My, Mz):
    """out[row, 0:6] += (F, M): the body-frame force and moment of one term."""
    out[row, 0] += Fx
    out[row, 1] += Fy
    out[row, 2] += Fz
    out[row, 3] += Mx
    out[row, 4] += My
    out[row, 5] += Mz
