"""Figures. Plot functions take datasets and return matplotlib figures; they compute nothing of the model."""
from __future__ import annotations

import os

import matplotlib

# Agg (files, no display) unless a backend was asked for: a Jupyter kernel sets MPLBACKEND to its inline
# backend, so figures made in an executed notebook are kept in it
if not os.environ.get("MPLBACKEND"):
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

__all__ = ["plot_mobility"]


def plot_mobility(ds: xr.Dataset, component: str = "wheel", pairs=("Y33", "Y11", "Y31"), title: str | None = None):
    """|Y33|, |Y11|, |Y31| of one component on a log axis, like the paper's Fig. 6 (wheel, with rotation)."""
    fig, ax = plt.subplots(figsize=(10.5, 4.5), constrained_layout=True)
    f = ds["frequency"].values
    labels = {"Y33": "vertical point $|Y_{33}|$", "Y11": "longitudinal point $|Y_{11}|$",
              "Y31": "vertical/longitudinal cross $|Y_{31}|$", "Y22": "lateral point $|Y_{22}|$",
              "Y32": "vertical/lateral cross $|Y_{32}|$"}
    drawn = []
    for name in pairs:
        y = ds[name].sel(component=component).values if "component" in ds[name].dims else ds[name].values
        ax.semilogy(f, np.abs(y), lw=0.8, label=labels.get(name, name))
        drawn.append(np.abs(y))
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("mobility magnitude [m/(N s)]")
    ax.set_xlim(f[0], f[-1])
    values = np.concatenate(drawn) if drawn else np.array([])
    values = values[np.isfinite(values) & (values > 0)]
    if values.size:      # the axis spans the data (the deepest 0.5 % of dips, e.g. Y31 -> 0 as f -> 0, may clip)
        ax.set_ylim(0.5 * np.quantile(values, 0.005), 2.0 * values.max())
    ax.grid(True, which="both", alpha=0.3)
    fig.legend(loc="outside right upper", fontsize=8)
    speed = ds.attrs.get("speed", float("nan"))
    ax.set_title(title or f"{component} contact-point mobilities"
                 + (f", {speed * 3.6:.0f} km/h" if np.isfinite(speed) else ", non-rotating"))
    return fig


# --------------------------------------------------------------------- instability mechanism (Sec. 6, Figs. 11, 17, 18)
__all__ += ["plot_bode", "plot_mechanism", "plot_terms", "plot_direction_maps"]


def plot_bode(ds: xr.Dataset, names, labels=None, title: str | None = None, mark=None, log: bool = True):
    """Bode plot (magnitude above, phase [deg] below) of ``<name>_magnitude`` / ``<name>_phase`` (rad) over
    frequency; ``mark``: frequencies [Hz] drawn as dotted vertical lines."""
    fig, (am, ap) = plt.subplots(2, 1, figsize=(8, 6), sharex=True, constrained_layout=True)
    f = ds["frequency"].values
    labels = labels or names
    for name, label in zip(names, labels):
        mag = ds[f"{name}_magnitude"].values
        (am.semilogy if log else am.plot)(f, mag, lw=1.0, label=label)
        ap.plot(f, np.rad2deg(ds[f"{name}_phase"].values), lw=1.0, label=label)
    for x in np.atleast_1d(mark if mark is not None else []):
        for ax in (am, ap):
            ax.axvline(x, color="k", ls=":", lw=0.8)
    units = ds[f"{names[0]}_magnitude"].attrs.get("units", "")
    am.set_ylabel(f"magnitude [{units}]" if units not in ("", "1") else "magnitude [-]")
    ap.set_ylabel("phase [deg]")
    ap.set_yticks([-180, -90, 0, 90, 180])
    ap.set_xlabel("frequency [Hz]")
    ap.set_xlim(f[0], f[-1])
    for ax in (am, ap):
        ax.grid(True, which="both", alpha=0.3)
    am.legend(loc="best")
    if title:
        am.set_title(title)
    return fig


