import os

import pytest

# Keep the added-mass cache inside the test session unless the caller chose one.
os.environ.setdefault("AIRSHIP_GYM_CACHE", os.path.join(os.path.dirname(__file__), "..",
                                                        ".cache", "airship_gym"))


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
