"""Command-line parsing of the benchmark commands: one argparse option per field of an
arguments dataclass (CleanRL style), its help the field's docstring; a bool field becomes a
flag pair ``--name`` / ``--no-name``."""

from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import textwrap

__all__ = ["field_docs", "parse_args"]


def field_docs(cls) -> dict[str, str]:
    """{field: the docstring under it} of a dataclass (empty when its source is unknown)."""
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    except (OSError, TypeError):
        return {}
    body = tree.body[0].body
    out = {}
    for a, b in zip(body, body[1:], strict=False):
        if isinstance(a, ast.AnnAssign) and isinstance(a.target, ast.Name) \
                and isinstance(b, ast.Expr) and isinstance(b.value, ast.Constant) \
                and isinstance(b.value.value, str):
            out[a.target.id] = " ".join(b.value.value.split())
    return out


def build_parser(cls, description: str = "", prog: str | None = None):
    """The parser of the dataclass ``cls`` (module docstring)."""
    ap = argparse.ArgumentParser(prog=prog, description=description)
    docs = field_docs(cls)
    for f in dataclasses.fields(cls):
        h = docs.get(f.name, "")
        if isinstance(f.default, bool):
            ap.add_argument(f"--{f.name}", action=argparse.BooleanOptionalAction,
                            default=f.default, help=h)
        else:
            ap.add_argument(f"--{f.name}", type=type(f.default), default=f.default,
                            help=f"{h} (default: {f.default!r})" if h else None)
    return ap


def parse_args(cls, argv=None, description: str = "", prog: str | None = None):
    """An instance of the dataclass ``cls`` from the command line (``argv`` None: this
    process's, and the program made portable first: :func:`airship_gym.numerics.run_portable`)."""
    if argv is None:
        from airship_gym.numerics import run_portable

        run_portable(prog or "airship-gym")
    return cls(**vars(build_parser(cls, description, prog).parse_args(argv)))
