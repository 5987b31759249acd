"""Command line: ``airship-gym envs | modes | simulate | stability | et-sweep | bode | report |
uncertainty`` and the benchmark's ``evaluate | train | results | sweep | headroom`` (the
commands of :mod:`airship_gym.benchmark.commands`, which parse their own options).

Bad input is an argparse-style error (``airship-gym <command>: error: argument --x: ...``, exit
code 2) before any physics runs: every numeric option is parsed by one of the ``type=`` helpers
below (:func:`bounded` for a number, :func:`grid` for a ``start:stop:step`` range or a comma
list), and every output path (``--out``, ``--plot``) is created and test-written first. An airship
file error or a failed analysis is one ``airship-gym: error: ...`` line (exit 2), a failed write
one line naming the path (exit 1), and a closed stdout (``airship-gym modes | head -1``) ends the
command quietly.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from airship_gym.model.variant import VARIANTS
from airship_gym.params.io import AirshipFileError
from airship_gym.params.schema import Structure

# [bound] airspeeds: the speed of sound at sea level. The potential-flow and crossflow
# aerodynamics are incompressible; the paper sweeps to 130 m/s.
MAX_SPEED = 340.0
MAX_SPEEDS = 10_000          # points of one --speeds grid (one trim and eigen-analysis each)
MAX_SCALES = 1_000           # points of --scales (one whole stability sweep each)
MAX_SCALE = 1e4              # [bound] x the file's ET; the loader's ET bound is checked too
MAX_DURATION = 3600.0        # [bound] s: one hour of flight is 360,001 CSV rows at 100 Hz
MIN_DURATION = 0.01          # s: one output row interval (run_case's control_dt)
MAX_WORKERS = 256
AIRSHIP_HELP = "shipped airship name or path to a TOML file (default: skyship500)"
MAX_SAMPLES = 100_000        # [bound] Monte Carlo draws (~7-60 s each, one checkpoint line each)


def _interval(lo: float, hi: float, lo_open: bool) -> str:
    return f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"


def bounded(kind: type = float, *, lo: float, hi: float, lo_open: bool = False,
            unit: str = "") -> Callable[[str], float]:
    """An argparse ``type=``: a finite ``kind`` (int or float) in ``[lo, hi]`` (``(lo, hi]`` when
    ``lo_open``); anything else is an ``ArgumentTypeError`` that states the admissible range."""
    noun = "an integer" if kind is int else "a number"
    where = f"{noun} in {_interval(lo, hi, lo_open)}" + (f" {unit}" if unit else "")

    def parse(text: str):
        try:
            x = kind(text)
        except ValueError:
            x = None
        if x is None or not math.isfinite(x) or x < lo or x > hi or (lo_open and x == lo):
            raise argparse.ArgumentTypeError(f"must be {where}, got {text!r}")
        return x

    parse.__name__ = kind.__name__
    return parse


def grid(what: str, one: str, *, lo: float, hi: float, lo_open: bool = False, unit: str = "",
         max_count: int) -> Callable[[str], np.ndarray]:
    """An argparse ``type=``: ``"start:stop:step"`` (stop included) or a comma list of ``what``
    (one of them: ``one``), each finite and in ``[lo, hi]`` (``(lo, hi]`` when ``lo_open``), at
    most ``max_count`` of them. Returns the values as an array (a list is sorted)."""
    syntax = (f"{what} must be start:stop:step (stop included) or a comma list, each in "
              f"{_interval(lo, hi, lo_open)}" + (f" {unit}" if unit else "")
              + f", at most {max_count:,}")

    def parse(text: str) -> np.ndarray:
        def bad(why: str):
            raise argparse.ArgumentTypeError(f"{why}; {syntax}; got {text!r}")

        is_range = ":" in text
        try:
            v = [float(t) for t in text.split(":" if is_range else ",")]
        except ValueError:
            bad("not a number")
        if not all(math.isfinite(x) for x in v):
            bad("every number must be finite")
        if is_range and len(v) != 3:
            bad("a range needs three numbers")
        names = ("start", "stop") if is_range else (one,) * len(v)
        for name, x in zip(names, v, strict=False):
            if x < lo or (lo_open and x == lo) or x > hi:
                bad(f"{name} {x:g} is outside {_interval(lo, hi, lo_open)}"
                    + (f" {unit}" if unit else ""))
        if not is_range:
            if len(v) > max_count:
                bad(f"{len(v):,} {what}, more than {max_count:,}")
            return np.sort(np.array(v))
        a, b, step = v
        if not step > 0:
            bad(f"step {step:g} must be > 0")
        if a > b:
            bad(f"start {a:g} must be <= stop {b:g}")
        count = (b - a) / step + 1.0                 # inf for a denormal step: rejected
        if count > max_count:
            bad(f"step {step:g} gives more than {max_count:,} {what}"
                + (f" ({count:.3g})" if math.isfinite(count) else ""))
        return a + step * np.arange(math.floor((b - a) / step + 1e-9) + 1)

    parse.__name__ = what
    return parse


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
    from airship_gym.analysis.cases import plot_cases, run_case, write_csv

    models = ["flexible", "rigid"] if args.compare else [args.model]
    out = Path(args.out)
    results = []
    for model in models:
        res = run_case(args.case, model=model, duration=args.duration, speed=args.speed,
                       ship=args.airship)
        results.append(res)
        name = "timeseries.csv" if len(models) == 1 else f"timeseries_{model}.csv"
        print(f"wrote {write_csv(res, out / name)}")
    if not args.no_plot:
        for p in plot_cases(results, out):
            print(f"wrote {p}")
    return 0


def _stability(args) -> int:
    from airship_gym.analysis.stability import format_table, plot_stability, stability_sweep

    res = stability_sweep(args.model, args.speeds, args.airship, args.n_modes,
                          qs_reading=args.qs_reading)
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
    from airship_gym.analysis.stability import et_sweep
    from airship_gym.params.io import load_airship

    et0 = load_airship(args.airship).structure.envelope_ET
    scales = args.scales
    et_max = next(f.metadata["le"] for f in dataclasses.fields(Structure)
                  if f.name == "envelope_ET")
    if et0 * scales.max() > et_max:
        raise ValueError(f"--scales: the largest scale {scales.max():g} gives envelope_ET = "
                         f"{et0 * scales.max():g} N/m, above the airship files' bound "
                         f"{et_max:g} N/m")
    results = et_sweep(et0 * scales, args.model, args.speeds, args.airship,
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


def _uncertainty(args) -> int:
    from airship_gym.studies.uncertainty import (
        Settings,
        format_summary,
        plot_study,
        ranges_of,
        run_study,
        source_text,
        summarise,
    )

    text, ship = source_text(args.airship)
    ranges = ranges_of(ship)
    settings = Settings(speeds=tuple(float(v) for v in args.speeds),
                        quasi_static=args.quasi_static, gust=not args.no_gust)
    out = args.out or args.plot or "out/uncertainty"
    study = run_study(text, ranges, args.samples, args.seed, out, settings, jobs=args.jobs,
                      resume=args.resume, progress=not args.no_progress)
    summary = summarise(study, ranges, settings)
    summary["seed"] = args.seed
    summary["computed_runs"] = study["computed"]
    summary["checkpoint"] = str(Path(out) / "runs.jsonl")
    Path(out, "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    if args.json:
        print(json.dumps(summary))
    else:
        print(format_summary(summary))
    if args.plot:
        for p in plot_study(summary, study, args.plot):
            if not args.json:
                print(f"wrote {p}")
    return 0


def _envs(args) -> int:
    """``airship-gym envs``: the registered ids, grouped (suite, current, constrained, older
    versions kept for reproduction), each with its one-line task description."""
    from airship_gym.envs.listing import env_listing

    rows = env_listing()
    if args.json:
        print(json.dumps(rows))
        return 0
    width = max(map(len, rows))
    group = None
    for env_id, row in rows.items():
        if row["group"] != group:
            group = row["group"]
            print(f"{'' if group == next(iter(rows.values()))['group'] else chr(10)}{group}:")
        print(f"  {env_id:<{width}}  {row['description']}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``airship-gym`` argument parser (parsing validates every numeric option)."""
    speeds = grid("speeds", "speed", lo=0.0, hi=MAX_SPEED, unit="m/s", max_count=MAX_SPEEDS)
    airspeed = bounded(float, lo=0.0, hi=MAX_SPEED, lo_open=True, unit="m/s")
    n_modes = bounded(int, lo=1, hi=8)
    from airship_gym import __version__

    ap = argparse.ArgumentParser(prog="airship-gym", description="airship_gym command line")
    ap.add_argument("--version", action="version", version=f"airship-gym {__version__}",
                    help="print the package version and exit")
    sub = ap.add_subparsers(dest="cmd", required=True)
    e = sub.add_parser("envs", help="every registered environment id, one line each")
    e.add_argument("--json", action="store_true",
                   help="print one JSON object: {id: {group, description, max_episode_steps, "
                        "reward_threshold, cost_budget}}")
    e.set_defaults(func=_envs, outputs=())
    m = sub.add_parser("modes", help="vacuum and in-air bending modes, M33, M_qq, mass data")
    m.add_argument("--airship", default="skyship500", help=AIRSHIP_HELP)
    m.add_argument("--n-modes", type=n_modes, default=2, help="bending modes per plane (1-8)")
    m.add_argument("--added-mass", choices=("bem", "spheroid"), default="bem",
                   help="bem: capytaine on the actual hull; spheroid: analytic, equivalent "
                        "ellipsoid (the paper's route)")
    m.add_argument("--json", action="store_true", help="print one JSON object")
    m.add_argument("--plot", metavar="FILE", help="write mode shapes and m(eps) to a PNG")
    m.set_defaults(func=_modes, outputs=(("--plot", "plot", "file"),))
    s = sub.add_parser("simulate", help="the paper's time responses (case 1 and case 2)")
    s.add_argument("--case", choices=("elevator-step", "rudder-step"), required=True,
                   help="case 1: 10 deg elevator step; case 2: 10 deg rudder step (Sec. IV.C)")
    s.add_argument("--model", choices=VARIANTS, default="flexible",
                   help="model variant (default flexible)")
    s.add_argument("--compare", action="store_true", help="flexible and rigid together")
    s.add_argument("--duration", default=60.0,
                   type=bounded(float, lo=MIN_DURATION, hi=MAX_DURATION, unit="s"),
                   help=f"seconds, {MIN_DURATION:g}-{MAX_DURATION:g} (default 60)")
    s.add_argument("--speed", type=airspeed, default=30.0,
                   help=f"trim airspeed, > 0 and <= {MAX_SPEED:g} [m/s]")
    s.add_argument("--airship", default="skyship500", help=AIRSHIP_HELP)
    s.add_argument("--out", default="out/simulate", help="output folder")
    s.add_argument("--no-plot", action="store_true", help="write the CSV only, no PNG")
    s.set_defaults(func=_simulate, outputs=(("--out", "out", "dir"),))
    for name, fn, hlp in (("stability", _stability, "eigenvalues against speed, instabilities"),
                          ("et-sweep", _et_sweep, "instability speeds against envelope ET")):
        st = sub.add_parser(name, help=hlp)
        st.add_argument("--model", choices=VARIANTS,
                        default="flexible", help="model variant (default flexible)")
        st.add_argument("--speeds", type=speeds, default="0:130:1",
                        help=f"start:stop:step (stop included) or a comma list, 0-{MAX_SPEED:g} "
                             f"[m/s], at most {MAX_SPEEDS:,}")
        st.add_argument("--airship", default="skyship500", help=AIRSHIP_HELP)
        st.add_argument("--n-modes", type=n_modes, default=2, help="bending modes per plane (1-8)")
        st.add_argument("--json", action="store_true", help="print one JSON object")
        st.set_defaults(func=fn, outputs=())
        if name == "stability":
            st.add_argument("--plot", metavar="DIR", help="write Figs. 14-20 style PNGs here")
            from airship_gym.analysis.quasi_static import READINGS

            st.add_argument("--qs-reading", choices=tuple(READINGS), default=None,
                            help="reading of Sec. V.C for --model quasi_static (default "
                                 "coupled; see analysis/quasi_static.py)")
            st.set_defaults(outputs=(("--plot", "plot", "dir"),))
        else:
            st.add_argument("--scales", default="0.02,0.05,0.1,0.2,0.3,0.5,0.7,1,1.5,2",
                            type=grid("ET scales", "ET scale", lo=0.0, hi=MAX_SCALE, lo_open=True,
                                      max_count=MAX_SCALES),
                            help="multiples of the file's ET (list or start:stop:step), > 0")
            st.add_argument("--workers", type=bounded(int, lo=1, hi=MAX_WORKERS), default=None,
                            help="processes (default: one per core)")
            st.add_argument("--operating-speed", type=airspeed, default=30.0,
                            help="report the ET at which instability reaches this speed")
    b = sub.add_parser("bode", help="q/delta_E and r/delta_R, flexible and rigid (Fig. 13)")
    b.add_argument("--speed", type=airspeed, default=30.0,
                   help=f"trim airspeed, > 0 and <= {MAX_SPEED:g} [m/s]")
    b.add_argument("--airship", default="skyship500", help=AIRSHIP_HELP)
    b.add_argument("--plot", metavar="FILE", help="write the Bode plot to a PNG")
    b.set_defaults(func=_bode, outputs=(("--plot", "plot", "file"),))
    r = sub.add_parser("report", help="every eigen-analysis figure and the paper comparison")
    r.add_argument("--out", default="out/report",
                   help="output folder of the figures and report.md (default out/report)")
    r.add_argument("--speeds", type=_checked_text(speeds), default="0:130:1",
                   help="as for stability")
    r.add_argument("--airship", default="skyship500", help=AIRSHIP_HELP)
    r.set_defaults(func=_report, outputs=(("--out", "out", "dir"),))
    u = sub.add_parser("uncertainty", help="the [uncertainty] ranges propagated: tornado and "
                                          "Monte Carlo bands of the predictions")
    u.add_argument("--samples", type=bounded(int, lo=0, hi=MAX_SAMPLES), default=200,
                   help=f"Latin-hypercube draws, 0-{MAX_SAMPLES:,} (default 200; 0: tornado "
                        "only)")
    u.add_argument("--seed", type=bounded(int, lo=0, hi=2**32 - 1), default=0,
                   help="sampler seed (default 0)")
    u.add_argument("--jobs", type=bounded(int, lo=1, hi=MAX_WORKERS), default=None,
                   help="processes (default: one per core)")
    u.add_argument("--resume", action="store_true",
                   help="reuse the finished runs of runs.jsonl in the output folder")
    u.add_argument("--airship", default="skyship500",
                   help="shipped name or path; its [uncertainty] table gives the ranges")
    u.add_argument("--speeds", type=speeds, default="0:130:1",
                   help="stability sweep speeds, as for stability (default 0:130:1)")
    u.add_argument("--quasi-static", action="store_true",
                   help="also the quasi-static instability speeds (~5 s more a run)")
    u.add_argument("--no-gust", action="store_true", help="skip the gust-task load episode")
    u.add_argument("--json", action="store_true", help="print one JSON object")
    u.add_argument("--plot", metavar="DIR", help="write tornado.png and histograms.png here")
    u.add_argument("--out", metavar="DIR", default=None,
                   help="checkpoint runs.jsonl and summary.json (default: the --plot DIR, "
                        "else out/uncertainty)")
    u.add_argument("--no-progress", action="store_true", help="no progress bar")
    u.set_defaults(func=_uncertainty, outputs=(("--plot", "plot", "dir"), ("--out", "out", "dir")))
    for name, hlp in BENCHMARK_COMMANDS.items():
        sub.add_parser(name, help=hlp, add_help=False)   # options: airship-gym <name> --help
    for p in sub.choices.values():
        p.set_defaults(parser=p)             # for argparse-style errors after parsing
    return ap


