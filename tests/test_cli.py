"""`airship-gym modes` output contract and error handling."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

import airship_gym
from airship_gym.cli import main


def test_modes_json_keys(capsys):
    assert main(["modes", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"vacuum_rad_s", "in_air_rad_s", "M33", "M_qq", "mass_kg", "cg_m",
                        "inertia_kg_m2"}
    assert len(out["vacuum_rad_s"]) == 2 and out["vacuum_rad_s"][0] < out["vacuum_rad_s"][1]
    assert len(out["in_air_rad_s"]) == 2
    assert all(a < v for a, v in zip(out["in_air_rad_s"], out["vacuum_rad_s"], strict=True))
    assert len(out["M_qq"]) == 4 and all(len(r) == 4 for r in out["M_qq"])
    assert len(out["M33"]) == 4
    assert len(out["cg_m"]) == 3 and len(out["inertia_kg_m2"]) == 3
    assert out["mass_kg"] == pytest.approx(5941.7, abs=0.5)


def test_modes_text_and_plot(tmp_path, capsys):
    png = tmp_path / "modes.png"
    assert main(["modes", "--plot", str(png), "--n-modes", "3"]) == 0
    text = capsys.readouterr().out
    assert "vacuum frequencies" in text and "M_qq" in text
    assert png.stat().st_size > 5000


def test_modes_spheroid_method(capsys):
    assert main(["modes", "--json", "--added-mass", "spheroid"]) == 0
    spheroid = json.loads(capsys.readouterr().out)["M_qq"]
    assert main(["modes", "--json"]) == 0
    bem = json.loads(capsys.readouterr().out)["M_qq"]
    assert spheroid != bem and spheroid[0][0] == pytest.approx(bem[0][0], rel=0.05)


def test_bad_airship_file_is_a_clear_error(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[hull]\nlength = -3\n")
    r = subprocess.run([sys.executable, "-m", "airship_gym.cli", "modes", "--airship", str(bad)],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert "airship-gym: error:" in r.stderr and "bad.toml" in r.stderr
    assert "Traceback" not in r.stderr


def test_core_imports_no_rl_stack():
    """The physics and analysis layers import without torch or SB3, and none of their modules
    imports gymnasium (the package's __init__ does, to register the environments: a
    documented deviation from the architecture notes, see the README's design notes)."""
    code = ("import sys, airship_gym, airship_gym.model.geometry, airship_gym.model.structure, "
            "airship_gym.model.added_mass, airship_gym.model.dynamics, airship_gym.sim, "
            "airship_gym.analysis.stability, airship_gym.cli; "
            "bad = [m for m in ('torch', 'stable_baselines3', 'matplotlib') if m in sys.modules]; "
            "print(bad); sys.exit(1 if bad else 0)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    pkg = Path(airship_gym.__file__).parent
    for sub in ("model", "analysis", "params"):
        for f in (pkg / sub).rglob("*.py"):
            assert "gymnasium" not in f.read_text(), f
    for f in ("sim.py", "integrators.py", "wind.py", "cli.py"):
        assert "gymnasium" not in (pkg / f).read_text(), f
