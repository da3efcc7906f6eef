"""``workbench directions``: the direction x friction stability map of Sec. 7 (Fig. 21), non-rotating and rotating."""
from __future__ import annotations

import sys
from pathlib import Path

from ._case import case_arguments, case_from, check_case_options
from ._options import count_of, in_range, number, output, work_size


def register(sub) -> None:
    p = sub.add_parser("directions", help="dominant mode over creep-force direction and friction (Fig. 21, Eq. 18)")
    case_arguments(p)
    p.add_argument("--dphi", type=float, default=1.0, help="direction step [deg] (default 1)")
    p.add_argument("--nmu", type=int, default=71, help="number of friction levels in 0-0.7 (default 71)")
    p.add_argument("--mu-max", type=float, default=0.7, help="largest friction level (default 0.7)")
    p.add_argument("--fmax", type=float, default=6000.0, help="highest frequency [Hz] (default 6000)")
    p.add_argument("--out", type=Path, default=Path("out/directions"), help="output directory (default out/directions)")
    p.set_defaults(func=run)


def check(args) -> None:
    """The options, before any work."""
    check_case_options(args)
    number("--dphi", args.dphi, low=0.0, high=360.0, low_open=True, unit="deg")
    work_size("--dphi", count_of(0.0, 360.0 - 1e-9, args.dphi), "directions", "use a larger --dphi")
    number("--nmu", args.nmu, low=1, unit="1", integer=True, why="at least one friction level")
    work_size("--nmu", args.nmu, "frictions")
    in_range("--mu-max", args.mu_max, "friction")
    in_range("--fmax", args.fmax, "frequency")


def run(args) -> int:
    check(args)
    with output(args, "directions") as out:
        return _run(args, out)


def _run(args, out) -> int:
    import numpy as np
    import pandas as pd

    from ..io.csv_safe import write_csv
    from ..io.netcdf import write_dataset
    from ..plots import plot_direction_maps
    from ..squeal.directions import sectors
    case = case_from(args)
    phi = np.deg2rad(np.arange(0.0, 360.0 - 1e-9, args.dphi))
    mu = np.linspace(0.0, args.mu_max, args.nmu)
    maps, tables = {}, []
    for name, stationary in (("non-rotating", True), ("rotating", False)):
        print(f"... direction map of the {name} wheel: {phi.size} directions x {mu.size} friction levels",
              file=sys.stderr, flush=True)
        m = case.direction_map(phi, mu, stationary=stationary, f_max=args.fmax)
        maps[name] = m
        write_dataset(m, out / f"direction_map_{name}.nc")
        for level in sorted({float(mu[-1]), *[x for x in (0.3, 0.5) if x < mu[-1]]}):
            t = sectors(m, mu=level)
            for col in ("phi_start", "phi_end", "width"):        # degrees at the CSV/CLI edge
                t[col] = np.rad2deg(t[col])
            t = t.rename(columns={c: f"{c} [deg]" for c in ("phi_start", "phi_end", "width")})
            t.insert(0, "wheel", name)
            tables.append(t)
        print(f"{name}: {phi.size} x {mu.size} map in {m.attrs['elapsed_s']:.2f} s "
              f"({m.attrs['n_frequencies']} grid frequencies, {m.attrs['mobility_calls']} mobility calls)")
    table = pd.concat(tables, ignore_index=True)
    write_csv(table, out / "sectors.csv")
    fig = plot_direction_maps([maps["non-rotating"], maps["rotating"]],
                              ["(a) non-rotating sliding wheel", "(b) rotating wheel (moving load)"])
    fig.savefig(out / "fig21_directions.png", dpi=130)
    with pd.option_context("display.width", 140):
        print(table.to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    print(f"wrote {args.out}/direction_map_non-rotating.nc, direction_map_rotating.nc, sectors.csv, "
          f"fig21_directions.png")
    return 0
