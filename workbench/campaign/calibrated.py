"""The calibrated model of a campaign: the calibration step of ``workbench validate`` and ``workbench calibrate``.

:func:`calibrate_step` takes the selected and assigned events (steps 1-2 of :mod:`.validate`) and

1. builds the run bank of the modelled, assigned events (:mod:`.runbank`: the squeal model once per event and
   input sample of the uncertainty model's proposal, cached on disk) and, given the campaign's mode assignment,
   gives every run the probabilities of the labels its squeal would be recorded with (:func:`.runbank.observation_bank`:
   the observation model, the recorded frequency scattered by the campaign's own bound of its measurement scatter,
   :func:`.assignment.recording_scatter`), refitted without the held-out events in each
   fold, so that the model is fitted and scored in the label space of the campaign;
2. fits the hyperparameters to the assigned modes and frequencies (:mod:`.calibration`: MAP + Laplace, then emcee
   unless ``mcmc=False``) and tabulates the posterior per parameter;
3. cross-validates: K-fold held-out posterior-predictive probabilities on the baselines' folds (each Monte Carlo
   estimate shrunk towards the fold fit's campaign share with one Dirichlet pseudo-draw,
   :func:`.calibration.shrink_to_campaign`, so that a mode none of an event's ~10 effective samples produces is not
   scored as excluded; the raw estimates' log-loss is stated in the notes), scored with
   ``scoring.score_all`` against the majority and logistic baselines and the forward model of today (a comparison
   row ``forward``), with the same paired bootstrap intervals;
4. says per observed mode what the calibrated model cannot explain (events whose held-out probability of their
   mode is 0 -- no sample of the bank gives it -- or below 5 %), and for a mode that no sample ever makes dominant,
   how far its modal mass at the contact would have to go down for it to dominate (:func:`mass_needed`);
5. runs the paper's hypotheses (:mod:`.hypotheses`) on the held-out probabilities and the first-order Sobol
   indices of the dominant mode (:func:`.calibration.sobol_indices`).

The result (:class:`CalibrationResult`) is written by :func:`write_calibration` (``posterior.csv``,
``predictive.csv``, ``scores.csv``, ``diagnostics.csv``, ``cannot_explain.csv``, ``hypotheses.csv``,
``sobol.csv``, ``summary.md`` and the figures of :mod:`.calibration_figures`).
"""
from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

from ..errors import ModelError
from ..labels import STABLE
from .calibration import (
    DEFAULT_FREQUENCY_SD,
    MC_PSEUDOCOUNT,
    Likelihood,
    MapFit,
    PosteriorSample,
    class_matrix,
    cross_validate,
    fit_map,
    laplace_draws,
    posterior_predictive,
    posterior_table,
    sample_posterior,
    shrink_to_campaign,
    sobol_indices,
)
from .runbank import Predictive, RunBank, build_run_bank, observation_bank
from .scoring import ScoreReport, ScoringWarning, score_all, stratified_folds
from .summary import score_of
from .uncertainty import UncertaintyModel, load_uncertainty

__all__ = ["CalibrationResult", "calibrate_step", "write_calibration", "calibration_headline", "mass_needed",
           "calibration_summary", "OTHER"]

OTHER = "other"


@dataclass(frozen=True, eq=False)
class CalibrationResult:
    """Everything :func:`calibrate_step` computed.

    Attributes
    ----------
    model : UncertaintyModel
        The uncertainty model.
    bank : RunBank
        The runs of the calibrated events.
    observed : tuple of str
        Assigned mode per bank event.
    classes : tuple of str
        Scored classes (observed modes, ``other``, ``stable``).
    fit : MapFit
        MAP + Laplace on all events.
    posterior : PosteriorSample or None
        emcee sample (None with ``mcmc=False``).
    method : str
        How the posterior table was made.
    table : pandas.DataFrame
        The posterior table (:func:`.calibration.posterior_table`).
    fitted : Predictive
        Posterior predictive of every event (in-sample).
    held_out : Predictive
        Cross-validated (held-out) predictive of every event.
    folds : numpy.ndarray
        Fold per event.
    report : ScoreReport or None
        Held-out scores: ``model`` = calibrated (held-out), baselines, ``forward`` if given.
    cannot_explain : pandas.DataFrame
        Per observed mode: events, held-out mean probability of the mode, events at P = 0 and below 5 %, the
        largest probability any event gets, and the modal-mass factor needed (:func:`mass_needed`).
    hypotheses : pandas.DataFrame
        The paper's hypotheses with the held-out probabilities.
    load_bins : pandas.DataFrame
        Hypothesis (c)'s load bins.
    sobol : pandas.DataFrame
        First-order Sobol indices.
    timings : Mapping
        Seconds per stage.
    warnings, notes : tuple of str
        For the report.
    draws : numpy.ndarray
        (n, k) posterior draws of the table (emcee, or the importance-corrected Laplace approximation).
    ess_broad, ess_final : numpy.ndarray or None
        (E,) Kish ESS per event at the calibrated theta on the broad bank alone and on the bank the results come
        from (the combined bank with ``targeted=True``, else the broad bank again).
    """

    model: UncertaintyModel
    bank: RunBank
    observed: tuple
    classes: tuple
    fit: MapFit
    posterior: PosteriorSample | None
    method: str
    table: pd.DataFrame
    fitted: Predictive
    held_out: Predictive
    folds: np.ndarray
    report: ScoreReport | None
    cannot_explain: pd.DataFrame
    hypotheses: pd.DataFrame
    load_bins: pd.DataFrame
    sobol: pd.DataFrame
    timings: Mapping
    warnings: tuple = ()
    notes: tuple = ()
    draws: np.ndarray = None
    ess_broad: np.ndarray = None
    ess_final: np.ndarray = None

    @property
    def theta(self) -> np.ndarray:
        """The posterior median of every hyperparameter."""
        return np.median(self.draws, axis=0)


