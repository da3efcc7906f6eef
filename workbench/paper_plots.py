"""Figures of the paper that ``workbench.plots`` does not draw: the Nyquist plot of the loop gain H (the method of
Sec. 4.1), Fig. 9 (receptances of the wheel with the squeal frequencies marked), Figs. 12, 13 and 16 (mobility
zooms on the (2,C) waves, Y33 at two contact stiffnesses) and Fig. 14 (the instabilities against the gradient of
the creep curve).  Like ``workbench.plots`` they take datasets and return matplotlib figures; they compute nothing
of the model (``workbench figures`` and the paper-figures notebook compute the datasets)."""
from __future__ import annotations

import os

import matplotlib

if not os.environ.get("MPLBACKEND"):     # as workbench.plots: Agg unless a backend (Jupyter's inline) was asked for
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

__all__ = ["plot_adhesion", "plot_nyquist", "plot_receptances", "plot_mobility_zoom", "plot_gradient_regions"]

_PAIR_NAMES = {"Y11": "$Y_{11}$", "Y33": "$Y_{33}$", "Y31": "$Y_{31}$", "Y13": "$Y_{13}$",
               "H11": "$H_{11}$", "H33": "$H_{33}$", "H13": "$H_{13}$", "H31": "$H_{31}$"}


def plot_adhesion(creepage, mu1, optimum, steepest, title: str | None = None):
    """The adhesion curve of the creep law (Fig. 2) with its optimum and its steepest falling gradient.

    Parameters
    ----------
    creepage : array_like
        Creepages [1].
    mu1 : array_like
        Adhesion coefficient mu1 [1] at them.
    optimum : tuple of float
        (creepage [1], mu1 [1]) of the adhesion optimum.
    steepest : tuple of float
        (creepage [1], gradient d mu1 / d lambda [1]) of the steepest falling gradient.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        mu1 against creepage [%].
    """
    lam = 100.0 * np.asarray(creepage, dtype=float)
    fig, ax = plt.subplots(figsize=(7, 3.8), constrained_layout=True)
    ax.plot(lam, np.asarray(mu1, dtype=float), lw=1.3, label=r"$\mu_1$ (Polach, Kraft's falling friction)")
    ax.axvline(100 * optimum[0], ls=":", c="k", label=f"optimum {100 * optimum[0]:.3f} %, mu1 {optimum[1]:.3f}")
    ax.axvline(100 * steepest[0], ls="--", c="0.4",
               label=f"steepest falling gradient {steepest[1]:.2f} at {100 * steepest[0]:.3f} %")
    ax.set(xlabel="longitudinal creepage [%]", ylabel=r"adhesion coefficient $\mu_1$ [-]",
           title=title or "adhesion curve (cf. Fig. 2)")
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3)
    return fig


def plot_nyquist(loop_gain: xr.Dataset, title: str | None = None):
    """Nyquist plot of the loop gain H = A g + B mu (Eq. 11) over frequency, one curve per creepage.

    A frequency is potentially unstable where the curve crosses the real axis to the right of +1 (Sec. 4.1,
    Im H = 0 with Re H > 1); those crossings (located between the samples by linear interpolation, for display)
    are marked.

    Parameters
    ----------
    loop_gain : xarray.Dataset
        the loop gain over (creepage, frequency): complex ``H`` over (``creepage``, ``frequency`` [Hz]).
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Re H against Im H, the point +1 and the real axis marked.
    """
    h = loop_gain["H"].transpose("creepage", "frequency").values
    f = loop_gain["frequency"].values
    lam = np.atleast_1d(loop_gain["creepage"].values)
    fig, ax = plt.subplots(figsize=(7.5, 6), constrained_layout=True)
    colours = plt.get_cmap("viridis")(np.linspace(0.1, 0.85, lam.size))
    marked = False
    for k in range(lam.size):
        ax.plot(h[k].real, h[k].imag, lw=1.1, color=colours[k], label=f"creepage {100 * lam[k]:.3f} %")
        im = h[k].imag
        idx = np.flatnonzero(np.sign(im[:-1]) * np.sign(im[1:]) < 0)
        w = im[idx] / (im[idx] - im[idx + 1])
        re = h[k].real[idx] + w * (h[k].real[idx + 1] - h[k].real[idx])
        fx = f[idx] + w * (f[idx + 1] - f[idx])
        unstable = re > 1.0
        ax.plot(re[unstable], np.zeros(unstable.sum()), "v", color="crimson", ms=8,
                label="Im H = 0, Re H > 1 (unstable)" if unstable.any() and not marked else None)
        marked = marked or bool(unstable.any())
        for r, x in zip(re[unstable], fx[unstable]):
            ax.annotate(f"{x:.1f} Hz", (r, 0), textcoords="offset points", xytext=(4, 8), fontsize=8,
                        color="crimson")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.plot([1.0], [0.0], "k+", ms=14, mew=1.5, label="+1 (Re H > 1 needed)")
    ax.set(xlabel="Re H [-]", ylabel="Im H [-]",
           title=title or f"Nyquist plot of the loop gain H, {f[0]:.0f}-{f[-1]:.0f} Hz (Eq. 11, Sec. 4.1)")
    ax.legend(fontsize=8, loc="best")
    ax.grid(alpha=0.3)
    return fig


