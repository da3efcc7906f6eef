"""The end-to-end validation of the squeal model against a field campaign (``workbench validate``), as named steps.

:func:`validate` runs, on one wheel type of a campaign (default: the shipped SYNTHETIC campaign
``data/synthetic/campaign_events.csv``, wheel type A), the steps below.  Each is a function of the results before
it and returns a frozen dataclass; :func:`validate` composes them and returns the bundle
(:class:`ValidationResult`).  Every step records its warnings (``warnings``) and plain notes (``notes``) instead
of printing them; :func:`validate` issues the warnings as :class:`ValidationWarning` at the end and writes them
into ``summary.md``.

1. :func:`select_step` -> :class:`SelectResult`: the events of the wheel type, the modal test (Table 2), and which
   events can be modelled (NaN or non-positive loads, and for ``modal_model="sweep"`` diameters outside the FE
   sweep range, are left out of the model and the scoring with a warning; ``on_bad="error"`` raises instead);
2. :func:`assign_step` -> :class:`AssignResult`: a mode for every event (MAP-EM of :mod:`.assignment`, prior
   slopes = the FE df/dD of ``workbench.wheel_model.dfdD_table`` unless ``fe_slopes=False``);
3. :func:`regress_step` -> :class:`RegressResult`: frequency on diameter per mode (:mod:`.regression`: per-mode
   OLS, ANCOVA equal-slope test, the modal-test check at 916 mm and the FE-slope test, Fig. 8 data);
4. :func:`model_step` -> :class:`ModelResult`: the squeal model per event (:func:`.runner.run_events`: modal model
   at the event's diameter, Omega = V/R, kH/F3/half-axes from its load, a creepage prior).  A model is anything
   that gives, per event, the probability of each mode (``probability`` over ``event`` x ``mode``, ``"stable"``
   a mode); further models (e.g. a calibrated one) are further :class:`ModelResult` s;
5. :func:`score_step` -> :class:`ScoreResult`: observed = the assigned mode of the assigned events, predicted = the
   first model's probabilities collapsed to the classes ``[observed modes..., "other", "stable"]`` ("other": a
   mode never observed) by :func:`class_probabilities`; baselines: the out-of-fold majority and multinomial
   logistic regression on diameter and wheel load; every further model is scored on the same events next to
   them; bootstrap intervals and permutation p-values (:func:`.scoring.score_all`);
6. :func:`hypotheses_step` -> :class:`HypothesesResult`: the paper's hypotheses (:mod:`.hypotheses`) next to the
   first model's counterparts;
7. :func:`write_step` (``out``): ``events.csv`` (one row per event), ``model.nc`` (per-event model results,
   ``workbench.io.netcdf``), ``scores.csv``, ``confusion.csv``, ``reliability.csv``, ``permutation.csv``,
   ``frequency_error.csv``, ``hypotheses.csv``, ``hypothesis_load_bins.csv``, ``assignment_components.csv``,
   ``fits.csv``, ``ancova.csv``, ``modal_test_check.csv``, ``slope_test.csv``, ``fig8_lines.csv``, the figures
   ``fig8_frequency_diameter.png``, ``fig7_wheel_loads.png``, ``confusion.png``, ``frequency_prediction.png``,
   ``reliability.png`` and ``summary.md`` whose first line says SYNTHETIC when the events file is (dataset attr
   ``synthetic == 1``).  The tables in memory are SI; the files show mm, kN, km/h and Hz/mm
   (:func:`.output.for_people`).

A campaign with a single observed mode gets a warning (discrimination scores are then meaningless and the
hypotheses not testable); too few events for the regression or the scoring give a warning, not an error.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np
import pandas as pd
import xarray as xr

from .. import datasets, paper
from ..errors import ModelError
from ..io import load_events, load_modal_test, load_wheel_loads, load_wheel_modes
from ..labels import STABLE
from .assignment import AssignmentWarning, ModeAssignment, assign_modes, candidate_modes
from .hypotheses import HypothesisWarning, test_hypotheses
from .output import write_step as _write_files
from .regression import analyse_campaign, campaign_table, fig8_data
from .runner import SWEEP_RANGE, check_wheel_modes, creepage_prior, fe_wear_slopes, outside_sweep, run_events
from .scoring import ScoreReport, ScoringWarning, frequency_error, score_all
from .summary import headline_text, score_of, summary_markdown

__all__ = ["validate", "ValidationResult", "ValidationWarning", "select_step", "SelectResult", "assign_step",
           "AssignResult", "regress_step", "RegressResult", "model_step", "ModelResult", "score_step", "ScoreResult",
           "hypotheses_step", "HypothesesResult", "calibration_step", "write_step", "class_probabilities",
           "headline_text",
           "DEFAULT_EVENTS", "DEFAULT_WHEEL_LOADS", "DEFAULT_MODAL_TEST", "OTHER", "SQUEAL_LOAD_RANGE"]

# the shipped defaults by registry name: read through datasets.fetch at every use (hash-checked, WORKBENCH_DATA_DIR)
EVENTS_NAME, WHEEL_LOADS_NAME = "synthetic/campaign_events.csv", "synthetic/wheel_loads.csv"
MODAL_TEST_NAME = "paper/modal_test_type_A.csv"
DEFAULT_EVENTS = datasets.path(EVENTS_NAME)   # shipped data, hash-checked
DEFAULT_WHEEL_LOADS = datasets.path(WHEEL_LOADS_NAME)
DEFAULT_MODAL_TEST = datasets.path(MODAL_TEST_NAME)
MODELLED_WHEEL_TYPE = "A"    # the wheel of the modal test (Table 2) and of the FE modal model (sweep, shifted)
CALIBRATE_OWN_MODES = ("the calibration samples the project FE's shapes across the tread, its (0,C) mass and its "
                       "unobserved modes, which a modal model of one's own (wheel_modes) does not have: run the "
                       "forward model only (calibrate=False, --no-calibrate)")
OTHER = "other"
SQUEAL_LOAD_RANGE = (float(paper.get("field.squeal_wheel_load_min")),   # N, Sec. 4.4
                     float(paper.get("field.squeal_wheel_load_max")))


class ValidationWarning(UserWarning):
    """A warning of the validation (also recorded in the result and in ``summary.md``)."""


def _recording(category: type[Warning], prefix: str, call: Callable):
    """``call()`` with the warnings of ``category`` recorded as ``"<prefix>: <message>"``; other warnings pass on.

    Returns ``(result, recorded)``."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", category)
        result = call()
    recorded = []
    for w in caught:
        if issubclass(w.category, category):
            recorded.append(f"{prefix}: {w.message}")
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return result, tuple(recorded)


