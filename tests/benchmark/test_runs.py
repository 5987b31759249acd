"""Run folders cannot run code or lose work: only files a sealed manifest vouches for are
unpickled (symlinks resolved, the bytes checked), a typed marker or a forged manifest is no
seal, an existing run is never overwritten without --overwrite, an output folder is proved
writable before any episode runs, and rejected hyperparameters leave no folder behind."""

import json
import os
import pickle
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from _inprocess import run_script, without_compile_notice

from airship_gym.benchmark import runs
from airship_gym.benchmark.policies import SB3Policy, load_policy
from airship_gym.benchmark.runs import MANIFEST, UntrustedFileError, seal, untrusted_reason

ROOT = Path(__file__).resolve().parents[2]
PY = sys.executable
SMALL = ("--algo", "ppo", "--env", "FlexAirshipSpeed-v2", "--n_envs", "2", "--eval_freq",
         "100000", "--checkpoint_freq", "128", "--set",
         "policy_kwargs=dict(net_arch=[8, 8], activation_fn=nn.Tanh),n_steps=64,batch_size=64")


class _Payload:
    """Unpickles by creating ``marker`` (a stand-in for running any code)."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return open, (self.marker, "w")


def _payload(path: Path, marker: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(pickle.dumps(_Payload(marker)))


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A tiny PPO run (in process): 256 steps, checkpoints at 128 and 256, normalised."""
    out = tmp_path_factory.mktemp("runs") / "ppo"
    stdout, _ = run_script("train", *SMALL, "--timesteps", "256", "--out", out)
    assert Path(stdout.strip()) == out
    return out


def test_a_run_is_sealed_and_its_files_verify(run):
    m = json.loads((run / MANIFEST).read_text())
    for f in ("model.zip", "vecnormalize.pkl", "config.json", "meta.json",
              "checkpoints/model_256_steps.zip", "checkpoints/model_vecnormalize_128_steps.pkl"):
        assert f in m["files"], f
        assert untrusted_reason(run / f) is None
    assert not any(f.startswith("tb/") for f in m["files"])
    assert untrusted_reason(run) is None and runs.is_sealed(run)
    for path in (run / "model.zip", run / "checkpoints" / "model_256_steps.zip"):
        assert load_policy(str(path)).model.num_timesteps == 256
    assert load_policy(str(run / "model.zip")).norm is not None


def test_a_symlinked_model_is_paired_with_its_own_statistics_only(run, tmp_path):
    """<dir>/model.zip a link to a genuine run's model, <dir>/vecnormalize.pkl a payload:
    the statistics are those beside the model's real location; the payload is never read."""
    marker = tmp_path / "marker"
    d = tmp_path / "linked"
    d.mkdir()
    (d / "model.zip").symlink_to(run / "model.zip")
    _payload(d / "vecnormalize.pkl", marker)
    p = SB3Policy(str(d / "model.zip"))
    with open(run / "vecnormalize.pkl", "rb") as fh:
        genuine = pickle.load(fh)
    assert np.array_equal(p.norm.mean, genuine.obs_rms.mean)
    assert not marker.exists()
    # the same for a checkpoint and its statistics
    (d / "model_256_steps.zip").symlink_to(run / "checkpoints" / "model_256_steps.zip")
    _payload(d / "model_vecnormalize_256_steps.pkl", marker)
    SB3Policy(str(d / "model_256_steps.zip"))
    assert not marker.exists()


def test_a_run_is_scored_without_unpickling_anything(run, tmp_path):
    """A copy without its seal (as an archive or another machine holds it), beside payload
    pickles: the model is loaded with SB3's pickled entries rebuilt from config.json and the
    env, the statistics from their JSON, and it acts exactly as the sealed original."""
    marker = tmp_path / "marker"
    copy = tmp_path / "archived"
    copy.mkdir()
    for f in ("model.zip", "vecnormalize.json", "config.json"):
        shutil.copy(run / f, copy / f)
    _payload(copy / "vecnormalize.pkl", marker)
    assert untrusted_reason(copy / "model.zip") is not None        # not sealed
    safe = SB3Policy(str(copy / "model.zip"))
    sealed = SB3Policy(str(run / "model.zip"))
    assert not safe.unpickled and not marker.exists() and sealed.unpickled is False
    with open(run / "vecnormalize.pkl", "rb") as fh:
        stats = pickle.load(fh)
    obs = np.random.default_rng(0).normal(size=(16, 23)).astype(np.float32)
    for o in obs:
        assert np.array_equal(safe.norm.normalize_obs(o), stats.normalize_obs(o))
        assert np.array_equal(safe.act(o), sealed.act(o))
    # without the JSON the statistics are a pickle again, and the seal is needed
    (copy / "vecnormalize.json").unlink()
    with pytest.raises(UntrustedFileError):
        SB3Policy(str(copy / "model.zip"))
    assert not marker.exists()


