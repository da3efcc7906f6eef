"""Stability against the direction of the resultant creep force and the friction level (paper Sec. 7, Fig. 21).

Constant friction along the resultant direction phi (Eq. 18)::

    H(phi, mu, omega) = mu B_phi(omega),    B_phi = -Y_3r / Y_33,    Y_3r = c Y31 + s Y32,   (c, s) = e_r(phi)

with ``e_r = (-cos phi, sin phi)`` (``workbench.squeal.loopgain.direction_vectors``: phi is the angle of the creep
force on the wheel from the running direction towards the wheel's flange side, -e2; phi = 180 deg is pure
longitudinal creep with positive creepage, Eq. 11; 90 deg underradial, 270 deg overradial).  Directions are in
rad in the API (``phi``); degrees appear only at the CSV/CLI edges.
H is linear in mu, so the Nyquist crossings (Im B_phi = 0) do not depend on mu: per direction they are found once,
and a crossing is unstable at friction mu >= 0 when ``mu Re B_phi > 1``, i.e. its critical friction is
``1 / Re B_phi`` (crossings with Re B <= 0 are never unstable for mu >= 0).  The largest loop gain at friction mu
is ``mu max(Re B)`` over the crossings with Re B > 0 and the dominant mode (the paper's "mode with the largest
loop gain") is the one of that crossing -- the same for every mu at which the direction is unstable.
Consequences: ``B_(phi+180) = -B_phi`` (same crossings, Re B of opposite sign), and for the non-rotating wheel
(Y31 = 0) ``B_phi = -s Y32 / Y33`` vanishes at phi = 0 and 180 deg (never unstable) and B_(180-phi) = B_phi.

Refined method (default)
------------------------
1. Feature grid (:func:`direction_grid`: ``features.feature_grid``, the one of the stability charts with a denser
   local grid): a coarse
   uniform base grid (``df_base``, default 1 Hz, ``f_min``..``f_max``); the travelling-wave resonances ``f_w``
   (bandwidth ``b = 2 zeta f_m``) and the contact-coupled resonances (minima of |Y33| between consecutive wave
   resonances, which is where B peaks), each with a local grid of step ``b / 8`` over ``f_w +- 8 b`` merged with
   the sparse offsets out to 60 b (``features.uniform_offsets``).
2. ``U = Im(-Y31/Y33)``, ``V = Im(-Y32/Y33)`` on the feature grid; ``Im B_phi = c U + s V`` for all directions
   at once (blocks of directions) and its sign changes bracket the crossings; crossing pairs hidden between two
   grid points (near-tangencies of the real axis) are bracketed by ``features.hidden_pairs``, as in the
   stability charts.
3. Brackets whose ``Re B_phi`` is > 0 at an end are refined (those <= 0 at both ends are stable for every mu >= 0)
   by the vectorised safeguarded Illinois regula falsi of ``features.refine_brackets`` on the analytic
   ``Im B_phi`` -- every iteration evaluates the mobility operator once, at the trial frequencies of all brackets
   of all directions -- to ``xtol`` (1e-6 Hz);
   ``Re B`` is taken from the analytic B at the root.
4. The best crossing per direction is attributed by the package's one rule (``features.attribute``) applied to
   B_phi: the mode/wave whose contribution changes ``B_phi = -Y_3r/Y33`` the most to first order (through Y_3r
   and through Y33), the same rule as the stability charts' and the mechanism's (at phi = 180 deg and g = 0 they
   name the same mode for the same crossing).

Dense reference (``method="dense"``): the paper's way, a uniform ``df`` grid (0.1 Hz) from ``f_min`` to ``f_max``,
crossings and Re B by linear interpolation between grid points.  It is a reference, not the truth: for modes
whose half-power bandwidth is below the step (zeta f < 0.05 Hz) the 0.1 Hz grid misses crossings and misreads
Re B by several %, where the refined method agrees with a 0.002 Hz grid to < 0.1 % (checked on a random
100-mode model).
"""
from __future__ import annotations

import time

import numpy as np
import pandas as pd
import xarray as xr

from ..errors import ModelError
from ..labels import STABLE, wave_label
from . import features as F
from .loopgain import direction_vectors
from .system import MobilityOperator

__all__ = ["direction_map", "direction_crossings", "direction_grid", "sectors", "DIRECTIONS", "FRICTIONS"]

#: Default directions [rad] of a map: 0, 1, ..., 359 deg.
DIRECTIONS = np.deg2rad(np.arange(0, 360, 1))
#: Default friction levels [1] of a map: 0 to 0.7 (Fig. 21).
FRICTIONS = np.linspace(0, 0.7, 71)
_BLOCK = 2_000_000          # elements per block of (directions x frequencies)
_TWO_PI = 2.0 * np.pi


