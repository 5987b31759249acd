"""airship_gym: a flexible-airship simulator (Li, Nahon & Sharf, AIAA J. 2009) for RL and analysis.

Importing the package registers the environments with Gymnasium (string entry points: the
environment modules, and with them numba's compiled physics, load only on ``gymnasium.make``).
It pulls in no torch or stable-baselines3 code.
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.2.0"

_TASKS = {"FlexAirship": ("FlexAirshipEnv", "full"),
          "FlexAirshipPitch": ("FlexAirshipPitchEnv", "pitch"),
          "FlexAirshipHeading": ("FlexAirshipHeadingEnv", "heading"),
          "FlexAirshipSpeed": ("FlexAirshipSpeedEnv", "speed"),
          "FlexAirshipGust": ("FlexAirshipGustEnv", "gust")}
# A changed dynamics or reward is a new version (Gymnasium's rule). v2: the v2 reward
# (tasks.REWARD_VERSIONS[2]: effort from trim, the load term a hinge above 0.5 M_w, a fixed
# failure penalty), v1 physics. v1: fin added mass in M_rr and the joint hull and mass
# calibration of skyship500.toml, the gust strip load along the hull; the v1 reward. v0: the
# physics of skyship500_v0.toml (same code: the fins out of M_rr, the gust strip term off),
# the v1 reward; the first published baselines.
VERSIONS = {"v2": {}, "v1": {"reward_version": 1},
            "v0": {"ship": "skyship500_v0", "terms": {"gust": False}, "reward_version": 1}}
_TASK_IDS = {f"{name}-{v}": (cls, task, kw) for v, kw in VERSIONS.items()
             for name, (cls, task) in _TASKS.items()}
# The constrained (safe-RL) ids: v2 reward without the load term, the load as info["cost"],
# the episode cost budget in the kwargs (envs/tasks.py, "pitch_safe" and "gust_safe").
# The budgets live here, not in envs/tasks.py (which reads them), so that registering the ids
# imports none of the environment modules.
SAFE_TASKS = {"FlexAirshipPitchSafe-v0": ("FlexAirshipPitchSafeEnv", "pitch_safe"),
              "FlexAirshipGustSafe-v0": ("FlexAirshipGustSafeEnv", "gust_safe")}
# [E] about half of LQR's mean episode cost on the first 20 suite episodes (Pitch
# 0.060, Gust 1.059; PID 0.001 and 1.020, LQR on the flexible model 0.000 and 1.358), so that
# the constraint binds for the best classical reference; README, "Constrained tasks"
# turbulence_safe (FlexAirshipGustSafe-v3): [E] set on validation episodes only (README,
# "Benchmark suite"; the cost above SUITE_COST's 0.6 M_w, failures charged): the geometric
# mean of the load-constrained MPC's mean episode cost (0.276 over the first 60 validation
# episodes, airship_gym.agents.mpc.CONSTRAINED's settings) and the lowest classical reference's
# over the first 50 (PID 1.23; LQR 1.51, zero-action 2.62 with 3 envelope failures), 0.58, to
# one digit; whether it binds and is met on the test episodes is measured
# (docs/benchmark/headroom.json, tested). Physically: the load's excess over 0.6 M_w summed
# over the 600 steps, e.g. 6 s at 0.61 M_w or 1.2 s at 0.65 M_w
SAFE_COST_BUDGETS = {"pitch_safe": 0.03, "gust_safe": 0.5, "turbulence_safe": 0.6}
_TASK_IDS.update({i: (cls, task, {"cost_budget": SAFE_COST_BUDGETS[task]})
                  for i, (cls, task) in SAFE_TASKS.items()})
# The benchmark suite's ids (airship_gym.benchmark.suite: each one's headroom measured on the
# test episodes, docs/benchmark/headroom.json), in the suite's version numbering
# The suite's constrained task: the cost is the load above SUITE_COST["load_limit"] of the
# wrinkling moment and a failure ending charges the rest of the episode at the worst
# per-step cost (failure_cost), so that crashing never meets the budget.
# [E] load_limit 0.6: the hull's static trim load is 0.33-0.35 M_w and the suite's
# turbulence takes every reference's peak to 0.70-0.72 (docs/benchmark/headroom.json): at 0.6
# the classical references pay in most episodes, while flying slower (the gust load grows
# with airspeed) keeps a controller below it
SUITE_COST = {"load_limit": 0.6, "failure_cost": True}
SUITE_TASKS = {"FlexAirshipGust-v3": ("FlexAirshipTurbulenceEnv", "turbulence", {}),
               "FlexAirshipGustSafe-v3": ("FlexAirshipTurbulenceSafeEnv", "turbulence_safe",
                                          {"cost_budget": SAFE_COST_BUDGETS["turbulence_safe"],
                                           **SUITE_COST})}
_TASK_IDS.update(SUITE_TASKS)
EPISODE_STEPS = 600      # 60 s at the default 10 Hz (the environments' episode_seconds)

# "Solved" = LQR level: spec.reward_threshold is LQR's mean return on the first 20 episodes
# of the evaluation suite (scripts/evaluate.py --policy lqr --episodes 20; README,
# "Results"), rounded down to 0.1. The -v1 and -v0 ids keep none (their reward is older).
REWARD_THRESHOLDS = {"FlexAirship-v2": 508.6, "FlexAirshipHeading-v2": 547.7,
                     "FlexAirshipSpeed-v2": 573.0,
                     "FlexAirshipPitch-v2": 560.4, "FlexAirshipGust-v2": 379.8,
                     "FlexAirshipPitchSafe-v0": 560.9, "FlexAirshipGustSafe-v0": 395.5,
                     # the suite's ids: the constrained MPC's mean return on the first 20
                     # test episodes (airship-gym headroom, docs/benchmark/headroom.json;
                     # 0 of 20 wrinkled), rounded down to 0.1
                     "FlexAirshipGust-v3": 496.4, "FlexAirshipGustSafe-v3": 495.7}

# The registered time limit is the environments' default episode (EPISODE_STEPS steps, 60 s
# at 10 Hz, the default episode_seconds): gymnasium.make wraps it as a TimeLimit (or make's
# own max_episode_steps) around the single env, which ends its episode at the same step by
# itself so that its last step carries the episode metrics (envs/flex_airship.py); make_vec
# passes it to the vector env as its max_episode_steps (envs/config.py, "Episode length").
for _id, (_cls, _task, _kw) in _TASK_IDS.items():
    if _id not in registry:
        register(id=_id, entry_point=f"airship_gym.envs.flex_airship:{_cls}",
                 vector_entry_point=f"airship_gym.envs.vector:{_task}_vector",
                 max_episode_steps=EPISODE_STEPS, reward_threshold=REWARD_THRESHOLDS.get(_id),
                 kwargs=dict(_kw))

__all__ = ["__version__"]
