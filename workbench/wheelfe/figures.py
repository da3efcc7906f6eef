"""Figures of the wheel FE report (matplotlib, Agg backend): every function takes computed data, returns a Figure.

* ``mesh_figure(mesh)``: the cross-section mesh (8-node quads drawn through their mid-side nodes), clamped bore,
  contact point;
* ``mode_shapes_figure(mesh, modes)``: deformed cross-sections of chosen modes ({label: (n, shape, psi, f)}),
  coloured by the circumferential amplitude U_theta, with the contact-point displacement (axial psi2, radial psi3)
  as an arrow and psi1 (circumferential, out of the section plane) printed;
* ``fe_vs_measured_figure(table)``: FE and paper-FE error per Table 2 mode (``report.fe_vs_measured``);
* ``dfdD_figure(dfdD, sweep)``: slopes of the Table 2 modes and f(D) of the squeal modes.

``save_all(report, out_dir)`` writes them as PNG (the ``workbench wheel-report`` command).
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

# Agg (files, no display) unless a backend was asked for: a Jupyter kernel sets MPLBACKEND to its inline
# backend, so figures made in an executed notebook are kept in it
if not os.environ.get("MPLBACKEND"):
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

__all__ = ["mesh_figure", "mode_shapes_figure", "fe_vs_measured_figure", "dfdD_figure", "save_all", "SHAPE_MODES"]

SHAPE_MODES = ("(2,0)", "(2,C)", "(7,R)")
_Q8_RING = [0, 4, 1, 5, 2, 6, 3, 7, 0]
_FAMILY_COLOURS = {"axial": "tab:blue", "radial": "tab:orange", "circumferential": "tab:green"}


def _edges(nodes_rz: np.ndarray, elements: np.ndarray):
    """Element outlines as line segments in (z, r) plot coordinates."""
    pts = nodes_rz[elements[:, _Q8_RING]]  # (E, 9, 2) in (r, z)
    return pts[..., ::-1]  # -> (z, r)


def mesh_figure(mesh, title: str = "wheel cross-section mesh") -> Figure:
    fig, ax = plt.subplots(figsize=(5.0, 6.0), constrained_layout=True)
    ax.add_collection(LineCollection(_edges(mesh.nodes, mesh.elements), colors="0.3", linewidths=0.5))
    if "rim" in mesh.element_sets:
        cen = mesh.nodes[mesh.elements[mesh.element_sets["rim"], :4]].mean(axis=1)
        ax.plot(cen[:, 1], cen[:, 0], ".", ms=1.5, color="tab:orange", label="rim region (classification)")
    bore = mesh.node_sets.get("bore", [])
    ax.plot(mesh.nodes[bore, 1], mesh.nodes[bore, 0], "s", ms=3, color="k", label="clamped (bore)")
    c = mesh.points.get("contact")
    if c is not None:
        ax.plot(mesh.nodes[c, 1], mesh.nodes[c, 0], "o", ms=6, color="tab:red", label="contact point")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("z [m] (back of flange -> field face)")
    ax.set_ylabel("r [m]")
    ax.set_title(f"{title}\n{mesh.n_elements} Q8 elements, {mesh.n_nodes} nodes")
    ax.legend(loc="center right", fontsize=7)
    return fig


def mode_shapes_figure(mesh, modes: dict, scale: float = 0.06) -> Figure:
    """``modes``: {label: (n, shape (n_nodes, 3) = (U_r, U_z, U_th), psi (3,), frequency Hz)}.

    Each shape is drawn with its largest displacement = ``scale`` x the section height."""
    k = len(modes)
    fig, axes = plt.subplots(1, k, figsize=(3.6 * k + 1.6, 6.0), constrained_layout=True, squeeze=False)
    nodes = mesh.nodes
    height = np.ptp(nodes[:, 0])
    c = mesh.points.get("contact")
    for ax, (label, (n, shape, psi, f)) in zip(axes[0], modes.items()):
        shape = np.asarray(shape, float)
        amp = np.max(np.abs(shape))
        s = scale * height / amp if amp > 0 else 1.0
        deformed = nodes + s * shape[:, :2]  # (r + s U_r, z + s U_z)
        ax.add_collection(LineCollection(_edges(nodes, mesh.elements), colors="0.8", linewidths=0.4))
        ax.add_collection(LineCollection(_edges(deformed, mesh.elements), colors="0.25", linewidths=0.5))
        ut = np.max(np.abs(shape[:, 2]))      # each mode's circumferential motion on its own scale
        sc = ax.scatter(deformed[:, 1], deformed[:, 0], c=shape[:, 2] / ut if ut > 0 else shape[:, 2], s=4,
                        linewidths=0, cmap="coolwarm", vmin=-1, vmax=1)
        if c is not None:
            p0 = nodes[c]
            d = np.array([psi[1], psi[2]], float)  # (axial, radial) at the contact
            L = 0.25 * height
            ax.annotate(
                "",
                xy=(p0[1] + L * d[0], p0[0] + L * d[1]),
                xytext=(p0[1], p0[0]),
                arrowprops=dict(arrowstyle="-|>", color="tab:red", lw=1.8),
            )
            ax.annotate(
                "",
                xy=(p0[1] + L * d[0], p0[0]),
                xytext=(p0[1], p0[0]),
                arrowprops=dict(arrowstyle="-|>", color="tab:purple", lw=1.0),
            )
            ax.annotate(
                "",
                xy=(p0[1], p0[0] + L * d[1]),
                xytext=(p0[1], p0[0]),
                arrowprops=dict(arrowstyle="-|>", color="tab:purple", lw=1.0),
            )
            ax.plot(p0[1], p0[0], "o", color="tab:red", ms=5)
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_title(f"{label}  {f:.0f} Hz (n = {n})\npsi = ({psi[0]:+.2f}, {psi[1]:+.2f}, {psi[2]:+.2f})\n"
                     f"max|U_theta| / max|U| = {ut / amp if amp > 0 else 0:.2f}", fontsize=11)
        ax.set_xlabel("z [m]")
        ax.set_ylabel("r [m]")
    fig.colorbar(sc, ax=axes[0, -1], shrink=0.8, label="U_theta / max|U_theta| of the mode")
    fig.suptitle(
        "mode shapes: deformed section (grey: undeformed), colour: circumferential motion\n"
        "red arrow: contact displacement (psi2 axial, psi3 radial); purple: its components",
        fontsize=12,
    )
    return fig


def fe_vs_measured_figure(table, stats: dict | None = None) -> Figure:
    t = table.reset_index(drop=True)
    x = np.arange(len(t))
    fig, (ax0, ax1) = plt.subplots(2, 1, figsize=(10, 6.5), constrained_layout=True, sharex=True)
    ax0.plot(x, t["f_measured"], "ko", label="measured (Table 2)")
    ax0.plot(x, t["f_fe"], "s", mfc="none", color="tab:blue", label="our FE")
    ax0.plot(x, t["f_paper_fe"], "^", mfc="none", color="tab:gray", label="paper FE")
    ax0.set_ylabel("frequency [Hz]")
    ax0.legend(fontsize=8)
    ax0.grid(alpha=0.3)
    w = 0.4
    cols = ["tab:red" if not r else "tab:blue" for r in t["in_rms"]]
    bars = ax1.bar(x - w / 2, t["error_pct"], w, color=cols, label="our FE")
    for b, amb in zip(bars, t["ambiguous"]):
        if amb:
            b.set_hatch("///")
    ax1.bar(x + w / 2, t["paper_error_pct"], w, color="tab:gray", label="paper FE")
    ax1.axhline(0, color="k", lw=0.8)
    lim = np.nanmax(np.abs(t.loc[t["in_rms"].astype(bool), ["error_pct", "paper_error_pct"]].to_numpy())) * 1.15
    ax1.set_ylim(-lim, lim)
    for xi, e, keep in zip(x, t["error_pct"], t["in_rms"]):
        if not keep:
            ax1.text(xi, 0.9 * lim * np.sign(e), f"{e:+.0f} %\n(excl.)", ha="center", va="center", fontsize=7)
    ax1.set_xticks(x, t["mode"], rotation=60, fontsize=8)
    ax1.set_ylabel("error vs measured [%]")
    ttl = "FE vs measured (Table 2); hatched = classifier 'ambiguous'"
    if stats:
        ttl += f"; our FE RMS {stats['rms']:.1f} %, max {stats['max']:.1f} % (excl. (0,C))"
    ax1.set_title(ttl, fontsize=9)
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3, axis="y")
    return fig


def dfdD_figure(dfdD, sweep=None, modes=("(2,C)", "(6,R)", "(7,R)")) -> Figure:
    """df/dD per Table 2 mode (bars coloured by family) and the squeal modes over the wear sweep (right panel;
    diameter increasing to the right, so a frequency that falls as the wheel grows falls on the plot).  The squeal
    modes have one colour each in both panels (their bars outlined in it)."""
    from matplotlib.patches import Patch
    t = dfdD[dfdD["table2"]] if "table2" in dfdD else dfdD
    t = t.reset_index(drop=True)
    mode_colours = {m: c for m, c in zip(modes, ("tab:red", "tab:purple", "tab:brown", "tab:pink"))}
    ncol = 2 if sweep is not None else 1
    fig, axes = plt.subplots(1, ncol, figsize=(6.5 * ncol, 4.8), constrained_layout=True, squeeze=False)
    ax = axes[0, 0]
    x = np.arange(len(t))
    bars = ax.bar(x, t["slope_Hz_per_mm"], color=[_FAMILY_COLOURS.get(f, "0.5") for f in t["family"]])
    for bar, m in zip(bars, t["mode"]):
        if m in mode_colours:
            bar.set_edgecolor(mode_colours[m])
            bar.set_linewidth(2.5)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xticks(x, t["mode"], rotation=60, fontsize=8)
    ax.set_ylabel("df/dD [Hz/mm] (fit 916-870 mm)")
    ax.set_title("FE frequency change per mm of tread diameter", fontsize=10)
    handles = [Patch(color=c, label=f) for f, c in _FAMILY_COLOURS.items()]
    handles += [Patch(facecolor="none", edgecolor=c, lw=2.5, label=f"{m} (right panel)")
                for m, c in mode_colours.items() if m in set(t["mode"])]
    ax.legend(handles=handles, fontsize=7, title="bar colour: family; outline: squeal mode", title_fontsize=7)
    ax.grid(alpha=0.3, axis="y")
    if sweep is not None:
        ax = axes[0, 1]
        D = sweep.diameter.values * 1e3
        order = np.argsort(D)
        for m in modes:
            if m in sweep.mode.values:
                f = sweep.frequency.sel(mode=m).values
                row = dfdD[dfdD["mode"] == m]
                slope = float(row["slope_Hz_per_mm"].iloc[0]) if len(row) else np.nan
                ax.plot(D[order], f[order], "o-", ms=3, color=mode_colours.get(m), label=f"{m}: {slope:+.2f} Hz/mm")
        ax.set_xlabel("tread diameter [mm] (worn 870 -> new 916)")
        ax.set_ylabel("FE frequency [Hz]")
        ax.set_title("squeal modes (Sec. 5.1) over the wear sweep (MAC-tracked)", fontsize=10)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    return fig


def _shape_data(fe, solution, labels=SHAPE_MODES) -> dict:
    from .sweep import label_shapes

    tab = label_shapes(fe, solution)
    out = {}
    for lab in labels:
        if lab in tab:
            n, f, shape = tab[lab]
            out[lab] = (n, shape, fe.psi.sel(mode=lab).transpose("direction").values, f)
    return out


def save_all(report, out_dir, dpi: int = 100) -> list[Path]:
    """The four report figures as PNG in ``out_dir`` (mesh.png, mode_shapes.png, fe_vs_measured.png, dfdD.png)."""
    out_dir = Path(out_dir)
    mesh = report.solution.mesh
    figs = {
        "mesh.png": mesh_figure(mesh),
        "mode_shapes.png": mode_shapes_figure(mesh, _shape_data(report.fe, report.solution)),
        "fe_vs_measured.png": fe_vs_measured_figure(report.fe_vs_measured, report.stats),
        "dfdD.png": dfdD_figure(report.dfdD, report.sweep),
    }
    paths = []
    for name, fig in figs.items():
        p = out_dir / name
        fig.savefig(p, dpi=dpi)
        plt.close(fig)
        paths.append(p)
    return paths