def plot_mechanism(ds: xr.Dataset):
    """Figs. 17 and 18 from a ``squeal.mechanism.mechanism`` dataset: (fig17, fig18)."""
    f0 = ds.attrs.get("frequency_unstable")
    fig17 = plot_bode(ds, ["B"], ["$-Y_{31}/Y_{33}$"], mark=f0,
                      title=f"$-Y_{{31}}/Y_{{33}}$ (unstable at {f0:.2f} Hz, |f3/f1| = {ds.attrs['force_ratio']:.2f})")
    fig18 = plot_bode(ds, ["neg_alpha31", "alpha33"], [r"$-\alpha_{31}$", r"$\alpha_{33}$"], mark=f0,
                      title=rf"$-\alpha_{{31}}$ and $\alpha_{{33}}$ (phases "
                            rf"{np.rad2deg(ds.attrs['phase_neg_alpha31']):.1f} / "
                            rf"{np.rad2deg(ds.attrs['phase_alpha33']):.1f} deg at {f0:.2f} Hz)")
    return fig17, fig18


def plot_terms(ds: xr.Dataset):
    """Fig. 11 from a ``squeal.mechanism.term_bode`` dataset: five Bode panels (Terms 1, 2, 1+2, 3, 1+2+3)."""
    names = [("term1", "(a) Term 1"), ("term2", "(b) Term 2"), ("term12", "(c) Terms 1+2"), ("term3", "(d) Term 3"),
             ("H", "(e) Terms 1+2+3")]
    fig, axes = plt.subplots(2, 5, figsize=(17, 6), sharex=True, constrained_layout=True)
    f = ds["frequency"].values
    resonances = np.atleast_1d(ds["resonance_frequency"].values)
    antiresonances = np.atleast_1d(ds["antiresonance_frequency"].values)
    for col, (name, title) in enumerate(names):
        am, ap = axes[0, col], axes[1, col]
        am.semilogy(f, ds[f"{name}_magnitude"].values, lw=1.0)
        am.axhline(1.0, color="r", lw=0.6, label="|term| = 1")
        ap.plot(f, np.rad2deg(ds[f"{name}_phase"].values), lw=1.0)
        for xs, style, what in ((resonances, ":", "wave resonance (max |$Y_{w,11}$|)"),
                                (antiresonances, "--", "$Y_{33}$ anti-resonance")):
            for k, x in enumerate(xs):
                am.axvline(x, color="k", ls=style, lw=0.6, label=what if k == 0 else None)
                ap.axvline(x, color="k", ls=style, lw=0.6)
        am.set_title(title)
        ap.set_yticks([-180, -90, 0, 90, 180])
        ap.set_xlabel("frequency [Hz]")
        for ax in (am, ap):
            ax.grid(True, alpha=0.3)
    axes[0, 0].set_ylabel("magnitude [-]")
    axes[1, 0].set_ylabel("phase [deg]")
    axes[0, 0].set_xlim(f[0], f[-1])
    fig.suptitle(f"Terms of Eq. 11 at creepage {100 * ds.attrs['creepage']:.2f} % "
                 f"(gradient {ds.attrs.get('gradient', float('nan')):.2f})")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=8)
    return fig


