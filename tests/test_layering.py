"""The package's dependency direction, as the README and ARCHITECTURE.md state it::

    params -> model -> integrators/sim -> analysis -> envs -> agents -> scripts

(wind beside sim; the command-line modules cli, uncertainty and generate on top; the
support modules _cache and _jit below everything). Each package module may import only from
its own unit or from a lower layer; agents/ may import the package but not scripts/."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "airship_gym"
LAYER = {"_cache": 0, "_jit": 1, "params": 1, "integrators": 2, "model": 2, "wind": 2,
         "sim": 3, "analysis": 4, "envs": 5, "uncertainty": 6, "cli": 7, "generate": 7,
         "__init__": 7}


def _imports(path: Path):
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names)


def _unit(path: Path) -> str:
    rel = path.relative_to(PKG)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def test_package_imports_point_down_the_layers():
    bad = []
    for path in sorted(PKG.rglob("*.py")):
        u = _unit(path)
        assert u in LAYER, f"{path.relative_to(ROOT)}: a unit the layering does not know"
        for mod in _imports(path):
            parts = mod.split(".")
            if parts[0] != "airship_gym" or len(parts) < 2 or parts[1] == u:
                continue
            if LAYER[parts[1]] >= LAYER[u] and u != "__init__":
                bad.append(f"{path.relative_to(ROOT)} imports {mod}")
    assert not bad, bad


def test_agents_do_not_import_scripts():
    for path in sorted((ROOT / "agents").rglob("*.py")):
        for mod in _imports(path):
            assert not mod.startswith(("scripts", "train", "evaluate")), (path, mod)


def _compiled_functions():
    for path in sorted(PKG.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.FunctionDef) and any(
                    "njit" in ast.unparse(d) for d in node.decorator_list):
                yield path, node


def test_no_compiled_function_takes_more_than_8_parameters():
    """Issue 15: records and grouped work arrays instead of long positional lists."""
    funcs = list(_compiled_functions())
    assert len(funcs) > 50                       # the scan finds the compiled code
    wide = [f"{p.relative_to(ROOT)}:{f.name} ({len(f.args.args)})" for p, f in funcs
            if len(f.args.args) > 8]
    assert not wide, wide


def test_constant_offsets_only_in_the_generated_accessors():
    """No hand-written offset arithmetic into the constant buffer: c[O_...] and int(c[...])
    appear only in model/accessors.py (generated from model/layout.py)."""
    import re

    pat = re.compile(r"\bc\[\s*(O_|int\(|o\s*\+|N_MODES|N_V|N_F|N_T|N_G)")
    hits = [f"{p.relative_to(ROOT)}:{i}" for p in sorted(PKG.rglob("*.py"))
            if p.name != "accessors.py"
            for i, line in enumerate(p.read_text().splitlines(), 1) if pat.search(line)]
    assert not hits, hits
