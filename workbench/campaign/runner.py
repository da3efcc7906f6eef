"""Per-event model runs of a field campaign: the squeal model set up for every event, over a creepage prior.

For every event of the modelled wheel type (:func:`run_events`):

* **wheel modal model at the event's diameter** (``modal_model``):

  - ``"sweep"``: ``workbench.wheel_model.wheel_modes_at(D)`` — the FE modal model interpolated in a cached FE
    diameter sweep (0.870-0.916 m), frequencies as ``wheel_modes_at(frequencies="measured")``;
  - ``"shifted"``: the shipped 916 mm model (``workbench.case.default_wheel_modes``) with every mode's frequency
    moved along a straight line, ``f(D) = f916 + s (D - 0.916 m)``; ``s`` [Hz/m] per mode from ``slopes``
    (e.g. the campaign's per-mode regression slopes) and, for modes not given there, from the FE df/dD table
    (``workbench.wheel_model.dfdD_table``) unless ``fe_slopes=False`` (then 0: the mode stays put).  Mode shapes,
    masses and damping are kept.

  Modal models are cached per diameter rounded to ``diameter_step`` (default 0.5 mm), per process.
* **rotation** Omega = V/R from the event's radius R = D/2 and speed V (the event's ``speed`` if given and finite,
  else the paper's speed of Sec. 3.1, ``workbench.paper.get("operating.speed")``);
* **contact** from the event's wheel load Q: ``ContactParams.at_load(Q, method=load_method)`` (default "power":
  kH through the paper's two RsGeo points 13 kN -> 6e8 N/m, 24 kN -> 8e8 N/m; "hertz": Q^(1/3)); half-axes a, b
  scaled as Q^(1/3) from Table 1; the creep law gets F3 = Q and the same scaled half-axes (Polach's Eq. 8 uses
  a, b and Q; ``scale_creep_axes=False`` keeps Table 1's a, b in the creep law);
* **creepage prior**: creepage is not measured.  Default (:func:`creepage_prior`): uniform on 0.50-1.00 %, which
  spans the 0.57 % of the vehicle-dynamics simulation and the 0.93 % kinematic estimate of Sec. 3.1 (the
  kinematic value over-predicts, Sec. 3.1, so a little beyond it is enough), on 41 points with trapezoid weights.
  ``prior=(grid, weights)`` gives any other (grid as fractions, weights >= 0, normalised here).

The dominant *squeal* mode (largest loop gain in the squeal band of ``workbench.squeal``) of each event per creepage
comes from ``workbench.squeal.batch_charts`` (``method="fast"``, the default: all events as the rows of one
``ChartBatch``, the batched kernel of ``workbench.squeal.kernel``; the modal model at each diameter from
``workbench.wheel_model.sweep_modes``, the same numbers as ``wheel_modes_at``).  ``method="refined"`` (alias
``"reference"``) or ``"dense"`` runs the per-event path instead: one ``SquealCase.stability_chart`` per event.
Result per event:

* ``probability`` (event, mode): the prior weight of the creepages at which a mode dominates (travelling-wave
  suffix dropped, ``(2,C)B`` -> ``(2,C)``), with ``"stable"`` for creepages without an in-band instability; rows
  sum to 1;
* ``predicted_mode``: the most probable entry (``"stable"`` possible), ``predicted_squeal_mode``: the most
  probable unstable mode (``""`` if none);
* ``predicted_frequency`` [Hz]: prior-weighted mean of the dominant squeal frequency over the creepages where
  ``predicted_squeal_mode`` dominates (NaN if the event is stable throughout).

Parallel with dask over chunks of events (sorted by diameter): ``scheduler="threads"`` (default on the local
machine), ``"processes"``, ``"sync"``, or a distributed scheduler address (``"tcp://host:8786"``) or a
``distributed.Client``.  The fast method builds the batch in the calling process and sends each task its rows'
arrays (a worker needs neither the FE sweep nor a modal-model cache); every task limits BLAS to one thread
(``threadpoolctl``), so that process workers do not oversubscribe the cores.  A progress bar (tqdm if installed,
else a stderr line) unless ``progress=False``.
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
import pandas as pd
import xarray as xr

from .. import paper
from ..errors import ModelError
from ..labels import STABLE, base_mode
from ..squeal import SQUEAL_BAND
from .assignment import REFERENCE_DIAMETER, select_events

__all__ = ["creepage_prior", "run_events", "event_case", "event_batch", "shifted_wheel_modes", "wheel_modes_for",
           "fe_wear_slopes",
           "cache_info", "clear_cache", "base_mode", "DEFAULT_SPEED", "DEFAULT_PRIOR", "SWEEP_RANGE", "F_MAX",
           "MODAL_MODELS"]

DEFAULT_SPEED = float(paper.get("operating.speed"))        # m/s, Sec. 3.1 (60 km/h)
DEFAULT_PRIOR = (0.0050, 0.0100, 41)                       # uniform creepage prior [fraction]: low, high, points
SWEEP_RANGE = (float(paper.get("field.diameter_min")),     # m, the in-service diameters of Sec. 5.1
               float(paper.get("field.diameter_max")))     # (the FE sweep range)
F_MAX = float(paper.get("operating.frequency_max"))        # Hz, upper end of the analysed range (Sec. 4.2)
MODAL_MODELS = ("sweep", "shifted")


def creepage_prior(low: float = DEFAULT_PRIOR[0], high: float = DEFAULT_PRIOR[1], n: int = DEFAULT_PRIOR[2]):
    """Uniform creepage prior on a grid, with trapezoid weights.

    Parameters
    ----------
    low, high : float
        Creepage bounds [1] (fractions, ``0 < low <= high < 1``).
    n : int
        Grid points (n = 1: the single point, weight 1).

    Returns
    -------
    tuple of numpy.ndarray
        ``(grid, weights)``: creepages [1] and weights [1] summing to 1.
    """
    n = int(n)
    if n < 1 or not (0 < low <= high < 1) or (n > 1 and low == high):
        raise ModelError("prior", f"need 0 < low < high < 1 and n >= 1, got low={low!r}, high={high!r}, n={n!r}")
    grid = np.linspace(low, high, n)
    if n == 1:
        return grid, np.ones(1)
    w = np.full(n, 1.0)
    w[0] = w[-1] = 0.5
    return grid, w / w.sum()


def _check_prior(prior):
    if prior is None:
        return creepage_prior()
    if isinstance(prior, (int, np.integer)):
        return creepage_prior(n=int(prior))
    try:
        grid, weights = prior
    except (TypeError, ValueError):
        raise ModelError("prior", "expected (grid, weights), an int (points of the default prior) or None") from None
    grid = np.atleast_1d(np.asarray(grid, dtype=float))
    weights = np.atleast_1d(np.asarray(weights, dtype=float))
    if grid.ndim != 1 or grid.shape != weights.shape or grid.size == 0:
        raise ModelError("prior", f"grid and weights must be 1-D of the same length, got {grid.shape}, "
                                  f"{weights.shape}")
    if not (np.isfinite(grid).all() and np.isfinite(weights).all()) or (weights < 0).any() or weights.sum() <= 0:
        raise ModelError("prior", "grid and weights must be finite, weights >= 0 with a positive sum")
    if np.unique(grid).size != grid.size or (np.abs(grid) >= 1).any():
        raise ModelError("prior", "creepages must be distinct fractions inside (-1, 1)")
    return grid, weights / weights.sum()


# ------------------------------------------------------------------------------------- modal models + cache
_CACHE: dict = {}
_STATS = {"hits": 0, "misses": 0}


def cache_info() -> dict:
    """Modal-model cache of this process.

    Returns
    -------
    dict
        ``hits``, ``misses`` and ``size`` (entries).
    """
    return {**_STATS, "size": len(_CACHE)}


def clear_cache() -> None:
    """Empty this process's modal-model cache and reset its counters."""
    _CACHE.clear()
    _STATS.update(hits=0, misses=0)


