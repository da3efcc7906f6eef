"""The campaign figures say what they draw: legend counts equal the events drawn, the load sample is named."""
import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

from workbench import plots  # noqa: E402


def test_frequency_prediction_counts_what_it_draws():
    fo = np.array([4200.0, 4210.0, 4380.0, 4390.0, 4600.0])
    fp = np.array([4205.0, np.nan, np.nan, np.nan, 4610.0])
    modes = ["(2,C)", "(2,C)", "(6,R)", "(6,R)", "(7,R)"]
    fig = plots.plot_frequency_prediction(fo, fp, modes)
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "(2,C): model frequency of (2,C) for 1 of 2 events" in texts
    assert "(6,R): model frequency of (6,R) for 0 of 2 events" in texts
    drawn = sum(len(line.get_xdata()) for line in fig.axes[0].lines if line.get_marker() == "o")
    assert drawn == int(np.isfinite(fp).sum())


def test_wheel_loads_band_behind_bars_and_sample_named():
    loads = np.random.default_rng(0).uniform(12, 30, 500)
    fig = plots.plot_wheel_loads(loads, (13, 24), event_loads_kn=loads[:50],
                                 loads_label="all wheels: the shipped SYNTHETIC load sample")
    ax = fig.axes[0]
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert texts[0] == "all wheels: the shipped SYNTHETIC load sample (n = 500)"
    band = [p for p in ax.patches if p.get_hatch()]
    bars = [p for p in ax.patches if not p.get_hatch()]
    assert band and bars and max(p.get_zorder() for p in band) < min(p.get_zorder() for p in bars)
