"""Training configurations in rl-baselines3-zoo format, read without running any of them.

The zoo writes ``policy_kwargs``, ``env_kwargs`` and ``normalize`` as Python expressions
(``"dict(net_arch=[64, 64], activation_fn=nn.ReLU)"``); they come from ``configs/train/*.yml``
and from ``train.py --set``. ``eval``, even with empty builtins, runs whatever such a string
holds (``().__class__.__base__.__subclasses__()`` reaches ``os``), so :func:`parse_expr`
reads them with :mod:`ast` and builds the value itself from the forms the zoo configs use:
numbers (also negative), strings, ``True``/``False``/``None``, lists, tuples, ``{key: value}``
dicts with literal keys, ``dict(name=value, ...)`` (keyword arguments only) and the classes
named in ``ALLOWED_NAMES`` (activation functions ``nn.ReLU``, ``th.nn.Tanh``,
``torch.nn.ELU``, ..., optimizers ``th.optim.Adam``, ...). Anything else (other names or
attributes, dunders, subscripts, calls, lambdas, comprehensions, f-strings, operators, ``*``
or ``**`` unpacking, more than ``MAX_DEPTH`` nested levels or ``MAX_CHARS`` characters)
raises :class:`ConfigError` naming the key and the construct. :func:`split_top_level` splits
``--set`` at the commas outside brackets and quotes.

:func:`load_config`, :func:`apply_set` and :func:`zoo_settings` turn a config file and
``--set`` into the learner's keyword arguments; :func:`check_hyperparameters` refuses values
the learner would reject, before a run folder is made. The command lines print an
:class:`InputError` as one line and exit with status 2.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

MAX_CHARS = 4000      # far above any config string of configs/train (at most 41 characters)
MAX_DEPTH = 12        # nested lists, tuples, dicts and dict(...) calls

ACTIVATIONS = ("ReLU", "ReLU6", "LeakyReLU", "ELU", "SELU", "CELU", "GELU", "SiLU", "Mish",
               "Tanh", "Sigmoid", "Softplus", "Softsign", "Hardtanh", "Hardswish", "Identity")
OPTIMIZERS = ("Adam", "AdamW", "SGD", "RMSprop")
# dotted name in a config string -> (module, attribute); "nn" and "th" as the zoo imports them
ALLOWED_NAMES = {
    **{f"{p}.{a}": ("torch.nn", a) for p in ("nn", "th.nn", "torch.nn") for a in ACTIVATIONS},
    **{f"{p}.{o}": ("torch.optim", o) for p in ("th.optim", "torch.optim") for o in OPTIMIZERS},
}



class InputError(ValueError):
    """Input a script refuses, with a message for the user (the CLIs print it, exit 2)."""


class ConfigError(InputError):
    """A config string or ``--set`` pair outside the accepted forms."""


# ---------------------------------------------------------------------------------------------
# config strings

_FORMS = ("accepted: numbers, strings, True/False/None, lists, tuples, {key: value}, "
          "dict(name=value, ...) and activation or optimizer classes such as nn.ReLU, "
          "th.optim.Adam")


def _dotted(node) -> str | None:
    """``a.b.c`` of a chain of attributes on a name, else None."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if not isinstance(node, ast.Name):
        return None
    parts.append(node.id)
    return ".".join(reversed(parts))


