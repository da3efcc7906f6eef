"""One-at-a-time sensitivity of the dominance regions (workbench.squeal.sensitivity, ``SquealCase.sensitivity``) and
``workbench sensitivity``.  Modal models are SYNTHETIC (tests/squeal/conftest.py); nothing here is tuned to the
paper's figures."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from workbench.cli import main
from workbench.errors import ModelError
from workbench.io import write_wheel_modes
from workbench.squeal.sensitivity import PARAMETERS, MissingMode, Parameter, modal_value, scale_modes, sensitivity
from workbench.squeal.stability import dominance_regions, instabilities_table

SWEEP = np.round(np.arange(0.003, 0.0151, 0.0005), 6)     # coarse: 25 creepages
FACTORS = (0.8, 1.25)


@pytest.fixture(scope="module")
def res(case):
    calls = []
    out = case.sensitivity(SWEEP, factors=FACTORS, parameters=("kh", "modal_mass(0,C)", "damping"),
                           progress=lambda done, total, text: calls.append((done, total, text)))
    out.charts["progress"] = calls
    return out


def _points(regions, parameter, factor, mode, which="overall"):
    r = regions[(regions.parameter == parameter) & (regions.factor == factor) & (regions.which == which)
                & (regions["mode"] == mode)]
    return int(r.creepages.sum())


def test_shapes_and_progress(res):
    regions, summary = res                              # unpacks
    assert list(summary.parameter) == ["kh"] * 3 + ["modal_mass(0,C)"] * 3 + ["damping"] * 3
    assert list(summary.factor) == [0.8, 1.0, 1.25] * 3
    assert summary.note.eq("").all() and res.notes == []
    assert set(regions.which) == {"overall", "squeal"}
    for (p, f), g in regions.groupby(["parameter", "factor"]):
        for w in ("overall", "squeal"):            # the regions tile the sweep
            assert g[g.which == w].creepages.sum() == SWEEP.size
    np.testing.assert_allclose(summary.value[summary.parameter == "kh"], 8e8 * np.array([0.8, 1.0, 1.25]))
    np.testing.assert_allclose(summary.value[summary.parameter == "modal_mass(0,C)"], [80.0, 100.0, 125.0])
    calls = res.charts["progress"]
    assert [c[0] for c in calls] == list(range(1, 8)) and {c[1] for c in calls} == {7}
    assert calls[0][2] == "base"


def test_base_rows_equal_a_direct_chart(res, case):
    chart = case.stability_chart(SWEEP)
    table = instabilities_table(chart)
    for p in ("kh", "modal_mass(0,C)", "damping"):
        for w, var in (("overall", "dominant_mode"), ("squeal", "dominant_squeal_mode")):
            mine = res.regions[(res.regions.parameter == p) & (res.regions.factor == 1.0) & (res.regions.which == w)]
            direct = dominance_regions(chart, var)
            pd.testing.assert_frame_equal(mine[direct.columns].reset_index(drop=True), direct)
        row = res.summary[(res.summary.parameter == p) & (res.summary.factor == 1.0)].iloc[0]
        assert row["(2,C)B max loop gain"] == table[table.label == "(2,C)B"].loop_gain.max()
        assert row["(0,C) max loop gain"] == table[table.label == "(0,C)"].loop_gain.max()
        on = chart.creepage.values[chart.dominant_mode.values == "(2,C)B"] * 100
        assert row["(2,C)B start [%]"] == on.min() and row["(2,C)B end [%]"] == on.max()
        assert row["(7,R)B dominates"] == bool(np.any(chart.dominant_squeal_mode.values == "(7,R)B"))


def test_0C_modal_mass(res, case):
    # analytically: at the (0,C) resonance the wheel's Y11 ~ psi1^2 / (2 i zeta w^2 m) dominates the total Y11
    # (rail and contact spring are small there), so Term 1 ~ -Y11 g and the (0,C) loop gain scale as 1/m
    f0 = float(case.wheel_modes.frequency.sel(mode="(0,C)"))
    y = case.mobility([f0])["Y11"].sel(frequency=f0)
    assert abs(y.sel(component="wheel")) > 20 * abs(y.sel(component="total") - y.sel(component="wheel"))
    s = res.summary[res.summary.parameter == "modal_mass(0,C)"].set_index("factor")
    for f in FACTORS:
        yf = case.perturbed("modal_mass(0,C)", f).mobility([f0])["Y11"].sel(frequency=f0, component="wheel")
        assert abs(yf) / abs(y.sel(component="wheel")) == pytest.approx(1 / f, rel=0.02)
        assert s.loc[f, "(0,C) max loop gain"] / s.loc[1.0, "(0,C) max loop gain"] == pytest.approx(1 / f, rel=0.1)
    # a heavier (0,C) does not enlarge the creepage range where it dominates (and a lighter one does not shrink it)
    n = [_points(res.regions, "modal_mass(0,C)", f, "(0,C)") for f in (0.8, 1.0, 1.25)]
    assert n[0] >= n[1] >= n[2] and n[0] > n[2]
    assert s.loc[1.25, "(0,C) start [%]"] >= s.loc[1.0, "(0,C) start [%]"]
    # the squeal-band mode (2,C)B does not see the (0,C) modal mass
    np.testing.assert_allclose(s["(2,C)B max loop gain"], s.loc[1.0, "(2,C)B max loop gain"], rtol=1e-4)


def test_kh_moves_the_contact_coupled_2C_instability(res):
    s = res.summary[res.summary.parameter == "kh"].set_index("factor")
    f = s["(2,C)B frequency [Hz]"]
    assert f[0.8] < f[1.0] < f[1.25]                    # stiffer contact: higher contact-coupled resonance
    assert f[1.25] - f[0.8] > 0.5
    g = s["(2,C)B max loop gain"]
    assert abs(g[1.25] - g[0.8]) > 0.02 * g[1.0]
    # the (0,C) instability at ~111 Hz is not contact-coupled: kH leaves its loop gain alone
    np.testing.assert_allclose(s["(0,C) max loop gain"], s.loc[1.0, "(0,C) max loop gain"], rtol=1e-4)
    kinds = instabilities_table(res.charts[("kh", 1.25)])
    assert set(kinds[kinds.label == "(2,C)B"].kind) == {"contact-coupled resonance"}


def test_damping_scales_the_0C_gain(res):
    s = res.summary[res.summary.parameter == "damping"].set_index("factor")
    for f in FACTORS:   # at resonance Y11 ~ 1/zeta too
        assert s.loc[f, "(0,C) max loop gain"] / s.loc[1.0, "(0,C) max loop gain"] == pytest.approx(1 / f, rel=0.1)


def test_perturb_copies_and_touches_one_entry(case):
    before = case.wheel_modes.copy(deep=True)
    for name, var, direction in (("psi1(2,C)", "psi", 1), ("psi3(2,C)", "psi", 3),
                                 ("modal_mass(2,C)", "modal_mass", None)):
        new = case.perturbed(name, 1.1).wheel_modes
        diff = np.argwhere(~np.isclose(new[var].values, before[var].values))
        k = list(before["mode"].values).index("(2,C)")
        assert diff.tolist() == ([[k, direction - 1]] if direction else [[k]])
        np.testing.assert_allclose(new[var].values[tuple(diff[0])], 1.1 * before[var].values[tuple(diff[0])])
    np.testing.assert_allclose(case.perturbed("damping", 0.5).wheel_modes.damping_ratio, 0.5 * before.damping_ratio)
    assert case.perturbed("speed", 1.1).speed == pytest.approx(1.1 * case.speed)
    assert case.perturbed("speed", 1.1).mobility_operator.rotation_rate == pytest.approx(
        1.1 * case.mobility_operator.rotation_rate)
    assert case.perturbed("kh", 0.75).contact.kh == pytest.approx(6e8)
    assert case.wheel_modes.identical(before)
    # the squeal-level pieces the facade uses: the modal value and the scaled copy of a wheel modal model
    p = Parameter.parse("psi3(2,C)")
    assert (p.quantity, p.mode, p.modal) == ("psi3", "(2,C)", True)
    value, unit = modal_value(before, p)
    assert unit == "1" and modal_value(scale_modes(before, p, 2.0), p)[0] == 2.0 * value
    with pytest.raises(MissingMode):
        modal_value(before, Parameter.parse("modal_mass(9,R)"))


def test_errors(case):
    with pytest.raises(ModelError, match="bogus") as err:
        case.sensitivity(SWEEP, parameters=("kh", "bogus"))
    assert err.value.argument == "parameters"
    with pytest.raises(ModelError, match="factors"):
        case.sensitivity(SWEEP, factors=(0.8, -1.0))
    with pytest.raises(ModelError, match="parameters"):
        case.perturbed("psi4(2,C)", 1.1)
    with pytest.raises(ModelError, match="parameters"):
        Parameter.parse("modal_mass(2,Q)")            # not a mode label (workbench.labels)
    # the loop itself asks for nothing but charts and values: a parameter that does not apply is skipped
    calls = []

    def chart(p, f):
        calls.append((p, f))
        return case.stability_chart(SWEEP[:3])

    def value(p):
        raise MissingMode("parameters", f"no mode {p.mode} in the wheel modal model")

    out = sensitivity(chart, value, parameters=["psi1(2,C)"], factors=[0.5])
    assert calls == [(None, 1.0)] and out.notes == ["psi1(2,C): skipped, no mode (2,C) in the wheel modal model"]
    assert set(PARAMETERS) >= {"kh", "modal_mass(2,C)", "modal_mass(0,C)", "psi1(2,C)", "psi3(2,C)", "damping",
                               "speed"}


def test_cli_writes_its_files_and_skips_a_missing_mode(tmp_path, capsys, synth):
    modes = tmp_path / "modes.csv"
    write_wheel_modes(synth.drop_sel(mode="(0,C)"), modes)
    out = tmp_path / "out"
    rc = main(["sensitivity", "--wheel-modes", str(modes), "--factors", "0.9", "--creepage", "0.3:1.5:0.05",
               "--parameters", "kh", "modal_mass(0,C)", "--out", str(out)])
    assert rc == 0
    for name in ("sensitivity.csv", "summary.csv", "sensitivity.png"):
        assert (out / name).stat().st_size > 0
    summary = pd.read_csv(out / "summary.csv", keep_default_na=False)
    assert list(summary.parameter) == ["kh", "kh", "modal_mass(0,C)"]
    assert "no mode (0,C)" in summary.note.iloc[-1]
    regions = pd.read_csv(out / "sensitivity.csv")
    assert set(regions.parameter) == {"kh"} and set(regions.factor) == {0.9, 1.0}
    text = capsys.readouterr().out
    assert "(2,C)B max loop gain" in text and "skipped" in text


def test_damping_keeps_critically_damped_modes_at_one():
    """The shipped model sets (1,R) critically damped (zeta = 1, Sec. 4.2): ``damping`` x 1.1 or 1.25 (the default
    factors) scales every other mode and leaves (1,R) at 1 instead of refusing; a mode pushed above 1 is refused."""
    from workbench.datasets import fetch
    from workbench.io import load_wheel_modes
    modes = load_wheel_modes(fetch("wheel/wheel_modes_type_A_916mm.csv"))
    zeta = modes["damping_ratio"].values
    critical = zeta >= 1.0
    assert list(modes["mode"].values[critical]) == ["(1,R)"]
    p = Parameter.parse("damping")
    new = scale_modes(modes, p, 1.25)["damping_ratio"].values
    np.testing.assert_array_equal(new[critical], 1.0)
    np.testing.assert_allclose(new[~critical], 1.25 * zeta[~critical])
    assert modal_value(modes, p)[0] == pytest.approx(np.mean(zeta[~critical]))
    near = modes.copy(deep=True)
    near["damping_ratio"].values[0] = 0.95          # mode (0,C): 0.95 x 1.1 = 1.045
    with pytest.raises(ModelError, match=r"damping x 1.1 gives mode \(0,C\) a damping ratio of 1.04, above 1"):
        scale_modes(near, p, 1.1)


def test_cli_damping_with_the_shipped_model(tmp_path, capsys):
    """``workbench sensitivity`` with the default factors crashed at damping x 1.1 on the shipped model."""
    out = tmp_path / "s"
    assert main(["sensitivity", "--parameters", "damping", "--creepage", "0.5:0.8:0.1", "--out", str(out)]) == 0
    summary = pd.read_csv(out / "summary.csv")
    assert sorted(summary.factor) == [0.8, 0.9, 1.0, 1.1, 1.25]
