"""The texts of a validation for people: the terminal headline and ``summary.md`` (pure functions of the result)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from .. import paper
from .scoring import LOG_LOSS_FLOOR

__all__ = ["headline_text", "summary_markdown", "score_of"]


def score_of(scores: pd.DataFrame, model: str, score: str, interval: str = "bootstrap percentile") -> dict:
    """One row of a tidy score table as a dict.

    Parameters
    ----------
    scores : pandas.DataFrame
        ``ScoreReport.scores``.
    model : str
        Row name (``"model"``, ``"majority"``, ``"model - logistic"``, ...).
    score : str
        Score name (``"accuracy"``, ``"kappa"``, ...).
    interval : str
        ``"bootstrap percentile"`` or ``"asymptotic"``.

    Returns
    -------
    dict
        ``estimate, ci_low, ci_high, p_value, se`` (NaN if the row is missing).
    """
    r = scores[(scores["model"] == model) & (scores["score"] == score) & (scores["interval"] == interval)]
    if not len(r):
        return {"estimate": math.nan, "ci_low": math.nan, "ci_high": math.nan, "p_value": math.nan, "se": math.nan}
    r = r.iloc[0]
    return {k: float(r[k]) for k in ("estimate", "ci_low", "ci_high", "p_value", "se")}


def _ci(h, digits=3):
    if not h or not np.isfinite(h.get("estimate", np.nan)):
        return "n/a"
    s = f"{h['estimate']:.{digits}f}"
    if np.isfinite(h.get("ci_low", np.nan)):
        s += f" [{h['ci_low']:.{digits}f}, {h['ci_high']:.{digits}f}]"
    return s


def _fmt(x, spec=".3g"):
    try:
        return "-" if x is None or not np.isfinite(float(x)) else format(float(x), spec)
    except (TypeError, ValueError):
        return str(x)


def headline_text(result) -> str:
    """The headline scores and the warnings, for the terminal.

    Parameters
    ----------
    result : ValidationResult
        What :func:`workbench.campaign.validate.validate` computed.

    Returns
    -------
    str
        Lines of text (no trailing newline).
    """
    h = result.headline
    lines = []
    if result.synthetic:
        lines.append("SYNTHETIC campaign: these scores validate the pipeline, not the model against measurements.")
    if not h:
        lines.append("no scores (see the warnings)")
    else:
        lines += [
            f"events scored: {h['n_scored']}  classes: {', '.join(result.classes)}",
            f"accuracy           {_ci(h['accuracy'])}   (majority {_ci(h['accuracy_majority'])}, logistic "
            f"{_ci(h['accuracy_logistic'])})",
            f"balanced accuracy  {_ci(h['balanced_accuracy'])}",
            f"Cohen's kappa      {_ci(h['kappa'])} (asymptotic 95 % CI; bootstrap {_ci(h['kappa_bootstrap'])})",
            f"log-loss [nats]    {_ci(h['log_loss'])}   majority {_ci(h['log_loss_majority'])}   logistic "
            f"{_ci(h['log_loss_logistic'])}",
            f"  model - majority {_ci(h['log_loss_model_minus_majority'])}   model - logistic "
            f"{_ci(h['log_loss_model_minus_logistic'])}  (negative = model better)",
            f"permutation p-value: accuracy {h['permutation_p_accuracy']:.3g}, log-loss "
            f"{h['permutation_p_log_loss']:.3g}",
        ]
    cal = getattr(result, "calibration", None)
    if cal is not None:
        from .calibrated import calibration_headline
        lines.append("calibrated model: " + calibration_headline(cal))
    for w in result.warnings:
        lines.append(f"warning: {w}")
    return "\n".join(lines)


def _campaign_lines(result) -> list[str]:
    sel, model = result.selected, result.model
    grid = np.asarray(model["creepage"].values, dtype=float)
    L = []
    if result.synthetic:
        L.append(f"**SYNTHETIC CAMPAIGN — not measured data.** The events file ({Path(sel.source).name}) is flagged "
                 "synthetic: every score below validates the pipeline, not the squeal model against the field.")
    else:
        L.append(f"Campaign: {sel.source} (not flagged synthetic).")
    L += ["", f"# Squeal model validation, wheel type {sel.wheel_type}", ""]
    cal = getattr(result, "calibration", None)
    if cal is not None:
        from .calibrated import calibration_headline
        L += [f"**Calibrated model:** {calibration_headline(cal)} The forward model of one parameter set is scored "
              "below (the rows 'model'); the calibration, its posterior and what it cannot explain are in "
              "calibration/summary.md.", ""]
    L += [
          f"- events of type {sel.wheel_type}: {sel.n_events}; assigned: {int(result.events['assigned'].sum())}; "
          f"modelled: {int(result.events['modelled'].sum())}; scored: {result.headline.get('n_scored', 0)}",
          "- assigned modes: " + ", ".join(f"{m} {int(n)}" for m, n in result.assigned.counts.items()),
          f"- model: modal model `{sel.modal_model}`"
          + ("" if getattr(sel, "wheel_modes", None) is None else
             f" of one's own ({sel.wheel_modes.attrs.get('source', 'given in memory')})")
          + f", kH from the load (`{model.attrs.get('load_method')}`), creepage "
          f"prior uniform {100 * grid[0]:.2f}-{100 * grid[-1]:.2f} % on {grid.size} points, speed = event speed "
          f"({paper.get('operating.speed_kmh'):g} km/h if missing), squeal band {model.attrs.get('squeal_band')} Hz",
          f"- classes scored: {', '.join(result.classes)} ('other' = a dominant mode never observed)", ""]
    if result.warnings:
        L += ["## Warnings", ""] + [f"- **warning:** {w}" for w in result.warnings] + [""]
    if result.notes:
        L += ["## Notes", ""] + [f"- {w}" for w in result.notes] + [""]
    L += [f"Log-loss charges an event whose observed mode the model gives probability 0 with -log({LOG_LOSS_FLOOR:g}) "
          f"= {-math.log(LOG_LOSS_FLOOR):.1f} nats (scoring.LOG_LOSS_FLOOR); the model's probabilities come from the "
          "creepage prior only.", ""]
    return L


def _score_lines(result) -> list[str]:
    L = ["## Headline scores (95 % intervals)", "", "| score | model | majority (CV) | logistic D+Q (CV) |",
         "|---|---|---|---|"]
    h, report = result.headline, result.scored.report
    if not (h and report is not None):
        return L + ["| (no scores) | | | |", ""]
    S = report.scores
    for s in ("accuracy", "balanced_accuracy", "kappa", "brier", "log_loss"):
        L.append(f"| {s} | {_ci(score_of(S, 'model', s))} | {_ci(score_of(S, 'majority', s))} | "
                 f"{_ci(score_of(S, 'logistic', s))} |")
    return L + ["", f"Kappa (asymptotic, Fleiss-Cohen-Everitt): {_ci(h['kappa'])}; permutation p-values: accuracy "
                    f"{_fmt(h['permutation_p_accuracy'])}, log-loss {_fmt(h['permutation_p_log_loss'])}; top-label "
                    f"ECE {_fmt(h['ece'])}.", ""]


def _frequency_lines(fe: pd.DataFrame) -> list[str]:
    if not len(fe):
        return []
    L = ["## Frequency (model frequency of the assigned mode, where the model makes it dominant)", "",
         "| mode | n | missing | bias [Hz] | rms [Hz] |", "|---|---|---|---|---|"]
    for _, r in fe.iterrows():
        L.append(f"| {r['mode']} | {r['n']} | {r['n_missing']} | {_fmt(r['bias_hz'], '.1f')} | "
                 f"{_fmt(r['rms_hz'], '.1f')} |")
    return L + [""]


def _hypothesis_lines(hyp: pd.DataFrame) -> list[str]:
    if not len(hyp):
        return []
    L = ["## Hypotheses", "", "| | hypothesis | effect | p | data | model |", "|---|---|---|---|---|---|"]
    for _, r in hyp.iterrows():
        L.append(f"| {r['hypothesis']} | {r['statement']} | {r['effect_name']} = {_fmt(r['effect'])} "
                 f"[{_fmt(r['ci_low'])}, {_fmt(r['ci_high'])}] | {_fmt(r['p_value'])} | {r['conclusion']} | "
                 f"{r['model_says'] or '-'} |")
    return L + [""]


def _regression_lines(analysis) -> list[str]:
    mt = analysis.get("modal_test_check")
    if mt is None or not len(mt):
        return []
    L = ["## Regression checks", ""]
    for _, r in mt.iterrows():
        L.append("- " + ", ".join(f"{k}: {_fmt(v) if isinstance(v, (float, np.floating)) else v}"
                                  for k, v in r.items() if k in mt.columns[:8]))
    return L + [""]


def summary_markdown(result) -> str:
    """``summary.md``: the campaign, warnings and notes, headline scores, frequency errors, hypotheses, checks.

    Parameters
    ----------
    result : ValidationResult
        What :func:`workbench.campaign.validate.validate` computed.

    Returns
    -------
    str
        Markdown whose first line says SYNTHETIC when the events file is flagged synthetic.
    """
    L = (_campaign_lines(result) + _score_lines(result) + _frequency_lines(result.scored.frequency_error)
         + _hypothesis_lines(result.tested.table) + _regression_lines(result.regressed.analysis))
    L += ["Files: events.csv, model.nc, scores.csv, confusion.csv, reliability.csv, hypotheses.csv, fits.csv and "
          "the figures in this directory."]
    return "\n".join(L) + "\n"
