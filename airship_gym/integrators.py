"""Fixed-step classical Runge-Kutta (RK4); knows nothing about airships.

``rk4_step(f, x, dt, *args)`` is the generic form: any ``f(x, *args) -> x_dot``. The simulator
runs the same tableau inside one compiled call per control step (``sim._substeps``), because
numba cannot cache a kernel that receives the right-hand side as an argument (measured: it
recompiles in every process); both use :func:`rk4_combine` for the final combination.
"""

from __future__ import annotations

from numba import njit

__all__ = ["rk4_step", "rk4_combine"]


@njit(cache=True)
def rk4_combine(x, k1, k2, k3, k4, dt):
    """x + dt/6 (k1 + 2 k2 + 2 k3 + k4)."""
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def rk4_step(f, x, dt, *args):
    """One classical RK4 step of dx/dt = f(x, *args) (args held constant over the step)."""
    k1 = f(x, *args)
    k2 = f(x + 0.5 * dt * k1, *args)
    k3 = f(x + 0.5 * dt * k2, *args)
    k4 = f(x + dt * k3, *args)
    return rk4_combine(x, k1, k2, k3, k4, dt)
