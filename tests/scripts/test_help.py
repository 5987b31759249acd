"""Every script answers ``--help`` with its usage (argparse exits before any work) and
leaves its working folder empty: ``--help`` runs no study and writes no file."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = sorted(p.name for p in (ROOT / "scripts").glob("*.py") if not p.name.startswith("_"))


def test_every_script_is_listed():
    assert {"convergence.py", "dt_study.py", "env_card.py", "loads_table.py",
            "benchmark.py", "train.py"} <= set(SCRIPTS)


@pytest.mark.parametrize("script", SCRIPTS)
def test_a_script_answers_help_and_writes_nothing(script, tmp_path):
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / script), "--help"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.startswith("usage: "), r.stdout[:500]
    assert "-h, --help" in r.stdout
    assert list(tmp_path.iterdir()) == []
