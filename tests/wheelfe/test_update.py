"""Model updating recovers a known dimension from FE-generated 'measurements'."""

import pytest

from workbench.wheelfe import WheelGeometry
from workbench.wheelfe.update import fe_frequencies, parse_label, update_geometry


def test_parse_label():
    assert parse_label("(3,1)") == (3, "axial")
    assert parse_label("(7,R)") == (7, "radial")
    assert parse_label("(2,C)") == (2, "circumferential")
    assert parse_label("(2,R)#2") == (2, "radial")


def test_recovers_web_thickness():
    truth = WheelGeometry(web_thickness_rim=0.025)
    labels = ["(2,0)", "(3,0)", "(2,R)", "(2,1)"]
    tab = fe_frequencies(truth, labels, f_max=3.5e3)
    assert (tab["matched_by"] == "label").all()
    targets = tab["frequency"].to_dict()
    res = update_geometry(targets, parameters=["web_thickness_rim"], geometry=WheelGeometry(), max_nfev=15)
    # same mesh topology and model as the synthetic truth: recovered to 0.1 mm, frequencies to 0.05 % rms
    assert res.final["web_thickness_rim"] == pytest.approx(0.025, abs=1e-4)
    assert res.rms_final < 0.05 < res.rms_initial


def test_diameter_sweep():
    import numpy as np

    from workbench.wheelfe.model import wheel_modal_model
    from workbench.wheelfe.sweep import diameter_sweep, worn_geometry

    g = WheelGeometry()
    assert worn_geometry(g, 0.896).rim_depth == pytest.approx(g.rim_depth - 0.010, abs=1e-15)
    sw = diameter_sweep([0.916, 0.896, 0.876], labels=["(2,0)", "(3,R)", "(2,C)"], n_max=3, f_max=5.0e3)
    ref = wheel_modal_model(n_max=3, f_max=5.0e3)
    # same model at the nominal diameter (identical computation: 1e-9 relative)
    assert float(sw.frequency.sel(diameter=0.916, mode="(3,R)")) == pytest.approx(
        float(ref.frequency.sel(mode="(3,R)")), rel=1e-9
    )
    # a thinner rim lowers the rim-dominated (3,R) frequency monotonically
    assert np.all(np.diff(sw.frequency.sel(mode="(3,R)").values) < 0)
    # tracked by shape: successive MAC close to 1 (small diameter steps; 0.9 is a loose floor)
    assert not np.any(np.isnan(sw.frequency.values))
    assert float(sw.mac.min()) > 0.9
    # a mode leaving the solved range is reported lost (NaN), not replaced by an unrelated one
    lost = diameter_sweep([0.916, 0.876], labels=["(2,C)"], n_max=2, f_max=4.6e3)
    assert np.isnan(float(lost.frequency.sel(diameter=0.876, mode="(2,C)")))
