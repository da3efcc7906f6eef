"""Mode assignment of squeal events: which wheel mode squealed, given frequency and wheel diameter.

A campaign records a squeal *frequency* and a wheel *diameter* per event, not a mode (Sec. 5.1 of the paper:
"By relating the squeal frequency and wheel diameter data, the squeal frequency data ... changed from being
'chaotic' to being ordered"; Fig. 8).  :func:`assign_modes` fits, to the events of one wheel type, a mixture of
linear regressions, one component per candidate mode k::

    f = f916_k + s_k (D - D_ref) + e,      e ~ N(0, sigma_k^2),      D_ref = 0.916 m (the modal-test wheel)

plus a uniform *background* component over the frequency band (weight estimated) that absorbs events fitting no
mode, so that a stray event cannot inflate a mode's sigma.  Arguments and results are SI (diameters in m, slopes
in Hz/m); internally the EM works with the diameter in mm from ``reference_diameter`` (slopes in Hz/mm), which
keeps the 2x2 solves well scaled.

Priors (MAP-EM, so that modes with few events stay anchored to the modal test):

* ``f916_k ~ N(f_measured_k, intercept_prior_sd^2)`` -- the modal test's measured natural frequency at 916 mm;
* ``s_k ~ N(slope_k, slope_prior_sd^2)`` -- ``slopes[k]`` [Hz/m] if given, else **0 Hz/m with a weak prior sd of
  1e4 Hz/m** (10 Hz/mm: wear slopes of a few Hz/mm lie well inside it); with ``slopes`` the default sd is
  2e3 Hz/m;
* ``sigma_k^2 ~ scaled-inverse-chi^2(sigma_prior_weight, sigma_prior^2)`` (5 Hz, 2 pseudo-events): the MAP
  update is ``(sum r e^2 + nu0 s0^2) / (sum r + nu0 + 2)``, which keeps sigma of an empty mode finite;
* weights ``~ Dirichlet(1 + weight_prior)`` (0.5 pseudo-events per component): no component dies for good.

The M-step is an exact conditional maximisation (a 2x2 ridge-regularised weighted least squares per component,
then sigma), i.e. ECM: the log posterior never decreases.  EM is vectorised over events and components and
stops when the log-posterior change is below ``tol`` (absolute) or after ``max_iter`` iterations.

Initialisation by *continuation in diameter*: the events nearest the 916 mm modal-test wheel are unambiguous
(their frequency is the measured natural frequency, whatever the slope), so EM is run first on events within
5 mm of ``reference_diameter``, then within 10, 20, 40 mm and finally on all events, each stage starting from the
previous fit (the first from the priors).  It guards against a local optimum of a zero prior slope: worn-wheel
events of a steep mode can lie nearer another mode's line at 916 mm than their own.  Staging has its own failure:
a mode with only two events in an early window can get a wrong slope, miss its other events and leave them to the
background.  Therefore EM is run from two starts, the staged one and a single stage on all events (from the
priors), and the fit with the larger log posterior is kept (``attrs["start"]``, ``attrs["starts_log_posterior"]``).

Decision rule (documented defaults):

* ``assigned_mode`` = argmax of the posterior over the modes, ``assignment_probability`` its posterior;
* ``no_fit`` if the standardised residual ``|z| = |f - f916_k - s_k (D - D_ref)| / sigma_k`` exceeds ``z_max``
  (4) for **every** mode;
* ``ambiguous`` if it fits some mode but the assignment probability is below ``min_probability`` (0.9): two
  lines cross, or the background is as likely;
* ``unassigned = no_fit | ambiguous``.  Unassigned events are kept and reported, never dropped.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np
import pandas as pd
import xarray as xr

from .. import paper
from ..errors import DataError, ModelError, Problem
from ..squeal.stability import SQUEAL_BAND

__all__ = ["assign_modes", "candidate_modes", "compare_assignment", "select_events", "ModeAssignment",
           "AssignmentWarning", "label_frequencies", "label_probabilities", "recording_scatter", "REFERENCE_DIAMETER",
           "CONTINUATION", "UNASSIGNED"]

REFERENCE_DIAMETER = float(paper.get("wheel.diameter"))   # m, the modal-test wheel of type A (Table 2)
CONTINUATION = (0.005, 0.010, 0.020, 0.040)                # m, diameter windows of the staged initialisation
UNASSIGNED = "unassigned"                                  # label_frequencies: no fit or ambiguous
_LOG2PI = math.log(2.0 * math.pi)
_MM = 1e3                                                  # internal diameter scale: mm per m


class AssignmentWarning(RuntimeWarning):
    """The EM fit of the mode assignment did not converge within ``max_iter`` iterations."""


@dataclass(frozen=True)
class ModeAssignment:
    """The result of :func:`assign_modes`.

    Attributes
    ----------
    events : xarray.Dataset
        Over ``event`` (and ``mode`` for ``probability`` and ``z``): ``diameter`` [m], ``frequency`` [Hz], the
        posterior probabilities, standardised residuals, ``assigned_mode``, ``assignment_probability``,
        ``no_fit``, ``ambiguous``, ``unassigned``, ``reason``; fit information in its attrs.
    components : pandas.DataFrame
        One row per candidate mode: ``f916 [Hz]`` (intercept at the reference diameter), ``slope [Hz/m]``,
        ``sigma [Hz]``, ``weight``, expected and assigned event counts, and the priors.
    """

    events: xr.Dataset
    components: pd.DataFrame


def _modal_frequencies(modal_test) -> dict[str, float]:
    if isinstance(modal_test, xr.Dataset):
        if "frequency_measured" not in modal_test or "mode" not in modal_test.coords:
            raise ModelError("modal_test", "need a Dataset with coord 'mode' and 'frequency_measured' "
                                           "(workbench.load_modal_test)")
        labels = [str(m) for m in modal_test["mode"].values]
        return dict(zip(labels, np.asarray(modal_test["frequency_measured"].values, dtype=float)))
    if isinstance(modal_test, (pd.Series, Mapping)):
        return {str(k): float(v) for k, v in modal_test.items()}
    raise ModelError("modal_test", f"expected an xr.Dataset, a pandas Series or a mapping, got "
                                   f"{type(modal_test).__name__}")


def candidate_modes(modal_test, band: tuple[float, float] = SQUEAL_BAND) -> list[str]:
    """Modal-test modes whose measured frequency lies in a frequency band, in file order.

    Parameters
    ----------
    modal_test : xarray.Dataset or Mapping
        ``workbench.load_modal_test`` Dataset or ``{label: measured frequency [Hz]}``.
    band : tuple of float
        Lower and upper frequency [Hz] (default the squeal band of ``workbench.squeal``).

    Returns
    -------
    list of str
        The mode labels inside the band.
    """
    freqs = _modal_frequencies(modal_test)
    return [m for m, f in freqs.items() if np.isfinite(f) and band[0] <= f <= band[1]]


def _per_mode(value, modes, name, default):
    if value is None:
        return np.full(len(modes), float(default))
    if isinstance(value, Mapping):
        unknown = sorted(set(map(str, value)) - set(modes))
        if unknown:
            raise ModelError(name, f"modes {unknown} are not candidate modes {modes}")
        out = np.array([float(value.get(m, default)) for m in modes])
    else:
        out = np.full(len(modes), float(value))
    if not np.all(np.isfinite(out)):
        raise ModelError(name, "must be finite")
    return out


def select_events(events: xr.Dataset, wheel_type, required=("diameter", "frequency")) -> xr.Dataset:
    """The events of one wheel type, after checking the dataset's shape.

    Parameters
    ----------
    events : xarray.Dataset
        Over dim ``event`` (``workbench.load_events``).
    wheel_type : str or None
        Keep the events of this type (None: all events).
    required : sequence of str
        Variables the events must carry.

    Returns
    -------
    xarray.Dataset
        The selected events; :class:`~workbench.errors.ModelError` naming the argument if the dataset has no
        ``event`` dim, lacks a required variable or no event is of the type.
    """
    if not isinstance(events, xr.Dataset) or "event" not in events.dims:
        raise ModelError("events", "need an xr.Dataset over dim 'event' (workbench.load_events)")
    for v in required:
        if v not in events:
            raise ModelError("events", f"missing variable {v!r}")
    if wheel_type is not None:
        if "wheel_type" not in events:
            raise ModelError("wheel_type", f"events carry no 'wheel_type'; pass wheel_type=None to use all "
                                           f"{events.sizes['event']} events")
        keep = np.asarray(events["wheel_type"].values).astype(str) == str(wheel_type)
        if not keep.any():
            types = sorted(set(np.asarray(events["wheel_type"].values).astype(str)))
            raise ModelError("wheel_type", f"no events of wheel type {wheel_type!r} (types present: {types})")
        events = events.isel(event=np.flatnonzero(keep))
    if events.sizes["event"] == 0:
        raise ModelError("events", "no events")
    return events


def _finite_events(events: xr.Dataset, wheel_type):
    events = select_events(events, wheel_type)
    problems = []
    source = str(events.attrs.get("source", "events"))
    rows = events["row"].values if "row" in events.coords else np.arange(1, events.sizes["event"] + 1)
    for v in ("diameter", "frequency"):
        vals = np.asarray(events[v].values, dtype=float)
        for k in np.flatnonzero(~np.isfinite(vals)):
            problems.append(Problem(source, int(rows[k]), v, vals[k], "must be a finite number (NaN or inf found)"))
    if problems:
        raise DataError(problems, f"{len(problems)} non-finite value(s) among the events of wheel type "
                                  f"{wheel_type!r}")
    return events


# ------------------------------------------------------------------------------------------------ priors
@dataclass(frozen=True)
class _Priors:
    """Prior means and sds of the lines (internal units: Hz, Hz/mm) and of sigma and the weights."""

    modes: tuple[str, ...]
    mu_a: np.ndarray
    mu_b: np.ndarray
    tau_a: np.ndarray
    tau_b: np.ndarray
    nu0: float
    s0sq: float
    c: float
    background: bool


def _check_settings(z_max, min_probability, max_iter, tol, sigma_prior, sigma_prior_weight, weight_prior):
    if not (z_max > 0 and 0 < min_probability <= 1 and max_iter >= 1 and tol > 0):
        raise ModelError("z_max/min_probability/max_iter/tol", "need z_max > 0, 0 < min_probability <= 1, "
                                                               "max_iter >= 1, tol > 0")
    if not (sigma_prior > 0 and sigma_prior_weight >= 0 and weight_prior >= 0):
        raise ModelError("sigma_prior", "need sigma_prior > 0, sigma_prior_weight >= 0, weight_prior >= 0")


def _candidates(freqs: dict, modes, band) -> list[str]:
    if modes is None:
        modes = candidate_modes(freqs, band)
        if not modes:
            raise ModelError("modal_test", f"no modal-test mode in the band {band} Hz")
        return modes
    modes = [str(m) for m in modes]
    unknown = [m for m in modes if m not in freqs]
    if unknown:
        raise ModelError("modes", f"{unknown} not in the modal test ({sorted(freqs)})")
    if len(set(modes)) != len(modes) or not modes:
        raise ModelError("modes", "need a non-empty list of distinct labels")
    return modes


def _line_priors(freqs, modes, slopes, intercept_prior_sd, slope_prior_sd, sigma_prior, sigma_prior_weight,
                 weight_prior, background) -> _Priors:
    mu_a = np.array([freqs[m] for m in modes], dtype=float)
    if not np.all(np.isfinite(mu_a)):
        raise ModelError("modal_test", f"non-finite measured frequency among {modes}")
    if slopes is not None:
        unknown = sorted(set(map(str, slopes)) - set(modes))
        if unknown:
            raise ModelError("slopes", f"modes {unknown} are not candidate modes")
    mu_b = _per_mode(slopes, modes, "slopes", 0.0) / _MM                              # Hz/m -> Hz/mm
    tau_a = _per_mode(intercept_prior_sd, modes, "intercept_prior_sd", 20.0)
    tau_b = _per_mode(slope_prior_sd, modes, "slope_prior_sd", 2e3 if slopes is not None else 1e4) / _MM
    if np.any(tau_a <= 0) or np.any(tau_b <= 0):
        raise ModelError("intercept_prior_sd/slope_prior_sd", "prior sds must be > 0")
    return _Priors(tuple(modes), mu_a, mu_b, tau_a, tau_b, float(sigma_prior_weight), float(sigma_prior) ** 2,
                   float(weight_prior), bool(background))


def _check_prior_predictive(f, x, pri: _Priors, z_max):
    """Is any event near any candidate mode under the prior predictive?"""
    s_pp = np.sqrt(pri.tau_a[None, :] ** 2 + (pri.tau_b[None, :] * x[:, None]) ** 2 + pri.s0sq)
    z_pp = np.abs(f[:, None] - pri.mu_a[None, :] - pri.mu_b[None, :] * x[:, None]) / s_pp
    if np.all(z_pp.min(axis=1) > z_max):
        raise ModelError("events", f"all {f.size} event frequencies ({f.min():.1f}-{f.max():.1f} Hz) are far from "
                                   f"every candidate mode (prior predictive |z| > {z_max}); modes {list(pri.modes)}")


# ------------------------------------------------------------------------------------------------ EM
def _log_components(f, x, a, b, s2):
    """log N(f_i; a_k + b_k x_i, s2_k) -> (N, K) and residuals."""
    e = f[:, None] - a[None, :] - b[None, :] * x[:, None]
    return -0.5 * (_LOG2PI + np.log(s2)[None, :] + e * e / s2[None, :]), e


def _estep(f, x, a, b, s2, w, log_u):
    logc, e = _log_components(f, x, a, b, s2)
    lb = log_u + (math.log(w[-1]) if w[-1] > 0 else -np.inf)
    logj = np.concatenate([logc + np.log(w[:-1])[None, :], np.full((f.size, 1), lb)], axis=1)
    mx = logj.max(axis=1, keepdims=True)
    lse = mx[:, 0] + np.log(np.exp(logj - mx).sum(axis=1))
    r = np.exp(logj - lse[:, None])
    return r, float(lse.sum()), e


def _log_prior(a, b, s2, w, pri: _Priors):
    lp = -0.5 * np.sum(((a - pri.mu_a) / pri.tau_a) ** 2) - 0.5 * np.sum(((b - pri.mu_b) / pri.tau_b) ** 2)
    lp += np.sum(-(pri.nu0 / 2 + 1) * np.log(s2) - pri.nu0 * pri.s0sq / (2 * s2))
    lp += pri.c * np.sum(np.log(w if pri.background else w[:-1]))
    return float(lp)


def _mstep(f, x, r, s2, pri: _Priors):
    """Conditional maximisation given the responsibilities ``r`` and the current variances ``s2``."""
    rk = r[:, :-1]
    nk = rk.sum(axis=0)
    # 2x2 ridge-regularised weighted least squares per component (conditional on sigma)
    ia, ib = 1.0 / pri.tau_a ** 2, 1.0 / pri.tau_b ** 2
    sx = rk.T @ x
    sxx = rk.T @ (x * x)
    sf = rk.T @ f
    sxf = rk.T @ (x * f)
    A = np.empty((nk.size, 2, 2))
    A[:, 0, 0] = nk / s2 + ia
    A[:, 0, 1] = A[:, 1, 0] = sx / s2
    A[:, 1, 1] = sxx / s2 + ib
    c = np.stack([sf / s2 + ia * pri.mu_a, sxf / s2 + ib * pri.mu_b], axis=1)
    beta = np.linalg.solve(A, c[:, :, None])[:, :, 0]
    a, b = beta[:, 0], beta[:, 1]
    e = f[:, None] - a[None, :] - b[None, :] * x[:, None]
    ssq = np.sum(rk * e * e, axis=0)
    s2 = (ssq + pri.nu0 * pri.s0sq) / (nk + pri.nu0 + 2.0)
    s2 = np.maximum(s2, 1e-12)
    if pri.background:
        ntot = np.append(nk, r[:, -1].sum())
        w = (ntot + pri.c) / (ntot.sum() + pri.c * ntot.size)
    else:
        w = np.append((nk + pri.c) / (nk.sum() + pri.c * nk.size), 0.0)
    return a, b, s2, w


def _em(f, x, a, b, s2, w, pri, log_u, max_iter, tol):
    obj_old = -np.inf
    hist = []
    converged = False
    it = 0
    for it in range(1, max_iter + 1):
        r, ll, _ = _estep(f, x, a, b, s2, w, log_u)
        obj = ll + _log_prior(a, b, s2, w, pri)
        hist.append(obj)
        if abs(obj - obj_old) < tol:
            converged = True
            break
        obj_old = obj
        a, b, s2, w = _mstep(f, x, r, s2, pri)
    return a, b, s2, w, it, converged, hist


@dataclass(frozen=True)
class _Fit:
    """One EM start, evaluated on all events (internal units)."""

    a: np.ndarray
    b: np.ndarray
    s2: np.ndarray
    w: np.ndarray
    iterations: int          # of the final stage
    converged: bool
    history: list
    total: int               # iterations over all stages
    r: np.ndarray            # responsibilities (N, K + 1), background last
    log_likelihood: float
    residuals: np.ndarray    # (N, K) [Hz]
    log_posterior: float
    plan: list               # stage windows [mm], inf = all events


def _starts(x, continuation) -> list[list[float]]:
    """The staged plan (windows [mm] that hold some but not all events, then all) and the single-stage plan."""
    stages = [_MM * float(h) for h in (continuation or ()) if np.any(np.abs(x) <= _MM * float(h))]
    stages = [h for h in stages if np.sum(np.abs(x) <= h) < x.size] + [np.inf]
    return [stages] if len(stages) == 1 else [stages, [np.inf]]


def _run_start(f, x, plan, pri: _Priors, sigma_prior, log_u, max_iter, tol) -> _Fit:
    K = len(pri.modes)
    a, b = pri.mu_a.copy(), pri.mu_b.copy()
    s2 = np.full(K, float(sigma_prior) ** 2 * 4.0)                  # start broad: 2 sigma_prior
    w = np.append(np.full(K, 0.99 / K), 0.01) if pri.background else np.append(np.full(K, 1.0 / K), 0.0)
    total = 0
    for h in plan:
        m = np.abs(x) <= h
        a, b, s2, w, it, converged, hist = _em(f[m], x[m], a, b, s2, w, pri, log_u, max_iter, tol)
        total += it
    r, ll, e = _estep(f, x, a, b, s2, w, log_u)
    return _Fit(a, b, s2, w, it, converged, hist, total, r, ll, e, ll + _log_prior(a, b, s2, w, pri), plan)


def _best_fit(f, x, pri, sigma_prior, log_u, continuation, max_iter, tol) -> tuple[_Fit, list[float]]:
    best, objs = None, []
    with np.errstate(divide="ignore", invalid="ignore"):
        for plan in _starts(x, continuation):
            fit = _run_start(f, x, plan, pri, sigma_prior, log_u, max_iter, tol)
            objs.append(fit.log_posterior)
            if best is None or fit.log_posterior > best.log_posterior + 1e-9:
                best = fit
    if not best.converged:
        hist = best.history
        warnings.warn(f"assign_modes: EM not converged after {max_iter} iterations (last log-posterior change "
                      f"{abs(hist[-1] - hist[-2]) if len(hist) > 1 else float('nan'):.3g})", AssignmentWarning,
                      stacklevel=3)
    return best, objs


# ------------------------------------------------------------------------------------------------ decisions
@dataclass(frozen=True)
class _Decision:
    z: np.ndarray            # (N, K) standardised residuals
    p_modes: np.ndarray      # (N, K) posterior of the modes
    best: np.ndarray         # argmax mode index
    p_best: np.ndarray
    min_abs_z: np.ndarray
    no_fit: np.ndarray
    ambiguous: np.ndarray

    @property
    def unassigned(self) -> np.ndarray:
        return self.no_fit | self.ambiguous


def _decide(fit: _Fit, K: int, z_max: float, min_probability: float) -> _Decision:
    z = fit.residuals / np.sqrt(fit.s2)[None, :]
    p_modes = fit.r[:, :K]
    best = p_modes.argmax(axis=1)
    p_best = p_modes[np.arange(best.size), best]
    min_abs_z = np.abs(z).min(axis=1)
    no_fit = min_abs_z > z_max
    if no_fit.all():
        raise ModelError("events", f"after fitting, none of the {best.size} events is within |z| <= {z_max} of "
                                   "any mode")
    ambiguous = ~no_fit & (p_best < min_probability)
    return _Decision(z, p_modes, best, p_best, min_abs_z, no_fit, ambiguous)


def _events_dataset(sel: xr.Dataset, modes, fit: _Fit, dec: _Decision, z_max, min_probability) -> xr.Dataset:
    K = len(modes)
    reason = np.where(dec.no_fit, f"|z| > {z_max:g} to every mode",
                      np.where(dec.ambiguous, f"assignment probability < {min_probability:g}", ""))
    labels = np.array(modes, dtype=object)
    ds = xr.Dataset(coords={"event": sel["event"].values, "mode": np.array(modes)})
    if "row" in sel.coords:
        ds.coords["row"] = ("event", sel["row"].values)
    ds["diameter"] = ("event", np.asarray(sel["diameter"].values, dtype=float), {"units": "m"})
    ds["frequency"] = ("event", np.asarray(sel["frequency"].values, dtype=float), {"units": "Hz"})
    if "wheel_type" in sel:
        ds["wheel_type"] = ("event", np.asarray(sel["wheel_type"].values))
    if "mode" in sel:
        ds["mode_given"] = ("event", np.asarray(sel["mode"].values).astype(str),
                            {"long_name": "mode carried by the input (e.g. the generator's truth)"})
    ds["probability"] = (("event", "mode"), dec.p_modes, {"long_name": "posterior probability of the mode"})
    ds["p_background"] = ("event", fit.r[:, K], {"long_name": "posterior probability of the uniform background"})
    ds["z"] = (("event", "mode"), dec.z, {"long_name": "standardised residual (f - line) / sigma"})
    ds["min_abs_z"] = ("event", dec.min_abs_z)
    ds["assigned_mode"] = ("event", labels[dec.best].astype(str), {"long_name": "argmax posterior mode"})
    ds["assignment_probability"] = ("event", dec.p_best)
    ds["no_fit"] = ("event", dec.no_fit)
    ds["ambiguous"] = ("event", dec.ambiguous)
    ds["unassigned"] = ("event", dec.unassigned)
    ds["reason"] = ("event", reason.astype(str))
    return ds


def _fit_info(fit: _Fit, dec: _Decision, objs, pri: _Priors, wheel_type, reference_diameter, z_max,
              min_probability, log_u) -> dict:
    return dict(background_log_density=float(log_u),
                iterations=int(fit.iterations), iterations_total=int(fit.total), converged=int(fit.converged),
                log_likelihood=float(fit.log_likelihood), log_posterior=float(fit.log_posterior),
                n_events=int(dec.best.size), n_unassigned=int(dec.unassigned.sum()),
                n_no_fit=int(dec.no_fit.sum()), n_ambiguous=int(dec.ambiguous.sum()),
                background_weight=float(fit.w[-1]) if pri.background else 0.0,
                wheel_type=str(wheel_type), reference_diameter=float(reference_diameter),
                z_max=float(z_max), min_probability=float(min_probability),
                start=", ".join("all" if np.isinf(h) else f"{h / _MM:g} m" for h in fit.plan),
                starts_log_posterior=", ".join(f"{o:.3f}" for o in objs),
                rule="unassigned = (|z| > z_max to every mode) | (assignment probability < min_probability)")


def _components_table(fit: _Fit, dec: _Decision, pri: _Priors) -> pd.DataFrame:
    K = len(pri.modes)
    ok = ~dec.unassigned
    return pd.DataFrame({
        "mode": list(pri.modes),
        "f916 [Hz]": fit.a,
        "slope [Hz/m]": _MM * fit.b,
        "sigma [Hz]": np.sqrt(fit.s2),
        "weight": fit.w[:K],
        "n_expected": dec.p_modes.sum(axis=0),
        "n_assigned": np.array([np.sum(ok & (dec.best == k)) for k in range(K)]),
        "frequency_measured [Hz]": pri.mu_a,
        "prior_slope [Hz/m]": _MM * pri.mu_b,
        "prior_f916_sd [Hz]": pri.tau_a,
        "prior_slope_sd [Hz/m]": _MM * pri.tau_b,
    })


def assign_modes(
    events: xr.Dataset,
    modal_test,
    wheel_type: str | None = "A",
    slopes: Mapping[str, float] | None = None,
    modes: Sequence[str] | None = None,
    *,
    band: tuple[float, float] = SQUEAL_BAND,
    reference_diameter: float = REFERENCE_DIAMETER,
    intercept_prior_sd: float | Mapping[str, float] = 20.0,
    slope_prior_sd: float | Mapping[str, float] | None = None,
    sigma_prior: float = 5.0,
    sigma_prior_weight: float = 2.0,
    weight_prior: float = 0.5,
    background: bool = True,
    z_max: float = 4.0,
    min_probability: float = 0.9,
    continuation: Sequence[float] | None = CONTINUATION,
    max_iter: int = 500,
    tol: float = 1e-6,
) -> ModeAssignment:
    """Assign squeal events of one wheel type to wheel modes by a MAP-EM mixture of linear regressions.

    Parameters
    ----------
    events : xarray.Dataset
        Over ``event`` (``workbench.load_events``) with ``diameter`` [m], ``frequency`` [Hz] and ``wheel_type``
        (unless ``wheel_type=None``).
    modal_test : xarray.Dataset or Mapping
        ``workbench.load_modal_test`` Dataset (``frequency_measured`` at the reference diameter), or a mapping /
        Series ``{label: frequency [Hz]}``: the prior means of the intercepts at ``reference_diameter``.
    wheel_type : str or None
        Events of this type only (None: all events).
    slopes : Mapping or None
        ``{label: df/dD [Hz/m]}`` prior slope means (the FE diameter sweep); modes not given get 0 Hz/m.
        None: 0 Hz/m for all with the weak default sd 1e4 Hz/m.
    modes : sequence of str or None
        Candidate mode labels (must be in ``modal_test``); default the modal-test modes in ``band``.
    band : tuple of float
        Frequency band [Hz] of the default candidate modes.
    reference_diameter : float
        Diameter [m] of the modal-test wheel, where the lines' intercepts are taken.
    intercept_prior_sd : float or Mapping
        Prior sd [Hz] of the intercepts, scalar or per mode.
    slope_prior_sd : float or Mapping or None
        Prior sd [Hz/m] of the slopes, scalar or per mode (default 2e3 Hz/m with ``slopes``, 1e4 Hz/m without).
    sigma_prior : float
        Scale [Hz] of the scaled-inverse-chi^2 prior on sigma^2.
    sigma_prior_weight : float
        Pseudo-events [1] of that prior.
    weight_prior : float
        Dirichlet pseudo-events per component [1] (MAP weights ``(n_k + c) / (n + K c)``).
    background : bool
        Include the uniform background component (recommended; it keeps outliers out of the fits).
    z_max : float
        Largest standardised residual [1] of a fitting event (decision rule of the module doc).
    min_probability : float
        Smallest assignment probability [1] of an assigned event.
    continuation : sequence of float or None
        Diameter windows [m] around ``reference_diameter`` of the staged initialisation (None or () for a single
        stage).
    max_iter : int
        EM iterations per stage at most.
    tol : float
        EM stops when the log posterior changes by less than this (absolute).

    Returns
    -------
    ModeAssignment
        ``events`` and ``components`` of the better of the two starts (module doc).  ``events`` variables:
        ``diameter`` [m], ``frequency`` [Hz], ``probability`` (event, mode), ``p_background``, ``z`` (event,
        mode), ``min_abs_z``, ``assigned_mode``, ``assignment_probability``, ``no_fit``, ``ambiguous``,
        ``unassigned``, ``reason``, and ``mode_given`` if the input carried a ``mode`` column.  Attrs:
        ``iterations`` (final stage), ``iterations_total`` (of the kept start), ``converged``, ``start``,
        ``starts_log_posterior``, ``log_likelihood``, ``log_posterior``, ``n_unassigned``, settings.

    Raises
    ------
    ModelError
        No events of the wheel type; unknown / no candidate modes; every event far (|z| > z_max under the prior
        predictive, or after fitting) from every mode; invalid settings.
    DataError
        NaN / inf diameter or frequency among the selected events (file row and column named).

    Warns
    -----
    AssignmentWarning
        The kept EM start did not converge.
    """
    _check_settings(z_max, min_probability, max_iter, tol, sigma_prior, sigma_prior_weight, weight_prior)
    freqs = _modal_frequencies(modal_test)
    modes = _candidates(freqs, modes, band)
    pri = _line_priors(freqs, modes, slopes, intercept_prior_sd, slope_prior_sd, sigma_prior, sigma_prior_weight,
                       weight_prior, background)
    sel = _finite_events(events, wheel_type)
    d = np.asarray(sel["diameter"].values, dtype=float)
    f = np.asarray(sel["frequency"].values, dtype=float)
    x = (d - reference_diameter) * _MM                                       # mm from the modal-test wheel
    _check_prior_predictive(f, x, pri, z_max)
    lo, hi = min(band[0], f.min()), max(band[1], f.max())
    log_u = -math.log(hi - lo) if background else -np.inf
    fit, objs = _best_fit(f, x, pri, sigma_prior, log_u, continuation, max_iter, tol)
    dec = _decide(fit, len(modes), z_max, min_probability)
    info = _fit_info(fit, dec, objs, pri, wheel_type, reference_diameter, z_max, min_probability, log_u)
    ds = _events_dataset(sel, modes, fit, dec, z_max, min_probability)
    ds.attrs.update(info)
    comp = _components_table(fit, dec, pri)
    comp.attrs.update(info)
    return ModeAssignment(ds, comp)


def label_frequencies(assignment: ModeAssignment, frequency, diameter) -> np.ndarray:
    """The label the assignment's decision rule gives a squeal at a frequency and diameter: its observation model.

    A campaign's modes are not observed; they are the labels :func:`assign_modes` gives the measured (frequency,
    diameter) pairs.  A squeal the model predicts is observed the same way: this function applies the *fitted*
    mixture (the components' lines, sigmas and weights, the background) and the *same* decision rule (module doc)
    to any (frequency, diameter), so that the model's predictions and the campaign are compared in one label space.
    Applied to the assigned events themselves it returns their ``assigned_mode`` (``unassigned`` where they are).

    Parameters
    ----------
    assignment : ModeAssignment
        The fit (:func:`assign_modes`).
    frequency : array_like
        Squeal frequencies [Hz] (any shape; NaN: no squeal).
    diameter : array_like
        Wheel diameters [m], broadcastable to ``frequency``.

    Returns
    -------
    numpy.ndarray
        str labels, the shape of the broadcast inputs: a candidate mode, :data:`UNASSIGNED` (no fit or ambiguous)
        or ``""`` where the frequency is NaN.

    Raises
    ------
    ModelError
        A finite frequency with a NaN or infinite diameter; an assignment of an older version.

    Notes
    -----
    The campaign's mixture weights act as the class prior of the labels.  A model run's squeal is labelled with
    the recorded frequency's scatter by :func:`label_probabilities`.
    """
    rule, f, x, ok, shape = _rule_cells(assignment, frequency, diameter)
    out = np.full(f.size, "", dtype=object)
    if ok.any():
        labels = np.asarray(assignment.components["mode"].astype(str).tolist() + [UNASSIGNED], dtype=object)
        out[ok] = labels[_rule_codes(f[ok], x[ok], *rule)]
    return out.reshape(shape)


def recording_scatter(assignment: ModeAssignment) -> float:
    """The recorded-frequency scatter [Hz] of the observation model, bounded from the campaign itself.

    It is the pooled fitted sd of the lines the events are assigned to, ``sqrt(sum_k n_k sigma_k^2 / sum_k n_k)``
    (``n_k`` events assigned to mode ``k``, ``sigma_k`` its MAP sd: fitted to the soft responsibilities, with the
    assignment's weak prior on it).  A recorded
    frequency cannot scatter about its squeal frequency more than the recorded frequencies scatter about their
    line: that scatter holds the measurement error plus the spread of the squeal itself from wheel to wheel.  So
    this is an upper bound of the measurement scatter.  A scatter above it would contradict the events: their own
    rule would then leave a run squealing exactly on a line partly unassigned, while the campaign assigned every
    one of its events there.  (On the shipped campaign, 3 Hz of measurement scatter, it is 3.3 Hz.  On the
    model-generated one, 3 Hz plus the model's per-event frequency spread, it is 10 Hz.)

    Parameters
    ----------
    assignment : ModeAssignment
        The fit (:func:`assign_modes`).

    Returns
    -------
    float
        The scatter [Hz].

    Raises
    ------
    ModelError
        No event is assigned.
    """
    comp = assignment.components
    if not {"n_assigned", "sigma [Hz]"} <= set(comp.columns):
        raise ModelError("assignment", "its components lack n_assigned or sigma [Hz] (made by an older version or "
                                       "by hand); rerun assign_modes")
    n = comp["n_assigned"].to_numpy(float)
    if not n.sum() > 0:
        raise ModelError("assignment", "no event is assigned: the recording scatter cannot be bounded")
    s = comp["sigma [Hz]"].to_numpy(float)
    return float(np.sqrt((n * s ** 2).sum() / n.sum()))


def _sd(value, name: str = "frequency_sd") -> float:
    """A frequency scatter [Hz]: a number >= 0, else a ModelError naming ``name``."""
    try:
        sd = float(value)
    except (TypeError, ValueError):
        sd = float("nan")
    if not (np.isfinite(sd) and sd >= 0):
        raise ModelError(name, f"must be a number >= 0 Hz, got {value!r}")
    return sd


def _rule_parameters(assignment: ModeAssignment):
    comp, info = assignment.components, assignment.events.attrs
    if "background_log_density" not in info:
        raise ModelError("assignment", "made by an older version (no background_log_density in its attrs); rerun "
                                       "assign_modes")
    a = comp["f916 [Hz]"].to_numpy(float)
    b = comp["slope [Hz/m]"].to_numpy(float) / _MM
    s2 = comp["sigma [Hz]"].to_numpy(float) ** 2
    w = np.append(comp["weight"].to_numpy(float), float(info["background_weight"]))
    return (a, b, s2, w, float(info["background_log_density"]), float(info["z_max"]),
            float(info["min_probability"]), float(info["reference_diameter"]))


def _rule_cells(assignment: ModeAssignment, frequency, diameter):
    """The decision rule's parameters (without the reference diameter) and the broadcast cells: flat frequencies f
    [Hz], diameter offsets x [mm], the finite-frequency mask and the broadcast shape."""
    *rule, d_ref = _rule_parameters(assignment)
    f, d = np.broadcast_arrays(np.asarray(frequency, float), np.asarray(diameter, float))
    shape = f.shape
    f, x = f.ravel(), (d.ravel() - d_ref) * _MM
    ok = np.isfinite(f)
    if not np.isfinite(x[ok]).all():
        raise ModelError("diameter", "a squeal frequency has a NaN or infinite diameter: no label can be given")
    return rule, f, x, ok, shape


def _rule_codes(f, x, a, b, s2, w, log_u, z_max, p_min) -> np.ndarray:
    """The decision rule's label index per (f, x): 0..K-1 a mode, K unassigned (no fit or ambiguous)."""
    with np.errstate(divide="ignore"):
        r, _, e = _estep(f, x, a, b, s2, w, log_u)
    K = a.size
    p = r[:, :K]
    best = p.argmax(axis=1)
    no_fit = (np.abs(e) / np.sqrt(s2)[None, :]).min(axis=1) > z_max
    ambiguous = p[np.arange(best.size), best] < p_min
    return np.where(no_fit | ambiguous, K, best)


def label_probabilities(assignment: ModeAssignment, frequency, diameter, frequency_sd: float, *,
                        step: float = 0.25) -> np.ndarray:
    """P(label | squeal frequency, diameter) when the recorded frequency scatters about the given one.

    The generative view of a campaign's label: the squeal at frequency f is recorded at ``f + e``,
    ``e ~ N(0, frequency_sd^2)`` (the measurement scatter, bounded by :func:`recording_scatter`), and the recorded
    frequency gets the label of :func:`assign_modes`' fitted mixture and decision rule (the events' own rule,
    background included).  So ``P(k | f) = E_e[1{rule(f + e) = k}]``.  At a
    given diameter the rule is piecewise constant in frequency: it is evaluated on a grid of ``step`` Hz over the
    frequencies asked for +- 8 sd, its label intervals found, and ``P(k | f) = sum over the intervals of k of
    Phi((hi - f) / sd) - Phi((lo - f) / sd)`` (exact up to the interval ends, located to ``step / 2``).  A mode with
    a heavier neighbour close by keeps the share of the scatter that lands in its own acceptance window.

    Parameters
    ----------
    assignment : ModeAssignment
        The fit (:func:`assign_modes`).
    frequency : array_like
        Squeal frequencies [Hz] (any shape; NaN: no squeal).
    diameter : array_like
        Wheel diameters [m], broadcastable to ``frequency``.
    frequency_sd : float
        sd [Hz] of the recorded frequency about ``frequency`` (0: the rule at ``frequency`` itself, one-hot).
    step : float
        Grid step [Hz] that locates the rule's interval ends.

    Returns
    -------
    numpy.ndarray
        float32, the broadcast shape + (K + 1,): the candidate modes in the order of ``assignment.components``,
        then :data:`UNASSIGNED`; rows sum to 1, all 0 where the frequency is NaN.

    Raises
    ------
    ModelError
        A finite frequency with a NaN or infinite diameter; ``frequency_sd`` not a number >= 0; ``step`` not > 0.
    """
    from scipy import special as _special
    sd = _sd(frequency_sd)
    if not (np.isfinite(step) and step > 0):
        raise ModelError("step", f"must be > 0 Hz, got {step!r}")
    rule, f, x, ok, shape = _rule_cells(assignment, frequency, diameter)
    K = rule[0].size
    out = np.zeros((f.size, K + 1), np.float32)
    if sd == 0:
        out[np.flatnonzero(ok), _rule_codes(f[ok], x[ok], *rule)] = 1.0
        return out.reshape(shape + (K + 1,))
    xs, inv = np.unique(x[ok], return_inverse=True)
    rows_ok = np.flatnonzero(ok)
    for j, xj in enumerate(xs):
        rows = rows_ok[inv == j]
        fr = f[rows]
        grid = np.arange(fr.min() - 8 * sd, fr.max() + 8 * sd + step, step)
        lab = _rule_codes(grid, np.full(grid.size, xj), *rule)
        cut = np.flatnonzero(np.diff(lab)) + 1                       # first grid point of each new interval
        edges = np.concatenate([[-np.inf], 0.5 * (grid[cut - 1] + grid[cut]), [np.inf]])
        labels = lab[np.concatenate([[0], cut])]                     # label of each interval
        cdf = 0.5 * _special.erfc(-(edges[None, :] - fr[:, None]) / (sd * math.sqrt(2.0)))
        share = np.diff(cdf, axis=1)                                 # (cells, intervals)
        acc = np.zeros((rows.size, K + 1))
        np.add.at(acc.T, labels, share.T)
        out[rows] = acc
    return out.reshape(shape + (K + 1,))


def compare_assignment(assignment: ModeAssignment | xr.Dataset, truth=None) -> dict:
    """Accuracy of an assignment against known modes.

    Parameters
    ----------
    assignment : ModeAssignment or xarray.Dataset
        The result of :func:`assign_modes` (or its ``events``).
    truth : array_like or None
        The true mode of every event (same order), or None for the ``mode_given`` variable.

    Returns
    -------
    dict
        ``n``, ``accuracy`` over all events (unassigned counted as wrong), ``accuracy_assigned`` over the assigned
        events, ``accuracy_argmax``, ``mean_probability`` (mean assignment probability), ``n_unassigned`` and
        ``confusion`` (rows truth, columns assigned, ``"unassigned"`` a column).
    """
    ds = assignment.events if isinstance(assignment, ModeAssignment) else assignment
    if truth is None:
        if "mode_given" not in ds:
            raise ModelError("truth", "no truth given and the assignment carries no 'mode_given'")
        truth = ds["mode_given"].values
    truth = np.asarray(truth).astype(str)
    if truth.shape != (ds.sizes["event"],):
        raise ModelError("truth", f"need {ds.sizes['event']} labels, got shape {truth.shape}")
    got = ds["assigned_mode"].values.astype(str)
    un = ds["unassigned"].values.astype(bool)
    correct = (got == truth) & ~un
    shown = np.where(un, "unassigned", got)
    return dict(
        n=int(truth.size),
        accuracy=float(correct.mean()),
        accuracy_assigned=float(correct[~un].mean()) if (~un).any() else float("nan"),
        accuracy_argmax=float((got == truth).mean()),
        mean_probability=float(ds["assignment_probability"].values.mean()),
        n_unassigned=int(un.sum()),
        confusion=pd.crosstab(pd.Series(truth, name="truth"), pd.Series(shown, name="assigned")),
    )