def plot_direction_maps(maps, titles=None):
    """Fig. 21: dominant mode over (phi, mu) for one or more ``squeal.directions.direction_map`` datasets."""
    maps = list(maps)
    titles = titles or [f"map {i + 1}" for i in range(len(maps))]
    labels = sorted({str(x) for m in maps for x in np.unique(m["dominant_mode"].values)} - {"stable"})
    labels = ["stable", *labels]
    cmap = plt.get_cmap("tab10")
    colours = ["white", *[cmap(i % 10) for i in range(len(labels) - 1)]]
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch
    fig, axes = plt.subplots(1, len(maps), figsize=(6.5 * len(maps), 4.8), squeeze=False, constrained_layout=True)
    for ax, m, title in zip(axes[0], maps, titles):
        code = np.vectorize(labels.index)(m["dominant_mode"].values.astype(str))
        phi, mu = np.rad2deg(m["phi"].values), m["mu"].values
        ax.pcolormesh(phi, mu, code.T, cmap=ListedColormap(colours), vmin=-0.5, vmax=len(labels) - 0.5,
                      shading="nearest")
        ax.set_xlabel("direction of resultant creep force $\\varphi$ [deg]")
        ax.set_ylabel("friction coefficient $\\mu$ [-]")
        ax.set_xticks(np.arange(0, 361, 45))
        ax.set_title(title)
        ax.grid(True, alpha=0.3)
    handles = [Patch(facecolor=c, edgecolor="k", label=lab) for lab, c in zip(labels, colours)]
    axes[0, -1].legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return fig


__all__ += ["plot_stability_chart"]


def plot_stability_chart(chart: xr.Dataset, title: str | None = None, checked=None):
    """Stability chart like the paper's Figs. 10/15: the loop gain (> 1) of every instability against creepage [%]
    on a log axis, one marker/colour per mode and wave; the adhesion curve mu1 on a second axis; the adhesion
    optimum (``attrs['optimum_creepage']``) as a vertical dotted line; the dominant mode of each creepage as a
    coloured band along the top; the legend outside the axes.  ``checked``: the mode labels of the modal model in
    the squeal band; those without any instability in the sweep are named under the chart ("checked, stable"), so
    that an absent mode does not look like a plotting fault."""
    from matplotlib.ticker import FuncFormatter, LogLocator
    fig, ax = plt.subplots(figsize=(10, 5.4), constrained_layout=True)
    lam = chart["creepage"].values * 100.0
    labels = chart["label"].values.astype(str) if chart.sizes.get("instability", 0) else np.array([], str)
    gain = chart["loop_gain"].values if labels.size else np.array([])
    x = chart["crossing_creepage"].values * 100.0 if labels.size else np.array([])
    freq = chart["frequency"].values if labels.size else np.array([])
    markers = "osD^v<>pPX*h"
    uniq = sorted(set(labels), key=lambda s: float(np.median(freq[labels == s])))
    cmap = plt.get_cmap("tab10" if len(uniq) <= 10 else "tab20")
    colour = {lab: cmap(k % cmap.N) for k, lab in enumerate(uniq)}
    for k, lab in enumerate(uniq):
        sel = labels == lab
        ax.semilogy(x[sel], gain[sel], ls="none", marker=markers[k % len(markers)], ms=4, color=colour[lab],
                    label=f"{lab} ({np.median(freq[sel]):.0f} Hz)")
    ax.set_xlabel("longitudinal creepage [%]")
    ax.set_ylabel("loop gain (Re H at Im H = 0, > 1)")
    ax.set_xlim(lam.min(), lam.max())
    if gain.size:
        ax.set_ylim(1.0, 1.5 * float(gain.max()))
    ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 3.0, 5.0)))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(plt.NullFormatter())
    ax.grid(True, which="both", alpha=0.3)
    if "optimum_creepage" in chart.attrs:
        ax.axvline(100.0 * float(chart.attrs["optimum_creepage"]), color="k", ls=":", lw=1.2,
                   label="adhesion optimum")
    dominant = chart["dominant_mode"].values.astype(str) if "dominant_mode" in chart else np.array([], str)
    if dominant.size == lam.size and lam.size > 1:
        step = float(np.median(np.diff(np.sort(lam))))
        for xk, dk in zip(lam, dominant):
            if dk in colour:
                ax.axvspan(xk - step / 2, xk + step / 2, ymin=0.965, ymax=1.0, color=colour[dk], lw=0)
        ax.text(0.005, 0.955, "band: dominant mode", transform=ax.transAxes, fontsize=7, va="top", color="0.3")
    ax2 = ax.twinx()
    order = np.argsort(lam)
    ax2.plot(lam[order], chart["mu1"].values[order], color="0.3", lw=1.2, label="adhesion curve $\\mu_1$")
    ax2.set_ylabel("adhesion coefficient $\\mu_1$ [-]")
    ax2.set_ylim(0, max(0.05, 1.1 * float(np.nanmax(np.abs(chart["mu1"].values)))))
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    fig.legend(h1 + h2, l1 + l2, loc="outside right upper", fontsize=8)
    if checked is not None:
        from .labels import base_mode
        seen = {base_mode(lab) for lab in uniq}
        stable = [str(m) for m in checked if str(m) not in seen]
        if stable:
            import textwrap
            note = textwrap.fill(f"checked, no instability in this sweep ({len(stable)} modes of the squeal band): "
                                 + ", ".join(stable), 190)
            fig.supxlabel(note, fontsize=7, color="0.25", x=0.01, ha="left")
    kh = chart.attrs.get("case_kh")
    ax.set_title(title or "stability chart" + (f", kH = {float(kh):.3g} N/m" if kh else "")
                 + f" ({chart.attrs.get('method', '')})")
    return fig


