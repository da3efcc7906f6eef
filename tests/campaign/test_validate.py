"""campaign.validate / `workbench validate`: the steps end to end on a small subset of the shipped campaign; bad
campaigns."""
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from workbench.campaign.output import for_people
from workbench.campaign.validate import ModelResult, ValidationWarning, score_step, validate
from workbench.cli import main
from workbench.errors import ModelError
from workbench.io.netcdf import open_dataset

FILES = ["events.csv", "model.nc", "scores.csv", "confusion.csv", "reliability.csv", "permutation.csv",
         "frequency_error.csv", "hypotheses.csv", "hypothesis_load_bins.csv", "assignment_components.csv",
         "fits.csv", "ancova.csv", "modal_test_check.csv", "slope_test.csv", "fig8_lines.csv",
         "fig8_frequency_diameter.png", "fig7_wheel_loads.png", "confusion.png", "frequency_prediction.png",
         "reliability.png", "summary.md"]
FAST = dict(n_creepage=5, n_boot=100, n_permutations=99, progress=False, calibrate=False)   # forward only


@pytest.fixture(scope="module")
def small(tmp_path_factory, pick_events):
    out = tmp_path_factory.mktemp("validate")
    return validate(pick_events(13, 6, 6), out=out, **FAST), out


@pytest.mark.slow
def test_writes_every_file(small):
    res, out = small
    for name in FILES:
        assert (out / name).exists() and (out / name).stat().st_size > 0, name
    assert {p.name for p in res.files} == set(FILES) | {"diagnostics.csv"}
    first = (out / "summary.md").read_text().splitlines()[0]
    assert "SYNTHETIC" in first and res.synthetic


@pytest.mark.slow
def test_events_table(small):
    res, out = small
    assert (out / "events.csv").read_text().startswith("# SYNTHETIC CAMPAIGN")
    ev = pd.read_csv(out / "events.csv", comment="#")
    for c in ("event_id", "wheel_type", "diameter [mm]", "wheel_load [kN]", "frequency [Hz]", "assigned_mode",
              "assignment_probability", "predicted_mode", "predicted_frequency [Hz]"):
        assert c in ev.columns, c
    pcols = [f"p {c}" for c in res.classes]
    assert set(pcols) <= set(ev.columns) and len(ev) == 25
    np.testing.assert_allclose(ev[pcols].sum(axis=1), 1.0, atol=1e-9)
    assert set(ev["assigned_mode"]) == {"(2,C)", "(6,R)", "(7,R)"}
    assert res.classes[-2:] == ("other", "stable")
    nc = open_dataset(out / "model.nc")
    assert nc.sizes["event"] == 25 and "probability" in nc


@pytest.mark.slow
def test_memory_is_si_and_files_are_for_people(small):
    """In memory: m, N, m/s, Hz/m; the files: mm, kN, km/h, Hz/mm, converted where they are written."""
    res, out = small
    assert {"diameter [m]", "wheel_load [N]", "speed [m/s]"} <= set(res.events.columns)
    ev = pd.read_csv(out / "events.csv", comment="#")
    np.testing.assert_allclose(ev["diameter [mm]"], 1e3 * res.events["diameter [m]"], rtol=1e-9)
    np.testing.assert_allclose(ev["wheel_load [kN]"], 1e-3 * res.events["wheel_load [N]"], rtol=1e-9)
    np.testing.assert_allclose(ev["speed [km/h]"], 3.6 * res.events["speed [m/s]"], rtol=1e-9)
    fits = res.regressed.analysis["fits"]
    written = pd.read_csv(out / "fits.csv", comment="#")
    np.testing.assert_allclose(written["slope [Hz/mm]"], 1e-3 * fits["slope [Hz/m]"], rtol=1e-9)
    np.testing.assert_allclose(written["d_min [mm]"], 1e3 * fits["d_min [m]"], rtol=1e-9)
    assert list(written.columns) == list(for_people(fits).columns)
    assert "slope [Hz/m]" in res.assigned.assignment.components.columns


@pytest.mark.slow
def test_headline_and_hypotheses(small):
    res, _ = small
    h = res.headline
    assert h["n_scored"] == 25
    for k in ("accuracy", "balanced_accuracy", "kappa", "log_loss", "log_loss_majority", "log_loss_logistic"):
        assert np.isfinite(h[k]["estimate"]), k
    assert h["kappa"]["ci_low"] <= h["kappa"]["estimate"] <= h["kappa"]["ci_high"]
    assert 0 < h["permutation_p_accuracy"] <= 1
    assert list(res.tested.table["hypothesis"]) == ["a", "b", "c"]
    assert res.tested.table["model_says"].str.len().gt(0).all()


