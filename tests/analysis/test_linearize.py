"""Linearisation (Sec. IV.D): exactness on linear systems, directional-derivative check, step
independence, the analytic hover pendulum modes, plane separation and python-control export."""

import numpy as np
import pytest

from airship_gym.analysis.linearize import jacobians, linearize
from airship_gym.analysis.trim import trim_generalised
from airship_gym.model.dynamics import system_mass_matrix
from airship_gym.model.forces.potential_flow import added_mass_matrix
from airship_gym.sim import Simulator


@pytest.fixture(scope="module")
def flex_sim(sky_flex):
    return Simulator(sky_flex)


@pytest.fixture(scope="module")
def rigid_sim(sky_rigid):
    return Simulator(sky_rigid)


def test_jacobians_of_a_linear_system_are_exact():
    rng = np.random.default_rng(1)
    A, B = rng.normal(size=(5, 5)), rng.normal(size=(5, 2))
    x0, u0 = rng.normal(size=5), rng.normal(size=2)
    A1, B1 = jacobians(lambda x, u: A @ x + B @ u, x0, u0, np.full(5, 1e-3), np.full(2, 0.1))
    np.testing.assert_allclose(A1, A, rtol=0, atol=1e-12)
    np.testing.assert_allclose(B1, B, rtol=0, atol=1e-12)


def test_linearisation_independent_of_step_and_matches_directional_derivative(flex_sim):
    tr = trim_generalised(flex_sim, 30.0)
    lins = {h: linearize(flex_sim, tr, rel_step=h) for h in (1e-4, 1e-5, 1e-6)}
    A = lins[1e-5].A
    scale = np.abs(A).max()
    for h in (1e-4, 1e-6):   # a factor 100 in step: the same matrix to 1e-6 of its size
        np.testing.assert_allclose(lins[h].A, A, rtol=0, atol=1e-6 * scale)
        np.testing.assert_allclose(lins[h].B, lins[1e-5].B, rtol=0,
                                   atol=1e-6 * np.abs(lins[1e-5].B).max())
    # directional derivative of the nonlinear model along random directions
    from airship_gym.analysis.linearize import _StabilityRHS

    rhs = _StabilityRHS(flex_sim, tr)
    xi0 = np.zeros(A.shape[0])
    xi0[2:8] = tr.x[7:13]
    xi0[8:] = tr.x[13:21]
    rng = np.random.default_rng(2)
    for _ in range(3):
        d = rng.normal(size=xi0.size)
        eps = 1e-4
        dd = (rhs(xi0 + eps * d, tr.u) - rhs(xi0 - eps * d, tr.u)) / (2 * eps)
        np.testing.assert_allclose(dd, A @ d, rtol=0, atol=1e-6 * np.abs(A @ d).max())


def test_planes_decouple_in_level_flight(flex_sim):
    lin = linearize(flex_sim, trim_generalised(flex_sim, 30.0))
    assert lin.plane_coupling() < 1e-10
    lon, lat = lin.plane("longitudinal"), lin.plane("lateral")
    assert lon.states == ["theta", "u", "w", "q", "q3", "q4", "q3_dot", "q4_dot"]
    assert lat.states == ["phi", "v", "p", "r", "q1", "q2", "q1_dot", "q2_dot"]
    assert "delta_E" in lon.inputs and lat.inputs == ["delta_R"]
    ev = np.sort_complex(np.concatenate([lon.eigenvalues(), lat.eigenvalues()]))
    np.testing.assert_allclose(ev, np.sort_complex(lin.eigenvalues()), atol=1e-9)


def test_rigid_hover_pendulum_modes_are_analytic(rigid_sim):
    """At hover, neutrally buoyant, the only restoring moments are m g r_G x g_hat, so the
    pitch and roll pendulum frequencies are omega^2 = m g z_G [M^-1]_qq and
    m g (z_G [M^-1]_pp - x_G [M^-1]_pr) with M = M_sys + M_AT (6x6); the rest are zero."""
    c = rigid_sim.c
    lin = linearize(rigid_sim, trim_generalised(rigid_sim, 0.0))
    Minv = np.linalg.inv((system_mass_matrix(np.zeros(4), c.pk)
                          + added_mass_matrix(np.zeros(4), c.pk))[:6, :6])
    x_G, z_G = c.S0[0] / c.m, c.S0[2] / c.m
    w_pitch = np.sqrt(c.m * c.g * z_G * Minv[4, 4])
    w_roll = np.sqrt(c.m * c.g * (z_G * Minv[3, 3] - x_G * Minv[3, 5]))
    lon = np.sort(np.abs(lin.plane("longitudinal").eigenvalues().imag))
    lat = np.sort(np.abs(lin.plane("lateral").eigenvalues().imag))
    np.testing.assert_allclose(lon[-2:], w_pitch, rtol=1e-6)
    np.testing.assert_allclose(lat[-2:], w_roll, rtol=1e-6)
    # no damping at hover: the drag laws u|u| have zero slope at rest, but a central difference
    # of step h gives h times their coefficient (h = 1e-5 m/s): real parts of order 1e-5
    assert np.abs(lin.eigenvalues().real).max() < 1e-4
    np.testing.assert_allclose(lon[:2], 0.0, atol=1e-8)      # surge and heave: neutral


def test_statespace_export(rigid_sim):
    control = pytest.importorskip("control")
    lin = linearize(rigid_sim, trim_generalised(rigid_sim, 30.0))
    ss = lin.to_statespace()
    assert ss.state_labels == lin.states and ss.input_labels == lin.inputs
    assert ss.output_labels == lin.outputs
    np.testing.assert_allclose(np.sort_complex(control.poles(ss)),
                               np.sort_complex(lin.eigenvalues()), atol=1e-9)


def test_linearisation_about_a_physical_trim_uses_its_attitude(flex_sim):
    """About trim_level (theta != 0) the stability state starts at the trim's Euler angles,
    so the right-hand side vanishes there: the model is linearised about the equilibrium."""
    from airship_gym.analysis.linearize import _StabilityRHS
    from airship_gym.analysis.trim import trim_level

    tr = trim_level(flex_sim, 30.0)
    lin = linearize(flex_sim, tr)
    rhs = _StabilityRHS(flex_sim, tr)
    assert abs(rhs.euler0[1]) > 1e-3                  # the trim is pitched
    xi0 = np.concatenate([rhs.euler0[:2], tr.x[7:13], tr.x[13:21]])
    np.testing.assert_allclose(rhs(xi0, tr.u), 0.0, atol=1e-6)
    assert lin.plane_coupling() < 1e-10
