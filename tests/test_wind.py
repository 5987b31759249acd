"""Wind models (wind.py): steady wind, Dryden turbulence statistics, frozen-field delay along
the hull, discrete gusts, determinism under a seed, bad input."""

import numpy as np
import pytest

from airship_gym.wind import (
    FT,
    DiscreteGust,
    DrydenTurbulence,
    SteadyWind,
    WindField,
    dryden_low_altitude,
)


def test_steady_wind_everywhere():
    w = SteadyWind((3.0, -1.0, 0.5)).sample(0.0, np.linspace(-25, 25, 7))
    np.testing.assert_allclose(w, np.tile([3.0, -1.0, 0.5], (7, 1)))
    with pytest.raises(ValueError, match="3 finite NED"):
        SteadyWind((1.0, np.nan, 0.0))


def test_low_altitude_scales_and_intensities():
    """MIL-F-8785C at 500 ft, W20 = 15 kt (light): the formulas of the module docstring."""
    (su, sv, sw), (Lu, Lv, Lw) = dryden_low_altitude(500 * FT, 15 * 0.514444)
    k = 0.177 + 0.000823 * 500
    assert Lw == pytest.approx(500 * FT)
    assert Lu == Lv == pytest.approx(500 / k ** 1.2 * FT)
    assert sw == pytest.approx(0.1 * 15 * 0.514444)
    assert su == sv == pytest.approx(sw / k ** 0.4)


def test_dryden_variances_and_correlation_length():
    """Long sample: variances sigma^2 (each within 12 %, ~1000 correlation lengths; measured
    within 2.5 %) and the autocorrelations at one scale length of the Dryden forms."""
    rng = np.random.default_rng(5)
    turb = DrydenTurbulence((1.0, 2.0, 1.5), (50.0, 30.0, 20.0), rng, ds=1.0)
    s = np.arange(0.0, 100000.0, 1.0)
    # sample in chunks as a flight would (the buffer advances)
    w = np.vstack([turb.sample(s0, np.arange(0.0, 1000.0), track=0.0)
                   for s0 in s[::1000]])
    np.testing.assert_allclose(w.std(axis=0), [1.0, 2.0, 1.5], rtol=0.12)
    u = w[:, 0] - w[:, 0].mean()
    r50 = np.mean(u[:-50] * u[50:]) / np.mean(u * u)
    assert r50 == pytest.approx(np.exp(-1.0), abs=0.06)           # measured 0.339
    # Dryden v, w: R(xi) = sigma^2 (1 - xi / 2L) exp(-xi / L), 0.5 / e at xi = L
    v = w[:, 2] - w[:, 2].mean()
    r20 = np.mean(v[:-20] * v[20:]) / np.mean(v * v)
    assert r20 == pytest.approx(0.5 * np.exp(-1.0), abs=0.05)     # measured 0.177


def test_frozen_field_reaches_the_nose_first_and_is_seeded():
    x = np.array([25.0, 0.0, -25.0])            # nose, c.v., tail
    a = DrydenTurbulence((1.0, 1.0, 1.0), (40.0, 40.0, 40.0), np.random.default_rng(1))
    b = DrydenTurbulence((1.0, 1.0, 1.0), (40.0, 40.0, 40.0), np.random.default_rng(1))
    wa = np.array([a.sample(s, x)[:, 2] for s in np.arange(0.0, 200.0, 1.0)])
    wb = np.array([b.sample(s, x)[:, 2] for s in np.arange(0.0, 200.0, 1.0)])
    np.testing.assert_array_equal(wa, wb)      # same seed, same field
    # what the nose saw at s, the c.v. sees 25 m later and the tail 50 m later
    np.testing.assert_allclose(wa[25:, 1], wa[:-25, 0], atol=1e-12)
    np.testing.assert_allclose(wa[50:, 2], wa[:-50, 0], atol=1e-12)


def test_discrete_gust_shape_and_passage():
    g = DiscreteGust(amplitude=4.0, length=30.0, start=100.0)
    np.testing.assert_allclose(g.profile([-1.0, 0.0, 30.0, 60.0, 61.0]),
                               [0.0, 0.0, 4.0, 0.0, 0.0], atol=1e-12)
    ramp = DiscreteGust(4.0, 30.0, 0.0, shape="ramp")
    np.testing.assert_allclose(ramp.profile([15.0, 30.0, 500.0]), [2.0, 4.0, 4.0])
    field = WindField([g])
    field.advance(100.0 - 25.0)                # nose at the front
    w = field.sample([25.0, -25.0])
    assert w[0, 2] == 0.0 and w[1, 2] == 0.0
    field.advance(30.0)                        # nose 30 m in: peak of the up-gust
    w = field.sample([25.0, -25.0])
    np.testing.assert_allclose(w[0], [0.0, 0.0, -4.0])
    assert w[1, 2] == 0.0                      # the tail has not met it yet
    with pytest.raises(ValueError, match="shape"):
        DiscreteGust(1.0, 10.0, 0.0, shape="square")


def test_turbulence_refuses_going_backwards():
    t = DrydenTurbulence((1.0, 1.0, 1.0), (40.0, 40.0, 40.0), np.random.default_rng(0))
    t.sample(500.0, [-25.0, 25.0])
    with pytest.raises(ValueError, match="must not decrease"):
        t.sample(0.0, [-25.0, 25.0])
