"""The potential-flow strip load of a non-uniform wind along the hull (forces/gust_strip.py)."""

import numpy as np
import pytest

from airship_gym.model.constants import GUST_ELEMENTS, GUST_GAUSS, build
from airship_gym.model.dynamics import T_GUST, T_VISC, derivatives, quasi_static_q, term_forces
from airship_gym.model.geometry import Geometry, lamb_k_factors
from airship_gym.model.loads import GustStripLoad, gust_strip_load, section_moments
from airship_gym.model.structure import beam_modes, mass_cloud
from airship_gym.params.io import load_airship
from airship_gym.sim import Simulator
from airship_gym.wind import DiscreteGust, wind_points_x

U = 25.0    # m/s, airspeed of the tests
X_NOSE = Geometry(load_airship("skyship500")).eps_cv     # body x of the nose [m]


@pytest.fixture(scope="module")
def models(built):
    out = {}
    for v in ("flexible", "rigid", "quasi_static"):
        out[v] = built(variant=v)
        out[v + "_off"] = built(variant=v, terms={"gust": False})
    return out


def _state(c, rng, moving=True):
    sim = Simulator(c)
    lay = sim.layout
    n2 = 2 * c.N
    x = lay.state(euler=tuple(rng.normal(scale=0.1, size=3)),
                  v_b=(U, *rng.normal(scale=1.0, size=2)),
                  omega_b=tuple(rng.normal(scale=0.02, size=3)),
                  q=rng.normal(scale=0.02, size=n2) if moving else None,
                  qd=rng.normal(scale=0.02, size=n2) if moving else None)
    u = np.zeros(lay.n_u)
    u[0], u[1] = 0.05, -0.03
    u[lay.thrust] = 1000.0
    return sim, x, u


def _gust_wind(c, penetration, amplitude=4.0, length=20.0, direction=(0.0, 0.3, -1.0),
               shape="full"):
    """Wind at the wind points of c for a frozen 1 - cos gust whose front has travelled
    ``penetration`` [m] past the nose."""
    xw = wind_points_x(c)
    g = DiscreteGust(amplitude=amplitude, length=length, start=0.0, direction=direction,
                     shape=shape)
    return g.sample(penetration - X_NOSE, xw), g, xw


@pytest.mark.parametrize("variant", ["flexible", "rigid", "quasi_static"])
def test_no_wind_and_uniform_wind_change_nothing(models, variant):
    """In calm air and in a uniform wind the gust term is exactly zero: every derivative and
    ten control steps equal, bit for bit, those of the model without the term (which is the
    model of the paper; the term only adds its row)."""
    c, off = models[variant], models[variant + "_off"]
    rng = np.random.default_rng(7)
    for k in range(3):
        sim, x, u = _state(c, rng, moving=variant == "flexible")
        sim_off = Simulator(off)
        assert sim.n_wind == sim_off.n_wind == wind_points_x(c).size
        wind = np.zeros((sim.n_wind, 3)) if k == 0 else np.tile(rng.normal(size=3) * 5,
                                                                (sim.n_wind, 1))
        rows, _, _ = term_forces(x, u, wind, c.pk)
        assert np.all(rows[T_GUST] == 0.0)
        assert np.array_equal(derivatives(x, u, np.zeros(6 + 2 * c.N), wind, c.pk),
                              derivatives(x, u, np.zeros(6 + 2 * c.N), wind, off.pk))
        xa = xb = x
        for _ in range(10):
            xa, xb = sim.step(xa, u, wind), sim_off.step(xb, u, wind)
        assert np.array_equal(xa, xb)


