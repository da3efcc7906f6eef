"""Figures of a calibration: the dominant mode over (diameter, wheel load) at the calibrated parameters with the
events on top, the posterior pairs, observed vs predicted mode shares per diameter and load bin, the Sobol indices.

Each function takes a :class:`~.calibrated.CalibrationResult` and returns a matplotlib figure; the mode map runs
the model on a (diameter, load) grid through a small run bank (:func:`mode_map`), the others only plot.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..labels import STABLE

__all__ = ["mode_map", "plot_mode_map", "plot_posterior_pairs", "plot_shares", "plot_sobol", "calibration_figures"]

_COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#bcbd22"]


def mode_map(res, diameters=None, loads=None, n_samples: int = 16, scheduler="threads", theta=None):
    """Most probable mode on a (diameter, wheel load) grid at the calibrated hyperparameters.

    Parameters
    ----------
    res : CalibrationResult
        The calibration (its uncertainty model and posterior median).
    diameters : array_like, optional
        Diameters [m] (default 870-916 mm, 12 points).
    loads : array_like, optional
        Wheel loads [N] (default 12-30 kN, 10 points).
    n_samples : int
        Input samples per grid point.
    scheduler : str
        Dask scheduler of the run bank.
    theta : array_like, optional
        Hyperparameters (default the calibrated posterior median).

    Returns
    -------
    tuple
        (diameters [m], loads [N], modes, (nD, nQ) index of the most probable mode, (nD, nQ) its probability).
    """
    from .runbank import build_run_bank, predictive
    D = np.linspace(0.870, 0.916, 12) if diameters is None else np.asarray(diameters, float)
    Q = np.linspace(12e3, 30e3, 10) if loads is None else np.asarray(loads, float)
    dd, qq = np.meshgrid(D, Q, indexing="ij")
    ev = xr.Dataset({"diameter": ("event", dd.ravel()), "wheel_load": ("event", qq.ravel())},
                    coords={"event": [f"grid{i}" for i in range(dd.size)]})
    bank = build_run_bank(ev, res.model, n_samples=n_samples, seed=1, scheduler=scheduler)
    p = predictive(bank, res.model, res.theta if theta is None else theta, given_squeal=True)
    k = p.probability.argmax(axis=1)
    return D, Q, bank.modes, k.reshape(dd.shape), p.probability.max(axis=1).reshape(dd.shape)


def plot_mode_map(res, grids=None, title: str = ""):
    """The dominant mode over (diameter, wheel load) with the events (markers by assigned mode) on top: at the
    calibrated parameters, and the same with the unobserved FE modes in every event's model (``p_unobserved`` = 1),
    which shows where (6,R)#2 takes over from (2,C).

    Parameters
    ----------
    res : CalibrationResult
        The calibration.
    grids : sequence of tuple, optional
        :func:`mode_map` outputs of the panels (computed if None).
    title : str
        Title suffix.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    if grids is None:
        t1 = np.array(res.theta, float)
        t1[res.model.index("p_unobserved")] = 1.0
        grids = (mode_map(res), mode_map(res, theta=t1))
    names = ("calibrated parameters", "calibrated, unobserved FE modes in the model")
    modes = grids[0][2]
    used = sorted(set().union(*[set(g[3].ravel()) for g in grids]))
    colour = {u: ("#dddddd" if modes[u] == STABLE else _COLORS[i % len(_COLORS)]) for i, u in enumerate(used)}
    fig, axes = plt.subplots(1, len(grids), figsize=(6.2 * len(grids), 5), sharey=True)
    axes = np.atleast_1d(axes)
    markers = "ox^vsD*"
    for ax, (D, Q, _, k, pmax), name in zip(axes, grids, names):
        rgb = np.array([[matplotlib_rgb(colour[v]) for v in row] for row in k])
        ax.imshow(np.transpose(rgb, (1, 0, 2)), origin="lower", aspect="auto", alpha=0.6,
                  extent=(1e3 * D[0], 1e3 * D[-1], 1e-3 * Q[0], 1e-3 * Q[-1]))
        for j, m in enumerate(sorted(set(res.observed))):
            sel = np.asarray(res.observed) == m
            ax.plot(1e3 * res.bank.diameter[sel], 1e-3 * res.bank.wheel_load[sel], markers[j % len(markers)],
                    mfc="none", color="k", ms=4, label=f"event: {m}")
        ax.set_xlabel("wheel diameter [mm]")
        ax.set_title(name, fontsize=9)
    for u in used:
        axes[-1].plot([], [], "s", color=colour[u], label=f"model: {modes[u]}")
    axes[0].set_ylabel("wheel load [kN]")
    axes[-1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1))
    fig.suptitle(f"most probable squeal mode (given squeal; 16 input samples per grid point){title}", fontsize=10)
    fig.tight_layout()
    return fig


def matplotlib_rgb(colour) -> tuple:
    """An RGB triple of a matplotlib colour.

    Parameters
    ----------
    colour : str
        Any matplotlib colour.

    Returns
    -------
    tuple of float
    """
    from matplotlib.colors import to_rgb
    return to_rgb(colour)