def _cs(phi):
    c, s = direction_vectors(np.asarray(phi, dtype=float))
    c = np.where(np.abs(c) < 1e-12, 0.0, c)
    s = np.where(np.abs(s) < 1e-12, 0.0, s)
    return c, s


def direction_grid(mobility: MobilityOperator, f_min: float = 1.0, f_max: float = 6000.0, df_base: float = 1.0,
                   points_per_bandwidth: float = 8.0, half_width: float = 8.0) -> np.ndarray:
    """The frequencies of the refined method (module doc, step 1).

    Parameters
    ----------
    mobility : MobilityOperator
        The contact.
    f_min, f_max : float
        The grid spans [f_min, f_max] [Hz].
    df_base : float
        Step [Hz] of the uniform base grid.
    points_per_bandwidth, half_width : float
        The uniform comb around every feature (``features.uniform_offsets``).

    Returns
    -------
    numpy.ndarray
        Strictly increasing frequencies [Hz] in [f_min, f_max].
    """
    if not (0 < f_min < f_max):
        raise ModelError("f_min", f"need 0 < f_min < f_max, got {f_min}, {f_max}")
    return F.feature_grid(mobility, f_max, f_min, base_step=df_base,
                          offsets=F.uniform_offsets(points_per_bandwidth, half_width), operator=False).frequency


def _b_parts(y):
    return -y["Y31"] / y["Y33"], -y["Y32"] / y["Y33"]


def _sign_changes(im):
    """(row, column) of cells [j, j+1] where im changes sign along the last axis (zero counts as negative)."""
    pos = im > 0
    return np.nonzero(pos[:, :-1] != pos[:, 1:])


def _directions(phi) -> np.ndarray:
    """Directions [rad] as a 1-d float array; NaN or infinite directions are a ModelError (never "stable")."""
    try:
        phi = np.atleast_1d(np.asarray(phi, dtype=float))
    except (TypeError, ValueError):
        raise ModelError("phi", f"directions must be numbers [rad], got {phi!r:.60}") from None
    if not np.all(np.isfinite(phi)):
        raise ModelError("phi", f"directions must be finite [rad]; got {phi[~np.isfinite(phi)][:5].tolist()}")
    return phi