def _describe(node) -> str:
    """What a rejected node is, in words."""
    if isinstance(node, ast.Attribute | ast.Name):
        parts = []
        inner = node
        while isinstance(inner, ast.Attribute):
            parts.append(inner.attr)
            inner = inner.value
        if isinstance(inner, ast.Name):
            parts.append(inner.id)
        dunder = [p for p in reversed(parts) if p.startswith("__") or p.endswith("__")]
        if dunder:
            return f"the dunder name {dunder[0]!r}"
        name = _dotted(node)
        return f"the name {name!r} (not an allowed class)" if name else \
            f"the attribute {node.attr!r} of {_describe(inner)}"
    if isinstance(node, ast.Call):
        return f"a call of {_short(ast.unparse(node.func))}"
    kinds = {ast.Lambda: "a lambda", ast.ListComp: "a comprehension",
             ast.SetComp: "a comprehension", ast.DictComp: "a comprehension",
             ast.GeneratorExp: "a comprehension", ast.JoinedStr: "an f-string",
             ast.FormattedValue: "an f-string", ast.Subscript: "a subscript [...]",
             ast.Starred: "* unpacking", ast.Set: "a set", ast.NamedExpr: "an := assignment",
             ast.IfExp: "a conditional expression", ast.BinOp: "an operator",
             ast.BoolOp: "an operator", ast.Compare: "a comparison",
             ast.UnaryOp: "an operator", ast.Await: "await", ast.Yield: "yield",
             ast.YieldFrom: "yield", ast.Slice: "a slice"}
    for cls, what in kinds.items():
        if isinstance(node, cls):
            return what
    if isinstance(node, ast.Constant):
        r = repr(node.value)
        return f"the {type(node.value).__name__} literal {r if len(r) <= 60 else r[:57] + '...'}"
    return f"the construct {type(node).__name__}"


def _short(text: str) -> str:
    return repr(text if len(text) <= 80 else text[:77] + "...")


def parse_expr(text: str, key: str = "value"):
    """The value of a zoo config string (module docstring: the accepted forms); ``key``
    names the setting in the errors. Never evaluates code; ConfigError on anything else."""
    if not isinstance(text, str):
        raise ConfigError(f"{key}: expected a string, got {type(text).__name__}")
    if len(text) > MAX_CHARS:
        raise ConfigError(f"{key}: {len(text)} characters, more than {MAX_CHARS}")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError) as exc:
        raise ConfigError(f"{key}: {_short(text)} is not a Python expression "
                          f"({type(exc).__name__}: {getattr(exc, 'msg', exc)})") from None

    def reject(node, why=None):
        raise ConfigError(f"{key}: {_short(text)} holds {why or _describe(node)}, which is not "
                          f"allowed ({_FORMS})")

    def value(node, depth):
        if depth > MAX_DEPTH:
            raise ConfigError(f"{key}: {_short(text)} nests more than {MAX_DEPTH} levels")
        if isinstance(node, ast.Constant):
            if node.value is None or isinstance(node.value, bool | int | float | str):
                return node.value
            reject(node)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            v = node.operand
            if isinstance(v, ast.Constant) and isinstance(v.value, int | float) \
                    and not isinstance(v.value, bool):
                return -v.value if isinstance(node.op, ast.USub) else v.value
            reject(node, "a sign on something other than a number")
        if isinstance(node, ast.List | ast.Tuple):
            items = [value(e, depth + 1) if not isinstance(e, ast.Starred) else reject(e)
                     for e in node.elts]
            return items if isinstance(node, ast.List) else tuple(items)
        if isinstance(node, ast.Dict):
            out = {}
            for k, v in zip(node.keys, node.values, strict=True):
                if k is None:
                    reject(v, "** unpacking")
                if not (isinstance(k, ast.Constant) and isinstance(k.value, str | int | float)
                        and not isinstance(k.value, bool)):
                    reject(k, f"a dict key that is {_describe(k)}, not a string or number")
                out[k.value] = value(v, depth + 1)
            return out
        if isinstance(node, ast.Call):
            if not (isinstance(node.func, ast.Name) and node.func.id == "dict"):
                reject(node)
            if node.args:
                reject(node.args[0], "positional arguments of dict(...)")
            out = {}
            for kw in node.keywords:
                if kw.arg is None:
                    reject(kw.value, "** unpacking")
                out[kw.arg] = value(kw.value, depth + 1)
            return out
        if isinstance(node, ast.Attribute):
            name = _dotted(node)
            if name in ALLOWED_NAMES:
                module, attr = ALLOWED_NAMES[name]
                return getattr(importlib.import_module(module), attr)
        reject(node)

    return value(tree.body, 0)


