"""One-at-a-time sensitivity of the dominant-mode regions (paper Secs. 5.2, 5.3: the stability charts at kH = 8e8
and 6e8 N/m move the (2,C)B / (0,C) regions over creepage).

Each parameter is scaled by each factor with all others at the case's values (factor 1, the base run, is always
included), the stability chart is computed and its dominance regions (overall and within the squeal band) are
reported::

    res = case.sensitivity()                         # creepage 0.30-1.50 %, factors 0.8, 0.9, 1.1, 1.25
    res.regions                                      # tidy: parameter x factor x which x region
    res.summary                                      # parameter x factor: (2,C)B / (0,C) / (7,R)B ranges, gains
    regions, summary = res                           # unpacks too

This module holds what does not need a case: the parameter names (:class:`Parameter`), the value and the scaling of
a modal parameter of a wheel modal model (:func:`modal_value`, :func:`scale_modes`) and the one-at-a-time loop
with its tables (:func:`sensitivity`), which asks a callable for the chart of each scaled parameter.  The facade
(``workbench.case``) supplies that callable: it scales the parameter in a copy of the case (``kh`` in the contact,
``speed`` and ``wheel_load`` in the creep law and the mobility, modal parameters with :func:`scale_modes`) and
computes its stability chart.

Parameters (:data:`PARAMETERS`; the default set):

* ``kh``: the Hertzian contact stiffness;
* ``modal_mass(2,C)``, ``modal_mass(0,C)``: the modal mass of one mode (Y_ij of the mode ~ 1/m);
* ``psi1(2,C)``: the circumferential contact-point amplitude of (2,C) (its Y11 ~ psi1^2, Y31 ~ psi1 psi3);
* ``psi3(2,C)``: the radial amplitude of (2,C) (its Y33 ~ psi3^2, Y31 ~ psi1 psi3);
* ``damping``: the damping ratios of all underdamped wheel modes (scaled together; a mode critically damped
  by the paper's rule, (1,R) of Sec. 4.2, stays at 1);
* ``speed``: the rolling speed V (the creep law's g = F3/V dmu1/dlambda and the wave split n Omega).

Any ``modal_mass(LABEL)``, ``psi1(LABEL)``, ``psi2(LABEL)``, ``psi3(LABEL)``, ``damping_ratio(LABEL)`` or
``frequency(LABEL)`` of a mode of the model, and ``wheel_load``, may be asked for as well.  A mode the model does not
have is not an error: that parameter is skipped and the skip is noted (``res.notes`` and a summary row with
``note``).  The modified models are copies (the case is frozen and is never changed).

Tracked labels (summary columns, ``track``): for each label T (default ``(2,C)B``, ``(0,C)``, ``(7,R)B``)
``T start [%]``/``T end [%]`` (first and last creepage where T is the overall dominant mode; NaN if never),
``T squeal start [%]``/``T squeal end [%]`` (the same for the dominant mode within the squeal band), ``T dominates``
(T dominant anywhere, overall or in the band), ``T max loop gain`` and ``T frequency [Hz]`` (the largest loop gain
of any crossing labelled T over the sweep, dominant or not, and its frequency).  When T dominates over disjoint
creepage ranges, start/end span them all; the tidy ``regions`` frame has every run.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import pandas as pd
import xarray as xr

from ..errors import ModelError
from ..labels import parse_mode_label
from .stability import CHART_CREEPAGE, dominance_regions

__all__ = ["sensitivity", "SensitivityResult", "Parameter", "MissingMode", "modal_value", "scale_modes",
           "PARAMETERS", "DEFAULT_CREEPAGE", "DEFAULT_FACTORS", "TRACK"]

DEFAULT_CREEPAGE = CHART_CREEPAGE
DEFAULT_FACTORS = (0.8, 0.9, 1.1, 1.25)
TRACK = ("(2,C)B", "(0,C)", "(7,R)B")
PARAMETERS = ("kh", "modal_mass(2,C)", "modal_mass(0,C)", "psi1(2,C)", "psi3(2,C)", "damping", "speed")
# quantity of one mode -> (variable of the wheel modal model, direction or None, unit)
_MODE_VARS = {"modal_mass": ("modal_mass", None, "kg"), "psi1": ("psi", 1, "1"), "psi2": ("psi", 2, "1"),
              "psi3": ("psi", 3, "1"), "damping_ratio": ("damping_ratio", None, "1"),
              "frequency": ("frequency", None, "Hz")}
# quantities of the case (the facade applies kh, speed and wheel_load; "damping" scales every damping ratio)
_CASE_QUANTITIES = ("kh", "speed", "wheel_load", "damping")
_REGION_WHICH = {"overall": "dominant_mode", "squeal": "dominant_squeal_mode"}


class MissingMode(ModelError):
    """The parameter's mode is not in the wheel modal model (the parameter is skipped, not an error of the
    study)."""


@dataclass(frozen=True)
class Parameter:
    """One parameter of a sensitivity study, parsed from its name (module doc).

    Parameters
    ----------
    name : str
        The name as asked, e.g. ``kh`` or ``modal_mass(2,C)``.
    quantity : str
        ``kh``, ``speed``, ``wheel_load``, ``damping`` or a modal quantity (``modal_mass``, ``psi1``..``psi3``,
        ``damping_ratio``, ``frequency``).
    mode : str, optional
        The mode label of a modal quantity.
    """

    name: str
    quantity: str
    mode: str | None = None

    @classmethod
    def parse(cls, name: str) -> "Parameter":
        """The parameter of a name.

        Parameters
        ----------
        name : str
            ``kh``, ``speed``, ``wheel_load``, ``damping``, or ``QUANTITY(LABEL)`` for a modal quantity of the mode
            LABEL (``workbench.labels``), e.g. ``psi1(2,C)``.

        Returns
        -------
        Parameter
            Raises :class:`~workbench.errors.ModelError` (argument ``parameters``) for an unknown name.
        """
        text = str(name).strip()
        if text in _CASE_QUANTITIES:
            return cls(text, text)
        quantity, bracket, rest = text.partition("(")
        quantity = quantity.strip()
        if bracket and quantity in _MODE_VARS:
            try:
                return cls(text, quantity, str(parse_mode_label(bracket + rest)))
            except ValueError:
                pass
        raise ModelError("parameters", f"unknown parameter {text!r}; known: {', '.join(_CASE_QUANTITIES)}, or "
                                       f"{', '.join(k + '(LABEL)' for k in _MODE_VARS)} for a mode LABEL such as "
                                       "(2,C)")

    @property
    def modal(self) -> bool:
        """True for a parameter of the wheel modal model (a modal quantity or ``damping``)."""
        return self.mode is not None or self.quantity == "damping"


def _mode_index(modes: xr.Dataset, label: str) -> int:
    labels = [str(x) for x in modes["mode"].values]
    if label not in labels:
        raise MissingMode("parameters", f"no mode {label} in the wheel modal model ({', '.join(labels)})")
    return labels.index(label)


def modal_value(modes: xr.Dataset, parameter: Parameter) -> tuple[float, str]:
    """The value of a parameter of the wheel modal model.

    Parameters
    ----------
    modes : xarray.Dataset
        The wheel modal model (``load_wheel_modes`` schema).
    parameter : Parameter
        A modal parameter (:attr:`Parameter.modal`).

    Returns
    -------
    tuple
        (value, unit): SI value and its unit; ``damping`` gives the mean damping ratio of the underdamped modes.  Raises
        :class:`MissingMode` when the mode is not in the model.
    """
    if parameter.quantity == "damping":
        zeta = np.asarray(modes["damping_ratio"].values, dtype=float)
        return float(np.mean(zeta[_underdamped(zeta)])), "1 (mean of the underdamped modes)"
    var, direction, unit = _MODE_VARS[parameter.quantity]
    k = _mode_index(modes, parameter.mode)
    values = modes[var].values
    value = values[k, list(modes["direction"].values).index(direction)] if direction else values[k]
    return float(value), unit


def _underdamped(zeta: np.ndarray) -> np.ndarray:
    """The modes that ``damping`` scales: damping ratio below 1.  A mode at critical damping (zeta = 1) is one the
    paper's Sec. 4.2 rule switches off ((1,R)); scaling would make it overdamped, so it stays at 1."""
    return zeta < 1.0


