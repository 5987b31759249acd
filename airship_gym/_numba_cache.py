"""Keep numba's on-disk cache consistent with the sources.

numba keys a cached function on its own source file only (path, size, mtime): a function that
inlines code from another file (``dynamics.derivatives`` inlines every force term) keeps its
stale machine code when only that other file changes, and module-level constants it reads
(the slot numbers of ``packed``) are frozen into the machine code. Found the hard way: a force
term was edited and the cached right-hand side returned the old physics. So a hash of every
source file that compiled code comes from is stored beside the cache, and all of the
package's cache files are removed when it changes (the next import recompiles, 1-2 minutes).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

_PKG = Path(__file__).resolve().parent
_STAMP = _PKG / "__pycache__" / "numba_sources.sha256"


def _sources():
    """The package's files with compiled code (they import numba), and what they import
    constants from (packed.py holds the buffer's slot numbers)."""
    return sorted(p for p in _PKG.rglob("*.py")
                  if "__pycache__" not in p.parts
                  and ("from numba" in p.read_text() or p.name == "packed.py"))


def sources_hash() -> str:
    h = hashlib.sha256()
    for p in _sources():
        h.update(str(p.relative_to(_PKG)).encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def check() -> bool:
    """Remove the package's numba cache files if any source changed since they were written.
    Returns True if files were removed. Read-only installs are left alone."""
    digest = sources_hash()
    try:
        if _STAMP.exists() and _STAMP.read_text() == digest:
            return False
        removed = False
        for f in list(_PKG.rglob("*.nbi")) + list(_PKG.rglob("*.nbc")):
            f.unlink(missing_ok=True)
            removed = True
        _STAMP.parent.mkdir(exist_ok=True)
        _STAMP.write_text(digest)
        return removed
    except OSError:
        return False
