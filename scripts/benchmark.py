"""Speed of the dynamics core, with JSBSim's rigid ZLT-NT airship as the peer anchor.

Measures in one run (medians of ``--repeats`` timed repetitions, after a warm-up that also
triggers numba compilation or loads its cache):

* derivative evaluations per second (compiled loop, one flexible airship);
* control steps per second at 10 Hz control (dt = 0.01 s, 10 RK4 substeps) for one airship
  through ``Simulator.step`` (input checks included) and for batches of 16 and 256 through
  ``Simulator.step_batch`` (airship-steps per second);
* head to head, timed in alternation (so that load on a shared machine hits both alike):
  one flexible airship through ``Simulator.step`` and JSBSim's ZLT-NT (the ``jsbsim``
  package, extra ``[bench]``) at its default 120 Hz, 12 frames per 10 Hz control step; the
  ratio is the median of the per-repeat ratios, with its range. ``control_steps_per_s_single``
  of the flexible model is this head-to-head figure;
* the wall time of a full 0-130 m/s stability sweep (1 m/s) for each variant;
* environments (random actions in [-0.3, 0.3], pre-drawn; a finished episode is reset, and
  the reset is timed with the steps), timed in alternation in each repeat: the single
  ``gymnasium.make("FlexAirship-v2")`` (its wrappers included), JSBSim's ZLT-NT at the same
  10 Hz control rate, ``make_vec`` sync with 8 envs, the native vector env with 16 and 256
  envs (env-steps per second), and MuJoCo's Hopper-v5 through ``gymnasium.make`` (extra
  ``[bench]``). Ratios are medians of the per-repeat ratios;
* the model-predictive references (``agents/mpc.py``, extra ``[mpc]``): the QP solve time per
  10 Hz control step of the load-constrained MPC and of the oracle, median and 95th
  percentile over the steps of validation episodes of ``FlexAirshipGust-v2`` (after one
  warm-up episode), and the whole ``act`` (estimation and solve) median;
* the native vector env under load (``vector_load``): the single ``FlexAirship-v2`` and the
  vector env with 16 and 256 envs (its automatic thread count, and one and numba's most
  threads fixed), timed in alternation twice: ``alone`` (nothing added to the machine as it
  is) and ``loaded`` (one competing process spinning ``while True: pass``, a busy core).
  Each condition gives env-steps per second, the vector/single ratios (medians of the
  per-repeat ratios), the thread count the automatic choice held at the end and the 1-minute
  load average before it.

* the learners (``learners``): training steps per second of Stable-Baselines3's and sbx's
  (JAX, extra ``[jax]``) PPO, SAC and TQC with the published configs
  (``configs/train/``) on ``FlexAirshipGust-v3``, one torch and one XLA thread each, timed in
  alternation in segments of one PPO rollout or 1000 off-policy steps after a warm-up; the
  ratio is the median of the per-segment sbx/SB3 ratios. Skipped, saying so, without sbx.

``--sections`` runs a subset (``model,head_to_head,stability,envs,mpc,vector_load,learners``;
default all).

Run ``make bench`` or ``OPENBLAS_NUM_THREADS=1 python scripts/benchmark.py [--json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from airship_gym._jit import njit  # noqa: E402
from airship_gym.analysis.trim import trim_generalised  # noqa: E402
from airship_gym.model.constants import build  # noqa: E402
from airship_gym.model.dynamics import derivatives  # noqa: E402
from airship_gym.sim import Simulator  # noqa: E402

CONTROL_DT = 0.1


@njit   # not cached: numba's cache would not see changes of the derivatives it calls
def _eval_loop(x, u, gen, wind, c, n):
    s = 0.0
    for _ in range(n):
        s += derivatives(x, u, gen, wind, c)[7]
    return s


def _median_rate(fn, work, repeats):
    fn()  # warm-up
    rates = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        rates.append(work / (time.perf_counter() - t))
    return statistics.median(rates), min(rates), max(rates)


def bench_model(variant: str, repeats: int) -> dict:
    c = build("skyship500", variant)
    sim = Simulator(c, dt=0.01, control_dt=CONTROL_DT)
    tr = trim_generalised(sim, 30.0)
    u = tr.u.copy()
    u[0] = np.deg2rad(5.0)
    out = {}
    n_eval = 20000
    out["derivative_evals_per_s"] = _median_rate(
        lambda: _eval_loop(tr.x, u, tr.gen, sim._zero_wind, c.pk, n_eval), n_eval, repeats)[0]
    n_steps = 300

    def single():
        x = tr.x.copy()
        for _ in range(n_steps):
            x = sim.step(x, u, gen=tr.gen)
    out["control_steps_per_s_single"] = _median_rate(single, n_steps, repeats)[0]
    for B in (16, 256):
        X = np.tile(tr.x, (B, 1))
        U = np.tile(u, (B, 1))
        G = np.tile(tr.gen, (B, 1))
        k = max(2, 3000 // B)

        def batch(X=X, U=U, G=G, k=k):
            Y = X
            for _ in range(k):
                Y = sim.step_batch(Y, U, GEN=G)
        out[f"airship_steps_per_s_batch{B}"] = _median_rate(batch, k * B, repeats)[0]
    return out


def _jsbsim_airship():
    """JSBSim's ZLT-NT at 1000 ft, 40 kt, its XML warnings silenced (they go to the C++
    streams, so the file descriptors are redirected)."""
    import jsbsim

    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        sys.stdout.flush()
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        fdm = jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        fdm.load_model("ZLT-NT")
        fdm["ic/h-sl-ft"] = 1000.0
        fdm["ic/vc-kts"] = 40.0
        fdm.run_ic()
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(devnull)
    return fdm, jsbsim.__version__


def head_to_head(repeats: int) -> dict:
    """One flexible airship (Simulator.step, 10 Hz) against JSBSim's ZLT-NT, timed in
    alternation: each repeat times both back to back, so a burst of load on this shared
    machine hits both; the ratio is the median of the per-repeat ratios."""
    try:
        fdm, version = _jsbsim_airship()
    except ImportError:
        return {"jsbsim_airship_steps_per_s": None,
                "jsbsim_note": "jsbsim not installed (pip install -e '.[bench]')"}
    frames = int(round(CONTROL_DT / fdm.get_delta_t()))
    sim = Simulator(build("skyship500", "flexible"), dt=0.01, control_dt=CONTROL_DT)
    tr = trim_generalised(sim, 30.0)
    u = tr.u.copy()
    u[0] = np.deg2rad(5.0)
    n_ours, n_js = 300, 300

    def ours():
        x = tr.x.copy()
        for _ in range(n_ours):
            x = sim.step(x, u, gen=tr.gen)

    def theirs():
        for _ in range(n_js):
            for _ in range(frames):
                fdm.run()

    ours()
    theirs()   # warm-up
    r_ours, r_js = [], []
    for _ in range(repeats):
        for fn, n, rates in ((ours, n_ours, r_ours), (theirs, n_js, r_js)):
            t = time.perf_counter()
            fn()
            rates.append(n / (time.perf_counter() - t))
    ratios = [a / b for a, b in zip(r_ours, r_js, strict=True)]
    return {"control_steps_per_s_single": statistics.median(r_ours),
            "jsbsim_airship_steps_per_s": statistics.median(r_js),
            "ratio_vs_jsbsim_airship": statistics.median(ratios),
            "ratio_vs_jsbsim_min": min(ratios), "ratio_vs_jsbsim_max": max(ratios),
            "head_to_head_repeats": repeats,
            "jsbsim_frames_per_control_step": frames, "jsbsim_dt_s": fdm.get_delta_t(),
            "jsbsim_version": version}


def _env_runner(env, n, vector, seed=0):
    """A function stepping ``env`` n times with pre-drawn actions (resetting finished
    episodes of a single env); returns env-steps per call."""
    import numpy as np

    rng = np.random.default_rng(seed)
    acts = rng.uniform(-0.3, 0.3, (n, *env.action_space.shape)).astype(np.float32)
    env.reset(seed=seed)
    B = env.num_envs if vector else 1

    def run():
        for a in acts:
            _, _, te, tr, _ = env.step(a)
            if not vector and (te or tr):
                env.reset()
        return n * B

    return run


def bench_envs(repeats: int) -> dict:
    """Environment steps per second (module docstring), in alternation."""
    import gymnasium as gym

    import airship_gym  # noqa: F401  (registers the ids)

    runners = {
        "env_steps_per_s_single": _env_runner(gym.make("FlexAirship-v2"), 300, False),
        "env_steps_per_s_sync_8": _env_runner(
            gym.make_vec("FlexAirship-v2", num_envs=8, vectorization_mode="sync"), 40, True),
        "env_steps_per_s_vector_16": _env_runner(
            gym.make_vec("FlexAirship-v2", num_envs=16, vectorization_mode="vector_entry_point"),
            40, True),
        "env_steps_per_s_vector_256": _env_runner(
            gym.make_vec("FlexAirship-v2", num_envs=256,
                         vectorization_mode="vector_entry_point"), 4, True),
    }
    out = {}
    try:
        fdm, _ = _jsbsim_airship()
        frames = int(round(CONTROL_DT / fdm.get_delta_t()))

        def jsb(n=300):
            for _ in range(n):
                for _ in range(frames):
                    fdm.run()
            return n

        runners["jsbsim_airship_steps_per_s_env_run"] = jsb
    except ImportError:
        out["jsbsim_note"] = "jsbsim not installed (pip install -e '.[bench]')"
    try:
        runners["hopper_steps_per_s"] = _env_runner(gym.make("Hopper-v5"), 1000, False)
    except Exception as exc:   # mujoco missing: say so, do not fail the benchmark
        out["hopper_note"] = f"Hopper-v5 unavailable: {type(exc).__name__}: {exc}"
    for fn in runners.values():
        fn()      # warm-up: compilation, caches, trims
    rates = _alternate_rates(runners, repeats)
    for k, r in rates.items():
        out[k] = statistics.median(r)
    single = rates["env_steps_per_s_single"]

    if "jsbsim_airship_steps_per_s_env_run" in rates:
        js = rates["jsbsim_airship_steps_per_s_env_run"]
        out["env_ratio_vs_jsbsim_airship"] = statistics.median(
            a / b for a, b in zip(single, js, strict=True))
    for B in (16, 256):
        v = rates[f"env_steps_per_s_vector_{B}"]
        out[f"vector_{B}_over_single"] = statistics.median(
            a / b for a, b in zip(v, single, strict=True))
    out["env_repeats"] = repeats
    return out


def bench_stability(repeats: int) -> dict:
    """Wall time of the full 0-130 m/s (1 m/s) stability sweep of each variant (trim,
    linearisation, eigenvalues, labels and tracking), median of ``repeats``."""
    from airship_gym.analysis.stability import parse_speeds, stability_sweep

    speeds = parse_speeds("0:130:1")
    out = {}
    for v in ("rigid", "flexible", "quasi_static"):
        stability_sweep(v, speeds[:2])   # compiled code and added-mass cache loaded
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            stability_sweep(v, speeds)
            times.append(time.perf_counter() - t)
        out[f"stability_sweep_s_{v}"] = statistics.median(times)
    return out


def _alternate_rates(runners: dict, repeats: int) -> dict[str, list[float]]:
    """Work per second of each runner (a callable returning its work count), ``repeats``
    times, the runners in alternation so that a change in the machine's load hits all alike."""
    rates = {k: [] for k in runners}
    for _ in range(repeats):
        for k, fn in runners.items():
            t = time.perf_counter()
            work = fn()
            rates[k].append(work / (time.perf_counter() - t))
    return rates


