import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))


@pytest.fixture(scope="session")
def zero_suite():
    """``zero_suite(env_id)``: the zero-action policy's summary over the 2-episode suite,
    evaluated once per env id and session (the PID and both LQR tests compare with it)."""
    import evaluate

    memo: dict = {}

    def get(env_id):
        if env_id not in memo:
            memo[env_id] = evaluate.evaluate("zero", env_id, 2)[0]
        return memo[env_id]

    return get