def _checked_text(parse: Callable[[str], object]) -> Callable[[str], str]:
    """An argparse ``type=`` that validates with ``parse`` and keeps the text (``report`` passes
    the speeds on as text)."""
    def check(text: str) -> str:
        parse(text)
        return text

    check.__name__ = parse.__name__
    return check


def check_writable(path: str | Path, kind: str) -> None:
    """Create the folder ``path`` (``kind="dir"``) or the folder of the file ``path``
    (``kind="file"``) and test-write it; raises OSError when that fails."""
    p = Path(path)
    folder = p if kind == "dir" else p.parent
    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryFile(dir=folder):
        pass
    if kind == "file" and p.exists():
        with p.open("ab"):                   # an existing file must be writable (not truncated)
            pass


def _os_error(exc: OSError) -> str:
    what = exc.strerror or str(exc)
    return f"{exc.filename}: {what}" if exc.filename else what


BENCHMARK_COMMANDS = {
    "evaluate": "the protocol's evaluation: policies on the episodes of a seed split",
    "train": "train a learner into a sealed run folder (the train extra)",
    "results": "the published tables and figures from run folders",
    "sweep": "seeds x algorithms x tasks and searches on Ray Tune (the sweep extra)",
    "headroom": "the suite's headroom: the six references normalised, the entry rule"}