def mass_needed(bank: RunBank, mode: str, events: np.ndarray, factors=(1.0, 0.5, 0.25, 0.1, 0.05),
                n_samples: int = 8) -> float:
    """The smallest reduction of a mode's modal mass at the contact at which it dominates some of its events.

    Re-runs the squeal model for up to 20 events (first ``n_samples`` input samples each) with the mode's modal
    mass divided by ``1 / factor`` (its residue psi psi / m multiplied by ``1 / factor``) and returns the largest
    factor at which the mode dominates at least one (event, sample, creepage) -- NaN if none of the factors does.

    Parameters
    ----------
    bank : RunBank
        The runs (their inputs are reused).
    mode : str
        Mode label.
    events : numpy.ndarray
        Indices of the bank's events observed as that mode.
    factors : sequence of float
        Modal-mass factors [1], descending.
    n_samples : int
        Input samples per event.

    Returns
    -------
    float
        The factor (1: already dominant somewhere; NaN: not even at the smallest factor).
    """
    from ..labels import base_mode
    from ..squeal.batch import ChartBatch, batch_charts
    from .runbank import bank_batch
    ev = np.asarray(events, int)[:20]
    if not ev.size:
        return float("nan")
    sub = bank.subset(ev)
    inputs = {k: v[:, :n_samples] for k, v in sub.inputs.items()}
    batch = bank_batch(sub.diameter, sub.wheel_load, sub.speed, inputs)
    if mode not in batch.labels:
        return float("nan")
    k = batch.labels.index(mode)
    for f in factors:
        mass = batch.modal_mass.copy()
        mass[:, k] *= f
        active = batch.active.copy()
        active[:, k] = True
        b = ChartBatch(labels=batch.labels, n=batch.n, frequency=batch.frequency, damping_ratio=batch.damping_ratio,
                       modal_mass=mass, psi=batch.psi, speed=batch.speed, radius=batch.radius, contact=batch.contact,
                       creep=batch.creep, track=batch.track, active=active)
        ch = batch_charts(b, bank.creepage)
        labs = np.vectorize(base_mode, otypes=[object])(ch["dominant_squeal_mode"].values.astype(str))
        if (labs == mode).any():
            return float(f)
    return float("nan")


def _recording_sd(assignment, recording_sd) -> float:
    """The observation model's recorded-frequency scatter [Hz]: the given one (checked by calibrate_step), else
    the assignment's bound."""
    from .assignment import recording_scatter
    return recording_scatter(assignment) if recording_sd is None else recording_sd


def relabel_summary(bank: RunBank, seen: RunBank, frequency_sd: float = 0.0, top: int = 4) -> str:
    """One sentence: how many squealing runs' most probable label differs from the model's mode, and the main flows.

    Parameters
    ----------
    bank : RunBank
        The runs with the model's mode labels.
    seen : RunBank
        The same runs labelled by the assignment (:func:`.runbank.observation_bank`).
    frequency_sd : float
        The recorded-frequency scatter [Hz] it used.
    top : int
        Flows named.

    Returns
    -------
    str
    """
    from ..labels import base_mode
    squeal = bank.code != bank.modes.index(STABLE)
    model = np.array([base_mode(m) for m in bank.modes], dtype=object)[bank.code[squeal]]
    label = np.array(seen.modes, dtype=object)[seen.code[squeal]]
    moved = model != label
    flows = pd.Series([f"{a} -> {b}" for a, b in zip(model[moved], label[moved])]).value_counts()
    named = "; ".join(f"{k} {v / max(squeal.sum(), 1):.1%}" for k, v in flows.head(top).items())
    return (f"observation model: each run's squeal gets the labels the campaign's mode assignment would give it "
            f"when recorded with {frequency_sd:.3g} Hz of frequency scatter (scores in the assignment's label "
            f"space); the most probable label differs from the model's mode in {moved.mean() if moved.size else 0:.1%} "
            f"of the {int(squeal.sum())} squealing (event, sample, creepage) cells of the bank (unweighted)"
            + (f" ({named})" if named else ""))