def bench_mpc(episodes: int) -> dict:
    """QP solve time per control step of the MPC and the oracle on ``episodes`` validation
    episodes of the gust task (ms; median and 95th percentile), the whole act's median."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    import gymnasium as gym

    from airship_gym.agents.mpc import MPCPolicy
    from airship_gym.benchmark.splits import seeds

    out = {}
    env = gym.make("FlexAirshipGust-v2")
    for name in ("mpc", "oracle"):
        pol = MPCPolicy(preview=name == "oracle")
        acts = []
        for i, s in enumerate(seeds("validation", episodes + 1)):
            obs, _ = env.reset(seed=s)
            pol.reset(env)
            if i == 1:                       # the first episode warms up (design, QP setup)
                pol.solve_times.clear()
                pol.fallbacks = 0
            while True:
                t = time.perf_counter()
                a = pol.act(obs)
                if i:
                    acts.append(time.perf_counter() - t)
                obs, _, te, tr, _ = env.step(a)
                if te or tr:
                    break
        st = np.array(pol.solve_times) * 1e3
        out[f"{name}_solve_ms_median"] = float(np.median(st))
        out[f"{name}_solve_ms_p95"] = float(np.percentile(st, 95))
        out[f"{name}_act_ms_median"] = float(np.median(acts) * 1e3)
        out[f"{name}_steps_timed"] = int(st.size)
        out[f"{name}_fallbacks"] = int(pol.fallbacks)
    return out


def _busy_loop():
    """A competing process: one Python busy loop, a core's worth of load."""
    return subprocess.Popen([sys.executable, "-c", "while True: pass"],
                            stdin=subprocess.DEVNULL)