def scale_modes(modes: xr.Dataset, parameter: Parameter, factor: float) -> xr.Dataset:
    """A copy of a wheel modal model with one modal parameter multiplied by a factor.

    Parameters
    ----------
    modes : xarray.Dataset
        The wheel modal model (unchanged).
    parameter : Parameter
        A modal parameter (:attr:`Parameter.modal`); ``damping`` scales every damping ratio below 1
        (critically damped modes stay at 1).
    factor : float
        The factor [1].

    Returns
    -------
    xarray.Dataset
        The modified copy (attrs ``sensitivity`` says what was scaled).
    """
    factor = float(factor)
    modes = modes.copy(deep=True)
    if parameter.quantity == "damping":
        zeta = np.asarray(modes["damping_ratio"].values, dtype=float)
        scaled = _underdamped(zeta)
        new = np.where(scaled, zeta * factor, zeta)
        if np.any(new[scaled] > 1.0):
            worst = np.flatnonzero(scaled & (new > 1.0))[0]
            raise ModelError("factors", f"damping x {factor:g} gives mode {modes['mode'].values[worst]} a damping "
                                        f"ratio of {new[worst]:.3g}, above 1 (critical damping)")
        modes["damping_ratio"] = modes["damping_ratio"].copy(data=new)
        kept = [str(m) for m in modes["mode"].values[~scaled]]
        modes.attrs["sensitivity"] = f"damping ratios of the underdamped modes x {factor:g}" + (
            f" ({', '.join(kept)} critically damped by rule, kept at 1)" if kept else "")
        return modes
    var, direction, _ = _MODE_VARS[parameter.quantity]
    k = _mode_index(modes, parameter.mode)
    da = modes[var]
    data = np.array(da.values, dtype=float, copy=True)
    if direction:
        data[k, list(modes["direction"].values).index(direction)] *= factor
    else:
        data[k] *= factor
    modes[var] = da.copy(data=data)
    modes.attrs["sensitivity"] = f"{parameter.quantity} of {parameter.mode} x {factor:g}"
    return modes


