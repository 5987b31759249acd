"""The soak command (scripts/soak.py; `make soak` runs 10^6 steps): its 10^5-step version."""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))

import soak  # noqa: E402


def test_soak_1e5_random_action_steps_all_ids(tmp_path):
    out = tmp_path / "soak.json"
    assert soak.main(["--steps", "100000", "--json", str(out)]) == 0
    rep = json.loads(out.read_text())
    t = rep["total"]
    assert t["env_steps"] >= 100000 and t["nonfinite"] == 0 and t["exceptions"] == 0
    assert {r["id"] for r in rep["per_id"]} == set(soak.IDS)
    assert t["episodes"] > 0                      # episodes ended and restarted
    # no memory growth after the warm-up (compiled code, trims): less than 50 MB per id
    assert t["rss_growth_mb"] < 50.0
