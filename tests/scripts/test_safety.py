"""Untrusted input (issue 13): config strings are parsed, never evaluated (scripts/_safety.py,
train.py --set), and pickled files load only from run folders written by train.py
(evaluate.py, train.py --resume) unless --trust_files."""

import json
import pickle
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
PY = sys.executable


def _run(cmd, **kw) -> subprocess.CompletedProcess:
    """subprocess.run(cmd, capture_output=True, text=True), stderr without the one-line
    compile notice that a fresh numba cache prints in its first process (the checks below
    want exactly the script's own error line)."""
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    r.stderr = without_compile_notice(r.stderr)
    return r
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

import _safety  # noqa: E402
import train  # noqa: E402
from _inprocess import run_script, without_compile_notice  # noqa: E402
from _safety import (  # noqa: E402
    ConfigError,
    UntrustedFileError,
    check_trusted,
    parse_expr,
    split_top_level,
    untrusted_reason,
)

# ---------------------------------------------------------------------------------------------
# config strings


def _hostile(marker: Path) -> dict:
    """{name: (payload, words of the error)}; the first ones run ``touch marker`` under eval."""
    touch = f"'touch {marker}'"
    return {
        "subclasses walk": (
            "dict(x=[c for c in ().__class__.__base__.__subclasses__() if c.__name__ == "
            f"'_wrap_close'][0].__init__.__globals__['system']({touch}))", "call of"),
        "module builtins": (f"nn.__builtins__['__import__']('os').system({touch})", "call of"),
        "import": (f"__import__('os').system({touch})", "call of"),
        "lambda": (f"lambda: __import__('os').system({touch})", "lambda"),
        "f-string": (f"f'{{__import__(\"os\").system(\"touch {marker}\")}}'", "f-string"),
        "subclasses": ("().__class__.__base__.__subclasses__()", "call of '().__class__"),
        "bare dunder": ("dict(a=__import__)", "dunder name '__import__'"),
        "dunder of an allowed class": ("dict(a=nn.ReLU.__init__)", "dunder name '__init__'"),
        "attribute chain": ("dict(a=nn.modules.activation)", "the name 'nn.modules.activation'"),
        "attribute of a literal": ("dict(a=''.join)", "attribute 'join'"),
        "list comprehension": ("[x for x in (1, 2)]", "comprehension"),
        "generator": ("dict(a=(x for x in ()))", "comprehension"),
        "dict comprehension": ("{k: 1 for k in 'ab'}", "comprehension"),
        "call of print": ("dict(a=print('x'))", "call of 'print'"),
        "call of getattr": ("getattr(nn, 'ReLU')", "call of 'getattr'"),
        "call of an allowed class": ("dict(a=nn.ReLU())", "call of 'nn.ReLU'"),
        "dict positional": ("dict([('a', 1)])", "positional arguments"),
        "** in dict()": ("dict(**{'a': 1})", "** unpacking"),
        "** in {}": ("{**{'a': 1}}", "** unpacking"),
        "* in a list": ("dict(a=[*'ab'])", "* unpacking"),
        "subscript": ("dict(a=[1, 2][0])", "subscript"),
        "power": ("dict(a=9**9**9)", "operator"),
        "walrus": ("dict(a=(b := 1))", ":="),
        "conditional": ("dict(a=1 if 1 else 2)", "conditional"),
        "bytes": ("dict(a=b'x')", "bytes literal"),
        "deep nesting": ("dict(a=" * 20 + "1" + ")" * 20, "nests more than"),
        "huge nesting": ("[" * 1000 + "]" * 1000, "not a Python expression"),
        "too long": ("[" + "1, " * 3000 + "1]", "characters, more than"),
    }


HOSTILE = sorted(_hostile(Path("/nonexistent/marker")))


@pytest.mark.parametrize("name", HOSTILE)
def test_parser_rejects_hostile_strings(name, tmp_path):
    marker = tmp_path / "marker"
    payload, words = _hostile(marker)[name]
    with pytest.raises(ConfigError) as exc:
        parse_expr(payload, "env_kwargs")
    msg = str(exc.value)
    assert msg.startswith("env_kwargs: ") and words in msg, msg
    assert not marker.exists()
    assert isinstance(exc.value, ValueError)


