"""Run folders: made only where nothing would be lost, sealed by what wrote them, and read
back only as far as the seal vouches for them.

Stable-Baselines3 model zips (their ``data`` entry holds cloudpickled objects),
``vecnormalize.pkl`` and replay buffers run code when loaded. A run folder is therefore not
trusted for what it *says* (a ``meta.json`` anyone can type) but for what can be *checked*:

* **The manifest.** Every time a training run writes files (start, each checkpoint, each new
  best model, the end) it rewrites ``manifest.json``: the sha256 of every file of the folder
  (TensorBoard logs aside) and an HMAC-SHA256 of that list under a key only this user can
  read (:func:`run_key`: 32 random bytes made on first use, mode 0600). A folder made or
  changed by anyone else, or copied from another machine, fails the check.
* **The read.** :func:`read_verified` resolves the file (symlinks included), refuses it
  outside the resolved run folder, reads its bytes once, and compares their sha256 with the
  manifest's entry before returning them: the bytes that are unpickled are the bytes that
  were checked (no second open that a swapped file or link could redirect).

``--trust_files`` (:data:`TRUST_FLAG`) skips the check, for files the user vouches for; the
file is still resolved and read once. This guards a user's machine against a folder they did
not make; it is not a signature anyone else can check (the key never leaves the machine).

:func:`prepare_out` refuses an existing non-empty output folder unless the caller resumes it
or passes ``overwrite`` (then only a sealed run folder is emptied, never an arbitrary one),
and :func:`check_writable` proves a folder can be written before any long work starts.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import secrets
import shutil
import tempfile
from pathlib import Path

from airship_gym.benchmark.zoo import InputError

__all__ = ["MANIFEST", "TRUST_FLAG", "UntrustedFileError", "check_out", "check_trusted",
           "check_writable", "is_sealed", "prepare_out", "read_verified", "run_folder",
           "run_key", "seal", "sealed_files", "untrusted_reason"]

MANIFEST = "manifest.json"
MANIFEST_FORMAT = 1
TRUST_FLAG = "--trust_files"
UNSEALED = ("tb",)                # TensorBoard event files: appended to, never unpickled
KEY_BYTES = 32
MAX_MANIFEST_BYTES = 10_000_000


class UntrustedFileError(InputError):
    """A pickled file whose run folder's seal does not vouch for it."""


# ---------------------------------------------------------------------------------------------
# the key

def _key_path() -> Path:
    env = os.environ.get("AIRSHIP_GYM_RUN_KEY")
    if env:
        return Path(env).expanduser()
    base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(base) / "airship_gym" / "run_key"


def run_key(create: bool = True) -> bytes | None:
    """This user's run-folder key (``$AIRSHIP_GYM_RUN_KEY``, else
    ``$XDG_CONFIG_HOME/airship_gym/run_key``, else ``~/.config/airship_gym/run_key``),
    made on first use with ``create`` (None without one)."""
    path = _key_path()
    try:
        key = path.read_bytes()
    except FileNotFoundError:
        if not create:
            return None
        path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        except FileExistsError:             # another process made it meanwhile
            return run_key(create=False)
        with os.fdopen(fd, "wb") as fh:
            fh.write(secrets.token_bytes(KEY_BYTES))
        key = path.read_bytes()
    if len(key) != KEY_BYTES:
        raise InputError(f"the run-folder key {path} is {len(key)} bytes, not {KEY_BYTES}: "
                         "remove it (every run folder sealed with it then needs "
                         f"{TRUST_FLAG}) or restore it")
    return key


# ---------------------------------------------------------------------------------------------
# the manifest

def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _listing(run: Path) -> dict[str, str]:
    """{relative path: sha256} of the run folder's regular files, the manifest and
    TensorBoard logs aside; symlinks are not followed and not listed."""
    out = {}
    for p in sorted(run.rglob("*")):
        rel = p.relative_to(run)
        if rel.parts[0] in UNSEALED or rel.as_posix() == MANIFEST or p.is_symlink() \
                or not p.is_file() or p.name.endswith(".tmp"):
            continue
        out[rel.as_posix()] = _sha256(p.read_bytes())
    return out


def _mac(key: bytes, files: dict[str, str]) -> str:
    body = json.dumps({"format": MANIFEST_FORMAT, "files": files}, sort_keys=True).encode()
    return hmac.new(key, body, hashlib.sha256).hexdigest()