# ------------------------------------------------------------------------------------------------ 1. select
@dataclass(frozen=True)
class SelectResult:
    """The events of one wheel type and which of them the model can run on.

    Attributes
    ----------
    events : xarray.Dataset
        The events of the wheel type (``workbench.load_events`` schema, SI).
    modal_test : xarray.Dataset
        The modal test (``workbench.load_modal_test``).
    wheel_type : str
        The wheel type.
    source : str
        Where the events come from.
    synthetic : bool
        The events file is flagged SYNTHETIC.
    modal_model : str
        ``"sweep"`` or ``"shifted"`` (decides which diameters can be modelled).
    modelled : numpy.ndarray
        Boolean per event: valid load and (``"sweep"``) diameter inside the FE sweep range.
    warnings : tuple of str
        The bad events, one line per kind.
    wheel_modes : xarray.Dataset or None
        A modal model of one's own (``workbench.load_wheel_modes``) at the reference diameter, moved to each
        event's diameter along straight lines (``modal_model="shifted"``); None: the shipped FE modal model.
    """

    events: xr.Dataset
    modal_test: xr.Dataset
    wheel_type: str
    source: str
    synthetic: bool
    modal_model: str
    modelled: np.ndarray
    warnings: tuple[str, ...] = ()
    wheel_modes: xr.Dataset | None = None

    @property
    def own_modal_data(self) -> bool:
        """The wheel is described by modal data of one's own (``wheel_modes`` given): the project's FE (its
        df/dD slopes, tread shapes and unobserved modes) does not describe it."""
        return self.wheel_modes is not None

    @property
    def ids(self) -> np.ndarray:
        """Event ids, in the order of ``events``."""
        return self.events["event"].values.astype(str)

    @property
    def n_events(self) -> int:
        """Events of the wheel type."""
        return int(self.events.sizes["event"])


def _listed(ids: np.ndarray, mask: np.ndarray) -> str:
    return f"{', '.join(ids[mask][:10])}{' ...' if mask.sum() > 10 else ''}"


def _bad_events(ids, d, q, wheel_type, modal_model) -> tuple[np.ndarray, list[str]]:
    """Events the model cannot run on (NaN or non-positive loads; diameters outside the sweep) and the messages."""
    bad_q = ~(np.isfinite(q) & (q > 0))
    outside = outside_sweep(d)
    problems = []
    if bad_q.any():
        problems.append(f"{bad_q.sum()} event(s) of type {wheel_type} have no valid wheel load (NaN or <= 0): "
                        f"{_listed(ids, bad_q)}; left out of the model and the scoring")
    if outside.any():
        lo, hi = SWEEP_RANGE
        what = ("left out of the model and the scoring (the FE sweep covers only this range; "
                "--modal-model shifted extrapolates)") if modal_model == "sweep" else \
            "their modal models are extrapolated along straight lines (modal_model='shifted')"
        problems.append(f"{outside.sum()} event(s) have a diameter outside the in-service range "
                        f"{1e3 * lo:.0f}-{1e3 * hi:.0f} mm ({1e3 * np.nanmin(d):.1f}-{1e3 * np.nanmax(d):.1f} mm "
                        f"seen): {_listed(ids, outside)}; {what}")
    return ~bad_q & (~outside if modal_model == "sweep" else np.ones(ids.size, bool)), problems


