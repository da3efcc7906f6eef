"""``validate --wheel-modes``: a modal model of one's own, moved to each event's diameter along the regression
slopes (``modal_model="shifted"``), threaded through the per-event runner; another wheel type is modelled only with
its own modal test and modal model; the calibration (which samples the project FE's tread shapes) is refused with
it, before any work."""
from __future__ import annotations

import time

import numpy as np
import pytest

from workbench.campaign import runner
from workbench.campaign.assignment import REFERENCE_DIAMETER
from workbench.campaign.validate import select_step, validate
from workbench.cli import main
from workbench.datasets import fetch
from workbench.errors import ModelError
from workbench.io import load_wheel_modes

FAST = dict(n_creepage=5, n_boot=50, n_permutations=49, progress=False, calibrate=False, scheduler="sync")
SHIPPED = "wheel/wheel_modes_type_A_916mm.csv"


def _edited(text: str, frequencies: dict[str, float], column: int) -> str:
    """A CSV text with the frequency cell (``column``, counted after the quoted mode label) of some modes set."""
    out = []
    for line in text.splitlines():
        for mode, f in frequencies.items():
            head = f'"{mode}",'
            if line.startswith(head):
                rest = line[len(head):].split(",")
                rest[column - 1] = repr(float(f))
                line = head + ",".join(rest)
        out.append(line)
    return "\n".join(out) + "\n"


@pytest.fixture(scope="module")
def own_file(tmp_path_factory):
    """The shipped modal model as a file of one's own, with (2,C) raised by 40 Hz (a different wheel)."""
    ds = load_wheel_modes(fetch(SHIPPED))
    f2c = float(ds["frequency"].sel(mode="(2,C)")) + 40.0
    path = tmp_path_factory.mktemp("own") / "own_modes.csv"
    path.write_text(_edited(fetch(SHIPPED).read_text(encoding="utf-8"), {"(2,C)": f2c}, 3), encoding="utf-8")
    return path


def test_event_batch_uses_the_given_modal_model(own_file):
    """Row frequencies: the own model's (2,C) is the shipped one's + 40 Hz at every diameter (same slope), every
    other mode and the masses, damping and psi identical."""
    own = load_wheel_modes(own_file)
    d = np.array([0.870, 0.893, REFERENCE_DIAMETER])
    q, v = np.full(3, 20e3), np.full(3, 10.0)
    slopes = {"(2,C)": -4000.0}
    a = runner.event_batch(d, q, v, modal_model="shifted", slopes=slopes)
    b = runner.event_batch(d, q, v, modal_model="shifted", slopes=slopes, wheel_modes=own)
    assert a.labels == b.labels
    k = a.labels.index("(2,C)")
    np.testing.assert_allclose(b.frequency[:, k] - a.frequency[:, k], 40.0, rtol=0, atol=1e-9)
    rest = np.arange(len(a.labels)) != k
    np.testing.assert_array_equal(b.frequency[:, rest], a.frequency[:, rest])
    for name in ("damping_ratio", "modal_mass", "psi"):
        np.testing.assert_array_equal(getattr(b, name), getattr(a, name))
    # the per-event path (SquealCase) sees the same model
    case = runner.event_case(0.893, 20e3, 10.0, modal_model="shifted", slopes=slopes, wheel_modes=own)
    f = case.wheel_modes["frequency"].sel(mode="(2,C)").item()
    assert f == pytest.approx(b.frequency[1, k], abs=1e-9)


def test_own_modal_model_refused_with_the_sweep(own_file):
    own = load_wheel_modes(own_file)
    with pytest.raises(ModelError, match="modal_model='shifted'"):
        runner.event_batch([0.9], [20e3], [10.0], modal_model="sweep", wheel_modes=own)
    with pytest.raises(ModelError, match="modal_model='shifted'"):
        select_step(None, modal_model="sweep", wheel_modes=own)
    with pytest.raises(ModelError, match="calibration samples the project FE"):
        validate(None, wheel_modes=own_file, progress=False)      # refused before the model runs


@pytest.mark.slow
def test_validate_with_the_shipped_model_given_equals_shifted(pick_events):
    """The shipped modal model given as one's own reproduces ``modal_model="shifted"`` exactly; the +40 Hz (2,C)
    model moves the (2,C) frequencies the model predicts."""
    ev = pick_events(10, 4, 4)
    a = validate(ev, modal_model="shifted", **FAST)
    b = validate(ev, wheel_modes=fetch(SHIPPED), **FAST)
    assert b.selected.modal_model == "shifted" and b.selected.own_modal_data
    pa, pb = a.models[0].dataset, b.models[0].dataset
    np.testing.assert_array_equal(pa["probability"].values, pb["probability"].values)
    assert a.scored.report.scores.equals(b.scored.report.scores)
    assert pb.attrs["wheel_modes"].endswith("wheel_modes_type_A_916mm.csv")


def test_cli_wheel_modes_checks_before_work(tmp_path, capsys, own_file):
    t0 = time.perf_counter()
    cases = [(["--wheel-modes", str(own_file)], "--no-calibrate"),
             (["--wheel-modes", str(own_file), "--modal-model", "sweep", "--no-calibrate"], "--modal-model shifted"),
             (["--wheel-type", "B", "--wheel-modes", str(own_file), "--no-calibrate"], "--modal-test")]
    for k, (extra, expected) in enumerate(cases):
        out = tmp_path / f"v{k}"
        assert main(["validate", *extra, "--out", str(out), "--no-progress"]) == 2
        err = capsys.readouterr().err
        assert expected in err and "Traceback" not in err, err
        assert not out.exists()
    bad = tmp_path / "bad_modes.csv"
    bad.write_text(own_file.read_text(encoding="utf-8").replace("415.4266169", "-415.4"), encoding="utf-8")
    assert main(["validate", "--wheel-modes", str(bad), "--no-calibrate", "--out", str(tmp_path / "vb"),
                 "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "bad_modes.csv" in err and "modal_mass" in err
    assert time.perf_counter() - t0 < 60


@pytest.mark.slow
def test_other_wheel_type_with_its_own_modal_data(tmp_path, shipped_events):
    """Type B runs once it has modal data of its own. The shipped SYNTHETIC campaign's type B wheel has (2,C) at
    4010 Hz and (5,R) at 3105 Hz at 916 mm (data/synthetic/generate.py, OTHER_TYPES); its modal test and modal
    model here are type A's files with those two frequencies (a stand-in wheel: this checks the plumbing). Its
    events are then assigned to those modes (with type A's Table 2 none of the 75 could be), the FE df/dD of type
    A is not used, and the summary says so."""
    b = {"(2,C)": 4010.0, "(5,R)": 3105.0}
    mt = tmp_path / "modal_test_B.csv"
    mt.write_text(_edited(fetch("paper/modal_test_type_A.csv").read_text(encoding="utf-8"), b, 1), encoding="utf-8")
    wm = tmp_path / "wheel_modes_B.csv"
    wm.write_text(_edited(fetch(SHIPPED).read_text(encoding="utf-8"), b, 3), encoding="utf-8")
    res = validate(shipped_events, wheel_type="B", modal_test=mt, wheel_modes=wm, **FAST)
    assert res.selected.wheel_type == "B" and res.assigned.fe_slopes == {}
    counts = res.assigned.counts
    assert set(counts.index) == {"(2,C)", "(5,R)"} and counts.sum() >= 70, counts   # 60 + 15 generated
    assert any("FE df/dD (of type A) not used" in w for w in res.warnings)
    assert res.models[0].dataset.attrs["wheel_modes"].endswith("wheel_modes_B.csv")