def _cannot_explain(bank, observed, held, classes, what_if: bool) -> pd.DataFrame:
    obs = np.asarray(observed, dtype=object)
    rows = []
    for m in [c for c in classes if c not in (OTHER, STABLE)]:
        sel = obs == m
        if not sel.any():
            continue
        p = held[sel, list(classes).index(m)]
        # "produced": some run of these events has the mode as the model's own dominant mode (the what-if reruns
        # compare the model's labels too); the held-out probabilities are in the label space scored
        produced = m in bank.modes and bool((bank.code[sel] == bank.modes.index(m)).any())
        mass_mean = np.nan
        factor = np.nan
        if not produced and what_if:
            factor = mass_needed(bank, m, np.flatnonzero(sel))
        from ..wheel_model import sweep_modes
        sm = sweep_modes("measured")
        if m in sm.labels:
            at = sm.at(bank.diameter[sel])
            k = sm.labels.index(m)
            mass_mean = float(np.mean(at["modal_mass"][:, k] / np.max(np.abs(at["psi"][:, k]), axis=1) ** 2))
        rows.append({"mode": m, "events": int(sel.sum()), "mean_p_held_out": float(p.mean()),
                     "events_p0": int((p <= 0).sum()), "events_p_below_5pct": int((p < 0.05).sum()),
                     "max_p_held_out": float(p.max()), "produced_by_any_sample": bool(produced),
                     "effective_mass [kg]": mass_mean, "mass_factor_needed": factor,
                     "mass_needed [kg]": mass_mean * factor if np.isfinite(factor) else np.nan})
    return pd.DataFrame(rows)