def test_compiled_term_is_the_sum_of_the_station_loads(models):
    """The compiled load (the "gust" row, the strip stations, plus the change of the
    "viscous" row, the viscous stations' share) equals the integrals of the NumPy
    per-station load (loads.py), and the load is f = u rho (k2 - k1) dS/deps R^T (w - w_cv)
    at every station."""
    c, off = models["rigid"], models["rigid_off"]
    rng = np.random.default_rng(3)
    sim, x, u = _state(c, rng, moving=False)
    wind = rng.normal(size=(sim.n_wind, 3)) * 3.0
    rows, _, _ = term_forces(x, u, wind, c.pk)
    rows_off, _, _ = term_forces(x, u, wind, off.pk)
    ld = gust_strip_load(c, x, wind)
    ng = c.xg.size
    fore = GustStripLoad(ld.x[:ng], ld.w[:ng], ld.f[:ng], ld.psi[:, :ng])
    np.testing.assert_allclose(rows[T_GUST], fore.generalised(), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(rows[T_GUST] + rows[T_VISC] - rows_off[T_VISC],
                               ld.generalised(), rtol=1e-9, atol=1e-6)
    assert rows[T_GUST, 0] == 0.0 and rows[T_GUST, 3] == 0.0      # lateral load, q = 0
    # one station by hand: the first strip station, nearest the nose
    from airship_gym.model.kinematics import dcm_body_to_ned
    R = dcm_body_to_ned(x[3:7])
    j = 1 + c.xv.size + c.nF.shape[0]
    wg = R.T @ (wind[j] - wind[0])
    u_loc = x[7] - (R.T @ wind[j])[0]
    np.testing.assert_allclose(ld.f[0], u_loc * c.rho * c.k21 * c.dSg[0] * wg[1:], rtol=1e-12)


def test_frozen_gust_loads_the_nose_first_with_delay_dx_over_U(models):
    """A frozen 1 - cos gust: before its front reaches the nose nothing changes; with the front
    between the nose and the c.v. the strip term loads the forebody (today's model, without
    the term, feels nothing yet); every station sees the same history delayed by dx / U."""
    c, off = models["flexible"], models["flexible_off"]
    sim = Simulator(c)
    x = sim.layout.state(v_b=(U, 0.0, 0.0))
    u = np.zeros(sim.layout.n_u)
    gen = np.zeros(6 + 2 * c.N)
    calm = derivatives(x, u, gen, np.zeros((sim.n_wind, 3)), c.pk)
    x_nose = X_NOSE
    for pen in (-0.5, 0.0):
        wind, _, _ = _gust_wind(c, pen)
        assert np.array_equal(derivatives(x, u, gen, wind, c.pk), calm)
    for pen in (3.0, 10.0, 0.9 * x_nose):      # front ahead of the c.v.
        wind, _, xw = _gust_wind(c, pen)
        assert np.all(wind[0] == 0.0) and np.any(wind != 0.0)
        assert np.array_equal(derivatives(x, u, gen, wind, off.pk), calm)   # today: nothing
        d = derivatives(x, u, gen, wind, c.pk)
        assert np.all(np.abs(d[13 + 2 * c.N:] - calm[13 + 2 * c.N:]) > 1e-6)  # modes excited
        ld = gust_strip_load(c, x, wind)
        loaded = np.any(ld.f != 0.0, axis=1)
        np.testing.assert_array_equal(loaded, ld.x > x_nose - pen)   # only behind the front
    # the delay: station j at time t sees what station k saw at t - (x_k - x_j) / U
    coef = c.rho * c.k21 * np.concatenate([c.dSg, c.dSv]) * U
    xs = np.concatenate([c.xg, c.xv])
    fore = np.flatnonzero(xs > x_nose - 18.0)     # the c.v. is 23 m from the nose
    assert fore.size >= 10
    for k, j in ((fore[0], fore[3]), (fore[1], fore[-1]), (fore[4], fore[7])):
        dt = (xs[k] - xs[j]) / U                      # > 0: j is aft of k
        t = (x_nose - xs[k] + 0.7) / U                # the front 0.7 m past station k
        f_k = gust_strip_load(c, x, _gust_wind(c, U * t)[0]).f[k] / coef[k]
        f_j = gust_strip_load(c, x, _gust_wind(c, U * (t + dt))[0]).f[j] / coef[j]
        np.testing.assert_allclose(f_j, f_k, rtol=1e-9, atol=1e-12)
        assert np.any(f_k != 0.0)


def test_bending_moment_in_a_1_minus_cos_gust_against_a_rigid_spheroid_hand_calculation():
    """Restrained rigid prolate spheroid (the test airship: 20 m x 5 m) at u = 20 m/s in a
    frozen 1 - cos up-gust: the strip load is f_z = u rho (k2 - k1) S'(eps) (w(eps) - w_cv),
    S' = 2 pi b^2 (a - eps) / a^2, and the moment of the loads ahead of the section eps_s is
    M_y(eps_s) = -int_0^eps_s (eps_s - eps) f_z d eps, in closed form with Lamb's k-factors
    (independent of the model's BEM-free spheroid added masses and of its quadrature)."""
    ship = load_airship("ellipsoid_test")
    c = build(ship, "rigid", added_mass_method="spheroid")
    off = build(ship, "rigid", added_mass_method="spheroid", terms={"gust": False})
    sim = Simulator(c)
    uu = 20.0
    x = sim.layout.state(v_b=(uu, 0.0, 0.0))
    a, b = 0.5 * ship.hull.length, ship.hull.max_radius
    k1, k2, _ = lamb_k_factors(a / b)
    assert c.k21 == pytest.approx(k2 - k1, rel=1e-6)
    rho = ship.environment.air_density
    Vm, dm = 3.0, 6.0
    k = np.pi / dm
    A = uu * rho * (k2 - k1) * 2.0 * np.pi * b * b / (a * a)     # f_z = -A (a - e) w_up
    geom = Geometry(ship)
    assert geom.eps_cv == pytest.approx(a, rel=1e-9)

    def g(p):                                    # upward gust speed at penetration p
        return np.where((p < 0) | (p > 2 * dm), 0.0, 0.5 * Vm * (1 - np.cos(k * p)))

    def hand(s, dp):
        """int_0^s (s - e)(a - e) (g(dp - e) - g(dp - a)) de, by antiderivatives."""
        P = lambda e: (s - e) * (a - e)                           # noqa: E731
        dP = lambda e: 2 * e - s - a                              # noqa: E731
        poly = lambda e: e ** 3 / 3 - (s + a) * e ** 2 / 2 + s * a * e    # noqa: E731

        def cos_part(e):       # antiderivative of P(e) cos(k (dp - e))
            ph = k * (dp - e)
            return -P(e) / k * np.sin(ph) + dP(e) / k ** 2 * np.cos(ph) + 2 / k ** 3 * np.sin(ph)
        lo, hi = max(0.0, dp - 2 * dm), min(s, dp)
        inside = 0.0
        if hi > lo:
            inside = 0.5 * Vm * ((poly(hi) - poly(lo)) - (cos_part(hi) - cos_part(lo)))
        return inside - float(g(dp - a)) * (poly(s) - poly(0.0))

    sections = np.array([a, ship.hull.viscous_start, ship.hull.length])   # element ends
    xw = wind_points_x(c)
    worst = 0.0
    for dp in (3.0, 7.0, 9.5, 12.0, 16.0, 25.0):      # the front ahead of / past the c.v.
        gust = DiscreteGust(amplitude=Vm, length=dm, start=0.0, direction=(0.0, 0.0, -1.0))
        wind = gust.sample(dp - a, xw)
        ld = gust_strip_load(c, x, wind)
        V, M = section_moments(ld.x, ld.w, ld.f, geom.x_of(sections))
        # f_z = -A (a - e)(w_up(e) - w_up,cv): up-gust w_z = -w_up
        want_M = np.array([A * hand(s, dp) for s in sections])   # M_y = -int (s-e) f_z
        scale = np.abs(want_M).max()
        np.testing.assert_allclose(M[:, 0], want_M, rtol=0, atol=2e-3 * scale)
        worst = max(worst, np.abs(M[:, 0] - want_M).max() / scale)
        np.testing.assert_allclose(M[:, 1], 0.0, atol=1e-12 * scale)
        # the whole body: the compiled load (gust row + the viscous row's change)
        u0 = np.zeros(sim.layout.n_u)
        rows, _, _ = term_forces(x, u0, wind, c.pk)
        rows_off, _, _ = term_forces(x, u0, wind, off.pk)
        total = rows[T_GUST, 2] + rows[T_VISC, 2] - rows_off[T_VISC, 2]
        np.testing.assert_allclose(total, V[-1, 1], rtol=1e-9, atol=1e-9 * scale)
    assert worst < 2e-3        # measured 3.9e-4 (quadrature of the 4-point strip rule)


def test_strip_stations_converge():
    """The 8 x 4 strip rule against the 480-station quadrature of the hull (the rule of every
    other hull integral) on the forebody, over the whole passage of the environments'
    shortest gust (d_m = 20 m, front every 2 m): force and Q agree to 1e-3 of each one's peak
    over the passage (the basis of GUST_ELEMENTS, GUST_GAUSS)."""
    ship = load_airship("skyship500")
    c = build(ship, "rigid")
    geom = Geometry(ship)
    modes = beam_modes(geom, mass_cloud(geom), c.N)
    st = geom.stations
    e_V = ship.hull.viscous_start
    fine = st.eps < e_V
    ef, wf = st.eps[fine], st.w[fine]
    dSf, psif = geom.hull.area_slope(ef), modes.psi(ef)
    eg = geom.eps_cv - c.xg
    np.testing.assert_allclose(modes.psi(eg), c.psig, rtol=1e-12, atol=1e-12)
    assert c.xg.size == (GUST_ELEMENTS + 2) * GUST_GAUSS == 40     # + the two nose elements
    gust = DiscreteGust(amplitude=4.0, length=20.0, start=0.0, direction=(0.0, 0.0, -1.0))
    err, peak = [], []
    for pen in np.arange(2.0, 40.0 + e_V, 2.0):    # penetration of the front past the nose
        w_cv = gust.profile(pen - geom.eps_cv)
        w_strip = gust.profile(pen - eg) - w_cv
        w_fine = gust.profile(pen - ef) - w_cv
        coarse = np.concatenate([[np.sum(c.dSg * c.wg * w_strip)],
                                 c.psig @ (c.dSg * c.wg * w_strip)])
        ref = np.concatenate([[np.sum(dSf * wf * w_fine)], psif @ (dSf * wf * w_fine)])
        err.append(np.abs(coarse - ref))
        peak.append(np.abs(ref))
    worst = (np.array(err) / np.array(peak).max(axis=0)).max()
    assert worst < 1e-3, worst          # measured 4.8e-4 (no nose splits: 1.0e-2)


def test_quasi_static_deformation_includes_the_gust_load(models):
    """Eq. (34) with the gust term: K q_s balances every aerodynamic Q including Q_gust, and a
    gust ahead of the c.v. deforms the quasi-static hull (without the term it does not)."""
    c, off = models["quasi_static"], models["quasi_static_off"]
    sim = Simulator(c)
    x = sim.layout.state(v_b=(U, 0.0, 0.0))
    u = np.zeros(sim.layout.n_u)
    wind, _, _ = _gust_wind(c, 15.0)
    rows, q_s, ok = term_forces(x, u, wind, c.pk)
    assert ok
    Q = rows[[0, 1, 3, 4, 5, 6, T_GUST], 6:].sum(axis=0)
    np.testing.assert_allclose(c.K @ q_s, Q, rtol=1e-8, atol=1e-6 * np.abs(Q).max())
    _, q_calm, _ = term_forces(x, u, np.zeros_like(wind), c.pk)
    _, q_off, _ = term_forces(x, u, wind, off.pk)
    assert np.array_equal(q_off, q_calm)
    assert np.abs(q_s - q_calm).max() > 1e-3 * np.abs(q_calm).max()
    # and quasi_static_q itself agrees
    R = np.eye(3)
    vrel = x[7:10][None, :] - wind @ R
    q2, ok2 = quasi_static_q(vrel, x[10:13], R[2, 0], R[2, 1], R[2, 2], c.pk)
    assert ok2 and np.allclose(q2, q_s, rtol=1e-12, atol=1e-15)