def check_data(value, key: str, depth: int = 0):
    """``value`` if it is plain data as YAML reads it (None, bool, numbers, strings, and lists
    and string-keyed dicts of them, at most ``MAX_DEPTH`` levels); ConfigError otherwise."""
    if depth > MAX_DEPTH:
        raise ConfigError(f"{key}: nests more than {MAX_DEPTH} levels")
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, list | tuple):
        for v in value:
            check_data(v, key, depth + 1)
        return value
    if isinstance(value, dict):
        for k, v in value.items():
            if not isinstance(k, str | int | float):
                raise ConfigError(f"{key}: the dict key {k!r} is not a string or number")
            check_data(v, key, depth + 1)
        return value
    raise ConfigError(f"{key}: a {type(value).__name__} value is not allowed")


def parse_kwargs(spec, key: str) -> dict:
    """Keyword arguments from a config entry: a dict (as YAML reads it; :func:`check_data`)
    or a string of :func:`parse_expr` that gives a dict; ConfigError otherwise."""
    out = parse_expr(spec, key) if isinstance(spec, str) else check_data(spec, key)
    if not isinstance(out, dict) or not all(isinstance(k, str) for k in out):
        raise ConfigError(f"{key}: {_short(str(spec))} must give a dict with string keys, "
                          f"got {type(out).__name__}")
    return dict(out)


def split_top_level(text: str, sep: str = ",") -> list[str]:
    """``text`` split at the ``sep`` outside brackets and quotes:
    ``"a=1,b=dict(c=[1, 2])"`` -> ``["a=1", "b=dict(c=[1, 2])"]``. ConfigError on unbalanced
    brackets or an unclosed quote."""
    closing = {")": "(", "]": "[", "}": "{"}
    parts, stack, quote, escaped, start = [], [], None, False, 0
    for i, ch in enumerate(text):
        if quote:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch in "([{":
            stack.append(ch)
        elif ch in closing:
            if not stack or stack.pop() != closing[ch]:
                raise ConfigError(f"{_short(text)}: unbalanced {ch!r} at character {i}")
        elif ch == sep and not stack:
            parts.append(text[start:i])
            start = i + 1
    if quote or stack:
        raise ConfigError(f"{_short(text)}: unclosed {quote or stack[-1]!r}")
    parts.append(text[start:])
    return parts


# ---------------------------------------------------------------------------------------------
# configs

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "configs" / "train"
ALGOS = ("ppo", "sac", "tqc", "crossq", "ppo_lag", "ppo_res")
OFF_POLICY = ("sac", "tqc", "crossq")   # with a replay buffer (saved with the checkpoints)
# the zoo's settings written as Python expressions (parsed by parse_expr)
EXPR_KEYS = ("env_kwargs", "policy_kwargs", "normalize")
# the zoo keys of the run, not of the learner's constructor
RUN_KEYS = ("n_envs", "n_timesteps", "normalize", "policy", "env_kwargs", "lambda_lr",
            "residual_base", "residual_scale")
# constructor arguments the training sets itself (a config cannot move a run to a GPU,
# silence its logs or reseed it behind the run's back)
RESERVED = ("env", "seed", "device", "tensorboard_log", "verbose", "_init_setup_model")


# the learner libraries of ``train --backend``: Stable-Baselines3 (PyTorch) and sbx, SB3's
# JAX port (https://github.com/araffin/sbx), which offers four of the algorithms
BACKENDS = ("sb3", "sbx")
SBX_ALGOS = ("ppo", "sac", "tqc", "crossq")
# one XLA thread per run, as the SB3 learners get one torch thread (two runs share the two
# cores); set before JAX is imported, unless the user set XLA_FLAGS
SBX_XLA_FLAGS = "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1"
# torch activation classes of a config -> the flax.linen function of the same name (sbx's
# networks take functions); any other class (an optimizer) has no sbx counterpart here
_FLAX_ACTIVATIONS = {"ReLU": "relu", "ReLU6": "relu6", "LeakyReLU": "leaky_relu",
                     "ELU": "elu", "SELU": "selu", "CELU": "celu", "GELU": "gelu",
                     "SiLU": "silu", "Mish": "mish", "Tanh": "tanh", "Sigmoid": "sigmoid",
                     "Softplus": "softplus", "Softsign": "soft_sign",
                     "Hardtanh": "hard_tanh", "Hardswish": "hard_swish"}


