"""The wheelset FE's contact modes against the (worn / re-profiled) tread diameter, cached on disk.

The second-generation counterpart of ``sweep.diameter_sweep`` (the clamped wheel): the same wear model
(``sweep.worn_geometry``: the profile moves radially inwards, the rim underside, web, hub and the axle stay), the same
diameters (``sweep.DEFAULT_DIAMETERS``, 916 -> 870 mm) and the same output schema (dims diameter, mode: frequency,
modal_mass, psi, mac, label_here, ambiguous; per diameter polar_inertia, contact_r, mass), so that
``workbench.wheel_model`` interpolates either.  Each diameter is the modal model of the contact of the wheelset FE
(``wheelset.wheelset_modal_model`` + ``wheelset.contact_modes``, the pipeline of ``wheelset_model.fe_modal_model``) on
the mesh topology of the first diameter (``wheelset.wheelset_divisions``, frozen so that shape vectors of all
diameters are comparable).  Modes keep the label the contact model gives them at the FIRST diameter (the
classifier's label, ``fe_label`` of ``fe_modal_model``) and are followed from one diameter to the next by the MAC of
their FE shapes (``families.mode_shapes``), one-to-one within each (n, shape symmetry) by the Hungarian assignment
(``scipy.optimize.linear_sum_assignment``); a mode whose MAC falls below ``min_mac`` is NaN from there on.  The
(0,C) wheelset torsion is a mode like the others (its frequency and its modal mass at the contact come from the FE
at every diameter); ``symmetry_here`` records whether a symmetric/antisymmetric pair is merged at that diameter.

Cache: netCDF under ``sweep.cache_dir()`` with a sha256 checksum file next to it (``sweep._read_cache`` /
``sweep._write_cache``: a file that does not match is recomputed with a ``sweep.CacheWarning``), keyed by geometry,
material, diameters, settings and the hash of the ``workbench.wheelfe`` code.  One sweep of 11 diameters takes
about 2-3 minutes on the shared 2-core machine (element 8 mm, both symmetries, n = 0..10 to 7.5 kHz).
"""
from __future__ import annotations

import functools
import hashlib
import json
from pathlib import Path
from typing import Sequence

import numpy as np
import xarray as xr
from scipy.optimize import linear_sum_assignment

from ..errors import ModelError
from .assemble import Material
from .families import mode_shapes
from .sweep import DEFAULT_DIAMETERS, _read_cache, _source_hash, _write_cache, cache_dir, mac, worn_geometry
from .wheelset import WHEELSET_ELEMENT_SIZE, WheelsetGeometry, contact_modes, wheelset_divisions, wheelset_modal_model

__all__ = ["wheelset_diameter_sweep", "cached_wheelset_sweep", "WHEELSET_SWEEP_VERSION"]

WHEELSET_SWEEP_VERSION = 1


def _contact_run(geometry, material, n_max, f_max, element_size, divisions, merge_split):
    ws, sol = wheelset_modal_model(geometry, n_max, f_max, 1, material, None, element_size, divisions=divisions,
                                   return_solution=True)
    cm = contact_modes(ws, merge_split=merge_split)
    shapes = mode_shapes(cm, sol)
    return ws, cm, shapes