@pytest.mark.parametrize("name", HOSTILE)
def test_train_cli_rejects_hostile_set_values_cleanly(name, tmp_path):
    """A clean one-line error, exit status 2, no side effect and no run folder."""
    marker = tmp_path / "marker"
    payload, words = _hostile(marker)[name]
    out = tmp_path / "run"
    r = _run([PY, str(ROOT / "scripts" / "train.py"), "--env", "FlexAirshipSpeed-v0",
              "--out", str(out), "--set", f"n_steps=64,env_kwargs={payload}"], timeout=120)
    assert r.returncode == 2, r.stderr[-2000:]
    assert r.stderr.startswith("train.py: error: env_kwargs: ") and words in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.splitlines()) == 1
    assert not marker.exists() and not out.exists()


@pytest.mark.parametrize("key", ["policy_kwargs", "normalize"])
def test_train_cli_rejects_hostile_policy_kwargs_and_normalize(key, tmp_path):
    marker = tmp_path / "marker"
    payload, _ = _hostile(marker)["module builtins"]
    r = _run([PY, str(ROOT / "scripts" / "train.py"), "--algo", "sac", "--out",
              str(tmp_path / "run"), "--set", f"{key}={payload}"], timeout=120)
    assert r.returncode == 2 and r.stderr.startswith(f"train.py: error: {key}: ")
    assert "Traceback" not in r.stderr and not marker.exists()


def test_parser_reads_the_zoo_forms():
    import torch

    assert parse_expr("dict(net_arch=[64, 64], activation_fn=nn.ReLU)") == \
        {"net_arch": [64, 64], "activation_fn": torch.nn.ReLU}
    assert parse_expr("dict(net_arch=[64, 64], activation_fn=nn.ReLU)")["activation_fn"] \
        is torch.nn.ReLU
    assert parse_expr("dict(reward_weights=dict(failure=0.2))") == \
        {"reward_weights": {"failure": 0.2}}
    assert parse_expr("{'norm_obs': True, 'norm_reward': False}") == \
        {"norm_obs": True, "norm_reward": False}
    assert parse_expr("dict(log_std_init=-2, ortho_init=False, net_arch=dict(pi=[256, 256], "
                      "vf=[256, 256]))") == \
        {"log_std_init": -2, "ortho_init": False,
         "net_arch": {"pi": [256, 256], "vf": [256, 256]}}
    assert parse_expr("dict(a=-1.5e-3, b=+3, c=None, d=(1, -2), e='x', f=[], g={})") == \
        {"a": -1.5e-3, "b": 3, "c": None, "d": (1, -2), "e": "x", "f": [], "g": {}}
    assert parse_expr("{1: 'a', 'b': {'c': [1, {'d': -0.5}]}}") == \
        {1: "a", "b": {"c": [1, {"d": -0.5}]}}
    assert parse_expr("dict(activation_fn=th.nn.Tanh, optimizer_class=th.optim.Adam, "
                      "optimizer_kwargs=dict(eps=1e-5))") == \
        {"activation_fn": torch.nn.Tanh, "optimizer_class": torch.optim.Adam,
         "optimizer_kwargs": {"eps": 1e-5}}
    assert parse_expr("torch.nn.ELU") is torch.nn.ELU
    assert parse_expr(" -7\n") == -7
    assert parse_expr("'dict(a=1)'") == "dict(a=1)"      # a string stays a string


def test_every_allowed_name_is_an_activation_or_optimizer_class():
    import torch

    for name in _safety.ALLOWED_NAMES:
        cls = parse_expr(name)
        assert isinstance(cls, type) and (issubclass(cls, torch.nn.Module)
                                          or issubclass(cls, torch.optim.Optimizer)), name
    for spelling in ("nn.SiLU", "th.nn.SiLU", "torch.nn.SiLU"):
        assert parse_expr(spelling) is torch.nn.SiLU


def test_parse_kwargs_wants_a_dict_of_plain_data():
    assert _safety.parse_kwargs({"a": [1, {"b": None}]}, "env_kwargs") == {"a": [1, {"b": None}]}
    for bad in ("[64, 64]", "7", {"a": object()}, {"a": [[[[[[[[[[[[[[1]]]]]]]]]]]]]]}):
        with pytest.raises(ConfigError, match="env_kwargs"):
            _safety.parse_kwargs(bad, "env_kwargs")


