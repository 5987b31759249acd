"""Fixed-step classical Runge-Kutta (RK4); knows nothing about airships.

``rk4_step(f, x, dt, *args)`` is the generic form: any ``f(x, *args) -> x_dot``. The simulator
runs the same tableau inside one compiled call per control step (``sim._substeps``), because
numba cannot cache a kernel that receives the right-hand side as an argument (measured: it
recompiles in every process). The compiled form uses the in-place stage helpers below, which
allocate nothing and give the same floating-point operations, in the same order, as
:func:`rk4_combine` (``tests/test_integrators.py`` checks the two bit for bit).
"""

from __future__ import annotations

from airship_gym._jit import njit

__all__ = ["rk4_step", "rk4_combine", "rk4_stage", "rk4_accumulate", "rk4_finish"]


@njit(cache=True)
def rk4_combine(x, k1, k2, k3, k4, dt):
    """x + dt/6 (k1 + 2 k2 + 2 k3 + k4)."""
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


@njit(cache=True, inline="always")
def rk4_stage(out, x, k, h):
    """out = x + h k (the argument of the next stage), in place."""
    for i in range(x.shape[0]):
        out[i] = x[i] + h * k[i]


@njit(cache=True, inline="always")
def rk4_accumulate(acc, k, w):
    """acc = k (w = 0) or acc += w k: the weighted stage sum k1 + 2 k2 + 2 k3 + k4."""
    if w == 0.0:
        for i in range(k.shape[0]):
            acc[i] = k[i]
    else:
        for i in range(k.shape[0]):
            acc[i] += w * k[i]


@njit(cache=True, inline="always")
def rk4_finish(x, acc, dt):
    """x += dt/6 acc, in place."""
    h = dt / 6.0
    for i in range(x.shape[0]):
        x[i] = x[i] + h * acc[i]


def rk4_step(f, x, dt, *args):
    """One classical RK4 step of dx/dt = f(x, *args) (args held constant over the step)."""
    k1 = f(x, *args)
    k2 = f(x + 0.5 * dt * k1, *args)
    k3 = f(x + 0.5 * dt * k2, *args)
    k4 = f(x + dt * k3, *args)
    return rk4_combine(x, k1, k2, k3, k4, dt)