def seal(run: str | Path) -> Path:
    """Write ``run``'s manifest (module docstring), atomically; its path."""
    run = Path(run)
    files = _listing(run)
    text = json.dumps({"format": MANIFEST_FORMAT, "files": files,
                       "hmac": _mac(run_key(), files)}, indent=1, sort_keys=True)
    fd, tmp = tempfile.mkstemp(dir=run, prefix=".manifest-", suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.replace(tmp, run / MANIFEST)
    return run / MANIFEST


def _manifest(run: Path) -> tuple[dict | None, str | None]:
    """(the manifest's file table, None) when ``run``'s seal verifies, else (None, why)."""
    path = run / MANIFEST
    if path.is_symlink() or not path.is_file():
        return None, f"{run} holds no {MANIFEST} of its own (train.py seals its run folders)"
    if path.stat().st_size > MAX_MANIFEST_BYTES:
        return None, f"{path} is larger than {MAX_MANIFEST_BYTES} bytes"
    try:
        m = json.loads(path.read_text())
        files, mac = m["files"], m["hmac"]
        ok = isinstance(files, dict) and all(isinstance(k, str) and isinstance(v, str)
                                             for k, v in files.items()) and isinstance(mac, str)
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
        ok = False
    if not ok:
        return None, f"{path} is not a manifest of train.py"
    key = run_key(create=False)
    if key is None or not hmac.compare_digest(_mac(key, files), mac):
        return None, (f"{path} was not sealed with this user's run-folder key (the folder "
                      "was made or changed elsewhere, or by hand)")
    return files, None


def sealed_files(run: str | Path) -> set[str]:
    """The files (relative paths) ``run``'s verified manifest lists; empty if it does not
    verify."""
    files, _ = _manifest(Path(run))
    return set(files or ())


def is_sealed(run: str | Path) -> bool:
    """Whether ``run`` is a run folder whose manifest verifies with this user's key."""
    return _manifest(Path(run))[0] is not None


def run_folder(path: str | Path) -> Path | None:
    """The run folder of a file of it: the nearest folder at or above the file's resolved
    location that holds a manifest; a folder is its own. None if there is none."""
    p = Path(path).resolve()
    for d in ([p] if p.is_dir() else []) + list(p.parents):
        if (d / MANIFEST).is_file():
            return d
    return None


def _why(real: Path, data: bytes | None = None) -> str | None:
    """Why the resolved file or folder ``real`` (with ``data``, the bytes read from it) is
    not vouched for by its run folder's seal; None if it is."""
    run = run_folder(real)
    if run is None:
        return f"no folder at or above {real} holds a {MANIFEST} written by train.py"
    files, why = _manifest(run)
    if files is None or real.is_dir():
        return why
    rel = real.relative_to(run).as_posix()
    if rel not in files:
        return f"{rel} is not in {run / MANIFEST}"
    if _sha256(real.read_bytes() if data is None else data) != files[rel]:
        return f"{rel} differs from the file {run / MANIFEST} lists (changed since training)"
    return None


def untrusted_reason(path: str | Path) -> str | None:
    """Why the file (or run folder) ``path`` is not vouched for by its run folder's seal;
    None if it is (module docstring)."""
    p = Path(path)
    if not p.exists():
        return f"{path} does not exist"
    return _why(p.resolve())


def read_verified(path: str | Path, trust: bool = False) -> bytes:
    """The bytes of ``path`` (symlinks resolved), read once and checked against its run
    folder's manifest unless ``trust``; UntrustedFileError naming the reason otherwise."""
    try:
        real = Path(path).resolve(strict=True)
    except (OSError, RuntimeError) as exc:
        raise InputError(f"{path}: cannot be read ({exc})") from None
    if not real.is_file():
        raise InputError(f"{path} is not a file")
    data = real.read_bytes()
    why = None if trust else _why(real, data)
    if why is not None:
        raise _refusal(path, why)
    return data


def check_trusted(path: str | Path, trust: bool = False) -> None:
    """Raise UntrustedFileError unless the file or run folder ``path`` is vouched for by its
    seal, or ``trust`` (the ``--trust_files`` flag) is set."""
    if trust:
        return
    why = untrusted_reason(path)
    if why is not None:
        raise _refusal(path, why)


def _refusal(path, why: str) -> UntrustedFileError:
    return UntrustedFileError(
        f"refusing to load {path}: {why}. Model zips, vecnormalize.pkl and replay buffers "
        "are Python pickles, and loading a pickle runs any code it holds. If you trust the "
        f"file (you made it, or know its source), pass {TRUST_FLAG}.")


# ---------------------------------------------------------------------------------------------
# output folders

def check_writable(path: str | Path, what: str = "output folder") -> Path:
    """Make ``path`` (a folder) if needed and prove it can be written (a probe file is made
    and removed); InputError naming the folder otherwise. Its resolved path."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=p, prefix=".probe-", suffix=".tmp")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise InputError(f"{what} {path} cannot be written ({exc.strerror or exc})") from None
    return p.resolve()


def check_out(out: str | Path, overwrite: bool = False) -> None:
    """InputError if a new run may not go to ``out``: it exists with anything in it, unless
    ``overwrite`` and it is a sealed run folder. Changes nothing."""
    out = Path(out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        if not overwrite:
            raise InputError(f"--out {out} exists and is not empty: pass --resume {out} to "
                             "continue that run, --overwrite to replace it, or another --out")
        if not is_sealed(out):
            raise InputError(f"--overwrite {out}: not a run folder of train.py (no verified "
                             f"{MANIFEST}); refusing to empty it")


def prepare_out(out: str | Path, overwrite: bool = False) -> Path:
    """A new run folder at ``out`` (:func:`check_out`; with ``overwrite`` the old run's files
    are removed), checked writable. Its path."""
    check_out(out, overwrite)
    out = Path(out)
    if overwrite and out.is_dir():
        for child in out.iterdir():
            if child.is_dir() and not child.is_symlink():
                shutil.rmtree(child)
            else:
                child.unlink()
    return check_writable(out, "--out")
