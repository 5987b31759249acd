"""The package's dependency direction, as the README states it::

    params -> model -> integrators/sim -> analysis -> envs -> agents -> benchmark -> scripts

(wind beside sim; the studies (calibrations, uncertainty) beside the benchmark, imported by
cli and the scripts only; the command-line modules cli and generate on top; the support modules
_cache and _jit below everything). Each package module may import only from
its own unit or from a lower layer; agents/ may import the package below the benchmark, and
nothing imports scripts/. The scripts are thin command lines: no script imports another, and
the protocol (splits, evaluation, scores, run folders) is defined in the package only."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "airship_gym"
LAYER = {"_cache": 0, "numerics": 0, "_jit": 1, "params": 1, "integrators": 2, "model": 2,
         "wind": 2, "sim": 3, "analysis": 4, "envs": 5, "agents": 6, "studies": 7, "benchmark": 7,
         "cli": 8, "generate": 8, "__init__": 8}
# airship_gym.agents is the repository's agents/ folder (pyproject's package-dir mapping)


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


def test_agents_import_neither_the_benchmark_nor_scripts():
    for path in sorted((ROOT / "agents").rglob("*.py")):
        for mod in _imports(path):
            assert not mod.startswith(("scripts", "train", "evaluate", "airship_gym.benchmark",
                                       "airship_gym.cli")), (path, mod)


def _imports_of_studies(path: Path):
    """The imports of airship_gym.studies (or of one study) in ``path``."""
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if (isinstance(node, ast.ImportFrom) and node.module == "airship_gym" and node.level == 0
                and any(a.name == "studies" for a in node.names)):
            yield "airship_gym.studies"
    yield from (m for m in _imports(path) if m.split(".")[:2] == ["airship_gym", "studies"])


def test_only_the_command_line_imports_the_studies():
    """The studies are a top layer: cli and the scripts import them; no other package module
    (the package's __init__ included) and no agent does."""
    bad = [f"{p.relative_to(ROOT)} imports {mod}"
           for p in sorted([*PKG.rglob("*.py"), *(ROOT / "agents").rglob("*.py")])
           if not (p.is_relative_to(PKG) and _unit(p) in ("studies", "cli"))
           for mod in _imports_of_studies(p)]
    assert not bad, bad


SCRIPT_NAMES = {p.stem for p in (ROOT / "scripts").glob("*.py")}


def test_no_script_imports_another():
    bad = [f"scripts/{p.name} imports {mod}" for p in sorted((ROOT / "scripts").glob("*.py"))
           for mod in _imports(p) if mod.split(".")[0] in SCRIPT_NAMES | {"scripts"}]
    assert not bad, bad


# the protocol's names: defined in airship_gym.benchmark, never in a script or a test
PROTOCOL = {"SUITE_SEEDS", "SPLITS", "SUITE_VERSION", "NORMALISERS", "evaluate", "run_episode",
            "normalised_score", "reference_returns", "check_trusted", "seal", "train"}


def _defined(path: Path) -> set[str]:
    out = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.FunctionDef | ast.ClassDef):
            out.add(node.name)
        elif isinstance(node, ast.Assign):
            out |= {t.id for t in node.targets if isinstance(t, ast.Name)}
    return out


def test_the_protocol_scripts_are_thin_command_lines():
    """train, evaluate, results and sweep define nothing: each calls its command's main."""
    for name in ("train", "evaluate", "results", "sweep"):
        path = ROOT / "scripts" / f"{name}.py"
        assert not _defined(path), (path, _defined(path))
        assert f"from airship_gym.benchmark.commands import {name}_main" in path.read_text()
    for path in sorted((ROOT / "scripts").glob("*.py")):
        assert not _defined(path) & PROTOCOL, (path, _defined(path) & PROTOCOL)


def test_the_study_scripts_are_thin_command_lines():
    """calibrate_hull and calibrate_mass define only their main (argument parsing and
    printing): the fits are airship_gym.studies'."""
    for name, mod in (("calibrate_hull", "calibration"), ("calibrate_mass", "mass_calibration")):
        path = ROOT / "scripts" / f"{name}.py"
        assert _defined(path) == {"main"}, (path, _defined(path))
        assert f"from airship_gym.studies import {mod} as" in path.read_text()


def test_tests_take_the_protocol_from_the_package():
    """No test imports a protocol script as a module (the scripts are run as commands)."""
    bad = [f"{p.relative_to(ROOT)} imports {mod}" for p in sorted((ROOT / "tests").rglob("*.py"))
           for mod in _imports(p) if mod.split(".")[0] in {"train", "evaluate", "results",
                                                           "sweep", "_safety", "_cli"}]
    assert not bad, bad


def _compiled_functions():
    for path in sorted(PKG.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.FunctionDef) and any(
                    "njit" in ast.unparse(d) for d in node.decorator_list):
                yield path, node


def test_no_compiled_function_takes_more_than_8_parameters():
    """Records and grouped work arrays instead of long positional lists."""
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


def _module_graph() -> dict[str, set[str]]:
    """Every module of the package (agents/ as airship_gym.agents) and the package modules it
    imports, at module level or inside a function alike (``from x import y`` counts as an
    import of ``x.y`` when that is a module, else of ``x``)."""
    mods = {}
    for base, prefix in ((PKG, "airship_gym"), (ROOT / "agents", "airship_gym.agents")):
        for p in base.rglob("*.py"):
            rel = p.relative_to(base).with_suffix("").parts
            mods[".".join((prefix, *(rel[:-1] if rel[-1] == "__init__" else rel)))] = p
    graph = {}
    for name, path in mods.items():
        out = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                base = node.module
                if node.level:
                    pkg = name.split(".")[: None if path.name == "__init__.py" else -1]
                    pkg = pkg[:len(pkg) - (node.level - 1)]
                    base = ".".join(pkg + ([node.module] if node.module else []))
                for a in node.names:
                    out |= {f"{base}.{a.name}"} & mods.keys() or {base} & mods.keys()
            elif isinstance(node, ast.Import):
                out |= {a.name for a in node.names} & mods.keys()
        graph[name] = out - {name}
    return graph


def test_no_import_cycles():
    """No module reaches itself through the package's imports, deferred ones included (a
    cycle that works only because one side imports inside a function is still a cycle)."""
    graph = _module_graph()
    cycles = []
    state: dict[str, int] = {}          # 1 on the current path, 2 done
    path: list[str] = []

    def visit(m):
        state[m] = 1
        path.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                cycles.append(" -> ".join(path[path.index(n):] + [n]))
            elif n not in state:
                visit(n)
        path.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)
    assert not cycles, cycles


def test_the_cycle_finder_sees_a_deferred_import():
    """The graph counts an import inside a function (the form a cycle hides in)."""
    graph = _module_graph()
    assert "airship_gym.analysis.differences" in graph["airship_gym.analysis.quasi_static"]
    assert "airship_gym.benchmark.episodes" in graph["airship_gym.benchmark.scores"]
    assert "airship_gym.agents.mpc" in graph["airship_gym.agents.controllers"]   # deferred