def wheelset_diameter_sweep(diameters: Sequence[float] = DEFAULT_DIAMETERS, geometry: WheelsetGeometry | None = None,
                            material: Material | None = None, n_max: int = 10, f_max: float = 7.5e3,
                            label_f_max: float = 6.5e3, element_size: float = WHEELSET_ELEMENT_SIZE,
                            merge_split: float = 2e-3, min_mac: float = 0.5) -> xr.Dataset:
    """Contact modes of the wheelset (labels at the first diameter, below ``label_f_max``) per tread diameter.

    Parameters
    ----------
    diameters : sequence of float
        Tread diameters [m]; the first is the reference (labels) and must be the geometry's.
    geometry : WheelsetGeometry, optional
        The unworn wheelset (default ``WheelsetGeometry()``).
    material : Material, optional
        Default the paper's steel.
    n_max : int
        Harmonics 0..n_max.
    f_max : float
        Solve up to this frequency [Hz] (margin above ``label_f_max`` so no tracked mode leaves the range).
    label_f_max : float
        Highest frequency [Hz] at the first diameter of the tracked modes.
    element_size : float
        Wheel element size [m] of the frozen topology.
    merge_split : float
        ``wheelset.contact_modes`` merge threshold [1].
    min_mac : float
        Smallest consecutive MAC [1] of a tracked mode.

    Returns
    -------
    xarray.Dataset
        Over (diameter, mode): ``frequency`` [Hz], ``modal_mass`` [kg], ``psi`` (+ direction), ``mac``,
        ``label_here``, ``symmetry_here``, ``ambiguous``; per diameter ``polar_inertia`` [kg m^2] (one wheel),
        ``contact_r`` [m], ``mass`` [kg] (one wheel); coords ``n``, ``family``, ``symmetry`` (first diameter);
        attrs ``fe = "wheelset"`` and the geometry (``wheel_*``, ``axle_*``) and material (``material_*``).
    """
    g = geometry or WheelsetGeometry()
    material = material or Material()
    d = np.asarray(diameters, dtype=float)
    if d.ndim != 1 or d.size == 0:
        raise ModelError("diameters", "need a non-empty 1-D sequence")
    if abs(d[0] - g.wheel.diameter) > 1e-9:
        raise ModelError("diameters", f"the first diameter must be the geometry's ({g.wheel.diameter} m), got {d[0]}")
    div = wheelset_divisions(g, element_size)
    runs = [_contact_run(g if i == 0 else WheelsetGeometry(worn_geometry(g.wheel, float(x)), g.axle), material,
                         n_max, f_max, element_size, div, merge_split) for i, x in enumerate(d)]
    ws0, cm0, _ = runs[0]
    labels = [str(k) for k, f in zip(cm0.mode.values, cm0.frequency.values) if f <= label_f_max]
    nd, nl = d.size, len(labels)
    freq, mass, macs = (np.full((nd, nl), np.nan) for _ in range(3))
    psi = np.full((nd, nl, 3), np.nan)
    here = np.full((nd, nl), "", dtype=object)
    sym_here = np.full((nd, nl), "", dtype=object)
    amb = np.zeros((nd, nl), bool)

    def key(cm, lab):
        row = cm.sel(mode=lab)
        return int(row.n), str(row.shape_symmetry.values)

    def store(i, j, lab, m):
        row = runs[i][1].sel(mode=lab)
        freq[i, j], mass[i, j], macs[i, j], here[i, j] = float(row.frequency), float(row.modal_mass), m, lab
        psi[i, j] = row.psi.transpose("direction").values
        sym_here[i, j] = str(row.symmetry.values)
        amb[i, j] = bool(row.ambiguous)

    prev = {}  # j -> (group key, shape) at the last diameter where mode j was tracked
    for j, lab in enumerate(labels):
        store(0, j, lab, 1.0)
        prev[j] = (key(cm0, lab), runs[0][2][lab][1])
    for i in range(1, nd):
        cm, shapes = runs[i][1], runs[i][2]
        cands_all = [(str(k), key(cm, str(k))) for k in cm.mode.values]
        for grp in sorted({v[0] for v in prev.values()}):
            rows = [j for j in prev if prev[j][0] == grp]
            cands = [k for k, kk in cands_all if kk == grp]
            if not cands:
                for j in rows:
                    del prev[j]
                continue
            M = np.array([[mac(prev[j][1], shapes[k][1]) for k in cands] for j in rows])
            r_idx, c_idx = linear_sum_assignment(-M)
            assigned = dict(zip(r_idx, c_idx))
            for a, j in enumerate(rows):
                c = assigned.get(a)
                if c is None or M[a, c] < min_mac:
                    del prev[j]
                    continue
                store(i, j, cands[c], float(M[a, c]))
                prev[j] = (grp, shapes[cands[c]][1])
    per_d = lambda k: np.array([float(r[0].attrs[k]) for r in runs])  # noqa: E731
    c0 = cm0.sel(mode=labels)
    return xr.Dataset(
        {"frequency": (("diameter", "mode"), freq, {"units": "Hz", "long_name": "natural frequency (wheelset FE)"}),
         "modal_mass": (("diameter", "mode"), mass, {"units": "kg", "long_name": "modal mass at the contact for "
                                                                                 "the psi normalisation"}),
         "psi": (("diameter", "mode", "direction"), psi,
                 {"units": "1", "convention": cm0.psi.attrs.get("convention", "")}),
         "mac": (("diameter", "mode"), macs, {"units": "1", "long_name": "MAC with the previous diameter"}),
         "label_here": (("diameter", "mode"), here.astype(str)),
         "symmetry_here": (("diameter", "mode"), sym_here.astype(str)),
         "ambiguous": (("diameter", "mode"), amb),
         "polar_inertia": ("diameter", per_d("polar_inertia"), {"units": "kg m2", "long_name": "one wheel"}),
         "contact_r": ("diameter", per_d("contact_r"), {"units": "m"}),
         "mass": ("diameter", per_d("mass"), {"units": "kg", "long_name": "one wheel"})},
        coords={"diameter": ("diameter", d, {"units": "m", "long_name": "tread diameter at the contact"}),
                "mode": labels, "direction": [1, 2, 3], "n": ("mode", c0.n.values.astype(int)),
                "family": ("mode", [str(x) for x in c0.family.values]),
                "symmetry": ("mode", [str(x) for x in c0.symmetry.values])},
        attrs={"fe": "wheelset",
               "wear_model": "profile (tread and flange) moved radially inwards, rim underside, web, hub and axle "
                             "kept (workbench.wheelfe.sweep.worn_geometry)",
               "tracking": "MAC of the FE shapes between consecutive diameters, one-to-one per (n, shape "
                           "symmetry) (Hungarian), frozen mesh topology (workbench.wheelfe.wheelset_sweep)",
               "min_mac": float(min_mac), "n_max": int(n_max), "f_max": float(f_max),
               "label_f_max": float(label_f_max), "element_size": float(element_size),
               "merge_split": float(merge_split),
               **{f"wheel_{k}": float(v) for k, v in g.wheel.to_dict().items()},
               **{f"axle_{k}": float(v) for k, v in g.axle.to_dict().items()},
               **{f"material_{k}": float(v) for k, v in material.to_dict().items()}},
    )


