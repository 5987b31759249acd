"""Untrusted input of the training and evaluation scripts (issue 13): the Python-expression
strings of rl-baselines3-zoo configs, and pickled files.

Config strings. The zoo writes ``policy_kwargs``, ``env_kwargs`` and ``normalize`` as Python
expressions (``"dict(net_arch=[64, 64], activation_fn=nn.ReLU)"``); they come from
``configs/train/*.yml`` and from ``train.py --set``. ``eval``, even with empty builtins, runs
whatever such a string holds (``().__class__.__base__.__subclasses__()`` reaches ``os``), so
:func:`parse_expr` reads them with :mod:`ast` and builds the value itself from the forms the
zoo configs use: numbers (also negative), strings, ``True``/``False``/``None``, lists, tuples,
``{key: value}`` dicts with literal keys, ``dict(name=value, ...)`` (keyword arguments only) and
the classes named in ``ALLOWED_NAMES`` (activation functions ``nn.ReLU``, ``th.nn.Tanh``,
``torch.nn.ELU``, ..., optimizers ``th.optim.Adam``, ...). Anything else (other names or
attributes, dunders, subscripts, calls, lambdas, comprehensions, f-strings, operators, ``*`` or
``**`` unpacking, more than ``MAX_DEPTH`` nested levels or ``MAX_CHARS`` characters) raises
:class:`ConfigError` naming the key and the construct. :func:`split_top_level` splits
``--set`` at the commas outside brackets and quotes.

Pickled files. Stable-Baselines3 model zips (their ``data`` entry holds cloudpickled objects),
``vecnormalize.pkl`` and replay buffers run code when loaded. :func:`check_trusted` lets
``evaluate.py`` and ``train.py --resume`` load them only from a run folder written by
``train.py``: the folder of the model, or the one above it (``eval/best_model.zip``,
``checkpoints/model_<n>_steps.zip``), holds a ``meta.json`` with ``RUN_MARK`` (written since
issue 13) or with all the fields every earlier ``train.py`` wrote (``LEGACY_META``), so run
folders published before stay loadable. Otherwise :class:`UntrustedFileError` says why and
names the override, ``--trust_files``. This is a guard against loading a stray or downloaded
pickle by mistake, not a signature: a crafted run folder can carry such a ``meta.json`` too.

One module beside ``scripts/_cli.py`` (the scripts put ``scripts/`` on ``sys.path`` and import
their shared helpers from it) rather than inside ``_cli.py``: the checks are not command-line
parsing, ``train.py``, ``evaluate.py`` and ``sweep.py`` all use them, the module imports nothing
heavy (torch only to resolve an allowed name) and ``tests/scripts/test_safety.py`` tests it
alone. The CLIs print an :class:`InputError` as one line and exit with status 2.
"""

from __future__ import annotations

import ast
import importlib
import json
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

RUN_MARK = "airship_gym_run"     # meta.json field of train.py: the run-folder format version
RUN_FORMAT = 1
# the meta.json fields (and types) every train.py wrote before RUN_MARK existed
LEGACY_META = {"git": str, "seed": int, "command": list, "python": str, "sb3": str,
               "torch": str, "machine": str}
MAX_META_BYTES = 1_000_000
TRUST_FLAG = "--trust_files"


class InputError(ValueError):
    """Input a script refuses, with a message for the user (the CLIs print it, exit 2)."""


class ConfigError(InputError):
    """A config string or ``--set`` pair outside the accepted forms."""


class UntrustedFileError(InputError):
    """A pickled file outside a run folder written by train.py."""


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
# pickled files

def run_folder(path: str | Path) -> Path | None:
    """The run folder of a model file: its folder or the one above (``eval/``,
    ``checkpoints/``), the first holding a ``meta.json``; a folder is its own. None if none."""
    p = Path(path).resolve()
    for d in ((p,) if p.is_dir() else (p.parent, p.parent.parent)):
        if (d / "meta.json").is_file():
            return d
    return None


def untrusted_reason(path: str | Path) -> str | None:
    """Why the files at ``path`` are not from a run folder written by train.py; None if
    they are (module docstring)."""
    run = run_folder(path)
    if run is None:
        where = "the folder" if Path(path).is_dir() else "neither its folder nor the one above"
        return f"{where} holds a meta.json written by scripts/train.py"
    meta_path = run / "meta.json"
    if meta_path.stat().st_size > MAX_META_BYTES:
        return f"{meta_path} is larger than {MAX_META_BYTES} bytes"
    try:
        meta = json.loads(meta_path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        return f"{meta_path} is not readable JSON ({exc})"
    if not isinstance(meta, dict):
        return f"{meta_path} is not a JSON object"
    mark = meta.get(RUN_MARK)
    if isinstance(mark, int) and not isinstance(mark, bool) and mark >= 1:
        return None
    if all(isinstance(meta.get(k), t) and not isinstance(meta.get(k), bool)
           for k, t in LEGACY_META.items()):
        return None
    return (f"{meta_path} was not written by scripts/train.py (it has neither {RUN_MARK!r} "
            f"nor all of {', '.join(LEGACY_META)})")


def check_trusted(path: str | Path, trust: bool = False) -> None:
    """Raise UntrustedFileError unless ``path`` (a model file or a run folder) lies in a run
    folder written by train.py, or ``trust`` (the ``--trust_files`` flag) is set."""
    if trust:
        return
    reason = untrusted_reason(path)
    if reason is not None:
        raise UntrustedFileError(
            f"refusing to load {path}: {reason}. Model zips, vecnormalize.pkl and replay "
            "buffers are Python pickles, and loading a pickle runs any code it holds. If you "
            f"trust the file (you made it, or know its source), pass {TRUST_FLAG}.")
