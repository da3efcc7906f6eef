"""Wheelset section of the wheel FE report: (0,C) from the wheelset FE, the updating against Table 2, mode families
by shape, unobserved modes, psi across the tread (``workbench wheel-report``).

A report (layer "reports" of docs/architecture.md) on the wheelset FE of ``workbench.wheelfe`` (``wheelset``,
``wheelset_model``, ``families``, ``tread``, ``wheelset_update``):

* **(0,C)**: the wheelset torsion of the FE (``wheelset.torsion_mode``, free-free) with its modal mass at the contact
  from the FE shape, against the measured 111.3 Hz (Table 2) and against the rigid-disc rule ``2 J / R^2`` (J the
  polar inertia of one wheel, R the contact radius), for the default geometry (``WheelsetGeometry()``) and for the
  updated one.
* **Updating**: the shipped result ``data/wheel/wheelset_update.json`` (``wheelset_update.save_update``; the report
  loads it, ``rerun=True`` runs ``update_wheelset`` again) per Table 2 mode next to the paper's FE, RMS and max over
  the 23 modes (not (0,C)), and what limits it: linearised at the end point (the updating's final Jacobian J and
  residuals r in scaled parameters, 1 = a parameter's range), the best step within the bounds
  (``scipy.optimize.lsq_linear``, bounded linear least squares) and the pairs of modes that fight: two modes whose
  Jacobian rows are nearly parallel (cosine ``c``) but whose residuals need opposite changes (``c r_i r_j < 0``),
  so that every parameter step that reduces one error increases the other.
* **Families**: every radial (n,R), (n,R)#k and axial (n,1) mode of the updated wheelset's modal model (n >= 2, to
  6.2 kHz) with the shape measures of ``families.mode_families`` (kinetic and strain energy shares of rim, web and
  hub, the best MAC with the analytic ring-web-hub families, the radial apparent mass ``m / psi3^2`` at the tread
  and the peak height and prominence in the radial and axial point receptances at the contact, zeta = 1e-3), the
  Table 2 mode it is matched to (the updating's shape-tracked identification, rule "given") and a verdict: a mode
  not in Table 2 whose prominence in a point receptance reaches ``families.PROMINENCE_DB`` is a clear peak the modal
  test would have had to miss (listed as unobserved, ``families.unobserved_modes``).
* **Tread**: psi and the modal mass at the contact from 60 to 130 mm from the back of the flange for the key modes
  (``fe_modal_model(...).psi_tread``, ``modal_mass_tread``).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.optimize import lsq_linear

from . import datasets, paper
from .wheelfe.families import PROMINENCE_DB
from .wheelfe.wheelset_model import fe_modal_evidence
from .wheelfe.wheelset_update import WheelsetUpdate, load_update, update_wheelset

__all__ = ["WHEELSET_UPDATE", "TREAD_MODES", "TREAD_OFFSETS", "UPDATE_OPTIONS", "WheelsetReport", "wheelset_report",
           "linearised_limits", "fighting_pairs", "wheelset_markdown", "wheelset_tables"]

#: Registry name of the shipped updating result.
WHEELSET_UPDATE = "wheel/wheelset_update.json"
#: Modes of the psi-across-the-tread table (the squeal modes of Sec. 5.1 and the FE's rim-rotation (6,R)#2).
TREAD_MODES = ("(2,C)", "(6,R)", "(7,R)", "(6,R)#2", "(7,R)#2")
#: Lateral contact positions [m] from the back of the flange of the tread table.
TREAD_OFFSETS = (0.060, 0.070, 0.080, 0.090, 0.100, 0.105, 0.110, 0.120, 0.130)
#: Options of the updating run that made the shipped result (``update_wheelset``).
UPDATE_OPTIONS = dict(rule="receptance", element_size=0.012, n_start=48, seed=0, max_nfev=25)
_FAMILY_COLUMNS = ["ke_rim", "ke_web", "ke_hub", "ke_axle", "se_rim", "se_web", "se_hub", "best_template", "best_mac",
                   "m_radial", "m_axial", "peak_radial_dB", "prominence_radial_dB", "prominence_axial_dB",
                   "prominence_circumferential_dB"]


def _rms(e) -> float:
    e = np.asarray(e, float)
    e = e[np.isfinite(e)]
    return float(np.sqrt(np.mean(e**2))) if e.size else float("nan")


@dataclass(frozen=True)
class WheelsetReport:
    """The wheelset section's tables (module docstring); frequencies [Hz], masses [kg], errors [%]."""

    torsion: pd.DataFrame       # geometry: f_fe, f_measured, error_pct, modal_mass, two_j_r2, mass_ratio
    modes: pd.DataFrame         # per Table 2 mode: measured, paper FE, ours before/after, errors, linearised best
    stats: dict                 # rms/max (and mode of the max) before, after, paper's FE, linearised best
    parameters: pd.DataFrame    # parameter: start, final, lower, upper, at_bound
    sensitivity: pd.DataFrame   # parameter: d error (2,0) / (2,1) per range, linearised best step
    fights: pd.DataFrame        # mode pairs that fight
    families: pd.DataFrame      # labels with their shape measures (updated wheelset)
    unobserved: pd.DataFrame    # unobserved modes with strong contact participation (updated wheelset)
    unobserved_default: str     # the same list for the default geometry
    tread: pd.DataFrame         # psi and modal mass across the tread
    update: WheelsetUpdate = field(repr=False)
    source: str = ""            # where the updating result comes from
    seconds: float = 0.0


