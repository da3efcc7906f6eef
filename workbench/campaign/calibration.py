"""Calibration of the uncertainty model's hyperparameters against a campaign, on the run bank.

Likelihood.  For event i with assigned mode y_i and measured frequency f_i (:class:`Likelihood`)::

    L_i(theta) = sum_s w_is(theta) sum_c q_c(theta) [mode(i, s, c) = y_i] N(f_i; f_isc, sigma_f)

(the run bank's importance weights and creepage quadrature, :mod:`.runbank`); without frequencies (or
``frequency_sd=None``) the normal factor is left out.  On an observation bank (:func:`.runbank.observation_bank`:
the runs seen through the campaign's assignment) the indicator becomes the run's probability of the label y_i (the
campaign's decision rule at the run's frequency recorded with the campaign's measurement scatter, bounded by
``assignment.recording_scatter``; not sigma_f), and the likelihood is conditioned on a recorded event (the run
squeals and its frequency is assigned), dividing by ``1 - P(stable) - P(unassigned)``.  With sigma_f a kernel
bandwidth over 64-128 Monte Carlo runs rather than a recording scatter, ``L_i`` is an approximate-Bayesian kernel on
the summary (label, frequency): a run counts where its label is the event's and its frequency near the event's.
``sigma_f`` is the campaign's frequency scatter about the model's crossing frequency (measurement, the
travelling-wave split n Omega / 2 pi, the frequency error inputs).
``L_i`` is floored at ``scoring.LOG_LOSS_FLOOR`` (1e-15), as the log-loss is: an event whose mode no sample
produces contributes the same constant for every theta and does not move the fit.

Fits (all in the unconstrained coordinates ``z = logit((theta - low) / (high - low))``, whose Jacobian is in the
density):

* :func:`fit_map`: maximum a posteriori (multi-start Powell, derivative-free, from the prior median and prior
  quantiles) and a Laplace approximation
  (normal at the mode with the inverse finite-difference Hessian of the log posterior in z) -- an approximation,
  stated as such in every table it produces;
* :func:`sample_posterior`: ensemble MCMC (emcee, Foreman-Mackey et al. 2013; differential-evolution and snooker
  moves by default, walkers started from the importance-corrected Laplace draws) with diagnostics: integrated
  autocorrelation times (emcee), split R-hat and bulk ESS (arviz, walkers as chains).  The likelihood is evaluated
  for the whole ensemble at once: the log importance weights are ``G + F phi(theta)`` (the calibrated inputs'
  targets are truncated normals with mean or sd theta and a Bernoulli; the theta-only terms cancel in the
  self-normalised weights), so a step costs two small matrix products per walker.

:func:`cross_validate`: K-fold (the stratified folds of ``scoring.stratified_folds``, the baselines' folds): the
MAP + Laplace fit on the training folds, the held-out events' posterior-predictive probabilities (averaged over
Laplace draws).  :func:`posterior_table`: per parameter the prior, its median and 95 % interval, the posterior
median and 95 % interval, and whether the campaign moved it.  :func:`sobol_indices`: first-order Sobol indices
(SALib RBD-FAST, which takes any sample) of the dominant-mode indicator of each mode to each input, on the bank's
rows resampled with their importance weights at the calibrated theta (diameter, wheel load and creepage are
inputs too).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import optimize, special

from ..errors import ModelError
from .runbank import Predictive, RunBank, log_weights, predictive, proposal_log_density, unrecorded
from .scoring import LOG_LOSS_FLOOR
from .uncertainty import CALIBRATED, UncertaintyModel

__all__ = ["simulate_observed", "Likelihood", "MOVES", "MapFit", "PosteriorSample", "fit_map",
           "sample_posterior", "laplace_draws", "cross_validate",
           "posterior_table", "sobol_indices", "to_unconstrained", "from_unconstrained", "DEFAULT_FREQUENCY_SD",
           "class_matrix", "shrink_to_campaign", "MC_PSEUDOCOUNT", "CrossValidation"]

#: Campaign frequency scatter about the model's crossing frequency [Hz] (module doc).
DEFAULT_FREQUENCY_SD = 25.0
#: Dirichlet strength of the Monte Carlo shrinkage of the calibrated predictions (:func:`shrink_to_campaign`):
#: one pseudo-draw at the campaign share, declared before it was scored (the known-answer benchmark's diagnostic).
MC_PSEUDOCOUNT = 1.0


def to_unconstrained(model: UncertaintyModel, theta) -> np.ndarray:
    """``z = logit((theta - low) / (high - low))``.

    Parameters
    ----------
    model : UncertaintyModel
        Bounds.
    theta : array_like
        (..., k) hyperparameters strictly inside the bounds.

    Returns
    -------
    numpy.ndarray
    """
    b = model.bounds
    u = (np.asarray(theta, float) - b[:, 0]) / (b[:, 1] - b[:, 0])
    return special.logit(np.clip(u, 1e-9, 1 - 1e-9))


def from_unconstrained(model: UncertaintyModel, z) -> np.ndarray:
    """The inverse of :func:`to_unconstrained`.

    Parameters
    ----------
    model : UncertaintyModel
        Bounds.
    z : array_like
        (..., k) unconstrained coordinates.

    Returns
    -------
    numpy.ndarray
        theta inside the bounds.
    """
    b = model.bounds
    return b[:, 0] + special.expit(np.asarray(z, float)) * (b[:, 1] - b[:, 0])


def _log_jacobian(model, z):
    z = np.asarray(z, float)
    b = model.bounds
    s = special.expit(z)
    return np.sum(np.log(np.maximum(s * (1 - s), 1e-300)) + np.log(b[:, 1] - b[:, 0]), axis=-1)


_LINEAR = ("kh_exponent", "mu0", "contact_offset", "mode_0C_mass")


def _weight_features(bank: RunBank, model: UncertaintyModel, log_q: np.ndarray):
    """The log weights as ``G + F phi(theta)`` up to a per-event constant (exact, :func:`_weight_coefficients`).

    Every calibrated input's target is a truncated normal in x with mean or sd theta (or a Bernoulli), so its log
    density is ``x t / sd^2 - x^2 / (2 sd^2)`` (mean t), ``-x^2 / (2 t^2)`` (sd t) or ``x logit(p)`` plus terms that
    depend on theta alone (the truncation mass, log sd, log(1 - p)); those are the same for every sample of an
    event and cancel in the self-normalised weights.  Returns G (E, S) = the theta-free terms minus log q, and
    the features F (E, S, 6).
    """
    G = -np.asarray(log_q, float).copy()
    feats = []
    for inp in _LINEAR:
        x = np.asarray(bank.inputs[inp], float)
        sd = float(model.inputs[inp]["sd"])
        G -= 0.5 * x * x / sd ** 2
        feats.append(x / sd ** 2)
    xs = np.asarray(bank.inputs["kh_scatter"], float)
    feats.append(xs * xs)
    feats.append((np.asarray(bank.inputs["unobserved"], float) > 0.5).astype(float))
    return G, np.stack(feats, axis=-1)


def _weight_coefficients(model: UncertaintyModel, th: np.ndarray) -> np.ndarray:
    """(W, 6) coefficients phi(theta) of :func:`_weight_features`."""
    cols = [th[:, model.index(CALIBRATED[inp])] for inp in _LINEAR]
    cols.append(-0.5 / th[:, model.index(CALIBRATED["kh_scatter"])] ** 2)
    p = np.clip(th[:, model.index(CALIBRATED["unobserved"])], 1e-12, 1 - 1e-12)
    cols.append(np.log(p) - np.log1p(-p))
    return np.column_stack(cols)


#: emcee move mixtures of :func:`sample_posterior`: the stretch move alone (emcee's default), and differential
#: evolution with snooker updates (ter Braak and Vrugt 2008; the mix of emcee's documentation).
MOVES = ("stretch", "de-snooker")


@dataclass(frozen=True, eq=False)
class Likelihood:
    """The campaign likelihood of the hyperparameters on a run bank (module doc).

    Parameters
    ----------
    bank : RunBank
        The runs of the calibration events.
    model : UncertaintyModel
        The uncertainty model.
    observed : sequence of str
        Assigned mode per event of the bank.
    frequency : array_like, optional
        Measured frequency [Hz] per event (NaN: no frequency term for the event).
    frequency_sd : float or None
        sigma_f [Hz]; None leaves the frequency term out.
    given_squeal : bool
        Condition on the event being recorded (divide by ``1 - P(stable | event, theta) - P(unassigned | event,
        theta)``): a campaign records squeal events only and scores the ones its assignment labels
        (``unassigned`` exists in an observation bank, :func:`.runbank.observation_bank`).
    """

    bank: RunBank
    model: UncertaintyModel
    observed: tuple
    frequency: np.ndarray | None = None
    frequency_sd: float | None = DEFAULT_FREQUENCY_SD
    given_squeal: bool = True
    _B: np.ndarray = field(default=None, repr=False)
    _S: np.ndarray = field(default=None, repr=False)
    _LQ: np.ndarray = field(default=None, repr=False)
    _G: np.ndarray = field(default=None, repr=False)
    _F: np.ndarray = field(default=None, repr=False)

    def __post_init__(self):
        obs = tuple(str(x) for x in self.observed)
        if len(obs) != self.bank.code.shape[0]:
            raise ModelError("observed", f"one mode per event of the bank ({self.bank.code.shape[0]}), got {len(obs)}")
        col = {m: k for k, m in enumerate(self.bank.modes)}
        y = np.array([col.get(m, -1) for m in obs])
        LP = self.bank.label_probability
        if LP is None:
            B = (self.bank.code == y[:, None, None]).astype(np.float32)
        else:                                  # an observation bank: P(label y_i | run)
            B = np.where((y >= 0)[:, None, None], np.take_along_axis(
                LP, np.maximum(y, 0)[:, None, None, None], axis=-1)[..., 0], 0.0).astype(np.float32)
        if self.frequency is not None and self.frequency_sd is not None:
            f = np.asarray(self.frequency, float)
            s = float(self.frequency_sd)
            if not s > 0:
                raise ModelError("frequency_sd", f"must be > 0 Hz, got {s!r}")
            d = (self.bank.frequency - f[:, None, None]) / s
            g = np.exp(-0.5 * np.nan_to_num(d, nan=np.inf) ** 2) / (s * math.sqrt(2 * math.pi))
            # an ABC kernel on (label, frequency): the run's label must be the event's and its frequency near
            # the event's (sigma_f the kernel bandwidth; module doc)
            B = np.where(np.isfinite(f)[:, None, None], B * g, B).astype(np.float32)
        object.__setattr__(self, "observed", obs)
        object.__setattr__(self, "_B", B)
        gone = unrecorded(self.bank.modes)
        if LP is None:
            S_ = np.isin(self.bank.code, np.array(gone or [-1]))
        else:
            S_ = LP[..., gone].sum(axis=-1)
        object.__setattr__(self, "_S", np.asarray(S_, np.float32))
        object.__setattr__(self, "_LQ", proposal_log_density(self.bank, self.model))
        G, F = _weight_features(self.bank, self.model, self._LQ)
        object.__setattr__(self, "_G", G)
        object.__setattr__(self, "_F", F)

    @property
    def n_events(self) -> int:
        """Events in the likelihood."""
        return len(self.observed)

    def per_event(self, theta) -> np.ndarray:
        """log L_i(theta) per event (floored, module doc).

        Parameters
        ----------
        theta : array_like
            (k,) hyperparameters.

        Returns
        -------
        numpy.ndarray
            (E,) log likelihoods.
        """
        return self.per_event_many(np.asarray(theta, float)[None])[0]

    def per_event_many(self, thetas) -> np.ndarray:
        """log L_i(theta) per event for many theta at once (the same values as :meth:`per_event`).

        Parameters
        ----------
        thetas : array_like
            (W, k) hyperparameters.

        Returns
        -------
        numpy.ndarray
            (W, E) log likelihoods.
        """
        th = np.atleast_2d(np.asarray(thetas, float))
        E, S, C = self._B.shape
        lw = self._G[..., None] + self._F @ _weight_coefficients(self.model, th).T     # (E, S, W)
        lw -= lw.max(axis=1, keepdims=True)
        w = np.exp(lw)
        w /= w.sum(axis=1, keepdims=True)
        q = np.ascontiguousarray(self.model.creepage_weights(th).T.astype(np.float32))  # (C, W)
        L = np.sum(w * (self._B.reshape(E * S, C) @ q).reshape(E, S, -1), axis=1)       # (E, W)
        if self.given_squeal:
            sq = 1.0 - np.sum(w * (self._S.reshape(E * S, C) @ q).reshape(E, S, -1), axis=1)
            L = np.where(sq > 1e-12, L / np.maximum(sq, 1e-12), L)
        return np.log(np.maximum(L, LOG_LOSS_FLOOR)).T

    def log_density_z_many(self, Z) -> np.ndarray:
        """:meth:`log_density_z` for many points at once (emcee's ``vectorize=True``).

        Parameters
        ----------
        Z : array_like
            (W, k) unconstrained coordinates.

        Returns
        -------
        numpy.ndarray
            (W,) log densities (-inf outside the bounds or beyond |z| = 30).
        """
        Z = np.atleast_2d(np.asarray(Z, float))
        out = np.full(Z.shape[0], -np.inf)
        ok = np.isfinite(Z).all(axis=1) & (np.abs(Z).max(axis=1) <= 30)
        if ok.any():
            th = from_unconstrained(self.model, Z[ok])
            lp = np.asarray(self.model.prior_logpdf(th), float)
            good = np.isfinite(lp)
            val = np.full(th.shape[0], -np.inf)
            if good.any():
                val[good] = lp[good] + self.per_event_many(th[good]).sum(axis=1) + _log_jacobian(self.model,
                                                                                                  Z[ok][good])
            out[ok] = val
        return out

    def log_posterior(self, theta) -> float:
        """log prior + log likelihood of theta (-inf outside the bounds).

        Parameters
        ----------
        theta : array_like
            (k,) hyperparameters.

        Returns
        -------
        float
        """
        lp = float(self.model.prior_logpdf(theta))
        if not np.isfinite(lp):
            return -np.inf
        return lp + float(self.per_event(theta).sum())

    def log_density_z(self, z) -> float:
        """The log posterior density in the unconstrained coordinates (with the transform's Jacobian).

        Parameters
        ----------
        z : array_like
            (k,) unconstrained coordinates.

        Returns
        -------
        float
        """
        z = np.asarray(z, float)
        if not np.isfinite(z).all() or np.abs(z).max() > 30:
            return -np.inf
        return self.log_posterior(from_unconstrained(self.model, z)) + float(_log_jacobian(self.model, z))


def simulate_observed(bank: RunBank, model: UncertaintyModel, theta, seed: int = 0,
                      given_squeal: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """A campaign drawn from the bank's model at theta: per event one input sample (by its importance weight) and
    one creepage (by its quadrature weight), its dominant mode and frequency.

    Parameters
    ----------
    bank : RunBank
        The runs.
    model : UncertaintyModel
        The uncertainty model.
    theta : array_like
        (k,) hyperparameters (the truth of the simulated campaign).
    seed : int
        Seed.
    given_squeal : bool
        Draw among the squealing (sample, creepage) pairs only (a campaign records squeal events); an event that
        never squeals is ``stable``.

    Returns
    -------
    tuple of numpy.ndarray
        (mode label per event, frequency [Hz] per event, NaN where stable).
    """
    from .runbank import normalised_weights
    rng = np.random.default_rng(seed)
    w = normalised_weights(bank, model, theta)
    q = model.creepage_weights(theta)
    E, S, C = bank.code.shape
    gone = np.array(unrecorded(bank.modes) or [-1])
    code = np.empty(E, int)
    freq = np.empty(E)
    for i in range(E):
        J = w[i][:, None] * q[None, :]
        if given_squeal:
            Js = np.where(np.isin(bank.code[i], gone), 0.0, J)
            J = Js if Js.sum() > 0 else J
        k = rng.choice(S * C, p=(J / J.sum()).ravel())
        code[i], freq[i] = bank.code[i].ravel()[k], float(bank.frequency[i].ravel()[k])
    return np.array([bank.modes[k] for k in code], dtype=object), freq


# ------------------------------------------------------------------------------------------------ MAP + Laplace
@dataclass(frozen=True, eq=False)
class MapFit:
    """Maximum a posteriori fit with its Laplace approximation (in the unconstrained coordinates).

    Attributes
    ----------
    theta : numpy.ndarray
        The MAP hyperparameters.
    z : numpy.ndarray
        Its unconstrained coordinates.
    covariance : numpy.ndarray
        Laplace covariance in z (inverse negative Hessian; pseudo-inverse on flat directions).
    log_posterior : float
        Log posterior density at the MAP.
    converged : bool
        The optimiser's success flag.
    n_evaluations : int
        Log-posterior evaluations used.
    """

    theta: np.ndarray
    z: np.ndarray
    covariance: np.ndarray
    log_posterior: float
    converged: bool
    n_evaluations: int

    def draws(self, model: UncertaintyModel, n: int = 2000, seed: int = 0) -> np.ndarray:
        """Hyperparameters drawn from the Laplace approximation (mapped back into the bounds).

        Parameters
        ----------
        model : UncertaintyModel
            Bounds.
        n : int
            Draws.
        seed : int
            Seed.

        Returns
        -------
        numpy.ndarray
            (n, k) theta.
        """
        rng = np.random.default_rng(seed)
        z = rng.multivariate_normal(self.z, self.covariance, size=int(n), method="eigh")
        return from_unconstrained(model, z)


def _hessian(f, x, h=1e-2):
    k = x.size
    H = np.zeros((k, k))
    f0 = f(x)
    for i in range(k):
        for j in range(i, k):
            ei, ej = np.eye(k)[i] * h, np.eye(k)[j] * h
            if i == j:
                H[i, i] = (f(x + ei) - 2 * f0 + f(x - ei)) / h ** 2
            else:
                H[i, j] = H[j, i] = (f(x + ei + ej) - f(x + ei - ej) - f(x - ei + ej) + f(x - ei - ej)) / (4 * h * h)
    return H


def fit_map(like: Likelihood, *, n_starts: int = 6, seed: int = 0, max_cov: float = 4.0) -> MapFit:
    """MAP of the hyperparameters and the Laplace approximation (module doc).

    Parameters
    ----------
    like : Likelihood
        The likelihood.
    n_starts : int
        Optimiser starts: the prior median and prior quantiles from a scrambled Sobol sequence.
    seed : int
        Seed of the starts.
    max_cov : float
        Cap of the Laplace variance per direction in z (a flat direction -- the campaign says nothing -- gets
        this variance, about the prior's spread in z).

    Returns
    -------
    MapFit
        The fit.
    """
    from scipy.stats import qmc
    model = like.model
    count = [0]

    def neg(z):
        count[0] += 1
        v = like.log_density_z(z)
        return 1e30 if not np.isfinite(v) else -v
    starts = [to_unconstrained(model, model.prior_median())]
    if n_starts > 1:
        m = max(1, n_starts - 1)
        u = qmc.Sobol(len(model.hyper), scramble=True, seed=seed).random_base2(int(math.ceil(math.log2(m))))[:m]
        starts += [to_unconstrained(model, t) for t in model.prior_sample(0.1 + 0.8 * u)]
    best = None
    for z0 in starts:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            r = optimize.minimize(neg, z0, method="Powell", options={"maxiter": 4000, "xtol": 1e-3, "ftol": 1e-6})
        if best is None or r.fun < best.fun:
            best = r
    z = np.clip(best.x, -12, 12)
    H = _hessian(lambda x: -neg(x), z)
    vals, vecs = np.linalg.eigh(-0.5 * (H + H.T))
    var = np.where(vals > 1.0 / max_cov, 1.0 / np.maximum(vals, 1e-12), max_cov)
    cov = (vecs * var) @ vecs.T
    return MapFit(from_unconstrained(model, z), z, cov, float(-best.fun), bool(best.success), count[0])


def laplace_draws(like: Likelihood, fit: MapFit, n: int = 2000, *, inflate: float = 2.0, seed: int = 0,
                  n_proposal: int | None = None) -> tuple[np.ndarray, float]:
    """Posterior draws from the Laplace approximation corrected by importance resampling.

    Proposal: a multivariate t (4 degrees of freedom) in z with the Laplace covariance times ``inflate``; each
    proposal draw is weighted by exact posterior / proposal density (the exact log posterior of
    :meth:`Likelihood.log_density_z`), and ``n`` draws are resampled with these weights (sampling importance
    resampling, Rubin 1988).  Where the Laplace approximation is good the weights are even; where it is not (a
    parameter the campaign does not constrain, whose posterior is the prior) the correction repairs it.

    Parameters
    ----------
    like : Likelihood
        The likelihood.
    fit : MapFit
        The MAP + Laplace fit.
    n : int
        Draws returned.
    inflate : float
        Covariance inflation of the proposal.
    seed : int
        Seed.
    n_proposal : int, optional
        Proposal draws (default 2 n).

    Returns
    -------
    tuple
        ((n, k) theta draws, Kish ESS of the importance weights).
    """
    from scipy import stats
    rng = np.random.default_rng(seed)
    k = fit.z.size
    m = int(n_proposal or 2 * n)
    cov = inflate * fit.covariance
    t = stats.multivariate_t(loc=fit.z, shape=cov, df=4, seed=rng)
    z = np.atleast_2d(t.rvs(size=m))
    lq = t.logpdf(z)
    lp = np.array([like.log_density_z(x) for x in z])
    lw = np.where(np.isfinite(lp), lp - lq, -np.inf)
    lw -= lw.max()
    w = np.exp(lw)
    w /= w.sum()
    ess = float(1.0 / np.sum(w * w))
    pick = rng.choice(m, size=int(n), p=w)
    del k
    return from_unconstrained(like.model, z[pick]), ess


# ------------------------------------------------------------------------------------------------ MCMC
@dataclass(frozen=True, eq=False)
class PosteriorSample:
    """An emcee posterior sample with its diagnostics.

    Attributes
    ----------
    theta : numpy.ndarray
        (n, k) draws after burn-in and thinning, walkers pooled.
    chains : numpy.ndarray
        (walkers, steps, k) the kept chain in theta.
    autocorrelation : numpy.ndarray
        (k,) integrated autocorrelation time [steps] per parameter (emcee).
    rhat : numpy.ndarray
        (k,) split R-hat (arviz, walkers as chains).
    ess : numpy.ndarray
        (k,) bulk effective sample size (arviz).
    acceptance : float
        Mean acceptance fraction.
    n_steps, burn : int
        Steps run and steps discarded.
    """

    theta: np.ndarray
    chains: np.ndarray
    autocorrelation: np.ndarray
    rhat: np.ndarray
    ess: np.ndarray
    acceptance: float
    n_steps: int
    burn: int


def sample_posterior(like: Likelihood, start: MapFit | None = None, *, n_walkers: int = 24, n_steps: int = 1500,
                     burn: int | None = None, seed: int = 0, moves: str = "de-snooker",
                     init: str = "laplace") -> PosteriorSample:
    """emcee ensemble sampling of the hyperparameter posterior, started around the MAP (module doc).

    The log density is evaluated for the whole ensemble at once (:meth:`Likelihood.log_density_z_many`, emcee's
    ``vectorize=True``).

    Parameters
    ----------
    like : Likelihood
        The likelihood.
    start : MapFit, optional
        Where to start (default :func:`fit_map`).
    n_walkers : int
        Walkers (>= 2 k + 2).
    n_steps : int
        Steps per walker.
    burn : int, optional
        Steps discarded (default a third).
    seed : int
        Seed.
    moves : str
        ``"de-snooker"`` (differential evolution 80 %, snooker 20 %; ter Braak and Vrugt 2008) or ``"stretch"``
        (emcee's default affine-invariant stretch move), see :data:`MOVES`.  On the model-generated campaign
        (260 events, 24 walkers x 1500 steps) the stretch move from the jittered MAP left the split R-hat at 1.13
        (bulk ESS 124), differential evolution from the Laplace draws gave 1.05 (ESS 499;
        ``benchmarks/convergence.py``).
    init : str
        ``"jitter"``: walkers at the MAP plus half its Laplace sd per coordinate; ``"laplace"``: walkers drawn
        from the importance-corrected Laplace approximation (:func:`laplace_draws`, close to the posterior, so
        the burn-in is short), de-duplicated by a 1e-3 sd jitter.

    Returns
    -------
    PosteriorSample
        Draws and diagnostics.
    """
    import emcee
    if moves not in MOVES:
        raise ModelError("moves", f"one of {MOVES}, got {moves!r}")
    if init not in ("jitter", "laplace"):
        raise ModelError("init", f"'jitter' or 'laplace', got {init!r}")
    model = like.model
    k = len(model.hyper)
    n_walkers = max(int(n_walkers), 2 * k + 2)
    start = fit_map(like, seed=seed) if start is None else start
    rng = np.random.default_rng(seed)
    sd = np.sqrt(np.clip(np.diag(start.covariance), 1e-4, 4.0))
    if init == "laplace":
        th, _ = laplace_draws(like, start, n_walkers, seed=seed, n_proposal=8 * n_walkers)
        p0 = to_unconstrained(model, th) + 1e-3 * sd * rng.standard_normal((n_walkers, k))
    else:
        p0 = start.z + 0.5 * sd * rng.standard_normal((n_walkers, k))
    mv = None if moves == "stretch" else [(emcee.moves.DEMove(), 0.8), (emcee.moves.DESnookerMove(), 0.2)]
    sampler = emcee.EnsembleSampler(n_walkers, k, like.log_density_z_many, vectorize=True, moves=mv)
    sampler.random_state = np.random.RandomState(seed).get_state()
    sampler.run_mcmc(p0, int(n_steps), progress=False)
    burn = int(n_steps) // 3 if burn is None else int(burn)
    chain_z = sampler.get_chain(discard=burn)                  # (steps, walkers, k)
    chains = from_unconstrained(model, np.swapaxes(chain_z, 0, 1))
    tau = np.asarray(sampler.get_autocorr_time(discard=burn, tol=0, quiet=True), float)
    rhat, ess = _arviz_diagnostics(chains, model.names)
    thin = max(1, int(np.nanmin(tau) // 2)) if np.isfinite(tau).any() else 1
    flat = chains[:, ::thin].reshape(-1, k)
    return PosteriorSample(flat, chains, tau, rhat, ess, float(np.mean(sampler.acceptance_fraction)),
                           int(n_steps), burn)


def _arviz_diagnostics(chains: np.ndarray, names) -> tuple[np.ndarray, np.ndarray]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import arviz as az
        data = az.from_dict(posterior={n: chains[:, :, j] for j, n in enumerate(names)})
        r = az.rhat(data)
        e = az.ess(data, method="bulk")
    return (np.array([float(r[n]) for n in names]), np.array([float(e[n]) for n in names]))


# ------------------------------------------------------------------------------------------------ tables
def class_matrix(pred: Predictive, classes, other: str = "other") -> np.ndarray:
    """Predictive probabilities collapsed to the scored classes (a mode not among them counts as ``other``).

    Parameters
    ----------
    pred : Predictive
        Predictive probabilities over the bank's modes.
    classes : sequence of str
        The scored classes (must contain ``other`` and ``stable``).
    other : str
        The class of modes never observed.

    Returns
    -------
    numpy.ndarray
        (E, len(classes)).
    """
    classes = list(classes)
    out = np.zeros((pred.probability.shape[0], len(classes)))
    for k, m in enumerate(pred.modes):
        out[:, classes.index(m) if m in classes else classes.index(other)] += pred.probability[:, k]
    return out


def posterior_predictive(bank: RunBank, model: UncertaintyModel, draws: np.ndarray,
                         given_squeal: bool = True) -> Predictive:
    """The predictive averaged over hyperparameter draws (probabilities, frequencies; ESS at the draws' median).

    Parameters
    ----------
    bank : RunBank
        The runs.
    model : UncertaintyModel
        The uncertainty model.
    draws : numpy.ndarray
        (n, k) hyperparameter draws.
    given_squeal : bool
        Condition on the event squealing (:func:`.runbank.predictive`).

    Returns
    -------
    Predictive
        ``probability`` the mean over draws; ``se`` the root of the mean sampling variance plus the variance over
        draws; ``ess`` the median over draws per event; ``theta`` the draws' median.
    """
    preds = [predictive(bank, model, t, given_squeal) for t in np.atleast_2d(draws)]
    P = np.mean([p.probability for p in preds], axis=0)
    var = np.mean([p.se ** 2 for p in preds], axis=0) + np.var([p.probability for p in preds], axis=0)
    ess = np.median([p.ess for p in preds], axis=0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        fw = np.mean([np.nan_to_num(p.mode_frequency) * p.probability for p in preds], axis=0)
        mf = np.where(P > 0, fw / np.where(P > 0, P, 1), np.nan)
    mf[:, -1] = np.nan
    return Predictive(bank.modes, P, np.sqrt(var), ess, mf, np.median(np.atleast_2d(draws), axis=0))


def shrink_to_campaign(pred: Predictive, pseudocount: float = 1.0, share=None) -> Predictive:
    """The Monte Carlo estimate of each event's mode probabilities, shrunk towards the campaign share.

    ``P'_im = (n_i P_im + a pi_m) / (n_i + a)`` with ``n_i`` the event's Kish ESS, ``a`` the pseudocount and
    ``pi_m`` the model's campaign share (default the mean of ``P_im`` over the events): the posterior mean of the
    event's mode probabilities under a Dirichlet prior of strength ``a`` centred on the campaign share, with the
    event's Kish ESS standing for its number of draws (Gelman et al., *Bayesian Data Analysis*, 3rd ed., Sec. 3.4);
    conditioned on a recorded squeal that is the ESS of the recorded outcome (:func:`.runbank.predictive`), so an
    event most of whose runs are stable or unassigned, resting on few recorded draws, is shrunk more.  A mode
    that no weighted sample of the event produces but other events' samples do gets a probability of order
    ``a pi_m / n_i`` instead of 0 -- the raw estimate's 0 is Monte Carlo error, not the model excluding the mode;
    a mode no sample of any event produces stays at 0.  The calibrated model's predictions use it with ``a = 1``
    (:data:`MC_PSEUDOCOUNT`); it uses no observed mode.

    Parameters
    ----------
    pred : Predictive
        Predictive probabilities (e.g. the held-out ones).
    pseudocount : float
        The Dirichlet prior's strength a (>= 0).
    share : array_like, optional
        (M,) the campaign share pi over ``pred.modes`` (default the mean of ``pred.probability`` over its events;
        the cross-validation passes each fold's share over all events at the fold's fit).

    Returns
    -------
    Predictive
        The shrunk probabilities (rows still sum to 1); ``se``, ``ess``, frequencies unchanged.
    """
    a = float(pseudocount)
    if not a >= 0:
        raise ModelError("pseudocount", f"must be >= 0, got {pseudocount!r}")
    pi = pred.probability.mean(axis=0) if share is None else np.asarray(share, float)
    if pi.shape != (pred.probability.shape[1],):
        raise ModelError("share", f"need {pred.probability.shape[1]} values (one per mode), got shape {pi.shape}")
    n = np.asarray(pred.ess, float)[:, None]
    P = (n * pred.probability + a * pi[None, :]) / (n + a)
    return Predictive(pred.modes, P, pred.se, pred.ess, pred.mode_frequency, pred.theta)


def posterior_table(model: UncertaintyModel, draws: np.ndarray, method: str) -> pd.DataFrame:
    """Per hyperparameter: prior, prior median and 95 % interval, posterior median and 95 % interval, moved or not.

    "moved": the posterior 95 % interval excludes the prior median, or is narrower than half the prior's 95 %
    interval.  "at_bound": the posterior median lies within 2 % of the declared range of a bound (the campaign
    pushes the parameter against its declared range).

    Parameters
    ----------
    model : UncertaintyModel
        Priors.
    draws : numpy.ndarray
        (n, k) posterior draws.
    method : str
        How the draws were made (written into the table: ``emcee`` or ``MAP + Laplace (approximation)``).

    Returns
    -------
    pandas.DataFrame
        One row per hyperparameter.
    """
    rows = []
    draws = np.atleast_2d(draws)
    for j, h in enumerate(model.hyper):
        p_lo, p_med, p_hi = (float(h.ppf(u)) for u in (0.025, 0.5, 0.975))
        q_lo, q_med, q_hi = np.percentile(draws[:, j], [2.5, 50, 97.5])
        moved = (p_med < q_lo or p_med > q_hi) or (q_hi - q_lo) < 0.5 * (p_hi - p_lo)
        span = h.high - h.low
        bound = "low" if q_med - h.low < 0.02 * span else ("high" if h.high - q_med < 0.02 * span else "")
        rows.append({"parameter": h.name, "prior": h.describe(), "prior_median": p_med, "prior_2.5%": p_lo,
                     "prior_97.5%": p_hi, "posterior_median": float(q_med), "posterior_2.5%": float(q_lo),
                     "posterior_97.5%": float(q_hi), "moved": bool(moved), "at_bound": bound, "method": method})
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------------------------------ CV
def cross_validate(bank: RunBank, model: UncertaintyModel, observed, folds, *, frequency=None,
                   frequency_sd=DEFAULT_FREQUENCY_SD, n_draws: int = 16, n_starts: int = 4,
                   seed: int = 0, pseudocount: float | None = None, fold_bank=None, reference=None
                   ) -> "CrossValidation":
    """Held-out predictive probabilities: MAP + Laplace on the training folds, predict the held-out fold.

    Parameters
    ----------
    bank : RunBank
        The runs of all events.
    model : UncertaintyModel
        The uncertainty model.
    observed : sequence of str
        Assigned mode per event.
    folds : array_like of int
        Fold id per event (e.g. ``scoring.stratified_folds``: the baselines' folds).
    frequency : array_like, optional
        Measured frequency [Hz] per event.
    frequency_sd : float or None
        sigma_f [Hz] of the frequency term (None: modes only).
    n_draws : int
        Draws of the importance-corrected Laplace approximation (:func:`laplace_draws`) averaged in each fold's
        posterior predictive (conditioned on a recorded event: squealing and, in an observation bank, assigned).
    n_starts : int
        Optimiser starts per fold.
    seed : int
        Seed.
    pseudocount : float or None
        Shrink each held-out fold's Monte Carlo estimates towards the fold fit's campaign share (its posterior
        predictive averaged over all events, which uses the training folds' modes only) with this Dirichlet
        strength (:func:`shrink_to_campaign`); None: the raw importance-sampling estimates.
    fold_bank : callable, optional
        ``fold_bank(train)`` -> ``(bank, observed)`` for the fold whose training events are the boolean mask
        ``train``: the same runs labelled by an assignment fitted to the training events only, and that
        assignment's mode of every event (None where it leaves an event unassigned: the event is left out of the
        fold's fit), so that no held-out frequency shapes the fold's fit or the labels of its own prediction;
        None: ``bank`` and ``observed`` for every fold.
    reference : array_like, optional
        Known hyperparameters (a model-generated campaign's truth): the model at them predicted fold by fold on
        the same banks as the held-out predictions (the same label space), shrunk the same way.

    Returns
    -------
    CrossValidation
        ``held_out`` (:class:`Predictive` of every event from the fold that held it out), ``fits`` (per fold),
        ``raw`` (the same predictions before the shrinkage, identical without ``pseudocount``) and ``reference``
        ((E, M) probabilities at ``reference``, or None).
    """
    folds = np.asarray(folds)
    obs = np.asarray(observed, dtype=object)
    E, M = bank.code.shape[0], len(bank.modes)
    P, se, ess, mf = np.zeros((E, M)), np.zeros((E, M)), np.zeros(E), np.full((E, M), np.nan)
    raw = np.zeros((E, M))
    ref_p = None if reference is None else np.zeros((E, M))
    fits = []
    f = None if frequency is None else np.asarray(frequency, float)
    base = bank
    for k in np.unique(folds):
        test, train = folds == k, folds != k
        bank, fobs = (base, obs) if fold_bank is None else fold_bank(train)
        if bank.modes != base.modes:
            raise ModelError("fold_bank", f"fold {k}: modes {bank.modes} differ from the bank's {base.modes}")
        fobs = np.asarray(fobs, dtype=object)
        fit_rows = np.flatnonzero(train & np.array([o is not None for o in fobs]))
        like = Likelihood(bank.subset(fit_rows), model, tuple(fobs[fit_rows]),
                          None if f is None else f[fit_rows], frequency_sd)
        fit = fit_map(like, n_starts=n_starts, seed=seed + int(k))
        fits.append(fit)
        draws, _ = laplace_draws(like, fit, n_draws, seed=seed + int(k))
        if reference is not None:
            ref = predictive(bank, model, np.asarray(reference, float), given_squeal=True)
            ref_p[test] = (ref if pseudocount is None else shrink_to_campaign(ref, pseudocount)).probability[test]
        if pseudocount is None:
            pp = posterior_predictive(bank.subset(np.flatnonzero(test)), model, draws)
            raw[test] = pp.probability
        else:
            every = posterior_predictive(bank, model, draws)
            pp = shrink_to_campaign(every, pseudocount).subset(np.flatnonzero(test))
            raw[test] = every.probability[test]
        P[test], se[test], ess[test], mf[test] = pp.probability, pp.se, pp.ess, pp.mode_frequency
    theta = np.median([f_.theta for f_ in fits], axis=0)
    return CrossValidation(Predictive(base.modes, P, se, ess, mf, theta), fits,
                           Predictive(base.modes, raw, se, ess, mf, theta), ref_p)


@dataclass(frozen=True, eq=False)
class CrossValidation:
    """The result of :func:`cross_validate` (its Returns)."""

    held_out: Predictive
    fits: list
    raw: Predictive
    reference: np.ndarray | None = None


# ------------------------------------------------------------------------------------------------ Sobol indices
def sobol_indices(bank: RunBank, model: UncertaintyModel, theta, modes, *, n_rows: int = 8192,
                  seed: int = 0) -> pd.DataFrame:
    """First-order Sobol indices of the dominant-mode indicators to each input (module doc).

    Parameters
    ----------
    bank : RunBank
        The runs.
    model : UncertaintyModel
        The uncertainty model.
    theta : array_like
        Hyperparameters at which the inputs are distributed (the calibrated values).
    modes : sequence of str
        Modes whose indicator is analysed (others are skipped when never dominant).
    n_rows : int
        Rows resampled with the importance weights (and a creepage drawn per row from the log-normal).
    seed : int
        Seed.

    Returns
    -------
    pandas.DataFrame
        ``mode, input, S1, S1_conf, share`` (share: the mode's probability in the resample).
    """
    from SALib.analyze import rbd_fast
    theta = np.asarray(theta, float)
    rng = np.random.default_rng(seed)
    lw = log_weights(bank, model, theta)
    lw -= lw.max(axis=1, keepdims=True)
    w = np.exp(lw)
    w /= w.sum(axis=1, keepdims=True)
    E, S, C = bank.code.shape
    flat = (w / E).reshape(-1)
    pick = rng.choice(E * S, size=int(n_rows), p=flat / flat.sum())
    qc = model.creepage_weights(theta)
    cidx = rng.choice(C, size=int(n_rows), p=qc / qc.sum())
    ei, si = np.divmod(pick, S)
    from ..wheel_model import sweep_modes
    labels = list(sweep_modes("measured").labels)
    X = {"diameter": bank.diameter[ei], "wheel_load": bank.wheel_load[ei], "creepage": bank.creepage[cidx]}
    for k in ("kh_exponent", "kh_scatter", "mu0", "contact_offset", "mode_0C_mass", "unobserved", "k_s", "speed"):
        X[k] = bank.inputs[k][ei, si]
    for lab in ("(2,C)", "(6,R)", "(7,R)", "(6,R)#2"):
        if lab in labels and bank.inputs["frequency"].shape[2] == len(labels):
            X[f"frequency {lab}"] = bank.inputs["frequency"][ei, si, labels.index(lab)]
    names = list(X)
    A = np.column_stack([X[n] for n in names]) + 1e-12 * rng.standard_normal((int(n_rows), len(names)))
    problem = {"num_vars": len(names), "names": names,
               "bounds": [[float(A[:, j].min()), float(A[:, j].max()) + 1e-9] for j in range(len(names))]}
    code = bank.code[ei, si, cidx]
    rows = []
    for m in modes:
        if m not in bank.modes:
            continue
        y = (code == bank.modes.index(m)).astype(float)
        if y.std() == 0:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = rbd_fast.analyze(problem, A, y, seed=seed)
        for j, n in enumerate(names):
            rows.append({"mode": m, "input": n, "S1": float(r["S1"][j]), "S1_conf": float(r["S1_conf"][j]),
                         "share": float(y.mean())})
    return pd.DataFrame(rows, columns=["mode", "input", "S1", "S1_conf", "share"])
