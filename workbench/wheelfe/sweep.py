"""Natural frequencies and modal models of the wheel against the (worn / re-profiled) tread diameter.

Wear model.  Wear and re-profiling remove material from the tread: the whole profile (tread AND flange) moves
radially inwards, the rim underside, web and hub stay.  ``worn_geometry(g, d)`` therefore sets ``diameter = d`` and
``rim_depth = g.rim_depth - (g.diameter - d) / 2`` (flange height above the tread unchanged).  The paper's wheels
run between 870 and 916 mm (Sec. 5.1, Fig. 8: squeal frequency linear in the wheel diameter); the
frequency~diameter relation feeds the campaign regression and ``workbench.wheel_model.wheel_modes_at``.

Mode tracking.  A mode keeps the label it has at the FIRST diameter of the sweep (916 mm by default) and is
followed from one diameter to the next by its SHAPE, not by re-classification: the mesh topology is frozen
(``base_divisions`` of the first geometry), so the node-wise shape vectors of two diameters are comparable, and
within each harmonic n the tracked modes are assigned one-to-one to the modes of the next diameter maximising the
summed MAC ``|a.b|^2 / (|a|^2 |b|^2)`` (Hungarian assignment, ``scipy.optimize.linear_sum_assignment``).  The MAC
of every step is returned, and a mode whose MAC falls below ``min_mac`` is lost from there on (NaN) rather than
replaced by an unrelated mode.

Slopes.  ``dfdD_table(sweep)``: least-squares straight line f = a + b D per mode over the sweep, b in Hz/mm, with
its coefficient of determination R^2 (how linear the FE frequency is over the diameter range).

Cache.  ``cached_sweep`` memoises the default full sweep (n = 0..10, all modes below 6.5 kHz at 916 mm, solved to
7.5 kHz so that no mode leaves the solved range while the rim wears) in memory (``functools.lru_cache``) and on disk
(netCDF under ``cache_dir()``: ``$WORKBENCH_CACHE`` or ``~/.cache/squeal-workbench``, sub-directory ``wheelfe``),
keyed by the geometry, material, diameters, solver settings and a hash of the code of ``workbench.wheelfe`` (its
syntax trees without docstrings and comments, so an FE code change invalidates it and a documentation edit does
not).  One full sweep of 11 diameters takes ~10 s.
"""
from __future__ import annotations

import ast
import functools
import hashlib
import json
import os
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd
import xarray as xr
from scipy.optimize import linear_sum_assignment

from .. import paper
from ..errors import ModelError
from .assemble import Material
from .geometry import DEFAULT_ELEMENT_SIZE, WheelGeometry
from .model import wheel_modal_model

__all__ = [
    "worn_geometry",
    "diameter_sweep",
    "cached_sweep",
    "cache_dir",
    "dfdD_table",
    "mac",
    "DEFAULT_DIAMETERS",
    "D_MIN",
    "D_MAX",
]

#: In-service diameter range of wheel type A [m] (paper Sec. 5.1).
D_MIN, D_MAX = paper.get("field.diameter_min"), paper.get("field.diameter_max")
#: Default sweep nodes: 916 mm down to 870 mm in 11 steps of 4.6 mm (first node = the new wheel).
DEFAULT_DIAMETERS = tuple(float(x) for x in np.round(np.linspace(D_MAX, D_MIN, 11), 7))
SWEEP_VERSION = 2


def worn_geometry(geometry: WheelGeometry, diameter: float) -> WheelGeometry:
    """The cross-section re-profiled to tread diameter ``diameter`` [m] (rim underside kept).

    Parameters
    ----------
    geometry : WheelGeometry
        The unworn section [m].
    diameter : float
        Tread diameter at the contact [m].

    Returns
    -------
    WheelGeometry
        Same class, ``diameter`` and ``rim_depth`` changed (ModelError if less than 10 mm of rim is left).
    """
    depth = geometry.rim_depth - (geometry.diameter - diameter) / 2
    if depth <= 0.01:
        raise ModelError("diameter", f"{diameter} m leaves a rim depth of {depth * 1e3:.1f} mm")
    return geometry.replace(diameter=float(diameter), rim_depth=float(depth))


def mac(a: np.ndarray, b: np.ndarray) -> float:
    """Modal assurance criterion of two shape arrays (any shape, same size): |a.b|^2 / (|a|^2 |b|^2)."""
    a, b = np.ravel(a), np.ravel(b)
    return float(abs(a @ b) ** 2 / ((a @ a) * (b @ b)))


