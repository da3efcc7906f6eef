"""Stability charts (paper Secs. 5.2, 5.3, Figs. 10, 14, 15): every Nyquist instability over a creepage sweep, the
dominant (largest loop gain) mode per creepage and the creepage ranges where each mode dominates.

::

    chart = stability_chart(mobility, creep, np.arange(0.003, 0.015, 5e-5))     # creepage as a fraction
    dominance_regions(chart)                   # contiguous creepage ranges [%] per dominant mode
    write_chart(chart, "out/")                 # chart.nc, instabilities.csv, regions.csv

(The facade, ``workbench.case``, calls it with a case's mobility operator and creep law and adds the case's
summary to the attrs.)  Dataset schema (docs/architecture.md, "stability chart"): dims ``creepage`` and
``instability``.

* along ``instability`` (one row per crossing, :func:`workbench.squeal.nyquist.find_crossings`):
  ``crossing_creepage`` [-] (the creepage of the crossing; the name ``creepage`` is the dimension),
  ``creepage_index``, ``frequency`` [Hz], ``loop_gain`` [-] (Re H at the crossing), complex ``term1..3``,
  ``direction``, ``mode``, ``wave``, ``label`` (``(2,C)B``), ``share``, ``kind``, ``feature_frequency`` [Hz];
* along ``creepage``: ``dominant_mode`` (label of the largest loop gain, wave included, or ``"stable"``),
  ``max_loop_gain`` (NaN when stable), ``dominant_frequency`` [Hz], ``dominant_squeal_mode``,
  ``max_squeal_loop_gain``, ``dominant_squeal_frequency`` (the same within ``squeal_band``), ``n_instabilities``,
  ``mu1`` [-], ``gradient`` [-] (d mu1/d lambda), ``g`` [N s/m];
* attrs: ``method``, ``f_max``, ``squeal_band``, any ``attrs`` given (the facade's case summary, ``case_*``), the
  adhesion optimum (``optimum_creepage``, ``optimum_mu1``) and the steepest falling gradient, when the law has
  them.

The squeal band: the paper calls the (0,C) instability at 111.3 Hz "not relevant to squeal" (rail corrugation or
wheel polygonisation, Sec. 5.2) while its squeal modes lie at 3.9-4.7 kHz.  ``squeal_band`` defaults to
500-6000 Hz: above the n = 0/1 modes and the (2,0) doublet of a 0.9 m wheel and up to the analysed range; it is a
choice of ours (the paper does not give a band), so both the overall and the in-band dominant modes are reported.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from ..errors import ModelError
from ..io.csv_safe import write_csv
from ..io.netcdf import write_dataset
from ..labels import STABLE
from ..physics.creep import CreepLaw
from . import nyquist
from .features import feature_grid
from .system import MobilityOperator

__all__ = ["stability_chart", "dominance_regions", "instabilities_table", "write_chart", "STABLE",
           "SQUEAL_BAND", "CHART_CREEPAGE"]

#: The default squeal band [Hz] of the in-band dominant mode (module doc; our choice, not the paper's).
SQUEAL_BAND = (500.0, 6000.0)
#: The creepage sweep [1] (fraction) of the charts like the paper's Figs. 10 and 15: 0.30-1.50 % in 0.005 % steps.
CHART_CREEPAGE = np.round(np.arange(0.30, 1.50 + 1e-9, 0.005), 4) / 100.0
_INSTABILITY_VARS = {
    "frequency": ("Hz", "frequency of the crossing (Im H = 0, Re H > 1)"),
    "loop_gain": ("1", "loop gain Re H at the crossing"),
    "term1": ("1", "Term 1 at the crossing: falling friction, longitudinal dynamics"),
    "term2": ("1", "Term 2 at the crossing: falling friction, cross-coupling"),
    "term3": ("1", "Term 3 at the crossing: mode coupling"),
    "direction": ("1", "+1: Im H from - to + with frequency (counter-clockwise about +1), -1: clockwise"),
    "mode": ("", "wheel mode the crossing is attributed to"),
    "wave": ("", "travelling wave: backward, forward or standing"),
    "label": ("", "mode and wave, e.g. (2,C)B"),
    "share": ("1", "share of the attributed mode/wave in the summed first-order contributions to H"),
    "kind": ("", "nearest feature: wave resonance or contact-coupled resonance (minimum of |Y33|)"),
    "feature_frequency": ("Hz", "frequency of the nearest feature"),
}


def _dominant(table: pd.DataFrame, n: int, band=None):
    """Per creepage index: label, loop gain, frequency of the largest loop gain (within band if given)."""
    label = np.full(n, STABLE, dtype=object)
    gain, freq = np.full(n, np.nan), np.full(n, np.nan)
    t = table
    if band is not None:
        t = t[(t.frequency >= band[0]) & (t.frequency <= band[1])]
    if len(t):
        best = t.loc[t.groupby("creepage_index").loop_gain.idxmax()]
        idx = best.creepage_index.values
        label[idx], gain[idx], freq[idx] = best.label.values, best.loop_gain.values, best.frequency.values
    return label.astype(str), gain, freq


def stability_chart(mobility: MobilityOperator, creep: CreepLaw, creepage, method: str = "refined",
                    f_max: float = 6000.0, squeal_band=SQUEAL_BAND, progress=None, attrs=None,
                    **options) -> xr.Dataset:
    """The stability chart over a creepage sweep: every Nyquist crossing right of +1 from 0 to ``f_max``, the
    dominant mode per creepage (overall and within the squeal band).

    Parameters
    ----------
    mobility : MobilityOperator
        The contact.
    creep : CreepLaw
        The creep law.
    creepage : array_like
        Distinct creepages [1] (fraction), 1-D.
    method : str
        ``refined`` or ``dense`` (:func:`workbench.squeal.nyquist.find_crossings`).
    f_max : float
        Highest frequency [Hz].
    squeal_band : tuple of float
        (low, high) [Hz] of the in-band dominant mode.
    progress : callable, optional
        ``progress(done, total)`` called per block of creepages (the refined grid is built once and shared).
    attrs : mapping, optional
        Extra attributes of the chart (e.g. the case summary), written after the method's.
    **options
        Passed on to :func:`workbench.squeal.nyquist.find_crossings`.

    Returns
    -------
    xarray.Dataset
        The chart of the module doc.
    """
    lam = np.atleast_1d(np.asarray(creepage, dtype=float))
    if lam.ndim != 1 or lam.size == 0:
        raise ModelError("creepage", "a non-empty 1-D array of creepages (fraction)")
    lo_band, hi_band = (float(x) for x in squeal_band)
    if not lo_band < hi_band:
        raise ModelError("squeal_band", f"(low, high) with low < high, got {squeal_band!r}")
    if np.unique(lam).size != lam.size:
        raise ModelError("creepage", "the creepages must be distinct")
    if method == "refined" and "grid" not in options:
        options["grid"] = feature_grid(mobility, f_max, base_step=options.get("base_step", 2.0))
    block = lam.size if progress is None else max(1, int(np.ceil(lam.size / 10)))
    parts = []
    for s in range(0, lam.size, block):
        part = nyquist.find_crossings(mobility, creep, lam[s:s + block], method=method, f_max=f_max, **options)
        index = {v: s + k for k, v in enumerate(lam[s:s + block])}
        part.insert(1, "creepage_index", np.array([index[v] for v in part.creepage.values], dtype=int))
        parts.append(part)
        if progress is not None:
            progress(min(s + block, lam.size), lam.size)
    table = pd.concat(parts, ignore_index=True) if len(parts) > 1 else parts[0]
    table["creepage_index"] = table["creepage_index"].astype(int)
    return _assemble(creep, lam, table, method, f_max, (lo_band, hi_band), attrs or {})


def _assemble(law, lam, table, method, f_max, band, extra) -> xr.Dataset:
    n = lam.size
    dom, dom_gain, dom_f = _dominant(table, n)
    sq, sq_gain, sq_f = _dominant(table, n, band)
    counts = np.bincount(table.creepage_index.values, minlength=n) if len(table) else np.zeros(n, int)
    data = {
        "dominant_mode": ("creepage", dom, {"long_name": "mode and wave with the largest loop gain (or stable)"}),
        "max_loop_gain": ("creepage", dom_gain, {"units": "1", "long_name": "largest loop gain (NaN: stable)"}),
        "dominant_frequency": ("creepage", dom_f, {"units": "Hz", "long_name": "frequency of the largest loop "
                                                                              "gain"}),
        "dominant_squeal_mode": ("creepage", sq, {"long_name": f"largest loop gain within {band[0]:g}-"
                                                               f"{band[1]:g} Hz (or stable)"}),
        "max_squeal_loop_gain": ("creepage", sq_gain, {"units": "1", "long_name": "largest loop gain in the "
                                                                                  "squeal band"}),
        "dominant_squeal_frequency": ("creepage", sq_f, {"units": "Hz", "long_name": "frequency of the largest "
                                                                                    "loop gain in the squeal band"}),
        "n_instabilities": ("creepage", counts, {"units": "1", "long_name": "number of crossings right of +1"}),
        "mu1": ("creepage", np.broadcast_to(law.mu1(lam), lam.shape).copy(),
                {"units": "1", "long_name": "adhesion coefficient mu1(lambda)"}),
        "gradient": ("creepage", np.broadcast_to(law.gradient(lam), lam.shape).copy(),
                     {"units": "1", "long_name": "adhesion curve gradient d mu1/d lambda"}),
        "g": ("creepage", np.broadcast_to(law.g(lam), lam.shape).copy(),
              {"units": "N s/m", "long_name": "F3/V d mu1/d lambda"}),
        "crossing_creepage": ("instability", table.creepage.values.astype(float),
                              {"units": "1", "long_name": "creepage of the crossing (fraction)"}),
        "creepage_index": ("instability", table.creepage_index.values.astype(int),
                           {"long_name": "index of the crossing's creepage along dim creepage"}),
    }
    for name, (units, long_name) in _INSTABILITY_VARS.items():
        values = table[name].values
        if name in ("mode", "wave", "label", "kind"):
            values = values.astype(str)
        elif name == "direction":
            values = values.astype(int)
        elif name.startswith("term"):
            values = values.astype(complex)
        else:
            values = values.astype(float)
        attrs = {"long_name": long_name, **({"units": units} if units else {})}
        data[name] = ("instability", values, attrs)
    ds = xr.Dataset(data, coords={
        "creepage": ("creepage", lam, {"units": "1", "long_name": "longitudinal creepage (fraction)"}),
        "instability": ("instability", np.arange(len(table)))})
    attrs = {"title": "stability chart (Nyquist crossings right of +1, paper Secs. 5.2-5.3)", "method": method,
             "f_max": float(f_max), "squeal_band": np.asarray(band, float),
             "squeal_band_note": "the (0,C) instability at ~111 Hz is corrugation/polygonisation, not squeal "
                                 "(paper Sec. 5.2); the band is our choice",
             "convention": "workbench.physics.wheel; creepage a fraction, positive when the wheel brakes"}
    attrs.update(extra)
    for name, fun in (("optimum", law.optimum), ("steepest", law.steepest_falling_gradient)):
        try:
            x, y = fun()
        except ModelError:
            continue
        attrs.update({f"{name}_creepage": float(x), ("optimum_mu1" if name == "optimum" else "steepest_gradient"):
                      float(y)})
    ds.attrs.update(attrs)
    return ds


def instabilities_table(chart: xr.Dataset) -> pd.DataFrame:
    """The crossings of a chart as a table.

    Parameters
    ----------
    chart : xarray.Dataset
        A :func:`stability_chart`.

    Returns
    -------
    pandas.DataFrame
        One row per crossing; column ``creepage`` is the fraction, ``creepage [%]`` is added.
    """
    names = ["crossing_creepage", "creepage_index", *_INSTABILITY_VARS]
    df = pd.DataFrame({k: chart[k].values for k in names}).rename(columns={"crossing_creepage": "creepage"})
    df.insert(1, "creepage [%]", df.creepage * 100.0)
    return df


def dominance_regions(chart: xr.Dataset, which: str = "dominant_mode") -> pd.DataFrame:
    """Contiguous creepage ranges (in creepage order) over which one mode dominates.

    Parameters
    ----------
    chart : xarray.Dataset
        A :func:`stability_chart` (or any dataset with the per-creepage variables).
    which : str
        ``dominant_mode`` (overall) or ``dominant_squeal_mode`` (within the chart's squeal band).

    Returns
    -------
    pandas.DataFrame
        Columns ``start [%]``, ``end [%]`` (first and last creepage of the run), ``mode`` (label or "stable"),
        ``creepages`` (points in the run), ``max_loop_gain`` and ``frequency [Hz]`` (of the largest loop gain of
        the run).  Percent units in a table meant for reading and CSV.
    """
    gains = {"dominant_mode": ("max_loop_gain", "dominant_frequency"),
             "dominant_squeal_mode": ("max_squeal_loop_gain", "dominant_squeal_frequency")}
    if which not in gains:
        raise ModelError("which", f"one of {sorted(gains)}, got {which!r}")
    order = np.argsort(chart["creepage"].values, kind="stable")
    lam = chart["creepage"].values[order] * 100.0
    mode = chart[which].values[order].astype(str)
    gain = chart[gains[which][0]].values[order]
    freq = chart[gains[which][1]].values[order]
    rows = []
    start = 0
    for k in range(1, lam.size + 1):
        if k == lam.size or mode[k] != mode[start]:
            g = gain[start:k]
            if np.all(np.isnan(g)):
                gmax, fmax = np.nan, np.nan
            else:
                j = start + int(np.nanargmax(g))
                gmax, fmax = gain[j], freq[j]
            rows.append((lam[start], lam[k - 1], mode[start], k - start, gmax, fmax))
            start = k
    return pd.DataFrame(rows, columns=["start [%]", "end [%]", "mode", "creepages", "max_loop_gain",
                                       "frequency [Hz]"])


def write_chart(chart: xr.Dataset, out, which: str = "dominant_mode") -> dict[str, Path]:
    """Write a chart as ``chart.nc`` (netCDF, complex split; workbench.io.netcdf), ``instabilities.csv`` (complex
    terms as ``termk_real``/``termk_imag``) and ``regions.csv``.

    Parameters
    ----------
    chart : xarray.Dataset
        A :func:`stability_chart`.
    out : str or Path
        Directory (created if missing).
    which : str
        The dominant mode of ``regions.csv`` (:func:`dominance_regions`).

    Returns
    -------
    dict
        ``chart``, ``instabilities``, ``regions`` -> Path.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = {"chart": out / "chart.nc", "instabilities": out / "instabilities.csv", "regions": out / "regions.csv"}
    write_dataset(chart, paths["chart"])
    table = instabilities_table(chart)
    for t in ("term1", "term2", "term3"):
        k = table.columns.get_loc(t)
        table.insert(k, f"{t}_real", table[t].values.real)
        table.insert(k + 1, f"{t}_imag", table[t].values.imag)
        table = table.drop(columns=t)
    table = table.rename(columns={"frequency": "frequency [Hz]", "feature_frequency": "feature_frequency [Hz]"})
    write_csv(table, paths["instabilities"], float_format="%.10g")         # text escaped (io.csv_safe)
    write_csv(dominance_regions(chart, which), paths["regions"], float_format="%.10g")
    return paths
