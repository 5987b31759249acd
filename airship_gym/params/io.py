"""Strict TOML loader for airship parameter files.

``load_airship("skyship500")`` loads a file shipped in this package; any other argument is a
path. The loader rejects an unreadable or non-UTF-8 file, invalid TOML, a missing, unknown,
non-numeric, NaN/inf, out-of-bounds (see :mod:`airship_gym.params.schema`) or non-physical value,
and an airship without propulsors, with an :class:`AirshipFileError` that names the file, the key
and the value, e.g. ``skyship500.toml: hull.length must be > 0, got -3.0``. No other exception
type escapes :func:`load_airship` for any file content.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any, get_args, get_origin, get_type_hints

import numpy as np

from airship_gym.params.schema import (
    Actuators,
    Aerodynamics,
    Airship,
    Environment,
    Fins,
    Hull,
    MassComponent,
    Meta,
    Structure,
    Thruster,
)

__all__ = ["AirshipFileError", "load_airship", "shipped_airships", "airship_from_dict",
           "parameter_value", "replace_value"]

_SEGMENT_ONLY = ("start", "end", "y", "z")


class AirshipFileError(ValueError):
    """A parameter file is malformed or describes a non-physical airship."""


def shipped_airships() -> list[str]:
    """Names of the airship files shipped inside the package."""
    files = resources.files("airship_gym.params")
    return sorted(p.name[:-5] for p in files.iterdir() if p.name.endswith(".toml"))


def load_airship(name_or_path: str | Path = "skyship500") -> Airship:
    """Load and validate an airship file.

    Args:
        name_or_path: the name of a shipped file (``"skyship500"``, ``"ellipsoid_test"``) or a
            path to a TOML file of the same layout.
    """
    text, label = _read(name_or_path)
    try:
        raw = tomllib.loads(text)
    except ValueError as exc:     # TOMLDecodeError, or an integer literal beyond 4300 digits
        raise AirshipFileError(f"{label}: not valid TOML: {exc}") from None
    return airship_from_dict(raw, label=label)


def _read(name_or_path: str | Path) -> tuple[str, str]:
    p = Path(name_or_path)
    try:
        is_path = p.suffix == ".toml" or p.exists()
        data = p.read_bytes() if is_path and p.is_file() else None
    except (OSError, ValueError) as exc:      # unreadable, name too long, a NUL byte in it
        raise AirshipFileError(f"cannot read airship file {p}: {exc}") from None
    if is_path:
        if data is None:
            raise AirshipFileError(f"airship file not found: {p}")
        return _decode(data, str(p)), str(p)
    name = str(name_or_path)
    res = resources.files("airship_gym.params").joinpath(f"{name}.toml")
    if not res.is_file():
        raise AirshipFileError(
            f"unknown airship {name!r}: not a file path and not one of {shipped_airships()}"
        )
    return _decode(res.read_bytes(), f"{name}.toml"), f"{name}.toml"


def _decode(data: bytes, label: str) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise AirshipFileError(f"{label}: not UTF-8 text (TOML files are UTF-8): byte "
                               f"{data[exc.start:exc.start + 1]!r} at offset {exc.start}") from None


def airship_from_dict(raw: dict[str, Any], label: str = "<dict>") -> Airship:
    """Build a validated :class:`Airship` from the parsed TOML tables."""
    err = _Errors(label)
    tables = dict(raw)
    top = {
        "meta": Meta,
        "environment": Environment,
        "hull": Hull,
        "structure": Structure,
        "aerodynamics": Aerodynamics,
        "fins": Fins,
        "actuators": Actuators,
    }
    known = set(top) | {"thrusters", "mass", "uncertainty"}
    for key in tables:
        if key not in known:
            err.fail(f"unknown table [{key}] (expected one of {sorted(known)})")
    parts: dict[str, Any] = {}
    for key, cls in top.items():
        parts[key] = _build(cls, _table(tables, key, err), key, err)
    thrusters = tables.get("thrusters", [])
    if not isinstance(thrusters, list):
        err.fail("thrusters must be an array of tables [[thrusters]]")
    if not thrusters:
        # the trims (trim_generalised, trim_level) balance drag with thrust and the
        # environments' actions command the propulsors: no analysis or env runs without one
        err.fail("missing key: at least one [[thrusters]] propulsor is required (trim and the "
                 "environments' thrust actions need one)")
    parts["thrusters"] = tuple(
        _build(Thruster, t, f"thrusters[{i}]", err) for i, t in enumerate(thrusters)
    )
    mass = tables.get("mass")
    if not isinstance(mass, list) or not mass:
        err.fail("missing key: at least one [[mass]] component is required")
    comps = []
    for i, m in enumerate(mass):
        path = f"mass[{i}]"
        if not isinstance(m, dict):
            err.fail(f"{path} must be a table")
        m = dict(m)
        if m.get("kind") != "segment":
            for k in _SEGMENT_ONLY:
                if k in m:
                    err.fail(f"{path}.{k} is only allowed for kind = 'segment', got {m[k]!r}")
                m[k] = 0.0
        comps.append(_build(MassComponent, m, path, err))
    parts["mass_components"] = tuple(comps)
    ship = Airship(**parts, source=label)
    _check_physics(ship, err)
    if "uncertainty" in tables:
        ship = dataclasses.replace(ship, uncertainty=_uncertainty(ship, tables["uncertainty"], err))
    return ship


# ---- parameter paths: "aerodynamics.fin_lift_slope_3d", "thrusters[0].z", "mass[2].mass" -----

def _locate(ship: Airship, path: str):
    """(parent object, field name, field) of a numeric scalar parameter, or a ValueError."""
    head, _, name = path.rpartition(".")
    obj: Any = None
    if "[" in head and head.endswith("]"):
        table, _, idx = head[:-1].partition("[")
        seq = {"thrusters": ship.thrusters, "mass": ship.mass_components}.get(table)
        if seq is None or not idx.isdigit() or int(idx) >= len(seq):
            raise ValueError(f"no entry {head!r}")
        obj = seq[int(idx)]
    elif head in {"environment", "hull", "structure", "aerodynamics", "fins", "actuators"}:
        obj = getattr(ship, head)
    if obj is None:
        raise ValueError(f"{path!r} is not a parameter path (section.key, thrusters[i].key or "
                         "mass[i].key)")
    fields = {f.name: f for f in dataclasses.fields(obj)}
    f = fields.get(name)
    numeric = f is not None and (get_type_hints(type(obj))[name] is float or (
        f.metadata.get("optional") and getattr(obj, name) is not None))
    if not numeric:
        raise ValueError(f"{path!r} is not a numeric parameter")
    return obj, name, f


def parameter_value(ship: Airship, path: str) -> float:
    """The value of the numeric parameter at ``path`` (e.g. ``"fins.semispan"``)."""
    obj, name, _ = _locate(ship, path)
    return float(getattr(obj, name))


def replace_value(ship: Airship, path: str, value: float) -> Airship:
    """A copy of ``ship`` with the parameter at ``path`` set to ``value``, validated like a file
    (bounds and cross-field checks; :class:`AirshipFileError` if the result is not physical)."""
    err = _Errors(f"{ship.source or '<airship>'} with {path} = {value!r}")
    try:
        obj, name, f = _locate(ship, path)
    except ValueError as e:
        err.fail(str(e))
    new = dataclasses.replace(obj, **{name: _number(value, f.metadata, path, err)})
    head = path.rpartition(".")[0]
    if head.startswith("thrusters["):
        i = int(head[10:-1])
        out = dataclasses.replace(ship, thrusters=(*ship.thrusters[:i], new,
                                                   *ship.thrusters[i + 1:]))
    elif head.startswith("mass["):
        i = int(head[5:-1])
        out = dataclasses.replace(ship, mass_components=(
            *ship.mass_components[:i], new, *ship.mass_components[i + 1:]))
    else:
        out = dataclasses.replace(ship, **{head: new})
    _check_physics(out, err)
    return out


def _uncertainty(ship: Airship, table: Any, err: _Errors) -> tuple[tuple[str, float, float], ...]:
    """The optional ``[uncertainty]`` table: ``"path" = [low, high]`` per uncertain input, each
    range within the parameter's bounds and containing the file's value."""
    if not isinstance(table, dict):
        err.fail(f"[uncertainty] must be a table, got {table!r}")
    out = []
    for path, rng in table.items():
        key = f"uncertainty.{path!r}"
        try:
            _, _, f = _locate(ship, path)
        except ValueError as e:
            err.fail(f"{key}: {e}")
        if not isinstance(rng, list) or len(rng) != 2:
            err.fail(f"{key} must be [low, high], got {rng!r}")
        lo, hi = (_number(x, f.metadata, f"{key}[{i}]", err) for i, x in enumerate(rng))
        v = parameter_value(ship, path)
        if not lo < hi:
            err.fail(f"{key}: need low < high, got [{lo:g}, {hi:g}]")
        if not lo <= v <= hi:
            err.fail(f"{key}: the range [{lo:g}, {hi:g}] does not contain the file's value "
                     f"{v:g}")
        out.append((str(path), lo, hi))
    return tuple(out)


def _table(tables: dict, key: str, err: _Errors) -> dict:
    if key not in tables:
        err.fail(f"missing table [{key}]")
    t = tables[key]
    if not isinstance(t, dict):
        err.fail(f"[{key}] must be a table, got {t!r}")
    return t


class _Errors:
    def __init__(self, label: str):
        self.label = label

    def fail(self, msg: str):
        raise AirshipFileError(f"{self.label}: {msg}")


def _build(cls, table: dict, path: str, err: _Errors):
    if not isinstance(table, dict):
        err.fail(f"{path} must be a table, got {table!r}")
    hints = get_type_hints(cls)
    fields = [f for f in dataclasses.fields(cls) if not f.metadata.get("internal")]
    names = {f.name for f in fields}
    for key in table:
        if key not in names:
            err.fail(f"unknown key {path}.{key} (expected one of {sorted(names)})")
    values = {}
    for f in fields:
        key = f"{path}.{f.name}"
        optional = f.metadata.get("optional", False)
        if f.name not in table:
            if optional:            # left at its default (None); the cross-field checks decide
                continue
            err.fail(f"missing key {key}" + (f" [{f.metadata['unit']}]" if "unit" in f.metadata
                                              else ""))
        hint = float if optional else hints[f.name]     # optional fields are float | None
        values[f.name] = _convert(table[f.name], hint, f.metadata, key, err)
    return cls(**values)


def _number(v: Any, meta: dict, key: str, err: _Errors) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        err.fail(f"{key} must be a number, got {v!r}")
    try:
        x = float(v)
    except OverflowError:        # an integer beyond the float range
        err.fail(f"{key} must be finite, got an integer of ~1e{int(v.bit_length() * 0.30103)}")
    if not math.isfinite(x):
        err.fail(f"{key} must be finite, got {v!r}")
    for bound, ok, word in (("gt", lambda a, b: a > b, ">"), ("ge", lambda a, b: a >= b, ">="),
                            ("lt", lambda a, b: a < b, "<"), ("le", lambda a, b: a <= b, "<=")):
        b = meta.get(bound)
        if b is not None and not ok(x, b):
            err.fail(f"{key} must be {word} {b:g}, got {x:g}")
    return x


def _convert(v: Any, hint, meta: dict, key: str, err: _Errors):
    if hint is float:
        return _number(v, meta, key, err)
    if hint is str:
        if not isinstance(v, str):
            err.fail(f"{key} must be a string, got {v!r}")
        choices = meta.get("choices")
        if choices and v not in choices:
            err.fail(f"{key} must be one of {list(choices)}, got {v!r}")
        return v
    if get_origin(hint) is tuple and get_args(hint)[0] is float:
        if not isinstance(v, list):
            err.fail(f"{key} must be a list of numbers, got {v!r}")
        return tuple(_number(x, meta, f"{key}[{i}]", err) for i, x in enumerate(v))
    raise TypeError(f"unsupported field type {hint} for {key}")  # programming error


_SUPER_KEYS = ("nose_exponent", "tail_power")


def _check_profile_keys(h: Hull, err: _Errors) -> None:
    """The 'superelliptic' law needs its two exponents; the other laws must not carry them. Its
    exponent bounds (> 1, <= 10) are schema bounds, checked when the file is read."""
    for k in _SUPER_KEYS:
        v = getattr(h, k)
        if h.profile == "superelliptic" and v is None:
            err.fail(f"missing key hull.{k} [-] (required by hull.profile = 'superelliptic')")
        if h.profile != "superelliptic" and v is not None:
            err.fail(f"hull.{k} is only allowed for hull.profile = 'superelliptic', got {v!r} "
                     f"with profile {h.profile!r}")


def _check_physics(ship: Airship, err: _Errors) -> None:
    """Cross-field checks: the airship must be geometrically possible."""
    h = ship.hull
    L = h.length
    if 2.0 * h.max_radius > L:
        err.fail(f"hull.max_radius must be <= length/2 = {L / 2:g} (fineness >= 1), "
                 f"got {h.max_radius:g}")
    if h.profile == "ellipsoid" and (h.max_radius_station != 0.5 or h.tail_exponent != 0.5):
        err.fail("hull.profile = 'ellipsoid' needs max_radius_station = 0.5 and "
                 f"tail_exponent = 0.5, got {h.max_radius_station:g} and {h.tail_exponent:g}")
    _check_profile_keys(h, err)
    if not h.viscous_start < L:
        err.fail(f"hull.viscous_start must be < hull.length = {L:g}, got {h.viscous_start:g}")

    f = ship.fins
    if len(set(f.angles_deg)) != len(f.angles_deg):
        err.fail(f"fins.angles_deg has repeated angles: {list(f.angles_deg)}")
    for i, a in enumerate(f.angles_deg):
        if not 0.0 <= a < 360.0:
            err.fail(f"fins.angles_deg[{i}] must be in [0, 360), got {a:g}")
    root_te = f.root_le_station + f.root_chord
    tip_le = f.root_le_station + f.tip_le_offset
    if root_te > L:
        err.fail(f"fins: root trailing edge at {root_te:g} m (root_le_station + root_chord) is "
                 f"behind the tail at hull.length = {L:g} m")
    if tip_le < 0.0 or tip_le + f.tip_chord > L:
        err.fail(f"fins: tip chord spans {tip_le:g}..{tip_le + f.tip_chord:g} m, outside the "
                 f"hull length 0..{L:g} m")
    if f.angles_deg:
        r_root = float(np.max(h.radius(np.linspace(f.root_le_station, root_te, 201))))
        if f.semispan <= r_root:
            err.fail(f"fins.semispan must exceed the hull radius along the fin root "
                     f"({r_root:.3f} m), got {f.semispan:g}: the fin would be inside the hull")
    if f.flap_chord >= min(f.root_chord, f.tip_chord):
        err.fail(f"fins.flap_chord must be < the smallest fin chord "
                 f"({min(f.root_chord, f.tip_chord):g} m), got {f.flap_chord:g}")

    for i, t in enumerate(ship.thrusters):
        if t.station > L:
            err.fail(f"thrusters[{i}].station must be <= hull.length = {L:g}, got {t.station:g}")
    for i, c in enumerate(ship.mass_components):
        if c.kind == "segment" and not (c.start < c.end <= L):
            err.fail(f"mass[{i}] ({c.name}): need 0 <= start < end <= hull.length = {L:g}, "
                     f"got start = {c.start:g}, end = {c.end:g}")
        if c.kind == "fins" and not f.angles_deg:
            err.fail(f"mass[{i}] ({c.name}) has kind = 'fins' but the airship has no fins")