def calibrate_step(events, observed, frequency=None, *, model: UncertaintyModel | str | None = None,
                   forward: np.ndarray | None = None, classes=None, covariates: pd.DataFrame | None = None,
                   n_samples: int = 64, seed: int = 0, scheduler="threads", mcmc: bool = True,
                   n_walkers: int = 24, n_steps: int | None = None, n_splits: int = 5, n_boot: int = 1000,
                   n_permutations: int = 999, frequency_sd: float | None = DEFAULT_FREQUENCY_SD,
                   cache: bool = True, what_if: bool = True, sobol_rows: int = 8192,
                   reference_theta=None, moves: str = "de-snooker", init: str = "laplace",
                   targeted: bool = False, n_targeted: int | None = None,
                   assignment=None, pseudocount: float | None = MC_PSEUDOCOUNT,
                   reassign=None, recording_sd: float | None = None) -> CalibrationResult:
    """Calibrate the uncertainty model to a campaign and score it on held-out events (module doc).

    Parameters
    ----------
    events : xarray.Dataset
        The events to calibrate on (modelled and assigned), over ``event``: ``diameter`` [m], ``wheel_load`` [N],
        optionally ``speed`` [m/s].
    observed : sequence of str
        Assigned mode per event.
    frequency : array_like, optional
        Measured frequency [Hz] per event (the frequency term of the likelihood).
    model : UncertaintyModel, str, pathlib.Path or None
        The uncertainty model or its TOML file (default the shipped one).
    forward : numpy.ndarray, optional
        (E, len(classes)) class probabilities of the forward model, scored as the comparison row ``forward``.
    classes : sequence of str, optional
        Scored classes (default: observed modes by frequency, ``other``, ``stable``).
    covariates : pandas.DataFrame, optional
        Logistic-baseline covariates (default diameter [m] and wheel load [N]).
    n_samples : int
        Input samples per event.
    seed : int
        Seed of the Sobol points, the folds, the fits and the bootstrap.
    scheduler : str or distributed.Client
        Dask scheduler of the run bank.
    mcmc : bool
        Run emcee after the MAP + Laplace fit.
    n_walkers, n_steps : int or None
        emcee walkers and steps (default 1500, 3000 with ``targeted``: with differential-evolution moves the split
        R-hat of the model-generated campaign was 1.05 at 1500 steps on the broad bank, 1.21 at 1500 and 1.03 at
        3000 on the combined bank; the first third is burn-in).
    n_splits : int
        Cross-validation folds.
    n_boot, n_permutations : int
        Bootstrap replicates and permutations of the scores.
    frequency_sd : float or None
        sigma_f [Hz] of the frequency term (None: modes only).
    cache : bool
        Use the run bank's disk cache.
    what_if : bool
        Compute the modal-mass factor needed for modes no sample produces (:func:`mass_needed`).
    sobol_rows : int
        Resampled rows of the Sobol indices.
    reference_theta : array_like, optional
        Known hyperparameters (a model-generated campaign's truth): the model at them is scored as the comparison
        row ``true hyperparameters``.
    moves, init : str
        emcee's moves and walker initialisation (:func:`.calibration.sample_posterior`).
    targeted : bool
        After a first fit on the broad bank (MAP + importance-corrected Laplace draws), run a second bank of
        ``n_targeted`` samples per event from the posterior-predictive proposal and do everything else on the
        combined bank (balance heuristic, :mod:`.proposal`); it costs a second run bank.
    n_targeted : int, optional
        Samples per event of the targeted bank (default ``n_samples``).
    assignment : ModeAssignment, optional
        The campaign's mode assignment that made ``observed``.  Given, every run of the bank gets the probabilities
        of the labels it would be recorded with (:func:`.runbank.observation_bank`: the observation model, with
        ``recording_sd``), so that the fit, the held-out predictions and the scores compare the model and the
        campaign in the assignment's label space;
        None: the model's own mode labels (right when ``observed`` are true modes, e.g. of a model-generated
        campaign).
    pseudocount : float or None
        Dirichlet strength of the Monte Carlo shrinkage of every prediction of the calibrated model (held-out,
        fitted, at ``reference_theta``; :func:`.calibration.shrink_to_campaign`, default 1): an event's mode that
        none of its weighted samples produces but other events' samples do gets a small probability instead of the
        raw estimate's Monte Carlo 0.  None: the raw importance-sampling estimates.
    recording_sd : float, optional
        sd [Hz] of a recorded squeal frequency about the run's: the observation model's label probabilities
        (:func:`.runbank.observation_bank`).  Default: the campaign's own bound, the pooled fitted sd of the lines
        the events are assigned to (:func:`.assignment.recording_scatter`), of the full assignment for the fit and of
        each fold's refit in the cross-validation.  The likelihood's sigma_f (``frequency_sd``) is the model's
        frequency misfit and does not enter the labels (docs/architecture.md, pitfalls).
    reassign : callable, optional
        With ``assignment``: ``reassign(event_ids)`` -> the assignment refitted without those events (the held-out
        fold).  Each fold of the cross-validation then labels the runs by the assignment of its training events, so
        that a held-out event's own frequency does not place the line its prediction is labelled by (it matters for
        modes with one or two events).  None: the full campaign's assignment in every fold.

    Returns
    -------
    CalibrationResult
        The calibration.
    """
    t = {}
    t0 = time.perf_counter()
    um = model if isinstance(model, UncertaintyModel) else load_uncertainty(model)
    obs = tuple(str(x) for x in observed)
    if len(obs) != int(events.sizes["event"]):
        raise ModelError("observed", "one assigned mode per event")
    if len(obs) < 2 * n_splits:
        raise ModelError("events", f"need at least {2 * n_splits} assigned events for {n_splits}-fold "
                                   f"cross-validation, got {len(obs)}")
    if classes is None:
        counts = pd.Series(obs).value_counts()
        classes = tuple(counts.index) + (OTHER, STABLE)
    classes = tuple(classes)
    if recording_sd is not None:                     # a bad value is refused before the run bank
        from .assignment import _sd
        recording_sd = _sd(recording_sd, "recording_sd")
    bank = build_run_bank(events, um, n_samples=n_samples, seed=seed, scheduler=scheduler, cache=cache)
    t["run bank"] = time.perf_counter() - t0
    f = None if frequency is None else np.asarray(frequency, float)
    broad = bank
    if targeted:
        from .proposal import build_targeted_bank
        t1 = time.perf_counter()
        like0 = Likelihood(bank if assignment is None else
                           observation_bank(bank, assignment, _recording_sd(assignment, recording_sd)), um,
                           obs, f, frequency_sd)
        fit0 = fit_map(like0, seed=seed)
        draws0, _ = laplace_draws(like0, fit0, 256, seed=seed)
        t["first fit"] = time.perf_counter() - t1
        t1 = time.perf_counter()
        bank, _ = build_targeted_bank(events, um, broad, draws0, n_samples=n_targeted, seed=seed + 1,
                                      scheduler=scheduler, cache=cache)
        t["targeted bank"] = time.perf_counter() - t1
    seen = None
    raw_bank = bank
    if assignment is not None:
        sd = _recording_sd(assignment, recording_sd)
        observed_bank = observation_bank(bank, assignment, sd)
        seen = relabel_summary(bank, observed_bank, sd)
        bank = observed_bank
    like = Likelihood(bank, um, obs, f, frequency_sd)
    n_steps = (3000 if targeted else 1500) if n_steps is None else int(n_steps)
    t1 = time.perf_counter()
    fit = fit_map(like, seed=seed)
    post = sample_posterior(like, fit, n_walkers=n_walkers, n_steps=n_steps, seed=seed, moves=moves,
                            init=init) if mcmc else None
    t["fit"] = time.perf_counter() - t1
    if post is not None:
        method = (f"emcee ({post.chains.shape[0]} walkers x {post.n_steps} steps, {post.burn} burn-in, "
                  f"{moves} moves)")
        draws = post.theta
    else:
        draws, is_ess = laplace_draws(like, fit, 2000, seed=seed)
        method = f"MAP + Laplace approximation, importance-corrected (ESS {is_ess:.0f})"
    from .runbank import kish_ess, normalised_weights
    theta_hat = np.median(draws, axis=0)
    ess_broad = kish_ess(normalised_weights(broad, um, theta_hat))
    ess_final = kish_ess(normalised_weights(bank, um, theta_hat))
    table = posterior_table(um, draws, method)
    sel = np.random.default_rng(seed).choice(len(draws), size=min(32, len(draws)), replace=False)
    fitted = posterior_predictive(bank, um, draws[sel])
    if pseudocount is not None:
        fitted = shrink_to_campaign(fitted, pseudocount)
    t2 = time.perf_counter()
    y = np.array([classes.index(o) for o in obs])
    folds = stratified_folds(y, n_splits, seed)
    fold_bank = None
    refit_warnings: list[str] = []
    fold_sds: list[float] = []
    if assignment is not None and reassign is not None:
        from .assignment import AssignmentWarning

        def fold_bank(train):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", AssignmentWarning)
                refit = reassign(bank.events[~train])
            for w in caught:                         # the assignment's own are counted, any other passes on
                if issubclass(w.category, AssignmentWarning):
                    refit_warnings.append(str(w.message))
                else:
                    warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
            ev = refit.events
            label = dict(zip(ev["event"].values.astype(str),
                             np.where(ev["unassigned"].values, None, ev["assigned_mode"].values.astype(str))))
            fold_sd = _recording_sd(refit, recording_sd)
            fold_sds.append(fold_sd)
            return observation_bank(raw_bank, refit, fold_sd), [label.get(str(e)) for e in bank.events]
    cv = cross_validate(bank, um, obs, folds, frequency=f, frequency_sd=frequency_sd, seed=seed,
                        pseudocount=pseudocount, fold_bank=fold_bank, reference=reference_theta)
    held, held_raw = cv.held_out, cv.raw
    t["cross-validation"] = time.perf_counter() - t2
    Pcv = class_matrix(held, classes)
    warn, notes = [], []
    if covariates is None:
        covariates = pd.DataFrame({"diameter [m]": bank.diameter, "wheel_load [N]": bank.wheel_load})
    report = None
    comparisons = {} if forward is None else {"forward": np.asarray(forward, float)}
    if reference_theta is not None:          # predicted fold by fold on the held-out predictions' banks
        comparisons["true hyperparameters"] = class_matrix(
            Predictive(bank.modes, cv.reference, held.se, held.ess, held.mode_frequency, held.theta), classes)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ScoringWarning)
            report = score_all(np.array(obs, dtype=object), Pcv, classes, covariates=covariates,
                               comparisons=comparisons or None,
                               n_splits=n_splits, n_boot=n_boot, n_permutations=n_permutations, seed=seed)
        warn += [f"scoring: {w.message}" for w in caught if issubclass(w.category, ScoringWarning)]
    except ModelError as exc:
        warn.append(f"calibrated scoring failed: {exc}")
    t3 = time.perf_counter()
    cannot = _cannot_explain(raw_bank, obs, Pcv, classes, what_if)      # the model's own labels: raw_bank
    t["cannot explain"] = time.perf_counter() - t3
    from .hypotheses import HypothesisWarning, test_hypotheses
    htab = pd.DataFrame({"mode": list(obs), "diameter [m]": bank.diameter, "wheel_load [N]": bank.wheel_load})
    for k, c in enumerate(classes):
        htab[f"p_model {c}"] = Pcv[:, k]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", HypothesisWarning)
        try:
            hyp, bins = test_hypotheses(htab, seed=seed)
        except ModelError as exc:
            hyp, bins = pd.DataFrame(), pd.DataFrame()
            warn.append(f"hypotheses: {exc}")
    warn += [f"hypotheses: {w.message}" for w in caught if issubclass(w.category, HypothesisWarning)]
    t4 = time.perf_counter()
    modes = [c for c in classes if c not in (OTHER, STABLE)]
    from .assignment import UNASSIGNED
    modes += [m for m in bank.modes[:-1] if m not in modes and m != UNASSIGNED
              and fitted.probability[:, bank.modes.index(m)].mean() > 0.02]
    sob = sobol_indices(bank, um, np.median(draws, axis=0), modes, n_rows=sobol_rows, seed=seed)
    t["sobol"] = time.perf_counter() - t4
    ess = held.ess
    if np.median(ess) < 5:
        warn.append(f"importance sampling: the median effective sample size of the held-out predictions is "
                    f"{np.median(ess):.1f} of {bank.n_samples} samples per event; the probabilities are noisy "
                    "(their standard errors are in predictive.csv); more samples (--n-samples) help")
    notes.append(f"run bank: {broad.code.shape[0]} events x {broad.n_samples} input samples x "
                 f"{broad.creepage.size} creepages; "
                 f"{'read from the cache' if broad.elapsed_s == 0 else f'{broad.elapsed_s:.0f} s'}")
    if seen is not None and forward is not None:
        notes.append("the comparison row `forward` (today's forward model) is scored in its own mode labels, not "
                     "through the observation model")
    if seen is not None:
        notes.append(seen + ("; in the cross-validation each fold's runs are labelled by the assignment refitted "
                             "to its training events" if fold_bank is not None else ""))
    if seen is not None and recording_sd is None:
        folds_sd = f" (the folds' refits: {min(fold_sds):.2f}-{max(fold_sds):.2f} Hz)" if fold_sds else ""
        notes.append(f"recording scatter of the observation model: {sd:.2f} Hz, the pooled fitted sd of the lines "
                     f"the events are assigned to{folds_sd}")
    if fold_bank is not None:
        first = f" (the first: {refit_warnings[0]})" if refit_warnings else ""
        notes.append(f"the {n_splits} fold refits of the assignment raised {len(refit_warnings)} assignment "
                     f"warning(s){first}")
    if pseudocount is not None:
        from .scoring import log_loss
        raw_ll = log_loss(np.array(obs, dtype=object), class_matrix(held_raw, classes), classes)
        notes.append(f"Monte Carlo shrinkage: every prediction of the calibrated model is its importance-sampling "
                     f"estimate shrunk towards the model's campaign share with {pseudocount:g} pseudo-draw(s) "
                     f"(Dirichlet posterior mean given the event's Kish ESS; no observed mode enters it); the held-"
                     f"out log-loss of the raw estimates would be {raw_ll:.3f} nats")
    if bank.code.shape[1] != broad.code.shape[1]:
        notes.append(f"targeted second bank: {bank.n_samples - broad.n_samples} samples per event from the "
                     "posterior-predictive proposal of a first fit, combined with the broad bank by the balance "
                     f"heuristic; Kish ESS at the calibrated theta: median {np.median(ess_broad):.1f} of "
                     f"{broad.n_samples} (broad bank) -> {np.median(ess_final):.1f} of {bank.n_samples} (combined)")
    t["total"] = time.perf_counter() - t0
    return CalibrationResult(um, bank, obs, classes, fit, post, method, table, fitted, held, folds, report, cannot,
                             hyp, bins, sob, t, tuple(warn), tuple(notes), draws, ess_broad, ess_final)