def _base_modes():
    key = ("base",)
    if key not in _CACHE:
        from ..case import default_wheel_modes
        _CACHE[key] = default_wheel_modes()
    return _CACHE[key]


def fe_wear_slopes() -> dict[str, float]:
    """FE df/dD per mode from ``workbench.wheel_model.dfdD_table`` (cached per process).

    Returns
    -------
    dict
        ``{mode: df/dD [Hz/m]}``, without (0,C) (the model's (0,C) is the wheelset torsion, not shifted).
    """
    key = ("fe_slopes",)
    if key not in _CACHE:
        from ..wheel_model import dfdD_table
        _CACHE[key] = slopes_from_table(dfdD_table())
    return _CACHE[key]


# unit of a df/dD column, by the end of its name -> factor to Hz/m
_SLOPE_UNITS = (("hz_per_mm", 1e3), ("[hz/mm]", 1e3), ("hz_per_m", 1.0), ("[hz/m]", 1.0))


def _slope_column(df: pd.DataFrame) -> tuple[str, float]:
    for col in df.columns:
        name = str(col).lower().replace(" ", "")
        if name.startswith(("slope", "df/dd", "dfdd")):
            for suffix, factor in _SLOPE_UNITS:
                if name.endswith(suffix):
                    return col, factor
    raise ModelError("dfdD_table", f"no df/dD column with a unit (Hz/m or Hz/mm) in {list(df.columns)}")


def slopes_from_table(table) -> dict[str, float]:
    """Per-mode slopes from a df/dD table.

    Parameters
    ----------
    table : Mapping, pandas.Series, pandas.DataFrame or xarray.Dataset
        ``{mode: df/dD [Hz/m]}``, or a table with a ``mode`` column and a df/dD column whose name carries its unit
        (``slope_Hz_per_mm``, ``slope [Hz/m]``, ...).

    Returns
    -------
    dict
        ``{mode: df/dD [Hz/m]}`` of the finite slopes, (0,C) left out (the FE mode is the clamped wheel's, the
        model's (0,C) is the wheelset torsion, which is not shifted).
    """
    if isinstance(table, (Mapping, pd.Series)):
        return {str(k): float(v) for k, v in table.items()}
    if isinstance(table, xr.Dataset):
        table = table.to_dataframe().reset_index()
    if not isinstance(table, pd.DataFrame):
        raise ModelError("dfdD_table", f"unsupported type {type(table).__name__}")
    df = table.reset_index() if "mode" not in table.columns else table
    if "mode" not in df.columns:
        raise ModelError("dfdD_table", f"cannot find 'mode' in {list(df.columns)}")
    col, factor = _slope_column(df)
    return {str(m): float(v) * factor for m, v in zip(df["mode"], df[col])
            if np.isfinite(float(v)) and str(m) != "(0,C)"}


