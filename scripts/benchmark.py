"""Speed of the dynamics core, with JSBSim's rigid ZLT-NT airship as the peer anchor.

Measures in one run (medians of ``--repeats`` timed repetitions, after a warm-up that also
triggers numba compilation or loads its cache):

* derivative evaluations per second (compiled loop, one flexible airship);
* control steps per second at 10 Hz control (dt = 0.01 s, 10 RK4 substeps) for one airship
  through ``Simulator.step`` (input checks included) and for batches of 16 and 256 through
  ``Simulator.step_batch`` (airship-steps per second);
* JSBSim's ZLT-NT (the ``jsbsim`` package, extra ``[bench]``) at its default 120 Hz, run 12
  frames per 10 Hz control step, and the ratio of the two single-airship figures.

Run ``make bench`` or ``OPENBLAS_NUM_THREADS=1 python scripts/benchmark.py [--json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

from airship_gym.analysis.trim import trim_generalised  # noqa: E402
from airship_gym.model.constants import build  # noqa: E402
from airship_gym.model.dynamics import derivatives  # noqa: E402
from airship_gym.sim import Simulator  # noqa: E402

CONTROL_DT = 0.1


@njit(cache=True)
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


def bench_jsbsim(repeats: int) -> dict:
    try:
        import jsbsim
    except ImportError:
        return {"jsbsim_airship_steps_per_s": None,
                "jsbsim_note": "jsbsim not installed (pip install -e '.[bench]')"}
    # JSBSim prints its XML warnings on the C++ streams: silence the file descriptors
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
    frames = int(round(CONTROL_DT / fdm.get_delta_t()))
    n_steps = 1000

    def run():
        for _ in range(n_steps):
            for _ in range(frames):
                fdm.run()
    rate = _median_rate(run, n_steps, repeats)[0]
    return {"jsbsim_airship_steps_per_s": rate, "jsbsim_frames_per_control_step": frames,
            "jsbsim_dt_s": fdm.get_delta_t(), "jsbsim_version": jsbsim.__version__}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--variants", default="flexible,rigid,quasi_static")
    args = ap.parse_args()
    res = {"machine": f"{platform.machine()}, {os.cpu_count()} cores, "
                      f"{platform.python_implementation()} {platform.python_version()}",
           "control_rate_hz": 1.0 / CONTROL_DT, "dt_s": 0.01, "repeats": args.repeats}
    for v in args.variants.split(","):
        r = bench_model(v, args.repeats)
        if v == "flexible":
            res.update(r)
        else:
            res.update({f"{k}_{v}": val for k, val in r.items()})
    res.update(bench_jsbsim(args.repeats))
    js = res.get("jsbsim_airship_steps_per_s")
    res["ratio_vs_jsbsim_airship"] = (res["control_steps_per_s_single"] / js) if js else None
    if args.json:
        print(json.dumps(res))
    else:
        w = max(len(k) for k in res)
        for k, v in res.items():
            print(f"{k:<{w}}  {v:,.4g}" if isinstance(v, float) else f"{k:<{w}}  {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