# ------------------------------------------------------------------------------------------------ text
def calibration_headline(res: CalibrationResult) -> str:
    """One plain sentence: does the calibrated model beat the baselines on held-out events, and by how much.

    Parameters
    ----------
    res : CalibrationResult
        The calibration.

    Returns
    -------
    str
    """
    if res.report is None:
        return "The calibrated model could not be scored on held-out events."
    S = res.report.scores
    ll = score_of(S, "model", "log_loss")
    acc = score_of(S, "model", "accuracy")
    parts = []
    significant, lower, acc_ok = True, True, True
    for b in ("majority", "logistic"):
        d = score_of(S, f"model - {b}", "log_loss")
        da = score_of(S, f"model - {b}", "accuracy")
        if not np.isfinite(d.get("estimate", np.nan)):
            continue
        significant &= bool(d["ci_high"] < 0)
        lower &= bool(d["estimate"] < 0)
        acc_ok &= bool(da["estimate"] >= 0)
        parts.append(f"{b} {score_of(S, b, 'log_loss')['estimate']:.3f} (difference {d['estimate']:+.3f} "
                     f"[{d['ci_low']:+.3f}, {d['ci_high']:+.3f}])")
    if significant and acc_ok:
        verdict = "beats both baselines"
    elif significant:
        verdict = "beats both baselines on log-loss (significantly) but not on accuracy"
    elif lower:
        verdict = ("has a lower log-loss than both baselines, but not significantly for both (a paired interval "
                   "includes 0), so it does NOT clearly beat them")
    else:
        verdict = "does NOT beat both baselines"
    return (f"On held-out events ({res.report.n_events}, {len(np.unique(res.folds))}-fold cross-validation) the "
            f"calibrated model {verdict}: log-loss {ll['estimate']:.3f} [{ll['ci_low']:.3f}, {ll['ci_high']:.3f}] "
            f"nats vs {', '.join(parts)}; accuracy {acc['estimate']:.3f} vs majority "
            f"{score_of(S, 'majority', 'accuracy')['estimate']:.3f} and logistic "
            f"{score_of(S, 'logistic', 'accuracy')['estimate']:.3f}.")