def _key(geometry, material, diameters, n_max, f_max, label_f_max, element_size, merge_split, min_mac) -> str:
    payload = dict(version=WHEELSET_SWEEP_VERSION, source=_source_hash(), wheel=geometry.wheel.to_dict(),
                   axle=geometry.axle.to_dict(), material=material.to_dict(), diameters=[float(x) for x in diameters],
                   n_max=int(n_max), f_max=float(f_max), label_f_max=float(label_f_max),
                   element_size=float(element_size), merge_split=float(merge_split), min_mac=float(min_mac))
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=float).encode()).hexdigest()[:20]


def cached_wheelset_sweep(geometry: WheelsetGeometry | None = None, material: Material | None = None,
                          diameters: Sequence[float] = DEFAULT_DIAMETERS, n_max: int = 10, f_max: float = 7.5e3,
                          label_f_max: float = 6.5e3, element_size: float = WHEELSET_ELEMENT_SIZE,
                          merge_split: float = 2e-3, min_mac: float = 0.5, disk: bool | str | Path = True
                          ) -> xr.Dataset:
    """The memoised :func:`wheelset_diameter_sweep` (memory and a checksummed disk cache, module docstring).

    Parameters
    ----------
    geometry, material, diameters, n_max, f_max, label_f_max, element_size, merge_split, min_mac
        As :func:`wheelset_diameter_sweep`.
    disk : bool, str or Path
        True: the cache under ``sweep.cache_dir()``; a path: that directory; False: memory only.

    Returns
    -------
    xarray.Dataset
        The sweep (shared between callers: ``.copy()`` before modifying).
    """
    g = geometry or WheelsetGeometry()
    m = material or Material()
    return _cached(g, m, tuple(float(x) for x in diameters), int(n_max), float(f_max), float(label_f_max),
                   float(element_size), float(merge_split), float(min_mac),
                   str(disk) if not isinstance(disk, bool) else disk)


@functools.lru_cache(maxsize=4)
def _cached(geometry, material, diameters, n_max, f_max, label_f_max, element_size, merge_split, min_mac, disk):
    k = _key(geometry, material, diameters, n_max, f_max, label_f_max, element_size, merge_split, min_mac)
    path = None
    if disk is not False:
        path = (cache_dir() if disk is True else Path(disk)) / f"wheelset_sweep_{k}.nc"
        cached = _read_cache(path)
        if cached is not None:
            cached.attrs["cache_key"] = k
            return cached
    ds = wheelset_diameter_sweep(diameters, geometry, material, n_max, f_max, label_f_max, element_size,
                                 merge_split, min_mac)
    ds.attrs["cache_key"] = k
    if path is not None:
        _write_cache(ds, path)
    return ds