def _run(argv: list[str] | None) -> int:
    program = argv is None
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in BENCHMARK_COMMANDS:
        if program:                  # the benchmark's numerics (airship_gym.numerics)
            from airship_gym.numerics import run_portable

            run_portable()
        from airship_gym.benchmark.commands import COMMANDS

        return COMMANDS[argv[0]](argv[1:])
    args = build_parser().parse_args(argv)
    for flag, dest, kind in args.outputs:
        path = getattr(args, dest)
        if path is None:
            continue
        try:
            check_writable(path, kind)
        except OSError as exc:
            args.parser.error(f"argument {flag}: cannot write {path!r}: "
                              f"{exc.strerror or exc}")
    try:
        return args.func(args)
    except (AirshipFileError, ValueError, RuntimeError) as exc:
        print(f"airship-gym: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        raise                                # main() handles a closed stdout
    except OSError as exc:                   # e.g. a write that failed after the check
        print(f"airship-gym: error: {_os_error(exc)}", file=sys.stderr)
        return 1


def main(argv: list[str] | None = None) -> int:
    """Run one command; returns the exit code (0 ok, 2 bad input, 1 a failed write or a closed
    stdout) and never raises SystemExit, so it can be called in-process."""
    try:
        try:
            return _run(argv)
        except SystemExit as exc:            # argparse: --help (0) or a usage error (2)
            return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        finally:
            sys.stdout.flush()               # a closed pipe shows here, not at shutdown
    except BrokenPipeError:
        # the reader went away (``airship-gym modes | head -1``): as Python's docs on SIGPIPE
        # recommend, point stdout at devnull so the shutdown flush does not raise again
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, sys.stdout.fileno())
        except (AttributeError, OSError, ValueError):   # not a real file (captured stdout)
            pass
        finally:
            os.close(devnull)
        return 1


if __name__ == "__main__":
    sys.exit(main())