def linearised_limits(update: WheelsetUpdate, exclude=("(0,C)",)) -> dict:
    """The best linearised step within the bounds from the updating's end point (module docstring).

    Parameters
    ----------
    update : WheelsetUpdate
        The updating result (final Jacobian and residuals in scaled parameters).
    exclude : sequence of str
        Labels left out of the objective (default the (0,C) torsion, as the RMS).

    Returns
    -------
    dict
        ``errors_pct`` (per label: the linearised best residual [%]), ``rms``, ``max`` [%], ``step`` (per parameter,
        in ranges), ``sensitivity`` (DataFrame: 100 J rows of (2,0) and (2,1) per parameter range [%]).
    """
    labels = list(update.labels)
    J, r = np.asarray(update.jacobian, float), np.asarray(update.residuals, float)
    x = (np.array([update.final[p] for p in update.parameters]) - update.lower) / (update.upper - update.lower)
    rows = [k for k, lab in enumerate(labels) if lab not in set(exclude)]
    best = lsq_linear(J[rows], -r[rows], bounds=(-x, 1 - x))
    lin = r + J @ best.x
    sens = pd.DataFrame({f"d_err_{m}_pct_per_range": 100 * J[labels.index(m)] for m in ("(2,0)", "(2,1)")
                         if m in labels}, index=pd.Index(update.parameters, name="parameter"))
    sens["linearised_best_step_ranges"] = best.x
    e = 100 * lin[rows]
    return dict(errors_pct=dict(zip(labels, 100 * lin)), rms=_rms(e), max=float(np.max(np.abs(e))),
                step=dict(zip(update.parameters, best.x)), sensitivity=sens)


def fighting_pairs(update: WheelsetUpdate, min_cos: float = 0.5, min_error_pct: float = 3.0,
                   exclude=("(0,C)",), top: int = 10) -> pd.DataFrame:
    """Pairs of modes whose errors the parameters cannot reduce together (module docstring).

    Parameters
    ----------
    update : WheelsetUpdate
        The updating result.
    min_cos : float
        Threshold [1] of ``-c sign(r_i r_j)`` (c the cosine of the two Jacobian rows).
    min_error_pct : float
        Only modes whose final |error| reaches this [%].
    exclude : sequence of str
        Labels left out.
    top : int
        At most this many pairs, the largest |r_i| + |r_j| first.

    Returns
    -------
    pandas.DataFrame
        Columns mode_a, mode_b, error_a_pct, error_b_pct, cos (of the Jacobian rows), fight (= -cos sign(r_a r_b)).
    """
    labels = list(update.labels)
    J, r = np.asarray(update.jacobian, float), np.asarray(update.residuals, float)
    keep = [k for k, lab in enumerate(labels) if lab not in set(exclude) and 100 * abs(r[k]) >= min_error_pct]
    rows = []
    for a in range(len(keep)):
        for b in range(a + 1, len(keep)):
            i, j = keep[a], keep[b]
            na, nb = np.linalg.norm(J[i]), np.linalg.norm(J[j])
            if na == 0 or nb == 0:
                continue
            c = float(J[i] @ J[j] / (na * nb))
            fight = -c * np.sign(r[i] * r[j])
            if fight >= min_cos:
                rows.append(dict(mode_a=labels[i], mode_b=labels[j], error_a_pct=100 * r[i], error_b_pct=100 * r[j],
                                 cos=c, fight=fight, weight=abs(r[i]) + abs(r[j])))
    cols = ["mode_a", "mode_b", "error_a_pct", "error_b_pct", "cos", "fight"]
    if not rows:
        return pd.DataFrame(columns=cols)
    return pd.DataFrame(rows).sort_values("weight", ascending=False).head(top)[cols].reset_index(drop=True)


