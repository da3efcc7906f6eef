"""Creep force - creepage law of the paper (Sec. 3, 3.1, 5.2, 7): Polach's model with falling friction.

Adhesion coefficient for pure longitudinal creepage, Polach (paper Eqs. 7, 8)::

    mu1 = (2 mu / pi) [k_A eps / (1 + (k_A eps)^2) + atan(k_S eps)],   eps = G pi a b C11 lambda / (4 Q mu)

with ``k = (k_A + k_S) / 2`` (Eq. 5) and a friction coefficient falling with the sliding velocity ``v = |lambda| V0``:
Kraft (Eq. 9, the paper's choice) ``mu = mu0 [1 - 0.5 exp(-0.138/|v|) - 0.5 exp(-6.9/|v|)]``, Polach's exponential
law (Eq. 6) ``mu = mu0 [(1 - A) exp(-B |v|) + A]``, or ``"constant"`` (``mu = mu0``, the case of Sec. 7, Eq. 18).

Units: SI throughout. Creepage ``lambda`` is a fraction (0.0062, not 0.62 %), speeds m/s, forces N, G in Pa, half-axes
in m. ``mu1`` and its gradient ``d mu1 / d lambda`` are dimensionless (gradient per unit creepage);
``g = F3 / V * d mu1 / d lambda`` (the creepage factor of the loop gain, Eq. 11) is in N s/m.

Ranges: mu0, speed, wheel load, half-axes and shear modulus are checked against :mod:`workbench.ranges`; a result
that is not finite is a ModelError.

Symmetry: mu1 is odd in lambda and its gradient is even.  Everything is evaluated for |lambda| (where ``v = lambda V0``
is analytic, so the complex step works for the second derivative) and mapped back with the symmetry.  At lambda = 0
the gradient is its limit, the linear-theory slope ``k G a b C11 / Q`` (``initial_slope``); Kraft's law is smooth
(all derivatives of exp(-c/v) vanish at v = 0) so mu1 is twice differentiable there.

Combined creepage (Sec. 7, Eqs. 17, 18): the resultant creepage ``lambda_r`` acting in the direction ``phi`` of the
resultant creep force (angle to the running direction, **radians**; the paper's 186.3 deg is
``numpy.deg2rad(186.3)``) uses the same law with C11 replaced by the direction-dependent Kalker coefficient of
Polach's combined-creepage formulation (O. Polach, "Creep forces in simulations of traction vehicles running on
adhesion limit", Wear 258 (2005) 992-1000)::

    C(phi) = sqrt((C11 cos phi)^2 + (C22 sin phi)^2)

This assumes the creep force collinear with the creepage (no spin), as Polach does.  ``C(0) = C11``.

Kalker's coefficients (``kalker_coefficients``) are interpolated in the shipped table
``data/paper/kalker_coefficients.csv``: bilinear in (g, nu) on each half of the table, g = a/b for a/b <= 1 and
g = b/a for a/b >= 1 (Kalker's own indexing), which reproduces the nodes exactly.  The paper's C11 = 5.31 stays the
default of ``CreepLaw`` (the table interpolates to 5.125 at a/b = 1.8, nu = 0.3).
"""
from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import RegularGridInterpolator
from scipy.optimize import brentq

from .. import datasets, paper, ranges
from ..errors import ModelError

__all__ = ["CreepLaw", "kalker_coefficients", "direction_coefficient", "KALKER_TABLE", "law_groups",
           "optimum_creepages"]

KALKER_TABLE = "paper/kalker_coefficients.csv"   # registry name of Kalker's table (workbench.datasets)
_LAWS = ("kraft", "polach", "constant")
_CSTEP = 1e-30  # complex-step size (relative to creepage)


def _check_creepage(creepage):
    lam = np.asarray(creepage, dtype=float)
    if not np.all(np.isfinite(lam)) or np.any(np.abs(lam) >= 1.0):
        raise ModelError("creepage", f"must be finite and inside (-1, 1) (a fraction, not %), got {creepage!r}")
    return lam