def select_step(events=None, *, wheel_type: str = "A", modal_model: str | None = None, modal_test=None,
                on_bad: str = "warn", wheel_modes=None) -> SelectResult:
    """Step 1: the events of one wheel type and which of them can be modelled.

    Parameters
    ----------
    events : str, pathlib.Path, xarray.Dataset or None
        Events file, ``workbench.load_events`` Dataset, or None for the shipped SYNTHETIC campaign.
    wheel_type : str
        The wheel type to validate.
    modal_model : str or None
        ``"sweep"`` (diameters outside the FE sweep range cannot be modelled) or ``"shifted"``; None: ``"sweep"``,
        or ``"shifted"`` when ``wheel_modes`` is given (the only model that can use it).
    modal_test : str, pathlib.Path, xarray.Dataset or None
        The modal test (default the shipped Table 2).
    on_bad : str
        ``"warn"``: leave bad events out with a warning; ``"error"``: raise.
    wheel_modes : str, pathlib.Path, xarray.Dataset or None
        A modal model of one's own at the reference diameter (``workbench.load_wheel_modes`` schema); None: the
        shipped FE modal model. A wheel type other than :data:`MODELLED_WHEEL_TYPE` needs both this and its own
        ``modal_test``.

    Returns
    -------
    SelectResult
        The selection.

    Raises
    ------
    ModelError
        No events of the wheel type; a wheel type other than :data:`MODELLED_WHEEL_TYPE` without modal data of
        its own (``modal_test`` and ``wheel_modes``); ``wheel_modes`` with ``modal_model="sweep"``; no event can be
        modelled; bad events with ``on_bad="error"``.
    """
    if on_bad not in ("warn", "error"):
        raise ModelError("on_bad", f"'warn' or 'error', got {on_bad!r}")
    ev_all = events if isinstance(events, xr.Dataset) else load_events(
        datasets.fetch(EVENTS_NAME) if events is None else events)
    source = str(ev_all.attrs.get("source", "(in memory)"))
    own = wheel_modes if wheel_modes is None or isinstance(wheel_modes, xr.Dataset) else load_wheel_modes(wheel_modes)
    modal_model = ("shifted" if own is not None else "sweep") if modal_model is None else modal_model
    check_wheel_modes(own, modal_model)
    mt = modal_test if isinstance(modal_test, xr.Dataset) else load_modal_test(
        modal_test or datasets.fetch(MODAL_TEST_NAME))
    if "wheel_type" not in ev_all:
        raise ModelError("wheel_type", "the events carry no 'wheel_type' column")
    types = np.asarray(ev_all["wheel_type"].values).astype(str)
    if not (types == str(wheel_type)).any():
        raise ModelError("wheel_type", f"no events of wheel type {wheel_type!r} in {source} (types present: "
                                       f"{sorted(set(types))})")
    if str(wheel_type) != MODELLED_WHEEL_TYPE and (modal_test is None or own is None):
        raise ModelError("wheel_type", f"wheel type {wheel_type!r} has no modal data: the shipped modal test "
                                       f"(Table 2) and FE modal model are of wheel type {MODELLED_WHEEL_TYPE} only; "
                                       f"modelling type {wheel_type!r} with them would score another wheel's modes. "
                                       f"Give its own modal test (--modal-test) and modal model (--wheel-modes)")
    ev = ev_all.isel(event=np.flatnonzero(types == str(wheel_type)))
    ids = ev["event"].values.astype(str)
    modelled, problems = _bad_events(ids, np.asarray(ev["diameter"].values, dtype=float),
                                     np.asarray(ev["wheel_load"].values, dtype=float), wheel_type, modal_model)
    if problems and on_bad == "error":
        raise ModelError("events", "; ".join(problems))
    if not modelled.any():
        raise ModelError("events", f"no event of wheel type {wheel_type!r} can be modelled: " + "; ".join(problems))
    return SelectResult(ev, mt, str(wheel_type), source, bool(int(ev_all.attrs.get("synthetic", 0))), modal_model,
                        modelled, tuple(problems), own)


# ------------------------------------------------------------------------------------------------ 2. assign
@dataclass(frozen=True)
class AssignResult:
    """The mode assignment of the selected events.

    Attributes
    ----------
    assignment : ModeAssignment
        The MAP-EM assignment of every selected event.
    table : pandas.DataFrame
        The assigned events, ``event, mode, diameter [m], frequency [Hz]`` (``regression.campaign_table``).
    counts : pandas.Series
        Assigned events per mode, most frequent first.
    fe_slopes : Mapping
        The FE df/dD [Hz/m] per mode that served as prior slopes (empty without).
    warnings, notes : tuple of str
        For the report.
    """

    assignment: ModeAssignment
    table: pd.DataFrame
    counts: pd.Series
    fe_slopes: Mapping[str, float]
    warnings: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def observed_modes(self) -> tuple[str, ...]:
        """The assigned modes, most frequent first."""
        return tuple(self.counts.index)

    @property
    def assigned(self) -> np.ndarray:
        """Boolean per selected event: assigned to a mode."""
        return ~self.assignment.events["unassigned"].values.astype(bool)


def _assign(selected: SelectResult, fe: Mapping, leave_out=()) -> ModeAssignment:
    """The assignment of the selected events (without the events ``leave_out``), the FE slopes as prior slopes."""
    cand = candidate_modes(selected.modal_test)
    prior = {m: s for m, s in fe.items() if m in cand} or None
    ev = selected.events
    if len(leave_out):
        ev = ev.isel(event=np.flatnonzero(~np.isin(selected.ids, np.asarray(leave_out, dtype=str))))
    return assign_modes(ev, selected.modal_test, wheel_type=selected.wheel_type, slopes=prior)


def assign_step(selected: SelectResult, *, fe_slopes: bool = True) -> AssignResult:
    """Step 2: assign a mode to every selected event.

    Parameters
    ----------
    selected : SelectResult
        Step 1.
    fe_slopes : bool
        Use the FE df/dD of the candidate modes as prior slopes (else 0 with a weak prior).

    Returns
    -------
    AssignResult
        The assignment, the table of assigned events and their counts per mode.
    """
    fe = dict(fe_wear_slopes()) if fe_slopes else {}
    assignment, recorded = _recording(AssignmentWarning, "assignment", lambda: _assign(selected, fe))
    table = campaign_table(assignment, wheel_type=selected.wheel_type)
    counts = table["mode"].value_counts()
    warn, notes = list(recorded), []
    if len(counts) < 2:
        warn.append(f"only one mode observed among the assigned events ({counts.index[0]}: {int(counts.iloc[0])}): "
                    "accuracy against it is the share predicted as that mode; kappa, balanced accuracy and the "
                    "diameter/load hypotheses are not informative")
    unassigned = int(assignment.events["unassigned"].values.astype(bool).sum())
    if unassigned:
        notes.append(f"{unassigned} of {selected.n_events} events unassigned (no fit or ambiguous), kept in "
                     "events.csv, left out of the regression and the scoring")
    return AssignResult(assignment, table, counts, fe, tuple(warn), tuple(notes))


