"""Diameter dependence: cached wear sweep, MAC tracking, df/dD, wheel_modes_at(D)."""

import numpy as np
import pytest
import xarray as xr

from workbench.errors import ModelError
from workbench.wheel_model import build_wheel_modes, dfdD_table, wheel_modes_at
from workbench.wheelfe import WheelGeometry, wheel_modal_model
from workbench.wheelfe.sweep import _cached, cached_sweep, diameter_sweep, worn_geometry
from workbench.wheelfe.sweep import dfdD_table as sweep_table

TABLE2 = [
    "(2,0)",
    "(3,0)",
    "(4,0)",
    "(5,0)",
    "(6,0)",
    "(7,0)",
    "(8,0)",
    "(2,R)",
    "(3,R)",
    "(4,R)",
    "(5,R)",
    "(6,R)",
    "(7,R)",
    "(8,R)",
    "(2,1)",
    "(3,1)",
    "(4,1)",
    "(5,1)",
    "(6,1)",
    "(2,2)",
    "(3,2)",
    "(4,2)",
    "(2,C)",
]


@pytest.fixture(scope="module")
def sweep():
    return cached_sweep()  # default: 916 -> 870 mm, 11 nodes (memory + disk cache)


@pytest.fixture(scope="module")
def base():
    return build_wheel_modes()  # an independent solve of the 916 mm model


def test_default_sweep_covers_the_range_and_tracks_every_mode(sweep):
    d = sweep.diameter.values
    assert d[0] == 0.916 and d[-1] == 0.870 and np.all(np.diff(d) < 0)
    # every 916 mm mode below 6.5 kHz is tracked at every diameter (solved to 7.5 kHz: none leaves the range)
    assert not np.isnan(sweep.frequency.values).any()
    # tracked by shape: consecutive MAC > 0.8 for every mode (the smallest, ~0.95, is a high-n mode near 6.3 kHz)
    worst = sweep.mac.min("diameter").to_series()
    assert (worst > 0.8).all(), worst[worst <= 0.8]
    # one-to-one: at every diameter the tracked modes of one n are distinct FE modes
    for i in range(d.size):
        here = sweep.label_here.values[i]
        assert len(set(here)) == len(here)
    # the tracking keeps the 916 mm label where the classifier would rename the mode (reported in label_here)
    renamed = [m for m in sweep.mode.values if (sweep.label_here.sel(mode=m) != m).any()]
    assert renamed, "expected some classifier renames over 46 mm of wear (coupled modes change character)"
    assert float(sweep.mac.sel(mode=renamed).min()) > 0.8


def test_wheel_modes_at_916_reproduces_the_default_model(sweep, base):
    for a, b in [(wheel_modes_at(0.916, sweep=sweep), base)]:
        assert list(a.mode.values) == list(b.mode.values)
        np.testing.assert_allclose(a.frequency, b.frequency, rtol=1e-9)  # two eigen-solves: round-off
        np.testing.assert_allclose(a.frequency_fe, b.frequency_fe, rtol=1e-9)
        np.testing.assert_allclose(a.modal_mass, b.modal_mass, rtol=1e-9)
        np.testing.assert_allclose(a.psi, b.psi, rtol=1e-9, atol=1e-9)
        np.testing.assert_array_equal(a.damping_ratio, b.damping_ratio)
        assert list(a.frequency_source.values) == list(b.frequency_source.values)
        assert a.attrs["mode_0C_mass"] == pytest.approx(b.attrs["mode_0C_mass"], rel=1e-12)


def test_wheel_modes_at_lies_between_the_bracketing_nodes(sweep, base):
    D = 0.9045  # between the nodes 906.8 and 902.2 mm
    ia, ib = 2, 3
    assert sweep.diameter.values[ia] > D > sweep.diameter.values[ib]
    m = wheel_modes_at(D, sweep=sweep)
    assert sorted(m.mode.values) == sorted(base.mode.values)
    for lab in m.mode.values:
        if lab == "(0,C)":
            continue
        fa, fb = (float(sweep.frequency.sel(mode=lab).values[i]) for i in (ia, ib))
        lo, hi = min(fa, fb), max(fa, fb)
        fe = float(m.frequency_fe.sel(mode=lab))
        assert lo - 1e-9 <= fe <= hi + 1e-9, lab
        # measured (Table 2) value shifted by the FE change: the same bracket, offset by f_916 - f_FE(916)
        off = float(base.frequency.sel(mode=lab)) - float(sweep.frequency.sel(mode=lab).values[0])
        f = float(m.frequency.sel(mode=lab))
        assert lo + off - 1e-9 <= f <= hi + off + 1e-9, lab
        assert float(m.damping_ratio.sel(mode=lab)) == float(base.damping_ratio.sel(mode=lab))
        # convention kept: largest |psi| = +1
        assert np.max(m.psi.sel(mode=lab).values) == pytest.approx(1.0, abs=1e-12)
    # (0,C) wheelset torsion mass 2 J / R^2 between the node values; (2,C) measured shifted by the FE change
    mt = [2 * float(sweep.polar_inertia[i]) / float(sweep.contact_r[i]) ** 2 for i in (ia, ib)]
    assert min(mt) <= m.attrs["mode_0C_mass"] <= max(mt)
    w = (sweep.diameter.values[ia] - D) / (sweep.diameter.values[ia] - sweep.diameter.values[ib])
    f2c = sweep.frequency.sel(mode="(2,C)").values
    assert float(m.frequency.sel(mode="(2,C)")) == pytest.approx(
        4240.4 + (1 - w) * f2c[ia] + w * f2c[ib] - f2c[0], rel=1e-12
    )


