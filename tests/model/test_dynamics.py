"""Equations of motion: rest, conservation, variants, RK4 order, batching, bad input."""

import numpy as np
import pytest

from airship_gym.analysis.trim import static_deformation, trim_generalised, trim_level
from airship_gym.model.constants import TERMS, build
from airship_gym.model.dynamics import (
    derivatives,
    system_mass_matrix,
    term_forces,
)
from airship_gym.model.forces.potential_flow import added_mass_matrix
from airship_gym.model.state import StateLayout
from airship_gym.sim import SimulationError, Simulator

ALL_OFF = {t: False for t in TERMS}


@pytest.fixture(scope="module")
def flex(sky_flex):
    return sky_flex


@pytest.fixture(scope="module")
def rigid(sky_rigid):
    return sky_rigid


def test_rest_with_aerodynamics_off(flex):
    """Neutrally buoyant, no aerodynamics: at the attitude that puts the c.g. under the c.v.
    (tan theta = -x_G / z_G; x_G is -0.8 mm in the fitted file), and with the static deformation
    that buoyancy against gravity causes, the airship stays at rest."""
    c = flex._replace(enabled=np.array([1.0 if t in ("gravity", "buoyancy") else 0.0
                                        for t in TERMS]))
    # the file is neutral to 0.2 ppm (masses rounded to 0.1 kg); make it exact
    c = c.replace(V=c.m / c.rho)
    sim = Simulator(c)
    x_G, z_G = c.S0[0] / c.m, c.S0[2] / c.m
    x = sim.layout.state()
    for _ in range(3):  # the deformed c.v. moves by u_V = sum q_i I_AS,i: (r_G - u_V) || g
        q = static_deformation(sim, x)
        u_V = q @ c.I_AS
        x = sim.layout.state(euler=(0.0, np.arctan2(-(x_G - u_V[0]), z_G - u_V[2]), 0.0), q=q)
    u = np.zeros(sim.layout.n_u)
    np.testing.assert_allclose(sim.derivatives(x, u), 0.0, atol=1e-9)
    x1 = x.copy()
    for _ in range(600):
        x1 = sim.step(x1, u)
    np.testing.assert_allclose(x1, x, atol=1e-9)


def _energy_momentum(c, x):
    lay = StateLayout(c.N, c.rT.shape[0])
    q = x[lay.q]
    w = np.concatenate([x[7:13], x[lay.qd]])
    M = system_mass_matrix(q, c.pk)
    T = 0.5 * w @ M @ w + 0.5 * q @ c.K @ q
    P_b = (M @ w)[0:3]
    q0, q1, q2, q3 = x[3:7]
    R = np.array([[1 - 2 * (q2 * q2 + q3 * q3), 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
                  [2 * (q1 * q2 + q0 * q3), 1 - 2 * (q1 * q1 + q3 * q3), 2 * (q2 * q3 - q0 * q1)],
                  [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), 1 - 2 * (q1 * q1 + q2 * q2)]])
    return T, R @ P_b


def test_inertial_terms_conserve_energy_and_momentum(flex):
    """With every external force off, T + 1/2 q^T K q and the inertial momentum are constant:
    M_sys, F_I, M_I and Q_I are consistent (the derivation in dynamics.py)."""
    c = flex.replace(enabled=np.zeros(len(TERMS)))
    sim = Simulator(c, dt=0.002, control_dt=0.1)
    rng = np.random.default_rng(0)
    x = sim.layout.state(euler=(0.3, -0.2, 1.0), v_b=(3.0, -1.0, 0.5),
                         omega_b=(0.2, -0.15, 0.1), q=rng.normal(0, 0.05, 4),
                         qd=rng.normal(0, 0.5, 4))
    E0, P0 = _energy_momentum(c, x)
    u = np.zeros(sim.layout.n_u)
    for _ in range(50):
        x = sim.step(x, u)
    E1, P1 = _energy_momentum(c, x)
    assert pytest.approx(E0, rel=1e-7) == E1
    np.testing.assert_allclose(P1, P0, rtol=0, atol=1e-7 * np.abs(P0).max())


