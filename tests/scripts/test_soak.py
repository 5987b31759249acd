"""The soak command (scripts/soak.py; `make soak` runs 10^6 steps): a 10^4-step version in the
default run (the script's contract), its 10^5-step version marked slow (``make test-slow``,
which CI runs after the default tests)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))

import pytest  # noqa: E402
import soak  # noqa: E402


def _soak(tmp_path, steps):
    out = tmp_path / "soak.json"
    assert soak.main(["--steps", str(steps), "--json", str(out)]) == 0
    rep = json.loads(out.read_text())
    t = rep["total"]
    assert t["env_steps"] >= steps and t["nonfinite"] == 0 and t["exceptions"] == 0
    assert {r["id"] for r in rep["per_id"]} == set(soak.IDS)
    return t


def test_soak_1e4_random_action_steps_all_ids(tmp_path):
    _soak(tmp_path, 10_000)


@pytest.mark.slow   # ~1 min (the 10^5 steps run in CI's slow stage)
def test_soak_1e5_random_action_steps_all_ids(tmp_path):
    t = _soak(tmp_path, 100_000)
    assert t["episodes"] > 0                      # episodes ended and restarted
    # no memory growth after the warm-up (compiled code, trims): less than 50 MB per id
    assert t["rss_growth_mb"] < 50.0
