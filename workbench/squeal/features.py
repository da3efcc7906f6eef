"""Shared machinery of the Nyquist crossings (:mod:`.nyquist`), the Sec. 6 mechanism (:mod:`.mechanism`) and the
direction maps (:mod:`.directions`): rotation rate, wave resonances, the mobility at arbitrary frequencies, the
feature grid, the vectorised root and minimum searches, and the ONE attribution rule of a frequency to a wheel
mode and travelling wave.

Feature grid (:func:`feature_grid`)
-----------------------------------
A creepage- and direction-independent frequency grid that resolves the wheel's sharp features with few points:
the wave resonances ``f_m -/+ n Omega / 2 pi`` of every mode (:func:`wave_resonances`; standing ``f_m`` for n = 0
and for the non-rotating wheel), the contact-coupled resonances (minima of ``|Y33|`` of the total contact mobility
between consecutive wave resonances, :func:`y33_minima`, by a vectorised golden-section search on the analytic
mobility), a uniform base grid and around every feature a local grid at ``offsets`` half-power bandwidths
``2 zeta f_m``.  The Nyquist crossings use the wide, sparse :data:`OFFSETS`; the direction maps, whose grid is
evaluated once for all directions, add a uniform ``1/8``-bandwidth comb over +-8 bandwidths
(:func:`uniform_offsets`).

Root refinement (:func:`refine_brackets`)
-----------------------------------------
Zeros of a vectorised real function of frequency in many brackets at once (safeguarded Illinois regula falsi;
one call of the function -- one mobility call -- per iteration for all brackets).  ``Im H`` of the loop gain per
creepage and ``Im B_phi`` per direction are both refined with it.

Attribution (:func:`attribute`)
-------------------------------
The loop gain along the resultant direction ``e_r = (c, s)`` (Eq. 11 for c = 1, s = 0; Eqs. 17/18) is::

    H = A g + B mu,   A = -(Y_rr - Y_r3 Y_3r / Y33),   B = -Y_3r / Y33

with ``Y_rr = e_r . Y . e_r``, ``Y_r3 = c Y13 + s Y23``, ``Y_3r = c Y31 + s Y32`` of the TOTAL contact mobility.
The wheel mobility is a sum over modes and travelling waves, ``Y = sum_k Y_k + Y_rail + Y_contact``
(``physics.wheel.wheel_mobility_contributions``).  A frequency is attributed to the mode/wave ``k`` whose
contribution changes H the most to first order::

    |dH_k| = |dH/dY_rr Y_rr,k + dH/dY_r3 Y_r3,k + dH/dY_3r Y_3r,k + dH/dY33 Y33,k|
    dH/dY_rr = -g,  dH/dY_r3 = g Y_3r / Y33,  dH/dY_3r = (g Y_r3 - mu) / Y33,  dH/dY33 = (mu - g Y_r3) Y_3r / Y33^2

the derivatives of H taken at the total mobility.  Why this rule: at a Nyquist crossing the question is which
wheel mode makes H what it is there, and H depends on the mode through Y33 as much as through Y31 -- a
contact-coupled resonance is a minimum of |Y33| (the denominator), where the mode that shapes Y33 is the one
that lifts |B|, even when another mode's Y31 contribution is as large.  The largest |contribution to Y31| alone
ignores that and can name a different mode for the same crossing; the first-order change of H weighs every path
(Y11, Y13, Y31, Y33) by its actual effect on H.  For a direction map (constant friction, g = 0) the rule is the
same applied to ``B_phi`` (the scale mu does not change the ranking), so that a stability chart at creepage
lambda, the mechanism report at the same creepage and the direction map at phi = 180 deg name the same mode and
wave for the same crossing.

Candidates are the backward and forward waves of every n > 0 mode of a rotating wheel and, for n = 0 modes and
for every mode of a non-rotating wheel, the standing wave (the sum of both halves, which are then equal).  The
rail and the contact springs are not candidates (they are not wheel modes).  ``share`` is the attributed
candidate's ``|dH_k|`` over the sum of all candidates' (a confidence).  Where no wheel mode changes H at first
order at all (every ``|dH_k|`` = 0, e.g. B_phi of a non-rotating wheel, which has no Y31, at the adhesion optimum
g = 0), the mode with the largest ``|Y11,k| + |Y22,k| + |Y33,k|`` (the point mobilities) is named instead.

The rule is the first-order change of the quantity being attributed; ``attribute(..., gradient=)`` applies it to
another quantity Q of the mobility.  A wave resonance of Fig. 11 is a maximum of the WHEEL's ``|Y_w,11|``: Q =
Y_w,11 is linear in the contributions, so it goes to the largest ``|Y11,k|``.  H's gradient would be the wrong
quantity there: at its own wave resonance the resonant wave dominates Y33 as well, H saturates in it (the four
paths above nearly cancel) and the other wave of the mode would be named for a feature that is not one of H.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..errors import ModelError
from ..labels import WAVES
from ..physics.wheel import WheelModes
from .loopgain import LoopGainOperator
from .system import MobilityOperator

__all__ = ["OFFSETS", "PAIRS", "WAVES", "wave_resonances", "mobility_at", "operator_at", "FeatureGrid",
           "uniform_offsets", "feature_grid", "y33_minima", "golden_minimise", "golden_brent_minimise",
           "refine_brackets", "hidden_pairs", "loop_gain_gradient", "attribute", "attribution_choice"]

# Offsets of the local grid around a feature, in half-power bandwidths 2 zeta f (both signs are used).
OFFSETS = np.array([0, .05, .1, .2, .35, .5, .75, 1, 1.5, 2, 3, 5, 8, 12, 20, 35, 60], dtype=float)
PAIRS = ("Y11", "Y12", "Y13", "Y21", "Y22", "Y23", "Y31", "Y32", "Y33")
_GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0


# ----------------------------------------------------------------------------------------------- waves, mobility
def wave_resonances(modes: WheelModes, rotation_rate: float, f_min: float = 0.0, f_max: float = np.inf,
                    min_bandwidth: float = 0.0) -> pd.DataFrame:
    """Wave resonances of a wheel modal model (Thompson's moving load, paper Eq. 4).

    n > 0 on a rotating wheel: backward ``f_m - n Omega/2 pi`` and forward ``f_m + n Omega/2 pi``; n = 0 (and every
    mode of a non-rotating wheel): one standing resonance ``f_m``.

    Parameters
    ----------
    modes : WheelModes
        The wheel modal model (``MobilityOperator.modes``).
    rotation_rate : float
        Omega [rad/s]; 0 for the non-rotating wheel.
    f_min, f_max : float
        Only resonances with ``f_min < frequency <= f_max`` [Hz].
    min_bandwidth : float
        Lower bound of the bandwidths [Hz].

    Returns
    -------
    pandas.DataFrame
        Columns ``mode``, ``n``, ``wave`` (backward/forward/standing), ``frequency`` [Hz] and ``bandwidth`` [Hz]
        (the half-power bandwidth ``2 zeta f_m`` of the wave's resonance, the same for both waves of a mode);
        sorted by frequency.
    """
    omega = float(rotation_rate)
    f_m = modes.omega / (2 * np.pi)
    shift = modes.n * omega / (2 * np.pi)
    rows = []
    for k in range(f_m.size):
        bw = max(2.0 * modes.zeta[k] * f_m[k], min_bandwidth)
        if modes.n[k] == 0 or omega == 0.0:
            rows.append((str(modes.label[k]), int(modes.n[k]), "standing", f_m[k], bw))
        else:
            rows.append((str(modes.label[k]), int(modes.n[k]), "backward", f_m[k] - shift[k], bw))
            rows.append((str(modes.label[k]), int(modes.n[k]), "forward", f_m[k] + shift[k], bw))
    df = pd.DataFrame(rows, columns=["mode", "n", "wave", "frequency", "bandwidth"])
    df = df[(df.frequency > f_min) & (df.frequency <= f_max)]
    return df.sort_values("frequency", kind="stable").reset_index(drop=True)


def mobility_at(mobility: MobilityOperator, frequency, component: str = "total", pairs=PAIRS) -> dict:
    """Mobility pairs of one component at arbitrary frequencies (any order and shape, repeats allowed).

    Parameters
    ----------
    mobility : MobilityOperator
        Called once, on the sorted unique frequencies.
    frequency : array_like
        Frequencies [Hz] > 0.
    component : str
        ``wheel``, ``rail``, ``contact`` or ``total``.
    pairs : sequence of str
        The pairs wanted, e.g. ``("Y31", "Y33")``.

    Returns
    -------
    dict
        Pair name -> complex array shaped like ``frequency`` [m/(N s)].
    """
    f = np.asarray(frequency, dtype=float)
    fu, inv = np.unique(f.ravel(), return_inverse=True)
    y = mobility(fu, component)
    return {k: y[int(k[1]) - 1, int(k[2]) - 1][inv].reshape(f.shape) for k in pairs}


def operator_at(mobility: MobilityOperator, frequency) -> LoopGainOperator:
    """The loop-gain operator of Eq. 11 (A, B, term coefficients) at arbitrary frequencies.

    Parameters
    ----------
    mobility : MobilityOperator
        The contact (total component used).
    frequency : array_like
        Frequencies [Hz] > 0, any order (:func:`mobility_at`).

    Returns
    -------
    LoopGainOperator
        On ``frequency`` as given.
    """
    f = np.asarray(frequency, dtype=float)
    y = mobility_at(mobility, f, pairs=("Y11", "Y13", "Y31", "Y33"))
    return LoopGainOperator(f, y["Y11"], y["Y13"], y["Y31"], y["Y33"])


# ----------------------------------------------------------------------------------------------- searches
def golden_minimise(fun, lo, hi, tol: float):
    """Minima of a vectorised ``fun`` (values at an array of points, one per interval) in the intervals [lo, hi],
    all at once by golden-section search (one call of ``fun`` per iteration) until every interval is narrower
    than ``tol``.  Returns (x, fun(x))."""
    a, b = np.array(lo, dtype=float), np.array(hi, dtype=float)
    c = b - _GOLDEN * (b - a)
    d = a + _GOLDEN * (b - a)
    fcd = fun(np.concatenate([c, d]), np.concatenate([np.arange(a.size)] * 2))
    fc, fd = fcd[: c.size], fcd[c.size:]
    idx = np.arange(a.size)
    while a.size and np.max(b - a) > tol:
        a, b, c, d, fc, fd = _golden_step(fun, idx, a, b, c, d, fc, fd)
    return np.where(fc < fd, c, d), np.minimum(fc, fd)


def _golden_step(fun, idx, a, b, c, d, fc, fd):
    """One golden-section step of every interval [a, b] with interior points c < d: keep the side of the smaller
    value, one new point per interval (one call of ``fun``)."""
    left = fc < fd                        # minimum in [a, d]
    b = np.where(left, d, b)
    a = np.where(left, a, c)
    new = np.where(left, b - _GOLDEN * (b - a), a + _GOLDEN * (b - a))
    fn = fun(new, idx)
    return (a, b, np.where(left, new, d), np.where(left, c, new), np.where(left, fn, fd),
            np.where(left, fc, fn))


def golden_brent_minimise(fun, lo, hi, tol: float, golden_steps: int = 6, max_iter: int = 200):
    """Minima of a vectorised ``fun`` in the intervals [lo, hi], all at once: ``golden_steps`` steps of the
    golden-section search of :func:`golden_minimise` (which choose the same basin as it does where the function
    has several minima), then Brent's method (R. P. Brent, *Algorithms for Minimization without Derivatives*,
    1973, ch. 5: parabolic interpolation through the three best points, golden-section steps where a parabola is
    not acceptable; the bounded form of ``scipy.optimize.fminbound``) on the narrowed interval of each, every
    interval stopping on its own when it is narrower than about ``tol`` (Brent's test
    ``|x - m| <= 2 t - (b - a)/2`` with ``t = sqrt(eps) |x| + tol/3``).  Where the minimum is smooth this needs
    far fewer evaluations than golden sections to ``tol`` (about 15 instead of 24 on the |Y33| cells of the
    kernel); ``fun(x, k)`` takes the points ``x`` of the intervals ``k``.  Returns (x, fun(x))."""
    a, b = np.array(lo, dtype=float), np.array(hi, dtype=float)
    n = a.size
    if n == 0:
        return a, a.copy()
    every = np.arange(n)
    c = b - _GOLDEN * (b - a)
    d = a + _GOLDEN * (b - a)
    fcd = fun(np.concatenate([c, d]), np.concatenate([every, every]))
    fc, fd = fcd[:n], fcd[n:]
    for _ in range(int(golden_steps)):
        a, b, c, d, fc, fd = _golden_step(fun, every, a, b, c, d, fc, fd)
    left = fc < fd
    b, a = np.where(left, d, b), np.where(left, a, c)
    gm = 1.0 - _GOLDEN                                   # (3 - sqrt 5) / 2
    sqrt_eps = np.sqrt(np.finfo(float).eps)
    x = a + gm * (b - a)                                 # best point so far, the second and third best (w, v)
    fx = np.asarray(fun(x, every), float)
    w, v, fw, fv = x.copy(), x.copy(), fx.copy(), fx.copy()
    step, prev = np.zeros(n), np.zeros(n)                # the last step and the one before it
    act = every
    for _ in range(int(max_iter)):
        m = 0.5 * (a[act] + b[act])
        t1 = sqrt_eps * np.abs(x[act]) + tol / 3.0
        t2 = 2.0 * t1
        go = np.abs(x[act] - m) > t2 - 0.5 * (b[act] - a[act])
        act, m, t1, t2 = act[go], m[go], t1[go], t2[go]
        if act.size == 0:
            break
        A, B, X, FX, W, V, FW, FV = a[act], b[act], x[act], fx[act], w[act], v[act], fw[act], fv[act]
        E, D = prev[act], step[act]
        para = np.abs(E) > t1
        r = (X - W) * (FX - FV)
        q = (X - V) * (FX - FW)
        p = (X - V) * q - (X - W) * r
        q = 2.0 * (q - r)
        p = np.where(q > 0, -p, p)
        q = np.abs(q)
        ok = para & (np.abs(p) < np.abs(0.5 * q * E)) & (p > q * (A - X)) & (p < q * (B - X))
        with np.errstate(divide="ignore", invalid="ignore"):
            d_par = np.where(ok, p / np.where(ok, q, 1.0), 0.0)
        to_end = ok & ((X + d_par - A < t2) | (B - X - d_par < t2))
        d_par = np.where(to_end, t1 * (np.sign(m - X) + (m == X)), d_par)
        e_gold = np.where(X >= m, A - X, B - X)
        E = np.where(ok, D, e_gold)                      # a parabolic step remembers the step before it
        D = np.where(ok, d_par, gm * e_gold)
        u = X + (np.sign(D) + (D == 0)) * np.maximum(np.abs(D), t1)
        fu = np.asarray(fun(u, act), float)
        better = fu <= FX
        a[act] = np.where(better, np.where(u >= X, X, A), np.where(u < X, u, A))
        b[act] = np.where(better, np.where(u >= X, B, X), np.where(u < X, B, u))
        to_w = ~better & ((fu <= FW) | (W == X))
        to_v = ~better & ~to_w & ((fu <= FV) | (V == X) | (V == W))
        v[act] = np.where(better | to_w, W, np.where(to_v, u, V))
        fv[act] = np.where(better | to_w, FW, np.where(to_v, fu, FV))
        w[act] = np.where(better, X, np.where(to_w, u, W))
        fw[act] = np.where(better, FX, np.where(to_w, fu, FW))
        x[act] = np.where(better, u, X)
        fx[act] = np.where(better, fu, FX)
        prev[act], step[act] = E, D
    return x, fx


def refine_brackets(fun, lo, hi, flo=None, fhi=None, tol: float = 1e-4, max_iter: int = 60):
    """Zeros of a real function in the brackets [lo, hi] (opposite signs at the ends), all at once.

    ``fun(x, k)``: the function at the points ``x`` for the brackets ``k`` (index arrays of equal length), so
    that every bracket may carry its own parameters (a creepage, a direction).  ``flo``, ``fhi``: the values at
    the ends if known (else one call computes them).

    Safeguarded Illinois (regula falsi with halving of a retained end): each iteration evaluates, in ONE call,
    the Illinois point x and x -/+ tol/4 of every open bracket, and keeps the narrowest sub-bracket; a bracket
    that has not halved in three iterations is bisected.  Stops when every bracket is narrower than ``tol``;
    returns (roots, calls): the roots by linear interpolation inside the final bracket and the number of calls
    of ``fun``."""
    lo, hi = np.array(lo, float), np.array(hi, float)
    calls = 0
    if lo.size == 0:
        return lo, calls
    if flo is None or fhi is None:
        every = np.arange(lo.size)
        f0 = np.asarray(fun(np.concatenate([lo, hi]), np.concatenate([every, every])), float)
        calls += 1
        flo, fhi = f0[: lo.size], f0[lo.size:]
    flo, fhi = np.array(flo, float), np.array(fhi, float)
    if np.any(np.sign(flo) * np.sign(fhi) > 0):
        raise ModelError("brackets", "the function has the same sign at both ends of a bracket")
    side = np.zeros(lo.size, int)           # which end was retained last (-1 lo, +1 hi) for the Illinois halving
    width_ref = hi - lo
    stall = np.zeros(lo.size, int)
    wlo, whi = np.ones(lo.size), np.ones(lo.size)
    for _ in range(max_iter):
        open_ = hi - lo > tol
        if not open_.any():
            break
        k = np.nonzero(open_)[0]
        a, b, fa, fb = lo[k], hi[k], flo[k] * wlo[k], fhi[k] * whi[k]
        den = fb - fa
        x = np.where(den != 0, b - fb * (b - a) / np.where(den != 0, den, 1.0), 0.5 * (a + b))
        bis = stall[k] >= 3
        x = np.where(bis, 0.5 * (a + b), x)
        d = tol / 4
        x = np.clip(x, a + d, b - d)
        pts = np.stack([np.maximum(x - d, a + d / 2), x, np.minimum(x + d, b - d / 2)], axis=1)   # (K, 3)
        fp = np.asarray(fun(pts.ravel(), np.repeat(k, 3)), float).reshape(-1, 3)
        calls += 1
        # candidate points a < p0 <= p1 <= p2 < b: narrowest sub-bracket with a sign change
        xs = np.concatenate([a[:, None], pts, b[:, None]], axis=1)
        fs = np.concatenate([flo[k][:, None], fp, fhi[k][:, None]], axis=1)
        change = (fs[:, :-1] > 0) != (fs[:, 1:] > 0)
        widths = np.where(change, xs[:, 1:] - xs[:, :-1], np.inf)
        j = np.argmin(widths, axis=1)
        r = np.arange(k.size)
        new_lo, new_hi = xs[r, j], xs[r, j + 1]
        new_flo, new_fhi = fs[r, j], fs[r, j + 1]
        kept_lo = new_lo == a                     # the lower end was retained
        kept_hi = new_hi == b
        # Illinois: halve the weight of an end retained twice in a row
        wlo[k] = np.where(kept_lo & (side[k] == -1), wlo[k] * 0.5, np.where(kept_lo, wlo[k], 1.0))
        whi[k] = np.where(kept_hi & (side[k] == 1), whi[k] * 0.5, np.where(kept_hi, whi[k], 1.0))
        side[k] = np.where(kept_lo & ~kept_hi, -1, np.where(kept_hi & ~kept_lo, 1, 0))
        lo[k], hi[k], flo[k], fhi[k] = new_lo, new_hi, new_flo, new_fhi
        halved = (hi[k] - lo[k]) <= 0.5 * width_ref[k]
        width_ref[k] = np.where(halved, hi[k] - lo[k], width_ref[k])
        stall[k] = np.where(halved | bis, 0, stall[k] + 1)
    den = fhi - flo
    t = np.where(den != 0, -flo / np.where(den != 0, den, 1.0), 0.5)
    return lo + np.clip(t, 0, 1) * (hi - lo), calls


def hidden_pairs(fun, f, H, screen: float, tol: float = 1e-5, rel: float = 0.25):
    """Brackets of crossing PAIRS hidden between grid points, for rows of complex values ``H`` (R, F) on the grid
    ``f``: where ``|Im H|`` has a local minimum on the grid without a sign change (the curve touches or just dips
    across the real axis between two grid points), with ``Re H > screen`` and ``|Im H| < rel |H|``, ``s Im H``
    (s the sign there) is minimised by :func:`golden_minimise` over the two neighbouring intervals on the
    analytic ``fun(x, r)`` (Im H at points x of rows r); a negative minimum at x gives the brackets
    [f_(i-1), x] and [x, f_(i+1)].  Returns (row, lo, hi, direction of the crossing: +1 Im from - to +)."""
    im, re, mag = H.imag, H.real, np.abs(H)
    pos = im > 0
    a = np.abs(im)
    cand = ((pos[:, :-2] == pos[:, 1:-1]) & (pos[:, 1:-1] == pos[:, 2:]) & (a[:, 1:-1] < a[:, :-2])
            & (a[:, 1:-1] <= a[:, 2:]) & (re[:, 1:-1] > screen) & (a[:, 1:-1] < rel * mag[:, 1:-1]))
    c, j = np.nonzero(cand)
    i = j + 1
    empty = (np.array([], int), np.array([]), np.array([]), np.array([], int))
    if c.size == 0:
        return empty
    s = np.where(pos[c, i], 1.0, -1.0)
    lo, hi = f[i - 1], f[i + 1]
    x, fmin = golden_minimise(lambda x, k: s[k] * fun(x, c[k]), lo, hi, tol)
    dip = fmin < 0
    if not dip.any():
        return empty
    c, lo, hi, x, s = c[dip], lo[dip], hi[dip], x[dip], s[dip].astype(int)
    return (np.concatenate([c, c]), np.concatenate([lo, x]), np.concatenate([x, hi]), np.concatenate([-s, s]))


# ----------------------------------------------------------------------------------------------- feature grid
def y33_minima(mobility: MobilityOperator, edges, f_min: float, f_max: float, bandwidth=None,
               tol: float = 1e-3) -> pd.DataFrame:
    """The contact-coupled resonances: minima of ``|Y33|`` of the total contact mobility (anti-resonances of Y33)
    between consecutive ``edges`` and in [f_min, first], [last, f_max].

    A vectorised golden-section search (:func:`golden_minimise`), all intervals at once.  Minima that end on an
    interval end (|Y33| monotonic there) are dropped.

    Parameters
    ----------
    mobility : MobilityOperator
        The contact.
    edges : array_like
        Interval ends [Hz], e.g. the wave resonances.
    f_min, f_max : float
        The outer interval ends [Hz].
    bandwidth : array_like, optional
        Bandwidth [Hz] per edge; each minimum gets the smaller bandwidth of its two ends (NaN without).
    tol : float
        Width [Hz] to which every interval is narrowed.

    Returns
    -------
    pandas.DataFrame
        Columns ``frequency`` [Hz], ``y33`` [m/(N s)], ``bandwidth`` [Hz].
    """
    e = np.asarray(edges, dtype=float)
    inside = (e > f_min) & (e < f_max)
    bw_e = np.full(e.size, np.nan) if bandwidth is None else np.asarray(bandwidth, float)
    e, bw_e = e[inside], bw_e[inside]
    order = np.argsort(e, kind="stable")
    e, bw_e = e[order], bw_e[order]
    lo = np.concatenate([[f_min], e])
    hi = np.concatenate([e, [f_max]])
    bw = np.fmin(np.concatenate([[np.inf], bw_e]), np.concatenate([bw_e, [np.inf]]))
    keep = hi - lo > 4 * tol
    lo, hi, bw = lo[keep], hi[keep], bw[keep]
    if lo.size == 0:
        return pd.DataFrame({"frequency": [], "y33": [], "bandwidth": []})
    x, y = golden_minimise(lambda f, k: np.abs(mobility_at(mobility, f, pairs=("Y33",))["Y33"]), lo, hi, tol)
    inner = (x - lo > 2 * tol) & (hi - x > 2 * tol)
    return pd.DataFrame({"frequency": x[inner], "y33": y[inner], "bandwidth": bw[inner]})


@dataclass(frozen=True)
class FeatureGrid:
    """The creepage-independent grid of the refined methods and the features it was built from.

    Parameters
    ----------
    frequency : numpy.ndarray
        The merged grid [Hz], strictly increasing.
    waves : pandas.DataFrame
        The wave resonances (:func:`wave_resonances`).
    minima : pandas.DataFrame
        The contact-coupled resonances (:func:`y33_minima`).
    operator : LoopGainOperator, optional
        The loop-gain operator on ``frequency`` (A and B computed once), if asked for.
    """

    frequency: np.ndarray          # merged grid [Hz], strictly increasing
    waves: pd.DataFrame            # wave_resonances
    minima: pd.DataFrame           # y33_minima (contact-coupled resonances)
    operator: LoopGainOperator | None = None   # on ``frequency`` (A, B computed once), if asked for

    def features(self) -> pd.DataFrame:
        """All features of the grid.

        Returns
        -------
        pandas.DataFrame
            Columns ``frequency`` [Hz], ``bandwidth`` [Hz], ``kind`` (wave resonance / contact-coupled resonance).
        """
        w = self.waves.assign(kind="wave resonance")[["frequency", "bandwidth", "kind"]]
        m = self.minima.assign(kind="contact-coupled resonance")[["frequency", "bandwidth", "kind"]]
        return pd.concat([w, m], ignore_index=True)

    def nearest(self, f):
        """The nearest feature of each frequency, distances in units of the features' bandwidths.

        Parameters
        ----------
        f : array_like
            Frequencies [Hz], 1-D.

        Returns
        -------
        tuple of numpy.ndarray
            (kind, feature frequency [Hz]) per frequency.
        """
        feats = self.features()
        if feats.empty or np.size(f) == 0:
            return np.full(np.size(f), "", dtype=object), np.full(np.size(f), np.nan)
        dist = np.abs(np.asarray(f)[:, None] - feats.frequency.values[None, :]) / feats.bandwidth.values[None, :]
        j = np.argmin(dist, axis=1)
        return feats.kind.values[j].astype(object), feats.frequency.values[j]


def uniform_offsets(points_per_bandwidth: float = 8.0, half_width: float = 8.0) -> np.ndarray:
    """Offsets of a uniform comb around a feature, merged with :data:`OFFSETS`.

    Parameters
    ----------
    points_per_bandwidth : float
        The comb's step is ``1 / points_per_bandwidth`` bandwidths.
    half_width : float
        The comb reaches ``half_width`` bandwidths.

    Returns
    -------
    numpy.ndarray
        Non-negative offsets [bandwidths] (for :func:`feature_grid`, which mirrors them).
    """
    comb = np.arange(0.0, half_width + 0.5 / points_per_bandwidth, 1.0 / points_per_bandwidth)
    return np.union1d(comb, OFFSETS)


def feature_grid(mobility: MobilityOperator, f_max: float = 6000.0, f_min: float = 0.1, base_step: float = 2.0,
                 offsets=OFFSETS, min_bandwidth: float = 1e-3, operator: bool = True) -> FeatureGrid:
    """The feature grid of a contact (module doc): a base grid and local grids around every wave resonance and
    every contact-coupled resonance.

    Parameters
    ----------
    mobility : MobilityOperator
        The contact.
    f_max, f_min : float
        The grid spans [f_min, f_max] [Hz].
    base_step : float
        Step [Hz] (about) of the uniform base grid.
    offsets : array_like
        Non-negative offsets [bandwidths] of the local grids (mirrored to both sides).
    min_bandwidth : float
        Bandwidths [Hz] below it (undamped modes) are raised to it; a minimum of Y33 without a finite bandwidth
        (outermost intervals) uses the median wave bandwidth.
    operator : bool
        Also compute the loop-gain operator on the grid (one mobility call).

    Returns
    -------
    FeatureGrid
        The grid and its features.
    """
    if not (0 < f_min < f_max) or not np.isfinite(f_max):
        raise ModelError("f_max", f"need 0 < f_min < f_max < inf, got f_min={f_min!r}, f_max={f_max!r}")
    waves = wave_resonances(mobility.modes, mobility.rotation_rate, 0.0, f_max, min_bandwidth)
    waves = waves[waves.frequency >= f_min].reset_index(drop=True)
    minima = y33_minima(mobility, waves.frequency.values, f_min, f_max, waves.bandwidth.values)
    bw_w = waves.bandwidth.values
    bw_m = minima.bandwidth.values
    bw_m = np.maximum(np.where(np.isfinite(bw_m), bw_m, np.median(bw_w) if bw_w.size else 1.0), min_bandwidth)
    centres = np.concatenate([waves.frequency.values, minima.frequency.values])
    bws = np.concatenate([bw_w, bw_m])
    off = np.concatenate([-np.asarray(offsets)[::-1], np.asarray(offsets)])
    local = (centres[:, None] + bws[:, None] * off[None, :]).ravel()
    n_base = int(np.ceil((f_max - f_min) / base_step))
    base = np.linspace(f_min, f_max, n_base + 1)
    f = np.concatenate([base, local])
    f = np.unique(f[(f >= f_min) & (f <= f_max)])
    f = f[np.concatenate([[True], np.diff(f) > 1e-7])]                 # merge near-duplicates
    minima = minima.assign(bandwidth=bw_m)
    op = operator_at(mobility, f) if operator else None
    return FeatureGrid(f, waves, minima, op)


# ----------------------------------------------------------------------------------------------- attribution
def loop_gain_gradient(mobility: MobilityOperator, frequency, g=0.0, mu=1.0, c=1.0, s=0.0) -> dict:
    """The derivatives dH/dY_pq of ``H = A g + B mu`` along ``e_r = (c, s)`` at the total mobility (module doc).

    Parameters
    ----------
    mobility : MobilityOperator
        The contact.
    frequency : array_like
        Frequencies [Hz], 1-D, any order.
    g : float or array_like
        F3/V dmu/dlambda [N s/m] (scalar or like ``frequency``).
    mu : float or array_like
        Friction coefficient [1].
    c, s : float or array_like
        Components of the direction ``e_r`` of the creep force on the rail (``loopgain.direction_vectors``).

    Returns
    -------
    dict
        Pair name (Y11..Y33) -> complex array like ``frequency`` [N s/m].
    """
    f = np.asarray(frequency, float)
    g, mu, c, s = (np.broadcast_to(np.asarray(x, float), f.shape) for x in (g, mu, c, s))
    y = mobility_at(mobility, f)
    y_r3 = c * y["Y13"] + s * y["Y23"]
    y_3r = c * y["Y31"] + s * y["Y32"]
    y_33 = y["Y33"]
    d_rr, d_r3, d_3r, d_33 = -g, g * y_3r / y_33, (g * y_r3 - mu) / y_33, (mu - g * y_r3) * y_3r / y_33**2
    return {"Y11": d_rr * c * c, "Y12": d_rr * c * s, "Y21": d_rr * c * s, "Y22": d_rr * s * s,
            "Y13": d_r3 * c, "Y23": d_r3 * s, "Y31": d_3r * c, "Y32": d_3r * s, "Y33": d_33}


def attribute(mobility: MobilityOperator, frequency, g=0.0, mu=1.0, c=1.0, s=0.0, *, gradient=None):
    """The mode and wave whose contribution changes the loop gain ``H = A g + B mu`` along ``e_r = (c, s)`` the
    most to first order (module doc: the one attribution rule of the package).

    Defaults: the Eq. 11 direction (c, s) = (1, 0) at constant friction (g = 0, mu = 1), i.e. ``B = -Y31/Y33``.

    Parameters
    ----------
    mobility : MobilityOperator
        The contact.
    frequency : array_like
        Frequencies [Hz] (any order, repeats allowed).
    g : float or array_like
        F3/V dmu/dlambda [N s/m], scalar or like ``frequency``.
    mu : float or array_like
        Friction coefficient [1].
    c, s : float or array_like
        Components of the direction ``e_r`` (``loopgain.direction_vectors``).
    gradient : dict, optional
        For attributing another quantity Q of the mobility by the same rule: pair -> dQ/dY_pq (scalars or arrays
        like ``frequency``; e.g. ``{"Y11": 1}`` for a wheel point-mobility maximum), replacing H's.

    Returns
    -------
    tuple of numpy.ndarray
        (mode, wave, share): mode labels, waves (backward/forward/standing) and the attributed candidate's share of
        the summed first-order changes [1].
    """
    f = np.atleast_1d(np.asarray(frequency, float))
    if f.size == 0:
        return np.array([], dtype=object), np.array([], dtype=object), np.array([], float)
    grad = loop_gain_gradient(mobility, f, g, mu, c, s) if gradient is None else gradient
    fu, inv = np.unique(f, return_inverse=True)
    con = mobility.contributions(fu)
    dh = sum(np.asarray(d) * con[k].values[..., inv] for k, d in grad.items())           # (M, 2, F)
    n = con["n"].values
    standing = (n == 0) | (float(mobility.rotation_rate) == 0.0)
    k, w, share = attribution_choice(
        dh, standing, lambda: sum(np.abs(con[p].values[..., inv]) for p in ("Y11", "Y22", "Y33")))
    labels = con["mode"].values.astype(str)
    return labels[k].astype(object), np.array(WAVES, dtype=object)[w], share


def attribution_choice(dh, standing, point=None):
    """The candidate the attribution rule names (module doc), from the first-order changes of H per mode and wave.

    Parameters
    ----------
    dh : numpy.ndarray
        Complex first-order changes of the attributed quantity, shape (M, 2, F): per mode, backward (the d+ term)
        and forward half, per frequency.
    standing : numpy.ndarray
        (M,) bool: the mode's two halves form a standing wave (n = 0 or the non-rotating wheel).
    point : callable, optional
        Returns the (M, 2, F) point-mobility magnitudes ``|Y11,k| + |Y22,k| + |Y33,k|`` of the fallback (called
        only where no mode changes the quantity at first order).

    Returns
    -------
    tuple of numpy.ndarray
        (mode index into the M modes, wave index into ``WAVES`` (backward, forward, standing), share [1]), each (F,).
    """
    dh = np.asarray(dh)
    m, f = dh.shape[0], dh.shape[-1]
    standing = np.asarray(standing, bool)

    def candidates(z):
        """(3M, F) scores: backward, forward (travelling waves only), standing (sum of both halves)."""
        mag = np.where(standing[:, None, None], 0.0, np.abs(z))
        stand = np.where(standing[:, None], np.abs(z.sum(axis=1)), 0.0)
        return np.concatenate([mag[:, 0], mag[:, 1], stand], axis=0)

    cand = candidates(dh)
    none = ~(cand.max(axis=0) > 0)
    if np.any(none) and point is not None:   # H independent of every wheel mode at first order: point mobilities
        cand = np.where(none[None, :], candidates(point()), cand)
    best = np.argmax(cand, axis=0)
    share = cand[best, np.arange(f)] / np.maximum(cand.sum(axis=0), np.finfo(float).tiny)
    return best % m, best // m, share