def _explain_sentences(res: CalibrationResult) -> list[str]:
    out = []
    for _, r in res.cannot_explain.iterrows():
        s = (f"{r['mode']}: {r['events']} events, held-out mean P = {r['mean_p_held_out']:.3f} "
             f"(max {r['max_p_held_out']:.3f}); {r['events_p0']} at P = 0 and {r['events_p_below_5pct']} below 5 %")
        if not r["produced_by_any_sample"]:
            lo, hi = 1.0, 1.0
            if np.isfinite(r["mass_factor_needed"]):
                s += (f"; no input sample of the declared ranges makes it dominant -- it needs its modal mass at the "
                      f"contact cut to {r['mass_factor_needed']:g} x ({r['mass_needed [kg]']:.0f} kg instead of "
                      f"{r['effective_mass [kg]']:.0f} kg), outside the FE's range (no input of the uncertainty "
                      "model changes a modal mass by more than the contact-position shapes do)")
            else:
                s += ("; no input sample of the declared ranges makes it dominant, and not even a modal mass at "
                      f"the contact cut to 0.05 x ({0.05 * r['effective_mass [kg]']:.0f} kg) does")
            del lo, hi
        out.append(s + ".")
    return out


def calibration_summary(res: CalibrationResult, synthetic: bool = False, forward_headline: str = "") -> str:
    """The calibration's ``summary.md``.

    Parameters
    ----------
    res : CalibrationResult
        The calibration.
    synthetic : bool
        The campaign is flagged SYNTHETIC.
    forward_headline : str
        The forward model's headline, quoted for comparison.

    Returns
    -------
    str
        Markdown.
    """
    lines = []
    if synthetic:
        lines += ["**SYNTHETIC CAMPAIGN — not measured data.** Scores validate the pipeline, not the squeal model "
                  "against the field.", ""]
    lines += ["# Calibrated squeal model", "", calibration_headline(res), ""]
    if forward_headline:
        lines += [f"Forward model of today (one parameter set, creepage prior only): {forward_headline}", ""]
    S = res.report.scores if res.report is not None else pd.DataFrame()
    if len(S):
        names = ["model", "majority", "logistic"] + [n for n in ("forward", "true hyperparameters")
                                                      if (S["model"] == n).any()]
        lines += ["## Held-out scores (95 % paired bootstrap intervals)", "",
                  "| score | calibrated (held-out) | " + " | ".join(n for n in names[1:]) + " |",
                  "|---|" + "---|" * len(names)]
        for s in ("accuracy", "balanced_accuracy", "kappa", "brier", "log_loss"):
            cells = []
            for n in names:
                v = score_of(S, n, s)
                cells.append(f"{v['estimate']:.3f} [{v['ci_low']:.3f}, {v['ci_high']:.3f}]")
            lines.append(f"| {s} | " + " | ".join(cells) + " |")
        lines.append("")
    p = res.posterior
    extra = " split R-hat | bulk ESS | tau [steps] |" if p is not None else ""
    lines += [f"## Posterior ({res.method})", "", "| parameter | prior | prior median [95 %] | posterior median "
              "[95 %] | moved | at bound |" + extra, "|---|---|---|---|---|---|" + "---|" * (3 if p else 0)]
    for j, (_, r) in enumerate(res.table.iterrows()):
        cells = (f" {p.rhat[j]:.3f} | {p.ess[j]:.0f} | {p.autocorrelation[j]:.0f} |" if p is not None else "")
        lines.append(f"| {r['parameter']} | {r['prior']} | {r['prior_median']:.4g} [{r['prior_2.5%']:.4g}, "
                     f"{r['prior_97.5%']:.4g}] | {r['posterior_median']:.4g} [{r['posterior_2.5%']:.4g}, "
                     f"{r['posterior_97.5%']:.4g}] | {'yes' if r['moved'] else 'no'} | {r['at_bound'] or '-'} |"
                     + cells)
    fit = res.fit
    lines += ["", f"MAP + Laplace (an approximation): log posterior {fit.log_posterior:.2f} at the MAP, "
              f"{fit.n_evaluations} evaluations, converged: {fit.converged}."]
    if res.posterior is not None:
        p = res.posterior
        lines.append(f"emcee diagnostics: acceptance {p.acceptance:.2f}; autocorrelation time "
                     f"{np.nanmin(p.autocorrelation):.0f}-{np.nanmax(p.autocorrelation):.0f} steps; split R-hat "
                     f"{np.nanmax(p.rhat):.3f} (max); bulk ESS {np.nanmin(p.ess):.0f} (min).")
        if np.nanmax(p.rhat) > 1.1:       # Gelman-Rubin's usual threshold
            lines.append(f"**The chains have not converged** (split R-hat {np.nanmax(p.rhat):.2f} > 1.1): the "
                         "posterior intervals above are indicative only; run longer chains (more steps) before "
                         "quoting them.")
    ess = res.held_out.ess
    lines += [f"Importance sampling: Kish ESS of the held-out predictions' recorded outcome (the draws "
              f"their mode probabilities rest on, the Monte Carlo shrinkage's count) {np.percentile(ess, 5):.1f} / "
              f"{np.median(ess):.1f} / {np.percentile(ess, 95):.1f} (5 % / median / 95 %) of {res.bank.n_samples} "
              "samples per event."]
    if res.ess_broad is not None and res.ess_final is not None and res.bank.log_proposal is not None:
        lines.append(f"At the calibrated theta: Kish ESS {np.percentile(res.ess_broad, 5):.1f} / "
                     f"{np.median(res.ess_broad):.1f} / {np.percentile(res.ess_broad, 95):.1f} on the broad bank "
                     f"alone, {np.percentile(res.ess_final, 5):.1f} / {np.median(res.ess_final):.1f} / "
                     f"{np.percentile(res.ess_final, 95):.1f} of {res.bank.n_samples} on the broad + targeted "
                     "bank (balance heuristic).")
    lines += ["", "## What the model cannot explain", ""]
    lines += [f"- {s}" for s in _explain_sentences(res)] or ["- every observed mode gets probability > 0"]
    if len(res.hypotheses):
        lines += ["", "## Hypotheses with the calibrated (held-out) model", "",
                  "| | hypothesis | effect (data) | p | data | model (held-out probabilities) |",
                  "|---|---|---|---|---|---|"]
        for _, r in res.hypotheses.iterrows():
            lines.append(f"| {r.get('hypothesis', '')} | {r.get('statement', '')} | {r.get('effect_name', '')} = "
                         f"{r.get('effect', np.nan):.3g} [{r.get('ci_low', np.nan):.3g}, "
                         f"{r.get('ci_high', np.nan):.3g}]"
                         f" | {r.get('p_value', np.nan):.3g} | {r.get('conclusion', '')} | {r.get('model_says', '')} |")
    if len(res.sobol):
        top = res.sobol.sort_values("S1", ascending=False).groupby("mode").head(3)
        lines += ["", "## Which input decides the mode (first-order Sobol indices, RBD-FAST)", ""]
        for m, g in top.groupby("mode", sort=False):
            lines.append(f"- {m} (share {g['share'].iloc[0]:.3f}): " + ", ".join(
                f"{r['input']} {r['S1']:.2f}" for _, r in g.iterrows()))
    lines += ["", "## Notes", ""] + [f"- {n}" for n in res.notes] + [f"- warning: {w}" for w in res.warnings]
    lines += ["", "Timings [s]: " + ", ".join(f"{k} {v:.1f}" for k, v in res.timings.items())]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------------------------------ files