# ------------------------------------------------------------------------------------------------ 3. regress
@dataclass(frozen=True)
class RegressResult:
    """The frequency-diameter regressions of the assigned events.

    Attributes
    ----------
    analysis : Mapping
        ``regression.analyse_campaign``: ``fits``, ``ancova``, ``diagnostics``, ``modal_test_check``,
        ``slope_test``, ... (only ``fits``, empty, if the analysis failed).
    fig8 : Mapping
        ``regression.fig8_data``: ``points`` and ``lines``.
    slopes : Mapping
        Regression slope [Hz/m] per mode with at least 3 events (the ``"shifted"`` modal model uses them).
    warnings : tuple of str
        For the report.
    """

    analysis: Mapping[str, pd.DataFrame]
    fig8: Mapping[str, pd.DataFrame]
    slopes: Mapping[str, float]
    warnings: tuple[str, ...] = ()


def regress_step(selected: SelectResult, assigned: AssignResult) -> RegressResult:
    """Step 3: regress frequency on diameter per assigned mode.

    Parameters
    ----------
    selected : SelectResult
        Step 1 (the modal test).
    assigned : AssignResult
        Step 2.

    Returns
    -------
    RegressResult
        The analysis tables, the Fig. 8 data and the regression slopes.
    """
    observed = set(assigned.observed_modes)
    fe = {m: s for m, s in assigned.fe_slopes.items() if m in observed} or None
    warn = []
    try:
        analysis = analyse_campaign(assigned.table, selected.modal_test, fe_slopes=fe)
    except (ModelError, np.linalg.LinAlgError) as exc:   # e.g. too few events for a test
        analysis = {"fits": pd.DataFrame()}
        warn.append(f"regression analysis failed: {exc}")
    slopes = {}
    fits = analysis.get("fits", pd.DataFrame())
    for _, r in fits.iterrows():
        s = r.get("slope [Hz/m]", np.nan)
        if np.isfinite(s) and r.get("n", 0) >= 3:
            slopes[str(r["mode"])] = float(s)
    return RegressResult(analysis, fig8_data(assigned.table), slopes, tuple(warn))


# ------------------------------------------------------------------------------------------------ 4. model
@dataclass(frozen=True)
class ModelResult:
    """One model's predictions of the modelled events.

    Attributes
    ----------
    name : str
        Its row name in the scores (``"model"`` for the first, scored, model).
    dataset : xarray.Dataset
        Over ``event`` (and ``mode``): ``probability`` [1] per mode (rows sum to 1, ``"stable"`` a mode), the
        one variable every model needs; the per-event table of the first model also shows, where the Dataset has
        them, ``mode_frequency`` [Hz] (event, mode), ``predicted_frequency`` [Hz], ``predicted_squeal_mode``,
        ``p_squeal`` [1] and ``kh`` [N/m] (the schema of ``runner.run_events``).
    warnings : tuple of str
        For the report.
    """

    name: str
    dataset: xr.Dataset
    warnings: tuple[str, ...] = ()


def model_step(selected: SelectResult, regressed: RegressResult, *, prior=None, n_creepage: int = 41,
               fe_slopes: bool = True, load_method: str = "power", scheduler="threads", progress: bool = True,
               name: str = "model") -> ModelResult:
    """Step 4: run the squeal model for every modelled event (``runner.run_events``).

    Parameters
    ----------
    selected : SelectResult
        Step 1 (the modelled events and the modal model).
    regressed : RegressResult
        Step 3 (the slopes of the ``"shifted"`` modal model).
    prior : tuple or None
        ``(grid [1], weights [1])`` of the creepage prior (default uniform 0.50-1.00 % on ``n_creepage`` points).
    n_creepage : int
        Points of the default prior.
    fe_slopes : bool
        ``"shifted"``: FE df/dD for the modes without a regression slope.
    load_method : str
        kH from the load: ``"power"`` or ``"hertz"``.
    scheduler : str or distributed.Client
        Dask scheduler of ``run_events``.
    progress : bool
        Progress bar on stderr.
    name : str
        Row name of the model in the scores.

    Returns
    -------
    ModelResult
        The per-event model results.
    """
    if prior is None:
        prior = creepage_prior(n=n_creepage)
    shifted = selected.modal_model == "shifted"
    model = run_events(selected.events.isel(event=np.flatnonzero(selected.modelled)), selected.wheel_type,
                       modal_model=selected.modal_model, slopes=dict(regressed.slopes) if shifted else None,
                       fe_slopes=fe_slopes, prior=prior, load_method=load_method, scheduler=scheduler,
                       progress=progress, wheel_modes=selected.wheel_modes)
    model.attrs["synthetic"] = int(selected.synthetic)
    warn = ()
    if shifted:
        warn = ("modal_model='shifted' takes each mode's slope from the regression on the same events that are "
                "scored (in-sample): the frequency errors are optimistic; 'sweep' (the FE wear sweep) is "
                "out-of-sample",)
    return ModelResult(name, model, warn)


# ------------------------------------------------------------------------------------------------ 5. score
def class_probabilities(model: xr.Dataset, classes: Sequence[str], other: str = OTHER) -> np.ndarray:
    """A model's per-event mode probabilities collapsed to the scored classes.

    Parameters
    ----------
    model : xarray.Dataset
        ``probability`` over ``event`` x ``mode`` [1].
    classes : sequence of str
        The scored classes; a mode not among them counts as ``other``.
    other : str
        The class of the modes never observed (must be in ``classes``).

    Returns
    -------
    numpy.ndarray
        ``(n_events, n_classes)`` probabilities [1], in the model's event order.
    """
    classes = list(classes)
    P = model["probability"].values
    out = np.zeros((model.sizes["event"], len(classes)))
    for k, m in enumerate(str(x) for x in model["mode"].values):
        out[:, classes.index(m) if m in classes else classes.index(other)] += P[:, k]
    return out


