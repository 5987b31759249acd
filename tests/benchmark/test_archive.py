"""The published runs' archive (``docs/results/runs``): every row of a suite task keeps its
final weights and statistics, comes from a clean commit, and re-scores to its number."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from airship_gym.benchmark.splits import SUITE_VERSION
from airship_gym.benchmark.suite import SUITE

ROOT = Path(__file__).resolve().parents[2]
ARCHIVE = ROOT / "docs" / "results" / "runs"
EPISODES = 20


def _suite_runs() -> list[Path]:
    return sorted(p.parent for e in SUITE for p in (ARCHIVE / e).glob("*/meta.json"))


def _cache(run: Path) -> Path:
    return run / f"suite_eval_v{SUITE_VERSION}_{EPISODES}.json"


def test_every_archived_suite_run_can_be_rescored_and_comes_from_a_clean_commit():
    runs = _suite_runs()
    assert runs, "no archived run of a suite task"
    for run in runs:
        meta = json.loads((run / "meta.json").read_text())
        assert meta["git_dirty"] is False and len(meta["git"]) == 40, run
        cfg = json.loads((run / "config.json").read_text())
        assert (run / "model.zip").is_file() and _cache(run).is_file(), run
        if cfg.get("normalize"):
            assert (run / "vecnormalize.json").is_file(), run
        assert not list(run.glob("*.pkl")), f"{run}: a pickle in the archive"


@pytest.mark.slow
@pytest.mark.parametrize("run", _suite_runs(), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_evaluate_rescores_an_archived_row_to_its_published_number(run):
    from airship_gym.benchmark import evaluate

    published = json.loads(_cache(run).read_text())
    again = evaluate(str(run / "model.zip"), run.parent.name, "test", EPISODES).summary()
    assert again["mean_return"] == pytest.approx(published["mean_return"], rel=1e-9)
    assert again["structural_failures"] == published["structural_failures"]


def test_an_archived_residual_run_is_flown_on_its_reference():
    """The archive holds no seal: the residual setting is read from the config.json beside
    the model (JSON only), so an archived residual row is re-scored as it was trained."""
    from airship_gym.benchmark.policies import run_residual

    runs = [r for r in _suite_runs() if r.name.startswith("ppo_res_")]
    assert runs
    for run in runs:
        assert run_residual(run / "model.zip") == ("lqr", 0.5)
    assert all(run_residual(r / "model.zip") is None for r in _suite_runs()
               if r.name.startswith("ppo_s"))


def test_an_archived_normalised_run_without_its_statistics_is_refused(tmp_path):
    """Without a seal, the run's settings come from the config.json beside the model (as for
    a sealed run): a normalised model whose statistics are missing is refused, not scored on
    raw observations."""
    import shutil

    from airship_gym.benchmark.policies import SB3Policy
    from airship_gym.benchmark.zoo import InputError

    src = next(r for r in _suite_runs() if r.name.startswith("ppo_s"))
    run = tmp_path / src.name
    shutil.copytree(src, run)
    (run / "vecnormalize.json").unlink()
    with pytest.raises(InputError, match="normalises the observations"):
        SB3Policy(str(run / "model.zip"))
