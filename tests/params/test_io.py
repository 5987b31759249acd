"""Airship files: both shipped files load; every kind of bad file gets a clear error."""

import math
import re
import tomllib
from importlib import resources

import pytest

from airship_gym.params.io import AirshipFileError, airship_from_dict, load_airship
from airship_gym.params.schema import Airship


def raw(name="skyship500"):
    text = resources.files("airship_gym.params").joinpath(f"{name}.toml").read_text()
    return tomllib.loads(text)


def test_shipped_files_load(skyship, ellipsoid):
    assert isinstance(skyship, Airship) and isinstance(ellipsoid, Airship)
    assert skyship.hull.length == 52.0
    assert skyship.fins.angles_deg == (45.0, 135.0, 225.0, 315.0)
    assert ellipsoid.fins.angles_deg == (0.0, 90.0, 180.0, 270.0)
    assert len(skyship.thrusters) == 2 and len(ellipsoid.thrusters) == 1


def test_every_value_has_a_source_tag():
    text = resources.files("airship_gym.params").joinpath("skyship500.toml").read_text()
    tags = re.compile(r"\[(P-seed|S-pub|C-NR|E|E-fit|R)\]|standard gravity|symmetric|ellipsoid")
    for line in text.splitlines():
        code = line.split("#")[0]
        if "=" in code and not code.strip().startswith(("name", "kind", "description")):
            assert tags.search(line), f"no source tag on: {line!r}"


def test_user_path(tmp_path):
    text = resources.files("airship_gym.params").joinpath("ellipsoid_test.toml").read_text()
    p = tmp_path / "mine.toml"
    p.write_text(text.replace("length = 20.0", "length = 22.0"))
    assert load_airship(p).hull.length == 22.0


def expect(r, pattern):
    with pytest.raises(AirshipFileError, match=pattern):
        airship_from_dict(r, label="t.toml")


def test_missing_key():
    r = raw()
    del r["hull"]["length"]
    expect(r, r"t\.toml: missing key hull\.length \[m\]")


def test_missing_table():
    r = raw()
    del r["structure"]
    expect(r, r"missing table \[structure\]")


def test_unknown_key():
    r = raw()
    r["hull"]["lenght"] = 52.0
    expect(r, r"unknown key hull\.lenght")


def test_unknown_table():
    r = raw()
    r["propellers"] = {}
    expect(r, r"unknown table \[propellers\]")


def test_nan_value():
    r = raw()
    r["structure"]["envelope_ET"] = math.nan
    expect(r, r"structure\.envelope_ET must be finite, got nan")


def test_not_a_number():
    r = raw()
    r["environment"]["air_density"] = "1.158"
    expect(r, r"environment\.air_density must be a number, got '1\.158'")


def test_negative_length():
    r = raw()
    r["hull"]["length"] = -3.0
    expect(r, r"hull\.length must be > 0, got -3")


def test_zero_mass():
    r = raw()
    r["mass"][0]["mass"] = 0.0
    expect(r, r"mass\[0\]\.mass must be > 0, got 0")


def test_fin_behind_the_tail():
    r = raw()
    r["fins"]["root_le_station"] = 48.0
    expect(r, r"root trailing edge at 56 m .* behind the tail")


def test_fin_inside_the_hull():
    r = raw()
    r["fins"]["semispan"] = 4.0
    expect(r, r"fins\.semispan must exceed the hull radius .* got 4: the fin would be inside")


def test_bad_choice():
    r = raw()
    r["hull"]["profile"] = "cigar"
    expect(r, r"hull\.profile must be one of \['elliptic_power', 'ellipsoid', 'superelliptic'\], "
              r"got 'cigar'")


@pytest.mark.parametrize("key, value, pattern", [
    ("nose_exponent", 1.0, r"hull\.nose_exponent must be > 1, got 1"),
    ("nose_exponent", 0.5, r"hull\.nose_exponent must be > 1, got 0\.5"),
    ("tail_power", 11.0, r"hull\.tail_power must be <= 10, got 11"),
    ("tail_power", "3", r"hull\.tail_power must be a number, got '3'"),
    ("nose_exponent", float("nan"), r"hull\.nose_exponent must be finite"),
])
def test_bad_superelliptic_exponents(key, value, pattern):
    r = raw()
    assert r["hull"]["profile"] == "superelliptic"
    r["hull"][key] = value
    expect(r, pattern)


@pytest.mark.parametrize("key", ["nose_exponent", "tail_power"])
def test_superelliptic_needs_its_exponents(key):
    r = raw()
    del r["hull"][key]
    expect(r, rf"missing key hull\.{key} \[-\] \(required by hull\.profile = 'superelliptic'\)")


@pytest.mark.parametrize("name, profile", [("skyship500_v0", "elliptic_power"),
                                           ("ellipsoid_test", "ellipsoid")])
def test_superelliptic_keys_only_on_that_profile(name, profile):
    r = raw(name)
    load = airship_from_dict(r, label="t.toml")          # the older files need no new key
    assert load.hull.profile == profile and load.hull.nose_exponent is None
    r["hull"]["tail_power"] = 2.0
    expect(r, rf"hull\.tail_power is only allowed for hull\.profile = 'superelliptic', got 2\.0 "
              rf"with profile '{profile}'")


def test_optional_parameters_are_parameter_paths(skyship):
    from airship_gym.params.io import parameter_value, replace_value

    n = parameter_value(skyship, "hull.nose_exponent")
    assert n == skyship.hull.nose_exponent
    assert replace_value(skyship, "hull.nose_exponent", 2.0).hull.nose_exponent == 2.0
    with pytest.raises(AirshipFileError, match="nose_exponent must be > 1"):
        replace_value(skyship, "hull.nose_exponent", 0.9)
    with pytest.raises(AirshipFileError, match="not a numeric parameter"):
        replace_value(load_airship("skyship500_v0"), "hull.nose_exponent", 2.0)


