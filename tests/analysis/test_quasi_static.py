"""Quasi-static model (Sec. V.C, Eqs. 33-34): the implicit-function linearisation against the
Newton route, the readings of Sec. V.C against a Python Newton route and against each other,
and q_s against the flexible model's static equilibrium."""

import numpy as np
import pytest

from airship_gym.analysis.linearize import default_steps, linearize
from airship_gym.analysis.quasi_static import (
    READINGS,
    QSReading,
    QuasiStaticPoint,
    condense,
    implicit_jacobians,
    slow_jacobians,
    static_deformation_qs,
)
from airship_gym.analysis.stability import stability_sweep
from airship_gym.analysis.trim import trim_generalised
from airship_gym.model.accessors import VARIANT
from airship_gym.model.dynamics import n_wind_points, term_forces
from airship_gym.sim import Simulator

# rows of term_forces
T_GRAV, T_BUOY, T_THRUST, T_POT, T_VISC, T_FINS, T_HF = range(7)


@pytest.fixture(scope="module")
def qs_sim(built):
    return Simulator(built(variant="quasi_static"))


def _steps(tr):
    xi0 = np.r_[0.0, 0.0, tr.x[7:13]]
    return default_steps(xi0, np.asarray(tr.u, dtype=float), 1e-5)


@pytest.mark.parametrize("speed", [30.0, 80.0, 110.0])
def test_implicit_route_equals_the_newton_route(qs_sim, speed):
    # measured: 3e-11 of max |A| (the central-difference error of the Newton route)
    tr = trim_generalised(qs_sim, speed)
    new, old = linearize(qs_sim, tr), linearize(qs_sim, tr, qs_method="newton")
    assert new.states == old.states and new.outputs == old.outputs
    np.testing.assert_allclose(new.A, old.A, rtol=0, atol=1e-8 * np.abs(old.A).max())
    np.testing.assert_allclose(new.B, old.B, rtol=0, atol=1e-8 * np.abs(old.B).max())
    np.testing.assert_allclose(new.C, old.C, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(new.D, old.D)


IMPLICIT = [n for n, r in READINGS.items() if not r.condensed]


@pytest.mark.parametrize("name", IMPLICIT)
def test_every_reading_matches_central_differences_of_its_newton_solved_model(qs_sim, name):
    tr = trim_generalised(qs_sim, 80.0)
    h_x, h_u = _steps(tr)
    A1, B1, _ = implicit_jacobians(qs_sim, tr, READINGS[name], h_x, h_u)
    A2, B2 = slow_jacobians(qs_sim, tr, name, h_x, h_u)
    np.testing.assert_allclose(A1, A2, rtol=0, atol=1e-8 * np.abs(A2).max())
    np.testing.assert_allclose(B1, B2, rtol=0, atol=1e-8 * np.abs(B2).max())


def test_q_s_is_the_flexible_models_static_equilibrium_at_the_trim(qs_sim, sky_flex):
    tr = trim_generalised(qs_sim, 80.0)
    q_s = static_deformation_qs(qs_sim, tr)                  # compiled Newton (Eq. 34)
    pt = QuasiStaticPoint(qs_sim, tr, QSReading())
    xi0 = np.r_[0.0, 0.0, tr.x[7:13]]
    q_py, _ = pt.solve_q(xi0, tr.u)                          # Python Newton
    np.testing.assert_allclose(q_py, q_s, rtol=0, atol=1e-10)
    assert np.abs(q_s).max() > 0.1
    # the flexible model at q = q_s, qd = 0, zero rates and inputs: K q = sum of every
    # generalised force (no generalised trim input)
    flex = sky_flex
    x = tr.x.copy()
    x[qs_sim.layout.q] = q_s
    x[qs_sim.layout.qd] = 0.0
    calm = np.zeros((n_wind_points(flex), 3))
    rows = term_forces(x, tr.u, calm, flex.pk)[0]
    resid = flex.K @ q_s - rows.sum(axis=0)[6:]
    assert np.abs(resid).max() < 1e-9 * np.abs(flex.K @ q_s).max()


def test_eq34_as_printed_is_a_direct_linear_solve(qs_sim):
    c = qs_sim.c
    tr = trim_generalised(qs_sim, 80.0)
    q_lin = static_deformation_qs(qs_sim, tr, "eq34_linear")
    # K q = u0^2 M_ss q + u0 M_sr v + Q_V + Q_F + Q_H(F) + Q_G + Q_AS, all but M_ss q at q = 0
    pk = c.pk.copy()
    pk[VARIANT] = 1.0                 # the rigid variant: every term at q = 0
    rows0 = term_forces(tr.x, tr.u, np.zeros((n_wind_points(c), 3)), pk)[0]
    Q = rows0[[T_GRAV, T_BUOY, T_POT, T_VISC, T_FINS, T_HF], 6:].sum(axis=0)
    u0 = tr.x[7]
    np.testing.assert_allclose(q_lin, np.linalg.solve(c.K - u0 ** 2 * c.M_ss, Q), rtol=0,
                               atol=1e-10)
    q_c = static_deformation_qs(qs_sim, tr)
    assert np.abs(q_lin - q_c).max() > 0.1 * np.abs(q_c).max()   # the fins' washout is missing
    hover = trim_generalised(qs_sim, 0.0)   # no aerodynamic load: every reading agrees
    np.testing.assert_allclose(static_deformation_qs(qs_sim, hover, "eq34_linear"),
                               static_deformation_qs(qs_sim, hover), rtol=0, atol=1e-12)


def test_readings_differ_where_they_should(qs_sim):
    tr = trim_generalised(qs_sim, 80.0)
    h_x, h_u = _steps(tr)
    lin = {n: implicit_jacobians(qs_sim, tr, READINGS[n], h_x, h_u) for n in IMPLICIT}
    A, _, q = lin["coupled"]
    tol = 1e-8 * np.abs(A).max()
    # omega = 0 at the trim: the same q_s where only omega terms or the inertia change
    for n in ("rigid_potential", "rigid_added_mass", "msv_v0"):
        np.testing.assert_allclose(lin[n][2], q, rtol=0, atol=1e-10)
    assert np.abs(lin["no_mss"][2] - q).max() > 0.01
    # dropping the omega columns of M_sr changes only the derivatives by p, q, r
    Aw = lin["msv_v0"][0]
    np.testing.assert_allclose(Aw[:, :5], A[:, :5], rtol=0, atol=tol)
    assert np.abs(Aw[:, 5:] - A[:, 5:]).max() > 1e3 * tol
    # the rest changes A
    for n in ("eq34_linear", "rigid_potential", "rigid_added_mass", "no_mss"):
        assert np.abs(lin[n][0] - A).max() > 1e3 * tol, n


def test_option_errors(qs_sim, sky_flex):
    tr = trim_generalised(qs_sim, 30.0)
    with pytest.raises(ValueError, match="default"):
        linearize(qs_sim, tr, qs_method="newton", qs_reading="eq34_linear")
    with pytest.raises(ValueError, match="reading must be one of"):
        linearize(qs_sim, tr, qs_reading="nonsense")
    with pytest.raises(ValueError, match="qs_method"):
        linearize(qs_sim, tr, qs_method="schur")
    flex = Simulator(sky_flex)
    with pytest.raises(ValueError, match="quasi_static variant only"):
        linearize(flex, trim_generalised(flex, 30.0), qs_reading="eq34_linear")


def test_sweep_finds_the_same_instabilities_by_either_route():
    """On skyship500_v0, whose instabilities sit in 116-126 m/s (the default file's are at
    ~130 m/s)."""
    speeds = np.arange(116.0, 126.0, 1.0)
    new = stability_sweep("quasi_static", speeds, "skyship500_v0")
    old = stability_sweep("quasi_static", speeds, "skyship500_v0", qs_method="newton")
    assert [(i.plane, i.kind, i.mode) for i in new.instabilities] == \
        [(i.plane, i.kind, i.mode) for i in old.instabilities]
    assert len(new.instabilities) >= 3
    for a, b in zip(new.instabilities, old.instabilities, strict=True):
        assert abs(a.speed_m_s - b.speed_m_s) < 1e-6


def test_stability_cli_takes_a_reading(capsys):
    import json

    from airship_gym.cli import main

    assert main(["stability", "--model", "quasi_static", "--qs-reading", "eq34_linear",
                 "--speeds", "0,10,20", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["variant"] == "quasi_static" and len(out["eigenvalues"]) == 3
    assert main(["stability", "--model", "flexible", "--qs-reading", "eq34_linear",
                 "--speeds", "0,10"]) == 2
    assert "quasi_static variant" in capsys.readouterr().err


def test_condensed_flexible_model_is_the_schur_complement(qs_sim, sky_flex):
    flex = Simulator(sky_flex)
    lf = linearize(flex, trim_generalised(flex, 80.0))
    A_c, B_c, C_c, D_c, states, outputs = condense(lf)
    assert states == ["phi", "theta", "u", "v", "w", "p", "q", "r"]
    assert outputs == states + ["alpha", "beta"]
    ir, iq, idd = list(range(8)), list(range(8, 12)), list(range(12, 16))
    # a rigid state with q chosen so that qdd = 0 (qd = 0) moves as the condensed model says
    rng = np.random.default_rng(3)
    r, u = rng.normal(size=8), rng.normal(size=B_c.shape[1])
    q = -np.linalg.solve(lf.A[np.ix_(idd, iq)], lf.A[np.ix_(idd, ir)] @ r + lf.B[idd] @ u)
    x = np.r_[r, q, np.zeros(4)]
    xd = lf.A @ x + lf.B @ u
    assert np.abs(xd[idd]).max() < 1e-9 * np.abs(lf.A).max()
    np.testing.assert_allclose(xd[ir], A_c @ r + B_c @ u, rtol=0, atol=1e-9 * np.abs(xd).max())
    # det(A) = det(-A_dq) det(A_c): a zero root of one is a zero root of the other
    d = np.linalg.det(-lf.A[np.ix_(idd, iq)]) * np.linalg.det(A_c)
    assert abs(np.linalg.det(lf.A) - d) < 1e-8 * abs(d)
    lq = linearize(qs_sim, trim_generalised(qs_sim, 80.0), qs_reading="flexible_condensed")
    np.testing.assert_array_equal(lq.A, A_c)
    assert lq.variant == "quasi_static" and lq.states == states