def label_shapes(ds: xr.Dataset, sol) -> dict:
    """label -> (n, frequency, shape) of one FE run (mode order of the Dataset = sorted by (f, n))."""
    rows = sorted(((h.n, f, h.shapes[i]) for h in sol.harmonics for i, f in enumerate(h.frequency)),
                  key=lambda x: (x[1], x[0]))
    return {lab: (n, f, shp) for lab, (n, f, shp) in zip(ds.mode.values, rows)}


def diameter_sweep(
    diameters: Sequence[float],
    geometry: WheelGeometry | None = None,
    labels: Sequence[str] | None = None,
    n_max: int = 10,
    f_max: float = 6.5e3,
    refine: int = 1,
    material: Material | None = None,
    element_size: float = DEFAULT_ELEMENT_SIZE,
    min_mac: float = 0.5,
    label_f_max: float | None = None,
) -> xr.Dataset:
    """Modal data of the labelled modes (labels at the FIRST diameter; default all) per diameter.

    Every diameter is solved for n = 0..n_max up to ``f_max``; the modes tracked are ``labels`` or, by default,
    all modes of the first diameter below ``label_f_max`` (default ``f_max``; give ``f_max`` some margin above
    ``label_f_max`` so that no tracked mode leaves the solved range).  Returned Dataset, dims (diameter, mode):
    ``frequency`` [Hz], ``modal_mass`` [kg], ``psi`` (+ direction), ``energy_share`` (+ motion), ``mac`` (with the
    previous diameter; 1 at the first), ``label_here`` (the classifier's label at that diameter, which may differ:
    coupled modes change character with wear) and ``ambiguous``; per diameter ``polar_inertia`` [kg m^2],
    ``contact_r`` [m], ``mass`` [kg]; coords ``n`` and ``family`` (at the first diameter).  Tracking: module
    docstring.  A lost mode is NaN from the diameter where its MAC drops below ``min_mac``.

    Parameters
    ----------
    diameters : sequence of float
        Tread diameters [m]; the first is the reference (labels).
    geometry : WheelGeometry, optional
        The unworn section [m].
    labels : sequence of str, optional
        Modes to track (default all below ``label_f_max`` at the first diameter).
    n_max : int
        Harmonics 0..n_max.
    f_max : float
        Solve up to this frequency [Hz].
    refine : int
        Nested mesh refinement.
    material : Material, optional
        Default the paper's steel.
    element_size : float
        Target element size [m].
    min_mac : float
        Smallest consecutive MAC [1] of a tracked mode.
    label_f_max : float, optional
        Highest frequency [Hz] of the default labels.

    Returns
    -------
    xarray.Dataset
        Over (diameter, mode) as described above.
    """
    from .geometry import base_divisions

    geometry = geometry or WheelGeometry()
    d = np.asarray(diameters, dtype=float)
    if d.ndim != 1 or d.size == 0:
        raise ModelError("diameters", "need a non-empty 1-D sequence")
    g0 = worn_geometry(geometry, d[0])
    div = base_divisions(g0, element_size)
    runs = [
        wheel_modal_model(worn_geometry(geometry, x), n_max, f_max, refine, material, element_size,
                          return_solution=True, divisions=div)
        for x in d
    ]
    tables = [label_shapes(ds, sol) for ds, sol in runs]
    ds0 = runs[0][0]
    if labels is None:
        fl = f_max if label_f_max is None else label_f_max
        labels = [str(lab) for lab in ds0.mode.values if float(ds0.frequency.sel(mode=lab)) <= fl]
    labels = list(labels)
    nd, nl = d.size, len(labels)
    freq = np.full((nd, nl), np.nan)
    mass = np.full((nd, nl), np.nan)
    psi = np.full((nd, nl, 3), np.nan)
    share = np.full((nd, nl, 4), np.nan)
    macs = np.full((nd, nl), np.nan)
    here = np.full((nd, nl), "", dtype=object)
    amb = np.zeros((nd, nl), bool)

    def store(i, j, lab_i, m):
        ds = runs[i][0]
        row = ds.sel(mode=lab_i)
        freq[i, j], macs[i, j], here[i, j] = float(row.frequency), m, lab_i
        mass[i, j] = float(row.modal_mass)
        psi[i, j] = row.psi.transpose("direction").values
        share[i, j] = row.energy_share.transpose("motion").values
        amb[i, j] = bool(row.ambiguous)

    prev = {}  # j -> shape at the last diameter where mode j was tracked
    for j, lab in enumerate(labels):
        if lab in tables[0]:
            store(0, j, lab, 1.0)
            prev[j] = tables[0][lab]
    for i in range(1, nd):
        for n in sorted({v[0] for v in prev.values()}):
            rows = [j for j in prev if prev[j][0] == n]
            cands = [(k, v) for k, v in tables[i].items() if v[0] == n]
            if not cands:
                for j in rows:
                    del prev[j]
                continue
            M = np.array([[mac(prev[j][2], v[2]) for _, v in cands] for j in rows])
            r_idx, c_idx = linear_sum_assignment(-M)
            assigned = dict(zip(r_idx, c_idx))
            for a, j in enumerate(rows):
                c = assigned.get(a)
                if c is None or M[a, c] < min_mac:
                    del prev[j]  # lost: NaN from here on
                    continue
                lab_i, v = cands[c]
                store(i, j, lab_i, float(M[a, c]))
                prev[j] = v
    n0 = [int(ds0.n.sel(mode=lab)) if lab in tables[0] else -1 for lab in labels]
    fam0 = [str(ds0.family.sel(mode=lab).values) if lab in tables[0] else "" for lab in labels]
    per_d = lambda key: np.array([float(ds.attrs[key]) for ds, _ in runs])  # noqa: E731
    return xr.Dataset(
        {
            "frequency": (("diameter", "mode"), freq, {"units": "Hz", "long_name": "natural frequency"}),
            "modal_mass": (("diameter", "mode"), mass,
                           {"units": "kg", "long_name": "modal mass for the psi normalisation"}),
            "psi": (("diameter", "mode", "direction"), psi,
                    {"units": "1", "convention": ds0.psi.attrs.get("convention", "")}),
            "energy_share": (("diameter", "mode", "motion"), share, {"units": "1"}),
            "mac": (("diameter", "mode"), macs, {"units": "1", "long_name": "MAC with the previous diameter"}),
            "label_here": (("diameter", "mode"), here.astype(str)),
            "ambiguous": (("diameter", "mode"), amb),
            "polar_inertia": ("diameter", per_d("polar_inertia"), {"units": "kg m2"}),
            "contact_r": ("diameter", per_d("contact_r"), {"units": "m"}),
            "mass": ("diameter", per_d("mass"), {"units": "kg"}),
        },
        coords={"diameter": ("diameter", d, {"units": "m", "long_name": "tread diameter at the contact"}),
                "mode": labels, "direction": [1, 2, 3], "motion": list(ds0.motion.values),
                "n": ("mode", np.array(n0, int)), "family": ("mode", fam0)},
        attrs={"wear_model": "profile (tread and flange) moved radially inwards, rim underside kept "
                             "(workbench.wheelfe.sweep.worn_geometry)",
               "tracking": "MAC between consecutive diameters, one-to-one per n (Hungarian), frozen mesh topology",
               "min_mac": float(min_mac), "n_max": int(n_max), "f_max": float(f_max), "refine": int(refine),
               "element_size": float(element_size),
               **{f"geometry_{k}": float(v) for k, v in geometry.to_dict().items()}},
    )


