"""``workbench mechanism``: the instability mechanism of Sec. 6 (Figs. 17, 18) and the term Bode plot (Fig. 11)."""
from __future__ import annotations

from pathlib import Path

from ._case import case_arguments, case_from, check_case_options
from ._options import count_of, in_range, number, output, work_size


def register(sub) -> None:
    p = sub.add_parser("mechanism", help="instability mechanism (Sec. 6): -Y31/Y33, -alpha31, alpha33 Bode data, "
                                         "f3/f1, energy-flow sign; term Bode plot (Fig. 11)")
    case_arguments(p)
    p.add_argument("--creepage", type=float, help="creepage [%%] for the mechanism (default: adhesion optimum) and "
                                                  "for the terms (default: steepest falling gradient)")
    p.add_argument("--frequency", type=float, help="frequency [Hz] (default: the contact-coupled instability of "
                                                   "the backward wave of --mode)")
    p.add_argument("--mode", default="(2,C)", help="wheel mode of the instability searched (default (2,C))")
    p.add_argument("--wave", default="backward", choices=("backward", "forward", "standing"))
    p.add_argument("--window", type=float, nargs=2, metavar=("LO", "HI"),
                   help="frequency window [Hz] of the term Bode plot (default: Fig. 11's window moved with the "
                        "model's (2,C) frequency, which holds both (2,C) waves, widened to f0 -/+ 10 if needed)")
    p.add_argument("--out", type=Path, default=Path("out/mechanism"), help="output directory (default out/mechanism)")
    p.set_defaults(func=run)


def check(args) -> None:
    """The options, before any work."""
    check_case_options(args)
    in_range("--creepage", args.creepage, "creepage", per_si=100.0, unit="%")
    in_range("--frequency", args.frequency, "frequency")
    if args.window is not None:
        low, high = args.window
        in_range("--window", low, "frequency")
        in_range("--window", high, "frequency")
        number("--window", high, low=low, low_open=True, unit="Hz", why="HI above LO")
        work_size("--window", count_of(low, high, 0.01), "frequencies", "the term Bode plot takes 0.01 Hz steps: "
                  "give a narrower window")


def run(args) -> int:
    check(args)
    with output(args, "mechanism") as out:
        return _run(args, out)


def _run(args, out) -> int:
    import numpy as np

    from ..io.netcdf import write_dataset
    from ..plots import plot_mechanism, plot_terms
    from ..report import fig11_window
    from ..squeal.mechanism import FIG11_WINDOW
    case = case_from(args)
    lam = None if args.creepage is None else args.creepage / 100.0
    mech = case.mechanism(frequency=args.frequency, creepage=lam, mode=args.mode, wave=args.wave)
    f0 = mech.attrs["frequency_unstable"]
    # default: Fig. 11's window moved with the model's (2,C) frequency (both waves), widened to hold f0
    f2c = float(case.wheel_modes["frequency"].sel(mode="(2,C)")) if "(2,C)" in case.wheel_modes["mode"] else None
    lo, hi = fig11_window(f2c) if f2c is not None else FIG11_WINDOW
    window = tuple(args.window) if args.window else (min(lo, f0 - 10.0), max(hi, f0 + 10.0))
    # Figs. 17/18 over the same window (both waves, as the paper's Fig. 17); the values at f0 do not change
    search = mech.attrs.get("search")
    mech = case.mechanism(frequency=f0, creepage=lam, mode=args.mode, wave=args.wave, window=window)
    mech.attrs["search"] = search          # how f0 was found (the second call is given it)
    terms = case.term_bode(creepage=lam, window=window)
    write_dataset(mech, out / "mechanism.nc")
    write_dataset(terms, out / "terms.nc")
    fig17, fig18 = plot_mechanism(mech)
    fig17.savefig(out / "fig17_B.png", dpi=130)
    fig18.savefig(out / "fig18_receptances.png", dpi=130)
    plot_terms(terms).savefig(out / "fig11_terms.png", dpi=130)
    a = mech.attrs
    deg = {k: float(np.rad2deg(a[k])) for k in ("phase_B", "phase_neg_alpha31", "phase_alpha33", "phase_difference")}
    print(f"unstable frequency {f0:.3f} Hz ({a['mode']} {a['wave']}, {a['search']}), creepage "
          f"{100 * a['creepage']:.3f} %, mu {a['mu']:.4f}")
    state = "unstable" if a["unstable"] else "stable"
    print(f"  loop gain H = {a['loop_gain']:.4f} {a['loop_gain_imag']:+.2e}i  ({state})")
    print(f"  phase -Y31/Y33 {deg['phase_B']:.2f} deg; phase -alpha31 {deg['phase_neg_alpha31']:.2f} deg; "
          f"phase alpha33 {deg['phase_alpha33']:.2f} deg; difference {deg['phase_difference']:.2f} deg")
    print(f"  force ratio |f3/f1| = |-Y31/Y33| = {a['force_ratio']:.3f} (Eq. 15)")
    print(f"  Re Term 3 = {a['term3']:.4f}: energy flow per cycle "
          f"{'INTO' if a['energy_flow_sign'] > 0 else 'OUT OF'} the normal vibration (sign {a['energy_flow_sign']:+d})")
    print(f"terms at creepage {100 * terms.attrs['creepage']:.3f} % (gradient {terms.attrs['gradient']:.3f}):")
    for dim, what in (("resonance", "wave resonance (max |Yw11|)"), ("antiresonance", "Y33 anti-resonance")):
        for k in range(terms.sizes[dim]):
            ph = "  ".join(f"{n} {np.rad2deg(terms[f'{n}_phase_at_{dim}'].values[k]):7.1f}"
                           for n in ("term1", "term2", "term12", "term3", "H"))
            print(f"  {what:28s} {terms[f'{dim}_frequency'].values[k]:9.3f} Hz "
                  f"{terms[f'{dim}_mode'].values[k]} {terms[f'{dim}_wave'].values[k]:8s} phases [deg]: {ph}")
    print(f"wrote {args.out / 'mechanism.nc'}, {args.out / 'terms.nc'}, fig11_terms.png, fig17_B.png, "
          f"fig18_receptances.png")
    return 0