def _rows_of(model: xr.Dataset, ids: np.ndarray) -> np.ndarray:
    """Row of each event id in the model (-1: not modelled)."""
    pos = {e: i for i, e in enumerate(model["event"].values.astype(str))}
    return np.array([pos.get(e, -1) for e in ids])


def _event_table(selected: SelectResult, assigned: AssignResult, model: xr.Dataset,
                 classes: tuple[str, ...]) -> tuple[pd.DataFrame, tuple[str, ...]]:
    """One row per selected event (SI): observation, assignment, the model's predictions and class probabilities."""
    ev, n = selected.events, selected.n_events
    rows = _rows_of(model, selected.ids)
    in_model = rows >= 0
    Pc = class_probabilities(model, classes)
    ae = assigned.assignment.events
    amode = ae["assigned_mode"].values.astype(str)
    pred_class = np.full(n, "", dtype=object)
    pred_class[in_model] = np.array(classes, dtype=object)[Pc[rows[in_model]].argmax(axis=1)]

    def from_model(name, fill=np.nan, dtype=float):      # a model without the variable: fill
        out = np.full(n, fill, dtype=dtype)
        if name in model:
            out[in_model] = model[name].values[rows[in_model]]
        return out
    mm = [str(x) for x in model["mode"].values]
    f_obs_mode = np.full(n, np.nan)
    if "mode_frequency" in model:
        mode_f = model["mode_frequency"].values
        for i in np.flatnonzero(in_model):
            if amode[i] in mm:
                f_obs_mode[i] = mode_f[rows[i], mm.index(amode[i])]
    table = pd.DataFrame({
        "event_id": selected.ids, "wheel_type": np.asarray(ev["wheel_type"].values).astype(str),
        "diameter [m]": np.asarray(ev["diameter"].values, dtype=float),
        "wheel_load [N]": np.asarray(ev["wheel_load"].values, dtype=float),
        "speed [m/s]": np.asarray(ev["speed"].values, dtype=float) if "speed" in ev else np.full(n, np.nan),
        "frequency [Hz]": np.asarray(ev["frequency"].values, dtype=float), "assigned_mode": amode,
        "assignment_probability": ae["assignment_probability"].values.astype(float),
        "assigned": assigned.assigned, "reason": ae["reason"].values.astype(str), "modelled": in_model,
        "predicted_mode": pred_class.astype(str),
        "predicted_squeal_mode": from_model("predicted_squeal_mode", "", object).astype(str),
        "predicted_frequency [Hz]": from_model("predicted_frequency"),
        "model_frequency_of_assigned_mode [Hz]": f_obs_mode,
        "p_squeal": from_model("p_squeal"), "kh [N/m]": from_model("kh"),
    })
    for k, c in enumerate(classes):
        col = np.full(n, np.nan)
        col[in_model] = Pc[rows[in_model], k]
        table[f"p {c}"] = col
    notes = ()
    if "mode" in ev and "mode" not in ev.dims:
        table["mode_in_file"] = np.asarray(ev["mode"].values).astype(str)
        notes = ("the events file carries a 'mode' column (for the synthetic campaign: the generator's truth); it "
                 "is reported as mode_in_file and NOT used by the assignment, the model or the scores",)
    return table, notes


@dataclass(frozen=True)
class ScoreResult:
    """The scores of the models against the assigned modes, with baselines.

    Attributes
    ----------
    classes : tuple of str
        The scored classes: the observed modes, ``"other"``, ``"stable"``.
    events : pandas.DataFrame
        One row per selected event (SI): observation, assignment, the first model's predictions, ``p <class>``.
    report : ScoreReport or None
        ``scoring.score_all`` of the first model (further models as comparison rows); None without scores.
    headline : Mapping
        The headline scores (estimates and intervals), empty without scores.
    frequency_error : pandas.DataFrame
        The first model's frequency of the assigned mode minus the observed frequency, per mode.
    warnings, notes : tuple of str
        For the report.
    """

    classes: tuple[str, ...]
    events: pd.DataFrame
    report: ScoreReport | None
    headline: Mapping
    frequency_error: pd.DataFrame
    warnings: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def scored(self) -> pd.DataFrame:
        """The scored events: assigned and modelled."""
        return self.events[self.events["assigned"] & self.events["modelled"]].reset_index(drop=True)


def _headline(report: ScoreReport) -> dict:
    S = report.scores
    perm = report.permutation.set_index("statistic")
    return {
        "n_scored": report.n_events,
        "accuracy": score_of(S, "model", "accuracy"),
        "balanced_accuracy": score_of(S, "model", "balanced_accuracy"),
        "kappa": score_of(S, "model", "kappa", "asymptotic"),
        "kappa_bootstrap": score_of(S, "model", "kappa"),
        "log_loss": score_of(S, "model", "log_loss"),
        "brier": score_of(S, "model", "brier"),
        "log_loss_majority": score_of(S, "majority", "log_loss"),
        "log_loss_logistic": score_of(S, "logistic", "log_loss"),
        "accuracy_majority": score_of(S, "majority", "accuracy"),
        "accuracy_logistic": score_of(S, "logistic", "accuracy"),
        "log_loss_model_minus_majority": score_of(S, "model - majority", "log_loss"),
        "log_loss_model_minus_logistic": score_of(S, "model - logistic", "log_loss"),
        "permutation_p_accuracy": float(perm.loc["accuracy", "p_value"]),
        "permutation_p_log_loss": float(perm.loc["log_loss", "p_value"]),
        "ece": float(report.ece),
    }


