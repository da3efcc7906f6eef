"""Wheel-rail contact springs and their mobilities (paper Sec. 4.4, Eqs. 13, 14).

Normal (vertical) spring: the linearised Hertzian stiffness K_H [N/m], from the paper's RsGeo calibration
(13 kN -> 6e8 N/m, 24 kN -> 8e8 N/m) or from Hertz's law, see ``kh_from_load``.

Longitudinal tangential spring, paper Eq. 13 (after Thompson, Railway Noise and Vibration, 2009 [33])::

    K_L1 = K_H [1 + nu / (1 - nu) (1/4 + (1/pi) atan(a / b))]

which gives K_L1 = 1.25 K_H for Table 1 (a = 4.5 mm, b = 2.5 mm, nu = 0.3), Eq. 14.
Lateral tangential spring K_L2: *our assumption*, the same expression with a and b interchanged (the force now acts
along the b half-axis): ``K_L2 = K_H [1 + nu/(1 - nu) (1/4 + (1/pi) atan(b/a))]`` (1.18 K_H for Table 1).
Note: for a circular contact Eq. 13 gives K_L/K_H = (2 - nu)/(2 (1 - nu)) = 1.21, the reciprocal of Mindlin's
2 (1 - nu)/(2 - nu) = 0.82 for two like elastic bodies, so the printed Eq. 13 looks inverted.  The default
(``form="paper"``) is Eq. 13 as printed, because the paper's results rest on it (Eq. 14); ``form="mindlin"`` divides
instead of multiplying (K_L1 = K_H / [...] = 0.80 K_H for Table 1), which reduces to Mindlin for a = b.

Mobility of a massless spring for exp(+i omega t): Y_c = i omega / K [m/(N s)] (Sec. 4, Y = Y_w + Y_r + Y_c).
The contact has no cross-coupling: Y_c,13 = Y_c,31 = 0 (Sec. 4.4).

Ranges: kH, the half-axes, the wheel load and the frequency are checked against :mod:`workbench.ranges`.

Load scaling for per-event runs: Hertz's half-axes grow as Q^(1/3) (``half_axes_from_load``) from Table 1's
reference (a = 4.5 mm, b = 2.5 mm at 20 kN).  Frequencies in Hz, SI elsewhere.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import paper, ranges
from ..errors import ModelError

__all__ = ["ContactParams", "tangential_stiffness", "spring_mobility", "kh_from_load", "power_law_exponent",
           "half_axes_from_load", "kh_calibration"]


def kh_calibration() -> tuple[tuple[float, float], ...]:
    """The paper's RsGeo calibration of the normal contact stiffness (Sec. 4.4), from ``data/paper/contact.toml``.

    Returns
    -------
    tuple of (float, float)
        ``((Q1, kH1), (Q2, kH2))``: wheel loads [N] and normal contact stiffnesses [N/m], ((13 kN, 6e8 N/m),
        (24 kN, 8e8 N/m)) in the paper.
    """
    table = paper.get("contact.kh_calibration")
    return tuple(zip(table["wheel_load"], table["kh"]))


def _positive(name, value):
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(name, f"must be a number, got {value!r}") from None
    if not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise ModelError(name, f"must be finite and > 0, got {value!r}")
    return v


def _stiffness(kh, argument="kh"):
    return ranges.check("kh", _positive(argument, kh), argument)


def _half_axis(name, value):
    return ranges.check("half_axis", _positive(name, value), name)


def _load(value, argument="wheel_load"):
    return ranges.check("wheel_load", _positive(argument, value), argument)


def _poisson(nu):
    v = np.asarray(nu, dtype=float)
    if not np.all(np.isfinite(v)) or np.any(v < 0) or np.any(v >= 0.5):
        raise ModelError("poisson", f"must lie in [0, 0.5), got {nu!r}")
    return v


def tangential_stiffness(kh, a, b, poisson, direction: int = 1, form: str = "paper"):
    """Tangential contact stiffness, paper Eq. 13: K_L1 = K_H [1 + nu/(1 - nu) (1/4 + (1/pi) atan(a/b))].

    Parameters
    ----------
    kh : float or array_like
        Normal contact stiffness K_H [N/m].
    a, b : float or array_like
        Longitudinal and lateral contact half-axes [m].
    poisson : float or array_like
        Poisson's ratio nu [1], in [0, 0.5).
    direction : {1, 2}
        1 longitudinal (K_L1, Eq. 13); 2 lateral (K_L2: Eq. 13 with a and b interchanged, our assumption, see the
        module docstring).
    form : {"paper", "mindlin"}
        "paper": Eq. 13 as printed (K_H times the bracket); "mindlin": K_H divided by the bracket.

    Returns
    -------
    numpy.ndarray
        Tangential stiffness [N/m], broadcast over the inputs.
    """
    kh, a, b, nu = _positive("kh", kh), _positive("a", a), _positive("b", b), _poisson(poisson)
    if direction not in (1, 2):
        raise ModelError("direction", "1 (longitudinal) or 2 (lateral)")
    if form not in ("paper", "mindlin"):
        raise ModelError("form", f"'paper' or 'mindlin', got {form!r}")
    ratio = a / b if direction == 1 else b / a
    bracket = 1.0 + nu / (1.0 - nu) * (0.25 + np.arctan(ratio) / np.pi)
    return kh * bracket if form == "paper" else kh / bracket


def spring_mobility(frequency, stiffness):
    """Mobility of a massless spring, Y = i omega / K with omega = 2 pi f (paper Sec. 4.4, exp(+i omega t)).

    Parameters
    ----------
    frequency : float or array_like
        Frequency [Hz], >= 0.
    stiffness : float or array_like
        Spring stiffness K [N/m], > 0 (broadcasts with ``frequency``).

    Returns
    -------
    numpy.ndarray
        Complex mobility [m/(N s)].
    """
    f = np.asarray(frequency, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise ModelError("frequency", "must be finite and >= 0 [Hz]")
    if np.any(f > ranges.RANGES["frequency"].high):
        ranges.check("frequency", f[f > 0])
    return 2j * np.pi * f / _positive("stiffness", stiffness)


def power_law_exponent(calibration=None) -> float:
    """Exponent p of kH = k_ref (Q/Q_ref)^p through two calibration points (Sec. 4.4): p = ln(k2/k1) / ln(Q2/Q1).

    Parameters
    ----------
    calibration : sequence of two (float, float), optional
        ``((Q1 [N], kH1 [N/m]), (Q2 [N], kH2 [N/m]))``; default the paper's :func:`kh_calibration`.

    Returns
    -------
    float
        The exponent p [1] (0.469 for the paper's points).
    """
    (q1, k1), (q2, k2) = kh_calibration() if calibration is None else calibration
    if q1 <= 0 or q2 <= 0 or k1 <= 0 or k2 <= 0 or q1 == q2:
        raise ModelError("calibration", "needs two distinct positive loads and positive stiffnesses")
    return float(np.log(k2 / k1) / np.log(q2 / q1))


def kh_from_load(wheel_load, method: str = "power", reference=None, calibration=None):
    """Normal (Hertzian) contact stiffness kH for a wheel load Q (paper Sec. 4.4).

    Parameters
    ----------
    wheel_load : float or array_like
        Wheel load Q [N], > 0.
    method : {"power", "hertz"}
        "power": kH = k2 (Q/Q2)^p through both calibration points (p = 0.469 for the paper's), exact there.
        "hertz": Hertz's kH proportional to Q^(1/3) through ``reference``; kH(24 kN)/kH(13 kN) = 1.23 with Hertz
        against 1.33 calibrated.
    reference : (float, float), optional
        ``(Q_ref [N], kH_ref [N/m])`` the law passes through; default the second calibration point.
    calibration : sequence of two (float, float), optional
        The calibration points ``((Q1, kH1), (Q2, kH2))`` [N, N/m]; default the paper's :func:`kh_calibration`.

    Returns
    -------
    numpy.ndarray
        kH [N/m], the shape of ``wheel_load``.
    """
    calibration = kh_calibration() if calibration is None else calibration
    q = _load(wheel_load)
    if method == "power":
        q_ref, k_ref = calibration[1] if reference is None else reference
        p = power_law_exponent(calibration)
    elif method == "hertz":
        q_ref, k_ref = calibration[1] if reference is None else reference
        p = 1.0 / 3.0
    else:
        raise ModelError("method", f"'power' or 'hertz', got {method!r}")
    return _positive("reference", k_ref) * (q / _positive("reference", q_ref)) ** p


def half_axes_from_load(wheel_load, a_ref=None, b_ref=None, load_ref=None):
    """Contact half-axes for a wheel load by Hertz's law, a, b proportional to Q^(1/3) (Johnson 1985, Ch. 4).

    Parameters
    ----------
    wheel_load : float or array_like
        Wheel load Q [N], > 0.
    a_ref, b_ref : float, optional
        Half-axes [m] at ``load_ref``; default Table 1 (4.5 mm, 2.5 mm).
    load_ref : float, optional
        The load [N] of ``a_ref``, ``b_ref``; default Table 1 (20 kN).

    Returns
    -------
    tuple of numpy.ndarray
        ``(a, b)`` [m].
    """
    a_ref = paper.get("contact.table1.a") if a_ref is None else a_ref
    b_ref = paper.get("contact.table1.b") if b_ref is None else b_ref
    load_ref = paper.get("contact.table1.wheel_load") if load_ref is None else load_ref
    s = (_load(wheel_load) / _load(load_ref, "load_ref")) ** (1.0 / 3.0)
    return _half_axis("a_ref", a_ref) * s, _half_axis("b_ref", b_ref) * s


@dataclass(frozen=True)
class ContactParams:
    """Contact spring parameters (SI); the defaults are the paper's case (Table 1, Sec. 5.2 kH).

    Parameters
    ----------
    kh : float
        Normal contact stiffness K_H [N/m] (default 8e8, Sec. 5.2).
    a, b : float
        Longitudinal and lateral contact half-axes [m] (Table 1: 4.5 mm, 2.5 mm).
    poisson : float
        Poisson's ratio [1] of Eq. 13 (0.3).
    wheel_load : float
        Wheel load Q [N] the parameters belong to (informative; Table 1: 20 kN).
    tangential_form : {"paper", "mindlin"}
        Eq. 13 as printed or its Mindlin reading (see :func:`tangential_stiffness`).
    """

    kh: float = paper.default("contact.paper_cases.kh_high")
    a: float = paper.default("contact.table1.a")
    b: float = paper.default("contact.table1.b")
    poisson: float = paper.default("contact.material.poisson")
    wheel_load: float = paper.default("contact.table1.wheel_load")
    tangential_form: str = "paper"

    def __post_init__(self):
        _stiffness(self.kh)
        _half_axis("a", self.a)
        _half_axis("b", self.b)
        _load(self.wheel_load)
        _poisson(self.poisson)
        if self.tangential_form not in ("paper", "mindlin"):
            raise ModelError("tangential_form", f"'paper' or 'mindlin', got {self.tangential_form!r}")

    @classmethod
    def from_toml(cls, path: Path | str | None = None, case: str = "high", **overrides) -> "ContactParams":
        """The contact parameters of Table 1 and Sec. 4.4 from ``data/paper/contact.toml`` or a user's file.

        Parameters
        ----------
        path : str or pathlib.Path, optional
            A TOML file of the layout of ``data/paper/contact.toml``; default the paper's (hash-checked).
        case : {"high", "low"}
            kH of Sec. 5.2 (8e8 N/m, 24 kN) or Sec. 5.3 (6e8 N/m, 13 kN).
        **overrides
            Fields to set instead of the file's values.

        Returns
        -------
        ContactParams
        """
        d = paper.load("contact", path)
        if case not in ("high", "low"):
            raise ModelError("case", f"'high' or 'low', got {case!r}")
        kw = dict(kh=d["paper_cases"][f"kh_{case}"], a=d["table1"]["a"], b=d["table1"]["b"],
                  poisson=d["material"]["poisson"], wheel_load=d["table1"]["wheel_load"])
        kw.update(overrides)
        return cls(**kw)

    def replace(self, **changes) -> "ContactParams":
        """A copy with some fields changed (validated).

        Parameters
        ----------
        **changes
            Field values.

        Returns
        -------
        ContactParams
        """
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """The fields as a plain dict.

        Returns
        -------
        dict
        """
        return dataclasses.asdict(self)

    def split(self) -> tuple["ContactParams", ...]:
        """The scalar parameter sets of one with array-valued fields (e.g. :meth:`at_load` of many loads), one per
        point (flattened), without validating each again (the array fields were validated as a whole).

        Returns
        -------
        tuple of ContactParams
            One per element of the fields' broadcast shape, in C order.
        """
        numeric = ("kh", "a", "b", "poisson", "wheel_load")
        shape = np.broadcast_shapes(*(np.shape(getattr(self, k)) for k in numeric))
        cols = {k: np.broadcast_to(np.asarray(getattr(self, k), float), shape).ravel().tolist() for k in numeric}
        out = []
        for i in range(int(np.prod(shape, dtype=np.int64))):
            c = object.__new__(ContactParams)
            for k, col in cols.items():
                object.__setattr__(c, k, col[i])
            object.__setattr__(c, "tangential_form", self.tangential_form)
            out.append(c)
        return tuple(out)

    def at_load(self, wheel_load, method: str = "power", load_ref: float | None = None) -> "ContactParams":
        """The parameters for another wheel load (per-event runs).

        Parameters
        ----------
        wheel_load : float or array_like
            Wheel load Q [N].
        method : {"power", "hertz"}
            How kH follows the load (:func:`kh_from_load`).
        load_ref : float, optional
            The load [N] at which ``a`` and ``b`` hold (default Table 1: 20 kN); they scale as Q^(1/3).

        Returns
        -------
        ContactParams
            With ``kh``, ``a``, ``b`` and ``wheel_load`` of the new load (arrays if ``wheel_load`` is one).
        """
        load_ref = paper.get("contact.table1.wheel_load") if load_ref is None else load_ref
        a, b = half_axes_from_load(wheel_load, self.a, self.b, load_ref)
        kh = kh_from_load(wheel_load, method)
        plain = lambda x: float(x) if np.ndim(x) == 0 else x  # noqa: E731
        return self.replace(kh=plain(kh), a=plain(a), b=plain(b), wheel_load=plain(wheel_load))

    @property
    def k_normal(self):
        """Normal contact stiffness K_H [N/m]."""
        return self.kh

    @property
    def k_longitudinal(self):
        """K_L1 [N/m], Eq. 13."""
        return tangential_stiffness(self.kh, self.a, self.b, self.poisson, 1, self.tangential_form)

    @property
    def k_lateral(self):
        """K_L2 [N/m], Eq. 13 with a and b interchanged (assumption)."""
        return tangential_stiffness(self.kh, self.a, self.b, self.poisson, 2, self.tangential_form)

    def mobility(self, frequency) -> np.ndarray:
        """The contact spring mobility matrix (Sec. 4.4): Y11, Y22, Y33 = i omega / K; no cross terms (Y_c,31 = 0).

        Parameters
        ----------
        frequency : float or array_like
            Frequency [Hz], >= 0.

        Returns
        -------
        numpy.ndarray
            Complex (3, 3, ...) mobility matrix [m/(N s)], ``Y[i-1, j-1] = Y_ij``, the trailing shape that of
            ``frequency`` (broadcast with array-valued parameters).
        """
        diagonal = [spring_mobility(frequency, k) for k in (self.k_longitudinal, self.k_lateral, self.k_normal)]
        shape = np.broadcast_shapes(*(d.shape for d in diagonal))
        y = np.zeros((3, 3) + shape, dtype=complex)
        for k, d in enumerate(diagonal):
            y[k, k] = d
        return y