@dataclass(frozen=True)
class SensitivityResult:
    """The tables of a one-at-a-time sensitivity study (module doc).

    Parameters
    ----------
    regions : pandas.DataFrame
        Tidy: parameter, factor, value, unit, which, and the columns of
        :func:`~workbench.squeal.stability.dominance_regions`.
    summary : pandas.DataFrame
        One row per parameter x factor (module doc).
    notes : list
        Skipped parameters.
    charts : dict
        The stability charts keyed by (parameter, factor) (the base chart is shared by every parameter's
        factor 1).
    """

    regions: pd.DataFrame
    summary: pd.DataFrame
    notes: list = field(default_factory=list)
    charts: dict = field(default_factory=dict, repr=False)

    def __iter__(self):
        return iter((self.regions, self.summary))


def _regions(chart) -> pd.DataFrame:
    parts = []
    for which, var in _REGION_WHICH.items():
        r = dominance_regions(chart, var)
        r.insert(0, "which", which)
        parts.append(r)
    return pd.concat(parts, ignore_index=True)


def _compact(r: pd.DataFrame) -> str:
    return " | ".join(f"{m} {a:.3f}-{b:.3f}" for a, b, m in zip(r["start [%]"], r["end [%]"], r["mode"]))


def _summary_row(chart, regions: pd.DataFrame, track) -> dict:
    row = {"regions": _compact(regions[regions.which == "overall"]),
           "squeal regions": _compact(regions[regions.which == "squeal"])}
    labels = chart["label"].values.astype(str)
    gains = chart["loop_gain"].values
    freqs = chart["frequency"].values
    for t in track:
        dominates = False
        for which, tag in (("overall", ""), ("squeal", " squeal")):
            r = regions[(regions.which == which) & (regions["mode"] == t)]
            row[f"{t}{tag} start [%]"] = float(r["start [%]"].min()) if len(r) else np.nan
            row[f"{t}{tag} end [%]"] = float(r["end [%]"].max()) if len(r) else np.nan
            dominates |= bool(len(r))
        row[f"{t} dominates"] = dominates
        sel = labels == t
        if sel.any():
            j = int(np.argmax(np.where(sel, gains, -np.inf)))
            row[f"{t} max loop gain"], row[f"{t} frequency [Hz]"] = float(gains[j]), float(freqs[j])
        else:
            row[f"{t} max loop gain"], row[f"{t} frequency [Hz]"] = np.nan, np.nan
    return row