__all__ += ["plot_sensitivity"]


def plot_sensitivity(regions, which=("overall", "squeal"), title: str | None = None):
    """Region chart of a one-at-a-time sensitivity (``workbench.squeal.sensitivity``): one row of panels per
    parameter, one column per ``which`` (overall / squeal-band dominant mode); in each panel one horizontal bar
    per factor, split over creepage [%] into the dominance regions (one colour per mode, stable light grey)."""
    import pandas as pd
    from matplotlib.patches import Patch
    regions = pd.DataFrame(regions)
    which = [w for w in ((which,) if isinstance(which, str) else which) if (regions["which"] == w).any()]
    if not which:
        which = [str(regions["which"].iloc[0])] if len(regions) else ["overall"]
    params = list(dict.fromkeys(regions["parameter"])) if len(regions) else []
    modes = sorted(set(regions["mode"]) - {"stable"}, key=lambda s: float(
        regions.loc[regions["mode"] == s, "frequency [Hz]"].median())) if len(regions) else []
    cmap = plt.get_cmap("tab10" if len(modes) <= 10 else "tab20")
    colour = {"stable": "0.92", **{m: cmap(k % cmap.N) for k, m in enumerate(modes)}}
    multi = regions[regions["creepages"] > 1] if len(regions) else regions
    step = float(np.median((multi["end [%]"] - multi["start [%]"]) / (multi["creepages"] - 1))) if len(multi) \
        else 0.0
    nf = max([regions.loc[regions["parameter"] == p, "factor"].nunique() for p in params] or [1])
    fig, axes = plt.subplots(max(1, len(params)), len(which), squeeze=False, sharex=True, constrained_layout=True,
                             figsize=(6.0 * len(which), 0.8 + max(1, len(params)) * (0.28 * nf + 0.55)))
    for i, p in enumerate(params):
        for j, w in enumerate(which):
            ax = axes[i, j]
            sub = regions[(regions["parameter"] == p) & (regions["which"] == w)]
            factors = sorted(sub["factor"].unique())
            for y, f in enumerate(factors):
                r = sub[sub["factor"] == f]
                left = r["start [%]"].values - step / 2
                width = r["end [%]"].values - r["start [%]"].values + step
                ax.barh(np.full(len(r), y), width, left=left, height=0.8,
                        color=[colour[m] for m in r["mode"]], edgecolor="none")
            ax.set_yticks(range(len(factors)))
            ax.set_yticklabels([f"x{f:g}" for f in factors], fontsize=8)
            for lab, f in zip(ax.get_yticklabels(), factors):
                if f == 1.0:
                    lab.set_fontweight("bold")
            ax.set_ylim(-0.6, len(factors) - 0.4)
            ax.grid(True, axis="x", alpha=0.3)
            ax.set_ylabel(p, fontsize=9)
            if i == 0:
                ax.set_title("dominant mode" if w == "overall" else f"dominant mode in the {w} band", fontsize=10)
            if i == len(params) - 1:
                ax.set_xlabel("longitudinal creepage [%]")
    handles = [Patch(facecolor=colour[m], edgecolor="k", lw=0.5, label=m) for m in ["stable", *modes]]
    fig.legend(handles=handles, loc="outside lower center", ncol=min(8, len(handles)), fontsize=8)
    if title:
        fig.suptitle(title)
    return fig


