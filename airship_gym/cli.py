"""Command line: ``airship-gym modes [--json] [--plot FILE]``."""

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
    args = ap.parse_args(argv)
    try:
        return args.func(args)
    except (AirshipFileError, ValueError) as exc:
        print(f"airship-gym: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
