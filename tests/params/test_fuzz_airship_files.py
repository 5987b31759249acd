"""Property-based tests of the airship-file loader: mutated copies of the shipped Skyship-500 file
(dropped keys, wrong types, NaN/inf/huge/negative numbers, non-UTF-8 bytes, truncated TOML) either
load as an airship that satisfies every schema bound or raise :class:`AirshipFileError` that names
the file. No other exception type may escape."""

import copy
import dataclasses
import math
import tomllib
from importlib import resources
from typing import get_type_hints

import pytest
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st

from airship_gym.params.io import AirshipFileError, airship_from_dict, load_airship
from airship_gym.params.schema import Airship

TEXT = resources.files("airship_gym.params").joinpath("skyship500.toml").read_text()
RAW = tomllib.loads(TEXT)
FUZZ = settings(max_examples=200, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture])


def _paths(node, prefix=()):
    """Every key path into the parsed file: tables, keys, array elements."""
    items = node.items() if isinstance(node, dict) else enumerate(node)
    for k, v in items:
        yield (*prefix, k)
        if isinstance(v, (dict, list)):
            yield from _paths(v, (*prefix, k))


def _walk(d, path):
    for k in path:
        d = d[k]
    return d


PATHS = list(_paths(RAW))
NUMBER_PATHS = [p for p in PATHS
                if isinstance(_walk(RAW, p), (int, float)) and not isinstance(_walk(RAW, p), bool)]

_special = st.sampled_from([0.0, -0.0, -1.0, 1e308, -1e308, 5e-324, 1e-300, 1e30, 1e12, 10**400,
                            -(10**400), 2**63])
_value = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), _special,
    st.integers(-10**6, 10**6), st.booleans(), st.text(max_size=10), st.dates(),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4),
    st.lists(st.dictionaries(st.text(max_size=4), st.integers(), max_size=2), max_size=2),
    st.dictionaries(st.text(max_size=5), st.floats(), max_size=2))


@st.composite
def _mutation(draw):
    kind = draw(st.sampled_from(["drop", "set", "scale", "add"]))
    if kind == "scale":       # near-valid numbers reach the cross-field checks
        return kind, draw(st.sampled_from(NUMBER_PATHS)), draw(st.floats(-10.0, 10.0))
    if kind == "add":
        return kind, draw(st.sampled_from(PATHS)), (draw(st.text(max_size=6)), draw(_value))
    paths = draw(st.sampled_from([PATHS, NUMBER_PATHS]))     # numbers get half the draws
    return kind, draw(st.sampled_from(paths)), draw(st.one_of(_special, _value))


def _apply(raw, mutation):
    kind, path, arg = mutation
    try:
        parent = _walk(raw, path[:-1])
        key = path[-1]
        target = parent[key]
    except (KeyError, IndexError, TypeError):    # an earlier mutation removed or replaced it
        return
    if kind == "drop":
        del parent[key]
    elif kind == "set":
        parent[key] = arg
    elif kind == "scale":
        if isinstance(target, (int, float)) and not isinstance(target, bool):
            try:
                parent[key] = target * arg
            except OverflowError:      # a huge integer set earlier times a float: no file
                return                 # can hold the product (found by hypothesis)
    elif isinstance(target, dict):
        target[arg[0]] = arg[1]


def assert_valid(ship: Airship):
    """Everything the loader returns satisfies the schema bounds and the cross-field basics."""
    assert isinstance(ship, Airship)
    assert ship.thrusters and ship.mass_components
    parts = [ship.meta, ship.environment, ship.hull, ship.structure, ship.aerodynamics,
             ship.fins, ship.actuators, *ship.thrusters, *ship.mass_components]
    for part in parts:
        hints = get_type_hints(type(part))
        for f in dataclasses.fields(part):
            v = getattr(part, f.name)
            if f.metadata.get("optional") and v is None:   # e.g. hull.nose_exponent, unused
                continue
            if hints[f.name] is float or f.metadata.get("optional"):
                assert type(v) is float and math.isfinite(v), (f.name, v)
                m = f.metadata
                assert m["gt"] is None or v > m["gt"], (f.name, v)
                assert m["ge"] is None or v >= m["ge"], (f.name, v)
                assert m["lt"] is None or v < m["lt"], (f.name, v)
                assert m["le"] is None or v <= m["le"], (f.name, v)
            elif hints[f.name] is str:
                assert isinstance(v, str)
            else:
                assert all(type(x) is float and math.isfinite(x) for x in v), (f.name, v)
    assert 2.0 * ship.hull.max_radius <= ship.hull.length
    assert ship.total_mass > 0.0


