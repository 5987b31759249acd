import importlib.util
import os
import tempfile
from pathlib import Path

import pytest

# The test process computes in the benchmark's portable numerics (airship_gym.numerics), so
# the stored bit-for-bit references hold on every x86-64 CPU, AVX-512 or not. The module is
# loaded from its file: importing the package would import numpy before the variables are set.
_spec = importlib.util.spec_from_file_location(
    "_airship_gym_numerics", Path(__file__).resolve().parents[1] / "airship_gym" / "numerics.py")
_numerics = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_numerics)
if os.environ.get(_numerics.NUMERICS_VARIABLE, "").strip().lower() != "native":
    os.environ.update(_numerics.portable_environ(os.environ))

# Keep the added-mass cache inside the test session unless the caller chose one.
os.environ.setdefault("AIRSHIP_GYM_CACHE", os.path.join(os.path.dirname(__file__), "..",
                                                        ".cache", "airship_gym"))
# Run folders made by the tests are sealed with a key of the test process (inherited by the
# commands it starts), never with the user's own (airship_gym.benchmark.runs.run_key).
os.environ["AIRSHIP_GYM_RUN_KEY"] = os.path.join(tempfile.mkdtemp(prefix="airship_gym-key-"),
                                                 "run_key")


@pytest.fixture(scope="session")
def skyship():
    from airship_gym.params.io import load_airship
    return load_airship("skyship500")


@pytest.fixture(scope="session")
def ellipsoid():
    from airship_gym.params.io import load_airship
    return load_airship("ellipsoid_test")


@pytest.fixture(scope="session")
def sky_summary():
    from airship_gym.analysis.modal import modal_summary
    return modal_summary("skyship500")


@pytest.fixture(scope="session")
def built():
    """``built(ship="skyship500", variant="flexible", **kw)``: :func:`constants.build`, one
    call per distinct argument set per session (the BEM entry is cached on disk, but the
    modal analysis and the packing are redone by every build). Tests must not write into the
    arrays they get (``replace``/``_replace`` make copies)."""
    from airship_gym.model.constants import build

    memo: dict = {}

    def get(ship="skyship500", variant="flexible", **kw):
        key = (ship, variant, tuple(sorted((k, repr(v)) for k, v in kw.items())))
        if key not in memo:
            memo[key] = build(ship, variant, **kw)
        return memo[key]

    return get


@pytest.fixture(scope="session")
def sky_flex(built):
    """The shipped Skyship-500, flexible, 2 modes per plane (shared by the session)."""
    return built()


@pytest.fixture(scope="session")
def sky_rigid(built):
    return built(variant="rigid")