def bench_vector_load(repeats: int) -> dict:
    """The single env against the native vector env, without and with a competing busy
    process (module docstring)."""
    import gymnasium as gym

    import airship_gym  # noqa: F401  (registers the ids)
    from airship_gym import _jit as pool

    most = pool.max_threads()
    envs = {"single": (gym.make("FlexAirship-v2"), 1000, False)}
    for B, n in ((16, 150), (256, 12)):
        for threads in (None, *sorted({1, most})):
            key = f"vector_{B}" + ("" if threads is None else f"_threads_{threads}")
            env = gym.make_vec("FlexAirship-v2", num_envs=B,
                               vectorization_mode="vector_entry_point", num_threads=threads)
            envs[key] = (env, n, True)
    runners = {k: _env_runner(env, n, vector) for k, (env, n, vector) in envs.items()}
    for fn in runners.values():     # warm-up: caches, trims, the automatic choice's probe
        fn()
        fn()
    out = {"vector_load_numba_threads": most, "vector_load_repeats": repeats}
    for cond in ("alone", "loaded"):
        proc = _busy_loop() if cond == "loaded" else None
        try:
            if proc is not None:
                time.sleep(1.0)
            out[f"vector_load_{cond}_loadavg_1min"] = os.getloadavg()[0]
            rates = _alternate_rates(runners, repeats)
        finally:
            if proc is not None:
                proc.kill()
                proc.wait()
        single = rates["single"]
        for k, r in rates.items():
            out[f"vector_load_{cond}_{k}"] = statistics.median(r)
            if k != "single":
                out[f"vector_load_{cond}_{k}_over_single"] = statistics.median(
                    a / b for a, b in zip(r, single, strict=True))
        for B in (16, 256):
            out[f"vector_load_{cond}_vector_{B}_threads_held"] = \
                envs[f"vector_{B}"][0].unwrapped.core.threads.chooser.choice
    for env, _, _ in envs.values():
        env.close()
    return out


