"""``workbench stability``: stability chart of the case over a creepage sweep (netCDF, CSV, Fig. 10/15-like plot)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ._case import case_arguments, case_from, check_case_options
from ._options import in_range, number, output


def _sweep(text: str):
    """'start:stop:step' in percent (stop included when on the step) -> creepages as fractions.

    Each of start, stop lies in the declared creepage range (in percent), the step is positive and the number of
    creepages is checked against the size limit (``workbench.commands._options``) before the grid is made."""
    import numpy as np

    from ..errors import ModelError
    from ._options import count_of, in_range, number, work_size
    try:
        start, stop, step = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected start:stop:step in percent, got {text!r}") from None
    try:
        in_range("start", start, "creepage", per_si=100.0, unit="%")
        in_range("stop", stop, "creepage", per_si=100.0, unit="%")
        number("step", step, low=0.0, low_open=True, unit="%")
        number("stop", stop, low=start, unit="%", why="the sweep runs upwards from start")
        n = work_size("step", count_of(start, stop, step), "creepages", "use a larger step or a shorter sweep")
    except ModelError as exc:
        raise argparse.ArgumentTypeError(f"{text!r}: {exc}") from None
    return (start + step * np.arange(n)) / 100.0


def register(sub) -> None:
    p = sub.add_parser("stability", help="stability chart over a creepage sweep (chart.nc, instabilities.csv, "
                                         "regions.csv, Fig. 10/15-like plot)")
    case_arguments(p)
    p.add_argument("--creepage", type=_sweep,
                   help="creepage sweep start:stop:step in PERCENT (default: the sweep of Figs. 10/15, "
                        "0.3:1.5:0.005, workbench.squeal.stability.CHART_CREEPAGE)")
    p.add_argument("--method", choices=("refined", "dense"), default="refined",
                   help="refined feature grid with roots on the analytic H (default) or the paper's dense 0.1 Hz "
                        "grid")
    p.add_argument("--fmax", type=float, default=6000.0, help="highest frequency [Hz] (default 6000)")
    p.add_argument("--squeal-band", type=float, nargs=2, metavar=("LOW", "HIGH"),
                   help="band [Hz] of the in-band dominant (squeal) mode (default: workbench.squeal.SQUEAL_BAND)")
    p.add_argument("--out", type=Path, default=Path("out/stability"), help="output directory (default out/stability)")
    p.set_defaults(func=run)


def _progress():
    try:
        from tqdm import tqdm
    except ImportError:
        def report(done, total):
            print(f"  creepages {done}/{total} ({100 * done / total:.0f} %)", file=sys.stderr)
        return report, None
    bar = tqdm(total=None, unit=" creepages", desc="stability chart", file=sys.stderr)

    def report(done, total):
        bar.total = total
        bar.update(done - bar.n)
    return report, bar


def check(args) -> None:
    """The options, before any work (the creepage sweep is checked as it is parsed, ``_sweep``)."""
    check_case_options(args)
    in_range("--fmax", args.fmax, "frequency")
    if args.squeal_band is not None:
        low, high = args.squeal_band
        number("--squeal-band", low, low=0.0, high=20e3, unit="Hz", why="audible sound, at most 20 kHz")
        number("--squeal-band", high, low=low, low_open=True, high=20e3, unit="Hz",
               why="HIGH above LOW, audible sound at most 20 kHz")


def run(args) -> int:
    check(args)
    with output(args, "stability") as out:
        return _run(args, out)


def _run(args, out) -> int:
    import pandas as pd

    from ..plots import plot_stability_chart
    from ..squeal.stability import dominance_regions, write_chart
    case = case_from(args)
    from ..squeal.stability import CHART_CREEPAGE
    lam = CHART_CREEPAGE if args.creepage is None else args.creepage
    report, bar = _progress()
    band = {} if args.squeal_band is None else {"squeal_band": tuple(args.squeal_band)}
    chart = case.stability_chart(lam, method=args.method, f_max=args.fmax, progress=report, **band)
    if bar is not None:
        bar.close()
    paths = write_chart(chart, out)
    lo, hi = chart.attrs["squeal_band"]
    f_modes = case.wheel_modes["frequency"].values
    checked = [str(m) for m, f in zip(case.wheel_modes["mode"].values, f_modes) if lo <= f <= hi]
    fig = plot_stability_chart(chart, checked=checked)
    fig.savefig(out / "stability_chart.png", dpi=130)
    print(f"{lam.size} creepages {100 * lam[0]:g}-{100 * lam[-1]:g} %, method {args.method}, "
          f"{chart.sizes['instability']} instabilities, {case.wheel_modes.sizes['mode']} wheel modes")
    with pd.option_context("display.width", 120):
        print("\ndominant mode (largest loop gain):")
        print(dominance_regions(chart).to_string(index=False, float_format=lambda x: f"{x:.4g}"))
        lo, hi = chart.attrs["squeal_band"]
        print(f"\ndominant squeal mode ({lo:g}-{hi:g} Hz):")
        print(dominance_regions(chart, "dominant_squeal_mode").to_string(index=False,
                                                                         float_format=lambda x: f"{x:.4g}"))
    print("\nwrote " + ", ".join(str(args.out / p.name) for p in [*paths.values(), out / "stability_chart.png"]))
    return 0