def test_the_repository_configs_parse():
    import yaml

    files = sorted((ROOT / "configs" / "train").glob("*.yml"))
    # every algorithm's file, and the others (ppo_tuned.yml, for --config)
    assert {f.stem for f in files} >= set(train.ALGOS) | {"ppo_tuned"}
    for f in files:
        for env_id in yaml.safe_load(f.read_text()):
            env_kw, norm_kw, hp = train.zoo_settings(train.load_config("", env_id, f))
            assert isinstance(env_kw, dict) and isinstance(norm_kw, dict)
    env_kw, norm_kw, hp = train.zoo_settings(train.load_config("sac", "FlexAirshipPitch-v0"))
    assert env_kw == {"reward_weights": {"failure": 0.2}}
    assert norm_kw == {"norm_obs": True, "norm_reward": False}
    assert hp["policy_kwargs"] == {"net_arch": [64, 64]}


def test_split_top_level():
    assert split_top_level("a=1,b=dict(c=[1, 2], d={'e': (3, 4)}),f='x,y',g=\"u,\\\"v\"") == \
        ["a=1", "b=dict(c=[1, 2], d={'e': (3, 4)})", "f='x,y'", 'g="u,\\"v"']
    assert split_top_level("") == [""]
    for bad in ("a=(1", "a=1)", "a=[1)", "a='x"):
        with pytest.raises(ConfigError):
            split_top_level(bad)


def test_set_splits_only_at_top_level_commas():
    cfg = train.apply_set({"n_steps": 256}, "policy_kwargs=dict(net_arch=[64,64]),"
                          "learning_starts=200,normalize={'norm_obs': True, 'norm_reward': "
                          "False},gamma=0.98")
    assert cfg == {"n_steps": 256, "policy_kwargs": "dict(net_arch=[64,64])",
                   "learning_starts": 200, "normalize": "{'norm_obs': True, 'norm_reward': False}",
                   "gamma": 0.98}
    env_kw, norm_kw, hp = train.zoo_settings(cfg)
    assert hp["policy_kwargs"] == {"net_arch": [64, 64]} and hp["learning_starts"] == 200
    assert norm_kw == {"norm_obs": True, "norm_reward": False} and env_kw == {}
    assert train.zoo_settings(train.apply_set({}, "normalize=false"))[1] is None
    assert train.zoo_settings(train.apply_set({}, "normalize=true"))[1] == {}
    assert train.zoo_settings(train.apply_set({}, "env_kwargs=null"))[0] == {}
    for bad in ("learning_starts", "=1", "a b=1", "policy_kwargs=dict(net_arch=[64,64]",
                "when=2001-01-01", "x=[" + "1," * 40000 + "1]"):
        with pytest.raises(ConfigError):
            train.apply_set({}, bad)


def test_sweep_search_splits_like_set_and_its_values_round_trip():
    pytest.importorskip("ray.tune")
    import sweep
    import yaml

    space = sweep.parse_search("learning_rate=loguniform(1e-4,1e-3),policy_kwargs=choice("
                               "'dict(net_arch=[64, 64])','dict(net_arch=[256,256])'),"
                               "n_epochs=choice(5,10)")
    assert (space["learning_rate"].lower, space["learning_rate"].upper) == (1e-4, 1e-3)
    assert space["policy_kwargs"].categories == ["dict(net_arch=[64, 64])",
                                                 "dict(net_arch=[256,256])"]
    assert space["n_epochs"].categories == [5, 10]
    assert sweep.parse_search("gamma=grid(0.99,0.995)") == {"gamma": {"grid_search":
                                                                      [0.99, 0.995]}}
    with pytest.raises(ConfigError):
        sweep.parse_search("n_epochs=choice(5,[10)")
    with pytest.raises(ConfigError, match="grid"):
        sweep.parse_search("n_epochs=sample(5,10)")
    # a trial's sampled values come back through --set unchanged
    hp = {"learning_rate": 1e-05, "gamma": 0.98, "n_epochs": 5,
          "policy_kwargs": "dict(net_arch=[64, 64])"}
    cfg = train.apply_set({}, ",".join(f"{k}={sweep._set_value(v)}" for k, v in hp.items()))
    assert cfg == hp and isinstance(yaml.safe_load(sweep._set_value(1e-05)), float)


