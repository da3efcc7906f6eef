"""``workbench mobility``: contact mobilities of the case as netCDF and a Fig. 6-like plot."""
from __future__ import annotations

from pathlib import Path

from ._case import case_arguments, case_from, check_case_options
from ._options import count_of, in_range, number, output, work_size


def register(sub) -> None:
    mob = sub.add_parser("mobility", help="contact mobilities of the paper's case (netCDF + Fig. 6-like plot)")
    case_arguments(mob)
    mob.add_argument("--fmin", type=float, default=0.1, help="first frequency [Hz] (default 0.1)")
    mob.add_argument("--fmax", type=float, default=6000.0, help="last frequency [Hz] (default 6000)")
    mob.add_argument("--df", type=float, default=0.1, help="frequency step [Hz] (default 0.1, as the paper)")
    mob.add_argument("--out", type=Path, default=Path("out/mobility"), help="output directory (default out/mobility)")
    mob.set_defaults(func=run)


def check(args) -> int:
    """The options, before any work; returns the number of frequencies."""
    check_case_options(args)
    in_range("--fmin", args.fmin, "frequency")
    in_range("--fmax", args.fmax, "frequency")
    number("--fmax", args.fmax, low=args.fmin, unit="Hz", why="the last frequency is not below the first")
    number("--df", args.df, low=0.0, low_open=True, unit="Hz")
    return work_size("--df", count_of(args.fmin, args.fmax, args.df), "frequencies",
                     "use a larger --df or a narrower --fmin/--fmax")


def run(args) -> int:
    check(args)
    with output(args, "mobility") as out:
        return _run(args, out)


def _run(args, out) -> int:
    import numpy as np

    from ..io.netcdf import write_dataset
    from ..plots import plot_mobility
    case = case_from(args)
    n = int(round((args.fmax - args.fmin) / args.df)) + 1
    f = args.fmin + args.df * np.arange(n)
    ds = case.mobility(f)
    ds.attrs.update(case.summary_attrs())
    write_dataset(ds, out / "mobility.nc")
    fig = plot_mobility(ds, "wheel")
    fig.savefig(out / "mobility.png", dpi=130)
    fig_total = plot_mobility(ds, "total", pairs=("Y33", "Y11", "Y31"),
                              title="total contact mobility (wheel + rail + contact springs)")
    fig_total.savefig(out / "mobility_total.png", dpi=130)
    print(f"{n} frequencies {f[0]:g}-{f[-1]:g} Hz, {case.wheel_modes.sizes['mode']} wheel modes")
    for key, value in case.summary().items():
        print(f"  {key}: {value}")
    print(f"wrote {args.out / 'mobility.nc'}, {args.out / 'mobility.png'}, {args.out / 'mobility_total.png'}")
    return 0