def _torsion_row(name: str, model, f_measured: float) -> dict:
    f, m = float(model.attrs["mode_0C_frequency_fe"]), float(model.attrs["mode_0C_modal_mass_fe"])
    two_j = 2 * float(model.attrs["polar_inertia"]) / float(model.attrs["contact_r"]) ** 2
    return dict(geometry=name, f_fe=f, f_measured=f_measured, error_pct=100 * (f / f_measured - 1), modal_mass=m,
                two_j_r2=two_j, mass_ratio=m / two_j)


def _families(ev) -> tuple[pd.DataFrame, pd.DataFrame]:
    model, fam = ev.model, ev.families
    to_model = dict(zip([str(x) for x in model.fe_label.values], [str(x) for x in model.mode.values]))
    table2 = dict(zip([str(x) for x in model.fe_label.values], [str(x) for x in model.table2.values]))
    rows = []
    for lab, r in fam.iterrows():
        if r["n"] < 2 or r["frequency"] > 6.2e3:
            continue
        mlab = to_model.get(lab, lab)
        kind = r["family"]
        is_r1 = kind == "radial" or (kind == "axial" and "," in mlab and mlab.split(",")[1].startswith("1"))
        unobs = lab in ev.unobserved.index
        if not (is_r1 or unobs):
            continue
        t2 = table2.get(lab, "")
        clear = [d for d in ("circumferential", "axial", "radial") if r[f"prominence_{d}_dB"] >= PROMINENCE_DB]
        if t2:
            verdict = f"Table 2 {t2}"
        elif clear:
            verdict = f"UNOBSERVED: clear peak ({', '.join(clear)})"
        else:
            verdict = "no clear peak (could be missed)"
        rows.append(dict(mode=mlab, fe_label=lab, n=int(r["n"]), frequency=float(r["frequency"]), table2=t2,
                         **{c: r[c] for c in _FAMILY_COLUMNS if c in r}, verdict=verdict))
    out = pd.DataFrame(rows).sort_values(["n", "frequency"]).reset_index(drop=True)
    un = out[out["verdict"].str.startswith("UNOBSERVED")].reset_index(drop=True)
    return out, un


def _tread(model) -> pd.DataFrame:
    rows = []
    for m in [x for x in TREAD_MODES if x in model.mode.values]:
        for y in TREAD_OFFSETS:
            sel = dict(mode=m)
            p = model.psi_tread.sel(**sel).sel(offset=y, method="nearest").transpose("direction").values
            mass = float(model.modal_mass_tread.sel(**sel).sel(offset=y, method="nearest"))
            rows.append(dict(mode=m, fe_label=str(model.fe_label.sel(mode=m).values), offset_mm=round(1e3 * y, 1),
                             psi1=p[0], psi2=p[1], psi3=p[2], modal_mass=mass,
                             m_circumferential=mass / p[0] ** 2 if p[0] else np.inf,
                             m_radial=mass / p[2] ** 2 if p[2] else np.inf))
    return pd.DataFrame(rows)


