"""Portable numerics (airship_gym.numerics): the benchmark's programs compute as on a CPU
without AVX-512, so a published number re-scores bit for bit on either kind of x86-64 CPU."""

from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from airship_gym import numerics

ROOT = Path(__file__).resolve().parents[1]
OURS = ("NPY_DISABLE_CPU_FEATURES", "ATEN_CPU_CAPABILITY", numerics.NUMERICS_VARIABLE,
        numerics._RESTARTED)


def _clean_env(**extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in OURS}
    env.update(extra)
    return env


@functools.cache
def native_paths() -> tuple[str, ...]:
    """numpy's AVX-512 targets on this CPU when nothing is switched off (the test process
    itself is portable, tests/conftest.py)."""
    r = subprocess.run([sys.executable, "-c", "import json; from airship_gym import numerics; "
                        "print(json.dumps(numerics.avx512_paths()))"], capture_output=True,
                       text=True, env=_clean_env(), check=True, timeout=120)
    return tuple(json.loads(r.stdout))


def test_the_test_process_computes_in_portable_numerics():
    """tests/conftest.py sets the variables before numpy is imported (had numpy come first, it
    would use its AVX-512 paths here), so the stored bit-for-bit references of the test run
    hold on either kind of CPU."""
    assert numerics.mode() == "portable" and numerics.avx512_paths() == []


def test_portable_environ_adds_numpys_avx512_targets_and_keeps_the_users():
    env = numerics.portable_environ({"NPY_DISABLE_CPU_FEATURES": "AVX512F,FOO",
                                     "ATEN_CPU_CAPABILITY": "default", "HOME": "/h"})
    names = env["NPY_DISABLE_CPU_FEATURES"].split()
    assert names[:2] == ["AVX512F", "FOO"]                 # the user's, first and once
    assert set(numerics.NUMPY_AVX512) <= set(names) and names.count("AVX512F") == 1
    assert env["ATEN_CPU_CAPABILITY"] == "default" and env["HOME"] == "/h"
    fresh = numerics.portable_environ({})
    assert fresh["NPY_DISABLE_CPU_FEATURES"].split() == list(numerics.NUMPY_AVX512)


def test_run_portable_restarts_once_and_only_where_numpy_uses_avx512(monkeypatch, capsys):
    calls = []
    monkeypatch.setattr(numerics.os, "execve", lambda *a: calls.append(a))
    monkeypatch.setattr(sys, "orig_argv", [sys.executable, "-m", "airship_gym.benchmark",
                                           "evaluate", "--policy", "zero"])
    for k in OURS:
        monkeypatch.delenv(k, raising=False)
    monkeypatch.setattr(numerics, "avx512_paths", lambda: [])
    numerics.run_portable()
    assert calls == []                                     # nothing to switch off
    monkeypatch.setattr(numerics, "avx512_paths", lambda: ["X86_V4"])
    numerics.run_portable("evaluate")
    (exe, argv, env), = calls
    assert exe == sys.executable
    assert argv == [sys.executable, "-m", "airship_gym.benchmark", "evaluate", "--policy",
                    "zero"]
    assert "X86_V4" in env["NPY_DISABLE_CPU_FEATURES"].split() and env[numerics._RESTARTED]
    assert capsys.readouterr().err == ""                   # silent: the output records it
    monkeypatch.setenv(numerics._RESTARTED, "1")           # restarted, numpy still native
    numerics.run_portable("evaluate")
    assert len(calls) == 1 and "not honoured" in capsys.readouterr().err
    monkeypatch.delenv(numerics._RESTARTED)
    monkeypatch.setenv(numerics.NUMERICS_VARIABLE, "native")
    numerics.run_portable("evaluate")
    assert len(calls) == 1                                 # the user kept the native paths


def _zero_action(**extra) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "airship_gym.benchmark", "evaluate",
                           "--policy", "zero", "--env", "FlexAirshipGust-v3", "--episodes",
                           "20", "--json"], capture_output=True, text=True, cwd=ROOT,
                          env=_clean_env(OPENBLAS_NUM_THREADS="1", **extra), timeout=600)


def test_the_evaluate_program_is_portable_and_reproduces_a_published_reference():
    """The zero-action reference on the suite's 20 test episodes, as the headroom table
    publishes it, to the last bit: on a CPU with AVX-512 only because the program restarted
    itself with numpy's AVX-512 paths off."""
    published = json.loads((ROOT / "docs" / "benchmark" / "headroom.json").read_text())
    task, = [t for t in published["tasks"] if t["env"] == "FlexAirshipGust-v3"]
    r = _zero_action()
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["numerics"] == "portable"
    assert out["mean_return"] == task["references"]["zero"]["mean_return"]
    assert "Traceback" not in r.stderr


@pytest.mark.skipif(not native_paths(), reason="numpy has no AVX-512 path on this CPU: "
                    "native and portable are the same numerics here")
def test_native_numerics_are_kept_on_request_and_recorded():
    r = _zero_action(**{numerics.NUMERICS_VARIABLE: "native"})
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["numerics"].startswith("native (")
    assert out["numerics"] == f"native ({', '.join(native_paths())})"


def test_results_scores_again_a_cached_evaluation_it_cannot_use(tmp_path, monkeypatch):
    """A run's cached suite evaluation stands unless it is unreadable (a warning naming the
    file) or was made in native numerics while results runs portable; the new one replaces
    it atomically. Without the model to score, an unreadable cache is a clear error."""
    from airship_gym.benchmark import results

    scored = []
    monkeypatch.setattr(results, "_summary", lambda policy, env_id, episodes: scored.append(
        policy) or {"mean_return": 1.5, "numerics": "portable"})
    monkeypatch.setattr(results, "numerics_mode", lambda: "portable")
    run = tmp_path / "ppo_s0"
    run.mkdir()
    (run / "model.zip").write_bytes(b"weights")
    cache = results._cache(run, 20)
    cache.write_text(json.dumps({"mean_return": 2.5}))           # no mode recorded: stands
    assert results.run_eval(run, "FlexAirshipGust-v3", 20)["mean_return"] == 2.5
    cache.write_text(json.dumps({"mean_return": 2.5, "numerics": "native (X86_V4)"}))
    assert results.run_eval(run, "FlexAirshipGust-v3", 20)["mean_return"] == 1.5
    assert json.loads(cache.read_text())["numerics"] == "portable" and len(scored) == 1
    assert not list(run.glob("*.tmp"))
    cache.write_text("{not json")
    with pytest.warns(UserWarning, match=f"{cache.name}: unreadable"):
        assert results.run_eval(run, "FlexAirshipGust-v3", 20)["mean_return"] == 1.5
    (run / "model.zip").unlink()
    cache.write_text("{not json")
    with pytest.raises(ValueError, match=f"{cache.name}: unreadable .* no model.zip"):
        results.run_eval(run, "FlexAirshipGust-v3", 20)
    cache.write_text(json.dumps({"mean_return": 2.5, "numerics": "native (X86_V4)"}))
    assert results.run_eval(run, "FlexAirshipGust-v3", 20)["mean_return"] == 2.5  # archived
