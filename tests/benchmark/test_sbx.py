"""``train --backend sbx``: sbx (SB3's JAX port) as the learner library. The refusals run
everywhere; the training tests need the ``[jax]`` extra (``pip install '.[jax]'``) and are
skipped without it (make venv does not install JAX)."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from _inprocess import run_script

from airship_gym.benchmark import zoo
from airship_gym.benchmark.training import TrainArgs, train
from airship_gym.benchmark.zoo import ConfigError


def test_the_sbx_backend_without_sbx_names_the_extra_and_makes_no_folder(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "sbx", None)          # import sbx raises ImportError
    with pytest.raises(ConfigError, match=r"pip install 'airship_gym\[jax\]'"):
        zoo.algo_class("sac", "sbx")
    out = tmp_path / "run"
    with pytest.raises(ConfigError, match="needs sbx-rl and JAX"):
        train(TrainArgs(algo="sac", backend="sbx", env="FlexAirshipSpeed-v2", out=str(out)))
    assert not out.exists()


@pytest.mark.parametrize(("algo", "backend", "words"), [
    ("ppo_lag", "sbx", "sbx offers ppo, sac, tqc, crossq; ppo_lag is trained with --backend sb3"),
    ("ppo_res", "sbx", "ppo_res is trained with --backend sb3"),
    ("ppo", "torch", "backend must be one of ('sb3', 'sbx'), got 'torch'"),
])
def test_a_backend_that_lacks_the_algorithm_is_refused_in_one_line(algo, backend, words,
                                                                   tmp_path):
    _, err = run_script("train", "--algo", algo, "--backend", backend, "--env",
                        "FlexAirshipGustSafe-v3", "--out", tmp_path / "run", expect=2)
    assert words in err and not (tmp_path / "run").exists()


def test_resume_refuses_a_run_of_the_other_backend(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.json").write_text(json.dumps(
        {"hyperparameters": {"n_envs": 1},
         "args": {"algo": "sac", "env": "FlexAirshipSpeed-v2", "backend": "sbx"}}))
    _, err = run_script("train", "--algo", "sac", "--env", "FlexAirshipSpeed-v2", "--resume",
                        run, "--trust_files", expect=2)
    assert "the run is --backend 'sbx', not 'sb3'" in err


def test_torch_activations_become_the_flax_functions_of_the_same_name():
    linen = pytest.importorskip("flax.linen")
    import torch

    out = zoo.sbx_policy_kwargs({"net_arch": [64, 64], "activation_fn": torch.nn.ReLU})
    assert out == {"net_arch": [64, 64], "activation_fn": linen.relu}
    assert zoo.sbx_policy_kwargs(zoo.parse_kwargs("dict(activation_fn=nn.Tanh)", "k")) == \
        {"activation_fn": linen.tanh}
    with pytest.raises(ConfigError, match="torch.optim.adam.Adam has no sbx counterpart"):
        zoo.sbx_policy_kwargs({"optimizer_class": torch.optim.Adam})


def _train(*args) -> Path:
    out, _ = run_script("train", *args)
    return Path(out.strip().splitlines()[-1])


def test_sbx_sac_trains_resumes_and_is_scored_from_its_sealed_run(tmp_path):
    sbx = pytest.importorskip("sbx")
    from airship_gym.benchmark.policies import SB3Policy

    sac = ("--algo", "sac", "--backend", "sbx", "--env", "FlexAirshipSpeed-v2", "--n_envs",
           "2", "--set", "learning_starts=100,buffer_size=5000,"
                         "env_kwargs=dict(episode_seconds=20.0)",
           "--eval_freq", "300", "--eval_episodes", "1", "--checkpoint_freq", "200")
    run = _train(*sac, "--timesteps", "400", "--out", tmp_path / "sac")
    meta = json.loads((run / "meta.json").read_text())
    assert meta["backend"] == "sbx" and meta["sbx"] == sbx.__version__ and meta["jax"]
    assert "intra_op_parallelism_threads=1" in meta["xla_flags"]
    assert (run / "checkpoints" / "model_replay_buffer_400_steps.pkl").exists()
    (run / "model.zip").unlink()                       # interrupted after the checkpoint
    _train("--algo", "sac", "--backend", "sbx", "--env", "FlexAirshipSpeed-v2",
           "--timesteps", "600", "--resume", run)
    assert json.loads((run / "meta.json").read_text())["timesteps"] == 600
    assert np.load(run / "eval" / "evaluations.npz")["timesteps"].tolist() == [300, 600]
    # sbx pickles its flax policy inside the zip: loaded only through the run's seal
    policy = SB3Policy(str(run / "model.zip"))
    assert policy.unpickled and isinstance(policy.model, sbx.SAC)
    out = json.loads(run_script("evaluate", "--policy", run / "model.zip", "--env",
                                "FlexAirshipSpeed-v2", "--split", "validation",
                                "--episodes", 1, "--json")[0])
    assert np.isfinite(out["mean_return"])
    (run / "manifest.json").unlink()                   # no seal: refused without --trust_files
    _, err = run_script("evaluate", "--policy", run / "model.zip", "--env",
                        "FlexAirshipSpeed-v2", "--episodes", 1, expect=2)
    assert "manifest.json" in err


def test_sbx_ppo_trains_with_the_published_network(tmp_path):
    sbx = pytest.importorskip("sbx")
    run = _train("--algo", "ppo", "--backend", "sbx", "--env", "FlexAirshipSpeed-v2",
                 "--n_envs", "2", "--timesteps", "512", "--set",
                 "n_steps=128,batch_size=64,n_epochs=2,"
                 "policy_kwargs=dict(net_arch=[32, 32], activation_fn=nn.Tanh)",
                 "--eval_freq", "256", "--eval_episodes", "1", "--out", tmp_path / "ppo")
    model = sbx.PPO.load(run / "model.zip")
    assert model.policy.net_arch_pi == [32, 32]
    assert json.loads((run / "config.json").read_text())["args"]["backend"] == "sbx"


def test_sbx_runs_get_folders_of_their_own_name():
    """The results group run folders by the name before ``_s<seed>``: an sbx run is a row of
    its own (``SAC_JAX``), not a seed of the SB3 row."""
    from airship_gym.benchmark.training import run_name

    assert run_name(TrainArgs(algo="sac")) == "sac"
    assert run_name(TrainArgs(algo="sac", backend="sbx")) == "sac_jax"
    assert f"{run_name(TrainArgs(algo='tqc', backend='sbx'))}_s3".split("_s")[0] == "tqc_jax"
