"""The report directory of a validation (the ``write`` step): tables for people, figures, ``summary.md``.

In memory every table is SI (diameters in m, loads in N, speeds in m/s, slopes in Hz/m; the unit in square
brackets in the column header).  Files are written for people: :func:`for_people` converts the columns whose
header carries one of the SI units of :data:`DISPLAY_UNITS` to the unit a railway engineer reads (mm, kN, km/h,
Hz/mm) and renames the header accordingly, at the moment of writing and nowhere else.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from ..io.csv_safe import escape_frame

__all__ = ["DISPLAY_UNITS", "for_people", "write_step"]

# SI unit of a column header -> (unit written for people, factor from SI)
DISPLAY_UNITS = {"m": ("mm", 1e3), "N": ("kN", 1e-3), "m/s": ("km/h", 3.6), "Hz/m": ("Hz/mm", 1e-3)}
_HEADER = re.compile(r"^(?P<name>.*)\[(?P<unit>[^\[\]]+)\]$")
_SYNTHETIC_LINE = "# SYNTHETIC CAMPAIGN - not measured data; scores validate the pipeline, not the model\n"
_ANALYSIS_FILES = (("fits", "fits.csv"), ("ancova", "ancova.csv"), ("modal_test_check", "modal_test_check.csv"),
                   ("slope_test", "slope_test.csv"), ("diagnostics", "diagnostics.csv"))


def for_people(table: pd.DataFrame) -> pd.DataFrame:
    """A copy of an SI table with the columns of :data:`DISPLAY_UNITS` converted and their headers renamed.

    Parameters
    ----------
    table : pandas.DataFrame
        Columns named ``name [unit]`` in SI (``diameter [m]``, ``slope [Hz/m]``, ...); others are kept.

    Returns
    -------
    pandas.DataFrame
        The same table with e.g. ``diameter [mm]`` = 1e3 x ``diameter [m]``.
    """
    out = table.copy()
    names = {}
    for col in table.columns:
        m = _HEADER.match(str(col))
        if m is None or m["unit"] not in DISPLAY_UNITS:
            continue
        unit, factor = DISPLAY_UNITS[m["unit"]]
        out[col] = factor * table[col].to_numpy(float)
        names[col] = f"{m['name']}[{unit}]"
    return out.rename(columns=names)


class _Writer:
    """Writes CSV files (SYNTHETIC-marked when the campaign is) and figures into one directory."""

    def __init__(self, out: Path, synthetic: bool):
        self.out, self.synthetic, self.files = out, synthetic, []
        out.mkdir(parents=True, exist_ok=True)

    def csv(self, df, name):
        if df is None:
            return
        p = self.out / name
        with open(p, "w", encoding="utf-8") as fh:
            if self.synthetic:      # every table says it, not only the summary
                fh.write(_SYNTHETIC_LINE)
            escape_frame(for_people(df)).to_csv(fh, index=False, float_format="%.10g")   # io.csv_safe
        self.files.append(p)

    def fig(self, f, name):
        import matplotlib.pyplot as plt
        p = self.out / name
        f.savefig(p, dpi=120)
        plt.close(f)
        self.files.append(p)

    def text(self, text, name):
        p = self.out / name
        p.write_text(text, encoding="utf-8")
        self.files.append(p)


def _tables(w: _Writer, res) -> None:
    report = res.scored.report
    if report is not None:
        w.csv(report.scores, "scores.csv")
        w.csv(report.confusion.rename_axis("observed").reset_index(), "confusion.csv")
        w.csv(report.reliability, "reliability.csv")
        w.csv(report.permutation, "permutation.csv")
    w.csv(res.scored.frequency_error, "frequency_error.csv")
    w.csv(res.tested.table, "hypotheses.csv")
    w.csv(res.tested.load_bins, "hypothesis_load_bins.csv")
    w.csv(res.assigned.assignment.components, "assignment_components.csv")
    analysis = res.regressed.analysis
    for key, name in _ANALYSIS_FILES:
        if key in analysis:
            w.csv(analysis[key], name)
    w.csv(res.regressed.fig8["lines"], "fig8_lines.csv")


def _figures(w: _Writer, res, wheel_loads: xr.Dataset, squeal_load_range) -> None:
    from .. import plots
    tag = " [SYNTHETIC]" if res.synthetic else ""
    f8 = res.regressed.fig8
    w.fig(plots.plot_fig8(for_people(f8["points"]), for_people(f8["lines"]),
                          title=f"squeal frequency vs diameter per assigned mode{tag}"), "fig8_frequency_diameter.png")
    wsyn = " [SYNTHETIC]" if int(wheel_loads.attrs.get("synthetic", 0)) else ""
    events = for_people(res.events)
    w.fig(plots.plot_wheel_loads(1e-3 * wheel_loads["wheel_load"].values, tuple(1e-3 * np.asarray(squeal_load_range)),
                                 event_loads_kn=events["wheel_load [kN]"].dropna().to_numpy(),
                                 title=f"trailing inner wheel loads (cf. Fig. 7){wsyn}",
                                 loads_label="all wheels: the shipped SYNTHETIC load sample" if wsyn else "all wheels"),
          "fig7_wheel_loads.png")
    report = res.scored.report
    if report is not None:
        w.fig(plots.plot_confusion(report.confusion, title=f"confusion matrix{tag}"), "confusion.png")
        w.fig(plots.plot_reliability(report.reliability, title=f"reliability diagram{tag}"), "reliability.png")
    sc = res.events[res.events["assigned"] & res.events["modelled"]]
    # the model's frequency of the observed mode (what the frequency-error table scores), not the frequency of
    # whichever mode the model predicts
    w.fig(plots.plot_frequency_prediction(sc["frequency [Hz]"], sc["model_frequency_of_assigned_mode [Hz]"],
                                          sc["assigned_mode"],
                                          title=f"model against observed squeal frequency{tag}"),
          "frequency_prediction.png")


def write_step(result, out, wheel_loads: xr.Dataset, squeal_load_range) -> tuple[Path, ...]:
    """Write the report directory of a validation.

    Parameters
    ----------
    result : ValidationResult
        What :func:`workbench.campaign.validate.validate` computed.
    out : str or pathlib.Path
        The directory (created if missing).
    wheel_loads : xarray.Dataset
        The wheel-load sample of the Fig. 7 plot (``wheel_load`` [N] over ``wagon``).
    squeal_load_range : tuple of float
        The squealing load range [N] marked on that plot.

    Returns
    -------
    tuple of pathlib.Path
        The files written: ``events.csv``, ``model.nc``, the score, hypothesis and regression tables, the
        figures and ``summary.md``.
    """
    from ..io.netcdf import write_dataset
    w = _Writer(Path(out), bool(result.synthetic))
    w.csv(result.events, "events.csv")
    w.files.append(write_dataset(result.model, w.out / "model.nc"))
    _tables(w, result)
    _figures(w, result, wheel_loads, squeal_load_range)
    w.text(result.summary, "summary.md")
    return tuple(w.files)
