"""The uncertainty model of the per-event squeal runs: what is uncertain, how, and within which bounds.

One TOML file declares it (default ``data/campaign/uncertainty.toml``; a user passes another of the same layout):

* ``[hyper.<name>]`` -- a campaign-level hyperparameter theta that the calibration fits: ``prior`` (``uniform``,
  ``normal`` truncated to the bounds, ``lognormal`` truncated, ``beta``), its parameters, hard bounds ``low`` /
  ``high`` and ``source`` (where the numbers come from);
* ``[input.<name>]`` -- a per-event input x of the squeal model (one value per event and input sample) with its
  distribution given theta (``target``), the broad ``proposal`` the run bank draws from, bounds and ``source``.

The calibrated inputs and their hyperparameters (``CALIBRATED``): ``kh_exponent`` (kH = kH* (Q/Q*)^p through the
geometric mean of the paper's two calibration points, Sec. 4.4), ``kh_scatter`` (log factor on kH, normal with
sd theta), ``mu0`` (Kraft's mu0, Eq. 9), ``contact_offset`` (lateral contact position [m] from the back of the
flange), ``mode_0C_mass`` ((0,C) modal mass [J/R^2]) -- each a normal about its hyperparameter with a fixed sd,
truncated to the proposal's bounds -- and ``unobserved`` (Bernoulli: the FE modes the modal test never reports are
in the event's model).  The creepage is log-normal with hyperparameters ``creepage_median`` and
``creepage_sigma``, evaluated as quadrature weights on a log-spaced grid (:meth:`UncertaintyModel.creepage_weights`).
Fixed inputs (``FIXED``: ``k_s``, ``frequency_measured``, ``frequency_fe``, ``damping``, ``speed``) are drawn from
their declared distribution directly and carry importance weight 1.

Bad files raise :class:`~workbench.errors.DataError` listing every problem (file, entry, field, value, rule).
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np
from scipy import special, stats

from .. import datasets
from ..errors import DataError, ModelError, Problem

__all__ = ["Hyperparameter", "UncertaintyModel", "load_uncertainty", "DEFAULT_UNCERTAINTY", "HYPERPARAMETERS",
           "CALIBRATED", "FIXED", "PRIORS"]

DEFAULT_UNCERTAINTY = "campaign/uncertainty.toml"
#: Hyperparameters every uncertainty file declares, in this order.
HYPERPARAMETERS = ("creepage_median", "creepage_sigma", "kh_exponent", "kh_scatter", "mu0", "contact_offset",
                   "mode_0C_mass", "p_unobserved")
#: Per-event inputs whose distribution depends on a hyperparameter: input -> hyperparameter.
CALIBRATED = {"kh_exponent": "kh_exponent", "kh_scatter": "kh_scatter", "mu0": "mu0",
              "contact_offset": "contact_offset", "mode_0C_mass": "mode_0C_mass", "unobserved": "p_unobserved"}
#: Per-event inputs drawn from a fixed distribution.
FIXED = ("k_s", "frequency_measured", "frequency_fe", "damping", "speed")
PRIORS = {"uniform": (), "normal": ("mean", "sd"), "lognormal": ("median", "sigma"), "beta": ("a", "b")}
# per input: (target, required fields)
_INPUTS = {
    "creepage": ("lognormal", ("grid_low", "grid_high", "grid_points")),
    "kh_exponent": ("normal", ("sd", "low", "high")),
    "kh_scatter": ("normal", ("proposal_sd", "low", "high")),
    "mu0": ("normal", ("sd", "low", "high")),
    "contact_offset": ("normal", ("sd", "low", "high")),
    "mode_0C_mass": ("normal", ("sd", "low", "high")),
    "unobserved": ("bernoulli", ("proposal_p",)),
    "k_s": ("uniform", ("low", "high")),
    "frequency_measured": ("lognormal", ("sigma", "low", "high")),
    "frequency_fe": ("lognormal", ("sigma", "low", "high")),
    "damping": ("lognormal", ("sigma", "low", "high")),
    "speed": ("lognormal", ("sigma", "low", "high")),
}


def _truncnorm_logpdf(x, mean, sd, low, high):
    """log density of N(mean, sd^2) truncated to [low, high] (vectorised; -inf outside)."""
    x = np.asarray(x, float)
    a, b = (low - mean) / sd, (high - mean) / sd
    z = (x - mean) / sd
    log_mass = np.log(np.maximum(special.ndtr(b) - special.ndtr(a), 1e-300))
    out = -0.5 * z * z - np.log(sd) - 0.5 * math.log(2 * math.pi) - log_mass
    return np.where((x >= low) & (x <= high), out, -np.inf)


@dataclass(frozen=True)
class Hyperparameter:
    """One campaign-level hyperparameter: its prior and hard bounds.

    Attributes
    ----------
    name : str
        The name (a key of :data:`HYPERPARAMETERS`).
    prior : str
        ``uniform``, ``normal`` (truncated to the bounds), ``lognormal`` (truncated) or ``beta``.
    params : Mapping
        The prior's parameters (``mean``/``sd``, ``median``/``sigma``, ``a``/``b``).
    low, high : float
        Hard bounds (SI).
    source : str
        Where the numbers come from.
    """

    name: str
    prior: str
    params: Mapping[str, float]
    low: float
    high: float
    source: str

    def logpdf(self, x) -> np.ndarray:
        """Log prior density (-inf outside the bounds).

        Parameters
        ----------
        x : array_like
            Values (SI).

        Returns
        -------
        numpy.ndarray
            Log density, the shape of ``x``.
        """
        x = np.asarray(x, float)
        lo, hi = self.low, self.high
        inside = (x >= lo) & (x <= hi)
        if self.prior == "uniform":
            out = np.full(x.shape, -math.log(hi - lo))
        elif self.prior == "normal":
            out = _truncnorm_logpdf(x, self.params["mean"], self.params["sd"], lo, hi)
        elif self.prior == "lognormal":
            lx = np.log(np.where(x > 0, x, np.nan))
            out = _truncnorm_logpdf(lx, math.log(self.params["median"]), self.params["sigma"], math.log(lo),
                                    math.log(hi)) - lx
        else:
            out = stats.beta.logpdf(np.clip(x, 1e-12, 1 - 1e-12), self.params["a"], self.params["b"])
        return np.where(inside, out, -np.inf)

    def ppf(self, u) -> np.ndarray:
        """Quantiles of the prior (inverse CDF) at ``u`` in (0, 1).

        Parameters
        ----------
        u : array_like
            Probabilities [1].

        Returns
        -------
        numpy.ndarray
            The quantiles (SI), inside the bounds.
        """
        u = np.asarray(u, float)
        lo, hi = self.low, self.high
        if self.prior == "uniform":
            return lo + u * (hi - lo)
        if self.prior == "normal":
            m, s = self.params["mean"], self.params["sd"]
            return stats.truncnorm.ppf(u, (lo - m) / s, (hi - m) / s, loc=m, scale=s)
        if self.prior == "lognormal":
            m, s = math.log(self.params["median"]), self.params["sigma"]
            return np.exp(stats.truncnorm.ppf(u, (math.log(lo) - m) / s, (math.log(hi) - m) / s, loc=m, scale=s))
        c0, c1 = stats.beta.cdf([lo, hi], self.params["a"], self.params["b"])
        return stats.beta.ppf(c0 + u * (c1 - c0), self.params["a"], self.params["b"])

    def describe(self) -> str:
        """The prior in words, e.g. ``normal(0.64, 0.05) on [0.5, 0.78]``.

        Returns
        -------
        str
        """
        args = ", ".join(f"{self.params[k]:g}" for k in PRIORS[self.prior])
        return f"{self.prior}({args}) on [{self.low:g}, {self.high:g}]" if args else \
            f"uniform on [{self.low:g}, {self.high:g}]"


@dataclass(frozen=True, eq=False)
class UncertaintyModel:
    """The uncertainty model of a campaign's per-event runs (module doc).

    Attributes
    ----------
    hyper : tuple of Hyperparameter
        The hyperparameters, in :data:`HYPERPARAMETERS` order.
    inputs : Mapping
        ``{input: {field: value}}`` as declared (``source`` included).
    file : str
        Where it was read from.
    digest : str
        sha256 of the file's bytes (the run bank's cache key).
    """

    hyper: tuple
    inputs: Mapping[str, Mapping]
    file: str = ""
    digest: str = ""
    _index: dict = field(default=None, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "_index", {h.name: k for k, h in enumerate(self.hyper)})

    @property
    def names(self) -> tuple[str, ...]:
        """The hyperparameter names."""
        return tuple(h.name for h in self.hyper)

    @property
    def bounds(self) -> np.ndarray:
        """(k, 2) hard bounds of the hyperparameters."""
        return np.array([[h.low, h.high] for h in self.hyper])

    def index(self, name: str) -> int:
        """Position of a hyperparameter in theta.

        Parameters
        ----------
        name : str
            Hyperparameter name.

        Returns
        -------
        int
        """
        return self._index[name]

    def prior_logpdf(self, theta) -> np.ndarray:
        """Joint log prior density of theta (independent priors).

        Parameters
        ----------
        theta : array_like
            (..., k) hyperparameter vectors.

        Returns
        -------
        numpy.ndarray
            (...) log densities (-inf outside the bounds).
        """
        theta = np.asarray(theta, float)
        return sum(h.logpdf(theta[..., k]) for k, h in enumerate(self.hyper))

    def prior_median(self) -> np.ndarray:
        """The prior medians (the default theta of a forward predictive run).

        Returns
        -------
        numpy.ndarray
            (k,) values.
        """
        return np.array([float(h.ppf(0.5)) for h in self.hyper])

    def prior_sample(self, u) -> np.ndarray:
        """Hyperparameters from the prior by the inverse CDF.

        Parameters
        ----------
        u : array_like
            (n, k) probabilities in (0, 1).

        Returns
        -------
        numpy.ndarray
            (n, k) theta.
        """
        u = np.asarray(u, float)
        return np.column_stack([h.ppf(u[:, k]) for k, h in enumerate(self.hyper)])

    def creepage_grid(self) -> np.ndarray:
        """The log-spaced creepage grid [1] every run covers.

        Returns
        -------
        numpy.ndarray
        """
        c = self.inputs["creepage"]
        return np.geomspace(float(c["grid_low"]), float(c["grid_high"]), int(c["grid_points"]))

    def creepage_weights(self, theta) -> np.ndarray:
        """Quadrature weights of the log-normal creepage (median, sigma of theta) on :meth:`creepage_grid`.

        The weight of a grid point is the log-normal probability of its cell (cell edges halfway between the
        points in log creepage, the outer cells open), so the weights sum to 1 for every theta.

        Parameters
        ----------
        theta : array_like
            (k,) or (n, k) hyperparameters.

        Returns
        -------
        numpy.ndarray
            (C,) or (n, C) weights [1].
        """
        theta = np.asarray(theta, float)
        lg = np.log(self.creepage_grid())
        edges = np.concatenate([[-np.inf], 0.5 * (lg[1:] + lg[:-1]), [np.inf]])
        mu = np.log(theta[..., self.index("creepage_median")])[..., None]
        s = theta[..., self.index("creepage_sigma")][..., None]
        cdf = special.ndtr((edges - mu) / s)
        return np.diff(cdf, axis=-1)

    def input_logpdf(self, name: str, x, theta_value) -> np.ndarray:
        """Log target density of a calibrated per-event input given its hyperparameter (module doc).

        Parameters
        ----------
        name : str
            A key of :data:`CALIBRATED`.
        x : array_like
            The input values (SI; 0/1 for ``unobserved``).
        theta_value : float or array_like
            The hyperparameter's value (an array broadcast against ``x``: many values at once).

        Returns
        -------
        numpy.ndarray
            Log densities (log probabilities for ``unobserved``).
        """
        e = self.inputs[name]
        x = np.asarray(x, float)
        t = np.asarray(theta_value, float)
        if name == "unobserved":
            p = np.clip(t, 1e-12, 1 - 1e-12)
            return np.where(x > 0.5, np.log(p), np.log(1 - p))
        if name == "kh_scatter":
            return _truncnorm_logpdf(x, 0.0, t, float(e["low"]), float(e["high"]))
        return _truncnorm_logpdf(x, t, float(e["sd"]), float(e["low"]), float(e["high"]))

    def proposal_logpdf(self, name: str, x) -> np.ndarray:
        """Log proposal density of a calibrated per-event input (what the run bank drew from).

        Parameters
        ----------
        name : str
            A key of :data:`CALIBRATED`.
        x : array_like
            Values.

        Returns
        -------
        numpy.ndarray
        """
        e = self.inputs[name]
        x = np.asarray(x, float)
        if name == "unobserved":
            p = float(e["proposal_p"])
            return np.where(x > 0.5, math.log(p), math.log(1 - p))
        if name == "kh_scatter":
            return _truncnorm_logpdf(x, 0.0, float(e["proposal_sd"]), float(e["low"]), float(e["high"]))
        return np.full(x.shape, -math.log(float(e["high"]) - float(e["low"])))

    def proposal_ppf(self, name: str, u) -> np.ndarray:
        """Map uniforms to a per-event input's proposal (calibrated) or distribution (fixed).

        Parameters
        ----------
        name : str
            An input name.
        u : array_like
            Probabilities in (0, 1).

        Returns
        -------
        numpy.ndarray
            Values (SI; factors for the log-normal inputs, 0/1 for ``unobserved``).
        """
        e = self.inputs[name]
        u = np.asarray(u, float)
        if name == "unobserved":
            return (u < float(e["proposal_p"])).astype(float)
        lo, hi = float(e["low"]), float(e["high"])
        if name == "kh_scatter":
            s = float(e["proposal_sd"])
            return stats.truncnorm.ppf(u, lo / s, hi / s, loc=0.0, scale=s)
        if e.get("target") == "lognormal":     # fixed factors: log factor truncated normal -> factor
            s = float(e["sigma"])
            return np.exp(stats.truncnorm.ppf(u, lo / s, hi / s, loc=0.0, scale=s))
        return lo + u * (hi - lo)

    def table(self):
        """The hyperparameters as a table (name, prior, bounds, source).

        Returns
        -------
        pandas.DataFrame
        """
        import pandas as pd
        return pd.DataFrame([{"parameter": h.name, "prior": h.describe(), "low": h.low, "high": h.high,
                              "source": h.source} for h in self.hyper])


def _num(problems, file, where, key, entry, positive=False):
    v = entry.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        problems.append(Problem(file, None, f"{where}.{key}", v, "must be a finite number"))
        return None
    if positive and v <= 0:
        problems.append(Problem(file, None, f"{where}.{key}", v, "must be > 0"))
        return None
    return float(v)


def _check_hyper(name, e, file, problems):
    where = f"hyper.{name}"
    if not isinstance(e, dict):
        problems.append(Problem(file, None, where, e, "must be a table"))
        return None
    prior = e.get("prior")
    if prior not in PRIORS:
        problems.append(Problem(file, None, f"{where}.prior", prior, f"one of {sorted(PRIORS)}"))
        return None
    lo, hi = _num(problems, file, where, "low", e), _num(problems, file, where, "high", e)
    params = {k: _num(problems, file, where, k, e, positive=k in ("sd", "sigma", "a", "b", "median"))
              for k in PRIORS[prior]}
    if not isinstance(e.get("source"), str) or not e["source"].strip():
        problems.append(Problem(file, None, f"{where}.source", e.get("source"), "every entry says where its "
                                                                                "numbers come from"))
    if lo is None or hi is None or None in params.values():
        return None
    if not lo < hi:
        problems.append(Problem(file, None, f"{where}.high", hi, f"must be > low = {lo:g}"))
        return None
    if prior == "lognormal" and lo <= 0:
        problems.append(Problem(file, None, f"{where}.low", lo, "a log-normal prior needs low > 0"))
        return None
    if prior == "beta" and not (0 <= lo and hi <= 1):
        problems.append(Problem(file, None, f"{where}.low", lo, "a beta prior lives on [0, 1]"))
        return None
    centre = params.get("mean", params.get("median"))
    if centre is not None and not lo <= centre <= hi:
        problems.append(Problem(file, None, f"{where}.{'mean' if 'mean' in params else 'median'}", centre,
                                f"must lie inside [{lo:g}, {hi:g}]"))
        return None
    return Hyperparameter(name, prior, params, lo, hi, e["source"])


def _check_input(name, e, file, problems):
    where = f"input.{name}"
    if not isinstance(e, dict):
        problems.append(Problem(file, None, where, e, "must be a table"))
        return None
    target, required = _INPUTS[name]
    if e.get("target") != target:
        problems.append(Problem(file, None, f"{where}.target", e.get("target"), f"must be {target!r}"))
    vals = {k: _num(problems, file, where, k, e, positive=k in ("sd", "sigma", "proposal_sd", "grid_low",
                                                               "grid_high", "grid_points"))
            for k in required}
    if not isinstance(e.get("source"), str) or not e["source"].strip():
        problems.append(Problem(file, None, f"{where}.source", e.get("source"), "every entry says where its "
                                                                                "numbers come from"))
    if None in vals.values():
        return None
    if "low" in vals and not vals["low"] < vals["high"]:
        problems.append(Problem(file, None, f"{where}.high", vals["high"], f"must be > low = {vals['low']:g}"))
    if name == "creepage":
        if not (0 < vals["grid_low"] < vals["grid_high"] < 1):
            problems.append(Problem(file, None, f"{where}.grid_high", vals["grid_high"],
                                    "need 0 < grid_low < grid_high < 1 (creepage as a fraction)"))
        if vals["grid_points"] != int(vals["grid_points"]) or vals["grid_points"] < 8:
            problems.append(Problem(file, None, f"{where}.grid_points", vals["grid_points"], "an integer >= 8"))
    if name == "unobserved" and not 0 < vals["proposal_p"] < 1:
        problems.append(Problem(file, None, f"{where}.proposal_p", vals["proposal_p"], "must be in (0, 1)"))
    return dict(e)


def load_uncertainty(path=None) -> UncertaintyModel:
    """Read and validate an uncertainty file (module doc).

    Parameters
    ----------
    path : str, pathlib.Path or None
        The TOML file (default the shipped ``data/campaign/uncertainty.toml``).

    Returns
    -------
    UncertaintyModel
        The validated model.

    Raises
    ------
    DataError
        Unreadable file, missing or unknown entries, bad distributions, bounds or parameters (all listed).
    """
    import hashlib
    p = Path(datasets.path(DEFAULT_UNCERTAINTY) if path is None else path)
    file = str(p)
    try:
        raw = p.read_bytes()
        doc = tomllib.loads(raw.decode("utf-8"))
    except FileNotFoundError:
        raise DataError([Problem(file, None, None, file, "file not found")]) from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise DataError([Problem(file, None, None, str(exc), "must be a valid UTF-8 TOML file")]) from None
    problems: list[Problem] = []
    hyper_doc, input_doc = doc.get("hyper", {}), doc.get("input", {})
    for section, known, got in (("hyper", HYPERPARAMETERS, hyper_doc), ("input", tuple(_INPUTS), input_doc)):
        if not isinstance(got, dict):
            problems.append(Problem(file, None, section, got, "must be a table of entries"))
            continue
        for k in known:
            if k not in got:
                problems.append(Problem(file, None, f"{section}.{k}", None, "missing entry"))
        for k in got:
            if k not in known:
                problems.append(Problem(file, None, f"{section}.{k}", k, f"unknown entry (known: {list(known)})"))
    if problems:
        raise DataError(problems)
    hyper = [_check_hyper(k, hyper_doc[k], file, problems) for k in HYPERPARAMETERS]
    inputs = {k: _check_input(k, input_doc[k], file, problems) for k in _INPUTS}
    if not problems:   # a calibrated input's bounds must hold its hyperparameter's range (where it is a mean)
        for inp in ("kh_exponent", "mu0", "contact_offset", "mode_0C_mass"):
            h = hyper[HYPERPARAMETERS.index(CALIBRATED[inp])]
            e = inputs[inp]
            if h.low < e["low"] - 1e-12 or h.high > e["high"] + 1e-12:
                problems.append(Problem(file, None, f"input.{inp}.low", e["low"],
                                        f"the input's bounds must contain hyper.{h.name}'s [{h.low:g}, {h.high:g}]"))
        sc = hyper[HYPERPARAMETERS.index("kh_scatter")]
        if sc.low <= 0:
            problems.append(Problem(file, None, "hyper.kh_scatter.low", sc.low, "a scatter (sd) must be > 0"))
        cs = hyper[HYPERPARAMETERS.index("creepage_sigma")]
        if cs.low <= 0:
            problems.append(Problem(file, None, "hyper.creepage_sigma.low", cs.low, "a log-sd must be > 0"))
        cm = hyper[HYPERPARAMETERS.index("creepage_median")]
        if cm.low <= 0 or cm.high >= 1:
            problems.append(Problem(file, None, "hyper.creepage_median.high", cm.high, "a creepage fraction in "
                                                                                       "(0, 1)"))
    if problems:
        raise DataError(problems)
    return UncertaintyModel(tuple(hyper), inputs, file, hashlib.sha256(raw).hexdigest())


def check_theta(model: UncertaintyModel, theta) -> np.ndarray:
    """Check a hyperparameter vector against the model's bounds.

    Parameters
    ----------
    model : UncertaintyModel
        The uncertainty model.
    theta : array_like
        (k,) hyperparameters.

    Returns
    -------
    numpy.ndarray
        ``theta`` as floats; :class:`~workbench.errors.ModelError` if a value lies outside its bounds.
    """
    t = np.asarray(theta, float)
    if t.shape != (len(model.hyper),):
        raise ModelError("theta", f"shape ({len(model.hyper)},) expected, got {t.shape}")
    for h, v in zip(model.hyper, t):
        if not h.low <= v <= h.high:
            raise ModelError("theta", f"{h.name} = {v!r} outside its declared bounds [{h.low:g}, {h.high:g}]")
    return t
