"""The benchmark suite: its ids, the entry rule, the measured headroom and what the
documentation's benchmark page (docs/benchmark.md) shows of it."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import pytest

import airship_gym
from airship_gym.benchmark import suite
from airship_gym.benchmark.commands import HEADROOM_BEGIN, HEADROOM_END
from airship_gym.benchmark.splits import SUITE_VERSION
from airship_gym.envs import SUITE_ENV_IDS

ROOT = Path(__file__).resolve().parents[2]
HEADROOM = ROOT / "docs" / "benchmark" / "headroom.json"


def _measurement(oracle=1.3, pid=0.9, cap=600.0, zero=100.0, lqr=400.0, **costs):
    """A synthetic measurement on the normalised scale (returns from the scores)."""
    def ref(score, cost=0.0):
        return {"normalised_score": score, "mean_return": zero + score * (lqr - zero),
                "mean_episode_cost": cost, "failures": 0, "structural_failures": 0,
                "mean_peak_load_ratio": 0.5}
    refs = {"zero": ref(0.0, costs.get("zero", 0.0)), "pid": ref(pid, costs.get("pid", 0.0)),
            "lqr": ref(1.0, costs.get("lqr", 0.0)), "lqr_flex": ref(1.0),
            "mpc": ref(1.05, costs.get("mpc", 0.0)), "oracle": ref(oracle)}
    return {"env": "X-v3", "cap": cap, "cap_normalised": (cap - zero) / (lqr - zero),
            "cost_budget": None, "references": refs}


def test_entry_rule_passes_a_task_with_headroom():
    assert suite.entry_problems(_measurement()) == []


def test_entry_rule_refuses_an_oracle_below_the_bar():
    problems = suite.entry_problems(_measurement(oracle=1.19))
    assert len(problems) == 1 and "oracle scores 1.190 < 1.2" in problems[0]


def test_entry_rule_refuses_a_saturated_task():
    # cap 1.075 on the normalised scale (the calm Pitch task): PID at 1.01 is within 10 %
    m = _measurement(oracle=1.07, pid=1.01, zero=31.5, lqr=560.5,
                     cap=31.5 + 1.075 * (560.5 - 31.5))
    problems = suite.entry_problems(m)
    assert any("pid scores 1.010, within 10% of the cap 1.075" in p for p in problems)
    assert any("oracle scores" in p for p in problems)


def test_budget_rule_needs_the_classical_references_over_and_the_mpc_within():
    ok = _measurement(zero=100.0, mpc=0.01, **{"lqr": 400.0})
    ok["references"]["zero"]["mean_episode_cost"] = 0.2
    ok["references"]["pid"]["mean_episode_cost"] = 0.3
    ok["references"]["lqr"]["mean_episode_cost"] = 0.4
    assert suite.budget_problems(ok, 0.05) == []
    # a budget every reference meets does not bind
    assert any("does not bind" in p for p in suite.budget_problems(ok, 0.25))
    # a budget the MPC exceeds is not shown feasible
    assert any("mpc's mean episode cost" in p for p in suite.budget_problems(ok, 0.005))
    # nor is one the MPC meets by a non-positive return (crashing)
    ok["references"]["mpc"]["mean_return"] = -1.0
    assert any("not positive" in p for p in suite.budget_problems(ok, 0.05))


def test_suite_ids_are_registered_with_the_episode_limit():
    assert tuple(suite.SUITE) == SUITE_ENV_IDS
    for env_id in suite.SUITE:
        spec = gym.spec(env_id)
        assert spec.max_episode_steps == 600 and spec.version == 3
        assert suite.episode_cap(env_id) == 600.0


def _headroom() -> dict:
    return json.loads(HEADROOM.read_text())


def test_headroom_file_measures_every_suite_task_on_the_test_split_from_a_clean_commit():
    data = _headroom()
    assert data["split"] == "test" and data["episodes"] >= 20
    assert data["suite_version"] == SUITE_VERSION
    assert [m["env"] for m in data["tasks"]] == list(suite.SUITE)
    for m in data["tasks"]:
        assert m["git_dirty"] is False and len(m["commit"]) == 40
        assert tuple(m["references"]) == suite.REFERENCES
        assert m["references"]["zero"]["normalised_score"] == 0.0
        assert m["references"]["lqr"]["normalised_score"] == 1.0


def test_every_suite_task_meets_the_entry_rule():
    for m in _headroom()["tasks"]:
        assert suite.entry_problems(m) == []


def test_every_constrained_suite_task_has_a_budget_that_binds_and_is_met():
    """On the test episodes zero-action, PID and LQR exceed the registered budget and the
    constrained MPC meets it with a positive return (the measured file, its budget the
    registration's)."""
    constrained = [m for m in _headroom()["tasks"] if m["cost_budget"] is not None]
    assert constrained                      # the suite has a constrained task
    for m in constrained:
        assert m["cost_budget"] == gym.spec(m["env"]).kwargs["cost_budget"]
        assert suite.budget_problems(m, m["cost_budget"]) == []


def test_reward_threshold_is_the_mpc_test_return():
    for m in _headroom()["tasks"]:
        expected = suite.reward_threshold(m)
        assert gym.spec(m["env"]).reward_threshold == expected
        assert airship_gym.REWARD_THRESHOLDS[m["env"]] == expected
        assert expected <= m["references"]["mpc"]["mean_return"] < expected + 0.1


def test_benchmark_page_headroom_table_is_the_generated_one():
    text = (ROOT / "docs" / "benchmark.md").read_text()
    between = text.split(HEADROOM_BEGIN, 1)[1].split(HEADROOM_END, 1)[0]
    assert between == "\n" + suite.headroom_table(_headroom()["tasks"]) + "\n"


@pytest.mark.slow
def test_headroom_of_the_classical_references_reproduces():
    """zero, PID and LQR re-flown on the test episodes give the published numbers exactly."""
    for m in _headroom()["tasks"]:
        again = suite.measure(m["env"], m["split"],
                              _headroom()["episodes"], ("zero", "pid", "lqr"), progress=False)
        for name, s in again["references"].items():
            assert s["mean_return"] == pytest.approx(m["references"][name]["mean_return"],
                                                     rel=1e-9)
            assert s["normalised_score"] == pytest.approx(
                m["references"][name]["normalised_score"], abs=1e-9)


def test_suite_aggregate_is_the_iqm_over_tasks_and_seeds_with_the_probability_over_the_mpc():
    pytest.importorskip("rliable")
    from airship_gym.benchmark.results import suite_aggregate, suite_table

    profiles = {"FlexAirshipGust-v3": {"ppo": [1.0, 1.1, 1.2, 1.3], "sac": [0.5] * 4},
                "FlexAirshipGust-v2": {"ppo": [9.0]}}          # not a suite task: left out
    agg = suite_aggregate(profiles, {"FlexAirshipGust-v3": 1.05})
    assert set(agg) == {"ppo", "sac"}
    assert agg["ppo"]["iqm"] == pytest.approx(1.15)              # the middle two of four
    assert agg["ppo"]["p_improve_over_reference"] == pytest.approx(0.75)
    assert agg["sac"]["p_improve_over_reference"] == 0.0
    assert agg["ppo"]["ci_low"] <= 1.15 <= agg["ppo"]["ci_high"]
    assert agg["ppo"]["tasks"] == ["FlexAirshipGust-v3"] and agg["ppo"]["n_seeds"] == 4
    assert "| PPO | 1.15 [" in suite_table(agg, "mpc")
    assert suite_aggregate({"FlexAirshipGust-v2": {"ppo": [1.0]}}, {}) == {}


def test_a_rows_interval_depends_on_its_own_scores_only():
    """Adding seeds to one learner leaves every other row's bootstrap interval as it was."""
    pytest.importorskip("rliable")
    from airship_gym.benchmark.results import rliable_stats, suite_aggregate

    lag = [0.76, 0.70, 0.61, 0.53, 1.12, 0.98, 0.60, 0.86, 0.75, 0.68]
    alone = rliable_stats({"ppo_lag": lag}, 1.03)["ppo_lag"]
    for ppo in ([1.1, 0.9, 1.2], [1.1, 0.9, 1.2, 1.0, 0.7]):
        assert rliable_stats({"ppo": ppo, "ppo_lag": lag}, 1.03)["ppo_lag"] == alone
    task = {"FlexAirshipGust-v3": {"ppo": [1.0, 1.1, 1.2], "sac": [0.5, 0.6, 0.4]}}
    sac = suite_aggregate({"FlexAirshipGust-v3": {"sac": [0.5, 0.6, 0.4]}},
                          {"FlexAirshipGust-v3": 1.0})["sac"]
    assert suite_aggregate(task, {"FlexAirshipGust-v3": 1.0})["sac"] == sac
