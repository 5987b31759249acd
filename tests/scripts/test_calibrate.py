"""The shipped Skyship-500 masses are the ones scripts/calibrate_mass.py fits (~10 s)."""

from _inprocess import run_script


def test_calibration_reproduces_shipped_file():
    stdout, _ = run_script("calibrate_mass", "--check")
    assert "agrees with the fit" in stdout