def sensitivity(chart: Callable[[Parameter | None, float], xr.Dataset],
                value: Callable[[Parameter], tuple[float, str]], parameters=None, factors=DEFAULT_FACTORS,
                track=TRACK, progress: Callable | None = None) -> SensitivityResult:
    """Dominance regions with each parameter scaled by each factor in turn, one at a time (factor 1, the base
    run, is added).

    Parameters
    ----------
    chart : callable
        ``chart(parameter, factor)``: the stability chart with ``parameter`` scaled by ``factor``;
        ``chart(None, 1.0)`` is the base chart.
    value : callable
        ``value(parameter)``: the base value and unit of a parameter; raises :class:`MissingMode` to skip it.
    parameters : str or sequence of str, optional
        Parameter names (:class:`Parameter`); default :data:`PARAMETERS`.
    factors : sequence of float
        Positive factors [1].
    track : sequence of str
        Labels tracked in the summary columns (module doc).
    progress : callable, optional
        ``progress(done, total, text)`` after every chart.

    Returns
    -------
    SensitivityResult
        Regions, summary, notes and charts (module doc).
    """
    fac = np.atleast_1d(np.asarray(factors, dtype=float))
    if fac.ndim != 1 or fac.size == 0 or not np.all(np.isfinite(fac) & (fac > 0)):
        raise ModelError("factors", f"a non-empty list of positive finite factors, got {factors!r}")
    fac = np.unique(np.append(fac, 1.0))
    names = list(PARAMETERS if parameters is None else ([parameters] if isinstance(parameters, str)
                                                        else parameters))
    if not names:
        raise ModelError("parameters", "no parameter to vary")
    specs = [Parameter.parse(n) for n in names]      # unknown names fail before any computation
    if len(set(names)) != len(names):
        raise ModelError("parameters", f"a parameter is repeated: {names}")
    track = tuple(track)

    plan, notes = [], []
    for p in specs:
        try:
            base, unit = value(p)
        except MissingMode as why:
            notes.append(f"{p.name}: skipped, {str(why).split(': ', 1)[1]}")
            continue
        plan.append((p, base, unit))
    total = 1 + sum(int(np.sum(fac != 1.0)) for _ in plan)
    done = 0

    def tick(text):
        nonlocal done
        done += 1
        if progress is not None:
            progress(done, total, text)

    base_chart = chart(None, 1.0)
    base_regions = _regions(base_chart)
    tick("base")
    region_parts, rows, charts = [], [], {}
    for p, base, unit in plan:
        for f in fac:
            if f == 1.0:
                ch, regions = base_chart, base_regions
            else:
                ch = chart(p, float(f))
                regions = _regions(ch)
                tick(f"{p.name} x {f:g}")
            charts[(p.name, float(f))] = ch
            head = {"parameter": p.name, "factor": float(f), "value": base * f, "unit": unit}
            r = regions.copy()
            for k, (col, v) in enumerate(head.items()):
                r.insert(k, col, v)
            region_parts.append(r)
            rows.append({**head, **_summary_row(ch, regions, track), "note": ""})
    for note in notes:
        rows.append({"parameter": note.split(":", 1)[0], "factor": np.nan, "value": np.nan, "unit": "",
                     "note": note.split(": ", 1)[1]})
    columns = ["parameter", "factor", "value", "unit", "which", "start [%]", "end [%]", "mode", "creepages",
               "max_loop_gain", "frequency [Hz]"]
    regions = (pd.concat(region_parts, ignore_index=True) if region_parts else pd.DataFrame(columns=columns))
    summary = pd.DataFrame(rows)
    if not rows:
        summary = pd.DataFrame(columns=["parameter", "factor", "value", "unit", "note"])
    else:
        summary = summary[[c for c in summary.columns if c != "note"] + ["note"]]
    return SensitivityResult(regions=regions, summary=summary, notes=notes, charts=charts)