def test_a_changed_file_of_a_run_is_refused(run, tmp_path):
    copy = shutil.copytree(run, tmp_path / "copy")
    assert load_policy(str(copy / "model.zip")).norm is not None      # a copy verifies
    marker = tmp_path / "marker"
    _payload(copy / "vecnormalize.pkl", marker)
    (copy / "vecnormalize.json").unlink()        # the statistics only as the pickle
    with pytest.raises(UntrustedFileError, match="differs from the file"):
        load_policy(str(copy / "model.zip"))
    assert not marker.exists()
    # a file not in the manifest, anywhere below the run folder
    _payload(copy / "a" / "b" / "vecnormalize.pkl", marker)
    (copy / "a" / "b" / "model.zip").write_bytes((run / "model.zip").read_bytes())
    with pytest.raises(UntrustedFileError, match="is not in"):
        load_policy(str(copy / "a" / "b" / "model.zip"))
    # a link inside the folder to a file outside it is resolved, and refused there
    (copy / "checkpoints" / "model_vecnormalize_128_steps.pkl").unlink()
    (copy / "checkpoints" / "model_vecnormalize_128_steps.json").unlink()
    (copy / "checkpoints" / "model_vecnormalize_128_steps.pkl").symlink_to(
        copy / "a" / "b" / "vecnormalize.pkl")
    with pytest.raises(UntrustedFileError):
        load_policy(str(copy / "checkpoints" / "model_128_steps.zip"))
    assert not marker.exists()


def test_a_typed_marker_or_a_forged_manifest_is_no_seal(run, tmp_path):
    marker = tmp_path / "marker"
    forged = tmp_path / "forged"
    forged.mkdir()
    (forged / "meta.json").write_text(json.dumps({"airship_gym_run": 1}))
    shutil.copy(run / "model.zip", forged / "model.zip")
    _payload(forged / "vecnormalize.pkl", marker)
    assert "holds a manifest.json" in untrusted_reason(forged / "model.zip")
    # a manifest with the right sha256 values but sealed with another key
    seal(forged)
    key = Path(os.environ["AIRSHIP_GYM_RUN_KEY"])
    saved = key.read_bytes()
    try:
        key.write_bytes(bytes(32))
        reason = untrusted_reason(forged / "model.zip")
    finally:
        key.write_bytes(saved)
    assert "not sealed with this user's run-folder key" in reason
    (forged / MANIFEST).unlink()
    # a link to a genuine run's manifest
    (forged / MANIFEST).symlink_to(run / MANIFEST)
    assert "holds no manifest.json of its own" in untrusted_reason(forged / "model.zip")
    # meta.json a link to a genuine one: still no seal
    (forged / "meta.json").unlink()
    (forged / "meta.json").symlink_to(run / "meta.json")
    with pytest.raises(UntrustedFileError):
        load_policy(str(forged / "model.zip"))
    assert not marker.exists()


def test_the_command_line_refuses_before_any_policy_runs(run, tmp_path):
    marker = tmp_path / "marker"
    loose = tmp_path / "downloaded"
    loose.mkdir()
    shutil.copy(run / "model.zip", loose / "model.zip")
    _payload(loose / "vecnormalize.pkl", marker)
    r = subprocess.run([PY, str(ROOT / "scripts" / "evaluate.py"), "--env",
                        "FlexAirshipSpeed-v2", "--episodes", "1", "--json", "--policy",
                        f"zero,{loose / 'model.zip'}"], capture_output=True, text=True,
                       timeout=600)
    err = without_compile_notice(r.stderr)
    assert r.returncode == 2 and r.stdout == ""
    assert err.startswith(f"evaluate: error: refusing to load {loose / 'model.zip'}")
    assert "pickle" in err and "--trust_files" in err
    assert "Traceback" not in err and len(err.splitlines()) == 1
    assert not marker.exists()