def shifted_wheel_modes(diameter: float, slopes: Mapping[str, float] | None = None, base: xr.Dataset | None = None,
                        fe_slopes: bool | Mapping[str, float] = True) -> xr.Dataset:
    """The 916 mm modal model with each mode moved along a straight line in diameter.

    Parameters
    ----------
    diameter : float
        Wheel diameter [m].
    slopes : Mapping or None
        ``{mode: df/dD [Hz/m]}``; modes given here move by ``s (D - 0.916 m)``.
    base : xarray.Dataset or None
        The modal model to shift (default the shipped 916 mm model).
    fe_slopes : bool or Mapping
        Slopes [Hz/m] of the modes not in ``slopes``: True for the FE df/dD table, a mapping, or False (0).

    Returns
    -------
    xarray.Dataset
        The shifted modal model, sorted by frequency, with ``slope`` [Hz/m] per mode; ``attrs``: ``diameter``,
        ``modal_model="shifted"``, ``slope_sources`` (``label: source``).
    """
    base = _base_modes() if base is None else base
    fe = fe_wear_slopes() if fe_slopes is True else ({} if fe_slopes is False else
                                                     {str(k): float(v) for k, v in fe_slopes.items()})
    s, src = _mode_slopes([str(m) for m in base["mode"].values], slopes, fe)
    ds = base.copy()
    f = np.asarray(base["frequency"].values, dtype=float) + s * (float(diameter) - REFERENCE_DIAMETER)
    if (f <= 0).any():
        raise ModelError("diameter", f"shifting to {1e3 * float(diameter):.1f} mm makes a natural frequency "
                                     "non-positive")
    ds["frequency"] = ("mode", f, dict(base["frequency"].attrs))
    ds["slope"] = ("mode", s, {"units": "Hz/m", "long_name": "frequency shift per metre of diameter"})
    ds.attrs.update(diameter=float(diameter), modal_model="shifted", slope_sources="; ".join(src))
    return ds.sortby("frequency")


def _mode_slopes(labels, given, fe) -> tuple[np.ndarray, list[str]]:
    """The slope [Hz/m] of each mode: ``given`` where finite, else the FE df/dD ``fe``, else 0; and its source."""
    given = {str(k): float(v) for k, v in (given or {}).items()}
    s = np.zeros(len(labels))
    src = []
    for k, lab in enumerate(labels):
        if lab in given and np.isfinite(given[lab]):
            s[k], how = given[lab], "given"
        elif lab in fe and np.isfinite(fe[lab]):
            s[k], how = fe[lab], "FE df/dD"
        else:
            how = "none (0)"
        src.append(f"{lab}: {how}")
    return s, src


def check_wheel_modes(wheel_modes: xr.Dataset | None, modal_model: str) -> None:
    """Refuse a modal model of one's own where it cannot be used.

    A modal model of one's own (``workbench.load_wheel_modes``: a modal fit of measured receptances, a modal test
    with masses and shapes, another FE) describes one wheel at the reference diameter (the modal test's,
    ``assignment.REFERENCE_DIAMETER``); at an event's diameter it is moved along straight lines
    (``modal_model="shifted"``). The ``"sweep"`` model is the project's FE diameter sweep and has no place for it.

    Parameters
    ----------
    wheel_modes : xarray.Dataset or None
        The modal model (None: the shipped one; nothing to check).
    modal_model : str
        ``"sweep"`` or ``"shifted"``.

    Raises
    ------
    ModelError
        A modal model given with ``modal_model="sweep"``, or not a Dataset of the ``load_wheel_modes`` schema.
    """
    if wheel_modes is None:
        return
    if not isinstance(wheel_modes, xr.Dataset):
        raise ModelError("wheel_modes", f"a load_wheel_modes Dataset, got {type(wheel_modes).__name__}")
    missing = [v for v in ("frequency", "damping_ratio", "modal_mass", "psi", "n") if v not in wheel_modes]
    if missing:
        raise ModelError("wheel_modes", f"the modal model lacks {missing} (load it with workbench.load_wheel_modes)")
    if modal_model != "shifted":
        raise ModelError("modal_model", "a modal model of one's own is moved to each event's diameter along "
                                        "straight lines: modal_model='shifted' (the 'sweep' model is the FE's "
                                        f"diameter sweep), got {modal_model!r}")


def _token(wheel_modes: xr.Dataset | None) -> str:
    """A content key of a modal model for the per-process cache ('' for the shipped one)."""
    if wheel_modes is None:
        return ""
    import hashlib
    h = hashlib.sha1()
    for v in ("frequency", "damping_ratio", "modal_mass", "psi", "n"):
        h.update(np.ascontiguousarray(wheel_modes[v].values, dtype=float).tobytes())
    h.update("|".join(str(m) for m in wheel_modes["mode"].values).encode())
    return h.hexdigest()


def _sweep_modes(diameter: float) -> xr.Dataset:
    from ..wheel_model import wheel_modes_at
    ds = wheel_modes_at(float(diameter), frequencies="measured")
    ds.attrs.update(diameter=float(diameter), modal_model="sweep")
    return ds


def wheel_modes_for(diameter: float, modal_model: str = "sweep", slopes: Mapping[str, float] | None = None,
                    fe_slopes: bool = True, diameter_step: float = 0.5e-3,
                    wheel_modes: xr.Dataset | None = None) -> xr.Dataset:
    """Wheel modal model at a diameter, cached per process.

    Parameters
    ----------
    diameter : float
        Wheel diameter [m], rounded to ``diameter_step``.
    modal_model : str
        ``"sweep"`` or ``"shifted"`` (module doc).
    slopes : Mapping or None
        ``{mode: df/dD [Hz/m]}`` for ``"shifted"``.
    fe_slopes : bool
        ``"shifted"``: FE df/dD for the modes not in ``slopes``.
    diameter_step : float
        Rounding step [m] of the cache (0: no rounding).
    wheel_modes : xarray.Dataset or None
        ``"shifted"``: the modal model to shift (a modal model of one's own at the reference diameter, see
        :func:`check_wheel_modes`); None: the shipped 916 mm model.

    Returns
    -------
    xarray.Dataset
        The modal model (``workbench.io.load_wheel_modes`` schema).
    """
    if modal_model not in MODAL_MODELS:
        raise ModelError("modal_model", f"one of {MODAL_MODELS}, got {modal_model!r}")
    check_wheel_modes(wheel_modes, modal_model)
    if not np.isfinite(diameter):
        raise ModelError("diameter", f"must be finite, got {diameter!r}")
    d = round(float(diameter) / diameter_step) * diameter_step if diameter_step else float(diameter)
    d = round(d, 7)
    skey = tuple(sorted((slopes or {}).items())) if modal_model == "shifted" else ()
    key = (modal_model, d, skey, bool(fe_slopes) if modal_model == "shifted" else None, _token(wheel_modes))
    if key in _CACHE:
        _STATS["hits"] += 1
        return _CACHE[key]
    _STATS["misses"] += 1
    ds = _sweep_modes(d) if modal_model == "sweep" else shifted_wheel_modes(d, slopes, base=wheel_modes,
                                                                           fe_slopes=fe_slopes)
    _CACHE[key] = ds
    return ds