# ------------------------------------------------------------------------------ campaign validation (issue 6)
__all__ += ["plot_fig8", "plot_wheel_loads", "plot_confusion", "plot_frequency_prediction", "plot_reliability"]


def plot_fig8(points, lines, title: str | None = None):
    """Fig. 8: squeal frequency against wheel diameter per mode (``fig8_data``: points, regression lines,
    confidence band of the mean and prediction band)."""
    D, F = "diameter [mm]", "frequency [Hz]"
    modes = list(dict.fromkeys(points["mode"].astype(str)))
    fig, axes = plt.subplots(len(modes), 1, figsize=(7.5, 2.4 * max(1, len(modes))), squeeze=False,
                             constrained_layout=True, sharex=True)
    for ax, m in zip(axes[:, 0], modes):
        p = points[points["mode"].astype(str) == m]
        ax.plot(p[D], p[F], "o", ms=3.5, mfc="none", label=f"{m}: {len(p)} events")
        ln = lines[lines["mode"].astype(str) == m] if len(lines) else lines
        if len(ln):
            ax.plot(ln[D], ln["fit [Hz]"], "k-", lw=1.2, label="regression line")
            ax.fill_between(ln[D], ln["ci_low [Hz]"], ln["ci_high [Hz]"], color="C1", alpha=0.35,
                            label="95 % CI of the mean")
            ax.plot(ln[D], ln["pi_low [Hz]"], "k--", lw=0.7, label="95 % prediction band")
            ax.plot(ln[D], ln["pi_high [Hz]"], "k--", lw=0.7)
        ax.set_ylabel("frequency [Hz]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel("wheel diameter [mm]")
    fig.suptitle(title or "squeal frequency against wheel diameter (cf. paper Fig. 8)")
    return fig


def plot_wheel_loads(loads_kn, squeal_range=(13.0, 24.0), event_loads_kn=None, title: str | None = None,
                     loads_label: str = "all wheels"):
    """Fig. 7: distribution of the trailing inner wheel loads [kN] with the squealing range marked; optionally
    the loads of the squeal events.  ``loads_label`` names the load sample in the legend (say there when it is the
    shipped SYNTHETIC sample and not the user's own).  The squealing range is drawn behind the bars, so that the
    bars keep their legend colours."""
    loads = np.asarray(loads_kn, dtype=float)
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    bins = np.arange(np.floor(np.nanmin(loads)), np.ceil(np.nanmax(loads)) + 0.5, 0.5)
    ax.hist(loads, bins=bins, color="0.6", edgecolor="k", lw=0.3, label=f"{loads_label} (n = {loads.size})",
            zorder=2)
    if event_loads_kn is not None:
        ev = np.asarray(event_loads_kn, dtype=float)
        ax.hist(ev, bins=bins, color="C3", edgecolor="k", lw=0.3, label=f"squeal events (n = {ev.size})", zorder=3)
    ax.axvspan(*squeal_range, facecolor="none", edgecolor="C0", hatch="//", lw=0.0, alpha=0.5, zorder=1,
               label=f"squealing range {squeal_range[0]:g}-{squeal_range[1]:g} kN")
    ax.set_xlabel("wheel load [kN]")
    ax.set_ylabel("count")
    ax.grid(True, alpha=0.3, zorder=0)
    ax.legend(fontsize=8)
    ax.set_title(title or "trailing inner wheel loads (cf. paper Fig. 7)")
    return fig


def plot_confusion(confusion, title: str | None = None):
    """Confusion matrix (DataFrame, rows observed, columns predicted) with counts and row shares."""
    C = np.asarray(confusion.to_numpy(), dtype=float)
    rows, cols = [str(x) for x in confusion.index], [str(x) for x in confusion.columns]
    share = C / np.where(C.sum(axis=1, keepdims=True) > 0, C.sum(axis=1, keepdims=True), 1.0)
    fig, ax = plt.subplots(figsize=(1.2 * len(cols) + 2.5, 0.8 * len(rows) + 2), constrained_layout=True)
    im = ax.imshow(share, cmap="Blues", vmin=0, vmax=1)
    for i in range(len(rows)):
        for j in range(len(cols)):
            ax.text(j, i, f"{int(C[i, j])}\n{100 * share[i, j]:.0f} %", ha="center", va="center", fontsize=8,
                    color="w" if share[i, j] > 0.6 else "k")
    ax.set_xticks(range(len(cols)), cols)
    ax.set_yticks(range(len(rows)), rows)
    ax.set_xlabel("predicted")
    ax.set_ylabel("observed (assigned)")
    fig.colorbar(im, ax=ax, label="share of the observed row")
    ax.set_title(title or "confusion matrix")
    return fig


def plot_frequency_prediction(observed_hz, predicted_hz, modes, title: str | None = None):
    """The model's frequency of each event's observed (assigned) mode against the observed squeal frequency,
    coloured by that mode (NaN = the model has no instability of that mode for the event: not drawn, counted in the
    legend as "k of n events")."""
    fo, fp = np.asarray(observed_hz, float), np.asarray(predicted_hz, float)
    modes = np.asarray(modes).astype(str)
    fig, ax = plt.subplots(figsize=(7.5, 5.5), constrained_layout=True)
    for k, m in enumerate(dict.fromkeys(modes)):
        sel = (modes == m) & np.isfinite(fp)
        ax.plot(fo[sel], fp[sel], "o", ms=4, mfc="none", color=f"C{k}",
                label=f"{m}: model frequency of {m} for {sel.sum()} of {(modes == m).sum()} events")
    ok = np.isfinite(fp)
    if ok.any():
        lo = min(fo.min(), fp[ok].min()) - 50
        hi = max(fo.max(), fp[ok].max()) + 50
        ax.plot([lo, hi], [lo, hi], "k-", lw=0.7, label="model = observed")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
    ax.set_xlabel("observed squeal frequency [Hz]")
    ax.set_ylabel("model frequency of the observed mode [Hz]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(title or "model against observed squeal frequency, per observed mode")
    return fig


def plot_reliability(reliability, title: str | None = None):
    """Reliability diagram from ``scoring.reliability_table`` (pooled one-vs-rest and top-label blocks and
    the per-class blocks), marker size ~ bin count."""
    fig, ax = plt.subplots(figsize=(8, 5.5), constrained_layout=True)
    ax.plot([0, 1], [0, 1], "k-", lw=0.7, label="perfect calibration")
    for k, (name, g) in enumerate(reliability.groupby("class", sort=False)):
        g = g[g["n"] > 0]
        if not len(g):
            continue
        special = str(name).startswith("(")
        size = 10 + 200 * g["n"].to_numpy() / max(1, reliability["n"].max())
        ax.plot(g["mean_predicted"], g["observed_frequency"], "-" if special else ":", color=f"C{k}", lw=1.2 if
                special else 0.8)
        ax.scatter(g["mean_predicted"], g["observed_frequency"], s=size, color=f"C{k}", label=str(name),
                   alpha=0.8)
    ax.set_xlim(-0.02, 1.02)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("mean predicted probability")
    ax.set_ylabel("observed frequency")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
              title="marker area ~ events in the bin", title_fontsize=7)
    ax.set_title(title or "reliability diagram")
    return fig
