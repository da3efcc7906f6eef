"""The Nyquist crossings of every creepage from ONE analysis of the loop gain's creepage-free parts (Eq. 11).

The loop gain is ``H = A(f) g + B(f) mu`` (Eq. 11, :mod:`workbench.squeal.loopgain`) with A and B independent of
creepage and the creep factors g = F3/V dmu1/dlambda, mu = mu1 real for each creepage.  A crossing of the real axis
is a zero of ::

    Im H = g Im A(f) + mu Im B(f) = 0,   i.e.   g / mu = -Im B(f) / Im A(f)   (or mu / g = -Im A / Im B),

so WHERE a creepage's crossings lie follows from the ratio curve of the mobilities alone, and ``Re H > 1`` there
decides instability (Sec. 4.1).  Both ratios at once, without their poles, are the angle of the vector
``v(f) = (Im A, Im B)``::

    beta(f) = atan2(Im B, Im A),   Im H = |v| |(g, mu)| cos(beta - theta),   theta = atan2(mu, g),

which vanishes where ``beta = psi + k pi`` with ``psi = theta + pi/2`` (``tan psi = -g/mu``).  With ``phi`` the
angle unwrapped along the frequency grid (steps in (-pi, pi]), a grid interval holds a sign change of ``Im H`` of a
creepage exactly when an odd number of the values ``psi + k pi`` lie between ``phi`` at its ends, and an unwrapped
step shorter than pi holds at most one: the parity of the crossings of any continuous path between the two ends is
the same.  The grid is cut into monotone runs of ``phi`` (between its extrema, the ratio curve's poles and zeros
being no breaks); on a run every value ``psi + k pi`` between the run's ends is crossed exactly once, so the
brackets of ALL creepages follow from sorting the creepages' ``psi`` once per row and two binary searches per run
(:func:`grid_brackets`), not from forming H on a (creepage x frequency) array.  Each bracket is then checked with
the same floating-point sign test and the same ``Re H > screen`` test as
:func:`workbench.squeal.nyquist.grid_crossings`, so the brackets are those of that function on the same grid, found
at a cost nearly independent of the number of creepages.  Runs are only formed over grid intervals where a bound of
``max_creepage Re H`` (the box of the creepages' (g, mu)) exceeds the screen.

Crossing pairs hidden between grid points (near-tangencies, ``features.hidden_pairs`` of the per-creepage method)
are, in the same picture, excursions of the continuous ``phi`` beyond its value at a grid extremum: one
golden-section search per extremum of ``phi`` on the analytic A, B (not one per creepage) gives the true extremum
``phi*`` and its frequency ``x*``; every creepage whose ``psi + k pi`` lies between the grid value and ``phi*`` has a
pair of crossings in ``[f_(j-1), x*]`` and ``[x*, f_(j+1)]`` (:func:`hidden_pairs`).  The per-creepage filters of the
per-creepage method (``Re H > screen`` and ``|Im H| < rel |H|`` at the grid point) are applied to the candidates.

The roots are refined on the analytic H afterwards (``features.refine_brackets`` or the batched kernel's safeguarded
Newton) and attributed by the one rule of ``features.attribute``.
"""
from __future__ import annotations

import numpy as np

from .features import golden_minimise

__all__ = ["loop_angle", "creepage_angle", "grid_brackets", "hidden_pairs"]

_EPS = 1e-9           # rad: values this close to a run end are tried in both neighbouring intervals


def loop_angle(A, B) -> np.ndarray:
    """The angle of ``(Im A, Im B)``, whose value decides the creepages crossing at a frequency (module doc).

    Parameters
    ----------
    A, B : array_like
        The creepage-independent parts of Eq. 11 (complex) [m/(N s)] and [1].

    Returns
    -------
    numpy.ndarray
        ``beta = atan2(Im B, Im A)`` [rad] in (-pi, pi].
    """
    return np.arctan2(np.imag(B), np.imag(A))


def creepage_angle(g, mu) -> np.ndarray:
    """The angle ``psi`` of a creepage's crossings: ``Im H = 0`` where ``loop_angle = psi (mod pi)`` (module doc).

    Parameters
    ----------
    g : array_like
        F3/V dmu1/dlambda [N s/m].
    mu : array_like
        Friction coefficient [1].

    Returns
    -------
    numpy.ndarray
        ``psi = atan2(mu, g) + pi/2`` reduced to [0, pi) [rad].
    """
    return np.mod(np.arctan2(mu, g) + 0.5 * np.pi, np.pi)


def _wrap(x):
    return (x + np.pi) % (2 * np.pi) - np.pi


