"""Portable numerics: the benchmark's numbers are the same bits on every x86-64 CPU.

numpy picks, at import, vector implementations of its transcendental functions for the CPU it
runs on. On a CPU with AVX-512 its float64 ``exp``, ``log``, ``power``, ``arctan2``, ``tan``,
``arcsin``, ``cbrt`` and the hyperbolic functions use AVX-512 code whose results differ from
the C library's in the last bits; on a CPU without AVX-512 numpy calls the C library and
agrees with ``math``. The model is built with such calls (the hull's shape functions, the
mass distribution), so the last bits of every rollout differ between the two kinds of CPU,
and feedback from a policy amplifies them into different test returns (a seed of the
published tables: 434.399 on the machine that made them, 436.940 on an AVX-512 one).

The benchmark's programs (``airship-gym evaluate|train|results|sweep|headroom``,
``python -m airship_gym.benchmark ...`` and ``scripts/{evaluate,train,results,sweep}.py``)
therefore run with numpy's AVX-512 paths switched off (numpy's ``NPY_DISABLE_CPU_FEATURES``)
and torch's vector kernels capped at AVX2 (``ATEN_CPU_CAPABILITY``): on an AVX-512 CPU they
restart themselves once with those variables set (silently, before any work: the output
records the mode), so that every archived row re-scores to its published number on either
kind of CPU (``tests/benchmark/test_archive.py``). ``AIRSHIP_GYM_NUMERICS=native`` keeps this
CPU's paths (faster transcendental functions, numbers that may differ from the tables in the
last bits).
Code that imports numpy itself (a script of one's own, a notebook) runs native unless it sets
the variables of :func:`portable_environ` before importing numpy; :func:`mode` says which it
is, and every evaluation records it.

    from airship_gym import numerics
    numerics.mode()               # "portable" or "native (X86_V4, AVX512_ICL)"
"""

from __future__ import annotations

import os
import platform
import sys
from collections.abc import Mapping

__all__ = ["NUMERICS_VARIABLE", "avx512_paths", "mode", "portable_environ", "run_portable"]

NUMERICS_VARIABLE = "AIRSHIP_GYM_NUMERICS"    # "native": keep this CPU's vector paths
_RESTARTED = "AIRSHIP_GYM_NUMERICS_RESTARTED"  # set on the restart: never restart twice

# numpy's names of its dispatch targets above AVX2: X86_V4 and AVX512_ICL/SPR (numpy >= 2.4),
# AVX512F ... AVX512_SPR (numpy 1.x to 2.3). numpy ignores the names it does not know.
NUMPY_AVX512 = ("X86_V4", "AVX512F", "AVX512CD", "AVX512_KNL", "AVX512_KNM", "AVX512_SKX",
                "AVX512_CLX", "AVX512_CNL", "AVX512_ICL", "AVX512_SPR")


def avx512_paths() -> list[str]:
    """numpy's dispatch targets above AVX2 that are in use in this process (empty on a CPU
    without AVX-512 and under :func:`portable_environ`)."""
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    except ImportError:                                   # numpy 1.x
        from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    return [f for f in __cpu_dispatch__ if f in NUMPY_AVX512 and __cpu_features__.get(f)]


def mode() -> str:
    """``"portable"`` (numpy computes as on a CPU without AVX-512) or ``"native (...)"``
    naming numpy's AVX-512 targets in use."""
    paths = avx512_paths()
    return f"native ({', '.join(paths)})" if paths else "portable"


def portable_environ(environ: Mapping[str, str]) -> dict[str, str]:
    """``environ`` with numpy's AVX-512 targets added to ``NPY_DISABLE_CPU_FEATURES`` (the
    user's own entries kept) and, on x86-64, torch's kernels capped at AVX2 unless
    ``ATEN_CPU_CAPABILITY`` is set already."""
    env = dict(environ)
    have = env.get("NPY_DISABLE_CPU_FEATURES", "").replace(",", " ").split()
    env["NPY_DISABLE_CPU_FEATURES"] = " ".join(have + [f for f in NUMPY_AVX512
                                                       if f not in have])
    if platform.machine().lower() in ("x86_64", "amd64"):
        env.setdefault("ATEN_CPU_CAPABILITY", "avx2")
    return env


def run_portable(prog: str = "airship-gym") -> None:
    """Make this program portable: where numpy uses AVX-512 paths (and
    ``AIRSHIP_GYM_NUMERICS`` is not ``native``), restart the same command line once under
    :func:`portable_environ`. Call it first thing in a program's main, never in a library
    call (it replaces the process)."""
    if os.environ.get(NUMERICS_VARIABLE, "").strip().lower() == "native":
        return
    paths = avx512_paths()
    if not paths:
        return
    if os.environ.get(_RESTARTED):
        print(f"{prog}: warning: numpy still uses {', '.join(paths)} after the restart "
              "(NPY_DISABLE_CPU_FEATURES not honoured by this numpy); numbers may differ "
              "from the published ones in the last bits", file=sys.stderr)
        return
    argv = list(getattr(sys, "orig_argv", []))
    if not argv:                                          # not a program (embedded Python)
        return
    sys.stdout.flush()
    sys.stderr.flush()
    env = portable_environ(os.environ)
    env[_RESTARTED] = "1"
    os.execve(sys.executable, [sys.executable, *argv[1:]], env)