# ------------------------------------------------------------------------------------------- one event
@dataclass(frozen=True)
class _Options:
    modal_model: str = "sweep"
    slopes: tuple = ()               # ((mode, df/dD [Hz/m]), ...)
    fe_slopes: bool = True
    load_method: str = "power"
    scale_creep_axes: bool = True
    diameter_step: float = 0.5e-3
    method: str = "fast"
    f_max: float = F_MAX
    squeal_band: tuple = SQUEAL_BAND
    wheel_modes: xr.Dataset | None = field(default=None, compare=False)   # "shifted": one's own (None: shipped)


def event_case(diameter: float, wheel_load: float, speed: float | None = None, *, base=None,
               modal_model: str = "sweep", slopes: Mapping[str, float] | None = None, fe_slopes: bool = True,
               load_method: str = "power", scale_creep_axes: bool = True, diameter_step: float = 0.5e-3,
               wheel_modes: xr.Dataset | None = None):
    """The squeal case of one event (module doc).

    Parameters
    ----------
    diameter : float
        Wheel diameter [m].
    wheel_load : float
        Wheel load [N].
    speed : float or None
        Vehicle speed [m/s] (None/NaN: ``DEFAULT_SPEED``).
    base : SquealCase or None
        The case to configure (default the paper case with the shipped modal model).
    modal_model : str
        ``"sweep"`` or ``"shifted"``.
    slopes : Mapping or None
        ``{mode: df/dD [Hz/m]}`` for ``"shifted"``.
    fe_slopes : bool
        ``"shifted"``: FE df/dD for the modes not in ``slopes``.
    load_method : str
        kH from the load: ``"power"`` (through the paper's two points) or ``"hertz"``.
    scale_creep_axes : bool
        Give the creep law the load-scaled half-axes.
    diameter_step : float
        Rounding step [m] of the modal-model cache.
    wheel_modes : xarray.Dataset or None
        ``"shifted"``: a modal model of one's own at the reference diameter (:func:`check_wheel_modes`).

    Returns
    -------
    SquealCase
        The configured case.
    """
    if not (np.isfinite(wheel_load) and wheel_load > 0):
        raise ModelError("wheel_load", f"must be finite and > 0 N, got {wheel_load!r}")
    v = DEFAULT_SPEED if speed is None or not np.isfinite(speed) else float(speed)
    if not v > 0:
        raise ModelError("speed", f"must be > 0 m/s, got {speed!r}")
    base = _base_case() if base is None else base
    modes = wheel_modes_for(diameter, modal_model, slopes, fe_slopes, diameter_step, wheel_modes)
    contact = base.contact.at_load(float(wheel_load), method=load_method)
    creep = base.creep.replace(wheel_load=float(wheel_load), speed=v)
    if scale_creep_axes:
        creep = creep.replace(a=float(contact.a), b=float(contact.b))
    return base.replace(wheel_modes=modes, diameter=float(diameter), creep=creep, contact=contact)


def _base_case():
    key = ("case",)
    if key not in _CACHE:
        from ..case import paper_case
        _CACHE[key] = paper_case(wheel_modes=_base_modes())
    return _CACHE[key]


def _run_one(diameter, wheel_load, speed, grid, weights, opt: _Options):
    case = event_case(diameter, wheel_load, speed, modal_model=opt.modal_model, slopes=dict(opt.slopes),
                      fe_slopes=opt.fe_slopes, load_method=opt.load_method, scale_creep_axes=opt.scale_creep_axes,
                      diameter_step=opt.diameter_step, wheel_modes=opt.wheel_modes)
    chart = case.stability_chart(grid, method=opt.method, f_max=opt.f_max, squeal_band=opt.squeal_band)
    labels = [base_mode(x) for x in chart["dominant_squeal_mode"].values]
    freq = np.asarray(chart["dominant_squeal_frequency"].values, dtype=float)
    gain = np.asarray(chart["max_squeal_loop_gain"].values, dtype=float)
    prob: dict[str, float] = {}
    for lab, w in zip(labels, weights):
        prob[lab] = prob.get(lab, 0.0) + float(w)
    return {"prob": prob, "labels": labels, "frequency": freq, "gain": gain,
            "kh": float(case.contact.kh), "wheel_load": float(case.creep.wheel_load), "speed": float(case.speed),
            "a": float(case.contact.a), "b": float(case.contact.b),
            "optimum_creepage": float(chart.attrs.get("optimum_creepage", np.nan))}


def _run_chunk(rows, grid, weights, opt):
    from threadpoolctl import threadpool_limits
    with threadpool_limits(limits=1):
        return [_run_one(d, q, v, grid, weights, opt) for d, q, v in rows]


# ------------------------------------------------------------------------------------------- the batched path
_METHODS = ("fast", "refined", "reference", "dense")


def _rounded(diameter, step):
    """The diameter the modal model is evaluated at (``wheel_modes_for``'s cache rounding)."""
    d = np.round(np.asarray(diameter, float) / step) * step if step else np.asarray(diameter, float)
    return np.round(d, 7)