def wheelset_report(rerun: bool = False, update: WheelsetUpdate | None = None, log=None) -> WheelsetReport:
    """The wheelset section (module docstring).

    Parameters
    ----------
    rerun : bool
        Run the updating again (``update_wheelset`` with ``UPDATE_OPTIONS``, 5-20 minutes) instead of loading the
        shipped ``data/wheel/wheelset_update.json``.
    update : WheelsetUpdate, optional
        An updating result to report instead (overrides ``rerun``).
    log : callable, optional
        Progress lines of a rerun.

    Returns
    -------
    WheelsetReport
        The tables of the section.
    """
    t0 = time.perf_counter()
    test = paper.modal_test()
    meas = test.frequency_measured.to_series()
    if update is not None:
        upd, source = update, "given"
    elif rerun:
        upd = update_wheelset(meas.to_dict(), log=log, **UPDATE_OPTIONS)
        source = "rerun (update_wheelset, " + ", ".join(f"{k}={v}" for k, v in UPDATE_OPTIONS.items()) + ")"
    else:
        upd, source = load_update(datasets.fetch(WHEELSET_UPDATE)), f"data/{WHEELSET_UPDATE} (shipped)"
    ev0 = fe_modal_evidence(rule="receptance")
    ev1 = fe_modal_evidence(upd.geometry, upd.material, rule="given",
                            fe_frequencies=upd.table["fe_final"].astype(float).to_dict())
    f0c = float(meas["(0,C)"])
    torsion = pd.DataFrame([_torsion_row("default (WheelsetGeometry())", ev0.model, f0c),
                            _torsion_row("updated (wheelset_update.json)", ev1.model, f0c)])
    lim = linearised_limits(upd)
    t = upd.table
    labels = [str(x) for x in test.mode.values]
    paper_fe = test.frequency_fe.to_series()
    a1 = ev1.assignment
    modes = pd.DataFrame(dict(
        mode=labels, measured=[float(meas[k]) for k in labels], paper_fe=[float(paper_fe[k]) for k in labels],
        paper_error_pct=[100 * (float(paper_fe[k]) / float(meas[k]) - 1) for k in labels],
        fe_before=[float(t.loc[k, "fe_start"]) for k in labels],
        error_before_pct=[float(t.loc[k, "error_start_pct"]) for k in labels],
        fe_after=[float(t.loc[k, "fe_final"]) for k in labels],
        error_after_pct=[float(t.loc[k, "error_final_pct"]) for k in labels],
        linearised_best_pct=[lim["errors_pct"][k] for k in labels],
        fe_after_8mm=[float(a1.loc[k, "f_fe"]) if k in a1.index else np.nan for k in labels],
        error_after_8mm_pct=[float(a1.loc[k, "error_pct"]) if k in a1.index else np.nan for k in labels],
        fe_mode=[str(t.loc[k, "fe_mode"]) for k in labels], in_rms=[k != "(0,C)" for k in labels]))
    sub = modes[modes["in_rms"]]

    def stat(col):
        e = sub[col].to_numpy(float)
        k = int(np.nanargmax(np.abs(e)))
        return dict(rms=_rms(e), max=float(np.abs(e[k])), max_mode=str(sub["mode"].iloc[k]))

    stats = {name: stat(col) for name, col in (("before", "error_before_pct"), ("after", "error_after_pct"),
                                               ("paper", "paper_error_pct"), ("linearised", "linearised_best_pct"),
                                               ("after_8mm", "error_after_8mm_pct"))}
    at = set(upd.at_bound())
    parameters = pd.DataFrame(dict(parameter=list(upd.parameters), start=[upd.start[p] for p in upd.parameters],
                                   final=[upd.final[p] for p in upd.parameters], lower=upd.lower, upper=upd.upper,
                                   at_bound=[p in at for p in upd.parameters]))
    fams, un = _families(ev1)
    un0 = ", ".join(_families(ev0)[1]["mode"])
    return WheelsetReport(torsion=torsion, modes=modes, stats=stats, parameters=parameters,
                          sensitivity=lim["sensitivity"].reset_index(), fights=fighting_pairs(upd), families=fams,
                          unobserved=un, unobserved_default=un0, tread=_tread(ev1.model), update=upd, source=source,
                          seconds=time.perf_counter() - t0)


