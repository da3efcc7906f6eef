"""The wheel mobility of many rows (paper Eqs. 1-4) on frequency panels: near modes exactly, the rest as a smooth
interpolant, so that a point costs O(modes near it) instead of O(all modes).

The modal sum of Eqs. 1-3 is a sum of simple rational terms ``i omega psi_i psi_j / (2 m d+-)`` whose poles are the
complex roots of ``d+- = w^2 - (omega +- n Omega)^2 + 2 i zeta w (omega +- n Omega) = 0``, i.e.
``omega = i zeta w +- w sqrt(1 - zeta^2) -/+ n Omega`` (four per mode; Eq. 4).  On a panel ``[c - h, c + h]`` of
one row the modes are split in two:

* **near**: a mode with a pole closer than ``beta h`` to the panel centre (complex distance, in Hz) is summed
  exactly at every point (:func:`workbench.physics.wheel.wheel_mobility_rows`' terms, restricted to those modes);
* **far**: the sum of all other modes is analytic in a Bernstein ellipse of parameter
  ``rho >= beta + sqrt(beta^2 - 1)`` (7.9 for ``beta = 4``) around the panel, so its Chebyshev interpolant of
  degree ``n`` at the panel's Chebyshev points converges like ``rho^-n`` (Trefethen, *Approximation Theory and
  Approximation Practice*, Thm. 8.2): with the defaults (``beta = 4``, ``n = 16``) the interpolation error is a
  few 1e-15 of the far part's own size, below the rounding of the exact sum itself near a resonance (``w^2 - u^2``
  loses ``log10(w / (2 |w - u|))`` digits).  The far parts of ``Y11``, ``Y31``, ``Y33`` and, on request, of their
  frequency derivatives (fitted to the exact derivatives at the same points) are evaluated by Clenshaw's
  recurrence.

The rail and the contact springs are added by :func:`workbench.physics.assembly.total_mobility_rows` (``panels=``),
which falls back to the exact sum for points outside every panel.  ``tests/physics/test_panel_rows.py`` checks
the split against the exact sum where it is hardest (many modes, resonances at the panel edges, heavy damping).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ModelError
from .wheel import WheelRows, _inverse_d_derivative

__all__ = ["Panels", "build_panels", "wheel_mobility_panels", "mode_poles", "BETA", "DEGREE"]

BETA = 4.0          # near: a pole within BETA half-widths of the panel centre
DEGREE = 16         # Chebyshev degree of the far part
_NAMES = ("Y11", "Y31", "Y33")


def mode_poles(wheels: WheelRows) -> np.ndarray:
    """The four complex poles of every mode of every row: the roots in frequency of d+ and d- of Eq. 4.

    Parameters
    ----------
    wheels : WheelRows
        The R modal models.

    Returns
    -------
    numpy.ndarray
        Complex (R, M, 4) [Hz]: ``(i zeta w +- w sqrt(1 - zeta^2) -/+ n Omega) / 2 pi`` (d+ roots, then d-).
    """
    w, z = np.asarray(wheels.omega, float), np.asarray(wheels.zeta, float)
    sh = wheels._terms["shift"]
    root = w * np.sqrt((1.0 - z * z).astype(complex))
    u = 1j * z * w
    p = np.stack([u + root - sh, u - root - sh, u + root + sh, u - root + sh], axis=-1)
    return p / (2 * np.pi)


def _inverse_d_pair(om, w2, zw, sh, derivative):
    """Real and imaginary parts of 1/d at ``u = omega +/- shift`` (the two travelling waves of Eqs. 1-4:
    ``d = w2 - u^2 + i zw u``), and their frequency derivatives (None without ``derivative``); arrays broadcast."""
    inv = []
    for sign in (1.0, -1.0):
        u = om + sign * sh
        a = w2 - u * u
        b = zw * u
        q = 1.0 / (a * a + b * b)
        inv.append((a * q, -b * q, u))
    (pr, pi, pu), (mr, mi, mu) = inv
    if not derivative:
        return pr, pi, mr, mi, None, None
    return pr, pi, mr, mi, _inverse_d_derivative(pr, pi, pu, zw), _inverse_d_derivative(mr, mi, mu, zw)


def _sums(omega, r, t, slots, scale, names, derivative, chunk=2048):
    """Eqs. 1 and 3 summed over the given slots of each point's row: ``slots`` (P, K) slot indices (or None: all M
    slots; or the string "given": ``t`` holds the (P, K) slot constants of every point already), ``scale`` (P, K)
    factors of the weights, or (per-panel factors, panel of each point), or None.  Returns complex sums per name
    (and ``d`` + name)."""
    P = omega.size
    out = {k: np.empty(P, complex) for k in names}
    if derivative:
        out.update({"d" + k: np.empty(P, complex) for k in names})
    wkey = {"Y11": "w11", "Y31": "w31", "Y33": "w33"}
    for s in range(0, P, chunk):
        sl = slice(s, s + chunk)
        om, rr = omega[sl], r[sl]
        if slots is None:
            gather = lambda a: a[rr]                                   # noqa: E731
        elif isinstance(slots, str):
            gather = lambda a: a[sl]                                   # noqa: E731
        else:
            ss = slots[sl]
            gather = lambda a: a[rr[:, None], ss]                      # noqa: E731
        w2, zw, sh = gather(t["w2"]), gather(t["zw"]), gather(t["shift"])
        pr, pi, mr, mi, dp, dm = _inverse_d_pair(om[:, None], w2, zw, sh, derivative)
        if isinstance(scale, tuple):                  # (per-panel factors (Np, M), panel of each point (P,))
            sc = scale[0][scale[1][sl]]
        else:
            sc = None if scale is None else scale[sl]
        for k in names:
            w = gather(t[wkey[k]])
            if sc is not None:
                w = w * sc
            if k == "Y31":       # Eq. 3: w (1/d+ - 1/d-)
                re = np.einsum("pm,pm->p", pr - mr, w)
                im = np.einsum("pm,pm->p", pi - mi, w)
                out[k][sl] = om * (re + 1j * im)
                if derivative:
                    dre = np.einsum("pm,pm->p", dp[0] - dm[0], w)
                    dim = np.einsum("pm,pm->p", dp[1] - dm[1], w)
                    out["d" + k][sl] = 2 * np.pi * ((re + 1j * im) + om * (dre + 1j * dim))
            else:                # Eq. 1: i w (1/d+ + 1/d-)
                re = np.einsum("pm,pm->p", pr + mr, w)
                im = np.einsum("pm,pm->p", pi + mi, w)
                out[k][sl] = 1j * om * (re + 1j * im)
                if derivative:
                    dre = np.einsum("pm,pm->p", dp[0] + dm[0], w)
                    dim = np.einsum("pm,pm->p", dp[1] + dm[1], w)
                    out["d" + k][sl] = 2j * np.pi * ((re + 1j * im) + om * (dre + 1j * dim))
    return out


def _chebyshev_points(degree):
    theta = np.pi * (np.arange(degree + 1) + 0.5) / (degree + 1)
    return np.cos(theta), np.cos(np.outer(np.arange(degree + 1), theta)) * (2.0 / (degree + 1))


@dataclass(frozen=True, eq=False)
class Panels:
    """Frequency panels of many rows with their near modes and the Chebyshev coefficients of the far part.

    Parameters
    ----------
    wheels : WheelRows
        The R modal models.
    row : numpy.ndarray
        Row of each panel (Np,), panels sorted by (row, lo) and disjoint within a row (they may touch).
    lo, hi : numpy.ndarray
        Panel ends [Hz] (Np,).
    near : numpy.ndarray
        (Np, K) slot indices of the near modes (padded).
    near_ok : numpy.ndarray
        (Np, K) float: 1 for a near mode, 0 for padding.
    coef : numpy.ndarray
        (Np, n + 1, 6) Chebyshev coefficients of the far part of Y11, Y31, Y33 (real, imaginary parts) [m/(N s)].
    """

    wheels: WheelRows
    row: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    near: np.ndarray
    near_ok: np.ndarray
    coef: np.ndarray
    _far: np.ndarray = field(repr=False, default=None)
    _cache: dict = field(repr=False, default_factory=dict)

    def _near_terms(self, which) -> np.ndarray:
        """The slot constants of Eqs. 1-4 of every panel's near modes, those named in ``which`` of (w2, zw, shift,
        w11, w31, w33) = (w^2, 2 zeta w, n Omega, the weights), as one (Np, len(which), K) array (padding: weight
        0), cached per set: a point's constants are one contiguous row to gather."""
        key = ("near",) + tuple(which)
        if key not in self._cache:
            t = self.wheels._terms
            r = self.row[:, None]
            terms = [t[k][r, self.near] * (self.near_ok if k in ("w11", "w31", "w33") else 1.0)
                     for k in which]
            self._cache[key] = np.ascontiguousarray(np.stack(terms, axis=1))     # (Np, len(which), K)
        return self._cache[key]

    def _columns(self, name, coef, cols) -> np.ndarray:
        """``coef[:, :, cols]`` as a contiguous array (cached per column set: gathers of rows of a strided view are
        slow)."""
        if cols.size == coef.shape[2]:
            return coef
        key = (name, tuple(int(c) for c in cols))
        if key not in self._cache:
            self._cache[key] = np.ascontiguousarray(coef[:, :, cols])
        return self._cache[key]

    @property
    def size(self) -> int:
        """Number of panels."""
        return int(self.row.size)

    def locate(self, frequency, row) -> np.ndarray:
        """The panel of each point (index, -1 outside every panel).

        Parameters
        ----------
        frequency : array_like
            Frequencies [Hz] (P,).
        row : array_like of int
            Rows (P,).

        Returns
        -------
        numpy.ndarray
            (P,) panel indices or -1.
        """
        f = np.asarray(frequency, float).ravel()
        r = np.asarray(row, np.intp).ravel()
        if self.size == 0 or f.size == 0:
            return np.full(f.size, -1, np.intp)
        tiling = self._tiling()
        if tiling is not None:        # every row has the same panels: the index by arithmetic, no search
            n_per, lo0, width = tiling
            k = np.clip(np.floor((f - lo0) / width).astype(np.intp), 0, n_per - 1)
            j = r * n_per + k
            # the last panel of the row with lo <= f, as the search below finds it (rounding at the ends)
            up = (k < n_per - 1) & (f >= self.lo[np.minimum(j + 1, self.size - 1)])
            down = (k > 0) & (f < self.lo[j])
            j = j + up - down
            ok = (r >= 0) & (r < self.size // n_per) & (f <= self.hi[j]) & (f >= self.lo[j])
            return np.where(ok, j, -1)
        big = 2.0 * float(max(np.max(np.abs(self.hi)), np.max(np.abs(f)))) + 10.0
        key = self.row * big + self.lo
        j = np.searchsorted(key, r * big + f, side="right") - 1
        jc = np.clip(j, 0, None)
        ok = (j >= 0) & (self.row[jc] == r) & (f <= self.hi[jc]) & (f >= self.lo[jc])
        return np.where(ok, jc, -1)

    def _tiling(self):
        """(panels per row, first lo, width) if every row 0..R-1 holds the same equal panels in order, else None."""
        if "tiling" not in self._cache:
            out = None
            n_per = int(np.sum(self.row == self.row[0])) if self.size else 0
            if n_per and self.size % n_per == 0:
                rows = self.size // n_per
                lo, hi = self.lo.reshape(rows, n_per), self.hi.reshape(rows, n_per)
                width = hi[0] - lo[0]
                if (np.array_equal(self.row, np.repeat(np.arange(rows), n_per)) and (lo == lo[0]).all()
                        and (hi == hi[0]).all() and np.allclose(width, width[0], rtol=1e-12, atol=0)
                        and np.array_equal(lo[0, 1:], hi[0, :-1])):
                    out = (n_per, float(lo[0, 0]), float(width[0]))
            self._cache["tiling"] = out
        return self._cache["tiling"]

    def derivative_coef(self, pid) -> np.ndarray:
        """Chebyshev coefficients of the far part's frequency derivatives (dY11, dY31, dY33) [m/(N s Hz)], fitted on
        first use for the panels ``pid`` (cached).

        Parameters
        ----------
        pid : array_like of int
            Panel indices.

        Returns
        -------
        numpy.ndarray
            (Np, n + 1, 6), valid for the panels asked for so far.
        """
        d = self._cache.get("dcoef")
        if d is None:
            d = np.full_like(self.coef, np.nan)
            self._cache["dcoef"] = d
            self._cache["have"] = np.zeros(self.size, bool)
        have = self._cache["have"]
        need = np.zeros(self.size, bool)
        need[np.asarray(pid, np.intp)] = True
        need = np.flatnonzero(need & ~have)
        if need.size:
            _, vals = _far_values(self.wheels, self.row[need], self.lo[need], self.hi[need], self._far[need],
                                  self.coef.shape[1] - 1, derivative=True)
            d[need] = vals
            have[need] = True
        return d


def _far_values(wheels, row, lo, hi, far, degree, derivative=False, chunk=64):
    """Chebyshev coefficients (Np, n + 1, 6) of the far sums (or of their derivatives) on the panels: Eqs. 1 and 3
    at the panels' Chebyshev points, the slot constants of each panel's row gathered once per panel (with the far
    weights folded in) and broadcast over its points."""
    x, T = _chebyshev_points(degree)
    c, h = 0.5 * (lo + hi), 0.5 * (hi - lo)
    t = wheels._terms
    v = np.empty((row.size, x.size, 6))
    for s in range(0, row.size, chunk):
        sl = slice(s, s + chunk)
        r = row[sl]
        om = (2 * np.pi * (c[sl, None] + h[sl, None] * x[None, :]))[:, :, None]          # (n, J, 1)
        w2, zw, sh = (t[k][r][:, None, :] for k in ("w2", "zw", "shift"))                # (n, 1, M)
        pr, pi, mr, mi, dp, dm = _inverse_d_pair(om, w2, zw, sh, derivative)
        # the far weights (n, M, 3) of Y11, Y31, Y33; Eq. 1 (Y11, Y33): i w (1/d+ + 1/d-),
        # Eq. 3 (Y31): w (1/d+ - 1/d-)
        w = np.stack([t[k][r] * far[sl] for k in ("w11", "w31", "w33")], axis=-1)
        ws, wd = np.ascontiguousarray(w[:, :, 0::2]), np.ascontiguousarray(w[:, :, 1:2])

        def contract(xp, xm):            # (re, im) of the sums over the modes, (n, J, 3) in the order of _NAMES
            s_, d_ = np.matmul(xp + xm, ws), np.matmul(xp - xm, wd)
            return np.concatenate([s_[..., :1], d_, s_[..., 1:]], axis=-1)
        re, im = contract(pr, mr), contract(pi, mi)
        if derivative:
            dre, dim = contract(dp[0], dm[0]), contract(dp[1], dm[1])
            val = 2 * np.pi * ((re + 1j * im) + om * (dre + 1j * dim))
        else:
            val = om * (re + 1j * im)
        val[..., 0::2] *= 1j
        v[sl, :, 0::2], v[sl, :, 1::2] = val.real, val.imag
    coef = np.einsum("kj,pjs->pks", T, v)
    coef[:, 0] *= 0.5
    return x, coef


def build_panels(wheels: WheelRows, row, lo, hi, *, beta: float = BETA, degree: int = DEGREE) -> Panels:
    """Panels of many rows: near modes and the Chebyshev interpolant of the far part (module doc).

    Parameters
    ----------
    wheels : WheelRows
        The R modal models.
    row : array_like of int
        Row of each panel (Np,), sorted by (row, lo), disjoint within a row.
    lo, hi : array_like
        Panel ends [Hz] (Np,), lo < hi.
    beta : float
        A mode is near if one of its poles is closer than ``beta`` half-widths to the panel centre.
    degree : int
        Chebyshev degree of the far part.

    Returns
    -------
    Panels
        The panels.
    """
    row = np.asarray(row, np.intp).ravel()
    lo, hi = np.asarray(lo, float).ravel(), np.asarray(hi, float).ravel()
    if np.any(hi <= lo) or beta <= 1.0 or degree < 2:
        raise ModelError("panels", "need lo < hi, beta > 1 and degree >= 2")
    c, h = 0.5 * (lo + hi), 0.5 * (hi - lo)
    on = np.asarray(wheels.active, bool)[row]
    if row.size:
        dist = np.abs(mode_poles(wheels)[row] - c[:, None, None]).min(axis=-1)
        near = on & (dist < beta * h[:, None])
    else:
        near = np.zeros((0, on.shape[1] if on.ndim == 2 else 0), bool)
    k = max(1, int(near.sum(axis=1).max(initial=0)))
    idx = np.argsort(~near, axis=1, kind="stable")[:, :k]
    ok = np.take_along_axis(near, idx, axis=1).astype(float)
    far = (~near).astype(float)
    _, coef = _far_values(wheels, row, lo, hi, far, degree)
    return Panels(wheels, row, lo, hi, idx, ok, coef, far)


def _chebyshev(coef, pid, t, chunk=4096):
    """Chebyshev series (coefficients ``coef[pid]``, (P, n + 1, S)) at t in [-1, 1] (P,): (P, S), from the
    polynomials T_k(t) (three-term recurrence) and one contraction per block of points."""
    n = coef.shape[1] - 1
    out = np.empty((t.size, coef.shape[2]))
    for s in range(0, t.size, chunk):
        sl = slice(s, s + chunk)
        x = t[sl]
        T = np.empty((n + 1, x.size))
        T[0] = 1.0
        T[1] = x
        for k in range(2, n + 1):
            T[k] = 2.0 * x * T[k - 1] - T[k - 2]
        out[sl] = np.einsum("kp,pks->ps", T, coef[pid[sl]])
    return out


def wheel_mobility_panels(panels: Panels, frequency, row, pid, *, pairs=_NAMES, derivative: bool = False) -> dict:
    """The wheel's Eq. 11 pairs at points inside panels: near modes exactly plus the far part's interpolant (module
    doc); the same quantities as :func:`workbench.physics.wheel.wheel_mobility_rows`.

    Parameters
    ----------
    panels : Panels
        The panels.
    frequency : array_like
        Frequencies [Hz] (P,), each inside its panel.
    row : array_like of int
        Rows (P,).
    pid : array_like of int
        Panel of each point (P,) (:meth:`Panels.locate`).
    pairs : sequence of str
        Which of ``Y11``, ``Y31``, ``Y33``.
    derivative : bool
        Also the frequency derivatives [m/(N s Hz)].

    Returns
    -------
    dict
        Pair name -> complex array (P,) [m/(N s)] (and ``d`` + name).
    """
    f = np.asarray(frequency, float).ravel()
    r = np.asarray(row, np.intp).ravel()
    pid = np.asarray(pid, np.intp).ravel()
    names = [k for k in _NAMES if k in pairs]
    which = ["w2", "zw", "shift"] + ["w" + k[1:] for k in names]         # only the weights of the pairs asked for
    g = panels._near_terms(tuple(which))[pid]                          # (P, len(which), K)
    near = {k: g[:, i] for i, k in enumerate(which)}
    out = _sums(2 * np.pi * f, r, near, "given", None, names, derivative)
    lo, hi = panels.lo[pid], panels.hi[pid]
    t = (f - 0.5 * (lo + hi)) / (0.5 * (hi - lo))
    cols = np.concatenate([[2 * _NAMES.index(k), 2 * _NAMES.index(k) + 1] for k in names])
    far = _chebyshev(panels._columns("coef", panels.coef, cols), pid, t)
    for i, k in enumerate(names):
        out[k] = out[k] + (far[:, 2 * i] + 1j * far[:, 2 * i + 1])
    if derivative:
        dcoef = panels.derivative_coef(pid)
        dfar = _chebyshev(dcoef if cols.size == 6 else np.ascontiguousarray(dcoef[:, :, cols]), pid, t)
        for i, k in enumerate(names):
            out["d" + k] = out["d" + k] + (dfar[:, 2 * i] + 1j * dfar[:, 2 * i + 1])
    return out
