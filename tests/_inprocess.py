"""Run a command in this process (its ``main(argv)``), as its command line would, with
stdout and stderr captured: the command tests share the test process's imports (torch, SB3,
the compiled physics) instead of starting a Python per call (each subprocess pays ~5-10 s of
imports and cache loading). The benchmark's commands (``train``, ``evaluate``, ``results``,
``sweep``) are the package's own mains; any other name is ``scripts/<name>.py``."""

from __future__ import annotations

import contextlib
import importlib
import io
import sys
from pathlib import Path

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


# the one line airship_gym._jit prints in the first process of a new source hash (nothing
# compiled yet): on a fresh clone it can reach the stderr of whichever subprocess test runs first
COMPILE_NOTICE = "airship_gym: the flight-dynamics kernels are compiled on first use"


def without_compile_notice(stderr: str) -> str:
    """``stderr`` without the one-line compile notice of a fresh numba cache."""
    return "".join(line for line in stderr.splitlines(keepends=True)
                   if not line.startswith(COMPILE_NOTICE))


def _main(name: str):
    """The ``main`` of the command ``name`` (module docstring)."""
    from airship_gym.benchmark.commands import COMMANDS

    if name in COMMANDS:
        return COMMANDS[name]
    if str(SCRIPTS) not in sys.path:
        sys.path.insert(0, str(SCRIPTS))
    return importlib.import_module(name).main


def run_script(name: str, *args, expect: int = 0) -> tuple[str, str]:
    """The command ``name args...`` in process: (stdout, stderr); its exit code must be
    ``expect``."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = _main(name)([str(a) for a in args])
        except SystemExit as exc:                  # argparse errors
            rc = exc.code
    rc = 0 if rc is None else rc
    assert rc == expect, f"{name} exited {rc}: {err.getvalue()[-3000:]}"
    return out.getvalue(), err.getvalue()