def test_rigid_equals_flexible_with_elastic_coordinates_held_at_zero(flex, rigid):
    sim = Simulator(flex)
    lay = sim.layout
    x = lay.state(euler=(0.05, 0.1, 0.3), v_b=(25.0, 1.0, 1.5), omega_b=(0.02, -0.03, 0.04))
    u = np.array([0.1, -0.05, 2000.0, 2100.0, 0.1, 0.0])
    wind = np.zeros((sim.n_wind, 3))
    rows_f, _, _ = term_forces(x, u, wind, flex.pk)
    rows_r, _, _ = term_forces(x, u, wind, rigid.pk)
    np.testing.assert_allclose(rows_f, rows_r, rtol=1e-12, atol=1e-9)
    M = (system_mass_matrix(np.zeros(4), flex.pk)
         + added_mass_matrix(np.zeros(4), flex.pk))[:6, :6]
    acc_held = np.linalg.solve(M, rows_f.sum(0)[:6])
    acc_rigid = derivatives(x, u, np.zeros(10), wind, rigid.pk)[7:13]
    np.testing.assert_allclose(acc_rigid, acc_held, rtol=1e-10, atol=1e-12)


def _elevator_run(sim, seconds, de=0.17453292519943295):  # 10 deg
    tr = trim_generalised(sim, 30.0)
    x, u = tr.x.copy(), tr.u.copy()
    u[0] = de
    out = []
    for _ in range(int(round(seconds / sim.control_dt))):
        x = sim.step(x, u, gen=tr.gen)
        out.append(x.copy())
    return np.array(out)


def test_rk4_error_falls_16x_when_dt_halves(flex):
    runs = {dt: _elevator_run(Simulator(flex, dt=dt, control_dt=0.04), 2.0)
            for dt in (0.01, 0.005, 0.0025 / 2)}
    ref = runs[0.0025 / 2]
    e1 = np.abs(runs[0.01] - ref).max()
    e2 = np.abs(runs[0.005] - ref).max()
    # with the reference at dt/8 the exact ratio for a 4th-order method is (1 - 1/4096)/(1/16
    # - 1/4096) = 16.1; accept 12-20
    assert 12.0 < e1 / e2 < 20.0, (e1, e2)


def test_batch_equals_single(flex):
    sim = Simulator(flex)
    lay = sim.layout
    rng = np.random.default_rng(1)
    X = np.stack([lay.state(euler=rng.normal(0, 0.1, 3), v_b=(20 + 5 * rng.random(), 0, 1),
                            q=rng.normal(0, 0.1, 4)) for _ in range(5)])
    U = np.tile(np.array([0.1, 0.05, 2000.0, 2000.0, 0.0, 0.0]), (5, 1))
    XB = sim.step_batch(X, U)
    for b in range(5):
        np.testing.assert_allclose(XB[b], sim.step(X[b], U[b]), rtol=1e-13, atol=1e-13)


def test_flexible_approaches_rigid_as_ET_grows():
    rig = _elevator_run(Simulator(build("skyship500", "rigid"), control_dt=0.05), 5.0)
    diffs = []
    for scale in (1.0, 100.0, 1e4):
        c = build("skyship500", "flexible", envelope_ET=433440.0 * scale)
        dt = min(0.01, 1.0 / Simulator(c, dt=1e-5).omega_max)
        dt = 0.05 / np.ceil(0.05 / dt)
        run = _elevator_run(Simulator(c, dt=dt, control_dt=0.05), 5.0)
        diffs.append(np.abs(run[:, 7:13] - rig[:, 7:13]).max())
    assert diffs[0] > diffs[1] > diffs[2], diffs
    assert diffs[2] < 0.02 * diffs[0]


