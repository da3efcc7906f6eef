"""A targeted second proposal for the run bank, combined with the broad one by the balance heuristic.

The run bank (:mod:`.runbank`) draws every event's calibrated inputs from the uncertainty model's BROAD proposal
q1, so at a calibrated theta only a few of its samples carry weight (Kish ESS of a few out of 64).  After a first
calibration the posterior says where the inputs are: :class:`TargetedProposal` is, per calibrated input, the
posterior-predictive density of that input,

    t_k(x) = (1 / J) sum_j p_k(x | theta_j)            (theta_j: J posterior draws),

the product over the inputs (independent given theta in the target, so the product of the marginal mixtures is a
proposal whose density is known exactly).  A second bank of n2 samples per event is drawn from t (scrambled Sobol
points through t's inverse CDF; :func:`targeted_inputs`) and run once (:func:`.runbank.build_run_bank` with
``inputs=``).

:func:`combine_banks` pools the n1 broad and n2 targeted samples of each event and gives every sample, whichever
proposal drew it, the density of the deterministic mixture

    q_mix(x) = (n1 q1(x) + n2 t(x)) / (n1 + n2)

(the balance heuristic of multiple importance sampling: Veach and Guibas 1995; Owen and Zhou 2000, "Safe and
effective importance sampling", JASA 95: the estimator with weights p / q_mix over both samples is unbiased, and
because ``q_mix >= n1 / (n1 + n2) q1`` its weights are at most ``(n1 + n2) / n1`` times the broad bank's: the broad
bank is the defensive component, so a posterior that was wrong about the inputs costs at most that factor).  The
combined bank stores ``log q_mix`` per sample (``RunBank.log_proposal``) and is reweighted for any theta like the
first (:func:`.runbank.predictive`, :class:`.calibration.Likelihood`).

The creepage is quadrature on the same grid in both banks and the fixed inputs come from their declared
distributions in both, so neither enters the weights.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from .runbank import RunBank, build_run_bank, draw_inputs
from .uncertainty import CALIBRATED, UncertaintyModel

__all__ = ["TargetedProposal", "targeted_proposal", "targeted_inputs", "combine_banks", "build_targeted_bank",
           "PROPOSAL_GRID"]

#: Points of the grid on which a continuous targeted input's CDF is inverted.
PROPOSAL_GRID = 4097
#: The targeted Bernoulli probability of the unobserved modes is kept inside [P_MIN, 1 - P_MIN].
P_MIN = 0.02


def _bounds(model: UncertaintyModel, name: str) -> tuple[float, float]:
    e = model.inputs[name]
    return float(e["low"]), float(e["high"])


@dataclass(frozen=True, eq=False)
class TargetedProposal:
    """The posterior-predictive proposal of the calibrated per-event inputs (module doc).

    Attributes
    ----------
    model : UncertaintyModel
        The uncertainty model (target densities, bounds).
    draws : numpy.ndarray
        (J, k) posterior draws of the hyperparameters it averages over.
    p_unobserved : float
        Probability that a sample has the unobserved FE modes in (the draws' mean, kept in [0.02, 0.98]).
    """

    model: UncertaintyModel
    draws: np.ndarray
    p_unobserved: float

    def logpdf(self, name: str, x) -> np.ndarray:
        """Log density of a calibrated input under the proposal.

        Parameters
        ----------
        name : str
            A key of :data:`~.uncertainty.CALIBRATED`.
        x : array_like
            Values (0/1 for ``unobserved``).

        Returns
        -------
        numpy.ndarray
            Log densities (log probabilities for ``unobserved``), the shape of ``x``.
        """
        x = np.asarray(x, float)
        if name == "unobserved":
            p = self.p_unobserved
            return np.where(x > 0.5, math.log(p), math.log(1.0 - p))
        j = self.model.index(CALIBRATED[name])
        lp = np.stack([self.model.input_logpdf(name, x, float(t)) for t in self.draws[:, j]])
        m = np.max(lp, axis=0)
        with np.errstate(invalid="ignore"):
            out = m + np.log(np.mean(np.exp(lp - np.where(np.isfinite(m), m, 0.0)), axis=0))
        return np.where(np.isfinite(m), out, -np.inf)

    def joint_logpdf(self, inputs: dict) -> np.ndarray:
        """Log density of the calibrated inputs of every sample (the product over the inputs).

        Parameters
        ----------
        inputs : dict
            ``{input: (E, S)}`` with every key of :data:`~.uncertainty.CALIBRATED`.

        Returns
        -------
        numpy.ndarray
            (E, S) log densities.
        """
        return sum(self.logpdf(n, inputs[n]) for n in CALIBRATED)

    def ppf(self, name: str, u) -> np.ndarray:
        """Map uniforms to a calibrated input under the proposal (inverse CDF on a fine grid).

        Parameters
        ----------
        name : str
            A key of :data:`~.uncertainty.CALIBRATED`.
        u : array_like
            Probabilities in (0, 1).

        Returns
        -------
        numpy.ndarray
            Values inside the input's bounds.
        """
        u = np.asarray(u, float)
        if name == "unobserved":
            return (u < self.p_unobserved).astype(float)
        lo, hi = _bounds(self.model, name)
        g = np.linspace(lo, hi, PROPOSAL_GRID)
        pdf = np.exp(self.logpdf(name, g))
        cdf = np.concatenate([[0.0], np.cumsum(0.5 * (pdf[1:] + pdf[:-1]) * np.diff(g))])
        cdf /= cdf[-1]
        return np.interp(u, cdf, g)


def targeted_proposal(model: UncertaintyModel, draws, n_max: int = 64, seed: int = 0) -> TargetedProposal:
    """The posterior-predictive proposal from posterior draws (module doc).

    Parameters
    ----------
    model : UncertaintyModel
        The uncertainty model.
    draws : array_like
        (n, k) posterior draws of the hyperparameters.
    n_max : int
        At most this many draws (a seeded subset) enter the mixture.
    seed : int
        Seed of the subset.

    Returns
    -------
    TargetedProposal
    """
    d = np.atleast_2d(np.asarray(draws, float))
    if d.shape[1] != len(model.hyper) or not np.isfinite(d).all():
        raise ModelError("draws", f"finite (n, {len(model.hyper)}) posterior draws expected, got {d.shape}")
    if d.shape[0] > n_max:
        d = d[np.random.default_rng(seed).choice(d.shape[0], size=int(n_max), replace=False)]
    p = float(np.clip(np.mean(d[:, model.index(CALIBRATED["unobserved"])]), P_MIN, 1.0 - P_MIN))
    return TargetedProposal(model, d, p)


def targeted_inputs(proposal: TargetedProposal, n_events: int, n_samples: int, measured,
                    seed: int = 1) -> tuple[dict, np.ndarray]:
    """Input samples of a targeted bank and their log proposal density.

    The fixed inputs come from :func:`.runbank.draw_inputs` (their declared distributions, Sobol points of
    ``seed``); the calibrated ones from the targeted proposal through an independent scrambled Sobol sequence per
    event.

    Parameters
    ----------
    proposal : TargetedProposal
        The targeted proposal.
    n_events, n_samples : int
        Events E and samples per event S.
    measured : array_like of bool
        Per mode: measured (Table 2) frequency or the FE's.
    seed : int
        Seed (use one the broad bank does not).

    Returns
    -------
    tuple
        (inputs ``{input: (E, S[, M])}``, (E, S) log density of the calibrated inputs under the proposal).
    """
    from scipy.stats import qmc
    inputs = draw_inputs(proposal.model, n_events, n_samples, measured, seed)
    names = tuple(CALIBRATED)
    U = np.empty((n_events, n_samples, len(names)))
    k = int(round(math.log2(n_samples)))
    for i in range(n_events):
        sob = qmc.Sobol(len(names), scramble=True, seed=np.random.default_rng([int(seed), i, 7919]))
        U[i] = sob.random_base2(k) if 2 ** k == n_samples else sob.random(n_samples)
    U = np.clip(U, 1e-12, 1 - 1e-12)
    for j, name in enumerate(names):
        inputs[name] = proposal.ppf(name, U[..., j])
    return inputs, proposal.joint_logpdf(inputs)


def _broad_logpdf(model: UncertaintyModel, inputs: dict) -> np.ndarray:
    return sum(model.proposal_logpdf(n, inputs[n]) for n in CALIBRATED)


def combine_banks(broad: RunBank, targeted: RunBank, model: UncertaintyModel,
                  proposal: TargetedProposal) -> RunBank:
    """Pool a broad and a targeted bank of the same events with balance-heuristic densities (module doc).

    Parameters
    ----------
    broad : RunBank
        The first bank (drawn from the broad proposal, ``log_proposal`` None).
    targeted : RunBank
        The second bank of the same events (drawn from ``proposal``).
    model : UncertaintyModel
        The uncertainty model (the broad proposal's density).
    proposal : TargetedProposal
        The targeted proposal.

    Returns
    -------
    RunBank
        S1 + S2 samples per event; ``log_proposal`` = log of the deterministic mixture density of every sample.
    """
    if broad.log_proposal is not None:
        raise ModelError("broad", "the first bank must be drawn from the broad proposal")
    if not (np.array_equal(broad.events, targeted.events) and np.allclose(broad.creepage, targeted.creepage)):
        raise ModelError("targeted", "the banks must hold the same events on the same creepage grid")
    n1, n2 = broad.n_samples, targeted.n_samples
    inputs = {k: np.concatenate([broad.inputs[k], targeted.inputs[k]], axis=1) for k in broad.inputs}
    l1 = _broad_logpdf(model, inputs)
    l2 = proposal.joint_logpdf(inputs)
    log_mix = np.logaddexp(math.log(n1) + l1, math.log(n2) + l2) - math.log(n1 + n2)
    from ..labels import STABLE
    modes = tuple(sorted((set(broad.modes) | set(targeted.modes)) - {STABLE})) + (STABLE,)
    remap = lambda b: np.array([modes.index(m) for m in b.modes], np.int16)[b.code]  # noqa: E731
    code = np.concatenate([remap(broad), remap(targeted)], axis=1)
    freq = np.concatenate([broad.frequency, targeted.frequency], axis=1)
    return RunBank(broad.events, broad.diameter, broad.wheel_load, broad.speed, modes, code, freq, inputs,
                   broad.creepage, broad.elapsed_s + targeted.elapsed_s, targeted.cache_file, log_mix)


def build_targeted_bank(events, model: UncertaintyModel, broad: RunBank, draws, *, n_samples: int | None = None,
                        seed: int = 1, scheduler="threads", cache: bool = True) -> tuple[RunBank, TargetedProposal]:
    """Run the second, targeted bank and combine it with the first (module doc).

    Parameters
    ----------
    events : xarray.Dataset
        The bank's events (as given to :func:`.runbank.build_run_bank`).
    model : UncertaintyModel
        The uncertainty model.
    broad : RunBank
        The first (broad) bank of these events.
    draws : array_like
        (n, k) posterior draws of the first calibration.
    n_samples : int, optional
        Targeted samples per event (default the broad bank's).
    seed : int
        Seed of the targeted Sobol points (must differ from the broad bank's).
    scheduler : str or distributed.Client
        Dask scheduler.
    cache : bool
        Use the disk cache.

    Returns
    -------
    tuple
        (the combined :class:`RunBank`, the :class:`TargetedProposal`).
    """
    from .. import paper
    from ..wheel_model import sweep_modes
    n = broad.n_samples if n_samples is None else int(n_samples)
    prop = targeted_proposal(model, draws, seed=seed)
    table2 = {str(x) for x in paper.modal_test()["mode"].values}
    measured = np.array([lab in table2 for lab in sweep_modes("measured").labels])
    inputs, lq = targeted_inputs(prop, broad.code.shape[0], n, measured, seed=seed + 7)
    second = build_run_bank(events, model, n_samples=n, seed=seed, scheduler=scheduler, cache=cache, inputs=inputs,
                            log_proposal=lq)
    return combine_banks(broad, second, model, prop), prop
