"""Generated reports: the paper comparison table (every quantitative claim of the paper against the workbench).

``paper_comparison(case)`` evaluates each claim of the paper on a case (default: the paper's case with the
shipped, FE-derived wheel modal model) and returns a table with columns ``claim``, ``section``, ``paper``,
``ours``, ``agree`` and ``note``.  The claims are data: ``data/paper/claims.toml`` holds every claim with its
section, the value the paper prints (or the key of the paper file that has it), the tolerance of the comparison
and the note (:func:`claims`); one evaluator per claim (``_EVALUATORS``) computes what the case gives, and one
loop fills the table.  ``agree`` is decided by the stated tolerance; ``note`` says which input the result is
sensitive to where it disagrees.  Nothing is tuned: a disagreement is a finding.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd
import xarray as xr

from . import paper
from .case import SquealCase, paper_case
from .labels import split_wave
from .squeal.directions import sectors
from .squeal.mechanism import FIG11_WINDOW
from .squeal.stability import CHART_CREEPAGE, STABLE, dominance_regions
from .wheel_model import build_wheel_modes

__all__ = ["paper_comparison", "paper_comparison_both", "comparison_markdown", "write_comparison", "Claim",
           "Finding", "claims", "fig11_window"]

CREEPAGE = CHART_CREEPAGE        # the charts of Figs. 10/15 (fraction)
_CARDINAL = (0.0, 90.0, 180.0, 270.0)       # deg: the directions at which the direction maps are reported


@dataclass(frozen=True)
class Claim:
    """One claim of the paper (a ``[[claim]]`` of ``data/paper/claims.toml``).

    Parameters
    ----------
    id : str
        The evaluator's name.
    claim, section, paper, note : str
        The row's texts (``note`` may hold ``{name}`` fields the evaluator fills).
    value : tuple of float
        The number(s) the paper prints (SI; phases and directions in degrees, as printed).
    tolerance : tuple of float
        The tolerance(s) of the comparison, in the unit of ``value``.
    options : dict
        Further parameters of the comparison.
    """

    id: str
    claim: str
    section: str
    paper: str
    value: tuple = ()
    tolerance: tuple = ()
    note: str = ""
    options: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Finding:
    """What an evaluator found for one claim.

    Parameters
    ----------
    ours : str
        The workbench's result as text.
    agree : bool or None
        Within the tolerance; None: not decidable automatically.
    fields : dict
        Texts for the ``{name}`` fields of the claim's note.
    """

    ours: str
    agree: bool | None
    fields: dict = field(default_factory=dict)


def claims() -> list[Claim]:
    """The claims of ``data/paper/claims.toml``, values resolved (``value_from`` read from the paper files).

    Returns
    -------
    list of Claim
        In the order of the comparison table.
    """
    out = []
    for entry in paper.section("claims")["claim"]:
        entry = dict(entry)
        if "value_from" in entry:
            entry["value"] = tuple(float(paper.get(key)) for key in entry.pop("value_from"))
        known = {"id", "claim", "section", "paper", "value", "tolerance", "note"}
        options = {k: v for k, v in entry.items() if k not in known}
        out.append(Claim(**{k: (tuple(v) if k in ("value", "tolerance") else v) for k, v in entry.items()
                            if k in known}, options=options))
    return out


def fig11_window(frequency_2c: float) -> tuple[float, float]:
    """The window of Fig. 11 moved with the model's (2,C) frequency.

    Parameters
    ----------
    frequency_2c : float
        The (2,C) frequency [Hz] of the modal model.

    Returns
    -------
    tuple of float
        (lo, hi) [Hz]: Fig. 11's window around the paper's FE (2,C) frequency (Table 2), shifted by the
        difference.
    """
    f_paper = float(paper.modal_test()["frequency_fe"].sel(mode="(2,C)"))
    return frequency_2c - (f_paper - FIG11_WINDOW[0]), frequency_2c + (FIG11_WINDOW[1] - f_paper)


def _fmt(x, digits=1):
    """Fixed-point text of x; rounding first so that -0.0 (a phase at round-off level) prints as 0.0."""
    if x is None or not np.isfinite(x):
        return "n/a"
    return f"{round(float(x), digits) + 0.0:.{digits}f}"


def _regions_text(regions: pd.DataFrame) -> str:
    parts = [f"{r['mode']} {r['start [%]']:.3f}-{r['end [%]']:.3f} %" for _, r in regions.iterrows()]
    return "; ".join(parts)


def _range_of(regions: pd.DataFrame, mode: str):
    sel = regions[regions["mode"] == mode]
    if sel.empty:
        return None
    return float(sel["start [%]"].min()), float(sel["end [%]"].max())


def _range_text(r) -> str:
    return "never" if r is None else f"{r[0]:.3f}-{r[1]:.3f} %"


def _sectors_deg(dmap: xr.Dataset) -> pd.DataFrame:
    """``sectors`` of a direction map with the directions in degrees (rounded off at 1e-9 deg)."""
    sec = sectors(dmap)
    for col in ("phi_start", "phi_end", "width"):
        sec[col] = np.round(np.rad2deg(sec[col].to_numpy(float)), 9)
    return sec


def _sector_list(sec: pd.DataFrame) -> str:
    return ", ".join(f"{r.phi_start:.0f}-{r.phi_end:.0f}" for r in sec.itertuples())


def _critical(dmap: xr.Dataset, phi_deg: float) -> xr.Dataset:
    return dmap.sel(phi=np.deg2rad(phi_deg), method="nearest")


def _near(phase, target, tol) -> bool:
    """Every phase [deg] within ``tol`` [deg] of its target [deg] (modulo 360)."""
    return bool(np.all(np.abs((np.asarray(phase) - np.asarray(target) + 180.0) % 360.0 - 180.0) <= tol))


@dataclass(frozen=True)
class _Evidence:
    """Everything the claims are evaluated on, computed once per case."""

    case: SquealCase
    creepage: np.ndarray
    terms: xr.Dataset
    mechanism: xr.Dataset
    regions: dict            # kH [N/m] -> dominance_regions of the chart at that kH
    negative: xr.Dataset     # the chart at the negative creepages of the "negative_creepage" claim
    still: xr.Dataset        # direction map of the non-rotating wheel
    rotating: xr.Dataset     # direction map of the rotating wheel


def _evidence(case: SquealCase, creepage, table: list[Claim], say: Callable) -> _Evidence:
    say("Fig. 11 terms")
    f2c = float(case.wheel_modes["frequency"].sel(mode="(2,C)"))
    terms = case.term_bode(window=fig11_window(f2c))
    say("Sec. 6 mechanism")
    mech = case.mechanism()
    regions = {}
    for kh in (paper.get("contact.paper_cases.kh_high"), paper.get("contact.paper_cases.kh_low")):
        say(f"stability chart kH = {kh:.0e}")
        regions[kh] = dominance_regions(case.replace(kh=kh).stability_chart(creepage))
    low, high = next(c for c in table if c.id == "negative_creepage").options["creepage_range"]
    negative = case.stability_chart(-creepage[(creepage > low) & (creepage < high)])
    say("direction maps")
    return _Evidence(case, creepage, terms, mech, regions, negative, case.direction_map(stationary=True),
                     case.direction_map(stationary=False))


# ---------------------------------------------------------------------------------------------- the evaluators
def _adhesion_optimum(ev: _Evidence, c: Claim) -> Finding:
    lam, _ = ev.case.creep.optimum()
    return Finding(f"{lam * 100:.3f} %", abs(lam - c.value[0]) <= c.tolerance[0])


def _steepest_gradient(ev: _Evidence, c: Claim) -> Finding:
    lam, grad = ev.case.creep.steepest_falling_gradient()
    return Finding(f"{grad:.2f} at {lam * 100:.3f} %",
                   abs(grad - c.value[0]) <= c.tolerance[0] and abs(lam - c.value[1]) <= c.tolerance[1])


def _kl1_over_kh(ev: _Evidence, c: Claim) -> Finding:
    kl = ev.case.contact.k_longitudinal / ev.case.contact.kh
    return Finding(f"{kl:.3f}", abs(kl - c.value[0]) <= c.tolerance[0])


def _frequencies(values, c: Claim, **fields) -> Finding:
    return Finding(", ".join(_fmt(x) for x in values) + " Hz",
                   bool(np.all(np.abs(np.asarray(values) - np.asarray(c.value)) <= c.tolerance[0])), fields)


def _wave_resonances_2c(ev: _Evidence, c: Claim) -> Finding:
    f2c = float(ev.case.wheel_modes["frequency"].sel(mode="(2,C)"))
    f_paper = float(paper.modal_test()["frequency_fe"].sel(mode="(2,C)"))
    return _frequencies(ev.terms["resonance_frequency"].values[:2], c, f2c=f"{f2c:.1f}", f2c_paper=f"{f_paper:g}")


def _antiresonances_2c(ev: _Evidence, c: Claim) -> Finding:
    return _frequencies(ev.terms["antiresonance_frequency"].values[:2], c)


def _phases(values_rad, c: Claim) -> Finding:
    deg = np.rad2deg(np.asarray(values_rad, dtype=float))
    return Finding(", ".join(_fmt(x) for x in deg) + " deg", _near(deg, c.value, c.tolerance[0]))


def _term1_phase(ev, c):
    return _phases(ev.terms["term1_phase_at_resonance"].values[:2], c)


def _term2_phase(ev, c):
    return _phases(ev.terms["term2_phase_at_resonance"].values[:2], c)


def _term3_phase(ev, c):
    return _phases(ev.terms["term3_phase_at_antiresonance"].values[:2], c)


def _unstable_frequency(ev: _Evidence, c: Claim) -> Finding:
    f = ev.mechanism.attrs["frequency_unstable"]
    return Finding(f"{f:.1f} Hz", abs(f - c.value[0]) <= c.tolerance[0])


def _force_ratio(ev: _Evidence, c: Claim) -> Finding:
    r = ev.mechanism.attrs["force_ratio"]
    return Finding(f"{r:.1f}", abs(r - c.value[0]) / c.value[0] <= c.tolerance[0])


def _phase_b(ev: _Evidence, c: Claim) -> Finding:
    return _phases([ev.mechanism.attrs["phase_B"]], c)


def _receptance_phases(ev: _Evidence, c: Claim) -> Finding:
    a = ev.mechanism.attrs
    return _phases([a["phase_neg_alpha31"], a["phase_alpha33"]], c)


def _energy_flow(ev: _Evidence, c: Claim) -> Finding:
    positive = ev.mechanism.attrs["energy_flow_sign"] > 0
    return Finding("positive" if positive else "negative", positive)


def _region(ev: _Evidence, c: Claim, kh_key: str, mode: str) -> tuple:
    regions = ev.regions[paper.get(kh_key)]
    return _range_of(regions, mode), _regions_text(regions)


def _ends_agree(r, c: Claim) -> bool:
    lo, hi = (100.0 * x for x in c.value)
    tol = 100.0 * c.tolerance[0]
    return abs(r[0] - lo) <= tol and abs(r[1] - hi) <= tol


def _region_2c_kh_high(ev: _Evidence, c: Claim) -> Finding:
    r, text = _region(ev, c, "contact.paper_cases.kh_high", "(2,C)B")
    return Finding(_range_text(r), None if r is None else _ends_agree(r, c), {"regions": text})


def _region_0c_kh_high(ev: _Evidence, c: Claim) -> Finding:
    r, _ = _region(ev, c, "contact.paper_cases.kh_high", "(0,C)")
    above = np.sort(ev.creepage[ev.creepage > c.value[0]])
    first = 100.0 * float(above[0]) if above.size else np.nan
    return Finding(_range_text(r), None if r is None else abs(r[0] - first) <= 100.0 * c.tolerance[0])


def _region_7r_kh_low(ev: _Evidence, c: Claim) -> Finding:
    r, text = _region(ev, c, "contact.paper_cases.kh_low", "(7,R)B")
    return Finding(_range_text(r), False if r is None else _ends_agree(r, c), {"regions": text})


def _never_7r_kh_high(ev: _Evidence, c: Claim) -> Finding:
    r, _ = _region(ev, c, "contact.paper_cases.kh_high", "(7,R)B")
    return Finding(_range_text(r), r is None)


def _never_6r(ev: _Evidence, c: Claim) -> Finding:
    found = [_range_of(r, "(6,R)B") or _range_of(r, "(6,R)F") for r in ev.regions.values()]
    never = all(x is None for x in found)
    return Finding("never" if never else "dominant somewhere", never)


def _negative_creepage(ev: _Evidence, c: Claim) -> Finding:
    modes = set(np.unique(ev.negative["dominant_squeal_mode"].values.astype(str))) - {STABLE}
    low, high = c.options["creepage_range"]
    return Finding(", ".join(sorted(modes)) or STABLE, "(2,C)F" in modes,
                   {"low": f"{100 * low:g}", "high": f"{100 * high:g}"})


def _non_rotating_sectors(ev: _Evidence, c: Claim) -> Finding:
    still = ev.still
    sec = _sectors_deg(still)
    unstable = sec[sec["mode"] != STABLE]
    around = c.value[0]
    mu_max = float(still["mu"].max())
    agree = (bool(len(unstable))
             and all(r.phi_start <= around <= r.phi_end or r.phi_start > r.phi_end for r in unstable.itertuples())
             and all(_critical(still, p)["critical_friction"].item() > mu_max for p in _CARDINAL if p != around))
    critical = ", ".join(f"{_critical(still, p)['critical_friction'].item():.3g}" for p in _CARDINAL)
    return Finding(_sector_list(unstable) or "none", agree, {"critical": critical})


def _rotating_stable_sector(ev: _Evidence, c: Claim) -> Finding:
    sec = _sectors_deg(ev.rotating)
    stable = sec[sec["mode"] == STABLE]
    around = c.value[0]
    at = _critical(ev.rotating, around)
    agree = bool(len(stable)) and all(r.phi_start <= around <= r.phi_end for r in stable.itertuples())
    return Finding(_sector_list(stable) or "none", agree,
                   {"critical": f"{at['critical_friction'].item():.3g}", "mode": at["critical_mode"].item()})


def _rotating_2c_sectors(ev: _Evidence, c: Claim) -> Finding:
    sec = _sectors_deg(ev.rotating)
    two_c = sec[[split_wave(m)[0] == "(2,C)" for m in sec["mode"].astype(str)]]
    return Finding(_sector_list(two_c) or "none", None)


_EVALUATORS: dict[str, Callable[[_Evidence, Claim], Finding]] = {
    "adhesion_optimum": _adhesion_optimum, "steepest_gradient": _steepest_gradient, "kl1_over_kh": _kl1_over_kh,
    "wave_resonances_2C": _wave_resonances_2c, "antiresonances_2C": _antiresonances_2c,
    "term1_phase": _term1_phase, "term2_phase": _term2_phase, "term3_phase": _term3_phase,
    "unstable_frequency": _unstable_frequency, "force_ratio": _force_ratio, "phase_B": _phase_b,
    "receptance_phases": _receptance_phases, "energy_flow": _energy_flow,
    "region_2C_kh_high": _region_2c_kh_high, "region_0C_kh_high": _region_0c_kh_high,
    "region_7R_kh_low": _region_7r_kh_low, "never_7R_kh_high": _never_7r_kh_high, "never_6R": _never_6r,
    "negative_creepage": _negative_creepage, "non_rotating_sectors": _non_rotating_sectors,
    "rotating_stable_sector": _rotating_stable_sector, "rotating_2C_sectors": _rotating_2c_sectors,
}


def paper_comparison(case: SquealCase | None = None, creepage=CREEPAGE, progress=None) -> pd.DataFrame:
    """Every quantitative claim of the paper (``data/paper/claims.toml``) against a case.

    Parameters
    ----------
    case : SquealCase, optional
        Default :func:`workbench.case.paper_case`.
    creepage : array_like
        The creepage sweep [1] (fraction) of the stability charts.
    progress : callable, optional
        ``progress(message)`` before each computation.

    Returns
    -------
    pandas.DataFrame
        One row per claim: ``claim``, ``section``, ``paper``, ``ours``, ``agree`` (True, False or None: not
        decidable automatically), ``note``.
    """
    case = case if case is not None else paper_case()
    table = claims()
    ev = _evidence(case, np.asarray(creepage, dtype=float), table, progress or (lambda msg: None))
    rows = []
    for claim in table:
        found = _EVALUATORS[claim.id](ev, claim)
        rows.append({"claim": claim.claim, "section": claim.section, "paper": claim.paper, "ours": found.ours,
                     "agree": None if found.agree is None else bool(found.agree),
                     "note": claim.note.format(**found.fields)})
    return pd.DataFrame(rows, columns=["claim", "section", "paper", "ours", "agree", "note"])


def paper_comparison_both(case: SquealCase | None = None, creepage=CREEPAGE, progress=None) -> pd.DataFrame:
    """The comparison for a case and for the same FE model with the paper's FE frequencies of Table 2.

    The second set ("paper_fe") isolates what our mode shapes and modal masses do from what the frequencies do.

    Parameters
    ----------
    case : SquealCase, optional
        Default: the shipped model, measured frequencies.
    creepage : array_like
        The creepage sweep [1] (fraction) of the stability charts.
    progress : callable, optional
        ``progress(message)`` before each computation.

    Returns
    -------
    pandas.DataFrame
        :func:`paper_comparison` with the extra columns ``ours (paper FE f)`` and ``agree (paper FE f)``.
    """
    case = case if case is not None else paper_case()
    main = paper_comparison(case, creepage, progress)
    ref = paper_comparison(case.replace(wheel_modes=build_wheel_modes(frequencies="paper_fe")), creepage, progress)
    main.insert(main.columns.get_loc("note"), "ours (paper FE f)", ref["ours"].values)
    main.insert(main.columns.get_loc("note"), "agree (paper FE f)", ref["agree"].values)
    return main


def _yes_no(x) -> str:
    return "-" if x is None or (isinstance(x, float) and np.isnan(x)) else ("yes" if x else "no")


def comparison_markdown(table: pd.DataFrame) -> str:
    """The comparison as a markdown table (agree columns as yes/no/-; '|' inside cells escaped)."""
    cols = list(table.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, r in table.iterrows():
        cells = [_yes_no(r[c]) if c.startswith("agree") else str(r[c]) for c in cols]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"


def write_comparison(table: pd.DataFrame, out_dir) -> tuple[Path, Path]:
    """Write the comparison as CSV and markdown (``paper_comparison.csv``, ``paper_comparison.md``)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv = out / "paper_comparison.csv"
    table.to_csv(csv, index=False)
    md = out / "paper_comparison.md"
    md.write_text(comparison_markdown(table))
    return csv, md


README_START = "<!-- paper-comparison:start (generated by: python -m workbench.report --readme) -->"
README_END = "<!-- paper-comparison:end -->"


def readme_section(table: pd.DataFrame) -> str:
    return f"{README_START}\n{comparison_markdown(table)}{README_END}"


def update_readme(path, table: pd.DataFrame | None = None) -> bool:
    """Replace the paper-comparison section of the README with a freshly generated table; True if it changed."""
    path = Path(path)
    text = path.read_text()
    if README_START not in text or README_END not in text:
        raise ValueError(f"{path} has no paper-comparison markers")
    table = paper_comparison_both() if table is None else table
    head, rest = text.split(README_START, 1)
    _, tail = rest.split(README_END, 1)
    new = head + readme_section(table) + tail
    path.write_text(new)
    return new != text


if __name__ == "__main__":  # pragma: no cover
    import sys
    if "--readme" in sys.argv:
        changed = update_readme(Path(__file__).resolve().parents[1] / "README.md")
        print("README.md updated" if changed else "README.md already up to date")
