"""``workbench figures``: the paper's figures that the other commands do not draw: Fig. 2 (adhesion curve), the
Nyquist plot of H, Fig. 9
(receptances of the shipped UFF with the squeal frequencies), Figs. 12, 13 and 16 (mobility zooms on the (2,C)
waves, Y33 at kH = 6e8 and 8e8 N/m) and Fig. 14 (the instabilities against the creep-curve gradient)."""
from __future__ import annotations

import sys
from pathlib import Path

from ._case import case_arguments, case_from

FILES = ("fig02_adhesion.png", "nyquist_H.png", "fig09_receptances.png", "fig12_wheel_Y11_zoom.png",
         "fig13_total_Y33_zoom.png", "fig14_gradient_regions.png", "fig16_Y33_two_kh.png")


def register(sub) -> None:
    p = sub.add_parser("figures", help="the paper's figures the other commands do not draw: Fig. 2, Nyquist plot of "
                                       "H, Figs. 9, 12, 13, 14, 16 (PNG)")
    case_arguments(p)
    p.add_argument("--out", type=Path, default=Path("out/figures"), help="output directory (default out/figures)")
    p.set_defaults(func=run)


def paper_figures(case, progress=None) -> dict:
    """The figures of :data:`FILES` for a case: ``{file name: matplotlib figure}``.

    Parameters
    ----------
    case : SquealCase
        The case (the paper's by default).
    progress : callable, optional
        Called with a line of text per figure.

    Returns
    -------
    dict
        File name -> figure.
    """
    import numpy as np

    from .. import paper
    from ..datasets import fetch
    from ..io import load_receptance
    from ..paper_plots import (
        plot_adhesion,
        plot_gradient_regions,
        plot_mobility_zoom,
        plot_nyquist,
        plot_receptances,
    )
    from ..squeal.stability import CHART_CREEPAGE
    say = progress or (lambda text: None)
    f2c = float(case.wheel_modes["frequency"].sel(mode="(2,C)"))
    split = 2 * case.mobility_operator.rotation_rate / (2 * np.pi)          # n Omega / 2 pi of n = 2 [Hz]
    waves = {"(2,C)B": f2c - split, "(2,C)F": f2c + split}
    band = np.arange(round(f2c - 45), round(f2c + 45), 0.01)
    figs = {}
    say("Fig. 2: adhesion curve")
    lam = np.linspace(1e-5, 0.03, 3000)
    opt, mu_opt = case.creep.optimum()
    figs["fig02_adhesion.png"] = plot_adhesion(lam, case.creep.mu1(lam), (opt, mu_opt),
                                               case.creep.steepest_falling_gradient(),
                                               title=f"adhesion curve at {3.6 * case.speed:.0f} km/h (cf. Fig. 2)")
    say("Nyquist plot of H")
    lg = case.loop_gain(band, np.array([0.005, opt, 0.010]))
    figs["nyquist_H.png"] = plot_nyquist(lg, title=f"Nyquist plot of H around (2,C), {band[0]:.0f}-{band[-1]:.0f} Hz, "
                                                   f"kH = {float(case.contact.kh):.3g} N/m\n(Sec. 4.1, Eq. 11)")
    say("Fig. 9: receptances of the shipped UFF")
    frf = load_receptance(fetch("synthetic/receptance_type_A_916mm.uff"), directions={3: 3, 1: 1})
    table2 = paper.modal_test()
    arrows = {f"{m} {float(table2['frequency_measured'].sel(mode=m)):.0f} Hz": float(
        table2["frequency_measured"].sel(mode=m)) for m in paper.get("field.squeal_modes_type_A")}
    syn = " [SYNTHETIC receptances]" if int(frf.attrs.get("synthetic", 0)) else ""
    figs["fig09_receptances.png"] = plot_receptances(
        frf, arrows, title=f"receptances of the 916 mm wheel at the tread (cf. Fig. 9){syn}\narrows: the squeal "
                           "modes of Sec. 5.1 at their Table 2 frequencies")
    say("Figs. 12, 13, 16: mobility zooms")
    mob = case.mobility(band)
    marks = {f"{k} {v:.1f} Hz": v for k, v in waves.items()}
    figs["fig12_wheel_Y11_zoom.png"] = plot_mobility_zoom(
        [mob], ["wheel"], "Y11", "wheel", marks, title="wheel $Y_{11}$: the backward and forward (2,C) wave "
                                                       "resonances (cf. Fig. 12)")
    figs["fig13_total_Y33_zoom.png"] = plot_mobility_zoom(
        [mob], ["total"], "Y33", "total", marks, title="total $Y_{33}$: its anti-resonances are the contact-coupled "
                                                       "(2,C) resonances (cf. Fig. 13)")
    mobs = [case.replace(kh=kh).mobility(band) for kh in (6e8, 8e8)]
    figs["fig16_Y33_two_kh.png"] = plot_mobility_zoom(
        mobs, ["kH = 6e8 N/m", "kH = 8e8 N/m"], "Y33", "total", marks,
        title="total $Y_{33}$ at two contact stiffnesses (cf. Fig. 16)")
    say("Fig. 14: stability chart against the creep-curve gradient")
    chart = case.stability_chart(CHART_CREEPAGE)
    figs["fig14_gradient_regions.png"] = plot_gradient_regions(
        chart, title=f"instabilities against the creep-curve gradient, kH = {float(case.contact.kh):.3g} N/m "
                     "(cf. Fig. 14)\nringed: the dominant instability of each creepage")
    return figs


def run(args) -> int:
    import matplotlib.pyplot as plt

    from ..io.atomic import check_output_dir
    from ._options import output
    check_output_dir(args.out)       # before any work
    case = case_from(args)
    with output(args, "figures") as tmp:       # the lock for the whole run, manifest.json
        figs = paper_figures(case, progress=lambda text: print(f"... {text}", file=sys.stderr, flush=True))
        for name, fig in figs.items():
            fig.savefig(tmp / name, dpi=130)
            plt.close(fig)
    print("wrote " + ", ".join(str(args.out / n) for n in figs))
    return 0
