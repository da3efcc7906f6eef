"""The wheel modal model from the updated wheelset FE (``build_wheel_modes(fe="wheelset")``) and its diameter sweep."""
import warnings

import numpy as np
import pytest

from workbench import paper
from workbench.errors import ModelError
from workbench.wheel_model import build_wheel_modes, default_update, dfdD_table, sweep_modes, wheel_modes_at
from workbench.wheelfe.sweep import CacheWarning
from workbench.wheelfe.wheelset import WheelsetGeometry
from workbench.wheelfe.wheelset_sweep import _cached, cached_wheelset_sweep


@pytest.fixture(scope="module")
def model():
    return build_wheel_modes(fe="wheelset")        # ~20 s (updated wheelset, element 8 mm)


def test_table2_modes_take_the_measured_frequency_and_paper_rules(model):
    table2 = paper.modal_test()
    special = paper.section("wheel")["special_modes"]
    t2 = {str(t): str(k) for k, t in zip(model["mode"].values, model["table2"].values) if str(t)}
    # every Table 2 mode (23 + (0,C)) is matched by shape to one FE mode, which carries the measured label
    assert sorted(t2) == sorted(str(x) for x in table2["mode"].values)
    assert all(k == t for t, k in t2.items())
    for lab in table2["mode"].values:
        if lab != "(0,C)":
            assert model["frequency"].sel(mode=lab).item() == table2["frequency_measured"].sel(mode=lab).item()
    assert model["damping_ratio"].sel(mode="(2,C)").item() == pytest.approx(1.2e-4)          # Table 2
    assert model["damping_ratio"].sel(mode="(1,R)").item() == 1.0                             # Sec. 4.2
    assert model["frequency"].sel(mode="(0,0)").item() == special["mode_00_frequency"]        # Sec. 4.2
    assert model.attrs["fe"] == "wheelset" and model.attrs["table2_rule"] == "given"


def test_torsion_comes_from_the_wheelset_fe(model):
    """(0,C): the measured frequency, psi = (1, 0, 0), modal mass from the FE shape bounded by the two-disc shaft.

    Two discs of polar inertia J on a shaft, in anti-phase (node at mid-axle): the modal mass at radius R for a unit
    circumferential amplitude is 2 J / R^2 plus the axle's share, which lies between 0 (axle inertia neglected) and
    J_axle / R^2 (the whole axle moving with the wheels)."""
    t = model.sel(mode="(0,C)")
    a = model.attrs
    assert t["frequency"].item() == paper.section("wheel")["special_modes"]["mode_0C_frequency"]
    np.testing.assert_allclose(t["psi"].values, [1.0, 0.0, 0.0], atol=1e-9)
    R, J = a["contact_radius"], a["polar_inertia"]
    m = t["modal_mass"].item()
    assert m == a["mode_0C_mass"] == a["mode_0C_mass_fe"]
    assert 2 * J / R**2 < m < (2 * J + a["axle_polar_inertia"]) / R**2
    assert abs(a["mode_0C_fe_frequency"] / 111.3 - 1) < 0.02  # the FE torsion within 2 % of the measured


def test_unobserved_option_is_applied_and_recorded(model):
    assert model.attrs["unobserved_option"] == "include"
    names = [s.strip() for s in model.attrs["unobserved_modes"].split(";")]
    assert names and all(bool(model["unobserved"].sel(mode=k)) for k in names)
    down = build_wheel_modes(fe="wheelset", unobserved="downweight")
    w = down.attrs["unobserved_weight"]
    for k in model["mode"].values:
        ratio = down["modal_mass"].sel(mode=k).item() / model["modal_mass"].sel(mode=k).item()
        assert ratio == pytest.approx(1 / w if k in names else 1.0, rel=1e-12)
    with pytest.raises(ModelError, match="unobserved"):
        build_wheel_modes(fe="wheelset", unobserved="ignore")
    with pytest.raises(ModelError, match="fe"):
        build_wheel_modes(fe="bogie")


def test_sweep_reproduces_the_model_at_916_and_interpolates(model):
    at = wheel_modes_at(0.916, fe="wheelset")
    ref = model.sel(mode=at["mode"].values)
    for name in ("frequency", "frequency_fe", "modal_mass", "damping_ratio"):
        np.testing.assert_allclose(at[name].values, ref[name].values, rtol=1e-12, err_msg=name)
    sm = sweep_modes(fe="wheelset")
    assert sm.torsion_fe and sm.labels[sm.torsion] == "(0,C)"
    lo, hi = sm.at([0.8976])["frequency"][0], sm.at([0.9022])["frequency"][0]
    mid = sm.at([0.8999])["frequency"][0]
    np.testing.assert_allclose(mid, 0.5 * (lo + hi), rtol=1e-12)   # linear between the nodes 897.6 and 902.2 mm
    # the wheel gets lighter as it wears: the torsion's modal mass falls and its frequency rises
    a, b = sm.at([0.916, 0.870])["modal_mass"][:, sm.torsion], sm.at([0.916, 0.870])["frequency"][:, sm.torsion]
    assert a[1] < a[0] and b[1] > b[0]


def test_dfdD_table_of_the_wheelset_uses_the_model_labels(model):
    from workbench.wheel_model import default_sweep
    tab = dfdD_table(sweep=default_sweep("wheelset")).set_index("mode")
    assert set(tab.index) == set(str(x) for x in model["mode"].values)
    assert tab.loc["(2,C)", "table2"]


@pytest.mark.slow
def test_sweep_node_is_an_independent_fe_solve():
    """At 870 mm the sweep's FE frequencies are those of a separate FE run of the worn wheelset (same mesh)."""
    from workbench.wheelfe.sweep import worn_geometry
    from workbench.wheelfe.wheelset import contact_modes, wheelset_divisions, wheelset_modal_model
    upd = default_update()
    g = upd.geometry
    ws = wheelset_modal_model(WheelsetGeometry(worn_geometry(g.wheel, 0.870), g.axle), 10, 7.5e3, 1, upd.material,
                              divisions=wheelset_divisions(g))
    cm = contact_modes(ws)
    at = wheel_modes_at(0.870, fe="wheelset")
    for lab in ("(0,C)", "(2,C)", "(2,0)"):
        f = at["frequency_fe"].sel(mode=lab).item()
        assert np.min(np.abs(cm["frequency"].values - f)) < 1e-6 * f


def test_cache_is_checksummed(tmp_path):
    kw = dict(geometry=WheelsetGeometry(), diameters=(0.916, 0.906), n_max=2, f_max=1.5e3, label_f_max=1.2e3,
              disk=str(tmp_path))
    _cached.cache_clear()
    first = cached_wheelset_sweep(**kw)
    files = sorted(p.name for p in tmp_path.iterdir())
    assert any(f.endswith(".nc") for f in files) and any(f.endswith(".nc.sha256") for f in files)
    nc = next(p for p in tmp_path.iterdir() if p.name.endswith(".nc"))
    _cached.cache_clear()
    again = cached_wheelset_sweep(**kw)                            # from disk
    np.testing.assert_array_equal(again["frequency"].values, first["frequency"].values)
    nc.write_bytes(nc.read_bytes() + b"x")                         # damaged
    _cached.cache_clear()
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        redo = cached_wheelset_sweep(**kw)
    assert any(issubclass(x.category, CacheWarning) for x in w)
    np.testing.assert_allclose(redo["frequency"].values, first["frequency"].values, rtol=1e-9)
    _cached.cache_clear()