def test_trust_files_loads_a_folder_without_a_seal(run, tmp_path):
    loose = tmp_path / "copied"
    loose.mkdir()
    for f in ("model.zip", "vecnormalize.pkl"):
        shutil.copy(run / f, loose / f)
    stdout, _ = run_script("evaluate", "--env", "FlexAirshipSpeed-v2", "--episodes", 1,
                           "--json", "--policy", loose / "model.zip", "--trust_files")
    out = json.loads(stdout)
    assert out["policy"] == "copied" and out["episodes"] == 1 and np.isfinite(out["mean_return"])


def test_resume_refuses_an_unsealed_or_changed_folder(run, tmp_path):
    marker = tmp_path / "marker"
    copy = shutil.copytree(run, tmp_path / "resumed")
    _payload(copy / "checkpoints" / "model_vecnormalize_256_steps.pkl", marker)
    before = sorted(p.name for p in (copy / "checkpoints").iterdir())
    _, err = run_script("train", *SMALL, "--timesteps", "384", "--resume", copy, expect=2)
    assert "refusing to load" in err and "model_vecnormalize_256_steps.pkl" in err
    assert not marker.exists()
    assert sorted(p.name for p in (copy / "checkpoints").iterdir()) == before
    _, err = run_script("train", *SMALL, "--resume", tmp_path / "missing", expect=2)
    assert "no such run folder" in err


def test_resume_continues_a_sealed_run_and_reseals_it(run, tmp_path):
    copy = shutil.copytree(run, tmp_path / "resumed")
    run_script("train", *SMALL, "--timesteps", "384", "--resume", copy)
    assert (copy / "checkpoints" / "model_384_steps.zip").exists()
    assert untrusted_reason(copy / "checkpoints" / "model_384_steps.zip") is None
    assert json.loads((copy / "meta.json").read_text())["timesteps"] == 384


def test_an_existing_run_is_not_overwritten_without_the_flag(run, tmp_path):
    copy = shutil.copytree(run, tmp_path / "old")
    before = {p: p.read_bytes() for p in copy.rglob("*") if p.is_file()}
    _, err = run_script("train", *SMALL, "--timesteps", "128", "--out", copy, expect=2)
    assert "exists and is not empty" in err and "--resume" in err and "--overwrite" in err
    assert {p: p.read_bytes() for p in copy.rglob("*") if p.is_file()} == before
    # --overwrite replaces the run whole: none of the old checkpoints stay
    run_script("train", *SMALL, "--timesteps", "128", "--out", copy, "--overwrite")
    assert sorted(p.name for p in (copy / "checkpoints").glob("model_*_steps.zip")) == \
        ["model_128_steps.zip"]
    assert json.loads((copy / "meta.json").read_text())["timesteps"] == 128
    # a folder that is not a run is never emptied
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    _, err = run_script("train", *SMALL, "--out", mine, "--overwrite", expect=2)
    assert "refusing to empty it" in err and (mine / "notes.txt").read_text() == "keep"


def test_an_output_folder_that_cannot_be_written_stops_before_any_episode(tmp_path,
                                                                          monkeypatch):
    from airship_gym.benchmark import report

    def never(*a, **k):
        raise AssertionError("an episode ran before the output folder was checked")

    monkeypatch.setattr(report, "evaluate", never)
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    _, err = run_script("evaluate", "--policy", "zero,pid", "--env", "FlexAirshipSpeed-v2",
                        "--episodes", 1, "--out", blocker / "out", expect=2)
    assert "cannot be written" in err and str(blocker / "out") in err


@pytest.mark.parametrize("bad,words", [("n_steps=0", "rejects the hyperparameters"),
                                       ("device=cuda", "set by the training itself"),
                                       ("n_envs=0", "n_envs must be a positive integer"),
                                       ("learning_rate=fast", "rejects the hyperparameters")])
def test_rejected_hyperparameters_leave_no_run_folder(bad, words, tmp_path):
    out = tmp_path / "run"
    _, err = run_script("train", "--algo", "ppo", "--env", "FlexAirshipSpeed-v2", "--out", out,
                        "--set", bad, expect=2)
    assert words in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


def test_resume_passes_over_a_checkpoint_the_seal_does_not_list(run, tmp_path):
    """A run stopped while writing a checkpoint leaves files the seal does not list yet: the
    resume continues from the latest listed checkpoint instead of refusing the folder."""
    copy = shutil.copytree(run, tmp_path / "stopped")
    (copy / "checkpoints" / "model_9984_steps.zip").write_bytes(b"half written")
    run_script("train", *SMALL, "--timesteps", "384", "--resume", copy)
    assert (copy / "checkpoints" / "model_384_steps.zip").exists()
    assert json.loads((copy / "meta.json").read_text())["timesteps"] == 384
