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
    expect(r, r"hull\.profile must be one of \['elliptic_power', 'ellipsoid'\], got 'cigar'")


def test_segment_outside_hull():
    r = raw()
    seg = [m for m in r["mass"] if m["kind"] == "segment"][0]
    seg["end"] = 60.0
    expect(r, r"need 0 <= start < end <= hull\.length = 52, got start = 21\.42, end = 60")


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