def dfdD_table(sweep: xr.Dataset) -> pd.DataFrame:
    """Slope df/dD [Hz/mm] of a straight-line least-squares fit per mode over the sweep, with R^2.

    Columns: ``mode``, ``n``, ``family``, ``slope_Hz_per_mm``, ``r2``, ``f_<D>mm`` at the largest and smallest
    diameter (FE, Hz), ``slope_first_Hz_per_mm`` / ``slope_last_Hz_per_mm`` (finite differences over the
    largest- / smallest-diameter interval: the curvature the straight line averages out), ``min_mac`` (smallest
    consecutive MAC of the tracking), ``n_points`` (diameters where the
    mode was tracked).  Modes tracked at fewer than 2 diameters get NaN.
    """
    D = sweep.diameter.values * 1e3
    hi, lo = int(np.argmax(D)), int(np.argmin(D))
    rows = []
    for j, lab in enumerate(sweep.mode.values):
        f = sweep.frequency.values[:, j]
        ok = np.isfinite(f)
        slope = r2 = np.nan
        if ok.sum() >= 2:
            b, a = np.polyfit(D[ok], f[ok], 1)
            res = f[ok] - (a + b * D[ok])
            tot = f[ok] - f[ok].mean()
            slope = float(b)
            r2 = float(1 - (res @ res) / (tot @ tot)) if ok.sum() > 2 and (tot @ tot) > 0 else np.nan
        rows.append({"mode": str(lab), "n": int(sweep.n.values[j]), "family": str(sweep.family.values[j]),
                     "slope_Hz_per_mm": slope, "r2": r2,
                     f"f_{D[hi]:.0f}mm": float(f[hi]), f"f_{D[lo]:.0f}mm": float(f[lo]),
                     "slope_first_Hz_per_mm": _end_slope(D, f, first=True),
                     "slope_last_Hz_per_mm": _end_slope(D, f, first=False),
                     "min_mac": float(np.nanmin(sweep.mac.values[1:, j])) if D.size > 1 and ok[1:].any() else np.nan,
                     "n_points": int(ok.sum())})
    return pd.DataFrame(rows)