def _layout(n, segment, group):
    seg = np.zeros(n, np.intp) if segment is None else np.asarray(segment, np.intp)
    grp_of_seg = np.zeros(int(seg.max()) + 1 if n else 1, np.intp) if group is None else np.asarray(group, np.intp)
    return seg, grp_of_seg[seg]


def _unwrapped(beta, valid):
    """The angle unwrapped along each segment (steps wrapped to (-pi, pi], none across segment ends)."""
    d = np.where(valid, _wrap(beta[1:] - beta[:-1]), 0.0)
    start = np.concatenate([[True], ~valid])
    cs = np.concatenate([[0.0], np.cumsum(d)])
    first = np.maximum.accumulate(np.where(start, np.arange(beta.size), 0))
    return beta[first] + cs - cs[first], d


def _bound(reA, reB, g, mu, grp):
    """Upper bound of max over creepages of Re H at each point (box of the creepages' g and mu, per group)."""
    gmax, gmin, mmax, mmin = g.max(1)[grp], g.min(1)[grp], mu.max(1)[grp], mu.min(1)[grp]
    return np.where(reA > 0, gmax, gmin) * reA + np.where(reB > 0, mmax, mmin) * reB


def _values_in(lo, hi, grp, psi_sorted):
    """All (run, creepage slot, k) with psi + k pi in [lo, hi] per run: arrays (run, sorted slot, value)."""
    n_c = psi_sorted.shape[1]
    k0 = np.floor(lo / np.pi).astype(np.int64) - 1
    k1 = np.ceil(hi / np.pi).astype(np.int64) + 1
    nk = k1 - k0 + 1
    run = np.repeat(np.arange(lo.size), nk)
    k = k0[run] + (np.arange(run.size) - np.repeat(np.cumsum(nk) - nk, nk))
    g = grp[run]
    # creepages with psi in [lo - k pi, hi - k pi]: a contiguous slice of the group's sorted psi
    flat = (psi_sorted + 4.0 * np.arange(psi_sorted.shape[0])[:, None]).ravel()
    a = np.searchsorted(flat, np.clip(lo[run] - k * np.pi, 0.0, 3.5) + 4.0 * g, side="left")
    b = np.searchsorted(flat, np.clip(hi[run] - k * np.pi, -0.5, np.pi) + 4.0 * g, side="right")
    cnt = np.maximum(b - a, 0)
    pair = np.repeat(np.arange(run.size), cnt)
    pos = a[pair] + (np.arange(pair.size) - np.repeat(np.cumsum(cnt) - cnt, cnt))
    slot = pos - g[pair] * n_c
    return run[pair], slot, psi_sorted[g[pair], slot] + k[pair] * np.pi


