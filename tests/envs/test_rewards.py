"""The reward table drives the compiled reward: the generated kernel is up to date, and a
new term is one table row plus its formula (shown with a dummy term)."""

from __future__ import annotations

import dataclasses
import importlib
import textwrap

import numpy as np
import pytest

from airship_gym.envs import flex_airship, tasks
from airship_gym.envs.reward_formulas import StepInputs
from airship_gym.envs.tasks import REWARD_KERNEL, REWARD_TERMS, RewardTerm, render_reward_kernel

DUMMY_FORMULA = textwrap.dedent('''
    from airship_gym._jit import njit
    from airship_gym.envs.reward_formulas import effort, load, rate, tracking  # noqa: F401


    @njit(cache=False, inline="always")
    def bending_rate(w, s):
        """-w * load * rate: a made-up term for the test."""
        return -w * s.load * s.rate
''')


def test_generated_reward_kernel_is_up_to_date():
    from airship_gym.envs import reward_kernel

    assert REWARD_KERNEL.read_text() == render_reward_kernel()
    assert len(REWARD_TERMS) == reward_kernel.N_TERMS
    assert REWARD_TERMS[reward_kernel.FAILURE].fn is None


def test_table_must_end_with_one_ending_term():
    bad = REWARD_TERMS[:-1]
    with pytest.raises(ValueError, match="exactly one ending term"):
        render_reward_kernel(bad)


def test_a_dummy_term_is_one_row_plus_its_formula(tmp_path, monkeypatch):
    """Add a row (``bending_rate``, placed before the failure term) and its formula; the
    generated kernel then writes the new column by that formula, leaves the other columns
    as they were, and sums it into the reward; the weights, the info keys and the env
    docstring follow the table."""
    (tmp_path / "dummy_formulas.py").write_text(DUMMY_FORMULA)
    dummy = RewardTerm("bending_rate", 0.5, "-{w:g} * (M_b / M_w) * mean((a - a_prev)^2)",
                       fn="bending_rate", worst=4.0)
    table = REWARD_TERMS[:-1] + (dummy, REWARD_TERMS[-1])
    (tmp_path / "dummy_reward_kernel.py").write_text(
        render_reward_kernel(table, formulas="dummy_formulas"))
    monkeypatch.syspath_prepend(str(tmp_path))
    new = importlib.import_module("dummy_reward_kernel")
    old = importlib.import_module("airship_gym.envs.reward_kernel")
    assert (new.N_TERMS, new.FAILURE) == (6, 5)

    s = StepInputs(err=(0.3, -1.2, 0.0), tracked=np.array([1.0, 1.0, 0.0]), effort=0.45,
                   rate=0.09, n_act=2, load=0.6)
    w = np.array([t.weight for t in table])
    t_new, t_old = np.zeros((1, 6)), np.zeros((1, 5))
    r_new = new.step_terms(w, s, t_new, 0)
    r_old = old.step_terms(w[[0, 1, 2, 3, 5]], s, t_old, 0)
    np.testing.assert_array_equal(t_new[0, :4], t_old[0, :4])
    assert t_new[0, 4] == -0.5 * 0.6 * 0.09
    assert r_new == pytest.approx(r_old + t_new[0, 4], rel=1e-15)

    # the Python side: weights, info columns and the docstring come from the same table
    monkeypatch.setattr(flex_airship, "REWARD_TERMS", table)
    weights = {t.name: t.weight for t in table}
    monkeypatch.setattr(flex_airship, "DEFAULT_REWARD_WEIGHTS", weights)
    doc = flex_airship._docstring("X", "X-v0", "pitch", "summary")
    assert "``bending_rate`` = -0.5 * (M_b / M_w)" in doc
    floor = tasks.failure_floor(weights, table)
    assert floor == pytest.approx(0.05 + 4 * 0.05 + 1.0 + 4 * 0.5)
    assert f"{floor:g}" in doc


def test_failure_floor_is_the_kernels_former_expression():
    """The floor over the table equals the expression the kernel used before issue 15
    (w_effort + 4 w_rate + w_load), bit for bit, for other weights too."""
    for w in (tasks.DEFAULT_REWARD_WEIGHTS, {"tracking": 2.0, "effort": 0.1, "rate": 0.3,
                                             "load": 3.0, "failure": 1.0}):
        assert tasks.failure_floor(w) == w["effort"] + 4.0 * w["rate"] + w["load"]
    with_fn = [dataclasses.astuple(t)[3] for t in REWARD_TERMS]
    assert with_fn == ["tracking", "effort", "rate", "load", None]