def direction_crossings(mobility: MobilityOperator, phi, *, method: str = "refined", f_min: float = 1.0,
                        f_max: float = 6000.0, df: float = 0.1, df_base: float = 1.0, xtol: float = 1e-6,
                        positive_only: bool = True) -> pd.DataFrame:
    """The Nyquist crossings of B_phi = -Y_3r/Y33 (Im B = 0) for every direction.

    Parameters
    ----------
    mobility : MobilityOperator
        The contact.
    phi : array_like
        Directions [rad] of the creep force on the wheel (module doc).
    method : str
        ``refined`` (feature grid and root finder) or ``dense`` (uniform ``df`` grid, linear interpolation).
    f_min, f_max : float
        Frequency range [Hz].
    df : float
        Dense method: step [Hz].
    df_base : float
        Refined method: base grid step [Hz].
    xtol : float
        Refined method: root tolerance [Hz].
    positive_only : bool
        Keep only crossings with Re B > 0 (those that can be unstable for mu >= 0).

    Returns
    -------
    pandas.DataFrame
        One row per crossing: ``phi`` [rad], ``phi_index``, ``frequency`` [Hz], ``re_b`` (Re B at the crossing =
        loop gain per unit friction), ``critical_friction`` = 1/Re B (inf if Re B <= 0).  ``attrs``:
        ``n_frequencies`` (grid size), ``mobility_calls``, ``method``.
    """
    phi = _directions(phi)
    c, s = _cs(phi)
    if method == "refined":
        f = direction_grid(mobility, f_min, f_max, df_base)
    elif method == "dense":
        f = np.arange(f_min, f_max + df / 2, df)
    else:
        raise ModelError("method", f"'refined' or 'dense', got {method!r}")
    b1, b2 = _b_parts(F.mobility_at(mobility, f))

    calls = [1]

    def im_b(x, r):
        """Analytic Im B at frequencies x for directions r (index arrays of equal length); counts the calls."""
        calls[0] += 1
        y1, y2 = _b_parts(F.mobility_at(mobility, x))
        return (c[r] * y1 + s[r] * y2).imag

    rows, lo, hi, re_lo, re_hi, im_lo, im_hi = ([] for _ in range(7))
    block = max(1, _BLOCK // f.size)
    for start in range(0, phi.size, block):
        sl = slice(start, start + block)
        bb = c[sl, None] * b1[None, :] + s[sl, None] * b2[None, :]
        r, j = _sign_changes(bb.imag)
        keep = (bb.real[r, j] > 0) | (bb.real[r, j + 1] > 0) if positive_only else np.ones(r.size, bool)
        r, j = r[keep], j[keep]
        rows.append(r + start)
        lo.append(f[j])
        hi.append(f[j + 1])
        re_lo.append(bb.real[r, j])
        re_hi.append(bb.real[r, j + 1])
        im_lo.append(bb.imag[r, j])
        im_hi.append(bb.imag[r, j + 1])
        if method == "refined":       # crossing pairs between two grid points (features.hidden_pairs)
            hr, hlo, hhi, _ = F.hidden_pairs(lambda x, k: im_b(x, k + start), f, bb,
                                             0.0 if positive_only else -np.inf)
            if hr.size:
                v = im_b(np.concatenate([hlo, hhi]), np.concatenate([hr, hr]) + start)
                rows.append(hr + start)
                lo.append(hlo)
                hi.append(hhi)
                im_lo.append(v[: hr.size])
                im_hi.append(v[hr.size:])
    rows, lo, hi, im_lo, im_hi = (np.concatenate(x) for x in (rows, lo, hi, im_lo, im_hi))
    if method == "dense":
        re_lo, re_hi = np.concatenate(re_lo), np.concatenate(re_hi)
        t = im_lo / (im_lo - im_hi)
        fr = lo + t * (hi - lo)
        re = re_lo + t * (re_hi - re_lo)
    else:
        fr, _ = F.refine_brackets(lambda x, k: im_b(x, rows[k]), lo, hi, im_lo, im_hi, tol=xtol)
        if fr.size:
            y1, y2 = _b_parts(F.mobility_at(mobility, fr))
            re = (c[rows] * y1 + s[rows] * y2).real
            calls[0] += 1
        else:
            re = np.array([], dtype=float)
    with np.errstate(divide="ignore"):
        crit = np.where(re > 0, 1.0 / np.where(re > 0, re, 1.0), np.inf)
    table = pd.DataFrame({"phi": phi[rows], "phi_index": rows, "frequency": fr, "re_b": re,
                          "critical_friction": crit})
    if positive_only:
        table = table[table["re_b"] > 0].reset_index(drop=True)
    table.attrs.update(n_frequencies=int(f.size), mobility_calls=int(calls[0]), method=method)
    return table


def direction_map(mobility: MobilityOperator, phi=DIRECTIONS, mu=FRICTIONS, f_min: float = 1.0,
                  f_max: float = 6000.0, method: str = "refined", df: float = 0.1,
                  df_base: float = 1.0) -> xr.Dataset:
    """Fig. 21: the dominant mode and the largest loop gain over (direction, friction) at constant friction
    (Eq. 18).

    Parameters
    ----------
    mobility : MobilityOperator
        The contact (rotating or not: the facade builds the non-rotating variant).
    phi : array_like
        Directions [rad] of the creep force on the wheel (module doc).
    mu : array_like
        Friction levels [1], >= 0.
    f_min, f_max : float
        Frequency range [Hz].
    method : str
        ``refined`` or ``dense`` (:func:`direction_crossings`).
    df : float
        Dense method: step [Hz].
    df_base : float
        Refined method: base grid step [Hz].

    Returns
    -------
    xarray.Dataset
        Coords ``phi`` [rad] and ``mu`` [1]; ``dominant_mode`` (phi, mu) (``workbench.labels.wave_label``, e.g.
        "(2,C)B", or "stable"),
        ``max_loop_gain`` (phi, mu) (largest Re H > 0 at a Nyquist crossing, 0 if none); per phi
        ``critical_friction`` (smallest mu giving instability, inf if none), ``critical_mode``,
        ``critical_frequency`` [Hz] (nan if none), ``max_re_b`` (largest Re B at a crossing, 0 if none),
        ``n_unstable_crossings`` (crossings with Re B > 0).  attrs: method, timing [s], grid size.
    """
    t0 = time.perf_counter()
    phi = _directions(phi)
    mu = np.atleast_1d(np.asarray(mu, dtype=float))
    bad = ~(np.isfinite(mu) & (mu >= 0))
    if np.any(bad):                                  # NaN is refused, never "stable"
        raise ModelError("mu", f"friction levels must be finite and >= 0; got {mu[bad][:5].tolist()}")
    table = direction_crossings(mobility, phi, method=method, f_min=f_min, f_max=f_max, df=df, df_base=df_base)
    max_re = np.zeros(phi.size)
    f_crit = np.full(phi.size, np.nan)
    count = np.zeros(phi.size, dtype=int)
    if len(table):
        best = table.loc[table.groupby("phi_index")["re_b"].idxmax()]
        max_re[best["phi_index"].values] = best["re_b"].values
        f_crit[best["phi_index"].values] = best["frequency"].values
        cnt = table.groupby("phi_index").size()
        count[cnt.index.values] = cnt.values
    has = max_re > 0
    label = np.full(phi.size, STABLE, dtype=object)
    if np.any(has):
        c, s = _cs(phi[has])
        m, w, _ = F.attribute(mobility, f_crit[has], 0.0, 1.0, c, s)        # the rule on B_phi (g = 0)
        label[has] = [wave_label(a, b) for a, b in zip(m, w)]
    with np.errstate(divide="ignore"):
        crit = np.where(has, 1.0 / np.where(has, max_re, 1.0), np.inf)
    gain = mu[None, :] * max_re[:, None]
    dominant = np.where(gain > 1.0, label[:, None], STABLE).astype(str)
    ds = xr.Dataset(
        {"dominant_mode": (("phi", "mu"), dominant, {"long_name": "mode with the largest loop gain (or stable)"}),
         "max_loop_gain": (("phi", "mu"), gain, {"units": "1", "long_name": "largest Re H at a Nyquist crossing"}),
         "critical_friction": ("phi", crit, {"units": "1", "long_name": "smallest friction giving instability"}),
         "critical_mode": ("phi", label.astype(str), {"long_name": "mode of the least stable crossing"}),
         "critical_frequency": ("phi", f_crit, {"units": "Hz", "long_name": "frequency of the least stable "
                                                                           "crossing"}),
         "max_re_b": ("phi", max_re, {"units": "1", "long_name": "largest Re(-Y3r/Y33) at a crossing"}),
         "n_unstable_crossings": ("phi", count, {"units": "1", "long_name": "crossings with Re B > 0"})},
        coords={"phi": ("phi", phi, {"units": "rad", "long_name": "direction of the resultant creep force on the "
                                                                  "wheel from the running direction"}),
                "mu": ("mu", mu, {"units": "1", "long_name": "friction coefficient (constant)"})})
    ds.attrs.update(method=method, stationary=int(float(mobility.rotation_rate) == 0.0), f_min=f_min, f_max=f_max,
                    n_frequencies=table.attrs.get("n_frequencies", 0),
                    mobility_calls=table.attrs.get("mobility_calls", 0),
                    elapsed_s=time.perf_counter() - t0, equation="Eq. 18: H = -mu Y3r/Y33",
                    convention="phi and e_r = -(cos phi, sin phi): workbench.squeal.loopgain")
    return ds


def sectors(dmap: xr.Dataset, mu: float | None = None) -> pd.DataFrame:
    """Contiguous direction sectors where one mode dominates at one friction level.  Directions are treated as
    circular (a sector through 2 pi / 0 is merged).

    Parameters
    ----------
    dmap : xarray.Dataset
        A :func:`direction_map`.
    mu : float, optional
        Friction level [1] (the nearest of the map's); default the largest of the map (0.7 = "overall").

    Returns
    -------
    pandas.DataFrame
        Columns ``mode``, ``phi_start``, ``phi_end`` [rad] (first and last direction of the sector), ``width``
        [rad] (number of directions x step), ``min_critical_friction`` (over the sector), ``mu``.
    """
    mus = dmap["mu"].values
    mu = float(mus.max()) if mu is None else float(mu)
    k = int(np.argmin(np.abs(mus - mu)))
    lab = dmap["dominant_mode"].isel(mu=k).values.astype(str)
    phi = dmap["phi"].values
    crit = dmap["critical_friction"].values
    step = float(np.median(np.diff(phi))) if phi.size > 1 else _TWO_PI
    runs = []
    start = 0
    for i in range(1, phi.size + 1):
        if i == phi.size or lab[i] != lab[start]:
            runs.append([start, i - 1])
            start = i
    gap = (phi[-1] + step - phi[0]) % _TWO_PI
    circular = phi.size > 1 and min(gap, _TWO_PI - gap) < 1e-9
    if circular and len(runs) > 1 and lab[runs[0][0]] == lab[runs[-1][0]]:
        last = runs.pop()
        runs[0] = [last[0], runs[0][1]]
    rows = []
    for a, b in runs:
        idx = np.arange(a, b + 1) if a <= b else np.r_[np.arange(a, phi.size), np.arange(0, b + 1)]
        rows.append({"mode": lab[a], "phi_start": float(phi[a]), "phi_end": float(phi[b]),
                     "width": float(idx.size * step), "min_critical_friction": float(crit[idx].min()),
                     "mu": float(mus[k])})
    return pd.DataFrame(rows, columns=["mode", "phi_start", "phi_end", "width", "min_critical_friction", "mu"])