def _comparisons(models: Sequence[ModelResult], ids: np.ndarray, classes) -> dict[str, np.ndarray]:
    """Class probabilities of the further models on the scored events (every one must be modelled)."""
    out = {}
    for m in models:
        rows = _rows_of(m.dataset, ids)
        if (rows < 0).any():
            raise ModelError("models", f"model {m.name!r} has no prediction for event(s) "
                                       f"{list(ids[rows < 0][:10])} that the first model scores")
        out[m.name] = class_probabilities(m.dataset, classes)[rows]
    return out


def score_step(selected: SelectResult, assigned: AssignResult, models: Sequence[ModelResult], *,
               n_boot: int = 1000, n_permutations: int = 999, seed: int = 0) -> ScoreResult:
    """Step 5: score the models against the assigned modes, with the baselines.

    Parameters
    ----------
    selected : SelectResult
        Step 1.
    assigned : AssignResult
        Step 2 (the observed modes).
    models : sequence of ModelResult
        Step 4: the first is scored (its row is ``"model"``); every further one is scored on the same events as a
        comparison row under its own name (with the ``"model - <name>"`` differences).
    n_boot : int
        Bootstrap replicates.
    n_permutations : int
        Permutations of the permutation tests.
    seed : int
        Seed of the folds, the bootstrap and the permutations.

    Returns
    -------
    ScoreResult
        The per-event table, the score report, the headline and the frequency errors.
    """
    if not models:
        raise ModelError("models", "need at least one model")
    classes = tuple(assigned.observed_modes) + (OTHER, STABLE)
    events, notes = _event_table(selected, assigned, models[0].dataset, classes)
    sc = events[events["assigned"] & events["modelled"]].reset_index(drop=True)
    warn, report, headline = [], None, {}
    if len(sc) < 2:
        warn.append(f"only {len(sc)} scorable event(s): no scores")
    else:
        covariates = ["diameter [m]", "wheel_load [N]"]
        others = _comparisons(models[1:], sc["event_id"].to_numpy(str), classes) or None
        try:
            report, recorded = _recording(ScoringWarning, "scoring", lambda: score_all(
                sc["assigned_mode"].to_numpy(object), sc[[f"p {c}" for c in classes]].to_numpy(float), classes,
                covariates=sc[covariates], covariate_columns=covariates, comparisons=others,
                n_boot=n_boot, n_permutations=n_permutations, seed=seed))
            warn += recorded
        except ModelError as exc:
            warn.append(f"scoring failed: {exc}")
    if report is not None:
        headline = _headline(report)
        notes += tuple(f"scoring: {t}" for t in report.notes)
    fe_table = pd.DataFrame()
    if len(sc):
        fe_table = frequency_error(sc["assigned_mode"].to_numpy(object), sc["frequency [Hz]"].to_numpy(float),
                                   sc["model_frequency_of_assigned_mode [Hz]"].to_numpy(float),
                                   classes=list(assigned.observed_modes))
    return ScoreResult(classes, events, report, headline, fe_table, tuple(warn), notes)


# ------------------------------------------------------------------------------------------------ 6. hypotheses
@dataclass(frozen=True)
class HypothesesResult:
    """The paper's hypotheses on the scored events, next to the first model's counterparts.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per hypothesis (``hypotheses.COLUMNS``); empty without scored events.
    load_bins : pandas.DataFrame
        The per-load-bin table of hypothesis (c) (edges in N).
    warnings : tuple of str
        For the report.
    """

    table: pd.DataFrame
    load_bins: pd.DataFrame
    warnings: tuple[str, ...] = ()


def hypotheses_step(scored: ScoreResult, *, seed: int = 0) -> HypothesesResult:
    """Step 6: test the paper's hypotheses on the scored events.

    Parameters
    ----------
    scored : ScoreResult
        Step 5 (the scored events with their class probabilities).
    seed : int
        Seed of the bootstrap of hypothesis (a).

    Returns
    -------
    HypothesesResult
        The hypothesis table and the load bins.
    """
    sc = scored.scored
    if not len(sc):
        return HypothesesResult(pd.DataFrame(), pd.DataFrame())
    table = pd.DataFrame({"mode": sc["assigned_mode"], "diameter [m]": sc["diameter [m]"],
                          "wheel_load [N]": sc["wheel_load [N]"]})
    for c in scored.classes:
        table[f"p_model {c}"] = sc[f"p {c}"]
    (hyp, bins), recorded = _recording(HypothesisWarning, "hypotheses", lambda: test_hypotheses(table, seed=seed))
    return HypothesesResult(hyp, bins, recorded)


# ------------------------------------------------------------------------------------------------ the bundle
@dataclass(frozen=True)
class ValidationResult:
    """Everything :func:`validate` computed, step by step.

    Attributes
    ----------
    selected : SelectResult
        Step 1.
    assigned : AssignResult
        Step 2.
    regressed : RegressResult
        Step 3.
    models : tuple of ModelResult
        Step 4 (the first is the scored model).
    scored : ScoreResult
        Step 5.
    tested : HypothesesResult
        Step 6.
    files : tuple of pathlib.Path
        Step 7: what was written (empty without ``out``).
    calibration : CalibrationResult or None
        The calibrated model (:func:`calibration_step`), None when not run.
    """

    selected: SelectResult
    assigned: AssignResult
    regressed: RegressResult
    models: tuple[ModelResult, ...]
    scored: ScoreResult
    tested: HypothesesResult
    files: tuple[Path, ...] = ()
    calibration: object = None

    @property
    def steps(self) -> tuple:
        """The step results in order (selected, assigned, regressed, models..., scored, tested, calibration)."""
        cal = (self.calibration,) if self.calibration is not None else ()
        return (self.selected, self.assigned, self.regressed, *self.models, self.scored, self.tested, *cal)

    @property
    def warnings(self) -> tuple[str, ...]:
        """Every step's warnings, in step order, each text once (the forward and the calibrated hypotheses can raise
        the same one)."""
        return tuple(dict.fromkeys(w for s in self.steps for w in s.warnings))

    @property
    def notes(self) -> tuple[str, ...]:
        """Every step's notes, in step order."""
        return tuple(t for s in self.steps for t in getattr(s, "notes", ()))

    @property
    def events(self) -> pd.DataFrame:
        """The per-event table (SI) of the score step."""
        return self.scored.events

    @property
    def model(self) -> xr.Dataset:
        """The first model's per-event results."""
        return self.models[0].dataset

    @property
    def classes(self) -> tuple[str, ...]:
        """The scored classes."""
        return self.scored.classes

    @property
    def headline(self) -> Mapping:
        """The headline scores (empty without scores)."""
        return self.scored.headline

    @property
    def synthetic(self) -> bool:
        """The events file is flagged SYNTHETIC."""
        return self.selected.synthetic

    @property
    def summary(self) -> str:
        """``summary.md`` (:func:`.summary.summary_markdown`)."""
        return summary_markdown(self)


