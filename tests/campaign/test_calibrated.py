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