def test_slope_equals_finite_difference_of_independent_solves(base):
    """The table's straight-line slope over a 916..900 mm sweep vs (f(900) - f(916)) / -16 mm of two solves made
    independently: each diameter meshed on its own (no frozen topology; 900 mm has one rim layer less), modes
    found by the classifier's label.  (Over the full 916..870 mm the FE frequencies curve: the full-range slope
    differs from this local one by up to ~10 % for (2,C), see slope_first/slope_last of the table.)"""
    labels = ["(2,0)", "(3,R)", "(6,R)", "(7,R)", "(2,C)"]
    sw = diameter_sweep([0.916, 0.908, 0.900], labels=labels, n_max=7, f_max=6.5e3)
    tab = sweep_table(sw).set_index("mode")
    b = wheel_modal_model(worn_geometry(WheelGeometry(), 0.900), n_max=7, f_max=6.5e3)
    for lab in labels:
        fd = (float(b.frequency.sel(mode=lab)) - float(base.frequency_fe.sel(mode=lab))) / (900.0 - 916.0)
        assert tab.loc[lab, "slope_Hz_per_mm"] == pytest.approx(fd, rel=0.02), lab
        assert 0.99 < tab.loc[lab, "r2"] <= 1.0


def test_dfdD_table(sweep, base):
    t = dfdD_table(sweep).set_index("mode")
    assert set(TABLE2) <= set(t.index[t["table2"]])
    for lab in TABLE2:
        row = t.loc[lab]
        assert np.isfinite(row["slope_Hz_per_mm"]) and 0 < row["r2"] <= 1
        assert row["f_916mm"] == pytest.approx(float(base.frequency_fe.sel(mode=lab)), rel=1e-9)
        # the slope is the least-squares line through the tracked frequencies
        f = sweep.frequency.sel(mode=lab).values
        b, _ = np.polyfit(sweep.diameter.values * 1e3, f, 1)
        assert row["slope_Hz_per_mm"] == pytest.approx(b, rel=1e-10)
        assert row["f_measured_870mm"] == pytest.approx(row["f_measured_916mm"] + f[-1] - f[0], rel=1e-12)
    # end-interval slopes bracket the straight line's for a monotonically curved mode
    r = t.loc["(2,C)"]
    assert (
        min(r["slope_first_Hz_per_mm"], r["slope_last_Hz_per_mm"])
        <= r["slope_Hz_per_mm"]
        <= max(r["slope_first_Hz_per_mm"], r["slope_last_Hz_per_mm"])
    )


@pytest.mark.parametrize("bad", [0.869, 0.9161, 0.5, float("nan"), "big"])
def test_out_of_range_diameter(bad, sweep):
    with pytest.raises(ModelError, match="diameter"):
        wheel_modes_at(bad, sweep=sweep)


def test_disk_cache_round_trip(tmp_path):
    kw = dict(diameters=(0.916, 0.900), n_max=2, f_max=2.0e3, label_f_max=1.5e3, disk=str(tmp_path))
    first = cached_sweep(**kw)
    files = list(tmp_path.glob("diameter_sweep_*.nc"))
    assert len(files) == 1
    # bypass the memory cache: read back from disk
    g, m = WheelGeometry(), __import__("workbench.wheelfe", fromlist=["Material"]).Material()
    again = _cached.__wrapped__(g, kw["diameters"], 2, 2.0e3, 1.5e3, 1, m, 0.012, 0.5, str(tmp_path))
    xr.testing.assert_allclose(
        first[["frequency", "psi", "modal_mass", "mac"]], again[["frequency", "psi", "modal_mass", "mac"]]
    )
    assert again.ambiguous.dtype == bool and list(again.label_here.values.ravel()) == list(
        first.label_here.values.ravel()
    )