@pytest.mark.slow
def test_a_second_model_is_scored_next_to_the_first(small):
    """The hook of a calibrated model: further ModelResults of the same events are comparison rows; the first
    model's scores do not change."""
    res, _ = small
    forward = replace(res.models[0], name="forward")
    both = score_step(res.selected, res.assigned, [res.models[0], forward], n_boot=100, n_permutations=99)
    S = both.report.scores
    pd.testing.assert_frame_equal(S[S["model"].isin(set(res.scored.report.scores["model"]))].reset_index(drop=True),
                                  res.scored.report.scores)
    diff = S[(S["model"] == "model - forward") & (S["interval"] == "bootstrap percentile")]
    assert len(diff) == 5 and (diff[["estimate", "ci_low", "ci_high"]].to_numpy() == 0).all()
    np.testing.assert_equal(dict(both.headline), dict(res.headline))     # NaN equal to NaN
    # a model is its per-event mode probabilities: nothing else is needed to score it
    bare = score_step(res.selected, res.assigned, [ModelResult("model", res.model[["probability"]])], n_boot=100,
                      n_permutations=99)
    pd.testing.assert_frame_equal(bare.report.scores, res.scored.report.scores)
    assert bare.events["predicted_frequency [Hz]"].isna().all() and len(bare.frequency_error)


def test_bad_campaigns(tmp_path, pick_events, capsys):
    with pytest.raises(ModelError, match="no events of wheel type"):
        validate(pick_events(13, 6, 6), wheel_type="Z", **FAST)
    ev = pick_events(8, 0, 0)                         # a single mode
    ev["wheel_load"].values[0] = np.nan               # a NaN load
    ev["diameter"].values[1] = 0.860                  # outside the sweep range
    with pytest.warns(ValidationWarning) as caught:
        res = validate(ev, out=tmp_path, **FAST)
    assert capsys.readouterr().out == ""              # the library records, the CLI prints
    text = (tmp_path / "summary.md").read_text()
    assert "only one mode observed" in text and "no valid wheel load" in text and "outside the in-service" in text
    assert [str(w.message) for w in caught] == list(res.warnings)
    assert res.selected.warnings and res.assigned.warnings and res.tested.warnings
    assert res.events["modelled"].sum() == 6
    with pytest.raises(ModelError, match="outside the in-service"):
        validate(ev, on_bad="error", **FAST)


@pytest.mark.slow
def test_cli(tmp_path, capsys, pick_events):
    ev = pick_events(5, 3, 3)
    path = tmp_path / "events.csv"
    df = pd.DataFrame({"event_id": ev["event"].values, "wheel_type": ev["wheel_type"].values,
                       "diameter [mm]": 1e3 * ev["diameter"].values, "wheel_load [kN]": 1e-3 * ev["wheel_load"].values,
                       "frequency [Hz]": ev["frequency"].values})
    path.write_text("# SYNTHETIC subset of the shipped campaign\n" + df.to_csv(index=False))
    out = tmp_path / "out"
    import warnings
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rc = main(["validate", "--events", str(path), "--out", str(out), "--modal-model", "shifted", "--n-creepage",
                   "3", "--n-boot", "50", "--n-permutations", "49", "--no-progress", "--scheduler", "sync"])
    assert rc == 0
    assert not [w for w in caught if issubclass(w.category, ValidationWarning)]   # printed once, in the headline
    captured = capsys.readouterr()
    printed = captured.out
    assert (printed + captured.err).count("in-sample") == 1
    assert "accuracy" in printed and "kappa" in printed and "log-loss" in printed and "warning: " in printed
    assert (out / "summary.md").read_text().startswith("**SYNTHETIC")
    assert main(["validate", "--events", str(path), "--wheel-type", "Q", "--out", str(out), "--no-progress"]) == 2


def test_each_warning_text_once():
    """The forward and the calibrated hypotheses can raise the same warning: the result lists it once, in order."""
    from types import SimpleNamespace

    from workbench.campaign.validate import ValidationResult
    steps = (SimpleNamespace(warnings=("a", "b")), SimpleNamespace(warnings=()), SimpleNamespace(warnings=("b", "c")))
    assert ValidationResult.warnings.fget(SimpleNamespace(steps=steps)) == ("a", "b", "c")