# ---------------------------------------------------------------------------------------------
# pickled files

FIRST_META = {"git": "0" * 40, "seed": 0, "command": ["scripts/train.py"],
              "python": "3.11.7", "sb3": "2.3.0", "torch": "2.3.0",
              "machine": "x86_64, 2 cores"}     # what the first train.py wrote


def _folder(path: Path, meta=None, files=("model.zip",)) -> Path:
    path.mkdir(parents=True)
    if meta is not None:
        (path / "meta.json").write_text(meta if isinstance(meta, str) else json.dumps(meta))
    for f in files:
        (path / f).parent.mkdir(parents=True, exist_ok=True)
        (path / f).write_bytes(b"not loaded")
    return path


def test_run_folder_marks(tmp_path):
    new = _folder(tmp_path / "new", {_safety.RUN_MARK: _safety.RUN_FORMAT, "seed": 0},
                  ("model.zip", "eval/best_model.zip", "checkpoints/model_512_steps.zip",
                   "a/b/model.zip"))
    for f in ("model.zip", "eval/best_model.zip", "checkpoints/model_512_steps.zip"):
        assert _safety.run_folder(new / f) == new.resolve()
        assert untrusted_reason(new / f) is None
    assert untrusted_reason(new) is None
    assert "neither its folder nor the one above" in untrusted_reason(new / "a" / "b" / "model.zip")
    assert untrusted_reason(_folder(tmp_path / "legacy", FIRST_META) / "model.zip") is None
    for i, meta in enumerate(({"seed": 0}, [], "{not json", {_safety.RUN_MARK: True},
                              {_safety.RUN_MARK: "1"}, dict(FIRST_META, seed="0"))):
        reason = untrusted_reason(_folder(tmp_path / f"junk{i}", meta) / "model.zip")
        assert reason and "meta.json" in reason, meta
    loose = _folder(tmp_path / "loose") / "model.zip"
    with pytest.raises(UntrustedFileError) as exc:
        check_trusted(loose)
    msg = str(exc.value)
    assert str(loose) in msg and "pickle" in msg and "--trust_files" in msg
    check_trusted(loose, trust=True)


class _Payload:
    """Unpickles by creating ``marker`` (a stand-in for running any code)."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return open, (self.marker, "w")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A tiny PPO run of train.py's CLI (in-process): 256 steps, checkpoints at 128 and 256."""
    out = tmp_path_factory.mktemp("safety") / "ppo"
    rc = train.main(["--algo", "ppo", "--env", "FlexAirshipSpeed-v0", "--timesteps", "256",
                     "--n_envs", "2", "--eval_freq", "100000", "--checkpoint_freq", "128",
                     "--out", str(out), "--set", "policy_kwargs=dict(net_arch=[8, 8], "
                     "activation_fn=nn.Tanh),n_steps=64,batch_size=64"])
    assert rc == 0
    return out


def test_set_values_reach_the_model_and_meta_marks_the_run(run):
    import stable_baselines3 as sb3
    import torch

    model = sb3.PPO.load(run / "model.zip", device="cpu")
    assert model.policy_kwargs["net_arch"] == [8, 8]
    assert model.policy_kwargs["activation_fn"] is torch.nn.Tanh
    assert model.n_steps == 64 and model.batch_size == 64
    assert json.loads((run / "meta.json").read_text())[_safety.RUN_MARK] == _safety.RUN_FORMAT
    hp = json.loads((run / "config.json").read_text())["hyperparameters"]
    assert hp["policy_kwargs"] == "dict(net_arch=[8, 8], activation_fn=nn.Tanh)"


def _evaluate(*args, cwd):
    return _run([PY, str(ROOT / "scripts" / "evaluate.py"), "--env", "FlexAirshipSpeed-v0",
                 "--episodes", "1", "--json", *map(str, args)], cwd=cwd, timeout=600)