def _md(df: pd.DataFrame, fmt: str = ".2f") -> str:
    """Markdown table; frequencies [Hz] with one decimal, other floats with ``fmt``."""
    cols = [str(c) for c in df.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for _, r in df.iterrows():
        cells = []
        for c in df.columns:
            v = r[c]
            if isinstance(v, (bool, np.bool_)):
                cells.append("yes" if v else "")
            elif isinstance(v, (float, np.floating)):
                f = ".1f" if str(c) in _HZ else fmt
                cells.append("" if not np.isfinite(v) else format(v, f))
            else:
                cells.append(str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


_HZ = {"frequency", "f_fe", "f_measured", "measured", "paper_fe", "fe_before", "fe_after", "fe_after_8mm",
       "modal_mass", "two_j_r2", "m_radial", "m_axial", "m_circumferential", "offset_mm"}


def wheelset_tables(rep: WheelsetReport) -> dict:
    """The section's CSV tables by file name (wheelset_*.csv).

    Parameters
    ----------
    rep : WheelsetReport
        The section.

    Returns
    -------
    dict
        file name -> (DataFrame, list of header lines).
    """
    s = rep.stats
    return {
        "wheelset_torsion.csv": (rep.torsion, [
            "(0,C) wheelset torsion of the wheelset FE (free-free, element 8 mm): frequency [Hz] against Table 2, "
            "modal mass at the contact [kg] from the FE shape against 2 J / R^2 (J one wheel's polar inertia)"]),
        "wheelset_update.csv": (rep.modes, [
            f"wheelset updating ({rep.source}) per Table 2 mode [Hz, %]: before = start geometry, after = updated "
            "(element 12 mm, the updating's mesh), _8mm = updated at element 8 mm; linearised_best_pct = best "
            "within the bounds, linearised at the end point; in_rms: in RMS/max (not (0,C))",
            f"RMS {s['before']['rms']:.4f} % -> {s['after']['rms']:.4f} %, max {s['before']['max']:.4f} % -> "
            f"{s['after']['max']:.4f} %; paper's FE RMS {s['paper']['rms']:.4f} %"]),
        "wheelset_parameters.csv": (rep.parameters.merge(rep.sensitivity, on="parameter"), [
            "updating parameters [m; Pa for youngs_modulus]: start, final, bounds; d_err_*: change of the error "
            "[%] per full range (final Jacobian); linearised_best_step_ranges: the linearised best step"]),
        "wheelset_families.csv": (rep.families, [
            "mode families by shape of the updated wheelset (n >= 2, <= 6.2 kHz; radial, (n,1) and unobserved "
            "modes): energy shares (ke_/se_ per region), best MAC with the analytic families, apparent masses "
            f"m_<dir> = m / psi_dir^2 [kg] at the contact, point-receptance peaks [dB re 1 m/N] and prominence [dB] "
            f"(zeta = 1e-3); verdict: UNOBSERVED = not in Table 2 with prominence >= {PROMINENCE_DB:g} dB"]),
        "wheelset_tread.csv": (rep.tread, [
            "psi and modal mass [kg] across the tread (offset from the back of the flange [mm]), updated wheelset; "
            "m_<dir> = modal_mass / psi_dir^2 [kg]"]),
    }


def wheelset_markdown(rep: WheelsetReport) -> str:
    """The section as markdown (module docstring).

    Parameters
    ----------
    rep : WheelsetReport
        The section.

    Returns
    -------
    str
        Markdown text, starting with ``## Wheelset FE``.
    """
    s, u, tor = rep.stats, rep.update, rep.torsion
    d0, d1 = tor.iloc[0], tor.iloc[1]
    lin = s["linearised"]
    out = [
        "## Wheelset FE (axle + both wheels, free-free)",
        "",
        "The axisymmetric harmonic FE of the whole wheelset (`workbench.wheelfe.wheelset`: default wheel section, "
        "`AxleGeometry`, free-free; symmetric and antisymmetric halves).  The (0,C) mode comes from the FE: the "
        "lowest antisymmetric n = 0 circumferential mode (the two wheels twisting against each other about the "
        "axle), its modal mass at the contact from the FE shape.",
        "",
        f"* default geometry: (0,C) **{d0.f_fe:.2f} Hz** (measured {d0.f_measured:.1f} Hz, {d0.error_pct:+.2f} %), "
        f"modal mass at the contact **{d0.modal_mass:.1f} kg** (2 J / R^2 = {d0.two_j_r2:.1f} kg, ratio "
        f"{d0.mass_ratio:.3f})",
        f"* updated geometry: (0,C) **{d1.f_fe:.2f} Hz** ({d1.error_pct:+.2f} %), modal mass **{d1.modal_mass:.1f} "
        f"kg** (2 J / R^2 = {d1.two_j_r2:.1f} kg, ratio {d1.mass_ratio:.3f})",
        "",
        _md(tor),
        "",
        f"### Wheelset updating against Table 2 ({len(u.parameters)} parameters, rule {u.rule})",
        "",
        f"Result: {rep.source}; {u.n_evaluations} FE evaluations in {u.seconds:.0f} s when it was made; "
        f"least_squares: {u.message}.  Latin hypercube of {len(u.lhs) - 1 if u.lhs is not None else 0} points + "
        "the start, then bounded least squares from the best point with the modes tracked by shape (MAC).  The "
        "modal test's 23 modes are fitted with the (0,C) torsion; RMS and max are over the 23 (not (0,C)).",
        "",
        f"* ours: RMS **{s['before']['rms']:.2f} % -> {s['after']['rms']:.2f} %**, max **{s['before']['max']:.2f} % "
        f"({s['before']['max_mode']}) -> {s['after']['max']:.2f} % ({s['after']['max_mode']})** "
        f"(updated geometry at element 8 mm: RMS {s['after_8mm']['rms']:.2f} %, max {s['after_8mm']['max']:.2f} % "
        f"({s['after_8mm']['max_mode']}))",
        f"* paper's FE: RMS {s['paper']['rms']:.2f} %, max {s['paper']['max']:.2f} % ({s['paper']['max_mode']})",
        "* goal of the updating: RMS <= 3.2 %, no mode worse than 8 %: "
        + ("**met**" if s["after"]["rms"] <= 3.2 and s["after"]["max"] <= 8 else "**NOT met**"),
        f"* parameters on a bound at the end: {', '.join(u.at_bound()) or 'none'}",
        "",
        _md(rep.modes.drop(columns=["in_rms"])),
        "",
        _md(rep.parameters, ".5g"),
        "",
        "#### What limits it",
        "",
        "Linearised at the end point (the final finite-difference Jacobian, scaled parameters: 1 = the "
        "parameter's range), the best step within the bounds (bounded linear least squares over the 23 modes) "
        f"reaches RMS **{lin['rms']:.2f} %**, max **{lin['max']:.2f} % ({lin['max_mode']})** (column "
        "`linearised_best_pct` above): " + (
            "even a perfect local search inside the box cannot reach the goal." if lin["rms"] > 3.2 or lin["max"] > 8
            else "linearised, the goal is within reach; the nonlinear search stopped before it."),
        "",
        "The change of the (2,0) and (2,1) errors [%] per full range of each parameter and the linearised best "
        "step [ranges]:",
        "",
        _md(rep.sensitivity, ".3g"),
        "",
        "Modes that fight (their errors need opposite changes but the parameters move them together, or the "
        "reverse: `fight` = -cos(J_a, J_b) sign(r_a r_b) >= 0.5, final |error| >= 3 %):",
        "",
        _md(rep.fights) if len(rep.fights) else "none",
        "",
        "### Mode families by shape (updated wheelset)",
        "",
        "Every radial (n,R), (n,R)#k and axial (n,1) mode (and every unobserved mode) of the updated wheelset, n >= "
        "2, to 6.2 kHz.  `mode` is the label in the modal model (a Table 2 mode takes the measured label), "
        "`fe_label` the classifier's.  Shape measures: kinetic (ke_) and strain (se_) energy shares of rim, web, hub "
        "and axle; the best MAC with the analytic ring-web-hub families (`best_template`, `best_mac`); the "
        "apparent masses at the contact m_radial = m / psi3^2, m_axial = m / psi2^2 [kg]; the height of the radial "
        "point-receptance peak [dB re 1 m/N] and the prominence of the mode in the circumferential, axial and "
        f"radial point receptances [dB] (zeta = 1e-3).  A mode not in Table 2 with a prominence >= "
        f"{PROMINENCE_DB:g} dB in a point receptance at the contact is a clear peak that the modal test would have "
        "had to miss: UNOBSERVED.",
        "",
        _md(rep.families, ".3g"),
        "",
        f"**Unobserved modes with strong contact participation** (updated wheelset, {len(rep.unobserved)}): "
        + (", ".join(f"{r.mode} ({r.frequency:.0f} Hz, m_radial {r.m_radial:.0f} kg, {r.verdict[12:]})"
                     for r in rep.unobserved.itertuples()) or "none")
        + f".  Default geometry (receptance rule): {rep.unobserved_default or 'none'}.",
        "",
        "### psi and modal mass across the tread (updated wheelset)",
        "",
        "psi (largest |psi| = +1 at each position) and the modal mass [kg] at the contact from 60 to 130 mm from "
        "the back of the flange (`fe_modal_model(...).psi_tread`, `modal_model_at_offset`); 105 mm is the paper's "
        "contact.  The sign of a row follows its largest component (where psi2 and psi3 swap roles, as for the "
        "rim-rotation (6,R)#2 near 90 mm, the row changes sign; the residues psi_i psi_j / m are continuous).",
        "",
        _md(rep.tread, ".3g"),
        "",
        f"Section built in {rep.seconds:.0f} s.",
        "",
    ]
    return "\n".join(out)
