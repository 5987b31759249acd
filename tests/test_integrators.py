"""The in-place RK4 stage helpers equal the array form bit for bit, and the simulator's
compiled control step equals rk4_step over the same right-hand side."""

import numpy as np
import pytest
from numba import njit

from airship_gym.analysis.trim import trim_generalised
from airship_gym.integrators import rk4_accumulate, rk4_combine, rk4_finish, rk4_stage, rk4_step
from airship_gym.sim import Simulator


@pytest.fixture(scope="module")
def flex_sim(sky_flex):
    sim = Simulator(sky_flex)
    tr = trim_generalised(sim, 30.0)
    u = tr.u.copy()
    u[0] = np.deg2rad(10.0)      # the paper's case 1 step: every state moves
    return sim, tr.x, u, tr.gen


@njit
def _inplace_step(f_x, x, dt):
    # the tableau as sim._substeps runs it, on a fixed set of stage slopes
    acc = np.empty_like(x)
    xt = np.empty_like(x)
    rk4_accumulate(acc, f_x[0], 0.0)
    rk4_stage(xt, x, f_x[0], 0.5 * dt)
    rk4_accumulate(acc, f_x[1], 2.0)
    rk4_accumulate(acc, f_x[2], 2.0)
    rk4_accumulate(acc, f_x[3], 1.0)
    out = x.copy()
    rk4_finish(out, acc, dt)
    return out, xt


def test_inplace_helpers_equal_rk4_combine_bit_for_bit():
    rng = np.random.default_rng(3)
    x = rng.normal(size=17) * 10.0
    k = rng.normal(size=(4, 17)) * 1e3
    dt = 0.0137
    got, stage = _inplace_step(k, x, dt)
    assert np.array_equal(got, rk4_combine(x, k[0], k[1], k[2], k[3], dt))
    assert np.array_equal(stage, x + 0.5 * dt * k[0])


def test_simulator_step_equals_generic_rk4(flex_sim):
    sim, x0, u, gen = flex_sim
    ref = x0.copy()
    for _ in range(sim.substeps):
        ref = rk4_step(lambda x: sim.derivatives(x, u, gen), ref, sim.dt)
        ref[3:7] /= np.linalg.norm(ref[3:7])
    got = sim.step(x0, u, gen=gen)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