def _end_slope(D, f, first: bool) -> float:
    """Finite-difference slope [Hz/mm] over the first (largest-diameter) or last (smallest) sweep interval."""
    order = np.argsort(D)[::-1]
    D, f = D[order], f[order]
    ok = np.isfinite(f)
    D, f = D[ok], f[ok]
    if D.size < 2:
        return np.nan
    i = 0 if first else D.size - 2
    return float((f[i + 1] - f[i]) / (D[i + 1] - D[i]))


# ----------------------------------------------------------------------------------------------- cache

def cache_dir() -> Path:
    """Directory of the on-disk sweep cache: ``$WORKBENCH_CACHE/wheelfe`` or ``~/.cache/squeal-workbench/wheelfe``."""
    root = os.environ.get("WORKBENCH_CACHE")
    base = Path(root) if root else Path.home() / ".cache" / "squeal-workbench"
    return base / "wheelfe"


_NOT_FE = {"report.py", "figures.py", "__init__.py"}  # modules that do not change the FE results


def _code_only(source: str) -> str:
    """The module's syntax tree without docstrings and comments (a documentation edit keeps the caches)."""
    tree = ast.parse(source)
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], "value", None), ast.Constant) \
                    and isinstance(body[0].value.value, str):
                node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree)


@functools.lru_cache(maxsize=1)
def _source_hash() -> str:
    h = hashlib.sha256()
    for p in sorted(Path(__file__).resolve().parent.glob("*.py")):
        if p.name in _NOT_FE:
            continue
        h.update(p.name.encode())
        h.update(_code_only(p.read_text(encoding="utf-8")).encode())
    return h.hexdigest()[:16]


def sweep_key(geometry: WheelGeometry, diameters, n_max, f_max, label_f_max, refine, material, element_size,
              min_mac) -> str:
    """Hash of everything the cached sweep depends on (incl. the source of workbench.wheelfe)."""
    payload = dict(version=SWEEP_VERSION, source=_source_hash(), geometry=geometry.to_dict(),
                   material=material.to_dict(), diameters=[float(x) for x in diameters], n_max=int(n_max),
                   f_max=float(f_max), label_f_max=float(label_f_max), refine=int(refine),
                   element_size=float(element_size), min_mac=float(min_mac))
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:20]


def cached_sweep(
    geometry: WheelGeometry | None = None,
    diameters: Sequence[float] = DEFAULT_DIAMETERS,
    n_max: int = 10,
    f_max: float = 7.5e3,
    label_f_max: float = 6.5e3,
    refine: int = 1,
    material: Material | None = None,
    element_size: float = DEFAULT_ELEMENT_SIZE,
    min_mac: float = 0.5,
    disk: bool | str | Path = True,
) -> xr.Dataset:
    """The (memoised) ``diameter_sweep`` of all modes below ``label_f_max`` at the first diameter.

    ``disk``: True = on-disk cache under ``cache_dir()``, a path = that directory, False = memory only.  The
    returned Dataset is shared between callers: do not modify it in place (``.copy()`` first).
    """
    geometry = geometry or WheelGeometry()
    material = material or Material()
    d = tuple(float(x) for x in diameters)
    return _cached(geometry, d, int(n_max), float(f_max), float(label_f_max), int(refine), material,
                   float(element_size), float(min_mac), str(disk) if not isinstance(disk, bool) else disk)


@functools.lru_cache(maxsize=8)
def _cached(geometry, diameters, n_max, f_max, label_f_max, refine, material, element_size, min_mac, disk):
    key = sweep_key(geometry, diameters, n_max, f_max, label_f_max, refine, material, element_size, min_mac)
    path = None
    if disk is not False:
        folder = cache_dir() if disk is True else Path(disk)
        path = folder / f"diameter_sweep_{key}.nc"
        if path.exists():
            try:
                with xr.open_dataset(path, engine="h5netcdf") as f:
                    ds = f.load()
                ds["ambiguous"] = ds["ambiguous"].astype(bool)
                return ds
            except Exception:  # noqa: BLE001  (a corrupt cache file is recomputed)
                pass
    ds = diameter_sweep(diameters, geometry, None, n_max, f_max, refine, material, element_size, min_mac,
                        label_f_max=label_f_max)
    ds.attrs["cache_key"] = key
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".tmp{os.getpid()}")
            ds.to_netcdf(tmp, engine="h5netcdf")
            os.replace(tmp, path)
        except OSError:
            pass  # read-only home etc.: memory cache only
    return ds