def _finite(values, what: str):
    """``values`` if all are finite, else a ModelError (a creep law result that is not finite is never passed on)."""
    if not np.all(np.isfinite(values)):
        raise ModelError(what, "the creep law gives a value that is not finite for these parameters (they overflow "
                               "Eqs. 7-9)")
    return values


@dataclass(frozen=True)
class CreepLaw:
    """Polach creep law (Eqs. 5-9) for one contact; the defaults are the paper's case (Sec. 3.1, Table 1, 60 km/h).

    Fields may be numpy arrays that broadcast with the creepage (one law per operating point).

    Parameters
    ----------
    mu0 : float
        Maximum (static) friction coefficient [1].
    k_a, k_s : float
        Polach's reduction factors of the adhesion and slip areas [1] (Eq. 5, 0 < k <= 1).
    shear_modulus : float
        G [Pa] (Eq. 8).
    a, b : float
        Longitudinal and lateral contact half-axes [m].
    wheel_load : float
        Q [N] (Eq. 8; also F3 of the loop gain by default).
    c11 : float
        Kalker's coefficient C11 [1].
    speed : float
        Rolling velocity V0 [m/s] (Eq. 9: v = lambda V0).
    friction : {"kraft", "polach", "constant"}
        Falling friction law: Kraft (Eq. 9), Polach's exponential (Eq. 6 with ``A``, ``B``) or constant mu0.
    A : float
        Eq. 6: mu_inf / mu0 [1].
    B : float
        Eq. 6: decay coefficient [s/m].
    kraft_weights : tuple of float
        Weights of the exponentials of Eq. 9 [1].
    kraft_velocities : tuple of float
        Velocities of the exponentials of Eq. 9 [m/s].
    """

    mu0: float = paper.default("creep.friction.mu0")
    k_a: float = paper.default("creep.polach.k_a")
    k_s: float = paper.default("creep.polach.k_s")
    shear_modulus: float = paper.default("creep.shear_modulus.value")
    a: float = paper.default("contact.table1.a")
    b: float = paper.default("contact.table1.b")
    wheel_load: float = paper.default("contact.table1.wheel_load")
    c11: float = paper.default("contact.table1.c11")
    speed: float = paper.default("operating.speed")
    friction: str = paper.default("creep.friction.law")
    A: float = paper.default("creep.polach_exponential.A")
    B: float = paper.default("creep.polach_exponential.B")
    kraft_weights: tuple[float, ...] = paper.default("creep.kraft.weights")
    kraft_velocities: tuple[float, ...] = paper.default("creep.kraft.velocities")

    def __post_init__(self):
        positive = ("mu0", "shear_modulus", "a", "b", "wheel_load", "c11", "speed", "k_a", "k_s")
        for name in positive:
            try:
                value = np.asarray(getattr(self, name), dtype=float)
            except (TypeError, ValueError):
                raise ModelError(name, f"must be a number, got {getattr(self, name)!r}") from None
            if not np.all(np.isfinite(value)) or np.any(value <= 0):
                raise ModelError(name, f"must be finite and > 0, got {getattr(self, name)!r}")
        for name in ("k_a", "k_s"):
            if np.any(np.asarray(getattr(self, name)) > 1):
                raise ModelError(name, "Polach's reduction factors are <= 1 (Eq. 5)")
        for name, key in (("mu0", "friction"), ("speed", "speed"), ("wheel_load", "wheel_load"), ("a", "half_axis"),
                          ("b", "half_axis"), ("shear_modulus", "shear_modulus")):
            ranges.check(key, getattr(self, name), name)
        if self.friction not in _LAWS:
            raise ModelError("friction", f"must be one of {_LAWS}, got {self.friction!r}")
        if self.friction == "polach":
            if np.any(np.asarray(self.A) < 0) or np.any(np.asarray(self.A) > 1):
                raise ModelError("A", "Eq. 6: A = mu_inf / mu0 must lie in [0, 1]")
            if np.any(np.asarray(self.B) < 0):
                raise ModelError("B", "Eq. 6: B must be >= 0 [s/m]")
        if len(self.kraft_weights) != len(self.kraft_velocities) or min(self.kraft_velocities) <= 0:
            raise ModelError("kraft_velocities", "need one velocity > 0 per weight")

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_toml(cls, creep: Path | str | None = None, contact: Path | str | None = None,
                  operating: Path | str | None = None, **overrides) -> "CreepLaw":
        """The paper's case (Sec. 3.1, Table 1, 60 km/h) from ``data/paper/{creep,contact,operating}.toml``.

        Parameters
        ----------
        creep, contact, operating : str or pathlib.Path, optional
            A user's TOML files of the layout of ``data/paper/creep.toml``, ``contact.toml``, ``operating.toml``;
            default the paper's (hash-checked).
        **overrides
            Fields to set instead of the files' values.

        Returns
        -------
        CreepLaw
        """
        cr, co, op = paper.load("creep", creep), paper.load("contact", contact), paper.load("operating", operating)
        t1 = co["table1"]
        kw = dict(mu0=cr["friction"]["mu0"], k_a=cr["polach"]["k_a"], k_s=cr["polach"]["k_s"],
                  shear_modulus=cr["shear_modulus"]["value"], a=t1["a"], b=t1["b"], wheel_load=t1["wheel_load"],
                  c11=t1["c11"], speed=op["speed"], friction=cr["friction"]["law"],
                  A=cr["polach_exponential"]["A"], B=cr["polach_exponential"]["B"],
                  kraft_weights=tuple(cr["kraft"]["weights"]), kraft_velocities=tuple(cr["kraft"]["velocities"]))
        kw.update(overrides)
        return cls(**kw)

    def replace(self, **changes) -> "CreepLaw":
        """A copy with some fields changed (``dataclasses.replace``, validated).

        Parameters
        ----------
        **changes
            Field values.

        Returns
        -------
        CreepLaw
        """
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """The fields as a plain dict.

        Returns
        -------
        dict
        """
        return dataclasses.asdict(self)

    # ------------------------------------------------------------------ the law
    @property
    def k(self):
        """Kalker reduction factor k = (k_A + k_S) / 2 [-] (Eq. 5)."""
        return 0.5 * (np.asarray(self.k_a) + np.asarray(self.k_s))

    @property
    def _c(self):
        """eps * mu / lambda = G pi a b C11 / (4 Q) [-] (Eq. 8)."""
        return self.shear_modulus * np.pi * np.asarray(self.a) * self.b * self.c11 / (4.0 * np.asarray(self.wheel_load))

    @property
    def initial_slope(self):
        """d mu1/d lambda at lambda = 0 [-]: (2/pi)(k_A + k_S) G pi a b C11/(4Q) = k G a b C11 / Q (Eqs. 5, 7, 8)."""
        return self.k * self.shear_modulus * np.asarray(self.a) * self.b * self.c11 / np.asarray(self.wheel_load)

    def _mu(self, v):
        """Friction coefficient and d mu / d v [s/m] for a sliding velocity v >= 0 (real or complex-step) [m/s]."""
        mu0 = np.asarray(self.mu0, dtype=float)
        if self.friction == "constant":
            return mu0 + 0 * v, 0 * v
        if self.friction == "polach":  # Eq. 6
            e = np.exp(-np.asarray(self.B) * v)
            return mu0 * ((1 - self.A) * e + self.A), -mu0 * (1 - self.A) * np.asarray(self.B) * e
        mu, dmu = mu0 + 0 * v, 0 * v  # Eq. 9, exp(-c/v) and its derivative are flat zero for v -> 0
        for w, c in zip(self.kraft_weights, self.kraft_velocities):
            ok = np.real(v) > c / 700.0
            vs = np.where(ok, v, 1.0)
            e = np.where(ok, np.exp(-c / vs), 0.0)
            mu = mu - mu0 * w * e
            dmu = dmu - mu0 * w * np.where(ok, e * c / vs**2, 0.0)
        return mu, dmu

    def friction_coefficient(self, creepage):
        """Falling friction coefficient mu(v = |lambda| V0) (Eq. 9, Eq. 6 or constant).

        Parameters
        ----------
        creepage : float or array_like
            Longitudinal creepage lambda [1], a fraction in (-1, 1) (0.0062, not 0.62 %).

        Returns
        -------
        numpy.ndarray
            mu [1].
        """
        return self._mu(np.abs(_check_creepage(creepage)) * self.speed)[0]

    def _pos(self, lam):
        """(mu1, d mu1/d lambda) for lambda >= 0 (analytic in lambda, so complex-step safe)."""
        mu, dmu_dv = self._mu(lam * self.speed)
        dmu = dmu_dv * self.speed
        c = self._c
        eps = c * lam / mu                                   # Eq. 8
        deps = c / mu * (1.0 - lam * dmu / mu)
        ka, ks = np.asarray(self.k_a), np.asarray(self.k_s)
        x = ka * eps
        F = x / (1 + x**2) + np.arctan(ks * eps)             # bracket of Eq. 7
        dF = ka * (1 - x**2) / (1 + x**2) ** 2 + ks / (1 + (ks * eps) ** 2)
        mu1 = 2.0 / np.pi * mu * F                           # Eq. 7
        grad = 2.0 / np.pi * (dmu * F + mu * dF * deps)
        return mu1, grad

    def mu1(self, creepage):
        """Adhesion coefficient mu1(lambda) (Eqs. 7, 8 with Eq. 9 or 6); odd in lambda.

        Parameters
        ----------
        creepage : float or array_like
            Longitudinal creepage lambda [1], a fraction in (-1, 1) (0.0062, not 0.62 %).

        Returns
        -------
        numpy.ndarray
            mu1 [1].
        """
        lam = _check_creepage(creepage)
        return _finite(np.sign(lam) * self._pos(np.abs(lam))[0], "mu1")

    def gradient(self, creepage):
        """Exact d mu1 / d lambda (analytic derivative of Eqs. 7-9); even in lambda, the linear slope at 0.

        Parameters
        ----------
        creepage : float or array_like
            Longitudinal creepage lambda [1], a fraction in (-1, 1) (0.0062, not 0.62 %).

        Returns
        -------
        numpy.ndarray
            d mu1 / d lambda [1].
        """
        lam = _check_creepage(creepage)
        return _finite(self._pos(np.abs(lam))[1], "gradient")  # at lambda = 0 this is exactly initial_slope

    def curvature(self, creepage):
        """d2 mu1 / d lambda2 by complex step on the analytic gradient; odd in lambda.

        With Eq. 6 (kink of |v| at v = 0) the curvature jumps at lambda = 0; 0 is returned there.

        Parameters
        ----------
        creepage : float or array_like
            Longitudinal creepage lambda [1], a fraction in (-1, 1) (0.0062, not 0.62 %).

        Returns
        -------
        numpy.ndarray
            d2 mu1 / d lambda2 [1].
        """
        lam = _check_creepage(creepage)
        h = _CSTEP * np.maximum(np.abs(lam), 1e-12)
        return np.sign(lam) * np.imag(self._pos(np.abs(lam) + 1j * h)[1]) / h

    def g(self, creepage, normal_force=None):
        """Creepage factor of the loop gain g = F3 / V * d mu1 / d lambda (Eq. 11).

        Parameters
        ----------
        creepage : float or array_like
            Longitudinal creepage lambda [1], a fraction in (-1, 1) (0.0062, not 0.62 %).
        normal_force : float or array_like, optional
            F3 [N], > 0; default the wheel load Q of the law.  V is ``speed``.

        Returns
        -------
        numpy.ndarray
            g [N s/m].
        """
        f3 = self.wheel_load if normal_force is None else ranges.check("wheel_load", normal_force, "normal_force")
        return _finite(np.asarray(f3) / self.speed * self.gradient(creepage), "g")

    # ------------------------------------------------------------------ characteristic points
    def _scalar(self):
        fields = [np.asarray(getattr(self, f.name)) for f in dataclasses.fields(self)
                  if f.name not in ("friction", "kraft_weights", "kraft_velocities")]
        if any(v.ndim for v in fields):
            raise ModelError("CreepLaw", "optimum/steepest gradient need scalar parameters; loop over the points")

    def _bracket(self, f, lo, hi_max=0.999):
        """First sign change of f from lo upwards on a geometric ladder (for bracketing, not for the answer)."""
        f_lo, x = f(lo), lo
        while x < hi_max:
            nxt = min(x * 1.25, hi_max)
            if np.sign(f(nxt)) != np.sign(f_lo):
                return x, nxt
            x = nxt
        return None

    def optimum(self) -> tuple[float, float]:
        """The adhesion maximum for lambda > 0 (Sec. 3.1, Fig. 2): brentq on d mu1 / d lambda = 0.

        Returns
        -------
        tuple of float
            (creepage [1], mu1 [1]).
        """
        self._scalar()

        def f(lam):
            return float(self._pos(lam)[1])
        br = self._bracket(f, 1e-7)
        if br is None:
            raise ModelError("friction", "the adhesion curve has no maximum in (0, 1) for these parameters")
        lam = brentq(f, *br, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
        return lam, float(self._pos(lam)[0])

    def optima(self) -> tuple[np.ndarray, np.ndarray]:
        """The adhesion maximum for lambda > 0 (Sec. 3.1, Fig. 2) of a law with array-valued fields, every point at
        once: the root of d mu1 / d lambda = 0 (Eqs. 7-9 differentiated, :meth:`gradient`).

        The same bracket as :meth:`optimum` (the first sign change of the gradient on the geometric ladder
        ``1e-7 * 1.25^k``, capped at 0.999), then the Illinois method (regula falsi with the value of an end
        retained twice halved; Dowell & Jarratt, BIT 11 (1971) 168-174) on every bracket at once until it is
        narrower than ``1e-15 + 4 eps lambda`` (brentq's tolerance in :meth:`optimum`), its midpoint the answer:
        the answers agree with :meth:`optimum` to that tolerance.

        Returns
        -------
        tuple of numpy.ndarray
            (creepage [1], mu1 [1]) of the broadcast shape of the fields; NaN where the adhesion curve has no
            maximum in (0, 1).
        """
        shape = np.broadcast_shapes(*(np.shape(getattr(self, f.name)) for f in dataclasses.fields(self)
                                      if f.name not in ("friction", "kraft_weights", "kraft_velocities")))

        n = int(np.prod(shape, dtype=np.int64))
        ladder = [1e-7]                               # the ladder of ``_bracket``: x -> min(1.25 x, 0.999)
        while ladder[-1] < 0.999:
            ladder.append(min(ladder[-1] * 1.25, 0.999))
        ladder = np.array(ladder)
        flat = self._take(np.arange(n), shape)
        with np.errstate(all="ignore"):
            sg = np.sign(flat._pos(np.broadcast_to(ladder[None, :], (n, ladder.size)).T)[1]).T   # (n, L)
        change = sg[:, 1:] != sg[:, :1]               # against the sign at the ladder's start
        k = np.argmax(change, axis=1)
        ok = change.any(axis=1)
        lo, hi = np.full(n, np.nan), np.full(n, np.nan)
        lo[ok], hi[ok] = ladder[k[ok]], ladder[k[ok] + 1]
        if ok.any():
            sub = self._take(np.flatnonzero(ok), shape)
            a, b = lo[ok], hi[ok]
            fa, fb = sub._pos(a)[1], sub._pos(b)[1]
            kept = np.zeros(a.size, int)                 # -1: a retained last time, +1: b retained
            for _ in range(200):
                m = 0.5 * (a + b)
                wide = (b - a > 1e-15 + 4 * np.finfo(float).eps * np.abs(m)) & (m > a) & (m < b)
                if not wide.any():
                    break
                with np.errstate(divide="ignore", invalid="ignore"):
                    x = b - fb * (b - a) / (fb - fa)          # regula falsi, Illinois-modified below
                x = np.where(np.isfinite(x) & (x > a) & (x < b), x, m)
                fx = sub._pos(x)[1]
                left = wide & (np.sign(fx) != np.sign(fa))   # the sign change is in [a, x]
                right = wide & ~left
                zero = wide & (fx == 0)
                b, fb = np.where(left, x, b), np.where(left, fx, fb)
                a, fa = np.where(right, x, a), np.where(right, fx, fa)
                fa = np.where(left & (kept == -1), 0.5 * fa, fa)      # an end retained twice: halve its value
                fb = np.where(right & (kept == 1), 0.5 * fb, fb)
                kept = np.where(left, -1, np.where(right, 1, kept))
                a, b = np.where(zero, x, a), np.where(zero, x, b)
            lo[ok] = 0.5 * (a + b)
        lam = lo.reshape(shape)
        mu1 = np.full(n, np.nan)
        if ok.any():
            mu1[ok] = sub._pos(lo[ok])[0]
        return lam, mu1.reshape(shape)

    def _take(self, idx, shape) -> "CreepLaw":
        """The law at some of the (flattened) points of its broadcast field shape (array fields, unvalidated copy
        of validated values)."""
        out = object.__new__(type(self))
        for fld in dataclasses.fields(self):
            v = getattr(self, fld.name)
            if fld.name not in ("friction", "kraft_weights", "kraft_velocities"):
                v = np.broadcast_to(np.asarray(v, float), shape).ravel()[idx]
            object.__setattr__(out, fld.name, v)
        return out

    def split(self) -> tuple["CreepLaw", ...]:
        """The scalar laws of a law with array-valued fields, one per point (flattened), without validating each
        again (the array fields were validated as a whole).

        Returns
        -------
        tuple of CreepLaw
            One law per element of the fields' broadcast shape, in C order.
        """
        numeric = [f.name for f in dataclasses.fields(self)
                   if f.name not in ("friction", "kraft_weights", "kraft_velocities")]
        shape = np.broadcast_shapes(*(np.shape(getattr(self, k)) for k in numeric))
        cols = {k: np.broadcast_to(np.asarray(getattr(self, k), float), shape).ravel().tolist() for k in numeric}
        fixed = {k: getattr(self, k) for k in ("friction", "kraft_weights", "kraft_velocities")}
        out = []
        for i in range(int(np.prod(shape, dtype=np.int64))):
            law = object.__new__(CreepLaw)
            for k, col in cols.items():
                object.__setattr__(law, k, col[i])
            for k, v in fixed.items():
                object.__setattr__(law, k, v)
            out.append(law)
        return tuple(out)

    def steepest_falling_gradient(self) -> tuple[float, float]:
        """Where the falling gradient is steepest (Sec. 5.2): the first root of d2 mu1 / d lambda2 beyond the optimum.

        Returns
        -------
        tuple of float
            (creepage [1], d mu1 / d lambda [1]), found by brentq on the complex-step curvature.
        """
        lam_opt = self.optimum()[0]

        def f(lam):
            return float(self.curvature(lam))
        br = self._bracket(f, lam_opt * 1.0001)
        if br is None:
            raise ModelError("friction", "the falling gradient has no extremum in (optimum, 1)")
        lam = brentq(f, *br, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
        return lam, float(self.gradient(lam))

    # ------------------------------------------------------------------ combined creepage (Sec. 7)
    def resultant(self, phi, c22=None) -> "CreepLaw":
        """The law along the resultant creep-force direction phi (Sec. 7, Eq. 17): C11 -> C(phi).

        Parameters
        ----------
        phi : float or array_like
            Angle of the resultant creep force to the running direction [rad].
        c22 : float, optional
            Kalker's C22 [1]; default Kalker's table at (a/b, nu = 0.3) scaled by c11 / C11_table (so that the
            paper's C11 = 5.31 keeps its ratio to C22).

        Returns
        -------
        CreepLaw
            The law with ``c11`` replaced by C(phi): mu_r = law.mu1(lambda_r), d mu_r/d lambda_r =
            law.gradient(lambda_r).
        """
        if c22 is None:
            c11_t, c22_t, _ = kalker_coefficients(np.asarray(self.a) / self.b, 0.3)
            c22 = c22_t * np.asarray(self.c11) / c11_t
        return self.replace(c11=direction_coefficient(phi, self.c11, c22))

    def mu_resultant(self, creepage_r, phi, c22=None):
        """mu_r(lambda_r) in the direction phi (Sec. 7, Eqs. 17, 18).

        Parameters
        ----------
        creepage_r : float or array_like
            Resultant creepage lambda_r [1] (fraction).
        phi : float or array_like
            Direction of the resultant creep force [rad].
        c22 : float, optional
            As for :meth:`resultant`.

        Returns
        -------
        numpy.ndarray
            mu_r [1].
        """
        return self.resultant(phi, c22).mu1(creepage_r)

    def gradient_resultant(self, creepage_r, phi, c22=None):
        """d mu_r / d lambda_r in the direction phi (Sec. 7, Eq. 17).

        Parameters
        ----------
        creepage_r : float or array_like
            Resultant creepage lambda_r [1] (fraction).
        phi : float or array_like
            Direction of the resultant creep force [rad].
        c22 : float, optional
            As for :meth:`resultant`.

        Returns
        -------
        numpy.ndarray
            d mu_r / d lambda_r [1].
        """
        return self.resultant(phi, c22).gradient(creepage_r)


_NUMERIC = ("mu0", "k_a", "k_s", "shear_modulus", "a", "b", "wheel_load", "c11", "speed", "A", "B")


def law_groups(laws) -> list[tuple[np.ndarray, "CreepLaw"]]:
    """Many scalar creep laws as a few laws with array-valued fields: one per friction law (the string and tuple
    fields), its numeric fields the (n,) arrays of its members.

    Parameters
    ----------
    laws : sequence of CreepLaw
        Scalar laws (one per operating point).

    Returns
    -------
    list of (numpy.ndarray, CreepLaw)
        (indices into ``laws``, the group's law with (n,) fields), groups in the order of first appearance.
    """
    groups: dict = {}
    for r, law in enumerate(laws):
        groups.setdefault((law.friction, tuple(law.kraft_weights), tuple(law.kraft_velocities)), []).append(r)
    out = []
    for (friction, kw, kv), rows in groups.items():
        members = [laws[r] for r in rows]
        fields = {k: np.array([float(getattr(m, k)) for m in members]) for k in _NUMERIC}
        out.append((np.asarray(rows, np.intp),
                    CreepLaw(friction=friction, kraft_weights=kw, kraft_velocities=kv, **fields)))
    return out


def optimum_creepages(laws) -> np.ndarray:
    """The creepage of the adhesion maximum (Sec. 3.1, Fig. 2) of many scalar laws at once (:meth:`CreepLaw.optima`
    per friction law).

    Parameters
    ----------
    laws : sequence of CreepLaw
        Scalar laws.

    Returns
    -------
    numpy.ndarray
        Creepage [1] of each law's maximum (n,); NaN where the adhesion curve has no maximum in (0, 1).
    """
    out = np.full(len(laws), np.nan)
    for rows, law in law_groups(laws):
        out[rows] = law.optima()[0]
    return out


def direction_coefficient(phi, c11, c22):
    """Kalker coefficient of the resultant direction, C(phi) = sqrt((C11 cos phi)^2 + (C22 sin phi)^2) (Polach 2005).

    Parameters
    ----------
    phi : float or array_like
        Angle of the resultant creep force to the running direction [rad] (paper Sec. 7, Fig. 20).
    c11, c22 : float or array_like
        Kalker's coefficients [1], > 0.

    Returns
    -------
    numpy.ndarray
        C(phi) [1].
    """
    phi = np.asarray(phi, dtype=float)
    if not np.all(np.isfinite(phi)):
        raise ModelError("phi", "must be finite [rad]")
    for name, v in (("c11", c11), ("c22", c22)):
        if np.any(np.asarray(v) <= 0):
            raise ModelError(name, "Kalker coefficients must be > 0")
    return np.hypot(np.asarray(c11) * np.cos(phi), np.asarray(c22) * np.sin(phi))


def _kalker_tables():
    """The interpolators of Kalker's table (hash-checked on every call, parsed once per file content)."""
    path = datasets.fetch(KALKER_TABLE)
    return _kalker_interpolators(str(path), datasets.sha256(path))


@functools.lru_cache(maxsize=4)
def _kalker_interpolators(path: str, digest: str):
    import pandas as pd

    df = pd.read_csv(path, comment="#")
    df.columns = [c.split("[")[0].strip() for c in df.columns]
    nus = np.unique(df["poisson"].to_numpy())
    ratios = np.unique(df["a_over_b"].to_numpy())
    vals = np.stack([df.pivot(index="a_over_b", columns="poisson", values=c).loc[ratios, nus].to_numpy()
                     for c in ("c11", "c22", "c23")], axis=-1)        # (ratio, nu, 3)
    lo, hi = ratios <= 1.0, ratios >= 1.0
    g_hi = 1.0 / ratios[hi]
    order = np.argsort(g_hi)
    return (RegularGridInterpolator((ratios[lo], nus), vals[lo]),
            RegularGridInterpolator((g_hi[order], nus), vals[hi][order]),
            (ratios.min(), ratios.max()), (nus.min(), nus.max()))


def kalker_coefficients(a_over_b, poisson):
    """Kalker's linear creepage coefficients interpolated in the shipped table (Kalker 1967, 1990).

    Bilinear in (g, nu) with g = a/b on the half a/b <= 1 and g = b/a on the half a/b >= 1; exact at the nodes.

    Parameters
    ----------
    a_over_b : float or array_like
        Longitudinal / lateral half-axis ratio [1] (0.1 ... 10).
    poisson : float or array_like
        Poisson's ratio [1] (0 ... 0.5).

    Returns
    -------
    tuple of numpy.ndarray
        (C11, C22, C23) [1], broadcast over the inputs.
    """
    r = np.asarray(a_over_b, dtype=float)
    nu = np.asarray(poisson, dtype=float)
    lo_t, hi_t, (rmin, rmax), (nmin, nmax) = _kalker_tables()
    if not np.all(np.isfinite(r)) or np.any(r < rmin) or np.any(r > rmax):
        raise ModelError("a_over_b", f"outside Kalker's table [{rmin}, {rmax}]: {a_over_b!r}")
    if not np.all(np.isfinite(nu)) or np.any(nu < nmin) or np.any(nu > nmax):
        raise ModelError("poisson", f"outside Kalker's table [{nmin}, {nmax}]: {poisson!r}")
    r, nu = np.broadcast_arrays(r, nu)
    g_lo = np.stack([np.minimum(r, 1.0), nu], axis=-1).reshape(-1, 2)
    g_hi = np.stack([np.minimum(1.0 / r, 1.0), nu], axis=-1).reshape(-1, 2)
    out = np.where((r <= 1.0).reshape(-1, 1), lo_t(g_lo), hi_t(g_hi)).reshape(r.shape + (3,))
    return out[..., 0], out[..., 1], out[..., 2]
