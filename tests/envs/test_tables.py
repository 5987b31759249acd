"""The observation/action tables (envs/tables.py) against the compiled kernel that writes the
observation and maps the actions, and the codes the kernel exchanges with Python."""

import math

import numpy as np
import pytest

from airship_gym.envs.core import AirshipCore
from airship_gym.envs.tables import (
    FAILURES,
    N_FLIGHT_OBS,
    OBS_INDEX,
    OBS_SCALES,
    OBS_TABLE,
    STATUS,
    Status,
    Variant,
    action_to_physical,
    obs_index,
    physical_to_action,
)
from airship_gym.model.state import euler_from_quat


@pytest.fixture(scope="module")
def core():
    c = AirshipCore(1, "full", elastic_obs="modal")
    c.reset_rows(np.array([0]), [np.random.default_rng(8)])
    rng = np.random.default_rng(9)
    for _ in range(30):
        c.advance(rng.uniform(-0.7, 0.7, (1, c.n_act)))
    return c


def _table_obs(core):
    """The flight observation rebuilt in NumPy from the state, by the table."""
    x, fl = core.X[0], core.flight[0]
    phi, theta, psi = euler_from_quat(x[3:7])
    wrap = (psi - core.cmd[0, 2] + math.pi) % (2 * math.pi) - math.pi
    raw = {"airspeed_error": fl[0] - core.cmd[0, 0], "altitude_error": -x[2] - core.cmd[0, 1],
           "heading_error": wrap, "u": x[7], "v": x[8], "w": x[9], "p": x[10], "q": x[11],
           "r": x[12], "roll": phi, "pitch": theta}
    pos = physical_to_action(core.act[0].copy(), core.limits)
    raw.update(zip(("elevator", "rudder", "thrust", "vector"), pos, strict=True))
    return np.array([raw[e.name] / (OBS_SCALES[e.scale] if e.scale else 1.0)
                     for e in OBS_TABLE])


def test_kernel_observation_follows_the_table(core):
    assert core.obs_names[:N_FLIGHT_OBS] == [e.name for e in OBS_TABLE]
    np.testing.assert_allclose(core.obs[0, :N_FLIGHT_OBS], _table_obs(core), rtol=2e-6,
                               atol=1e-6)                      # float32 observation
    # the modal block after the flight entries
    N2 = 2 * core.N
    np.testing.assert_allclose(core.obs[0, N_FLIGHT_OBS:N_FLIGHT_OBS + N2],
                               core.X[0, core.lay.q] / core.q_ref, rtol=2e-6, atol=1e-7)


def test_obs_index_names_the_unknown():
    assert obs_index("q", "pitch") == (OBS_INDEX["q"], OBS_INDEX["pitch"])
    with pytest.raises(KeyError, match="no observation entry 'theta'"):
        obs_index("theta")


def test_action_mapping_round_trip_and_thrust_convention():
    lim = np.array([0.4, 0.4, 4500.0, 1.7])
    a = np.array([[-1.0, 0.25, -1.0, 0.5], [1.0, -0.5, 0.0, -1.0]])
    p = action_to_physical(a, lim)
    np.testing.assert_array_equal(p[:, 2], [0.0, 2250.0])      # idle, half thrust
    np.testing.assert_allclose(physical_to_action(p, lim), a, rtol=0, atol=1e-15)


def test_codes():
    assert STATUS == ("", "diverged", "wrinkling", "envelope", "time_limit")
    assert [s.failure for s in Status] == [False, True, True, True, False]
    assert sorted(FAILURES) == [Status.DIVERGED, Status.WRINKLING, Status.ENVELOPE]
    assert [Variant.of(n) for n in ("flexible", "rigid", "quasi_static")] == [0, 1, 2]
    for v in ("flexible", "rigid", "quasi_static"):
        assert AirshipCore(1, "speed", variant=v).params.variant == Variant.of(v)


def test_docstring_ranges_come_from_the_shipped_file():
    from airship_gym.envs.flex_airship import FlexAirshipEnv, _shipped
    from airship_gym.params.io import load_airship

    ship = load_airship("skyship500")
    ranges, lags, pressure = _shipped()
    assert pressure == ship.structure.internal_pressure
    assert f"p = {pressure:g} Pa" in FlexAirshipEnv.__doc__
    assert f"a * {ship.fins.max_deflection_deg:g} deg" in ranges["elevator"]
    assert f"{ship.thrusters[0].max_thrust:g} N" in ranges["thrust"]
    assert f"surfaces {ship.actuators.surface_time_constant:g} s" in lags
    assert ranges["thrust"] in FlexAirshipEnv.__doc__ and lags.split("\n")[0] in \
        FlexAirshipEnv.__doc__