def _predictive_table(res: CalibrationResult) -> pd.DataFrame:
    b = res.bank
    df = pd.DataFrame({"event_id": b.events, "diameter [m]": b.diameter, "wheel_load [N]": b.wheel_load,
                       "speed [m/s]": b.speed, "observed_mode": list(res.observed), "fold": res.folds})
    H = class_matrix(res.held_out, res.classes)
    F = class_matrix(res.fitted, res.classes)
    for k, c in enumerate(res.classes):
        df[f"p_held_out {c}"] = H[:, k]
    for k, c in enumerate(res.classes):
        df[f"p_fitted {c}"] = F[:, k]
    for k, m in enumerate(res.bank.modes):
        if m in res.classes:
            df[f"se_held_out {m}"] = res.held_out.se[:, k]
    df["ess_held_out"] = res.held_out.ess
    pred = [res.classes[k] for k in H.argmax(axis=1)]
    df["predicted_mode"] = pred
    mf = res.held_out.mode_frequency
    df["predicted_frequency [Hz]"] = [mf[i, res.bank.modes.index(m)] if m in res.bank.modes else np.nan
                                      for i, m in enumerate(pred)]
    return df


def _diagnostics(res: CalibrationResult) -> pd.DataFrame:
    sd = np.sqrt(np.diag(res.fit.covariance))
    df = pd.DataFrame({"parameter": res.model.names, "map": res.fit.theta, "laplace_sd_z": sd})
    if res.posterior is not None:
        df["autocorrelation_time [steps]"] = res.posterior.autocorrelation
        df["rhat"] = res.posterior.rhat
        df["ess_bulk"] = res.posterior.ess
    return df