def grid_brackets(A, B, g, mu, screen: float = 1.0, segment=None, group=None) -> dict:
    """Sign changes of ``Im H`` of every creepage between neighbouring grid points, from the angle curve (module doc):
    the brackets of :func:`workbench.squeal.nyquist.grid_crossings` on ``H = A g + B mu``.

    Parameters
    ----------
    A, B : array_like
        Complex values on the grid points (N,): one or more increasing grids, concatenated.
    g, mu : array_like
        Creep factors [N s/m], [1], shape (C,) or (G, C) (one row per group of segments).
    screen : float
        Keep a bracket if Re H at either end or at the interpolated crossing exceeds it.
    segment : array_like of int, optional
        Non-decreasing segment id of each point (N,): brackets never span two segments; default one segment.
    group : array_like of int, optional
        The row of ``g``, ``mu`` of each segment (S,); default 0.

    Returns
    -------
    dict
        Arrays over the brackets: ``c`` (creepage), ``i`` (left point, index into the N points), ``t`` (linear
        interpolation fraction of the zero of Im H), ``r`` (interpolated Re H), ``direction`` (+1: Im H from - to
        +), ``group``, ``branch`` (the monotone run and k of ``psi + k pi``: one id per branch of the angle curve)
        and ``angle`` (``psi + k pi`` [rad], the crossing's position along its branch); ordered by group, creepage
        and point.
    """
    A, B = np.asarray(A).ravel(), np.asarray(B).ravel()
    g, mu = np.atleast_2d(np.asarray(g, float)), np.atleast_2d(np.asarray(mu, float))
    n = A.size
    empty = {k: np.array([], int) for k in ("c", "i", "direction", "group")}
    empty.update(t=np.array([]), r=np.array([]), branch=np.array([], np.int64), angle=np.array([]))
    if n < 2 or g.shape[1] == 0:
        return empty
    seg, grp = _layout(n, segment, group)
    imA, imB, reA, reB = A.imag, B.imag, A.real, B.real
    valid = seg[1:] == seg[:-1]
    phi, d = _unwrapped(np.arctan2(imB, imA), valid)
    u = _bound(reA, reB, g, mu, grp)
    live = valid & (d != 0) & (np.maximum(u[:-1], u[1:]) > screen)
    if not live.any():
        return empty
    sgn = np.sign(d)
    prev_live = np.concatenate([[False], live[:-1]])
    prev_sgn = np.concatenate([[0.0], sgn[:-1]])
    start = live & (~prev_live | (prev_sgn != sgn))
    iv = np.flatnonzero(live)
    run_of = np.cumsum(start)[iv] - 1                      # run of each live interval
    first = iv[start[iv]]
    last = np.zeros(first.size, np.intp)
    np.maximum.at(last, run_of, iv)
    lo = np.minimum(phi[first], phi[last + 1]) - _EPS
    hi = np.maximum(phi[first], phi[last + 1]) + _EPS
    rgrp = grp[first]
    psi = creepage_angle(g, mu)
    order = np.argsort(psi, axis=1, kind="stable")
    run, slot, value = _values_in(lo, hi, rgrp, np.take_along_axis(psi, order, axis=1))
    c = order[rgrp[run], slot]
    # the interval of each value on its monotone run: a global sorted key per run
    s = sgn[first]
    length = last - first + 2
    pts = np.repeat(first, length) + (np.arange(length.sum()) - np.repeat(np.cumsum(length) - length, length))
    rid = np.repeat(np.arange(first.size), length)
    span = float(np.max(hi - lo)) + 10.0
    key = rid * span + s[rid] * (phi[pts] - phi[first][rid])
    q = run * span + s[run] * (value - phi[first][run])
    pos = np.searchsorted(key, q, side="left") - 1
    base = np.cumsum(length) - length
    pos = np.clip(pos, base[run], base[run] + length[run] - 2)
    cand_i = pts[pos]
    cand_g = rgrp[run]

    def changes(cc, gi, ii):
        gg, mm = g[gi, cc], mu[gi, cc]
        return (imA[ii] * gg + imB[ii] * mm > 0) != (imA[ii + 1] * gg + imB[ii + 1] * mm > 0)
    # a value within rounding of a grid value may sit in a neighbouring interval of its run: try those too
    miss = ~changes(c, cand_g, cand_i)
    extra_c, extra_g, extra_i = [], [], []
    for d in (-1, 1):
        ii = cand_i[miss] + d
        ok = (ii >= first[run[miss]]) & (ii <= last[run[miss]])
        extra_c.append(c[miss][ok])
        extra_g.append(cand_g[miss][ok])
        extra_i.append(ii[ok])
    cand_c = np.concatenate([c[~miss]] + extra_c)
    cand_g = np.concatenate([cand_g[~miss]] + extra_g)
    cand_i = np.concatenate([cand_i[~miss]] + extra_i)
    key2 = np.sort((cand_g.astype(np.int64) * g.shape[1] + cand_c) * n + cand_i)
    key2 = key2[np.concatenate([[True], key2[1:] != key2[:-1]])]          # np.unique, by sorting (faster)
    cand_i = (key2 % n).astype(np.intp)
    gc = key2 // n
    cand_c = (gc % g.shape[1]).astype(np.intp)
    cand_g = (gc // g.shape[1]).astype(np.intp)
    gg, mm = g[cand_g, cand_c], mu[cand_g, cand_c]
    y0 = imA[cand_i] * gg + imB[cand_i] * mm
    y1 = imA[cand_i + 1] * gg + imB[cand_i + 1] * mm
    change = (y0 > 0) != (y1 > 0)
    r0 = reA[cand_i] * gg + reB[cand_i] * mm
    r1 = reA[cand_i + 1] * gg + reB[cand_i + 1] * mm
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip(y0 / (y0 - y1), 0.0, 1.0)
    r = r0 + t * (r1 - r0)
    keep = change & ((r > screen) | (r0 > screen) | (r1 > screen))
    # the branch of each crossing: its monotone run and the k of psi + k pi (crossings of one branch for
    # different creepages lie on one monotone piece of the angle curve, in the order of their psi)
    run_id = np.full(n - 1, -1, np.int64)
    run_id[iv] = run_of
    ci, cc = cand_i[keep], cand_c[keep]
    value = phi[ci] + t[keep] * (phi[ci + 1] - phi[ci])
    k = np.rint((value - psi[cand_g[keep], cc]) / np.pi).astype(np.int64)
    return {"c": cc, "i": ci, "t": t[keep], "r": r[keep], "direction": np.where(y1[keep] > 0, 1, -1),
            "group": cand_g[keep], "branch": run_id[ci] * 8192 + (k + 4096), "angle": psi[cand_g[keep], cc] + k * np.pi}


def hidden_pairs(f, A, B, g, mu, operator, screen: float, tol: float = 1e-5, rel: float = 0.25, segment=None,
                 group=None, minimise=golden_minimise) -> dict:
    """Brackets of crossing PAIRS hidden between grid points: excursions of the angle curve beyond its grid
    extrema (module doc), one golden-section search per extremum for all creepages.

    Parameters
    ----------
    f : array_like
        Grid frequencies [Hz] (N,), increasing within each segment.
    A, B : array_like
        Complex values on the grid (N,).
    g, mu : array_like
        Creep factors, shape (C,) or (G, C).
    operator : callable
        ``operator(x, j) -> (A, B)`` at frequencies ``x`` for the extrema ``j`` (index arrays into the N points).
    screen : float
        Only extrema where Re H may exceed it; and per creepage ``Re H > screen`` at the grid point.
    tol : float
        Width [Hz] of the golden-section search.
    rel : float
        Per creepage, ``|Im H| < rel |H|`` at the grid point (a near-tangency).
    segment : array_like of int, optional
        Segment id of each point (as :func:`grid_brackets`).
    group : array_like of int, optional
        The row of ``g``, ``mu`` of each segment.
    minimise : callable
        The vectorised search of the extrema, ``minimise(fun, lo, hi, tol) -> (x, fun(x))``
        (:func:`~workbench.squeal.features.golden_minimise`, or the batched kernel's
        :func:`~workbench.squeal.features.golden_brent_minimise`).

    Returns
    -------
    dict
        Arrays over the brackets (two per pair): ``c``, ``group``, ``lo``, ``hi`` [Hz], ``direction``, ``j`` (the
        grid point of the extremum), ``x`` [Hz] (the extremum between the pair).
    """
    f = np.asarray(f, float).ravel()
    A, B = np.asarray(A).ravel(), np.asarray(B).ravel()
    g, mu = np.atleast_2d(np.asarray(g, float)), np.atleast_2d(np.asarray(mu, float))
    out = {k: np.array([], int) for k in ("c", "group", "direction", "j")}
    out.update(lo=np.array([]), hi=np.array([]), x=np.array([]))
    n = f.size
    if n < 3:
        return out
    seg, grp = _layout(n, segment, group)
    valid = seg[1:] == seg[:-1]
    beta = np.arctan2(B.imag, A.imag)
    phi, d = _unwrapped(beta, valid)
    u = _bound(A.real, B.real, g, mu, grp)
    j = np.flatnonzero(valid[:-1] & valid[1:] & (d[:-1] * d[1:] < 0) & (u[1:-1] > screen)) + 1
    if j.size == 0:
        return out
    up = d[j - 1] > 0                                  # phi rose into j: a grid maximum (else a minimum)
    sign = np.where(up, 1.0, -1.0)

    def excess(x, k):
        a, b = operator(x, j[k])
        return -sign[k] * _wrap(loop_angle(a, b) - beta[j[k]])
    x, e = minimise(excess, f[j - 1], f[j + 1], tol)
    over = -e > 0                                      # the curve goes beyond its grid value
    if not over.any():
        return out
    j, x, sign, ext = j[over], x[over], sign[over], -e[over]
    # creepages with psi + k pi strictly between phi_j and phi_j + sign * ext
    lo = np.where(sign > 0, phi[j], phi[j] - ext)
    hi = np.where(sign > 0, phi[j] + ext, phi[j])
    psi = creepage_angle(g, mu)
    order = np.argsort(psi, axis=1, kind="stable")
    jg = grp[j]
    run, slot, value = _values_in(lo, hi, jg, np.take_along_axis(psi, order, axis=1))
    inside = (value > lo[run]) & (value < hi[run])
    run, slot = run[inside], slot[inside]
    c = order[jg[run], slot]
    jj = j[run]
    gg, mm = g[jg[run], c], mu[jg[run], c]
    y = A.imag[jj] * gg + B.imag[jj] * mm
    h = A[jj] * gg + B[jj] * mm
    same = ((A.imag[jj - 1] * gg + B.imag[jj - 1] * mm > 0) == (y > 0)) & \
           ((A.imag[jj + 1] * gg + B.imag[jj + 1] * mm > 0) == (y > 0))
    keep = same & (h.real > screen) & (np.abs(y) < rel * np.abs(h))
    run, c, jj = run[keep], c[keep], jj[keep]
    s = np.where(y[keep] > 0, 1, -1)
    xr_ = x[run]
    return {"c": np.concatenate([c, c]), "group": np.concatenate([jg[run], jg[run]]),
            "lo": np.concatenate([f[jj - 1], xr_]), "hi": np.concatenate([xr_, f[jj + 1]]),
            "direction": np.concatenate([-s, s]), "j": np.concatenate([jj, jj]), "x": np.concatenate([xr_, xr_])}