def plot_posterior_pairs(res, title: str = ""):
    """Pairs plot of the posterior draws (marginal histograms on the diagonal).

    Parameters
    ----------
    res : CalibrationResult
        The calibration.
    title : str
        Title suffix.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    X = res.draws
    names = res.model.names
    k = len(names)
    fig, axes = plt.subplots(k, k, figsize=(1.6 * k, 1.6 * k))
    b = res.model.bounds
    for i in range(k):
        for j in range(k):
            ax = axes[i, j]
            if i == j:
                ax.hist(X[:, i], bins=30, range=tuple(b[i]), color="0.4")
            elif i > j:
                ax.plot(X[:, j], X[:, i], ".", ms=1, alpha=0.3, color="C0")
                ax.set_xlim(b[j])
                ax.set_ylim(b[i])
            else:
                ax.axis("off")
            ax.tick_params(labelsize=5)
            if i == k - 1:
                ax.set_xlabel(names[j], fontsize=6)
            if j == 0 and i > 0:
                ax.set_ylabel(names[i], fontsize=6)
    fig.suptitle(f"posterior of the hyperparameters ({res.method}){title}", fontsize=9)
    fig.tight_layout()
    return fig


def _wilson(k, n, z=1.96):
    if n == 0:
        return np.nan, np.nan
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return c - h, c + h


def plot_shares(res, title: str = "", n_bins: int = 4):
    """Observed vs predicted (held-out) mode shares per diameter bin and per load bin, with intervals.

    Observed: share with its Wilson 95 % interval; predicted: mean held-out probability with +- 1.96 x the root
    of the summed per-event variances (sampling error and Bernoulli spread) over the bin.

    Parameters
    ----------
    res : CalibrationResult
        The calibration.
    title : str
        Title suffix.
    n_bins : int
        Quantile bins per covariate.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    from .calibration import class_matrix
    P = class_matrix(res.held_out, res.classes)
    obs = np.asarray(res.observed)
    modes = [c for c in res.classes if (obs == c).any()]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, (x, label, scale) in zip(axes, ((res.bank.diameter, "diameter [mm]", 1e3),
                                            (res.bank.wheel_load, "wheel load [kN]", 1e-3))):
        edges = np.unique(np.quantile(x, np.linspace(0, 1, n_bins + 1)))
        nb = max(1, edges.size - 1)
        b = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, nb - 1)
        keep = [i for i in range(nb) if (b == i).any()]
        centres = np.array([scale * x[b == i].mean() for i in keep])
        width = 0.8 * np.min(np.diff(centres)) / max(1, len(modes)) if len(keep) > 1 else 0.1 * max(1, centres[0])
        for j, m in enumerate(modes):
            k = list(res.classes).index(m)
            sh, lo, hi, pm, pe = [], [], [], [], []
            for i in keep:
                s = b == i
                n = int(s.sum())
                c = int((obs[s] == m).sum())
                sh.append(c / n)
                a, z = _wilson(c, n)
                lo.append(max(0.0, c / n - a))
                hi.append(max(0.0, z - c / n))
                pm.append(P[s, k].mean())
                pe.append(1.96 * np.sqrt(np.sum(P[s, k] * (1 - P[s, k]))) / n)
            off = (j - (len(modes) - 1) / 2) * width
            color = _COLORS[j % len(_COLORS)]
            ax.errorbar(centres + off, sh, yerr=[lo, hi], fmt="o", color=color, label=f"observed {m}")
            ax.errorbar(centres + off + 0.3 * width, pm, yerr=pe, fmt="s", mfc="none", color=color,
                        label=f"predicted {m}")
        ax.set_xlabel(label)
        ax.set_ylim(-0.02, 1.02)
    axes[0].set_ylabel("share of events")
    axes[1].legend(fontsize=7)
    fig.suptitle(f"observed vs held-out predicted mode shares{title}", fontsize=10)
    fig.tight_layout()
    return fig


def plot_sobol(res, title: str = ""):
    """First-order Sobol indices of the dominant-mode indicators, per input.

    Parameters
    ----------
    res : CalibrationResult
        The calibration.
    title : str
        Title suffix.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    S = res.sobol
    fig, ax = plt.subplots(figsize=(9, 4))
    if len(S):
        modes = list(dict.fromkeys(S["mode"]))
        inputs = list(dict.fromkeys(S["input"]))
        w = 0.8 / len(modes)
        for j, m in enumerate(modes):
            g = S[S["mode"] == m].set_index("input").reindex(inputs)
            ax.bar(np.arange(len(inputs)) + j * w, g["S1"].clip(lower=0), w, yerr=g["S1_conf"],
                   color=_COLORS[j % len(_COLORS)], label=m)
        ax.set_xticks(np.arange(len(inputs)) + 0.4 - w / 2)
        ax.set_xticklabels(inputs, rotation=45, ha="right", fontsize=7)
        ax.legend(fontsize=7)
    ax.set_ylabel("first-order Sobol index S1")
    ax.set_title(f"which input decides the dominant mode (RBD-FAST, calibrated inputs){title}", fontsize=10)
    fig.tight_layout()
    return fig


def calibration_figures(res, title: str = "", mode_grid=True) -> dict:
    """All figures of a calibration, by file name.

    Parameters
    ----------
    res : CalibrationResult
        The calibration.
    title : str
        Title suffix (e.g. `` [SYNTHETIC]``).
    mode_grid : bool
        Include the mode map (runs the model on a grid).

    Returns
    -------
    dict
        ``{file name: figure}``.
    """
    figs = {"posterior_pairs.png": plot_posterior_pairs(res, title), "mode_shares.png": plot_shares(res, title),
            "sobol_indices.png": plot_sobol(res, title)}
    if mode_grid:
        figs["mode_map.png"] = plot_mode_map(res, title=title)
    return figs