def write_calibration(res: CalibrationResult, out, *, synthetic: bool = False, forward_headline: str = "",
                      figures: bool = True) -> tuple[Path, ...]:
    """Write the calibration's files into a directory (module doc).

    Parameters
    ----------
    res : CalibrationResult
        The calibration.
    out : str or pathlib.Path
        The directory (created if missing; the caller makes it atomic).
    synthetic : bool
        The campaign is flagged SYNTHETIC (every table and the summary say so).
    forward_headline : str
        The forward model's headline for the summary.
    figures : bool
        Write the figures.

    Returns
    -------
    tuple of pathlib.Path
        The files written.
    """
    from ..io.csv_safe import write_csv
    from .output import for_people
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    comment = "SYNTHETIC CAMPAIGN - not measured data; scores validate the pipeline, not the model" if synthetic \
        else ""
    files = []

    def csv(df, name):
        if df is None:
            return
        files.append(write_csv(for_people(df), out / name, comment=comment, float_format="%.10g"))
    csv(res.table, "posterior.csv")
    csv(_predictive_table(res), "predictive.csv")
    if res.report is not None:
        csv(res.report.scores, "scores.csv")
    csv(_diagnostics(res), "diagnostics.csv")
    csv(res.cannot_explain, "cannot_explain.csv")
    csv(res.hypotheses, "hypotheses.csv")
    csv(res.sobol, "sobol.csv")
    csv(res.model.table(), "uncertainty.csv")
    if figures:
        from .calibration_figures import calibration_figures
        tag = " [SYNTHETIC]" if synthetic else ""
        for name, fig in calibration_figures(res, tag).items():
            import matplotlib.pyplot as plt
            p = out / name
            fig.savefig(p, dpi=110)
            plt.close(fig)
            files.append(p)
    p = out / "summary.md"
    p.write_text(calibration_summary(res, synthetic, forward_headline), encoding="utf-8")
    files.append(p)
    return tuple(files)
