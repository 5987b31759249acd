"""Untrusted config strings are parsed, never evaluated (airship_gym.benchmark.zoo: the zoo
configs and train --set); values a learner would reject stop before a run folder is made."""

import subprocess
import sys
from pathlib import Path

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

from _inprocess import without_compile_notice  # noqa: E402

from airship_gym.benchmark import zoo  # noqa: E402
from airship_gym.benchmark import zoo as train  # noqa: E402  (load_config, apply_set, ...)
from airship_gym.benchmark.zoo import ConfigError, parse_expr, split_top_level  # noqa: E402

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
    assert r.stderr.startswith("train: error: env_kwargs: ") and words in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.splitlines()) == 1
    assert not marker.exists() and not out.exists()


@pytest.mark.parametrize("key", ["policy_kwargs", "normalize"])
def test_train_cli_rejects_hostile_policy_kwargs_and_normalize(key, tmp_path):
    marker = tmp_path / "marker"
    payload, _ = _hostile(marker)["module builtins"]
    r = _run([PY, str(ROOT / "scripts" / "train.py"), "--algo", "sac", "--out",
              str(tmp_path / "run"), "--set", f"{key}={payload}"], timeout=120)
    assert r.returncode == 2 and r.stderr.startswith(f"train: error: {key}: ")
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

    for name in zoo.ALLOWED_NAMES:
        cls = parse_expr(name)
        assert isinstance(cls, type) and (issubclass(cls, torch.nn.Module)
                                          or issubclass(cls, torch.optim.Optimizer)), name
    for spelling in ("nn.SiLU", "th.nn.SiLU", "torch.nn.SiLU"):
        assert parse_expr(spelling) is torch.nn.SiLU


def test_parse_kwargs_wants_a_dict_of_plain_data():
    assert zoo.parse_kwargs({"a": [1, {"b": None}]}, "env_kwargs") == {"a": [1, {"b": None}]}
    for bad in ("[64, 64]", "7", {"a": object()}, {"a": [[[[[[[[[[[[[[1]]]]]]]]]]]]]]}):
        with pytest.raises(ConfigError, match="env_kwargs"):
            zoo.parse_kwargs(bad, "env_kwargs")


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
    import yaml

    from airship_gym.benchmark import search as sweep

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