def test_reward_columns_follow_reward_terms():
    """The kernel writes the terms in REWARD_TERMS' order: check each column by its formula,
    under the v2 reward (effort from trim, the load hinge) and the v1 reward."""
    from airship_gym.envs.tasks import LOAD_THRESHOLD, REWARD_TERMS

    assert [t.name for t in REWARD_TERMS] == ["tracking", "effort", "rate", "load", "failure"]
    for version in (2, 1):
        c = AirshipCore(1, "pitch", reward_version=version)
        c.reset_rows(np.array([0]), [np.random.default_rng(2)])
        prev = c.a_prev[0].copy()
        trim = c.trim_a[0, c.active] if version == 2 else 0.0
        a = np.array([[0.3, -0.6]])
        c.advance(a)
        info = c.info_row(0)
        w = c.weights
        assert info["reward_effort"] == pytest.approx(-w["effort"] * np.mean((a - trim) ** 2),
                                                      rel=1e-12)
        assert info["reward_rate"] == pytest.approx(-w["rate"] * np.mean((a[0] - prev) ** 2),
                                                    rel=1e-12)
        r0 = LOAD_THRESHOLD if version == 2 else 0.0
        h = max(0.0, c.last_ratio[0] - r0) / (1.0 - r0)
        assert info["reward_load"] == pytest.approx(-w["load"] * h ** 2, rel=1e-12, abs=0.0)
        assert info["reward_failure"] == 0.0
        assert 0.0 < info["reward_tracking"] <= w["tracking"]
        assert float(c.reward[0]) == pytest.approx(sum(info[f"reward_{t.name}"]
                                                       for t in REWARD_TERMS), rel=1e-12)
        assert set(c.info_arrays()) == set(info)


def test_kernel_codes_match_the_tables():
    """The integer codes numba freezes into kernels.py are the tables' ones."""
    from airship_gym.envs import kernels
    from airship_gym.envs.config import ELASTIC_OBS

    assert (kernels.V_FLEXIBLE, kernels.V_QUASI_STATIC) == (Variant.FLEXIBLE,
                                                            Variant.QUASI_STATIC)
    codes = (kernels.S_RUNNING, kernels.S_DIVERGED, kernels.S_WRINKLING, kernels.S_ENVELOPE,
             kernels.S_TIME_LIMIT)
    assert codes == tuple(Status)
    assert (ELASTIC_OBS[kernels.ELASTIC_BENDING], ELASTIC_OBS[kernels.ELASTIC_MODAL]) == \
        ("bending", "modal")
    assert kernels.N_FLIGHT_OBS == N_FLIGHT_OBS


def test_kernel_records_share_the_core_arrays():
    """EnvParams/EnvState hold the core's arrays themselves (no copies), so an in-place change
    of a core array is what the next step sees."""
    core = AirshipCore(1, "speed")
    P, S = core._P, core._S
    assert S.X is core.X and S.obs is core.obs and S.err_hist is core.err_hist
    assert P.lag is core.lag and P.limits is core.limits and P.max_steps == core.max_steps


def test_names_are_public_on_the_envs():
    import gymnasium as gym

    env = gym.make("FlexAirshipPitch-v1", elastic_obs="modal")
    names = env.unwrapped.obs_names
    assert len(names) == env.observation_space.shape[0]
    assert names[OBS_INDEX["pitch"]] == "pitch" and names[N_FLIGHT_OBS] == "q1"
    assert env.unwrapped.action_names == ("elevator", "thrust")
    env.close()
    venv = gym.make_vec("FlexAirshipSpeed-v1", num_envs=2, vectorization_mode="vector_entry_point")
    assert venv.unwrapped.action_names == ("thrust",)
    assert len(venv.unwrapped.obs_names) == venv.single_observation_space.shape[0]
    venv.close()


def test_one_variant_enum_for_the_model_tables_and_command_line():
    from airship_gym.model import constants, variant
    from airship_gym.model.constants import build

    assert Variant is variant.Variant is constants.Variant
    assert constants.VARIANTS == variant.VARIANTS == ("flexible", "rigid", "quasi_static")
    assert [Variant.of(n) for n in variant.VARIANTS] == list(Variant)
    assert [v.label for v in Variant] == list(variant.VARIANTS)
    with pytest.raises(ValueError, match="variant must be one of"):
        Variant.of("elastic")
    with pytest.raises(ValueError, match="variant must be one of"):
        build("ellipsoid_test", "elastic")
    c = build("ellipsoid_test", "rigid", n_modes=2, added_mass_method="spheroid")
    assert c.variant == Variant.RIGID and type(c.variant) is int
    r = c.replace(variant=Variant.QUASI_STATIC)
    assert type(r.variant) is int and r.variant == 2