def check_backend(backend: str, algo: str) -> None:
    """ConfigError unless ``backend`` is one of BACKENDS and offers ``algo``."""
    if backend not in BACKENDS:
        raise ConfigError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if backend == "sbx" and algo not in SBX_ALGOS:
        raise ConfigError(f"sbx offers {', '.join(SBX_ALGOS)}; {algo} is trained with "
                          "--backend sb3")


def sbx_policy_kwargs(kwargs: dict) -> dict:
    """A config's ``policy_kwargs`` for sbx: a torch activation class becomes the flax
    function of the same name (``nn.ReLU`` -> ``flax.linen.relu``); ConfigError on another
    class (sbx's optimizers are optax transformations, not torch classes)."""
    import inspect

    out = dict(kwargs)
    for k, v in kwargs.items():
        if not inspect.isclass(v):
            continue
        name = _FLAX_ACTIVATIONS.get(v.__name__) if v.__module__.startswith("torch.nn") \
            else None
        if name is None:
            raise ConfigError(f"policy_kwargs {k}: {v.__module__}.{v.__name__} has no sbx "
                              "counterpart (sbx takes activation functions only)")
        import flax.linen

        out[k] = getattr(flax.linen, name)
    return out


def algo_class(algo: str, backend: str = "sb3"):
    """The SB3 / sb3-contrib class of ``algo`` (PPO for ppo_res; ppo_lag is
    airship_gym.agents.lagrangian's PPOLagrangian, PPO with a cost critic), or with
    ``backend="sbx"`` sbx's class of the same algorithm (ConfigError where sbx is not
    installed or lacks it)."""
    check_backend(backend, algo)
    if backend == "sbx":
        try:
            import sbx
        except ImportError as exc:
            raise ConfigError(f"--backend sbx needs sbx-rl and JAX, not importable here "
                              f"({exc}): pip install 'airship_gym[jax]'") from None
        return {"ppo": sbx.PPO, "sac": sbx.SAC, "tqc": sbx.TQC, "crossq": sbx.CrossQ}[algo]
    import stable_baselines3 as sb3

    if algo == "ppo_lag":
        from airship_gym.agents.lagrangian import PPOLagrangian

        return PPOLagrangian

    if algo in ("tqc", "crossq"):
        import sb3_contrib

        return {"tqc": sb3_contrib.TQC, "crossq": sb3_contrib.CrossQ}[algo]
    return {"ppo": sb3.PPO, "sac": sb3.SAC, "ppo_res": sb3.PPO}[algo]


def load_config(algo: str, env_id: str, path: str | Path = "") -> dict:
    """The hyperparameters of ``env_id`` in ``path`` (default configs/train/<algo>.yml)."""
    import yaml

    path = Path(path) if path else CONFIGS / f"{algo}.yml"
    if not path.is_file():
        raise ConfigError(f"--config {path}: no such file")
    try:
        cfg = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path} is not YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(cfg, dict) or env_id not in cfg:
        raise ConfigError(f"{path} has no entry for {env_id!r} "
                          f"(has {sorted(cfg) if isinstance(cfg, dict) else 'none'})")
    out = dict(cfg[env_id])
    for k, v in out.items():
        if isinstance(v, str) and v.replace(".", "", 1).replace("e-", "", 1).isdigit():
            raise ConfigError(f"{path}: {env_id}.{k} = {v!r} was read as a string; write "
                              "floats as 3.0e-4")
    return out