def test_evaluate_refuses_a_model_outside_run_folders(run, tmp_path):
    loose = tmp_path / "downloaded"
    loose.mkdir()
    shutil.copy(run / "model.zip", loose / "model.zip")
    marker = tmp_path / "marker"
    (loose / "vecnormalize.pkl").write_bytes(pickle.dumps(_Payload(marker)))
    r = _evaluate("--policy", f"zero,{loose / 'model.zip'}", cwd=tmp_path)
    assert r.returncode == 2 and r.stdout == ""       # before the zero-action policy ran
    assert r.stderr.startswith(f"evaluate.py: error: refusing to load {loose / 'model.zip'}")
    assert "pickle" in r.stderr and "--trust_files" in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.splitlines()) == 1
    assert not marker.exists()


def test_evaluate_loads_it_with_trust_files(run, tmp_path):
    """In process (the refusal above is the command line's own test, in a fresh process)."""
    loose = tmp_path / "copied"
    loose.mkdir()
    for f in ("model.zip", "vecnormalize.pkl"):
        shutil.copy(run / f, loose / f)
    stdout, _ = run_script("evaluate", "--env", "FlexAirshipSpeed-v0", "--episodes", "1",
                           "--json", "--policy", loose / "model.zip", "--trust_files")
    out = json.loads(stdout)
    assert out["policy"] == "copied" and out["episodes"] == 1 and np.isfinite(out["mean_return"])


def test_evaluate_loads_run_folders_of_train_py_without_the_flag(run, tmp_path):
    import evaluate

    for path in (run / "model.zip", run / "checkpoints" / "model_256_steps.zip"):
        assert evaluate.load_policy(str(path)).model.num_timesteps == 256
    assert evaluate.load_policy(str(run / "model.zip")).norm is not None
    # a run folder of an earlier train.py (meta.json without the mark)
    legacy = shutil.copytree(run, tmp_path / "legacy")
    (legacy / "meta.json").write_text(json.dumps(FIRST_META))
    assert evaluate.load_policy(str(legacy / "model.zip")).norm is not None
    (legacy / "meta.json").write_text(json.dumps({"seed": 0}))
    with pytest.raises(UntrustedFileError):
        evaluate.load_policy(str(legacy / "model.zip"))
    with pytest.raises(UntrustedFileError):
        evaluate.evaluate(str(legacy / "model.zip"), "FlexAirshipSpeed-v0", 1)


RESUME = ("--algo", "ppo", "--env", "FlexAirshipSpeed-v0", "--n_envs", "2", "--eval_freq",
          "100000", "--checkpoint_freq", "128", "--set", "n_steps=64,batch_size=64")


def test_resume_refuses_a_folder_without_this_projects_meta(run, tmp_path):
    copy = shutil.copytree(run, tmp_path / "resumed")
    (copy / "meta.json").unlink()
    marker = tmp_path / "marker"
    (copy / "checkpoints" / "model_vecnormalize_256_steps.pkl").write_bytes(
        pickle.dumps(_Payload(marker)))
    r = _run([PY, str(ROOT / "scripts" / "train.py"), *RESUME, "--timesteps", "384",
              "--resume", str(copy)], timeout=120)
    assert r.returncode == 2 and r.stderr.startswith(f"train.py: error: refusing to load {copy}")
    assert "pickle" in r.stderr and "--trust_files" in r.stderr and "Traceback" not in r.stderr
    assert not marker.exists()
    assert sorted(p.name for p in (copy / "checkpoints").iterdir()) == sorted(
        p.name for p in (run / "checkpoints").iterdir())       # nothing trained or written
    r = subprocess.run([PY, str(ROOT / "scripts" / "train.py"), *RESUME, "--resume",
                        str(tmp_path / "missing")], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "no such run folder" in r.stderr


def test_resume_with_trust_files(run, tmp_path):
    copy = shutil.copytree(run, tmp_path / "resumed")
    (copy / "meta.json").unlink()
    assert train.main([*RESUME, "--timesteps", "384", "--resume", str(copy),
                       "--trust_files"]) == 0
    assert (copy / "checkpoints" / "model_384_steps.zip").exists()
    meta = json.loads((copy / "meta.json").read_text())
    assert meta["timesteps"] == 384 and _safety.RUN_MARK not in meta   # still not trusted
    assert untrusted_reason(copy) is not None
