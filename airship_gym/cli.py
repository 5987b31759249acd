"""Command line: ``airship-gym modes | simulate | stability | et-sweep | bode | report``."""

from __future__ import annotations

import argparse
import json
import math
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


def _stability(args) -> int:
    from airship_gym.analysis.stability import (
        format_table,
        parse_speeds,
        plot_stability,
        stability_sweep,
    )

    res = stability_sweep(args.model, parse_speeds(args.speeds), args.airship, args.n_modes)
    if args.json:
        print(json.dumps(res.to_dict()))
    else:
        print(format_table(res))
    if args.plot:
        for p in plot_stability(res, args.plot):
            if not args.json:
                print(f"wrote {p}")
    return 0


def _et_sweep(args) -> int:
    from airship_gym.analysis.stability import et_sweep, parse_speeds
    from airship_gym.params.io import load_airship

    et0 = load_airship(args.airship).structure.envelope_ET
    scales = parse_speeds(args.scales)        # same syntax: start:stop:step or a list
    if (scales <= 0).any():
        raise ValueError("ET scales must be > 0")
    results = et_sweep(et0 * scales, args.model, parse_speeds(args.speeds), args.airship,
                       args.n_modes, workers=args.workers)
    rows = []
    for s, r in zip(scales, results, strict=True):
        first = min(r.instabilities, key=lambda i: i.speed_m_s) if r.instabilities else None
        rows.append({"et_scale": float(s), "envelope_ET": float(et0 * s),
                     "instabilities": [i.to_dict() for i in r.instabilities],
                     "lowest_speed_m_s": None if first is None else first.speed_m_s,
                     "lowest_mode": None if first is None else f"{first.plane} {first.mode} "
                                                              f"({first.kind})"})
    crossing = _et_crossing(rows, args.operating_speed)
    if args.json:
        print(json.dumps({"model": args.model, "envelope_ET_file": et0, "sweep": rows,
                          "operating_speed_m_s": args.operating_speed,
                          "envelope_ET_at_operating_speed": crossing}))
        return 0
    print(f"{args.model} model, ET of the file {et0:g} N/m")
    print(f"{'ET scale':>9} {'ET [N/m]':>12} {'lowest instability':>20}  mode")
    for r in rows:
        v = "none" if r["lowest_speed_m_s"] is None else f"{r['lowest_speed_m_s']:.1f} m/s"
        print(f"{r['et_scale']:9.3g} {r['envelope_ET']:12.4g} {v:>20}  {r['lowest_mode'] or ''}")
    if crossing is None:
        print(f"the lowest instability speed does not cross {args.operating_speed:g} m/s "
              "between these ET values")
    else:
        print(f"instability reaches {args.operating_speed:g} m/s at ET = {crossing:.4g} N/m "
              f"({crossing / et0:.3g} x the file's ET; log-log interpolation)")
    return 0


def _et_crossing(rows, v_op):
    """ET at which the lowest instability speed equals v_op (log-log interpolation between
    neighbouring ET values of the sweep), or None."""
    pts = [(r["envelope_ET"], r["lowest_speed_m_s"]) for r in rows
           if r["lowest_speed_m_s"] is not None]
    for (e0, v0), (e1, v1) in zip(pts, pts[1:], strict=False):
        if (v0 - v_op) * (v1 - v_op) <= 0 and v0 != v1:
            f = (math.log(v_op) - math.log(v0)) / (math.log(v1) - math.log(v0))
            return math.exp(math.log(e0) + f * (math.log(e1) - math.log(e0)))
    return None


def _bode(args) -> int:
    from airship_gym.analysis.frequency import bode_pairs, plot_bode
    from airship_gym.analysis.linearize import linearize_at

    models = [linearize_at(args.speed, v, args.airship) for v in ("flexible", "rigid")]
    resp = bode_pairs(models)
    for r in resp:
        w, db = r.peak()
        print(f"{r.variant:9s} {r.output}/{r.input}: peak {db:+.2f} dB at {w:.3g} rad/s")
    if args.plot:
        print(f"wrote {plot_bode(resp, args.plot)}")
    return 0


def _report(args) -> int:
    from airship_gym.analysis.report import make_report

    print(f"wrote {make_report(args.out, args.speeds, ship=args.airship)}")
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
    for name, fn, hlp in (("stability", _stability, "eigenvalues against speed, instabilities"),
                          ("et-sweep", _et_sweep, "instability speeds against envelope ET")):
        st = sub.add_parser(name, help=hlp)
        st.add_argument("--model", choices=("flexible", "rigid", "quasi_static"),
                        default="flexible")
        st.add_argument("--speeds", default="0:130:1",
                        help="start:stop:step (stop included) or a comma list [m/s]")
        st.add_argument("--airship", default="skyship500")
        st.add_argument("--n-modes", type=int, default=2)
        st.add_argument("--json", action="store_true", help="print one JSON object")
        st.set_defaults(func=fn)
        if name == "stability":
            st.add_argument("--plot", metavar="DIR", help="write Figs. 14-20 style PNGs here")
        else:
            st.add_argument("--scales", default="0.02,0.05,0.1,0.2,0.3,0.5,0.7,1,1.5,2",
                            help="multiples of the file's ET (list or start:stop:step)")
            st.add_argument("--workers", type=int, default=None,
                            help="processes (default: one per core)")
            st.add_argument("--operating-speed", type=float, default=30.0,
                            help="report the ET at which instability reaches this speed")
    b = sub.add_parser("bode", help="q/delta_E and r/delta_R, flexible and rigid (Fig. 13)")
    b.add_argument("--speed", type=float, default=30.0, help="trim airspeed [m/s]")
    b.add_argument("--airship", default="skyship500")
    b.add_argument("--plot", metavar="FILE", help="write the Bode plot to a PNG")
    b.set_defaults(func=_bode)
    r = sub.add_parser("report", help="every eigen-analysis figure and the paper comparison")
    r.add_argument("--out", default="out/report")
    r.add_argument("--speeds", default="0:130:1")
    r.add_argument("--airship", default="skyship500")
    r.set_defaults(func=_report)
    args = ap.parse_args(argv)
    try:
        return args.func(args)
    except (AirshipFileError, ValueError, RuntimeError) as exc:
        print(f"airship-gym: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