def _modal_arrays(d, opt: "_Options"):
    """Labels, n and the (event, mode) modal arrays of the events' wheels (``wheel_modes_for`` as arrays)."""
    if opt.modal_model == "sweep":
        from ..wheel_model import sweep_modes
        sm = sweep_modes("measured")
        m = sm.at(d)
        return sm.labels, sm.n, m["frequency"], m["damping_ratio"], m["modal_mass"], m["psi"]
    base = _base_modes() if opt.wheel_modes is None else opt.wheel_modes
    labels = tuple(str(x) for x in base["mode"].values)
    s, _ = _mode_slopes(labels, dict(opt.slopes), fe_wear_slopes() if opt.fe_slopes else {})
    f = base["frequency"].values.astype(float)[None, :] + s[None, :] * (d[:, None] - REFERENCE_DIAMETER)
    if (f <= 0).any():
        bad = d[(f <= 0).any(axis=1)][0]
        raise ModelError("diameter", f"shifting to {1e3 * float(bad):.1f} mm makes a natural frequency non-positive")
    rep = lambda a: np.repeat(np.asarray(a, float)[None], d.size, axis=0)  # noqa: E731
    psi = base["psi"].transpose("mode", "direction").sel(direction=[1, 2, 3]).values
    return (labels, base["n"].values.astype(int), f, rep(base["damping_ratio"].values),
            rep(base["modal_mass"].values), rep(psi))


def event_batch(diameter, wheel_load, speed, *, modal_model: str = "sweep", slopes: Mapping[str, float] | None = None,
                fe_slopes: bool = True, load_method: str = "power", scale_creep_axes: bool = True,
                diameter_step: float = 0.5e-3, wheel_modes: xr.Dataset | None = None):
    """The events as the rows of a ``workbench.squeal.ChartBatch`` (the cases of :func:`event_case`, as arrays).

    Parameters
    ----------
    diameter : array_like
        Wheel diameters [m] (E,).
    wheel_load : array_like
        Wheel loads [N] (E,).
    speed : array_like
        Speeds [m/s] (E,), finite and > 0.
    modal_model : str
        ``"sweep"`` or ``"shifted"``.
    slopes : Mapping or None
        ``{mode: df/dD [Hz/m]}`` for ``"shifted"``.
    fe_slopes : bool
        ``"shifted"``: FE df/dD for the modes not in ``slopes``.
    load_method : str
        kH from the load: ``"power"`` or ``"hertz"``.
    scale_creep_axes : bool
        Give the creep law the load-scaled half-axes.
    diameter_step : float
        The modal model is evaluated at the diameter rounded to this step [m] (as :func:`wheel_modes_for`).
    wheel_modes : xarray.Dataset or None
        ``"shifted"``: a modal model of one's own at the reference diameter (:func:`check_wheel_modes`).

    Returns
    -------
    ChartBatch
        One row per event.
    """
    from ..squeal.batch import ChartBatch
    d = np.atleast_1d(np.asarray(diameter, float))
    q = np.atleast_1d(np.asarray(wheel_load, float))
    v = np.atleast_1d(np.asarray(speed, float))
    check_wheel_modes(wheel_modes, modal_model)
    opt = _Options(modal_model, tuple(sorted((slopes or {}).items())), bool(fe_slopes), load_method,
                   bool(scale_creep_axes), float(diameter_step), wheel_modes=wheel_modes)
    labels, n, f, zeta, mass, psi = _modal_arrays(_rounded(d, diameter_step), opt)
    base = _base_case()
    # every event's contact and creep law from one validated set of arrays (``at_load`` and the law of many
    # loads), split into the per-row objects of the batch
    contacts = base.contact.at_load(q, method=load_method)
    axes = dict(a=contacts.a, b=contacts.b) if scale_creep_axes else {}
    laws = base.creep.replace(wheel_load=np.broadcast_to(q, v.shape).copy(), speed=np.broadcast_to(v, q.shape).copy(),
                              **axes)
    contact, creep = contacts.split(), laws.split()
    return ChartBatch(labels=labels, n=n, frequency=f, damping_ratio=zeta, modal_mass=mass, psi=psi, speed=v,
                      radius=d / 2.0, contact=contact, creep=creep, track=base.track)


def _data(obj):
    """``obj`` as a leaf of a dask graph under a unique key, not traversed (a ChartBatch holds one contact and one
    creep law object per row: dask would walk every field of every one when building the task)."""
    import uuid

    import dask
    return dask.delayed(obj, name=f"{type(obj).__name__}-{uuid.uuid4().hex}", traverse=False)


def _run_batch(batch, grid, weights, opt):
    from threadpoolctl import threadpool_limits

    from ..physics.creep import optimum_creepages
    from ..squeal.kernel import fast_charts
    with threadpool_limits(limits=1):          # batch_charts(method="fast") without its xarray wrapping
        charts = fast_charts(batch, np.asarray(grid, float), tuple(float(x) for x in opt.squeal_band),
                             float(opt.f_max))
    # the chart's arrays once for all rows: the distinct labels' base modes, the prior weight of each (row,
    # label) summed in creepage order (as the per-event path sums them)
    raw = np.asarray(charts["dominant_squeal_mode"]).astype(str)
    names, code = np.unique(raw, return_inverse=True)
    code = code.reshape(raw.shape)
    base = [base_mode(x) for x in names]
    modes = sorted(set(base))
    code = np.array([modes.index(b) for b in base], np.intp)[code] if names.size else code
    R, C = code.shape
    weight = np.zeros((R, len(modes)))
    count = np.zeros((R, len(modes)), np.intp)
    rows = np.repeat(np.arange(R), C)
    np.add.at(weight, (rows, code.ravel()), np.tile(np.asarray(weights, float), R))
    np.add.at(count, (rows, code.ravel()), 1)
    labels = np.asarray(modes, dtype=object)[code] if modes else np.empty((R, C), object)
    freq = np.asarray(charts["dominant_squeal_frequency"], float)
    gain = np.asarray(charts["max_squeal_loop_gain"], float)
    optimum = optimum_creepages(batch.creep)
    out = []
    for r in range(R):
        c, law = batch.contact[r], batch.creep[r]
        hit = np.flatnonzero(count[r])
        out.append({"prob": {modes[k]: float(weight[r, k]) for k in hit}, "labels": labels[r].tolist(),
                    "frequency": freq[r], "gain": gain[r],
                    "kh": float(c.kh), "wheel_load": float(law.wheel_load), "speed": float(law.speed),
                    "a": float(c.a), "b": float(c.b), "optimum_creepage": float(optimum[r])})
    return out


