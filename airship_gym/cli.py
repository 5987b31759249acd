"""Command line: ``airship-gym modes | simulate``."""

from __future__ import annotations

import argparse
import json
import sys

from airship_gym.params.io import AirshipFileError


def _modes(args) -> int:
    from airship_gym.analysis.modal import format_summary, modal_summary, plot_modes

    s = modal_summary(args.airship, n_modes=args.n_modes, method=args.added_mass)
    if args.json:
        print(json.dumps(s.to_dict()))
    else:
        print(format_summary(s))
    if args.plot:
        path = plot_modes(s, args.plot)
        if not args.json:
            print(f"wrote {path}")
    return 0


def _simulate(args) -> int:
    from pathlib import Path

    from airship_gym.analysis.cases import plot_cases, run_case, write_csv

    models = ["flexible", "rigid"] if args.compare else [args.model]
    out = Path(args.out)
    results = []
    for model in models:
        res = run_case(args.case, model=model, duration=args.duration, speed=args.speed)
        results.append(res)
        name = "timeseries.csv" if len(models) == 1 else f"timeseries_{model}.csv"
        print(f"wrote {write_csv(res, out / name)}")
    if not args.no_plot:
        for p in plot_cases(results, out):
            print(f"wrote {p}")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="airship-gym", description="airship_gym command line")
    sub = ap.add_subparsers(dest="cmd", required=True)
    m = sub.add_parser("modes", help="vacuum and in-air bending modes, M33, M_qq, mass data")
    m.add_argument("--airship", default="skyship500",
                   help="shipped airship name or path to a TOML file (default: skyship500)")
    m.add_argument("--n-modes", type=int, default=2, help="bending modes per plane (1-8)")
    m.add_argument("--added-mass", choices=("bem", "spheroid"), default="bem",
                   help="bem: capytaine on the actual hull; spheroid: analytic, equivalent "
                        "ellipsoid (the paper's route)")
    m.add_argument("--json", action="store_true", help="print one JSON object")
    m.add_argument("--plot", metavar="FILE", help="write mode shapes and m(eps) to a PNG")
    m.set_defaults(func=_modes)
    s = sub.add_parser("simulate", help="the paper's time responses (case 1 and case 2)")
    s.add_argument("--case", choices=("elevator-step", "rudder-step"), required=True)
    s.add_argument("--model", choices=("flexible", "rigid", "quasi_static"), default="flexible")
    s.add_argument("--compare", action="store_true", help="flexible and rigid together")
    s.add_argument("--duration", type=float, default=60.0, help="seconds (default 60)")
    s.add_argument("--speed", type=float, default=30.0, help="trim airspeed [m/s]")
    s.add_argument("--out", default="out/simulate", help="output folder")
    s.add_argument("--no-plot", action="store_true")
    s.set_defaults(func=_simulate)
    args = ap.parse_args(argv)
    try:
        return args.func(args)
    except (AirshipFileError, ValueError, RuntimeError) as exc:
        print(f"airship-gym: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
