"""``workbench wheel-report``: FE vs measured (Table 2), model updating, df/dD over the tread wear 916 -> 870 mm, the
wheelset section (loads the shipped wheelset updating; ``--update-wheelset`` reruns it)."""
from __future__ import annotations

from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("wheel-report", help="wheel FE report: FE vs Table 2, model updating, df/dD (CSV, "
                                            "report.md, PNG figures)")
    p.add_argument("--out", type=Path, default=Path("out/wheel-report"),
                   help="directory to write fe_vs_measured.csv, updating.csv, dfdD.csv, report.md and the figures "
                        "into (default out/wheel-report; data/wheel is the shipped copy)")
    p.add_argument("--max-nfev", type=int, default=8,
                   help="budget of the model updating (least-squares iterations, each ~6 FE solves; default 8)")
    p.add_argument("--parameters", default=None,
                   help="comma-separated WheelGeometry fields to update (default: wheelfe.update.DEFAULT_PARAMETERS)")
    p.add_argument("--no-update", action="store_true", help="skip the model updating")
    p.add_argument("--no-figures", action="store_true", help="do not write the PNG figures")
    p.add_argument("--no-wheelset", action="store_true", help="skip the wheelset section (wheelset_*.csv)")
    p.add_argument("--update-wheelset", action="store_true",
                   help="rerun the wheelset updating (5-20 minutes) instead of loading the shipped "
                        "data/wheel/wheelset_update.json")
    p.set_defaults(func=run)


def run(args) -> int:
    from ._options import number, output, work_size
    number("--max-nfev", args.max_nfev, low=1, unit="1", integer=True, why="at least one iteration")
    work_size("--max-nfev", args.max_nfev, "iterations")
    params = _parameters(args)
    with output(args, "wheel-report") as out:
        return _run(args, out, params)


def _parameters(args) -> tuple:
    from ..errors import ModelError
    from ..wheelfe.update import DEFAULT_PARAMETERS, PARAMETER_BOUNDS
    params = tuple(DEFAULT_PARAMETERS) if not args.parameters else tuple(
        x.strip() for x in args.parameters.split(",") if x.strip())
    unknown = [x for x in params if x not in PARAMETER_BOUNDS]
    if unknown:
        raise ModelError("parameters", f"no bounds for {unknown}; updatable: {sorted(PARAMETER_BOUNDS)}")
    return params


def _run(args, out, params) -> int:
    import sys

    from ..wheel_report import COMMAND, build_report, write_report
    no_ws = getattr(args, "no_wheelset", False)
    rerun = getattr(args, "update_wheelset", False)
    rep = build_report(max_nfev=args.max_nfev, update=not args.no_update, parameters=params, wheelset=not no_ws,
                       rerun_wheelset=rerun, log=(lambda s: print("  " + s, flush=True)) if rerun else None,
                       progress=lambda text: print(f"... {text}", file=sys.stderr, flush=True))
    cmd = f"{COMMAND} --out {args.out}"
    if not args.no_update:
        cmd += f" --max-nfev {args.max_nfev}" + (f" --parameters {','.join(params)}" if args.parameters else "")
    cmd += " --no-wheelset" if no_ws else (" --update-wheelset" if rerun else "")
    paths = write_report(rep, out, command=cmd, figures=not args.no_figures)
    s = rep.stats
    print(f"FE vs Table 2 (excl. (0,C)): RMS {s['rms']:.2f} %, max {s['max']:.2f} % ({s['max_mode']})")
    if rep.updating is not None:
        u = rep.updating
        print(f"updating ({u.nfev} iterations): RMS {u.rms_start:.2f} % -> {u.rms_end:.2f} %, "
              f"max {u.max_start:.2f} % -> {u.max_end:.2f} %")
    if rep.wheelset is not None:
        w = rep.wheelset
        t, st = w.torsion.iloc[0], w.stats
        print(f"wheelset: (0,C) {t.f_fe:.2f} Hz ({t.error_pct:+.2f} % vs {t.f_measured:.1f} Hz), modal mass "
              f"{t.modal_mass:.1f} kg (2 J / R^2 {t.two_j_r2:.1f} kg); updating ({w.source}): RMS "
              f"{st['before']['rms']:.2f} % -> {st['after']['rms']:.2f} %, max {st['after']['max']:.2f} % "
              f"({st['after']['max_mode']}); unobserved: {', '.join(w.unobserved['mode']) or 'none'}")
    d = rep.dfdD.set_index("mode")
    print("df/dD [Hz/mm]: " + ", ".join(f"{m} {d.loc[m, 'slope_Hz_per_mm']:+.2f}" for m in ("(2,C)", "(6,R)", "(7,R)")
                                       if m in d.index))
    print("wrote " + ", ".join(str(args.out / p.name) for p in paths))
    return 0