# ------------------------------------------------------------------------------------------- all events
def _check_values(events, modal_model):
    ids = events["event"].values.astype(str)
    d = np.asarray(events["diameter"].values, dtype=float)
    q = np.asarray(events["wheel_load"].values, dtype=float)
    bad_d = ~np.isfinite(d)
    bad_q = ~(np.isfinite(q) & (q > 0))
    msgs = []
    if bad_d.any():
        msgs.append(f"{bad_d.sum()} event(s) without a finite diameter: {list(ids[bad_d][:10])}")
    if bad_q.any():
        msgs.append(f"{bad_q.sum()} event(s) without a finite positive wheel load: {list(ids[bad_q][:10])}")
    if modal_model == "sweep":
        out = outside_sweep(d)
        if out.any():
            lo, hi = SWEEP_RANGE
            msgs.append(f"{out.sum()} event(s) with a diameter outside the FE sweep range {1e3 * lo:.0f}-"
                        f"{1e3 * hi:.0f} mm (use modal_model='shifted' to extrapolate, or drop them): "
                        f"{list(ids[out][:10])}")
    if msgs:
        raise ModelError("events", "; ".join(msgs))


def outside_sweep(diameter) -> np.ndarray:
    """Which diameters lie outside the FE sweep range ``SWEEP_RANGE``.

    Parameters
    ----------
    diameter : array_like
        Wheel diameters [m] (NaN counts as not outside).

    Returns
    -------
    numpy.ndarray
        Boolean per diameter.
    """
    d = np.asarray(diameter, dtype=float)
    lo, hi = SWEEP_RANGE
    return np.isfinite(d) & ((d < lo - 1e-9) | (d > hi + 1e-9))


def _client_for(scheduler):
    if scheduler is None or isinstance(scheduler, str) and scheduler in ("threads", "processes", "sync",
                                                                           "synchronous", "single-threaded"):
        return None
    try:
        import distributed
    except ImportError as exc:  # pragma: no cover
        raise ModelError("scheduler", "a scheduler address needs the 'distributed' package") from exc
    if isinstance(scheduler, distributed.Client):
        return scheduler
    if isinstance(scheduler, str):
        return distributed.Client(scheduler)
    raise ModelError("scheduler", f"'threads', 'processes', 'sync', an address or a Client, got {scheduler!r}")


class _StderrBar:
    def __init__(self, total, desc):
        self.total, self.n, self.desc, self.t0 = total, 0, desc, time.perf_counter()

    def update(self, k):
        self.n += k
        el = time.perf_counter() - self.t0
        sys.stderr.write(f"\r{self.desc}: {self.n}/{self.total} events, {el:.1f} s")
        sys.stderr.flush()

    def close(self):
        sys.stderr.write("\n")


def _bar(total, desc, progress):
    if not progress:
        return None
    try:
        from tqdm.auto import tqdm
        return tqdm(total=total, desc=desc, unit="event", file=sys.stderr)
    except ImportError:  # pragma: no cover
        return _StderrBar(total, desc)


def _compute_distributed(client, tasks, chunks, bar) -> list:
    import distributed
    results: list = [None] * len(tasks)
    futures = client.compute(tasks)
    where = {f.key: k for k, f in enumerate(futures)}
    for fut in distributed.as_completed(futures):
        k = where[fut.key]
        results[k] = fut.result()
        if bar is not None:
            bar.update(len(chunks[k]))
    return results


def _compute_local(sched: str, tasks, bar) -> list:
    import dask
    if bar is None:
        return list(dask.compute(*tasks, scheduler=sched))
    from dask.callbacks import Callback

    class _CB(Callback):
        def _posttask(self, key, result, dsk, state, id):
            if isinstance(result, list) and result and isinstance(result[0], dict) and "prob" in result[0]:
                bar.update(len(result))
    with _CB():
        return list(dask.compute(*tasks, scheduler=sched))


def _compute(tasks, chunks, client, scheduler, bar) -> tuple[list, str]:
    """Compute the chunk tasks on the client or local scheduler -> (results in chunk order, scheduler name)."""
    if client is not None:
        return _compute_distributed(client, tasks, chunks, bar), f"distributed {client.scheduler.address}"
    sched = {"sync": "sync", "synchronous": "sync", "single-threaded": "sync"}.get(scheduler, scheduler or "threads")
    return _compute_local(sched, tasks, bar), sched


def _chunks(d: np.ndarray, client, chunk_size, fast: bool = False, serial: bool = False) -> list[np.ndarray]:
    """Event indices in chunks, sorted by diameter so that the per-process modal-model cache hits; ``serial`` (the
    synchronous scheduler): the batched kernel's rows in as few chunks as its memory allows (chunks there only cost
    per-chunk overhead)."""
    n = d.size
    order = np.argsort(d, kind="stable")
    if chunk_size is None and fast and serial:
        chunk_size = max(1, min(2048, n))
    if chunk_size is None:
        n_workers = 2 if client is None else max(1, len(client.scheduler_info().get("workers", {})) or 1)
        chunk_size = (max(1, min(2048, math.ceil(n / (2 * n_workers)))) if fast else
                      max(1, min(25, math.ceil(n / (4 * n_workers)))))
    return [order[s:s + chunk_size] for s in range(0, n, chunk_size)]


