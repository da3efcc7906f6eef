"""Wheel FE report: FE vs measured (Table 2), model updating, diameter dependence df/dD (``workbench wheel-report``).

A report (layer "reports" of docs/architecture.md): it puts the FE of ``workbench.wheelfe`` next to the modal test
and to the wheel modal model of ``workbench.wheel_model``.

``fe_vs_measured`` compares our axisymmetric FE (default ``WheelGeometry``, 916 mm) with the modal test of the
paper's Table 2 mode by mode: FE frequency, measured frequency, error %, the paper's own FE and its error, the
classifier's ``ambiguous`` flag and the rigid rim-section energy shares (``classify.MOTIONS``).  Matching is by
label; a Table 2 label the FE does not produce is matched to the FE mode of the same n and family nearest in
frequency and marked ``matched_by = "nearest"``.  RMS and max |error| exclude (0,C): the measured 111.3 Hz is the
wheelset torsion, which the FE wheel clamped at its bore cannot give (see ``workbench.wheel_model``).

``updating_report`` runs ``update.update_geometry`` against Table 2 (excl. (0,C)) with a modest budget and adds a
linearised diagnosis of what limits it: the Jacobian of the (2,0) and (2,1) relative frequency errors with
respect to the updated parameters (scaled to each parameter's plausible range) and the minimum-norm parameter
step that would correct both alone.  If that step is large compared with the ranges, no section of this family
reaches both modes: the two n = 2 axial modes point at something outside the cross-section (the axle / hub support
of the measured wheelset, or a web shape not in the family).

``build_report`` gathers everything (plus the cached diameter sweep and ``wheel_model.dfdD_table``) in a
``WheelReport``; ``write_report`` writes fe_vs_measured.csv, updating.csv, dfdD.csv and report.md (each CSV with
a header naming the command) and, optionally, the figures of ``figures.py`` as PNG.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd
import xarray as xr
from scipy.optimize import lsq_linear

from .io.csv_safe import escape_frame
from .labels import parse_mode_label
from .wheel_model import dfdD_table, resolve_modal_test
from .wheelfe import figures as figure_module
from .wheelfe.classify import MOTIONS
from .wheelfe.geometry import WheelGeometry, base_divisions
from .wheelfe.model import wheel_modal_model
from .wheelfe.sweep import cached_sweep
from .wheelfe.update import DEFAULT_PARAMETERS, PARAMETER_BOUNDS, fe_frequencies, update_geometry
from .wheelset_report import WheelsetReport, wheelset_markdown, wheelset_report, wheelset_tables

__all__ = ["fe_vs_measured", "error_stats", "updating_report", "UpdatingReport", "build_report", "WheelReport",
           "write_report", "FOCUS_MODES", "COMMAND"]

#: Modes of the paper's squeal (Sec. 5.1, Fig. 8).
FOCUS_MODES = ("(2,C)", "(6,R)", "(7,R)")
COMMAND = "workbench wheel-report"
EXCLUDE = ("(0,C)",)


def rms(values) -> float:
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return float(np.sqrt(np.mean(v**2))) if v.size else float("nan")


def fe_vs_measured(fe: xr.Dataset | None = None, modal_test=None, exclude: Sequence[str] = EXCLUDE) -> pd.DataFrame:
    """Per Table 2 mode: FE vs measured (module docstring).  ``fe`` default: ``wheel_modal_model()`` (916 mm)."""
    fe = wheel_modal_model() if fe is None else fe
    test = resolve_modal_test(modal_test)
    labels = [str(x) for x in fe.mode.values]
    rows = []
    for lab in [str(x) for x in test["mode"].values]:
        f_meas = float(test["frequency_measured"].sel(mode=lab))
        f_paper = float(test["frequency_fe"].sel(mode=lab))
        if lab in labels:
            fe_lab, how = lab, "label"
        else:
            label = parse_mode_label(lab)
            n, fam = label.n, label.family
            cand = [x for x in labels if int(fe.n.sel(mode=x)) == n and str(fe.family.sel(mode=x).values) == fam]
            if not cand:
                cand = [x for x in labels if int(fe.n.sel(mode=x)) == n]
            if not cand:
                rows.append(dict(mode=lab, fe_label="", matched_by="missing", f_fe=np.nan, f_measured=f_meas,
                                 error_pct=np.nan, f_paper_fe=f_paper, paper_error_pct=100 * (f_paper / f_meas - 1),
                                 ambiguous=False, in_rms=lab not in set(exclude)))
                continue
            fe_lab = min(cand, key=lambda x: abs(float(fe.frequency.sel(mode=x)) - f_meas))
            how = "nearest"
        row = fe.sel(mode=fe_lab)
        f = float(row.frequency)
        rec = dict(mode=lab, fe_label=fe_lab, matched_by=how, f_fe=f, f_measured=f_meas,
                   error_pct=100 * (f / f_meas - 1), f_paper_fe=f_paper, paper_error_pct=100 * (f_paper / f_meas - 1),
                   ambiguous=bool(row.ambiguous), in_rms=lab not in set(exclude))
        for k, mname in enumerate(MOTIONS):
            rec[f"share_{mname}"] = float(row.energy_share.sel(motion=mname))
        rec["rigid_fraction"] = float(row.rigid_fraction)
        rows.append(rec)
    return pd.DataFrame(rows)


def error_stats(table: pd.DataFrame, column: str = "error_pct") -> dict:
    """RMS and max |error| [%] over the rows with ``in_rms`` (and the mode of the max)."""
    t = table[table["in_rms"].astype(bool)] if "in_rms" in table else table
    e = t[column].to_numpy(float)
    ok = np.isfinite(e)
    k = int(np.argmax(np.abs(np.where(ok, e, 0.0)))) if ok.any() else 0
    return dict(rms=rms(e), max=float(np.nanmax(np.abs(e))) if ok.any() else np.nan,
                max_mode=str(t["mode"].iloc[k]) if len(t) else "", n=int(ok.sum()))


# --------------------------------------------------------------------------------------------------- updating

@dataclass
class UpdatingReport:
    parameters: pd.DataFrame      # parameter, start_mm, end_mm, lower_mm, upper_mm, at_bound
    modes: pd.DataFrame           # mode, measured, fe_start, error_start_pct, fe_end, error_end_pct, matched_by
    rms_start: float
    rms_end: float
    max_start: float
    max_end: float
    nfev: int
    max_nfev: int
    message: str
    limits: pd.DataFrame          # Jacobian of the (2,0) / (2,1) errors per parameter range, min-norm step
    limit_step: float             # norm of the min-norm step correcting (2,0) and (2,1), in parameter ranges
    seconds: float = 0.0
    geometry_end: WheelGeometry | None = None

    def long_table(self) -> pd.DataFrame:
        """One CSV table: parameter rows (mm) and mode rows (Hz, %), column ``kind``."""
        p = self.parameters.rename(columns={"parameter": "name", "start_mm": "start", "end_mm": "end"})
        p.insert(0, "kind", "parameter")
        p.insert(2, "unit", "mm")
        m = self.modes.rename(columns={"mode": "name", "fe_start": "start", "fe_end": "end"})
        m.insert(0, "kind", "mode")
        m.insert(2, "unit", "Hz")
        return pd.concat([p, m], ignore_index=True)


def _limits(geometry: WheelGeometry, parameters, targets, modes=("(2,0)", "(2,1)"), rel_step=0.05):
    """Jacobian of the relative errors of ``modes`` w.r.t. the parameters scaled by their range; min-norm step."""
    f_max = 1.3 * max(targets[m] for m in modes)
    div = base_divisions(geometry)
    f0 = fe_frequencies(geometry, list(modes), {m: targets[m] for m in modes}, f_max=f_max,
                        divisions=div)["frequency"].to_numpy(float)
    meas = np.array([targets[m] for m in modes])
    err = f0 / meas - 1
    J = np.zeros((len(modes), len(parameters)))
    for k, p in enumerate(parameters):
        lo, hi = PARAMETER_BOUNDS[p]
        h = rel_step * (hi - lo)
        v = getattr(geometry, p)
        step = h if v + h <= hi else -h
        g = geometry.replace(**{p: v + step})
        f1 = fe_frequencies(g, list(modes), {m: targets[m] for m in modes}, f_max=f_max,
                            divisions=div)["frequency"].to_numpy(float)
        J[:, k] = (f1 - f0) / meas / (step / (hi - lo))  # relative frequency change per full parameter range
    dx = -np.linalg.pinv(J) @ err                          # min-norm step (in ranges) that zeroes both errors
    # best step within the parameter bounds for these modes alone (linearised)
    x_now = np.array([(getattr(geometry, p) - PARAMETER_BOUNDS[p][0]) / np.ptp(PARAMETER_BOUNDS[p])
                      for p in parameters])
    best = lsq_linear(J, -err, bounds=(-x_now, 1.0 - x_now))
    rows = []
    for k, p in enumerate(parameters):
        rows.append({"parameter": p, **{f"d_err_{m}_pct_per_range": 100 * J[i, k] for i, m in enumerate(modes)},
                     "step_to_fix_ranges": float(dx[k]), "best_in_bounds_ranges": float(best.x[k])})
    tab = pd.DataFrame(rows)
    tab.attrs["errors_pct"] = dict(zip(modes, 100 * err))
    tab.attrs["best_in_bounds_errors_pct"] = dict(zip(modes, 100 * (err + J @ best.x)))
    tab.attrs["same_sign"] = bool(np.all(np.sign(J[0]) == np.sign(J[1])))
    tab.attrs["min_norm_in_bounds"] = bool(np.all(np.isfinite(dx)) and np.all(dx >= -x_now) and np.all(dx <= 1 - x_now))
    tab.attrs["fixable_in_bounds"] = bool(np.all(np.abs(err + J @ best.x) < 0.005))
    return tab, float(np.linalg.norm(dx))


def updating_report(max_nfev: int = 8, parameters: Sequence[str] = DEFAULT_PARAMETERS, modal_test=None,
                    geometry: WheelGeometry | None = None, limits: bool = True) -> UpdatingReport:
    """Run ``update_geometry`` against Table 2 (excl. (0,C)) and tabulate start/end (module docstring)."""
    t0 = time.perf_counter()
    geometry = geometry or WheelGeometry()
    test = resolve_modal_test(modal_test)
    targets = {str(m): float(test["frequency_measured"].sel(mode=m)) for m in test["mode"].values}
    res = update_geometry(targets, parameters=parameters, geometry=geometry, max_nfev=max_nfev)
    prow = []
    for p in res.parameters:
        lo, hi = PARAMETER_BOUNDS[p]
        end = res.final[p]
        at = "lower" if abs(end - lo) < 1e-3 * (hi - lo) else ("upper" if abs(end - hi) < 1e-3 * (hi - lo) else "")
        prow.append(dict(parameter=p, start_mm=1e3 * res.initial[p], end_mm=1e3 * end, lower_mm=1e3 * lo,
                         upper_mm=1e3 * hi, at_bound=at))
    t = res.table
    modes = pd.DataFrame(dict(mode=list(t.index), measured=t["measured"].to_numpy(),
                              fe_start=t["fe_initial"].to_numpy(),
                              error_start_pct=t["error_initial_%"].to_numpy(), fe_end=t["fe_final"].to_numpy(),
                              error_end_pct=t["error_final_%"].to_numpy(), matched_by=t["matched_by"].to_numpy()))
    lim, step = (_limits(res.geometry, res.parameters, targets) if limits else (pd.DataFrame(), np.nan))
    return UpdatingReport(
        parameters=pd.DataFrame(prow), modes=modes, rms_start=rms(modes["error_start_pct"]),
        rms_end=rms(modes["error_end_pct"]), max_start=float(np.nanmax(np.abs(modes["error_start_pct"]))),
        max_end=float(np.nanmax(np.abs(modes["error_end_pct"]))), nfev=res.nfev, max_nfev=int(max_nfev),
        message=res.message, limits=lim, limit_step=step, seconds=time.perf_counter() - t0,
        geometry_end=res.geometry)


# ------------------------------------------------------------------------------------------------------ report

@dataclass
class WheelReport:
    fe_vs_measured: pd.DataFrame
    stats: dict                      # our FE vs Table 2 (excl. (0,C))
    paper_stats: dict                # the paper's FE vs Table 2 (excl. (0,C))
    dfdD: pd.DataFrame
    sweep: xr.Dataset
    updating: UpdatingReport | None
    fe: xr.Dataset = field(repr=False, default=None)
    solution: object = field(repr=False, default=None)
    wheelset: WheelsetReport | None = None


def build_report(max_nfev: int = 8, update: bool = True, sweep: xr.Dataset | None = None,
                 modal_test=None, parameters: Sequence[str] = DEFAULT_PARAMETERS, wheelset: bool = True,
                 rerun_wheelset: bool = False, log=None, progress=None) -> WheelReport:
    """FE vs measured, updating (if ``update``), df/dD from the (cached) diameter sweep, the wheelset section;
    ``progress(text)`` is called before each stage.

    ``wheelset``: add the wheelset section (``workbench.wheelset_report``; it loads the shipped wheelset updating
    result, ``rerun_wheelset`` runs the updating again; ``log`` gets its progress lines).
    """
    say = progress or (lambda text: None)
    say("FE modal model of the 916 mm wheel")
    fe, sol = wheel_modal_model(return_solution=True)
    table = fe_vs_measured(fe, modal_test)
    say("FE diameter sweep 916 -> 870 mm (cached after the first run)")
    sweep = cached_sweep() if sweep is None else sweep
    dfdD = dfdD_table(sweep, modal_test=resolve_modal_test(modal_test))
    if update:
        say(f"model updating of {', '.join(parameters)} (up to {max_nfev} iterations of ~6 FE solves each)")
    upd = updating_report(max_nfev=max_nfev, parameters=parameters, modal_test=modal_test) if update else None
    if wheelset:
        say("wheelset section: (0,C) from the wheelset FE, " + ("the wheelset updating rerun (5-20 min)"
                                                               if rerun_wheelset else "the shipped wheelset updating"))
    ws = wheelset_report(rerun=rerun_wheelset, log=log) if wheelset else None
    return WheelReport(fe_vs_measured=table, stats=error_stats(table),
                       paper_stats=error_stats(table, "paper_error_pct"),
                       dfdD=dfdD, sweep=sweep, updating=upd, fe=fe, solution=sol, wheelset=ws)


def _md_table(df: pd.DataFrame, floatfmt: str = ".2f") -> str:
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for _, r in df.iterrows():
        cells = []
        for c in cols:
            v = r[c]
            if isinstance(v, (float, np.floating)):
                cells.append("" if not np.isfinite(v) else format(v, floatfmt))
            else:
                cells.append(str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _write_csv(df: pd.DataFrame, path: Path, header: Sequence[str]) -> Path:
    with open(path, "w", encoding="utf-8") as fh:
        for line in header:
            fh.write(f"# {line}\n")
        escape_frame(df).to_csv(fh, index=False, float_format="%.6g")    # text escaped (io.csv_safe)
    return path


def markdown(rep: WheelReport, command: str = COMMAND) -> str:
    s, ps = rep.stats, rep.paper_stats
    fv = rep.fe_vs_measured
    out = [
        "# Wheel FE report: wheel type A (916 mm)",
        "",
        f"Generated by `{command}` (workbench.wheel_report); do not edit by hand.",
        "",
        "## FE vs measured (Table 2)",
        "",
        "Our axisymmetric harmonic FE (default `WheelGeometry`, all dimensions assumed, clamped at the bore) against "
        "the modal test of Table 2; the paper's FE for comparison.  RMS and max exclude (0,C) (the measured 111.3 Hz "
        "is the wheelset torsion).  Energy shares: rigid rim-section motion (classify.MOTIONS).",
        "",
        f"* our FE: RMS error **{s['rms']:.2f} %**, max |error| **{s['max']:.2f} %** ({s['max_mode']}), {s['n']} modes",
        f"* paper's FE: RMS error {ps['rms']:.2f} %, max |error| {ps['max']:.2f} % ({ps['max_mode']})",
        "",
        _md_table(fv[["mode", "fe_label", "f_fe", "f_measured", "error_pct", "f_paper_fe", "paper_error_pct",
                      "ambiguous", "share_axial", "share_rotation", "share_radial", "share_circumferential"]]),
        "",
    ]
    u = rep.updating
    if u is not None:
        bounded = [r.parameter for r in u.parameters.itertuples() if r.at_bound]
        out += [
            "## Model updating (geometry against Table 2, excl. (0,C))",
            "",
            f"`update_geometry`, parameters {', '.join(u.parameters['parameter'])}, budget max_nfev = {u.max_nfev} "
            f"({u.nfev} iterations, {u.seconds:.0f} s; {u.message}).",
            "",
            f"* RMS error **{u.rms_start:.2f} % -> {u.rms_end:.2f} %**, max |error| **{u.max_start:.2f} % -> "
            f"{u.max_end:.2f} %**",
            f"* parameters on a bound at the end: {', '.join(bounded) if bounded else 'none'}",
            "",
            _md_table(u.parameters),
            "",
            _md_table(u.modes),
            "",
            "### What limits it",
            "",
        ]
        if len(u.limits):
            e = u.limits.attrs.get("errors_pct", {})
            b = u.limits.attrs.get("best_in_bounds_errors_pct", {})
            same = u.limits.attrs.get("same_sign", False)
            fixable = u.limits.attrs.get("fixable_in_bounds", False)
            opposite = np.sign(e.get("(2,0)", 0)) != np.sign(e.get("(2,1)", 0))
            out += [
                f"At the end geometry (2,0) is {e.get('(2,0)', np.nan):+.1f} % and (2,1) "
                f"{e.get('(2,1)', np.nan):+.1f} %"
                + (": the two n = 2 axial modes are off in OPPOSITE directions." if opposite else ".")
                + "  Linearised at the end geometry (finite differences, 5 % of each range): the change of their "
                "errors per full plausible range of each parameter, the minimum-norm step (in ranges) that would "
                "correct both alone, and the best step within the bounds for these two modes alone:",
                "",
                _md_table(u.limits),
                "",
                f"Minimum-norm step: {u.limit_step:.2f} parameter ranges, "
                + ("inside the bounds. " if u.limits.attrs.get("min_norm_in_bounds") else "OUTSIDE the bounds. ")
                + f"Best within the bounds (these two modes only, linearised): (2,0) {b.get('(2,0)', np.nan):+.1f} %, "
                f"(2,1) {b.get('(2,1)', np.nan):+.1f} %.",
                "",
                ("Every parameter moves (2,0) and (2,1) in the SAME direction, so a cross-section change that raises "
                 "(2,0) raises (2,1) too. " if same else "")
                + ("Even these two modes alone cannot both be corrected within the parameter bounds (best above), so "
                   "the full updating " if not fixable else
                   "Linearised, these two modes alone could be corrected within the bounds, but only at the expense "
                   "of the other modes, so the full updating ")
                + "compromises, leaving (2,0) low and (2,1) high.  The "
                "previous updating run recorded in workbench/wheelfe/update.py (max_nfev 40) ended at 5.2 % RMS with "
                "(2,0) ~10 % low and (2,1) ~18 % high whatever the section (also with fillets and hub offset).  "
                "This points at something outside the cross-section parameters -- the axle / hub support of the "
                "measured wheelset (the FE wheel is clamped rigidly at the bore, which matters most for the n = 2 "
                "modes) or a web shape not in this family -- rather than at a missing iteration.  A modest budget "
                "(this report) also stops before convergence.  The updated geometry is not adopted as the default.",
                "",
            ]
    d = rep.dfdD
    t2 = d[d["table2"]].copy()
    D = rep.sweep.diameter.values * 1e3
    out += [
        "## Diameter dependence df/dD (tread wear 916 -> 870 mm)",
        "",
        f"Wear model: {rep.sweep.attrs.get('wear_model', '')}.  Sweep nodes: {', '.join(f'{x:.1f}' for x in D)} mm; "
        "modes tracked by MAC between consecutive diameters (labels of 916 mm kept), slope = straight-line fit "
        "over the sweep (R^2 given); `slope_first` / `slope_last` are the finite differences over the 916 mm and "
        "870 mm end intervals (curvature).  f_measured_870mm = Table 2 value shifted by the FE change "
        "(as `wheel_modes_at`).  Positive slope = frequency falls as the wheel wears.",
        "",
        "Squeal modes (Sec. 5.1): "
        + "; ".join(f"{m} **{float(d.loc[d['mode'] == m, 'slope_Hz_per_mm'].iloc[0]):+.2f} Hz/mm** "
                    f"(R^2 {float(d.loc[d['mode'] == m, 'r2'].iloc[0]):.4f})"
                    for m in FOCUS_MODES if m in set(d["mode"])),
        "",
        _md_table(t2[["mode", "slope_Hz_per_mm", "r2", "slope_first_Hz_per_mm", "slope_last_Hz_per_mm",
                      [c for c in t2.columns if c.startswith("f_9")][0],
                      [c for c in t2.columns if c.startswith("f_8")][0],
                      "f_measured_916mm", "f_measured_870mm", "min_mac"]], ".4g"),
        "",
        f"All {len(d)} tracked modes are in dfdD.csv; smallest consecutive MAC over the sweep "
        f"{float(np.nanmin(d['min_mac'])):.3f} ({d.loc[d['min_mac'].idxmin(), 'mode']}).",
        "",
    ]
    if rep.wheelset is not None:
        out += [wheelset_markdown(rep.wheelset), ""]
    return "\n".join(out)


def write_report(rep: WheelReport, out_dir, command: str | None = None, figures: bool = True) -> list[Path]:
    """Write the CSV tables, report.md and (``figures``) the PNG figures into ``out_dir``; returns the paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    command = command or f"{COMMAND} --out {out_dir}"
    gen = f"generated by `{command}` (workbench.wheel_report); do not edit by hand"
    paths = [
        _write_csv(rep.fe_vs_measured, out_dir / "fe_vs_measured.csv",
                   [gen, "our FE (default WheelGeometry, 916 mm, clamped bore) vs Table 2 measured; error_pct = "
                         "100 (f_fe / f_measured - 1); in_rms: used in RMS/max (not (0,C), the wheelset torsion)",
                    f"RMS {rep.stats['rms']:.4f} %, max {rep.stats['max']:.4f} % ({rep.stats['max_mode']})"]),
        _write_csv(rep.dfdD, out_dir / "dfdD.csv",
                   [gen, "df/dD [Hz/mm] per FE mode (916 mm labels, MAC-tracked), straight-line fit over the tread "
                         "wear sweep 916 -> 870 mm, r2 of the fit; f_* FE frequencies [Hz]"]),
    ]
    if rep.updating is not None:
        u = rep.updating
        paths.append(_write_csv(u.long_table(), out_dir / "updating.csv",
                                [gen, "model updating against Table 2 (excl. (0,C)): kind=parameter rows in mm "
                                      "(start, end, bounds), kind=mode rows: FE Hz at start/end, errors in %",
                                 f"RMS {u.rms_start:.4f} % -> {u.rms_end:.4f} %, max {u.max_start:.4f} % -> "
                                 f"{u.max_end:.4f} %, max_nfev {u.max_nfev}"]))
    if rep.wheelset is not None:
        for name, (table, header) in wheelset_tables(rep.wheelset).items():
            paths.append(_write_csv(table, out_dir / name, [gen, *header]))
    md = out_dir / "report.md"
    text = markdown(rep, command)
    if figures:
        made = figure_module.save_all(rep, out_dir)
        paths += made
        text += "\n## Figures\n\n" + "\n".join(f"![{p.stem}]({p.name})" for p in made) + "\n"
    md.write_text(text, encoding="utf-8")
    paths.append(md)
    return paths
