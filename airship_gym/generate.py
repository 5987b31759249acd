"""Regenerate (``--write``) or check (``--check``) the package's generated modules.

* ``model/accessors.py``, the compiled accessors of the constant buffer, from the layout
  table of :mod:`airship_gym.model.layout`;
* ``envs/reward_kernel.py``, the per-step reward terms, from ``tasks.REWARD_TERMS``.

Both are checked in; ``tests/model/test_layout.py`` and ``tests/envs/test_rewards.py``
regenerate them and compare. Usage: ``python -m airship_gym.generate --write``.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

from airship_gym.envs.tasks import REWARD_KERNEL, render_reward_kernel
from airship_gym.model.layout import GENERATED as ACCESSORS
from airship_gym.model.layout import render as render_accessors

__all__ = ["TARGETS", "main"]

TARGETS = ((ACCESSORS, render_accessors), (REWARD_KERNEL, render_reward_kernel))


def _write_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m airship_gym.generate", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", action="store_true", help="write the generated modules")
    g.add_argument("--check", action="store_true",
                   help="exit 1 if a generated module differs from its table")
    args = p.parse_args(argv)
    stale = []
    for path, render in TARGETS:
        text = render()
        same = path.is_file() and path.read_text() == text
        if args.write and not same:
            _write_atomic(path, text)
            print(f"wrote {path}")
        elif not same:
            stale.append(path)
    for path in stale:
        print(f"{path}: differs from its table (python -m airship_gym.generate --write)",
              file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    raise SystemExit(main())