def plot_receptances(frf: xr.Dataset, arrows: dict | None = None, pairs=("H33", "H11"), title: str | None = None):
    """Receptance magnitudes of the wheel (Fig. 9) with the squeal frequencies marked by arrows.

    Parameters
    ----------
    frf : xarray.Dataset
        ``load_receptance`` output over ``frequency`` [Hz] (complex ``H33``, ``H11``, ... [m/N]).
    arrows : dict, optional
        ``{label: frequency [Hz]}``: an arrow and the label at each frequency.
    pairs : tuple of str
        The receptances drawn (those present).
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        |H| [m/N] on a log axis over frequency.
    """
    f = frf["frequency"].values
    fig, ax = plt.subplots(figsize=(9, 4.8), constrained_layout=True)
    drawn = [p for p in pairs if p in frf]
    for p in drawn:
        ax.semilogy(f, np.abs(frf[p].values), lw=0.8, label=f"{_PAIR_NAMES.get(p, p)} receptance")
    top = max(float(np.nanmax(np.abs(frf[p].values))) for p in drawn) if drawn else 1.0
    for k, (label, x) in enumerate(sorted((arrows or {}).items(), key=lambda t: t[1])):
        ax.annotate(label, xy=(x, top * 1.2), xytext=(x, top * (6 if k % 2 == 0 else 20)),
                    ha="center", fontsize=8, arrowprops=dict(arrowstyle="->", color="crimson"), color="crimson")
    ax.set_ylim(top=top * 60)
    ax.set(xlabel="frequency [Hz]", ylabel="|receptance| [m/N]",
           title=title or "receptances at the tread contact point (cf. Fig. 9)")
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(alpha=0.3, which="both")
    return fig


def plot_mobility_zoom(mobilities, labels, pair: str = "Y33", component: str = "total", marks: dict | None = None,
                       title: str | None = None):
    """Magnitude and phase of one mobility over a narrow band, for one or several cases (Figs. 12, 13, 16).

    Parameters
    ----------
    mobilities : list of xarray.Dataset
        contact mobility datasets (``Y11`` ... ``Y33`` over ``component``, ``frequency``) of the band to show.
    labels : list of str
        Legend entry of each.
    pair : str
        ``"Y11"``, ``"Y33"``, ``"Y31"``, ...
    component : str
        ``"wheel"``, ``"rail"``, ``"contact"`` or ``"total"``.
    marks : dict, optional
        ``{label: frequency [Hz]}`` drawn as dotted vertical lines (e.g. the wave resonances).
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels: |Y| [m/(N s)] (log) and phase [deg].
    """
    fig, (am, ap) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, constrained_layout=True)
    for ds, lab in zip(mobilities, labels):
        y = ds[pair].sel(component=component).values
        f = ds["frequency"].values
        am.semilogy(f, np.abs(y), lw=1.0, label=lab)
        ap.plot(f, np.rad2deg(np.angle(y)), lw=1.0, label=lab)
    for k, (lab, x) in enumerate(sorted((marks or {}).items(), key=lambda t: t[1])):
        for ax in (am, ap):
            ax.axvline(x, color="0.35", ls=":", lw=0.8)
        am.annotate(lab, (x, 1), xycoords=("data", "axes fraction"), xytext=(2, -12 - 10 * (k % 2)),
                    textcoords="offset points", fontsize=7, color="0.25")
    name = _PAIR_NAMES.get(pair, pair)
    am.set(ylabel=f"|{name}| [m/(N s)]", title=title or f"{component} {name} around the (2,C) waves")
    ap.set(xlabel="frequency [Hz]", ylabel="phase [deg]", yticks=[-180, -90, 0, 90, 180])
    am.legend(fontsize=8)
    for ax in (am, ap):
        ax.grid(alpha=0.3)
    return fig


def plot_gradient_regions(chart: xr.Dataset, title: str | None = None):
    """The instabilities of a stability chart against the gradient of the creep curve (cf. Fig. 14).

    Each Nyquist crossing is drawn at the gradient d mu1 / d lambda of its creepage (the creep law's slope: the
    negative side is the falling part of the adhesion curve), with its loop gain; the dominant mode of each creepage
    shades the band underneath.

    Parameters
    ----------
    chart : xarray.Dataset
        ``stability_chart`` output (``gradient``, ``max_loop_gain`` over ``creepage``; ``creepage_index``,
        ``loop_gain``, ``label`` over ``instability``).
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Loop gain against the creep-curve gradient, one colour per instability label.
    """
    grad = chart["gradient"].values
    fig, ax = plt.subplots(figsize=(9, 5), constrained_layout=True)
    labels = chart["label"].values.astype(str) if chart.sizes.get("instability", 0) else np.array([], str)
    uniq = sorted(set(labels))
    cmap = plt.get_cmap("tab10" if len(uniq) <= 10 else "tab20")
    colour = {lab: cmap(k % cmap.N) for k, lab in enumerate(uniq)}
    if labels.size:
        g = grad[chart["creepage_index"].values.astype(int)]
        gain = chart["loop_gain"].values
        for lab in uniq:
            sel = labels == lab
            ax.semilogy(g[sel], gain[sel], "o", ms=3, color=colour[lab], label=lab)
    top = chart["max_loop_gain"].values
    ok = np.isfinite(top)
    ax.semilogy(grad[ok], top[ok], "o", ms=6, mfc="none", mec="k", mew=0.6, label="dominant (largest loop gain)")
    ax.axhline(1.0, color="k", lw=0.6)
    ax.set(xlabel=r"creep-curve gradient $d\mu_1/d\lambda$ [-] (negative: falling part)",
           ylabel="loop gain (Re H at Im H = 0)",
           title=title or "instabilities against the creep-curve gradient (cf. Fig. 14)")
    ax.legend(fontsize=8, ncol=2)
    ax.grid(alpha=0.3, which="both")
    return fig