def test_trims_have_small_residuals(flex):
    sim = Simulator(flex)
    t = trim_level(sim, 30.0)
    assert t.residual < 1e-7
    assert abs(t.info["delta_E_deg"]) < 5 and t.info["thrust_N"] > 0
    g = trim_generalised(sim, 30.0)
    assert g.residual < 1e-8


def test_bad_inputs_get_clear_errors(flex):
    sim = Simulator(flex)
    x = sim.layout.state(v_b=(30, 0, 0))
    u = np.zeros(sim.layout.n_u)
    bad = x.copy()
    bad[8] = np.nan
    with pytest.raises(SimulationError, match="state has a non-finite value: v = nan"):
        sim.step(bad, u)
    bu = u.copy()
    bu[0] = np.inf
    with pytest.raises(SimulationError, match="input has a non-finite value: delta_E = inf"):
        sim.step(x, bu)
    with pytest.raises(SimulationError, match=r"state must have shape \(21,\)"):
        sim.step(x[:5], u)
    with pytest.raises(SimulationError, match="too large for the stiffest in-air bending mode"):
        Simulator(flex, dt=0.1)
    with pytest.raises(SimulationError, match="not a whole number"):
        Simulator(flex, dt=0.01, control_dt=0.015)
    with pytest.raises(ValueError, match="unknown force terms"):
        build("skyship500", terms={"gravty": False})


def test_term_rows_follow_TERMS():
    """dynamics' T_* row numbers (frozen into the compiled code) are constants.TERMS' order,
    then the inertial row; term_forces has one row each."""
    from airship_gym.model import dynamics
    from airship_gym.model.constants import TERMS

    names = {"gravity": "T_GRAV", "buoyancy": "T_BUOY", "thrust": "T_THRUST",
             "potential": "T_POT", "viscous": "T_VISC", "fins": "T_FINS", "hull_fins": "T_HF",
             "axial": "T_AXIAL", "controls": "T_CTRL", "gust": "T_GUST"}
    assert list(names) == list(TERMS)
    for i, t in enumerate(TERMS):
        assert getattr(dynamics, names[t]) == i, t
    rows = (dynamics.T_INERTIAL, dynamics.N_ROWS)
    assert rows == (len(TERMS), len(TERMS) + 1)


def test_packed_buffer_layout(flex):
    """The generated slot constants (model/accessors.py) point at the right numbers in c.pk,
    in the order of the layout table, and every array has its row's shape."""
    from airship_gym.model import accessors, layout, packed

    fields = flex._asdict() | {"n_v": flex.xv.shape[0], "n_f": flex.nF.shape[0],
                               "n_t": flex.rT.shape[0], "n_g": flex.xg.shape[0]}
    fields["vtab"] = packed.viscous_table(fields)
    fields["gtab"] = packed.gust_table(fields)
    dims = {k: int(fields[k]) for k in ("N", "n_v", "n_f", "n_t", "n_g")} | {"n_terms": 10}
    for i, row in enumerate(layout.SCALARS):
        assert getattr(accessors, row.slot) == i, row.name
        assert flex.pk[i] == float(fields[row.name]), row.name
    n_s = len(layout.SCALARS)
    for j, row in enumerate(layout.ARRAYS):
        slot = getattr(accessors, row.slot)
        assert slot == n_s + j, row.name
        assert np.shape(fields[row.name]) == layout.shape_of(row, dims), row.name
        arr = np.asarray(fields[row.name], dtype=float).ravel()
        off = int(flex.pk[slot])
        np.testing.assert_array_equal(flex.pk[off:off + arr.size], arr, err_msg=row.name)
    assert off + arr.size == flex.pk.size


def test_packing_refuses_non_finite_and_stale_constants(flex):
    with pytest.raises(ValueError, match="not finite: V"):
        flex.replace(V=float("nan"))
    with pytest.raises(SimulationError, match="use constants.replace"):
        Simulator(flex._replace(V=2.0 * flex.V))
