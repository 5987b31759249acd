"""The published runs' archive (``docs/results/runs``): every row of a suite task keeps its
final weights and statistics, comes from a clean commit, and re-scores to its number."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from airship_gym.benchmark.splits import SUITE_VERSION
from airship_gym.benchmark.suite import SUITE
from airship_gym.numerics import NUMERICS_VARIABLE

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


def test_every_published_row_meets_the_protocol_minimums():
    """Seeds per row (10 for the PPO class, 5 off-policy), 20 test episodes per seed, 5
    validation episodes per training evaluation: the archive, as ``results`` reads it."""
    from airship_gym.benchmark.results import find_runs, protocol_problems

    envs = find_runs(ARCHIVE, EPISODES)
    assert set(SUITE) <= set(envs)
    assert protocol_problems(envs, EPISODES) == []
    assert protocol_problems({"FlexAirshipGust-v3": {"tqc": envs["FlexAirshipGust-v3"]["sac"][:4]}},
                             EPISODES) == ["FlexAirshipGust-v3 tqc: 4 seeds (the protocol asks 5)"]


@pytest.mark.slow
@pytest.mark.parametrize("run", _suite_runs(), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_evaluate_rescores_an_archived_row_to_its_published_number(run):
    """The documented command, as a user runs it (a program: portable numerics,
    airship_gym.numerics), gives the published number on any x86-64 CPU, AVX-512 or not."""
    published = json.loads(_cache(run).read_text())
    env = {k: v for k, v in os.environ.items()
           if k not in ("NPY_DISABLE_CPU_FEATURES", "ATEN_CPU_CAPABILITY", NUMERICS_VARIABLE)}
    r = subprocess.run([sys.executable, "-m", "airship_gym.benchmark", "evaluate", "--policy",
                        str(run / "model.zip"), "--env", run.parent.name, "--split", "test",
                        "--episodes", str(EPISODES), "--json"],
                       capture_output=True, text=True, env=env, cwd=ROOT, timeout=900)
    assert r.returncode == 0, r.stderr
    again = json.loads(r.stdout.strip().splitlines()[-1])
    assert again["numerics"] == "portable"
    assert again["mean_return"] == published["mean_return"]          # bit for bit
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