def run_events(events: xr.Dataset, wheel_type: str | None = "A", *, modal_model: str = "sweep",
               slopes: Mapping[str, float] | None = None, fe_slopes: bool = True, prior=None,
               load_method: str = "power", scale_creep_axes: bool = True, diameter_step: float = 0.5e-3,
               method: str = "fast", f_max: float = F_MAX, squeal_band=SQUEAL_BAND,
               scheduler="threads", chunk_size: int | None = None, progress: bool = True,
               wheel_modes: xr.Dataset | None = None) -> xr.Dataset:
    """Run the squeal model for every event of a wheel type over a creepage prior (module doc).

    Parameters
    ----------
    events : xarray.Dataset
        Over ``event`` with ``diameter`` [m], ``wheel_load`` [N], optionally ``speed`` [m/s] and ``wheel_type``.
    wheel_type : str or None
        Events of this type only (None: all).
    modal_model : str
        ``"sweep"`` (FE diameter sweep) or ``"shifted"`` (the 916 mm model moved along straight lines).
    slopes : Mapping or None
        ``{mode: df/dD [Hz/m]}`` for ``"shifted"``.
    fe_slopes : bool
        ``"shifted"``: FE df/dD for the modes not in ``slopes``.
    prior : tuple, int or None
        ``(grid [1], weights [1])``, an int (points of the default uniform prior) or None (the default prior).
    load_method : str
        kH from the load: ``"power"`` or ``"hertz"``.
    scale_creep_axes : bool
        Give the creep law the load-scaled half-axes.
    diameter_step : float
        Rounding step [m] of the modal-model cache.
    method : str
        ``"fast"`` (default): ``batch_charts`` over all events (module doc); ``"refined"`` (alias
        ``"reference"``) or ``"dense"``: the per-event ``SquealCase.stability_chart`` of that method.
    f_max : float
        Upper frequency [Hz] of the analysis.
    squeal_band : tuple of float
        Frequency band [Hz] of the squeal modes.
    scheduler : str or distributed.Client
        ``"threads"``, ``"processes"``, ``"sync"``, a distributed scheduler address or a ``Client``.
    chunk_size : int or None
        Events per task (default from the number of workers).
    progress : bool
        Show a progress bar on stderr.
    wheel_modes : xarray.Dataset or None
        ``"shifted"``: a modal model of one's own at the reference diameter (:func:`check_wheel_modes`;
        recorded in the attrs as ``wheel_modes``); None: the shipped 916 mm model.

    Returns
    -------
    xarray.Dataset
        Over ``event`` (and ``mode`` for ``probability`` and ``mode_frequency``; ``creepage`` for the
        per-creepage dominant labels, frequencies [Hz] and loop gains); see the module doc.

    Raises
    ------
    ModelError
        No events of the type, NaN/non-positive loads, NaN diameters and (``"sweep"``) diameters outside the
        FE sweep range.
    """
    import dask
    if modal_model not in MODAL_MODELS:
        raise ModelError("modal_model", f"one of {MODAL_MODELS}, got {modal_model!r}")
    if load_method not in ("power", "hertz"):
        raise ModelError("load_method", f"'power' or 'hertz', got {load_method!r}")
    if method not in _METHODS:
        raise ModelError("method", f"one of {_METHODS}, got {method!r}")
    method = "refined" if method == "reference" else method
    band = tuple(float(x) for x in squeal_band)
    if len(band) != 2 or not band[0] < band[1]:
        raise ModelError("squeal_band", f"(low, high) with low < high [Hz], got {squeal_band!r}")
    check_wheel_modes(wheel_modes, modal_model)
    grid, weights = _check_prior(prior)
    events = select_events(events, wheel_type, required=("diameter", "wheel_load"))
    _check_values(events, modal_model)
    n = events.sizes["event"]
    d = np.asarray(events["diameter"].values, dtype=float)
    q = np.asarray(events["wheel_load"].values, dtype=float)
    v = np.asarray(events["speed"].values, dtype=float) if "speed" in events else np.full(n, np.nan)
    speed_given = np.isfinite(v)
    v = np.where(speed_given, v, DEFAULT_SPEED)
    opt = _Options(modal_model, tuple(sorted((slopes or {}).items())), bool(fe_slopes), load_method,
                   bool(scale_creep_axes), float(diameter_step), method, float(f_max),
                   tuple(float(x) for x in squeal_band), wheel_modes)
    if modal_model == "shifted" and fe_slopes:
        fe_wear_slopes()   # fail early (and warm this process's cache) if the FE table is unavailable
    client = _client_for(scheduler)
    if method == "fast":
        chunks = _chunks(d, client, chunk_size, fast=True,
                         serial=client is None and scheduler in ("sync", "synchronous", "single-threaded"))
        batch = event_batch(d, q, v, modal_model=modal_model, slopes=slopes, fe_slopes=fe_slopes,
                            load_method=load_method, scale_creep_axes=scale_creep_axes, diameter_step=diameter_step,
                            wheel_modes=wheel_modes)
        tasks = [dask.delayed(_run_batch, pure=False)(_data(batch.subset(idx)), grid, weights, opt) for idx in chunks]
    else:
        chunks = _chunks(d, client, chunk_size)
        tasks = [dask.delayed(_run_chunk, pure=False)([(d[i], q[i], v[i]) for i in idx], grid, weights, opt)
                 for idx in chunks]
    t0 = time.perf_counter()
    bar = _bar(n, f"squeal model ({modal_model})", progress)
    results, sched_name = _compute(tasks, chunks, client, scheduler, bar)
    if bar is not None:
        bar.close()
    elapsed = time.perf_counter() - t0
    per_event: list = [None] * n
    for idx, res in zip(chunks, results):
        for i, r in zip(idx, res):
            per_event[i] = r
    return _assemble(events, per_event, grid, weights, speed_given, opt, sched_name, elapsed)


