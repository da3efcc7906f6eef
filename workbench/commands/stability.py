"""``workbench stability``: stability chart of the case over a creepage sweep (netCDF, CSV, Fig. 10/15-like plot)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ._case import case_arguments, case_from


def _sweep(text: str):
    """'start:stop:step' in percent (stop included when on the step) -> creepages as fractions."""
    import numpy as np
    try:
        start, stop, step = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected start:stop:step in percent, got {text!r}") from None
    if not (step > 0 and stop >= start):
        raise argparse.ArgumentTypeError(f"need step > 0 and stop >= start, got {text!r}")
    n = int(np.floor((stop - start) / step + 1e-9)) + 1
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
    p.add_argument("--out", required=True, type=Path, help="output directory")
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


def run(args) -> int:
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
    paths = write_chart(chart, args.out)
    lo, hi = chart.attrs["squeal_band"]
    f_modes = case.wheel_modes["frequency"].values
    checked = [str(m) for m, f in zip(case.wheel_modes["mode"].values, f_modes) if lo <= f <= hi]
    fig = plot_stability_chart(chart, checked=checked)
    fig.savefig(args.out / "stability_chart.png", dpi=130)
    print(f"{lam.size} creepages {100 * lam[0]:g}-{100 * lam[-1]:g} %, method {args.method}, "
          f"{chart.sizes['instability']} instabilities, {case.wheel_modes.sizes['mode']} wheel modes")
    with pd.option_context("display.width", 120):
        print("\ndominant mode (largest loop gain):")
        print(dominance_regions(chart).to_string(index=False, float_format=lambda x: f"{x:.4g}"))
        lo, hi = chart.attrs["squeal_band"]
        print(f"\ndominant squeal mode ({lo:g}-{hi:g} Hz):")
        print(dominance_regions(chart, "dominant_squeal_mode").to_string(index=False,
                                                                         float_format=lambda x: f"{x:.4g}"))
    print("\nwrote " + ", ".join(str(p) for p in [*paths.values(), args.out / "stability_chart.png"]))
    return 0
