"""The shipped Skyship-500 masses are the ones scripts/calibrate_mass.py fits (~10 s)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_calibration_reproduces_shipped_file():
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "calibrate_mass.py"), "--check"],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "agrees with the fit" in r.stdout
