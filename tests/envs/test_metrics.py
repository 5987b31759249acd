"""envs/metrics.tracking_metrics against hand-computed histories."""

import math

import numpy as np
import pytest

from airship_gym.envs.metrics import METRIC_NOT_DEFINED, tracking_metrics

T = 0.1


def test_first_order_response():
    """A first-order approach to a commanded change c: e_k = -c exp(-k T / tau). Rise time
    (10-90 %) tau ln 9 to within a step, no overshoot, settles into the 5 % band at tau ln 20."""
    c, tau, n = 10.0, 2.0, 400
    e = -c * np.exp(-np.arange(n + 1) * T / tau)
    m = tracking_metrics(e, c, 0.1, T)
    assert m["rise_time"] == pytest.approx(tau * math.log(9.0), abs=T)
    assert m["overshoot"] == 0.0
    assert m["settling_time"] == pytest.approx(tau * math.log(20.0), abs=T)
    assert m["rms"] == pytest.approx(np.sqrt(np.mean(e[1:] ** 2)), rel=1e-15)


def test_overshoot_and_unsettled_end():
    c = 4.0
    e = np.array([-4.0, -2.0, 0.0, 1.0, 0.5, 0.0, 0.0, -3.0])    # ends outside the band
    m = tracking_metrics(e, c, 0.1, T)
    assert m["overshoot"] == pytest.approx(25.0)                  # 1 m past a 4 m change
    assert m["rise_time"] == pytest.approx(T)                     # p 0.5 at k=1, 1.0 at k=2
    assert m["settling_time"] == METRIC_NOT_DEFINED


def test_no_commanded_change_leaves_the_step_metrics_undefined():
    e = np.array([0.0, 0.2, -0.1, 0.05])
    m = tracking_metrics(e, 0.05, 1.0, T)                          # change below the scale
    assert m["rise_time"] == m["settling_time"] == m["overshoot"] == METRIC_NOT_DEFINED
    assert m["rms"] == pytest.approx(math.sqrt((0.04 + 0.01 + 0.0025) / 3))
    assert tracking_metrics(np.zeros(1), 5.0, 1.0, T)["rms"] == 0.0   # no step flown


def test_never_within_band_from_start_settles_at_zero():
    e = np.zeros(11)
    e[0] = -5.0
    e[1:] = 0.0
    m = tracking_metrics(e, 5.0, 0.1, T)
    assert m["settling_time"] == pytest.approx(T)                  # left the band after step 0
