"""The paper's further figures (workbench.paper_plots) and ``workbench figures``."""
from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from workbench.cli import main
from workbench.commands.figures import FILES
from workbench.paper_plots import plot_gradient_regions, plot_nyquist


def test_nyquist_marks_the_unstable_crossing_only():
    """H(f) = 1.5 + 2 exp(i 2 pi (f - 100) / 40): crosses Im H = 0 at f = 100 (Re 3.5 > 1, unstable) and f = 120
    (Re -0.5, not)."""
    f = np.linspace(90.55, 129.55, 391)              # no sample exactly on a crossing
    h = 1.5 + 2 * np.exp(1j * 2 * np.pi * (f - 100) / 40)
    ds = xr.Dataset({"H": (("creepage", "frequency"), h[None, :])}, coords={"creepage": [0.006], "frequency": f})
    fig = plot_nyquist(ds)
    ax = fig.axes[0]
    marked = [ln for ln in ax.get_lines() if ln.get_marker() == "v"]
    assert len(marked) == 1
    assert marked[0].get_xdata() == pytest.approx([3.5], abs=1e-3)
    assert [t.get_text() for t in ax.texts] == ["100.0 Hz"]


def test_gradient_regions_places_each_crossing_at_its_gradient():
    chart = xr.Dataset({"gradient": ("creepage", [1.0, -2.0, -6.0]), "max_loop_gain": ("creepage", [1.2, 3.0, 5.0]),
                        "dominant_mode": ("creepage", ["(2,C)B", "(2,C)B", "(0,C)"]),
                        "creepage_index": ("instability", [0, 1, 2, 2]),
                        "loop_gain": ("instability", [1.2, 3.0, 4.0, 5.0]),
                        "label": ("instability", ["(2,C)B", "(2,C)B", "(2,C)B", "(0,C)"])},
                       coords={"creepage": [0.004, 0.006, 0.010]})
    ax = plot_gradient_regions(chart).axes[0]
    pts = {ln.get_label(): list(zip(ln.get_xdata(), ln.get_ydata())) for ln in ax.get_lines()}
    assert pts["(2,C)B"] == [(1.0, 1.2), (-2.0, 3.0), (-6.0, 4.0)] and pts["(0,C)"] == [(-6.0, 5.0)]


@pytest.mark.slow
def test_figures_command(tmp_path):
    out = tmp_path / "figs"
    assert main(["figures", "--out", str(out)]) == 0
    for name in FILES:
        head = (out / name).read_bytes()[:8]
        assert head == b"\x89PNG\r\n\x1a\n", name
    assert (out / "manifest.json").exists()


def test_stability_chart_names_the_checked_stable_modes_and_labels_the_log_axis():
    from workbench.plots import plot_stability_chart
    lam = np.array([0.005, 0.006, 0.007])
    chart = xr.Dataset({"mu1": ("creepage", [0.47, 0.48, 0.47]),
                        "dominant_mode": ("creepage", ["stable", "(2,C)B", "(2,C)B"]),
                        "crossing_creepage": ("instability", [0.006, 0.007, 0.007]),
                        "loop_gain": ("instability", [1.5, 6.0, 1.1]),
                        "frequency": ("instability", [4230.0, 4231.0, 5869.0]),
                        "label": ("instability", ["(2,C)B", "(2,C)B", "(8,R)#2B"])},
                       coords={"creepage": lam}, attrs={"optimum_creepage": 0.00614})
    fig = plot_stability_chart(chart, checked=["(2,C)", "(6,R)", "(7,R)", "(8,R)#2", "(8,R)"])
    note = fig.get_supxlabel()
    assert "(6,R), (7,R), (8,R)" in note and "(2,C)," not in note and "(8,R)#2" not in note
    fig.canvas.draw()
    ticks = [t.get_text() for t in fig.axes[0].get_yticklabels() if t.get_text()]
    assert {"2", "3", "5"} <= set(ticks)
    assert fig.legends and not fig.axes[0].get_legend()         # the legend sits outside the axes
