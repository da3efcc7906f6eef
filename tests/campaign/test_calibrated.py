"""The calibration step end to end (small), its files and headline, and the CLI's early exits."""
import numpy as np
import pytest

from workbench import datasets
from workbench.cli import main


def test_calibrate_bad_uncertainty_exits_2_before_work(tmp_path, capsys):
    bad = tmp_path / "u.toml"
    bad.write_text("[hyper.mu0]\nprior = 'gaussian'\n")
    events = datasets.path("synthetic/model_campaign_events.csv")
    rc = main(["calibrate", "--events", str(events), "--uncertainty", str(bad), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and "hyper.kh_scatter" in err and "missing entry" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_calibrate_bad_out_exits_2(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    events = datasets.path("synthetic/model_campaign_events.csv")
    assert main(["calibrate", "--events", str(events), "--out", str(f)]) == 2


def test_validate_rejects_bad_uncertainty(tmp_path, capsys):
    bad = tmp_path / "u.toml"
    bad.write_text("not toml [")
    assert main(["validate", "--uncertainty", str(bad), "--out", str(tmp_path / "o")]) == 2


@pytest.mark.parametrize("command", ["calibrate", "validate"])
@pytest.mark.parametrize("value", ["-1", "nan", "inf", "3 Hz"])
def test_bad_recording_sd_exits_2_before_work(tmp_path, capsys, command, value):
    """--recording-sd is a measurement scatter [Hz]: a negative, NaN, infinite or non-numeric value is refused
    with the option named, before any work and without writing the output directory."""
    events = datasets.path("synthetic/model_campaign_events.csv")
    try:
        rc = main([command, "--events", str(events), "--recording-sd", value, "--out", str(tmp_path / "o")])
    except SystemExit as exc:                 # argparse refuses a non-number itself (exit 2)
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2 and "--recording-sd" in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_calibrate_step_small(tmp_path, monkeypatch):
    """40 model-generated events, 16 samples, no MCMC: the files, a finite posterior table inside the bounds, the
    held-out scores next to the baselines with the same baseline numbers as the score step's."""
    from workbench.campaign.calibrated import calibration_headline, write_calibration
    from workbench.campaign.validate import validate
    from workbench.io import load_events
    monkeypatch.setenv("WORKBENCH_CACHE_DIR", str(tmp_path / "cache"))
    ev = load_events(datasets.path("synthetic/model_campaign_events.csv"))
    ev = ev.isel(event=np.arange(40))
    res = validate(ev, progress=False, calibrate=True, n_samples=16, mcmc=False, n_boot=200, n_permutations=99)
    cal = res.calibration
    assert cal is not None
    t = cal.table
    b = cal.model.bounds
    lo, hi = t["posterior_2.5%"].to_numpy(), t["posterior_97.5%"].to_numpy()
    assert ((lo >= b[:, 0] - 1e-12) & (hi <= b[:, 1] + 1e-12)).all()
    S, S0 = cal.report.scores, res.scored.report.scores
    for base in ("majority", "logistic"):
        a = S[(S["model"] == base) & (S["score"] == "log_loss")]["estimate"].iloc[0]
        a0 = S0[(S0["model"] == base) & (S0["score"] == "log_loss")]["estimate"].iloc[0]
        assert a == pytest.approx(a0, rel=1e-12)          # same folds, same events: the same baseline numbers
    assert (S["model"] == "forward").any()
    text = calibration_headline(cal)
    assert text.startswith("On held-out events") and "baselines" in text
    files = write_calibration(cal, tmp_path / "out", synthetic=True, figures=True)
    names = {f.name for f in files}
    assert {"posterior.csv", "predictive.csv", "scores.csv", "summary.md", "mode_map.png", "posterior_pairs.png",
            "mode_shares.png", "sobol_indices.png", "cannot_explain.csv"} <= names
    assert (tmp_path / "out" / "summary.md").read_text().startswith("**SYNTHETIC")


@pytest.mark.slow
def test_calibrate_step_targeted(tmp_path, monkeypatch):
    """The targeted second bank: 40 model-generated events, 16 broad + 16 targeted samples; the results come from
    the combined bank (32 samples with their mixture densities), whose Kish ESS at the calibrated theta is larger
    than the broad bank's, and the summary states both."""
    from workbench.campaign.calibrated import calibration_summary
    from workbench.campaign.validate import validate
    from workbench.io import load_events
    monkeypatch.setenv("WORKBENCH_CACHE_DIR", str(tmp_path / "cache"))
    ev = load_events(datasets.path("synthetic/model_campaign_events.csv"))
    ev = ev.isel(event=np.arange(40))
    res = validate(ev, progress=False, calibrate=True, n_samples=16, mcmc=False, n_boot=100, n_permutations=99,
                   targeted=True)
    cal = res.calibration
    assert cal.bank.n_samples == 32 and cal.bank.log_proposal.shape == (cal.bank.code.shape[0], 32)
    assert "targeted bank" in cal.timings
    assert np.median(cal.ess_final) > np.median(cal.ess_broad)
    assert "broad + targeted" in calibration_summary(cal, True)


@pytest.mark.slow
def test_known_answer_through_the_assignment(tmp_path, monkeypatch):
    """Issue 12's known answer as ``workbench validate`` computes it: the campaign the squeal model generated, its
    modes assigned from the frequencies, the runs seen through the same assignment (the observation model), 64
    samples per event.  The model run at the generator's hidden true hyperparameters (predicted fold by fold on the
    same banks) lies inside the calibrated model's 95 % bootstrap interval of the held-out log-loss, and the
    calibrated model is not significantly worse than either baseline (the paired interval of the difference reaches
    0 or below; before the observation model it was +0.61 [+0.2, +1.4] nats worse).  Beating them significantly is
    not expected: on this campaign's assigned labels the model at the truth itself, with 128 direct draws per
    event, scores 0.560 nats on the non-singleton events against the majority's 0.565
    (benchmarks/known_answer_headroom.py).  (Accuracy
    cannot beat the majority on a campaign of this model: it makes (2,C) the most probable mode of almost every
    event; docs/architecture.md.)"""
    import importlib.util

    from workbench.campaign.uncertainty import load_uncertainty
    from workbench.campaign.validate import calibration_step, validate
    monkeypatch.setenv("WORKBENCH_CACHE_DIR", str(tmp_path / "cache"))
    spec = importlib.util.spec_from_file_location("gen", datasets.DATA_DIR / "synthetic" / "generate_model_campaign.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    truth = np.array([gen.TRUTH[n] for n in load_uncertainty().names])
    res = validate(datasets.path("synthetic/model_campaign_events.csv"), progress=False, calibrate=False,
                   n_boot=200, n_permutations=99)
    cal = calibration_step(res.selected, res.scored, assigned=res.assigned, mcmc=False, n_boot=1000,
                           n_permutations=99, reference_theta=truth)
    S = cal.report.scores
    ll = S[S["score"] == "log_loss"].set_index("model")
    model = ll.loc["model"]
    assert model["ci_low"] <= ll.loc["true hyperparameters", "estimate"] <= model["ci_high"]
    for base in ("majority", "logistic"):
        assert ll.loc[f"model - {base}", "ci_low"] <= 0.0
    assert any(n.startswith("observation model") for n in cal.notes)
    assert any(n.startswith("the 5 fold refits of the assignment raised") for n in cal.notes)


@pytest.mark.parametrize("value", [-1.0, float("nan"), "x"])
def test_calibrate_step_refuses_a_bad_recording_sd_before_the_bank(value, monkeypatch):
    """The API refuses a bad recording_sd with a ModelError naming it, before any model run."""
    from workbench.campaign import calibrated
    from workbench.errors import ModelError

    def no_bank(*a, **k):
        raise AssertionError("the run bank was started")
    monkeypatch.setattr(calibrated, "build_run_bank", no_bank)
    from workbench.campaign.validate import validate
    res = validate(datasets.path("synthetic/model_campaign_events.csv"), progress=False, calibrate=False,
                   n_boot=10, n_permutations=9)
    sc = res.scored.scored
    pos = {e: i for i, e in enumerate(res.selected.ids)}
    ev = res.selected.events.isel(event=[pos[e] for e in sc["event_id"].astype(str)])
    with pytest.raises(ModelError, match="recording_sd"):
        calibrated.calibrate_step(ev, sc["assigned_mode"].astype(str).tolist(), recording_sd=value,
                                  assignment=res.assigned.assignment)