def _reassign(selected: SelectResult, assigned: AssignResult):
    """``reassign(ids)``: the assignment step's fit without the events ``ids`` (its warnings are raised; the
    calibration counts them in its notes)."""
    def reassign(ids):
        return _assign(selected, assigned.fe_slopes, leave_out=ids)
    return reassign


def calibration_step(selected: SelectResult, scored: ScoreResult, *, assigned: AssignResult | None = None,
                     uncertainty=None, n_samples: int = 64,
                     scheduler="threads", mcmc: bool = True, n_boot: int = 1000, n_permutations: int = 999,
                     seed: int = 0, cache: bool = True, targeted: bool = False, reference_theta=None,
                     recording_sd: float | None = None):
    """Step 6b: calibrate the uncertainty model to the scored events (:func:`.calibrated.calibrate_step`).

    The forward model's class probabilities of the score step are the comparison row ``forward``; the folds,
    covariates and bootstrap of the baselines are those of the score step (same seed), so the baseline rows are
    the same numbers.

    Parameters
    ----------
    selected : SelectResult
        Step 1.
    scored : ScoreResult
        Step 5 (the scored events, classes and the forward probabilities).
    assigned : AssignResult, optional
        Step 2.  Given, the model's runs are labelled by its assignment from their squeal frequency (the
        observation model of :func:`.runbank.observation_bank`), so that the calibrated model is fitted and scored
        in the label space the campaign's modes live in; None: the model's own labels.
    uncertainty : str, pathlib.Path, UncertaintyModel or None
        The uncertainty file (default the shipped one).
    n_samples : int
        Input samples per event of the run bank.
    scheduler : str or distributed.Client
        Dask scheduler of the run bank.
    mcmc : bool
        Run emcee after the MAP + Laplace fit.
    n_boot, n_permutations : int
        Bootstrap replicates and permutations.
    seed : int
        Seed.
    cache : bool
        Use the run bank's disk cache.
    targeted : bool
        Add the targeted second run bank (:func:`.calibrated.calibrate_step`).
    reference_theta : array_like, optional
        Known hyperparameters (a model-generated campaign's truth), scored as the row ``true hyperparameters``.
    recording_sd : float, optional
        sd [Hz] of the campaign's frequency measurement for the observation model (default: the campaign's own
        bound, :func:`.assignment.recording_scatter`).

    Returns
    -------
    CalibrationResult or None
        None with fewer than 10 scored events (a warning is then recorded by the caller).
    """
    from .calibrated import calibrate_step
    sc = scored.scored
    if len(sc) < 10:
        return None
    pos = {e: i for i, e in enumerate(selected.ids)}
    ev = selected.events.isel(event=[pos[e] for e in sc["event_id"].astype(str)])
    covariates = sc[["diameter [m]", "wheel_load [N]"]].reset_index(drop=True)
    forward = sc[[f"p {c}" for c in scored.classes]].to_numpy(float)
    return calibrate_step(ev, sc["assigned_mode"].astype(str).tolist(), sc["frequency [Hz]"].to_numpy(float),
                          model=uncertainty, forward=forward, classes=scored.classes, covariates=covariates,
                          n_samples=n_samples, seed=seed, scheduler=scheduler, mcmc=mcmc, n_boot=n_boot,
                          n_permutations=n_permutations, cache=cache, targeted=targeted,
                          assignment=None if assigned is None else assigned.assignment,
                          reassign=None if assigned is None else _reassign(selected, assigned),
                          reference_theta=reference_theta, recording_sd=recording_sd)


def write_step(result: ValidationResult, out, wheel_loads=None) -> tuple[Path, ...]:
    """Step 7: write the report directory (module doc).

    Parameters
    ----------
    result : ValidationResult
        Steps 1-6.
    out : str or pathlib.Path
        The report directory (created if missing).
    wheel_loads : str, pathlib.Path, xarray.Dataset or None
        Wheel-load sample of the Fig. 7 plot (default the shipped SYNTHETIC sample).

    Returns
    -------
    tuple of pathlib.Path
        The files written.
    """
    wl = wheel_loads if wheel_loads is not None else datasets.fetch(WHEEL_LOADS_NAME)
    wl = wl if isinstance(wl, xr.Dataset) else load_wheel_loads(wl)
    files = _write_files(result, out, wl, SQUEAL_LOAD_RANGE)
    if result.calibration is not None:
        from .calibrated import write_calibration
        from .summary import headline_text as _ht
        forward = _ht(replace(result, calibration=None)).splitlines()
        files += write_calibration(result.calibration, Path(out) / "calibration", synthetic=result.synthetic,
                                   forward_headline=" ".join(x.strip() for x in forward if "log-loss" in x))
    return files


