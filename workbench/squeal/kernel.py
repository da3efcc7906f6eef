"""The batched stability-chart kernel: the dominant Nyquist crossing (Eq. 11, Sec. 4.1) of many rows (event x input
sample) at every creepage at once, the ``method="fast"`` of :func:`workbench.squeal.batch.batch_charts`.

It computes what :func:`workbench.squeal.stability.stability_chart` (the refined method) computes for the dominant
crossing -- the same loop gain, the same feature grid where it matters, the same brackets, roots on the analytic H,
the same attribution rule -- but for all rows together and only where an instability can be:

1. **Mobilities of all rows at once** (:func:`workbench.physics.assembly.total_mobility_rows`): Eqs. 1-4 summed in
   real arithmetic over blocks of points that each carry their row (modal model, rotation, contact springs), the
   rail of the shared track from a spline table; only the pairs Eq. 11 uses (Y11, Y31 = -Y13, Y33).  The band is
   cut into equal panels (``panel_width``) and on each the modal sum is split (:mod:`workbench.physics.panel_rows`):
   the modes with a pole near the panel exactly, the rest as a Chebyshev interpolant fitted once per panel, so that
   a point costs O(near modes), not O(all modes), and the cost grows linearly with the number of modes; the split
   agrees with the exact sum to the rounding of the exact sum itself (``tests/physics/test_panel_rows.py``).
2. **Where an instability can be** (the screen).  The contact-coupled resonances of every row (minima of |Y33|
   between consecutive wave resonances ``f_m -/+ n Omega / 2 pi``, by the golden-section search of
   ``features.y33_minima``, on Y33 alone).  Near a wave resonance the mobility is a slowly varying background plus
   one modal term ``a / d(omega)``; ``1/d`` runs on a circle as the frequency passes the resonance and both A and
   B (and so H, for every creepage) are Moebius transforms of it (Y11 Y33 - Y13 Y31 has no ``(1/d)^2`` term, the
   modal term being of rank one), so H runs on a circle too.  The circles through H at ``f -/+ bw/2`` and ``f``
   (bw = 2 zeta f_m) of each wave resonance and of the contact-coupled resonances of its two cells give the
   largest Re H the resonance can reach; a resonance whose circles stay left of ``live`` (default 0.6, below the
   crossing threshold 1 by a safety factor) for every creepage cannot give an instability and gets no window;
   nor do overdamped modes (``overdamped``), which have no resonance of their own.  Away from the wheel's
   resonances ``|Y31| << |Y33|`` (the rail and the contact springs have no cross terms) and the loop gain is
   small: only the live resonances get a window.
3. **The refined method's grid in windows** around each live resonance and the contact-coupled resonances of its
   two cells: the base grid (``base_step``) and the local grids at ``features.OFFSETS`` bandwidths of every
   feature, restricted to ``reach`` bandwidths of the live features.  The windows move with each row's modal
   frequencies, rotation and contact.
4. **Brackets of all creepages** from the creepage-free angle curve (:mod:`workbench.squeal.ratio`): the same
   brackets (sign changes of Im H with Re H > ``screen``) as the refined method on that grid, and the hidden
   pairs.
5. **Roots only where they can matter.**  The interpolated Re H of a bracket is within about ten per cent of Re H
   at its root on the refined grid (H runs on a circle through a resonance and the interpolation follows the
   chord; the largest underestimate found, 8-10 %, was a (4,1)B crossing at Re H 1.027 of the wheelset modal
   model, which a 5 % margin missed: ``tests/squeal/test_kernel.py``); only brackets whose estimate (with the
   margin, 15 % + 0.02) can exceed 1 and the best other
   estimate of their creepage (overall, and within the squeal band) are refined, by a safeguarded Newton
   iteration on the analytic Im H (derivatives of Eqs. 1-4 in closed form) inside the bracket, to ``tol`` (a step
   below ``tol`` ends the iteration even where it rounds onto the bracket's end).  The
   crossings of one branch of the angle curve for different creepages lie on one monotone piece of it: Newton runs
   at up to ``nodes`` of them per branch (all, up to that many creepages); the others start from cubic Hermite
   interpolation along the branch (root against the crossing's angle, slope from the analytic derivatives) and
   take one Newton step on the analytic H (a root that moves more than ``tol_interp`` is refined in full).
6. **Attribution** of the dominant crossings by the one rule of ``features.attribute``
   (:func:`workbench.squeal.features.attribution_choice`: the largest first-order change of H per mode and wave),
   from the magnitudes of those changes formed in real arithmetic.

The reference for every number is the refined method; ``tests/squeal/test_kernel.py`` compares the two over
random rows across the declared input ranges.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..labels import STABLE, wave_label
from ..physics.assembly import RailTable, total_mobility_rows
from ..physics.creep import _NUMERIC, law_groups
from ..physics.panel_rows import Panels, build_panels
from ..physics.wheel import WAVES as WHEEL_WAVES
from ..physics.wheel import WheelRows, wheel_contributions_rows
from ..physics.wheel import _rows_inverse_d as _inverse_d_rows
from . import ratio
from .features import OFFSETS, attribution_choice, golden_brent_minimise

__all__ = ["KernelOptions", "fast_charts", "creep_factor_rows"]


@dataclass(frozen=True)
class KernelOptions:
    """Numerical settings of the batched kernel (module doc); the defaults are those of the refined method.

    Parameters
    ----------
    f_min : float
        Lowest frequency [Hz] (the refined method's grid starts there).
    base_step : float
        Step [Hz] of the base grid.
    screen : float
        Brackets with Re H above it at an end or the interpolated crossing are candidates.
    live : float
        A wave resonance whose circles of H stay below it for every creepage gets no window.
    reach : float
        Window half-width in bandwidths of the live feature.
    reach_max : float
        Largest window half-width [Hz] (broad, heavily damped modes).
    overdamped : float
        Modes damped at least this much (e.g. the paper's (1,R), zeta = 1) have no resonance of their own: they are
        part of the smooth background, never a live resonance.
    tol_minimum : float
        Width [Hz] of the golden-section search of the contact-coupled resonances.
    tol : float
        Root tolerance [Hz] of the Newton iteration.
    margin : tuple of float
        (relative, absolute) margin of the interpolated Re H of a bracket when choosing the brackets to refine.
    chunk_rows : int
        Rows per block (memory).
    screen_creepages : int
        Creepages (a subset, ends included) of the live-resonance screen.
    nodes : int
        Crossings per branch of the angle curve whose roots are found by Newton; the others are interpolated
        along the branch (module doc, step 5) and corrected by one Newton step.
    tol_interp : float
        An interpolated root whose Newton step exceeds it [Hz] is refined from its bracket instead.
    panel_width : float
        Width [Hz] of the equal panels of ``[f_min, f_max]`` on which every mobility of the kernel is the near/far
        split of the modal sum (:mod:`workbench.physics.panel_rows`); 0: the exact sum everywhere.
    """

    f_min: float = 0.1
    base_step: float = 2.0
    screen: float = 0.5
    live: float = 0.6
    reach: float = 8.0
    reach_max: float = 60.0
    overdamped: float = 0.25
    tol_minimum: float = 1e-2
    tol: float = 1e-10
    margin: tuple = (0.15, 0.02)
    chunk_rows: int = 128
    screen_creepages: int = 41
    nodes: int = 41
    tol_interp: float = 1e-5
    panel_width: float = 100.0


# ----------------------------------------------------------------------------------------------- creep factors
def creep_factor_rows(laws, creepage) -> tuple[np.ndarray, np.ndarray]:
    """The creep factors (g, mu) of Eq. 11 of many creep laws at once (``loopgain.creep_factors`` per row), laws
    with the same friction law evaluated together with array-valued fields (:func:`workbench.physics.creep.law_groups`).

    Parameters
    ----------
    laws : sequence of CreepLaw
        One law per row.
    creepage : array_like
        Creepages [1] (C,).

    Returns
    -------
    tuple of numpy.ndarray
        g [N s/m] and mu [1], each (R, C).
    """
    lam = np.atleast_1d(np.asarray(creepage, float))
    g = np.empty((len(laws), lam.size))
    mu = np.empty_like(g)
    for rows, group in law_groups(laws):
        law = group.replace(**{k: np.asarray(getattr(group, k))[:, None] for k in _NUMERIC})
        g[rows] = np.broadcast_to(law.g(lam[None, :], law.wheel_load), (rows.size, lam.size))
        mu[rows] = np.broadcast_to(law.mu1(lam[None, :]) + np.asarray(law.wheel_load) / law.speed * 0.0,
                                   (rows.size, lam.size))
    return g, mu


# ----------------------------------------------------------------------------------------------- one block of rows
@dataclass(frozen=True, eq=False)
class _Block:
    wheels: WheelRows
    k11: np.ndarray
    k33: np.ndarray
    rail: RailTable
    g: np.ndarray           # (R, C)
    mu: np.ndarray
    panels: Panels | None = None

    def mobility(self, f, row, derivative=False, pairs=("Y11", "Y31", "Y33")):
        return total_mobility_rows(f, row, self.wheels, self.k11, self.k33, self.rail, pairs=pairs,
                                   derivative=derivative, panels=self.panels)

    def ab(self, f, row, derivative=False):
        """A, B of Eq. 11 (as ``loopgain.LoopGainOperator``) and, optionally, their frequency derivatives."""
        y = self.mobility(f, row, derivative)
        y11, y31, y33 = y["Y11"], y["Y31"], y["Y33"]
        y13 = -y31
        A = -(y11 - y13 * y31 / y33)
        B = -y31 / y33
        if not derivative:
            return A, B
        d11, d31, d33 = y["dY11"], y["dY31"], y["dY33"]
        dA = -(d11 + (2 * y31 * d31 * y33 - y31 * y31 * d33) / (y33 * y33))
        dB = -(d31 * y33 - y31 * d33) / (y33 * y33)
        return A, B, dA, dB


def _waves(wheels: WheelRows, f_min, f_max):
    """Valid wave resonances of every row, sorted by (row, frequency): row, mode, wave (0 backward/standing, 1
    forward), frequency [Hz], bandwidth [Hz] (``features.wave_resonances``)."""
    fm = wheels.omega / (2 * np.pi)
    shift = np.asarray(wheels.n, float)[None, :] * np.asarray(wheels.rotation_rate, float)[:, None] / (2 * np.pi)
    standing = (wheels.n[None, :] == 0) | (wheels.rotation_rate[:, None] == 0)
    fb = np.where(standing, fm, fm - shift)
    ff = fm + shift
    bw = np.maximum(2.0 * wheels.zeta * fm, 1e-3)
    on = np.asarray(wheels.active, bool)
    ok_b = on & (fb > 0) & (fb <= f_max) & (fb >= f_min)
    ok_f = on & ~standing & (ff > 0) & (ff <= f_max) & (ff >= f_min)
    r_b, m_b = np.nonzero(ok_b)
    r_f, m_f = np.nonzero(ok_f)
    row = np.concatenate([r_b, r_f])
    mode = np.concatenate([m_b, m_f])
    wave = np.concatenate([np.zeros(r_b.size, int), np.ones(r_f.size, int)])
    f = np.concatenate([fb[r_b, m_b], ff[r_f, m_f]])
    order = np.lexsort((f, row))
    return row[order], mode[order], wave[order], f[order], bw[row, mode][order]


def _circle_max_rows(A, B, g, mu):
    """The largest real part on the circle through ``H_k = A_k g + B_k mu`` (k = 1, 2, 3) and at those points, for
    every (point, creepage), in real arithmetic: A, B (n, 3) complex at the three frequencies, g, mu (n, C).  With
    ``p = H2 - H1``, ``q = H3 - H1`` the centre is ``H1 + c``, ``c = (|p|^2 q - |q|^2 p) / (2 i Im(conj(p) q))``
    (the circumcentre), so the largest real part is ``Re H1 + Re c + |c|`` (inf where the points are collinear)."""
    def lin(a, b):
        return a[:, None] * g + b[:, None] * mu
    re1, re2, re3 = (lin(A[:, k].real, B[:, k].real) for k in range(3))
    dA2, dB2, dA3, dB3 = A[:, 1] - A[:, 0], B[:, 1] - B[:, 0], A[:, 2] - A[:, 0], B[:, 2] - B[:, 0]
    px, py = lin(dA2.real, dB2.real), lin(dA2.imag, dB2.imag)
    qx, qy = lin(dA3.real, dB3.real), lin(dA3.imag, dB3.imag)
    p2, q2 = px * px + py * py, qx * qx + qy * qy
    with np.errstate(divide="ignore", invalid="ignore"):
        d = 2.0 * (px * qy - py * qx)
        cx = (p2 * qy - q2 * py) / d
        cy = (q2 * px - p2 * qx) / d
        out = re1 + cx + np.hypot(cx, cy)
    out = np.where(np.isfinite(out), out, np.inf)
    return np.maximum(np.maximum(out, re1), np.maximum(re2, re3))


def _live(block: _Block, wrow, wmode, wf, wbw, cells, minima, opt: KernelOptions):
    """The wave resonances whose circle of H can reach Re H > ``opt.live`` (module doc, step 2): the circles through
    H at the resonance and at the contact-coupled resonances of its two cells (-/+ half a bandwidth each)."""
    crow, clo, chi, cbw, wave_cell = cells
    mrow, mf, mcell, mbw = minima
    offs = np.array([-1.0, 0.0, 1.0])
    pts = wf[:, None] + 0.5 * wbw[:, None] * offs
    pts[:, 0] = np.maximum(pts[:, 0], 0.5 * wf)
    pm = mf[:, None] + 0.5 * mbw[:, None] * offs
    pm[:, 0] = np.maximum(pm[:, 0], 0.5 * mf)
    A, B = block.ab(np.concatenate([pts.ravel(), pm.ravel()]), np.concatenate([np.repeat(wrow, 3), np.repeat(mrow, 3)]))
    n_c = block.g.shape[1]
    cs = np.unique(np.round(np.linspace(0, n_c - 1, min(n_c, opt.screen_creepages))).astype(int))

    def circle_max(A, B, row):
        A, B = A.reshape(-1, 3), B.reshape(-1, 3)
        return _circle_max_rows(A, B, block.g[row][:, cs], block.mu[row][:, cs]).max(axis=1)
    s_wave = circle_max(A[:pts.size], B[:pts.size], wrow)
    s_cell = np.full(crow.size, -np.inf)
    s_cell[mcell] = circle_max(A[pts.size:], B[pts.size:], mrow)
    s = np.maximum(s_wave, np.maximum(s_cell[wave_cell], s_cell[wave_cell + 1]))
    resonant = block.wheels.zeta[wrow, wmode] < opt.overdamped       # a resonance at all (else background)
    return (s > opt.live) & resonant


def _cells(n_rows, wrow, wf, wbw, f_min, f_max):
    """The intervals between consecutive wave resonances of each row (``features.y33_minima``'s intervals):
    flat cell arrays (row, lo, hi, bandwidth) and, per wave, the index of its cell below (the one above is +1)."""
    counts = np.bincount(wrow, minlength=n_rows)
    wstart = np.cumsum(counts) - counts
    ncell = counts + 1
    crow = np.repeat(np.arange(n_rows), ncell)
    cstart = np.cumsum(ncell) - ncell
    k = np.arange(crow.size) - cstart[crow]
    below = wstart[crow] + k - 1                        # wave at the lower end (k > 0)
    above = wstart[crow] + k                            # wave at the upper end (k < count)
    has_lo, has_hi = k > 0, k < counts[crow]
    lo = np.where(has_lo, wf[np.clip(below, 0, max(wf.size - 1, 0))] if wf.size else f_min, f_min)
    hi = np.where(has_hi, wf[np.clip(above, 0, max(wf.size - 1, 0))] if wf.size else f_max, f_max)
    bw_lo = np.where(has_lo, wbw[np.clip(below, 0, max(wf.size - 1, 0))] if wf.size else np.inf, np.inf)
    bw_hi = np.where(has_hi, wbw[np.clip(above, 0, max(wf.size - 1, 0))] if wf.size else np.inf, np.inf)
    wave_cell = np.arange(wf.size) + wrow                # the cell below each wave
    return crow, lo, hi, np.fmin(bw_lo, bw_hi), wave_cell


def _minima(block: _Block, crow, lo, hi, tol):
    """Minima of |Y33| in the given cells (``features.y33_minima``): (row, frequency, cell) of the inner minima."""
    keep = hi - lo > 4 * tol
    idx = np.flatnonzero(keep)
    if idx.size == 0:
        return np.array([], int), np.array([]), np.array([], int)
    x, _ = golden_brent_minimise(lambda f, k: np.abs(block.mobility(f, crow[idx[k]], pairs=("Y33",))["Y33"]),
                                 lo[idx], hi[idx], tol)
    inner = (x - lo[idx] > 2 * tol) & (hi[idx] - x > 2 * tol)
    return crow[idx[inner]], x[inner], idx[inner]


def _merge(row, lo, hi):
    """Union of intervals per row -> (row, lo, hi) of disjoint windows sorted by (row, lo)."""
    order = np.lexsort((lo, row))
    row, lo, hi = row[order], lo[order], hi[order]
    big = 2.0 * float(np.max(np.abs(np.concatenate([lo, hi])))) + 10.0
    klo, khi = row * big + lo, row * big + hi
    run = np.maximum.accumulate(khi)
    start = np.concatenate([[True], klo[1:] > run[:-1]])
    wid = np.cumsum(start) - 1
    out_hi = np.full(wid[-1] + 1, -np.inf)
    np.maximum.at(out_hi, wid, hi)
    return row[start], lo[start], out_hi


def _grid(n_rows, windows, features, f_min, f_max, base_step):
    """The refined method's grid points inside the windows: (frequency, window) sorted by (row, frequency)."""
    w_row, w_lo, w_hi = windows
    n_base = int(np.ceil((f_max - f_min) / base_step))
    base = np.linspace(f_min, f_max, n_base + 1)
    a = np.searchsorted(base, w_lo, side="left")
    b = np.searchsorted(base, w_hi, side="right")
    cnt = np.maximum(b - a, 0)
    bw_id = np.repeat(np.arange(w_row.size), cnt)
    pts_f = [base[a[bw_id] + (np.arange(bw_id.size) - np.repeat(np.cumsum(cnt) - cnt, cnt))]]
    pts_r = [w_row[bw_id]]
    off = np.concatenate([-OFFSETS[::-1], OFFSETS])
    for frow, fc, fbw in features:
        pts_f.append((fc[:, None] + fbw[:, None] * off[None, :]).ravel())
        pts_r.append(np.repeat(frow, off.size))
    f, row = np.concatenate(pts_f), np.concatenate(pts_r)
    keep = (f >= f_min) & (f <= f_max)
    f, row = f[keep], row[keep]
    # window of each point (windows are disjoint and sorted by (row, lo))
    big = 2.0 * f_max + 10.0
    wkey = w_row * big + w_lo
    j = np.searchsorted(wkey, row * big + f, side="right") - 1
    inside = (j >= 0) & (w_row[np.clip(j, 0, None)] == row) & (f <= w_hi[np.clip(j, 0, None)]) & \
             (f >= w_lo[np.clip(j, 0, None)])
    f, row, j = f[inside], row[inside], j[inside]
    order = np.lexsort((f, row))
    f, row, j = f[order], row[order], j[order]
    new_row = np.concatenate([[True], row[1:] != row[:-1]])
    keep = new_row | np.concatenate([[True], np.diff(f) > 1e-7])         # merge near-duplicates (feature_grid)
    return f[keep], row[keep], j[keep]


# ----------------------------------------------------------------------------------------------- roots
def _newton(block: _Block, row, g, mu, lo, hi, x0, direction, tol, max_iter=60):
    """Zeros of Im H = g Im A + mu Im B in brackets [lo, hi] (``direction`` +1: Im H > 0 at hi): Newton with the
    analytic derivative, bisection when a step leaves the bracket.  Returns (root, A, B at the root, dA/df, dB/df)."""
    a, b, x = lo.astype(float).copy(), hi.astype(float).copy(), np.clip(x0, lo, hi).astype(float)
    root = x.copy()
    A_r, B_r, dA_r, dB_r = (np.zeros(x.size, complex) for _ in range(4))
    open_ = np.arange(x.size)
    for _ in range(max_iter):
        if open_.size == 0:
            break
        k = open_
        A, B, dA, dB = block.ab(x[k], row[k], derivative=True)
        im = g[k] * A.imag + mu[k] * B.imag
        dim = g[k] * dA.imag + mu[k] * dB.imag
        upper = (im > 0) == (direction[k] > 0)            # the root lies below x
        b[k] = np.where(upper, x[k], b[k])
        a[k] = np.where(upper, a[k], x[k])
        with np.errstate(divide="ignore", invalid="ignore"):
            step = im / dim
        xn = x[k] - step
        # a converged step (below tol) is taken even where it rounds onto the bracket end x just became
        small = np.isfinite(step) & (np.abs(step) < tol)
        bad = ~small & (~np.isfinite(xn) | (xn <= a[k]) | (xn >= b[k]))
        xn = np.where(bad, 0.5 * (a[k] + b[k]), xn)
        done = small | (np.abs(xn - x[k]) < tol) | (b[k] - a[k] < tol) | (im == 0)
        dx = np.where(im == 0, 0.0, xn - x[k])
        root[k] = x[k] + dx
        A_r[k], B_r[k], dA_r[k], dB_r[k] = A + dA * dx, B + dB * dx, dA, dB
        x[k] = xn
        open_ = k[~done]
    return root, A_r, B_r, dA_r, dB_r


def _hermite(t, h, y0, d0, y1, d1):
    """Cubic Hermite interpolation at fractions t of intervals of length h (values y, slopes d at the ends)."""
    t2, t3 = t * t, t * t * t
    return (2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * h * d0 + (-2 * t3 + 3 * t2) * y1 + (t3 - t2) * h * d1


def _roots(block: _Block, row, g, mu, lo, hi, x0, direction, branch, angle, opt: KernelOptions):
    """Roots of every bracket and A, B there: Newton (:func:`_newton`) at up to ``opt.nodes`` crossings per branch of
    the angle curve (all of them for up to ``opt.nodes`` creepages), cubic Hermite interpolation along the branch in
    between (the root as a function of the crossing's angle psi + k pi, slope 1 / (d angle/df); A and B in
    frequency with their derivatives), checked to stay in its bracket (else Newton too)."""
    order = np.lexsort((angle, branch))
    b_sorted = branch[order]
    first = np.concatenate([[True], b_sorted[1:] != b_sorted[:-1]])
    start = np.maximum.accumulate(np.where(first, np.arange(order.size), 0))
    rank = np.arange(order.size) - start
    count = np.bincount(np.cumsum(first) - 1)[np.cumsum(first) - 1]
    step = np.maximum(1, np.ceil(count / opt.nodes)).astype(int)
    node_sorted = (rank % step == 0) | (rank == count - 1) | (b_sorted < 0)
    node = np.zeros(order.size, bool)
    node[order] = node_sorted
    root, A, B = np.empty(lo.size), np.empty(lo.size, complex), np.empty(lo.size, complex)
    dA, dB = np.empty(lo.size, complex), np.empty(lo.size, complex)
    for _ in range(2):
        k = np.flatnonzero(node & ~np.isfinite(root)) if _ else np.flatnonzero(node)
        if k.size:
            root[k], A[k], B[k], dA[k], dB[k] = _newton(block, row[k], g[k], mu[k], lo[k], hi[k], x0[k],
                                                        direction[k], opt.tol)
        if _ or node.all():
            break
        root[~node] = np.nan
        pos = np.arange(order.size)
        prev = np.maximum.accumulate(np.where(node_sorted, pos, 0))
        nxt = np.minimum.accumulate(np.where(node_sorted, pos, order.size - 1)[::-1])[::-1]
        q = np.flatnonzero(~node_sorted)
        a, b, p = order[prev[q]], order[nxt[q]], order[q]
        slope = lambda j: (A[j].imag * dB[j].imag - B[j].imag * dA[j].imag) / (A[j].imag**2 + B[j].imag**2)  # noqa
        h = angle[b] - angle[a]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(h != 0, (angle[p] - angle[a]) / h, 0.0)
            f = _hermite(t, h, root[a], 1.0 / slope(a), root[b], 1.0 / slope(b))
        ok = np.isfinite(f) & (f >= lo[p]) & (f <= hi[p])
        # one Newton step from the interpolated root, on the analytic H: a root that moves more than
        # ``opt.tol_interp`` is refined from its bracket like a node
        p, f = p[ok], f[ok]
        node[order[q][~ok]] = True
        a_, b_, da_, db_ = block.ab(f, row[p], derivative=True)
        with np.errstate(divide="ignore", invalid="ignore"):
            dx = -(g[p] * a_.imag + mu[p] * b_.imag) / (g[p] * da_.imag + mu[p] * db_.imag)
        good = np.isfinite(dx) & (np.abs(dx) < opt.tol_interp) & (f + dx >= lo[p]) & (f + dx <= hi[p])
        root[p] = np.where(good, f + dx, np.nan)
        A[p], B[p] = a_ + da_ * dx, b_ + db_ * dx
        node[p[~good]] = True
    return root, A, B


def _attribute(block: _Block, n, f, row, g, mu, chunk: int = 4096):
    """``features.attribute`` at (frequency, row) points with per-point g, mu: (mode index, wave index, share).

    The rule of :func:`workbench.squeal.features.attribution_choice` (the largest first-order change of H among the
    travelling waves and the standing modes; share = its part of the summed changes) on the magnitudes of the
    first-order changes, formed in real arithmetic per slot and wave:
    ``|dH_k+-| = omega |1/d+-| |dH/dY11 w11 + dH/dY33 w33 -/+ i (dH/dY31 - dH/dY13) w31|`` (Eqs. 1-3), the standing
    modes (n = 0) as the magnitude of the sum of their two halves."""
    y = block.mobility(f, row, pairs=("Y31", "Y33"))
    y31, y33 = y["Y31"], y["Y33"]
    y13 = -y31
    g11 = -g                                                   # dH/dY11 (real)
    g13 = g * y31 / y33
    g31 = (g * y13 - mu) / y33
    g33 = (mu - g * y13) * y31 / y33**2
    kk = g31 - g13
    t = block.wheels._terms
    standing = np.asarray(n) == 0
    st = np.flatnonzero(standing)
    m = standing.size
    best = np.empty(f.size, np.intp)
    share = np.empty(f.size)
    none_all = np.zeros(f.size, bool)
    for s in range(0, f.size, chunk):
        sl = slice(s, s + chunk)
        r, om = row[sl], 2 * np.pi * f[sl]
        w11, w31, w33 = t["w11"][r], t["w31"][r], t["w33"][r]
        s_re = g11[sl, None] * w11 + g33.real[sl, None] * w33
        s_im = g33.imag[sl, None] * w33
        k_re, k_im = kk.real[sl, None] * w31, kk.imag[sl, None] * w31
        w2, zw, sh = t["w2"][r], t["zw"][r], t["shift"][r]
        cand = np.zeros((om.size, 3 * m))
        for j, sign in enumerate((1.0, -1.0)):
            u = om[:, None] + sign * sh
            a = w2 - u * u
            b = zw * u
            mag = np.hypot(s_re + sign * k_im, s_im - sign * k_re)
            cand[:, j * m:(j + 1) * m] = om[:, None] * mag / np.sqrt(a * a + b * b)
        if st.size:                                            # standing modes: |dH+ + dH-| of the two halves
            cand[:, st] = 0.0
            cand[:, m + st] = 0.0
            (pr, pi, *_), (mr, mi, *_) = _inverse_d_rows(om, r, {k: t[k][:, st] for k in ("w2", "zw", "shift")})
            sym = s_re[:, st] + 1j * s_im[:, st]
            skew = k_re[:, st] + 1j * k_im[:, st]
            z = (pr + 1j * pi) * (sym - 1j * skew) + (mr + 1j * mi) * (sym + 1j * skew)
            cand[:, 2 * m + st] = om[:, None] * np.abs(z)
        none = ~(cand.max(axis=1) > 0)
        k = np.argmax(cand, axis=1)
        best[sl] = k
        share[sl] = cand[np.arange(om.size), k] / np.maximum(cand.sum(axis=1), np.finfo(float).tiny)
        none_all[sl] = none
    mode, wave = best % m, best // m
    if none_all.any():                   # H independent of every wheel mode at first order: point mobilities
        q = np.flatnonzero(none_all)
        con = wheel_contributions_rows(f[q], row[q], block.wheels)
        dh = np.zeros((m, 2, q.size), complex)
        mode[q], wave[q], share[q] = attribution_choice(
            dh, standing, lambda: np.moveaxis(sum(np.abs(con[k]) for k in ("Y11", "Y22", "Y33")), 0, -1))
    return mode, wave, share


# ----------------------------------------------------------------------------------------------- driver
def _block_charts(block: _Block, labels, n, band, f_max, opt: KernelOptions) -> dict:
    R, C = block.g.shape
    out = {"gain": np.full((2, R, C), np.nan), "freq": np.full((2, R, C), np.nan),
           "label": np.full((2, R, C), -1, int), "share": np.full((2, R, C), np.nan)}
    wrow, wmode, wwave, wf, wbw = _waves(block.wheels, opt.f_min, f_max)
    if wf.size == 0:
        return out
    if opt.panel_width > 0:           # the near/far split of the modal sum on equal panels of the whole band
        edges = np.linspace(opt.f_min, f_max, max(1, int(np.ceil((f_max - opt.f_min) / opt.panel_width))) + 1)
        block = replace(block, panels=build_panels(block.wheels, np.repeat(np.arange(R), edges.size - 1),
                                                   np.tile(edges[:-1], R), np.tile(edges[1:], R)))
    cells = _cells(R, wrow, wf, wbw, opt.f_min, f_max)
    crow, clo, chi, cbw, wave_cell = cells
    mrow, mf, mcell = _minima(block, crow, clo, chi, opt.tol_minimum)
    mbw = np.maximum(cbw[mcell], 1e-3)
    live = _live(block, wrow, wmode, wf, wbw, cells, (mrow, mf, mcell, mbw), opt)
    if not live.any():
        return out
    near = np.zeros(crow.size, bool)
    near[wave_cell[live]] = near[wave_cell[live] + 1] = True
    keep = near[mcell]
    mrow, mf, mbw = mrow[keep], mf[keep], mbw[keep]
    half = lambda bw: np.minimum(opt.reach * bw, opt.reach_max) + opt.base_step   # noqa: E731
    win = _merge(np.concatenate([wrow[live], mrow]),
                 np.concatenate([wf[live] - half(wbw[live]), mf - half(mbw)]),
                 np.concatenate([wf[live] + half(wbw[live]), mf + half(mbw)]))
    f, prow, seg = _grid(R, win, [(wrow, wf, wbw), (mrow, mf, mbw)], opt.f_min, f_max, opt.base_step)
    A, B = block.ab(f, prow)
    br = ratio.grid_brackets(A, B, block.g, block.mu, screen=opt.screen, segment=seg, group=win[0])
    hp = ratio.hidden_pairs(f, A, B, block.g, block.mu, lambda x, j: block.ab(x, prow[j]), opt.screen,
                            segment=seg, group=win[0], minimise=golden_brent_minimise)
    i = br["i"]
    c = np.concatenate([br["c"], hp["c"]])
    row = np.concatenate([br["group"], hp["group"]])
    lo = np.concatenate([f[i], hp["lo"]])
    hi = np.concatenate([f[i + 1], hp["hi"]])
    x0 = np.concatenate([f[i] + br["t"] * (f[i + 1] - f[i]), 0.5 * (hp["lo"] + hp["hi"])])
    direction = np.concatenate([br["direction"], hp["direction"]])
    jj = hp["j"]
    est_pair = (A[jj] * block.g[hp["group"], hp["c"]] + B[jj] * block.mu[hp["group"], hp["c"]]).real
    est = np.concatenate([br["r"], est_pair])
    m_rel, m_abs = opt.margin
    pair = np.concatenate([np.zeros(i.size, bool), np.ones(jj.size, bool)])
    up = np.where(pair, 1.5 * est + 0.1, est * (1 + m_rel) + m_abs)
    low = np.where(pair, -np.inf, est * (1 - m_rel) - m_abs)
    key = row * C + c
    sure_band = (lo >= band[0]) & (hi <= band[1])
    maybe_band = (hi >= band[0]) & (lo <= band[1])
    best_all = np.full(R * C, -np.inf)
    best_band = np.full(R * C, -np.inf)
    np.maximum.at(best_all, key, low)
    np.maximum.at(best_band, key[sure_band], low[sure_band])
    cand = (up > 1.0) & ((up >= best_all[key]) | (maybe_band & (up >= best_band[key])))
    if not cand.any():
        return out
    branch = np.concatenate([br["group"].astype(np.int64) * 2**40 + br["branch"], -1 - np.arange(jj.size)])
    angle = np.concatenate([br["angle"], np.zeros(jj.size)])
    c, row, lo, hi, x0, direction, key, branch, angle = (
        v[cand] for v in (c, row, lo, hi, x0, direction, key, branch, angle))
    gg, mm = block.g[row, c], block.mu[row, c]
    root, Ar, Br = _roots(block, row, gg, mm, lo, hi, x0, direction, branch, angle, opt)
    gain = (Ar * gg + Br * mm).real
    unstable = gain > 1.0
    dominant = []
    for k, in_class in enumerate((unstable, unstable & (root >= band[0]) & (root <= band[1]))):
        sel = np.flatnonzero(in_class)
        if sel.size == 0:
            continue
        order = sel[np.lexsort((root[sel], -gain[sel], key[sel]))]
        first = order[np.concatenate([[True], key[order][1:] != key[order][:-1]])]
        rr, cc = row[first], c[first]
        out["gain"][k, rr, cc], out["freq"][k, rr, cc] = gain[first], root[first]
        dominant.append((k, first))
    idx = _unique(np.concatenate([d for _, d in dominant]))
    mode, wave, share = _attribute(block, n, root[idx], row[idx], gg[idx], mm[idx])
    for k, first in dominant:
        p = np.searchsorted(idx, first)
        out["label"][k, row[first], c[first]] = wave[p] * len(labels) + mode[p]
        out["share"][k, row[first], c[first]] = share[p]
    return out


def _unique(x):
    """Sorted distinct values (``np.unique`` by sorting: its hashing path is slow on large integer arrays)."""
    x = np.sort(np.asarray(x).ravel())
    return x[np.concatenate([[True], x[1:] != x[:-1]])] if x.size else x


_RAIL: dict = {}


def _rail_table(track, f_max: float) -> RailTable:
    """The rail table of a track, built once per process (a few hundred thousand rail evaluations)."""
    key = (repr(track), f_max)
    if key not in _RAIL:
        _RAIL.clear()
        _RAIL[key] = RailTable(track, f_max=f_max, step=1.0 / 16)
    return _RAIL[key]


def fast_charts(batch, creepage, squeal_band, f_max: float, options: KernelOptions | None = None,
                progress=None) -> dict:
    """The dominant crossing of every row of a ``ChartBatch`` at every creepage (module doc).

    Parameters
    ----------
    batch : ChartBatch
        The R rows.
    creepage : array_like
        Creepages [1] (C,).
    squeal_band : tuple of float
        (low, high) [Hz] of the in-band dominant crossing.
    f_max : float
        Highest frequency [Hz].
    options : KernelOptions, optional
        Numerical settings.
    progress : callable, optional
        ``progress(done, total)`` after each block of rows.

    Returns
    -------
    dict
        Arrays (R, C): ``dominant_mode`` and ``dominant_squeal_mode`` (labels with wave suffix or ``stable``),
        ``dominant_frequency``, ``dominant_squeal_frequency`` [Hz], ``max_loop_gain``, ``max_squeal_loop_gain``
        [1], ``dominant_share``, ``dominant_squeal_share`` [1] (NaN where stable).
    """
    opt = options or KernelOptions()
    lam = np.atleast_1d(np.asarray(creepage, float))
    band = tuple(float(x) for x in squeal_band)
    g_all, mu_all = creep_factor_rows(batch.creep, lam)
    k11 = np.array([float(c.k_longitudinal) for c in batch.contact])
    k33 = np.array([float(c.kh) for c in batch.contact])
    rail = _rail_table(batch.track, float(f_max) + 100.0)
    labels = list(batch.labels)
    standing = batch.n == 0
    table = np.array([wave_label(m, "standing" if s else w) for w in WHEEL_WAVES + ("standing",)
                      for m, s in zip(labels, standing)] + [STABLE], dtype=object)
    R, C = batch.rows, lam.size
    res = {"gain": np.full((2, R, C), np.nan), "freq": np.full((2, R, C), np.nan),
           "label": np.full((2, R, C), -1, int), "share": np.full((2, R, C), np.nan)}
    step = max(1, int(opt.chunk_rows))
    for s in range(0, R, step):
        sl = slice(s, min(s + step, R))
        wheels = WheelRows(batch.n, 2 * np.pi * batch.frequency[sl], batch.damping_ratio[sl], batch.modal_mass[sl],
                           batch.psi[sl], batch.speed[sl] / batch.radius[sl], batch.active[sl])
        block = _Block(wheels, k11[sl], k33[sl], rail, g_all[sl], mu_all[sl])
        part = _block_charts(block, labels, batch.n, band, float(f_max), opt)
        for k in res:
            res[k][:, sl] = part[k]
        if progress is not None:
            progress(sl.stop, R)
    label = table[np.where(res["label"] < 0, table.size - 1, res["label"])]
    return {"dominant_mode": label[0], "dominant_squeal_mode": label[1],
            "dominant_frequency": res["freq"][0], "dominant_squeal_frequency": res["freq"][1],
            "max_loop_gain": res["gain"][0], "max_squeal_loop_gain": res["gain"][1],
            "dominant_share": res["share"][0], "dominant_squeal_share": res["share"][1]}