LEARNER_ENV = "FlexAirshipGust-v3"
LEARNER_ALGOS = ("ppo", "sac", "tqc")


def _learner(algo: str, backend: str, env_id: str):
    """The learner of ``configs/train/<algo>.yml`` for ``env_id`` from ``backend``, on the
    training env chain of ``train`` (native vector env, VecMonitor, VecNormalize as the config
    says), and the environment steps of one timed segment."""
    import torch
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from airship_gym.benchmark.zoo import (
        algo_class,
        load_config,
        rollout_steps,
        sbx_policy_kwargs,
        zoo_settings,
    )
    from airship_gym.envs.sb3 import make_sb3_vec_env

    torch.set_num_threads(1)
    cfg = load_config(algo, env_id)
    env_kw, norm_kw, hp = zoo_settings(cfg)
    n = int(cfg.get("n_envs", 1))
    venv = VecMonitor(make_sb3_vec_env(env_id, num_envs=n, seed=0, **env_kw))
    if norm_kw is not None:
        venv = VecNormalize(venv, **{"gamma": float(cfg.get("gamma", 0.99)), **norm_kw})
    if backend == "sbx":
        hp["policy_kwargs"] = sbx_policy_kwargs(hp.get("policy_kwargs") or {})
    model = algo_class(algo, backend)(cfg.get("policy", "MlpPolicy"), venv, seed=0,
                                      device="cpu", verbose=0, **hp)
    # PPO: one rollout and its epochs; off-policy: 1000 steps with their updates (past the
    # random-action phase of learning_starts, which the warm-up covers)
    segment = rollout_steps(algo, cfg) if algo == "ppo" else 1000
    warm = segment + (int(cfg.get("learning_starts", 0)) if algo != "ppo" else 0)
    return model, segment, warm