def _probabilities(per_event) -> tuple[list[str], np.ndarray]:
    """Modes (sorted, ``stable`` last) and the (event, mode) prior weights at which each dominates."""
    modes = sorted({m for r in per_event for m in r["prob"] if m != STABLE}) + [STABLE]
    P = np.zeros((len(per_event), len(modes)))
    col = {m: k for k, m in enumerate(modes)}
    for i, r in enumerate(per_event):
        for m, p in r["prob"].items():
            P[i, col[m]] += p
    return modes, P


def _predictions(modes, P, labels, freqs, weights) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Predicted entry, predicted squeal mode, its frequency [Hz] and the per-mode frequencies [Hz] per event."""
    n = P.shape[0]
    pred = np.array([modes[k] for k in P.argmax(axis=1)], dtype=object)
    sq = P[:, :-1]
    pred_sq = np.array([modes[k] if sq.shape[1] and sq[i, k] > 0 else "" for i, k in
                        enumerate(sq.argmax(axis=1) if sq.shape[1] else np.zeros(n, int))], dtype=object)
    pred_f = np.full(n, np.nan)
    for i in range(n):
        if pred_sq[i]:
            sel = (labels[i] == pred_sq[i]) & np.isfinite(freqs[i])
            if sel.any():
                pred_f[i] = float(np.sum(weights[sel] * freqs[i, sel]) / np.sum(weights[sel]))
    mode_f = np.full((n, len(modes)), np.nan)
    for k, m in enumerate(modes[:-1]):
        sel = (labels == m) & np.isfinite(freqs)
        wsum = (sel * weights).sum(axis=1)
        fsum = np.where(sel, freqs * weights, 0.0).sum(axis=1)
        mode_f[:, k] = np.where(wsum > 0, fsum / np.where(wsum > 0, wsum, 1.0), np.nan)
    return pred, pred_sq, pred_f, mode_f


def _assemble(events, per_event, grid, weights, speed_given, opt, sched_name, elapsed):
    n = len(per_event)
    modes, P = _probabilities(per_event)
    labels = np.array([r["labels"] for r in per_event], dtype=object).astype(str)
    freqs = np.array([r["frequency"] for r in per_event], dtype=float)
    gains = np.array([r["gain"] for r in per_event], dtype=float)
    pred, pred_sq, pred_f, mode_f = _predictions(modes, P, labels, freqs, weights)

    def attr(key):
        return np.array([r[key] for r in per_event], dtype=float)
    ds = xr.Dataset(
        {"probability": (("event", "mode"), P, {"units": "1", "long_name": "prior share of the creepages at which "
                                                "the mode is the dominant squeal mode ('stable': none)"}),
         "predicted_mode": ("event", pred.astype(str), {"long_name": "most probable entry (may be 'stable')"}),
         "predicted_squeal_mode": ("event", pred_sq.astype(str), {"long_name": "most probable unstable mode"}),
         "predicted_frequency": ("event", pred_f, {"units": "Hz", "long_name": "prior-weighted dominant squeal "
                                                   "frequency of the predicted squeal mode"}),
         "mode_frequency": (("event", "mode"), mode_f, {"units": "Hz", "long_name": "prior-weighted dominant "
                            "squeal frequency over the creepages where the mode dominates (NaN: never)"}),
         "p_squeal": ("event", 1.0 - P[:, -1], {"units": "1", "long_name": "prior share with an in-band "
                                                "instability"}),
         "dominant_squeal_mode": (("event", "creepage"), labels, {"long_name": "dominant squeal mode per "
                                                                  "creepage (wave dropped)"}),
         "dominant_squeal_frequency": (("event", "creepage"), freqs, {"units": "Hz"}),
         "max_squeal_loop_gain": (("event", "creepage"), gains, {"units": "1"}),
         "prior_weight": ("creepage", weights, {"units": "1", "long_name": "creepage prior weight"}),
         "diameter": ("event", np.asarray(events["diameter"].values, float), {"units": "m"}),
         "wheel_load": ("event", attr("wheel_load"), {"units": "N", "long_name": "wheel load = F3"}),
         "speed": ("event", attr("speed"), {"units": "m/s"}),
         "speed_given": ("event", np.asarray(speed_given, dtype=np.int8), {"long_name": "1: event speed used, "
                         "0: DEFAULT_SPEED"}),
         "kh": ("event", attr("kh"), {"units": "N/m", "long_name": "Hertzian contact stiffness"}),
         "a": ("event", attr("a"), {"units": "m"}), "b": ("event", attr("b"), {"units": "m"}),
         "optimum_creepage": ("event", attr("optimum_creepage"), {"units": "1"})},
        coords={"event": events["event"].values.astype(str), "mode": modes,
                "creepage": ("creepage", grid, {"units": "1", "long_name": "creepage (fraction)"})})
    if "wheel_type" in events:
        ds["wheel_type"] = ("event", np.asarray(events["wheel_type"].values).astype(str))
    ds.attrs.update(modal_model=opt.modal_model, load_method=opt.load_method,
                    scale_creep_axes=int(opt.scale_creep_axes), diameter_step=opt.diameter_step, method=opt.method,
                    f_max=opt.f_max,
                    squeal_band=list(opt.squeal_band), prior=f"{grid.size} creepages {100 * grid[0]:g}-"
                    f"{100 * grid[-1]:g} %", default_speed=DEFAULT_SPEED, scheduler=str(sched_name),
                    elapsed_s=float(elapsed), n_events=n,
                    slopes="; ".join(f"{k}: {v:g} Hz/m" for k, v in opt.slopes) or "none",
                    wheel_modes="shipped" if opt.wheel_modes is None else
                    str(opt.wheel_modes.attrs.get("source", "given (in memory)")),
                    synthetic=int(events.attrs.get("synthetic", 0)), source=str(events.attrs.get("source", "")))
    return ds
