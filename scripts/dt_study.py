"""RK4 time-step convergence over the paper's case 1 (docs/model.md: the choice of the default dt).

Case 1 (30 m/s trim, 10 deg elevator step) for 10 s, states sampled every 0.05 s, against a
reference at dt = 0.3125 ms. Prints the largest error of rigid-body states (u, w, q) and of
elastic states (q3, q3_dot) for each dt, and the ratio to the previous dt::

    python scripts/dt_study.py
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from airship_gym.analysis.trim import trim_generalised
from airship_gym.model.constants import build
from airship_gym.sim import Simulator

DTS = (0.025, 0.0125, 0.01, 0.005, 0.0025)
REF = 0.0003125


def run(c, dt, seconds=10.0, control=0.05):
    sim = Simulator(c, dt=dt, control_dt=control)
    tr = trim_generalised(sim, 30.0)
    x, u = tr.x.copy(), tr.u.copy()
    u[0] = np.deg2rad(10)
    out = []
    for _ in range(int(round(seconds / control))):
        x = sim.step(x, u, gen=tr.gen)
        out.append(x.copy())
    return np.array(out)


def main(argv=None) -> int:
    argparse.ArgumentParser(description=__doc__.split("\n\n")[0]).parse_args(argv)
    print("dt_study: case 1 at 5 time steps and the reference, rigid and flexible (a few "
          "seconds)", file=sys.stderr, flush=True)
    lines = ["| model | dt [s] | max error u, w [m/s] | max error q [rad/s] | max error q3 | "
             "max error q3_dot | ratio to previous dt (elastic) |", "|---|---|---|---|---|---|---|"]
    for model in ("rigid", "flexible"):
        c = build("skyship500", model)
        ref = run(c, REF)
        prev = None
        for dt in DTS:
            r = run(c, dt)
            e_uw = np.abs(r[:, [7, 9]] - ref[:, [7, 9]]).max()
            e_q = np.abs(r[:, 11] - ref[:, 11]).max()
            e_q3 = np.abs(r[:, 15] - ref[:, 15]).max()
            e_q3d = np.abs(r[:, 19] - ref[:, 19]).max()
            el = max(e_q3, e_q3d)
            ratio = f"{prev / el:.1f}" if (prev and model == "flexible") else ""
            prev = el
            lines.append(f"| {model} | {dt:g} | {e_uw:.2e} | {e_q:.2e} | "
                         f"{e_q3 if model == 'flexible' else 0:.2e} | "
                         f"{e_q3d if model == 'flexible' else 0:.2e} | {ratio} |")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
