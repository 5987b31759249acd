import pytest


@pytest.fixture(scope="session")
def zero_suite():
    """``zero_suite(env_id)``: the zero-action policy's summary over the first 2 test
    episodes, evaluated once per env id and test process (the PID and both LQR tests compare
    with it)."""
    from airship_gym.benchmark import evaluate

    memo: dict = {}

    def get(env_id):
        if env_id not in memo:
            memo[env_id] = evaluate("zero", env_id, "test", 2).summary()
        return memo[env_id]

    return get
