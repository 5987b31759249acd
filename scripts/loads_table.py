"""Peak load ratio M_b/M_w of the gust task with the trim controls held for 60 s, seeds 3 and 4
(docs/benchmark.md, "Loads seen in the environments"; the same rollout as
tests/envs/test_rollouts.py's _hold_trim_peak). Prints one line per case: the two peaks and,
for an episode that ended early, why and when [s]. Three models: FlexAirshipGust-v0
(the physics of skyship500_v0.toml), v0 with the gust strip load on (its effect alone) and
FlexAirshipGust-v1 (skyship500.toml's hull and masses, fins in M_rr and the gust strip load).
Run from the repository root:
``OPENBLAS_NUM_THREADS=1 PYTHONPATH=. python scripts/loads_table.py``."""
import argparse
import sys

import gymnasium as gym

import airship_gym  # noqa: F401


def peak(seed, env_id, **kw):
    """Peak M_b/M_w over the episode and ("reason", t_end) if it was terminated."""
    env = gym.make(env_id, **kw)
    env.reset(seed=seed)
    core = env.unwrapped.core
    hold = core.trim_a[0, core.active]
    p, t_end, why = 0.0, None, ""
    for k in range(600):
        _, _, te, tr, info = env.step(hold)
        p = max(p, info["load_ratio"])
        if te or tr:
            why = info.get("termination", "") if te else ""
            t_end = (k + 1) * 0.1
            break
    return p, (why, t_end) if why else ""


CASES = [("calm", dict(turbulence_w20=0.0, gust=False)),
         ("turbulence alone", dict(gust=False)),
         ("gust alone", dict(turbulence_w20=0.0)),
         ("both", {}),
         ("rigid, both", dict(variant="rigid")),
         ("quasi-static calm", dict(variant="quasi_static", turbulence_w20=0.0, gust=False)),
         ("quasi-static both", dict(variant="quasi_static"))]
MODELS = [("FlexAirshipGust-v0", {}), ("FlexAirshipGust-v0 + gust strip", {"terms": {}}),
          ("FlexAirshipGust-v1", {})]


def main(argv=None) -> int:
    argparse.ArgumentParser(description=__doc__.split("\n\n")[0]).parse_args(argv)
    for label, extra in MODELS:
        env_id = label.split()[0]
        print(f"peak M_b/M_w, {label}, trim held 60 s, seeds 3 and 4", flush=True)
        for name, kw in CASES:
            out = [peak(s, env_id, **kw, **extra) for s in (3, 4)]
            print(f"  {name:22s} " + "  ".join(f"{p:.3f} {e}" for p, e in out), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