def test_the_shipped_files_are_valid(skyship, ellipsoid):
    assert_valid(skyship)
    assert_valid(ellipsoid)


@FUZZ
@given(mutations=st.lists(_mutation(), min_size=1, max_size=3))
@example(mutations=[("drop", ("thrusters",), None)])
@example(mutations=[("set", ("structure", "envelope_ET"), 10**400)])
@example(mutations=[("set", ("structure", "envelope_ET"), 1e308)])
@example(mutations=[("scale", ("hull", "max_radius"), 1e-300)])
def test_mutated_tables_load_or_raise_a_named_error(mutations):
    raw = copy.deepcopy(RAW)
    for m in mutations:
        _apply(raw, m)
    try:
        ship = airship_from_dict(raw, label="fuzz.toml")
    except AirshipFileError as exc:
        event("AirshipFileError")
        assert str(exc).startswith("fuzz.toml: ")
    else:
        event("loaded")
        assert_valid(ship)


_LINES = TEXT.splitlines(keepends=True)
_VALUE_LINES = [i for i, line in enumerate(_LINES) if "=" in line.split("#")[0]]
_ET_LINE = next(i for i, line in enumerate(_LINES) if line.startswith("envelope_ET"))
_toml_literal = st.one_of(
    st.sampled_from(["nan", "-nan", "inf", "-inf", "1e999", "-1e999", "1" + "0" * 400,
                     "9" * 5000, "0", "-0.0", "-52.0", "1e308", "5e-324", "true", '"52"', "[]",
                     "[1, 2]", "{ a = 1 }", "1979-05-27", "0x10", "1_000.5", '"', "[", "",
                     "'''", "\\u00e9"]),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.text(max_size=12).filter(lambda s: "\n" not in s and "\r" not in s))


@st.composite
def _text_mutation(draw):
    kind = draw(st.sampled_from(["value", "drop_line", "truncate", "bytes", "replace_byte"]))
    if kind == "value":
        return kind, draw(st.sampled_from(_VALUE_LINES)), draw(_toml_literal)
    if kind == "drop_line":
        return kind, draw(st.integers(0, len(_LINES) - 1)), None
    if kind == "bytes":
        return kind, draw(st.integers(0, len(TEXT))), draw(st.binary(min_size=1, max_size=8))
    return kind, draw(st.integers(0, len(TEXT))), draw(st.integers(0, 255))


def _apply_text(data: bytes, mutation) -> bytes:
    kind, where, arg = mutation
    lines = data.splitlines(keepends=True)
    if kind == "value" and where < len(lines):
        key = lines[where].split(b"=")[0]
        lines[where] = key + b"= " + arg.encode("utf-8", "surrogatepass") + b"\n"
        return b"".join(lines)
    if kind == "drop_line" and where < len(lines):
        del lines[where]
        return b"".join(lines)
    if kind == "truncate":
        return data[:where]
    if kind == "bytes":
        return data[:where] + arg + data[where:]
    if kind == "replace_byte" and where < len(data):
        return data[:where] + bytes([arg]) + data[where + 1:]
    return data


@pytest.fixture(scope="module")
def fuzz_file(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz") / "fuzz.toml"


@FUZZ
@given(mutations=st.lists(_text_mutation(), min_size=1, max_size=3))
@example(mutations=[("bytes", 0, b"\xff")])
@example(mutations=[("truncate", len(TEXT) // 2, None)])
@example(mutations=[("value", _ET_LINE, "9" * 5000)])
def test_mutated_files_load_or_raise_a_named_error(fuzz_file, mutations):
    data = TEXT.encode("utf-8")
    for m in mutations:
        data = _apply_text(data, m)
    fuzz_file.write_bytes(data)
    try:
        ship = load_airship(fuzz_file)
    except AirshipFileError as exc:
        event("AirshipFileError")
        assert str(exc).startswith(f"{fuzz_file}: ")
    else:
        event("loaded")
        assert_valid(ship)
