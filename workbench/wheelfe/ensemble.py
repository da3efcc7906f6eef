"""An ensemble of wheelset geometries consistent with the modal test, each with its modal model over the diameter.

Posterior.  The updating (``wheelset_update.update_wheelset``) ends at x* (scaled parameters in [0, 1]) with
residuals r (m modes) and Jacobian J.  The linearised (Laplace) posterior of the parameters under Gaussian
residuals of a common, unknown standard deviation is ``x ~ N(x*, s^2 (J^T J)^-1)`` with ``s^2 = |r|^2 / (m - p)``
(Bates & Watts, Nonlinear Regression Analysis, Ch. 2; the residual scale is the FE's model error against Table 2,
not the test's measurement error, which is far smaller).  Directions that the modes hardly constrain (small
singular values of J) would get unbounded spreads: their standard deviation is capped at ``max_std`` (half the
parameter box by default, i.e. "anything in the plausible range"), and samples outside the box are rejected
(``posterior_samples``).  Each member is then solved by the FE; its own RMS error against Table 2 is recorded
(``rms_pct``), so the ensemble shows how far the linearisation holds.

Members.  For every member and every diameter of ``ENSEMBLE_DIAMETERS`` (916 -> 870 mm, the wear model of
``sweep.worn_geometry``) the half wheelset is solved for n = 0, 1 (both symmetries) and n = 2..10 (symmetric half:
the antisymmetric partners of n >= 2 coincide to < 1e-4, so each is a merged wheel mode with half the modal mass,
``wheelset.contact_modes``).  Every mode is identified with a mode of the REFERENCE model (the updated geometry at
916 mm) by MAC of the shapes (Hungarian assignment per n and symmetry; the mesh topology is frozen at the updating's
start, so shape vectors of all members and diameters are comparable); a match with MAC < ``min_mac`` is NaN.

Dataset (``build_ensemble``): dims (member, diameter, mode, direction): ``frequency`` [Hz], ``modal_mass`` [kg],
``psi`` [1] (contact 105 mm from the back of the flange, the modal model's convention), ``mac`` (with the reference
shape); per member ``rms_pct`` / ``max_pct`` against Table 2 and the parameters (``param_<name>``); coords ``n``,
``symmetry``, ``table2`` (the measured label of the reference's matched modes) over mode.  Cached on disk
(netCDF under ``sweep.cache_dir()``) with a sha256 checksum in a JSON manifest next to it; ``load_ensemble`` refuses a
file whose checksum does not match.  ``ensemble_modes(ens, member, diameter)`` returns one member's modal model at a
diameter (linear between sweep nodes), ``sample_modes`` draws members at random.
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from pathlib import Path

import numpy as np
import xarray as xr
from scipy.optimize import linear_sum_assignment

from ..errors import DataError, ModelError, Problem
from ..ranges import RANGES
from .contact import contact_amplitudes
from .sweep import D_MAX, D_MIN, _source_hash, cache_dir, worn_geometry
from .wheelset import SYMMETRIES, WheelsetGeometry, _sorted_shapes, solve_wheelset
from .wheelset_update import WheelsetUpdate, apply_parameters, load_update

__all__ = [
    "ENSEMBLE_DIAMETERS",
    "posterior_samples",
    "member_modes",
    "build_ensemble",
    "cached_ensemble",
    "load_ensemble",
    "ensemble_modes",
    "squeal_labels",
    "sample_modes",
]

#: Diameters [m] of each member's sweep: 916 -> 870 mm in 6 nodes (9.2 mm apart).
ENSEMBLE_DIAMETERS = tuple(float(x) for x in np.round(np.linspace(D_MAX, D_MIN, 6), 7))
ENSEMBLE_VERSION = 1


def posterior_samples(update: WheelsetUpdate, n_members: int = 32, seed: int = 0, max_std: float = 0.5,
                      max_tries: int = 100000) -> np.ndarray:
    """Members of the linearised posterior of an updating result, in scaled parameters (module docstring).

    Parameters
    ----------
    update : WheelsetUpdate
        The updating result (final x, Jacobian, residuals in scaled variables).
    n_members : int
        Number of members; member 0 is the updated geometry itself.
    seed : int
        Random seed.
    max_std : float
        Cap of the standard deviation per principal direction [fraction of the box].
    max_tries : int
        Rejection-sampling budget.

    Returns
    -------
    numpy.ndarray
        (n_members, p) scaled parameters in [0, 1].
    """
    lo, hi = update.lower, update.upper
    x0 = (np.array([update.final[p] for p in update.parameters]) - lo) / (hi - lo)
    J, r = update.jacobian, update.residuals
    m, p = J.shape
    s2 = float(r @ r) / max(m - p, 1)
    _, sv, vt = np.linalg.svd(J, full_matrices=False)
    std = np.minimum(np.sqrt(s2) / np.maximum(sv, 1e-300), max_std)
    rng = np.random.default_rng(seed)
    out = [x0]
    tries = 0
    while len(out) < n_members:
        if tries >= max_tries:
            raise ModelError("posterior", f"only {len(out)} of {n_members} samples inside the box after "
                                          f"{max_tries} tries")
        z = rng.standard_normal(p)
        x = x0 + vt.T @ (std * z)
        tries += 1
        if np.all((x >= 0) & (x <= 1)):
            out.append(x)
    return np.array(out)


def _contact_rows(sol, node: int, symmetries_by_n: dict) -> list[dict]:
    """Contact amplitudes and modal masses of every mode of a partial wheelset solution (module docstring)."""
    rows = []
    for s in dict.fromkeys(sol.symmetry):
        for i, (n, f, shp) in enumerate(_sorted_shapes(sol.of(s))):
            a = contact_amplitudes(n, shp, node)
            k = int(np.argmax(np.abs(a)))
            scale = 1.0 / a[k] if abs(a[k]) > 1e-9 * np.max(np.abs(shp)) else 1.0
            mass = 2.0 * scale**2  # whole wheelset (half model shapes are mass-normalised on the half)
            merged = n >= 2 and len(symmetries_by_n.get(n, ())) == 1
            rows.append(dict(n=n, symmetry="s+a" if merged else s, f=f, psi=a * scale,
                             mass=mass / 2 if merged else mass, shape=shp, solve_symmetry=s))
    return rows


def _cases():
    return [(0, s) for s in SYMMETRIES] + [(1, s) for s in SYMMETRIES] + [(n, "s") for n in range(2, 11)]


def member_modes(geometry, material, divisions, element_size: float = 0.012, f_max: float = 7.5e3) -> list[dict]:
    """All contact modes of one wheelset (n = 0..10, module docstring) with their shapes.

    Parameters
    ----------
    geometry : WheelsetGeometry
        The member (at its diameter).
    material : Material
        Its material.
    divisions : dict
        Frozen topology (``wheelset.wheelset_divisions``).
    element_size : float
        Element size [m] (used only when ``divisions`` is None).
    f_max : float
        Solve up to this frequency [Hz].

    Returns
    -------
    list of dict
        Per mode: n, symmetry, f [Hz], psi (3,), mass [kg], shape (n_nodes, 3), solve_symmetry.
    """
    cases = _cases()
    sol = solve_wheelset(geometry, f_max=f_max, material=material, element_size=element_size, divisions=divisions,
                         cases=cases)
    by_n: dict = {}
    for n, s in cases:
        by_n.setdefault(n, set()).add(s)
    return _contact_rows(sol, sol.mesh.points["contact"], by_n)


def _mac(a, b) -> float:
    a, b = np.ravel(a), np.ravel(b)
    return float((a @ b) ** 2 / ((a @ a) * (b @ b)))


def _identify(rows: list[dict], ref: list[dict], min_mac: float) -> list[tuple[int, float]]:
    """For each reference mode the index of the matching row and its MAC (-1, nan when unmatched)."""
    out = [(-1, np.nan)] * len(ref)
    groups: dict = {}
    for j, r in enumerate(ref):
        groups.setdefault((r["n"], r["solve_symmetry"]), []).append(j)
    for key, js in groups.items():
        idx = [i for i, r in enumerate(rows) if (r["n"], r["solve_symmetry"]) == key]
        if not idx:
            continue
        C = np.array([[_mac(ref[j]["shape"], rows[i]["shape"]) for i in idx] for j in js])
        ri, ci = linear_sum_assignment(-C)
        for a, b in zip(ri, ci):
            if C[a, b] >= min_mac:
                out[js[a]] = (idx[b], float(C[a, b]))
    return out


def build_ensemble(update: WheelsetUpdate, n_members: int = 32, seed: int = 0,
                   diameters=ENSEMBLE_DIAMETERS, element_size: float = 0.012, f_ref_max: float = 6.5e3,
                   min_mac: float = 0.5, max_std: float = 0.5, log=None) -> xr.Dataset:
    """Sample the posterior, solve every member at every diameter and identify its modes with the reference's.

    Parameters
    ----------
    update : WheelsetUpdate
        The updating result (``wheelset_update.update_wheelset`` / ``load_update``).
    n_members : int
        Members (member 0 = the updated geometry).
    seed : int
        Random seed of the posterior samples.
    diameters : sequence of float
        Tread diameters [m], the first the unworn one of the updated geometry.
    element_size : float
        Wheel element size [m] if the update has no frozen divisions.
    f_ref_max : float
        Modes of the reference (updated geometry at the first diameter) up to this frequency [Hz] are tracked.
    min_mac : float
        Smallest MAC [1] of an identification.
    max_std : float
        ``posterior_samples`` cap.
    log : callable, optional
        Called with a progress line (str).

    Returns
    -------
    xarray.Dataset
        The ensemble (module docstring).
    """
    t0 = time.perf_counter()
    X = posterior_samples(update, n_members, seed, max_std)
    lo, hi = update.lower, update.upper
    g_ref, m_ref = update.geometry, update.material
    if abs(diameters[0] - g_ref.wheel.diameter) > 1e-9:
        raise ModelError("diameters", "the first diameter must be the updated geometry's")
    divisions = update.divisions
    ref_all = member_modes(g_ref, m_ref, divisions, element_size)
    ref = [r for r in ref_all if r["f"] <= f_ref_max]
    # Table 2 label of the reference modes: the updating's final match (tracked FE modes), by frequency
    table2 = [""] * len(ref)
    for lab, row in update.table.iterrows():
        f = float(row["fe_final"])
        if np.isfinite(f):
            j = int(np.argmin([abs(r["f"] - f) for r in ref]))
            if abs(ref[j]["f"] - f) <= 1e-6 * f + 0.05:
                table2[j] = str(lab)
    nm, nd = len(ref), len(diameters)
    freq = np.full((n_members, nd, nm), np.nan)
    mass = np.full((n_members, nd, nm), np.nan)
    psi = np.full((n_members, nd, nm, 3), np.nan)
    macs = np.full((n_members, nd, nm), np.nan)
    rms = np.full(n_members, np.nan)
    mx = np.full(n_members, np.nan)
    meas = {str(k): float(v) for k, v in update.table["measured"].items()}
    params = lo + X * (hi - lo)
    for k in range(n_members):
        g, m = apply_parameters(g_ref, m_ref, dict(zip(update.parameters, params[k])))
        for i, D in enumerate(diameters):
            gw = WheelsetGeometry(worn_geometry(g.wheel, float(D)), g.axle) if i else g
            rows = member_modes(gw, m, divisions, element_size)
            for j, (idx, mac) in enumerate(_identify(rows, ref, min_mac)):
                if idx >= 0:
                    r = rows[idx]
                    freq[k, i, j], mass[k, i, j], psi[k, i, j], macs[k, i, j] = r["f"], r["mass"], r["psi"], mac
            if i == 0:
                e = [100 * (freq[k, 0, j] / meas[table2[j]] - 1) for j in range(nm) if table2[j]]
                e = [x for lab, x in zip([t for t in table2 if t], e) if lab != "(0,C)"]
                rms[k] = float(np.sqrt(np.nanmean(np.square(e))))
                mx[k] = float(np.nanmax(np.abs(e)))
        if log:
            log(f"member {k + 1}/{n_members}: rms {rms[k]:.2f} %, max {mx[k]:.2f} % against Table 2 "
                f"({time.perf_counter() - t0:.0f} s)")
    labels = _reference_labels(ref, table2)
    ds = xr.Dataset(
        dict(frequency=(("member", "diameter", "mode"), freq, {"units": "Hz"}),
             modal_mass=(("member", "diameter", "mode"), mass, {"units": "kg", "long_name": "modal mass (whole "
                                                                                         "wheelset) for psi"}),
             psi=(("member", "diameter", "mode", "direction"), psi, {"units": "1"}),
             mac=(("member", "diameter", "mode"), macs, {"units": "1", "long_name": "MAC with the reference shape"}),
             rms_pct=("member", rms, {"units": "%", "long_name": "RMS error against Table 2 excl. (0,C)"}),
             max_pct=("member", mx, {"units": "%"}),
             **{f"param_{p}": ("member", params[:, i], {"units": "Pa" if p == "youngs_modulus" else "m"})
                for i, p in enumerate(update.parameters)}),
        coords=dict(member=np.arange(n_members), diameter=("diameter", np.asarray(diameters, float), {"units": "m"}),
                    mode=labels, direction=[1, 2, 3], n=("mode", [r["n"] for r in ref]),
                    symmetry=("mode", [r["symmetry"] for r in ref]), table2=("mode", table2)),
        attrs=dict(title="ensemble of wheelset modal models consistent with Table 2 (workbench.wheelfe.ensemble)",
                   posterior="linearised (Laplace) around the updating result, std capped at "
                             f"{max_std:g} of the box per principal direction, box-truncated",
                   rule=update.rule, update_rms_pct=update.rms_final, seed=int(seed), min_mac=float(min_mac),
                   wear_model="profile moved radially inwards, rim underside kept (sweep.worn_geometry)",
                   seconds=time.perf_counter() - t0, contact="105 mm from the back of the flange",
                   convention="psi as the modal model (workbench.wheelfe.contact.CONVENTION)"))
    return ds


def _reference_labels(ref: list[dict], table2: list[str]) -> list[str]:
    """Unique labels of the reference modes: the Table 2 label where matched, else "<n><sym>_<k>" in order."""
    out, seen = [], {}
    for r, t in zip(ref, table2):
        if t:
            out.append(t)
            continue
        base = f"n{r['n']}{r['symmetry']}"
        seen[base] = seen.get(base, 0) + 1
        out.append(f"{base}_{seen[base]}")
    return out


def _key(update: WheelsetUpdate, n_members, seed, diameters, element_size, max_std) -> str:
    payload = dict(version=ENSEMBLE_VERSION, source=_source_hash(), final=update.final, rule=update.rule,
                   jac=np.round(update.jacobian, 12).tolist(), res=np.round(update.residuals, 12).tolist(),
                   n=int(n_members), seed=int(seed), d=[float(x) for x in diameters], h=float(element_size),
                   max_std=float(max_std))
    return hashlib.sha256(json.dumps(payload, sort_keys=True, default=float).encode()).hexdigest()[:20]


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def cached_ensemble(update, n_members: int = 32, seed: int = 0, diameters=ENSEMBLE_DIAMETERS,
                    element_size: float = 0.012, max_std: float = 0.5, folder=None, log=None) -> xr.Dataset:
    """The ensemble of ``build_ensemble``, from the on-disk cache when it is there (checksum-verified).

    Parameters
    ----------
    update : WheelsetUpdate or str or Path
        The updating result or its JSON file (``wheelset_update.save_update``).
    n_members, seed, diameters, element_size, max_std
        As ``build_ensemble``.
    folder : str or Path, optional
        Cache directory (default ``sweep.cache_dir()``).
    log : callable, optional
        Progress lines while building.

    Returns
    -------
    xarray.Dataset
        The ensemble; attrs ``cache_key``, ``sha256`` and ``path`` of the cached file.
    """
    if not isinstance(update, WheelsetUpdate):
        update = load_update(update)
    key = _key(update, n_members, seed, diameters, element_size, max_std)
    folder = Path(folder) if folder is not None else cache_dir()
    path = folder / f"ensemble_{key}.nc"
    if path.exists() and path.with_suffix(".json").exists():
        return load_ensemble(path)
    ds = build_ensemble(update, n_members, seed, diameters, element_size, max_std=max_std, log=log)
    ds.attrs["cache_key"] = key
    folder.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".tmp{os.getpid()}")
    ds.to_netcdf(tmp, engine="h5netcdf")
    os.replace(tmp, path)
    digest = _sha256(path)
    path.with_suffix(".json").write_text(json.dumps(dict(file=path.name, sha256=digest, cache_key=key,
                                                         n_members=int(n_members), seed=int(seed)), indent=1))
    return load_ensemble(path)


def load_ensemble(path) -> xr.Dataset:
    """Read a cached ensemble, verifying its sha256 against the JSON manifest next to it.

    Parameters
    ----------
    path : str or Path
        The ``ensemble_<key>.nc`` file.

    Returns
    -------
    xarray.Dataset
        The ensemble (loaded into memory), attrs ``sha256`` and ``path``.
    """
    path = Path(path)
    manifest = path.with_suffix(".json")
    if not manifest.exists():
        raise DataError([Problem(str(path), None, "manifest", None, "an ensemble file needs its .json manifest "
                                                                    "(sha256)")])
    want = json.loads(manifest.read_text())["sha256"]
    got = _sha256(path)
    if got != want:
        raise DataError([Problem(str(path), None, "sha256", got, f"checksum does not match the manifest ({want})")])
    with xr.open_dataset(path, engine="h5netcdf") as f:
        ds = f.load()
    ds.attrs.update(sha256=got, path=str(path))
    return ds


_MASS_MAX = RANGES["modal_mass"].high     # kg (1e6)


def ensemble_modes(ens: xr.Dataset, member: int, diameter: float | None = None) -> xr.Dataset:
    """One member's modal model of the contact at a diameter (linear between the sweep's diameters).

    Parameters
    ----------
    ens : xarray.Dataset
        ``build_ensemble`` / ``load_ensemble`` output.
    member : int
        Member index.
    diameter : float, optional
        Tread diameter [m] inside the sweep (default the first, unworn).

    Returns
    -------
    xarray.Dataset
        frequency [Hz], damping_ratio (NaN), modal_mass [kg], psi (mode, direction), coords n, family, symmetry,
        table2, ensemble_label (the ensemble's own name); labels of the paper's kind (``squeal_labels``), so
        that the squeal model takes it once damping is set (``physics.wheel.with_paper_rules``); modes not
        identified at that diameter are dropped, and so are modes with almost no motion at the contact (modal
        mass there above 1e6 kg, the squeal model's range; named in ``attrs["dropped_no_contact"]``).
    """
    d = ens.diameter.values
    D = float(d[0] if diameter is None else diameter)
    if not (d.min() - 1e-12 <= D <= d.max() + 1e-12):
        raise ModelError("diameter", f"{D} m is outside the ensemble's sweep [{d.min()}, {d.max()}] m")
    order = np.argsort(d)
    ds_ = d[order]
    j = int(np.clip(np.searchsorted(ds_, D) - 1, 0, len(ds_) - 2))
    ia, ib = int(order[j]), int(order[j + 1])
    w = float((D - d[ia]) / (d[ib] - d[ia]))
    e = ens.isel(member=int(member))
    pa, pb = e.psi.values[ia], e.psi.values[ib]
    sign = np.sign(np.einsum("ij,ij->i", pa, pb))
    sign[sign == 0] = 1
    phi = (1 - w) * pa / np.sqrt(e.modal_mass.values[ia])[:, None] + \
        w * sign[:, None] * pb / np.sqrt(e.modal_mass.values[ib])[:, None]
    c = phi[np.arange(len(phi)), np.argmax(np.abs(np.nan_to_num(phi)), axis=1)]
    f = (1 - w) * e.frequency.values[ia] + w * e.frequency.values[ib]
    keep = np.isfinite(f) & np.isfinite(c) & (c != 0)
    # a mode with (almost) no motion at the contact: its modal mass there exceeds the squeal model's declared
    # range (workbench.ranges "modal_mass", 1e6 kg: a receptance residue psi^2/m below 1e-6 1/kg, 1e-4 of a
    # 100 kg squeal mode's); it adds nothing to the contact mobilities and is dropped, named in the attrs
    mass = 1.0 / np.where(keep, c, 1.0) ** 2
    heavy = keep & (mass > _MASS_MAX)
    keep &= ~heavy
    labels, family = squeal_labels(ens)
    out = xr.Dataset(
        dict(frequency=("mode", f[keep], {"units": "Hz"}),
             damping_ratio=("mode", np.full(int(keep.sum()), np.nan), {"units": "1"}),
             modal_mass=("mode", mass[keep], {"units": "kg"}),
             psi=(("mode", "direction"), (phi / c[:, None])[keep], {"units": "1"})),
        coords=dict(mode=np.asarray(labels)[keep], direction=[1, 2, 3], n=("mode", ens.n.values[keep]),
                    family=("mode", np.asarray(family)[keep]), symmetry=("mode", ens.symmetry.values[keep]),
                    table2=("mode", ens.table2.values[keep]), ensemble_label=("mode", ens.mode.values[keep])),
        attrs=dict(member=int(member), diameter=D, rms_pct=float(e.rms_pct),
                   label_rule="Table 2 label where matched; otherwise (n,C), (n,R) or (n,0) by the largest |psi| "
                              "of the reference (member 0, first diameter) at the contact, with a variant #k >= 2 "
                              "(the number m of nodal circles of an axial mode is not known from the contact)",
                   dropped_no_contact=", ".join(np.asarray(labels)[heavy]) or "none"))
    return out


def squeal_labels(ens: xr.Dataset) -> tuple[list[str], list[str]]:
    """Mode labels of the paper's kind (``workbench.labels``) for the ensemble's modes, and their families.

    A mode identified with a Table 2 mode takes its label; any other takes ``(n,C)``, ``(n,R)`` or ``(n,0)`` by the
    direction of the largest |psi| of the reference (member 0, first diameter: 1 circumferential, 3 radial, 2 axial)
    with a variant suffix ``#k``, k >= 2 in order of frequency, so that no such label is taken for a Table 2 mode
    or for the paper's special modes (``(0,0)``, ``(1,R)``, whose rules in ``physics.wheel.with_paper_rules`` then
    do not apply).

    Parameters
    ----------
    ens : xarray.Dataset
        ``build_ensemble`` / ``load_ensemble`` output.

    Returns
    -------
    (list of str, list of str)
        Labels and families over ``ens.mode``.
    """
    from ..labels import format_mode_label, parse_mode_label
    psi = ens.psi.isel(member=0, diameter=0).transpose("mode", "direction").values
    f = ens.frequency.isel(member=0, diameter=0).values
    names = {1: "circumferential", 2: "axial", 3: "radial"}
    labels, family = [""] * ens.sizes["mode"], [""] * ens.sizes["mode"]
    used = {str(t) for t in ens.table2.values if str(t)}
    count: dict = {}
    for k in np.argsort(np.where(np.isfinite(f), f, np.inf), kind="stable"):
        t = str(ens.table2.values[k])
        if t:
            labels[k], family[k] = t, parse_mode_label(t).family
            continue
        d = int(np.nanargmax(np.abs(np.nan_to_num(psi[k])))) + 1 if np.any(np.isfinite(psi[k])) else 2
        fam = names[d]
        base = format_mode_label(int(ens.n.values[k]), fam, 0 if fam == "axial" else -1)
        v = count.get(base, 1) + 1
        while f"{base}#{v}" in used:
            v += 1
        count[base] = v
        labels[k], family[k] = f"{base}#{v}", fam
        used.add(labels[k])
    return labels, family


def sample_modes(ens: xr.Dataset, rng, diameter: float | None = None, size: int = 1) -> list[xr.Dataset]:
    """Random members' modal models (uniform over the members) at a diameter.

    Parameters
    ----------
    ens : xarray.Dataset
        The ensemble.
    rng : numpy.random.Generator
        Random generator.
    diameter : float, optional
        Tread diameter [m].
    size : int
        Number of draws.

    Returns
    -------
    list of xarray.Dataset
        ``ensemble_modes`` of the drawn members.
    """
    ks = rng.integers(0, ens.sizes["member"], size=size)
    return [ensemble_modes(ens, int(k), diameter) for k in ks]