def bench_learners(repeats: int) -> dict:
    """Training steps per second (environment steps with the learner's updates) of the SB3
    and the sbx learners of PPO, SAC and TQC with the published configs on the gust task,
    timed in alternation after a warm-up (JAX's compilation, the replay buffer's random
    phase); ``learners_skipped`` where sbx is not installed."""
    from airship_gym.benchmark.zoo import SBX_XLA_FLAGS

    os.environ.setdefault("XLA_FLAGS", SBX_XLA_FLAGS)    # one XLA thread, as training sets
    try:
        import sbx
    except ImportError as exc:
        return {"learners_skipped": f"sbx is not installed ({exc}): pip install "
                                    "'airship_gym[jax]'"}
    import jax
    import stable_baselines3 as sb3

    out = {"learners_env": LEARNER_ENV, "learners_sb3": sb3.__version__,
           "learners_sbx": sbx.__version__, "learners_jax": jax.__version__,
           "learners_repeats": repeats, "learners_loadavg_1min": os.getloadavg()[0]}
    for algo in LEARNER_ALGOS:
        print(f"benchmark: {algo} with SB3 and sbx (warm-up, then {repeats} timed segments "
              "each)", file=sys.stderr)
        runners = {}
        for backend in ("sb3", "sbx"):
            model, segment, warm = _learner(algo, backend, LEARNER_ENV)
            model.learn(warm)

            def run(model=model, segment=segment):
                model.learn(segment, reset_num_timesteps=False)
                return segment

            runners[backend] = run
        rates = _alternate_rates(runners, repeats)
        for backend, r in rates.items():
            out[f"learners_{algo}_{backend}_steps_per_s"] = statistics.median(r)
        out[f"learners_{algo}_sbx_over_sb3"] = statistics.median(
            a / b for a, b in zip(rates["sbx"], rates["sb3"], strict=True))
    return out


SECTIONS = ("model", "head_to_head", "stability", "envs", "mpc", "vector_load", "learners")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--variants", default="flexible,rigid,quasi_static")
    ap.add_argument("--sections", default=",".join(SECTIONS),
                    help=f"comma-separated subset of {','.join(SECTIONS)}")
    args = ap.parse_args()
    sections = [x.strip() for x in args.sections.split(",") if x.strip()]
    unknown = sorted(set(sections) - set(SECTIONS))
    if unknown:
        ap.error(f"unknown section(s) {unknown}; known: {list(SECTIONS)}")
    res = {"machine": f"{platform.machine()}, {os.cpu_count()} cores, "
                      f"{platform.python_implementation()} {platform.python_version()}",
           "control_rate_hz": 1.0 / CONTROL_DT, "dt_s": 0.01, "repeats": args.repeats}
    if "model" in sections:
        for v in args.variants.split(","):
            r = bench_model(v, args.repeats)
            if v == "flexible":
                res.update(r)
            else:
                res.update({f"{k}_{v}": val for k, val in r.items()})
    if "head_to_head" in sections:
        res.update(head_to_head(max(9, args.repeats)))
    if "stability" in sections:
        res.update(bench_stability(min(3, args.repeats)))
    if "envs" in sections:
        res.update(bench_envs(max(9, args.repeats)))
    if "mpc" in sections:
        res.update(bench_mpc(2))
    if "vector_load" in sections:
        res.update(bench_vector_load(max(9, args.repeats)))
    if "learners" in sections:
        res.update(bench_learners(args.repeats))
    if args.json:
        print(json.dumps(res))
    else:
        w = max(len(k) for k in res)
        for k, v in res.items():
            print(f"{k:<{w}}  {v:,.4g}" if isinstance(v, float) else f"{k:<{w}}  {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