def apply_set(cfg: dict, text: str) -> dict:
    """``cfg`` with the ``--set`` pairs ``"key=value,..."`` (split at top-level commas).
    Values are read as YAML, those of EXPR_KEYS as the zoo's expression strings (``normalize``
    also true/false); ConfigError on a malformed pair."""
    import yaml

    if len(text) > 4 * MAX_CHARS:
        raise ConfigError(f"--set: {len(text)} characters, more than {4 * MAX_CHARS}")
    for item in split_top_level(text):
        k, sep, v = item.partition("=")
        k = k.strip()
        if not sep or not k.isidentifier():
            raise ConfigError(f"--set wants key=value pairs, got {item!r}")
        try:
            value = yaml.safe_load(v)
        except (yaml.YAMLError, RecursionError, ValueError) as exc:
            if k not in EXPR_KEYS:
                raise ConfigError(f"--set {k}: {v!r} is not a YAML value "
                                  f"({str(exc).splitlines()[0]})") from None
            value = v.strip()
        if k in EXPR_KEYS and not (value is None or isinstance(value, bool)):
            value = v.strip()     # as written: YAML would read "lambda: 1" as a mapping
        cfg[k] = check_data(value, f"--set {k}")
    return cfg


def normalize_kwargs(norm) -> dict | None:
    """The zoo's ``normalize`` setting, parsed (never evaluated): VecNormalize's keyword
    arguments, or None without normalisation. ``norm``: true/false, or VecNormalize's
    arguments, e.g. "{'norm_obs': True, 'norm_reward': False}" (a string or, from --set, a
    YAML mapping)."""
    if isinstance(norm, str):
        norm = parse_expr(norm, "normalize")
    if not isinstance(norm, bool | dict | None):
        raise ConfigError(f"normalize: expected true/false or a dict, got {norm!r}")
    return parse_kwargs(norm, "normalize") if isinstance(norm, dict) else ({} if norm else None)


def zoo_settings(cfg: dict) -> tuple[dict, dict | None, dict]:
    """The zoo's expression settings of ``cfg``, parsed (never evaluated): (env_kwargs,
    VecNormalize keyword arguments or None without normalisation, the hyperparameters of the
    algorithm with ``policy_kwargs`` as a dict). ConfigError on a key the training sets
    itself (``RESERVED``) or a count that is not a positive integer."""
    env_kw = parse_kwargs(cfg.get("env_kwargs") or {}, "env_kwargs")
    norm_kw = normalize_kwargs(cfg.get("normalize", False))
    for k in ("n_envs", "n_timesteps"):
        v = cfg.get(k, 1)
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        if not isinstance(v, int) or isinstance(v, bool) or v < 1:
            raise ConfigError(f"{k} must be a positive integer, got {cfg.get(k)!r}")
        if k in cfg:
            cfg[k] = v
    hp = {k: v for k, v in cfg.items() if k not in RUN_KEYS}
    taken = sorted(set(hp) & set(RESERVED))
    if taken:
        raise ConfigError(f"{', '.join(taken)}: set by the training itself (the run is on "
                          "the CPU, seeded by --seed, logged to its folder), not a "
                          "hyperparameter")
    if isinstance(hp.get("policy_kwargs"), str | dict):
        hp["policy_kwargs"] = parse_kwargs(hp["policy_kwargs"], "policy_kwargs")
    return env_kw, norm_kw, hp


def residual_setting(hp: dict) -> tuple[str, float] | None:
    """(reference, scale) of a residual learner's hyperparameters (``residual_base``,
    ``residual_scale``; airship_gym.agents.residual), or None without either; ConfigError naming
    a bad setting."""
    if "residual_base" not in hp and "residual_scale" not in hp:
        return None
    from airship_gym.agents.residual import DEFAULT_SCALE, check_residual

    base, scale = hp.get("residual_base", "lqr"), hp.get("residual_scale", DEFAULT_SCALE)
    try:
        check_residual(base, scale)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    return base, float(scale)


def rollout_steps(algo: str, cfg: dict) -> int:
    """Environment steps per learner iteration: a PPO rollout (n_steps x n_envs; SB3's
    default n_steps 2048), else one step of every airship (n_envs)."""
    n = max(1, int(cfg.get("n_envs", 1)))
    return int(cfg.get("n_steps", 2048)) * n if algo in ("ppo", "ppo_lag", "ppo_res") else n


def whole_rollouts(steps: int, rollout: int) -> int:
    """``steps`` rounded up to whole iterations: SB3 finishes the iteration it is in, so a
    count that is not a multiple ran past the request (and its progress bar past 100 %)."""
    return -(-int(steps) // rollout) * rollout