def test_segment_outside_hull():
    r = raw()
    seg = [m for m in r["mass"] if m["kind"] == "segment"][0]
    seg["end"] = 60.0
    expect(r, rf"need 0 <= start < end <= hull\.length = 52, got start = {seg['start']:g}, "
              r"end = 60")


def test_segment_keys_on_other_kinds():
    r = raw()
    r["mass"][0]["z"] = 1.0
    expect(r, r"mass\[0\]\.z is only allowed for kind = 'segment'")


def test_thruster_outside_hull():
    r = raw()
    r["thrusters"][0]["station"] = 80.0
    expect(r, r"thrusters\[0\]\.station must be <= hull\.length = 52, got 80")


def test_fineness_below_one():
    r = raw()
    r["hull"]["max_radius"] = 30.0
    expect(r, r"hull\.max_radius must be <= length/2")


def test_malformed_toml(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[hull\nlength = 3")
    with pytest.raises(AirshipFileError, match=r"bad\.toml: not valid TOML"):
        load_airship(p)


def test_missing_file(tmp_path):
    with pytest.raises(AirshipFileError, match="airship file not found"):
        load_airship(tmp_path / "nope.toml")
    with pytest.raises(AirshipFileError, match="unknown airship 'zeppelin'"):
        load_airship("zeppelin")


def test_non_utf8_file_names_the_file(tmp_path):
    p = tmp_path / "latin1.toml"
    text = resources.files("airship_gym.params").joinpath("ellipsoid_test.toml").read_text()
    p.write_bytes(text.replace('"ellipsoid-test"', '"ellipso\u00efde"').encode("latin-1"))
    with pytest.raises(AirshipFileError,
                       match=r"latin1\.toml: not UTF-8 text .*: byte b'\\xef' at offset \d+"):
        load_airship(p)


def test_integer_literal_beyond_the_toml_limit(tmp_path):
    """tomllib raises a plain ValueError for integers over 4300 digits."""
    p = tmp_path / "huge.toml"
    text = resources.files("airship_gym.params").joinpath("skyship500.toml").read_text()
    p.write_text(text.replace("envelope_ET = 433440.0", "envelope_ET = " + "9" * 5000))
    with pytest.raises(AirshipFileError, match=r"huge\.toml: not valid TOML: .*4300 digits"):
        load_airship(p)


def test_integer_beyond_the_float_range():
    r = raw()
    r["structure"]["envelope_ET"] = 10**400
    expect(r, r"structure\.envelope_ET must be finite, got an integer of ~1e400")


def test_unreadable_path():
    with pytest.raises(AirshipFileError, match=r"cannot read airship file x{20}.*too long"):
        load_airship("x" * 5000 + ".toml")


@pytest.mark.parametrize("path, value, pattern", [
    (("structure", "envelope_ET"), 1e308, r"structure\.envelope_ET must be <= 1e\+10, got 1e\+308"),
    (("structure", "internal_pressure"), 1e9, r"structure\.internal_pressure must be <= 100000"),
    (("hull", "max_radius"), 1e6, r"hull\.max_radius must be <= 500, got 1e\+06"),
    (("fins", "semispan"), 1e5, r"fins\.semispan must be <= 1000, got 100000"),
    (("fins", "tip_le_offset"), -1e300, r"fins\.tip_le_offset must be >= -1000"),
    (("thrusters", 0, "max_thrust"), 1e12, r"thrusters\[0\]\.max_thrust must be <= 1e\+07"),
    (("thrusters", 1, "y"), -1e6, r"thrusters\[1\]\.y must be >= -1000, got -1e\+06"),
    (("actuators", "thrust_rate"), 1e300, r"actuators\.thrust_rate must be <= 1e\+10"),
    (("actuators", "vector_time_constant"), 1e7, r"actuators\.vector_time_constant must be <= "
                                                  r"1000"),
    (("mass", 0, "mass"), 1e30, r"mass\[0\]\.mass must be <= 1e\+10, got 1e\+30"),
    (("mass", 2, "z"), 1e4, r"mass\[2\]\.z must be <= 1000, got 10000"),
])
def test_absurd_magnitudes(path, value, pattern):
    r = raw()
    node = r
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    expect(r, pattern)


def test_every_number_has_an_upper_and_a_lower_bound():
    """Absurd magnitudes are rejected by the schema, not by a crash later in the physics."""
    import dataclasses
    from typing import get_type_hints

    from airship_gym.params import schema

    for cls in (schema.Environment, schema.Hull, schema.Structure, schema.Aerodynamics,
                schema.Fins, schema.Thruster, schema.Actuators, schema.MassComponent):
        hints = get_type_hints(cls)
        for f in dataclasses.fields(cls):
            if hints[f.name] is float or f.metadata.get("optional"):
                m = f.metadata
                assert m["le"] is not None or m["lt"] is not None, f"{cls.__name__}.{f.name}"
                assert m["ge"] is not None or m["gt"] is not None, f"{cls.__name__}.{f.name}"


@pytest.mark.parametrize("thrusters", [None, []])
def test_no_thrusters(thrusters):
    """The trims balance drag with thrust and the environments command the propulsors."""
    r = raw()
    if thrusters is None:
        del r["thrusters"]
    else:
        r["thrusters"] = thrusters
    expect(r, r"t\.toml: missing key: at least one \[\[thrusters\]\] propulsor is required")