def validate(events=None, *, wheel_type: str = "A", out=None, modal_model: str | None = None, scheduler="threads",
             n_creepage: int = 41, prior=None, modal_test=None, wheel_loads=None, load_method: str = "power",
             fe_slopes: bool = True, n_boot: int = 1000, n_permutations: int = 999, seed: int = 0,
             progress: bool = True, on_bad: str = "warn", calibrate: bool = True, uncertainty=None,
             n_samples: int = 64, mcmc: bool = True, cache: bool = True, wheel_modes=None,
             targeted: bool = False, recording_sd: float | None = None) -> ValidationResult:
    """Validate the squeal model against a field campaign: the steps of the module doc, composed.

    Parameters
    ----------
    events : str, pathlib.Path, xarray.Dataset or None
        Events file or Dataset (default the shipped SYNTHETIC campaign).
    wheel_type : str
        The wheel type to validate.
    out : str, pathlib.Path or None
        Report directory (None: nothing is written).
    modal_model : str or None
        ``"sweep"`` (FE diameter sweep) or ``"shifted"`` (the 916 mm model along the regression / FE slopes);
        None: ``"sweep"``, or ``"shifted"`` when ``wheel_modes`` is given.
    scheduler : str or distributed.Client
        Dask scheduler of the per-event model runs.
    n_creepage : int
        Points of the default uniform creepage prior (0.50-1.00 %).
    prior : tuple or None
        ``(grid [1], weights [1])`` of the creepage prior (overrides ``n_creepage``).
    modal_test : str, pathlib.Path, xarray.Dataset or None
        The modal test (default the shipped Table 2).
    wheel_loads : str, pathlib.Path, xarray.Dataset or None
        Wheel-load sample of the Fig. 7 plot (default the shipped SYNTHETIC sample).
    load_method : str
        kH from the load: ``"power"`` or ``"hertz"``.
    fe_slopes : bool
        Use the FE df/dD (assignment priors, slope test, ``"shifted"`` fallback).
    n_boot : int
        Bootstrap replicates.
    n_permutations : int
        Permutations of the permutation tests.
    seed : int
        Seed of every resampling.
    progress : bool
        Progress bar on stderr during the model runs.
    on_bad : str
        ``"warn"`` (leave bad events out, warn) or ``"error"``.
    calibrate : bool
        Also calibrate the uncertainty model to the scored events (:func:`calibration_step`; its files go to
        ``out/calibration``); the forward model's outputs are unchanged by it.
    uncertainty : str, pathlib.Path or None
        The uncertainty file of the calibration (default ``data/campaign/uncertainty.toml``).
    n_samples : int
        Input samples per event of the calibration's run bank.
    mcmc : bool
        Run emcee after the calibration's MAP + Laplace fit.
    cache : bool
        Use the run bank's disk cache.
    wheel_modes : str, pathlib.Path, xarray.Dataset or None
        A modal model of one's own at the reference diameter (``workbench.load_wheel_modes`` schema: a modal fit
        of measured receptances, another FE), moved to each event's diameter along the regression slopes (the
        FE df/dD where a mode has none and the wheel is of type A); None: the shipped FE modal model. With it the
        calibration is refused (``calibrate=False`` needed): its uncertainty model samples the project FE's
        shapes across the tread and its unobserved modes, which a modal model of one's own does not have.
    targeted : bool
        The calibration adds a targeted second run bank (:func:`.calibrated.calibrate_step`; a second bank's
        cost).
    recording_sd : float, optional
        The calibration's recorded-frequency scatter [Hz] (:func:`calibration_step`; default the campaign's bound).

    Returns
    -------
    ValidationResult
        The step results (and the files written).

    Raises
    ------
    ModelError
        The errors of :func:`select_step`; ``wheel_modes`` with ``calibrate=True``.

    Warns
    -----
    ValidationWarning
        Each warning of the steps (they are in ``ValidationResult.warnings`` and ``summary.md`` too).
    """
    selected = select_step(events, wheel_type=wheel_type, modal_model=modal_model, modal_test=modal_test,
                           on_bad=on_bad, wheel_modes=wheel_modes)
    if calibrate and selected.own_modal_data:
        raise ModelError("calibrate", CALIBRATE_OWN_MODES)
    if fe_slopes and selected.wheel_type != MODELLED_WHEEL_TYPE:
        fe_slopes = False       # the FE is of wheel type A: its df/dD says nothing about another wheel
        selected = replace(selected, warnings=selected.warnings + (
            f"wheel type {selected.wheel_type}: the FE df/dD (of type {MODELLED_WHEEL_TYPE}) not used: the "
            "assignment's prior slopes are 0 with a weak prior and a mode without a regression slope keeps its "
            "frequency at every diameter",))
    assigned = assign_step(selected, fe_slopes=fe_slopes)
    regressed = regress_step(selected, assigned)
    model = model_step(selected, regressed, prior=prior, n_creepage=n_creepage, fe_slopes=fe_slopes,
                       load_method=load_method, scheduler=scheduler, progress=progress)
    scored = score_step(selected, assigned, [model], n_boot=n_boot, n_permutations=n_permutations, seed=seed)
    tested = hypotheses_step(scored, seed=seed)
    result = ValidationResult(selected, assigned, regressed, (model,), scored, tested)
    if calibrate:
        cal = calibration_step(selected, scored, assigned=assigned, uncertainty=uncertainty, n_samples=n_samples,
                               scheduler=scheduler, mcmc=mcmc, n_boot=n_boot, n_permutations=n_permutations,
                               seed=seed, cache=cache, targeted=targeted, recording_sd=recording_sd)
        result = replace(result, calibration=cal)
    if out is not None:
        result = replace(result, files=write_step(result, out, wheel_loads))
    for w in result.warnings:
        warnings.warn(w, ValidationWarning, stacklevel=2)
    return result
