"""``workbench sensitivity``: one-at-a-time sensitivity of the dominant-mode regions over creepage (kH, modal masses
and mode shapes of (2,C) and (0,C), damping, speed; paper Secs. 5.2, 5.3)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ._case import case_arguments, case_from, check_case_options
from ._options import in_range, output

# columns of the printed summary (all of them are in summary.csv)
_PRINTED = ["parameter", "factor", "value", "(2,C)B start [%]", "(2,C)B end [%]", "(2,C)B squeal start [%]",
            "(2,C)B squeal end [%]", "(0,C) start [%]", "(0,C) end [%]", "(7,R)B dominates", "(2,C)B max loop gain",
            "(0,C) max loop gain", "note"]


def _factors(text: str):
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated factors such as 0.8,0.9,1.1, got {text!r}") \
            from None
    if not values or any(not (0 < v < float("inf")) for v in values):
        raise argparse.ArgumentTypeError(f"factors must be positive finite numbers, got {text!r}")
    if len(values) > 100:
        raise argparse.ArgumentTypeError(f"at most 100 factors, got {len(values)}")
    return values


def register(sub) -> None:
    from .stability import _sweep
    p = sub.add_parser("sensitivity", help="one-at-a-time sensitivity of the dominant-mode regions (kH, modal "
                                           "masses, mode shapes, damping, speed): sensitivity.csv, summary.csv, "
                                           "sensitivity.png")
    case_arguments(p)
    p.add_argument("--factors", type=_factors,
                   help="comma-separated scale factors (default workbench.squeal.sensitivity.DEFAULT_FACTORS, "
                        "0.8,0.9,1.1,1.25; factor 1 is always added)")
    p.add_argument("--parameters", nargs="+", metavar="NAME",
                   help="parameters to vary (default: kh 'modal_mass(2,C)' 'modal_mass(0,C)' 'psi1(2,C)' "
                        "'psi3(2,C)' damping speed; also modal_mass/psi1/psi2/psi3/damping_ratio/frequency of any "
                        "'(LABEL)', wheel_load)")
    p.add_argument("--creepage", type=_sweep,
                   help="creepage sweep start:stop:step in PERCENT (default: the sweep of Figs. 10/15, "
                        "0.3:1.5:0.005, workbench.squeal.stability.CHART_CREEPAGE)")
    p.add_argument("--fmax", type=float, default=6000.0, help="highest frequency [Hz] (default 6000)")
    p.add_argument("--out", type=Path, default=Path("out/sensitivity"), help="output directory "
                                                                           "(default out/sensitivity)")
    p.set_defaults(func=run)


def check(args) -> None:
    """The options, before any work (the creepage sweep is checked as it is parsed, ``stability._sweep``)."""
    check_case_options(args)
    in_range("--fmax", args.fmax, "frequency")
    if args.parameters:
        from ..squeal.sensitivity import Parameter
        for name in args.parameters:
            Parameter.parse(name)


def run(args) -> int:
    check(args)
    with output(args, "sensitivity") as out:
        return _run(args, out)


def _run(args, out) -> int:
    import pandas as pd

    from ..plots import plot_sensitivity
    from ..squeal.stability import CHART_CREEPAGE
    case = case_from(args)
    lam = CHART_CREEPAGE if args.creepage is None else args.creepage

    def progress(done, total, text):
        print(f"  chart {done}/{total}: {text}", file=sys.stderr)

    factors = {} if args.factors is None else {"factors": args.factors}
    from ..squeal.sensitivity import DEFAULT_FACTORS, PARAMETERS, MissingMode
    for name in args.parameters or PARAMETERS:          # a factor that takes a parameter out of its declared
        for factor in args.factors or DEFAULT_FACTORS:  # range is refused now, not after the first charts
            try:
                case.perturbed(name, factor).mobility_operator
            except MissingMode:                         # skipped by the study, with a note
                break
    res = case.sensitivity(lam, parameters=args.parameters, progress=progress, f_max=args.fmax, **factors)
    from ..io.csv_safe import write_csv
    paths = [out / "sensitivity.csv", out / "summary.csv", out / "sensitivity.png"]
    write_csv(res.regions, paths[0], float_format="%.10g")
    write_csv(res.summary, paths[1], float_format="%.10g")
    fig = plot_sensitivity(res.regions, title=f"one-at-a-time sensitivity of the dominant mode, kH = "
                                              f"{float(case.contact.kh):.3g} N/m, V = {3.6 * case.speed:.3g} km/h")
    fig.savefig(paths[2], dpi=130)
    shown = [c for c in _PRINTED if c in res.summary.columns]
    with pd.option_context("display.width", 200, "display.max_columns", 30):
        print(res.summary[shown].to_string(index=False, float_format=lambda x: f"{x:.4g}", na_rep="-"))
    for note in res.notes:
        print(f"note: {note}")
    print(f"{lam.size} creepages {100 * lam[0]:g}-{100 * lam[-1]:g} %; wrote "
          + ", ".join(str(args.out / p.name) for p in paths))
    return 0
