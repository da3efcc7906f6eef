"""Mode assignment by MAP-EM (workbench.campaign.assignment).  Campaigns are SYNTHETIC with a known truth;
oracles: the generator's modes, and the Bayes classifier of the true lines (calibration)."""
from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from scipy import stats

from workbench.campaign import AssignmentWarning, assign_modes, candidate_modes, compare_assignment
from workbench.errors import DataError, ModelError

TABLE2 = {"(2,C)": 4240.4, "(6,R)": 3936.5, "(7,R)": 4736.0, "(5,1)": 4666.9, "(7,0)": 4547.5}
# well separated, like the paper's type A campaign; (5,1) and (7,0) are decoy candidates with no events.
# {label: (f916 [Hz], slope [Hz/m], count, d_min [m], d_max [m])}
SEPARATED = {"(2,C)": (4240.4, -4000.0, 160, 0.870, 0.916), "(6,R)": (3936.5, 1000.0, 25, 0.894, 0.909),
             "(7,R)": (4736.0, 1000.0, 15, 0.913, 0.916)}


@pytest.fixture(scope="module")
def shipped_fit(shipped):
    return assign_modes(*shipped)


def test_default_candidates_are_the_squeal_band_modes(shipped):
    modal = shipped[1]
    cand = candidate_modes(modal)
    f = dict(zip(modal["mode"].values, modal["frequency_measured"].values))
    assert all(500.0 <= f[m] <= 6000.0 for m in cand)
    assert {"(2,0)", "(0,C)", "(4,2)"}.isdisjoint(cand)        # 387, 111.3 and 6032.7 Hz: outside the band
    assert len(cand) == 21 and {"(2,C)", "(6,R)", "(7,R)"} <= set(cand)


def test_shipped_campaign_recovers_generator_modes(shipped, shipped_fit):
    events, _ = shipped
    res = shipped_fit
    ds, comp = res.events, res.components
    n_a = int((events["wheel_type"].values == "A").sum())
    assert ds.sizes["event"] == n_a == 300
    cmp = compare_assignment(res)
    print(f"\nshipped campaign, type A: accuracy {cmp['accuracy']:.4f} (n={cmp['n']}, unassigned "
          f"{cmp['n_unassigned']}), mean assignment probability {cmp['mean_probability']:.4f}, "
          f"EM iterations {ds.attrs['iterations']} (total {ds.attrs['iterations_total']})")
    print(comp[comp.n_assigned > 0][["mode", "f916 [Hz]", "slope [Hz/m]", "sigma [Hz]", "weight", "n_assigned"]]
          .to_string(index=False))
    assert cmp["accuracy"] >= 0.99
    assert ds.attrs["converged"] == 1 and ds.attrs["iterations"] < 500
    used = comp.set_index("mode")
    # generator: Table 2 at 916 mm, slopes -4 / +1 / +1 Hz/mm, scatter 3 Hz (data/synthetic/generate.py)
    for mode, (f0, slope) in {"(2,C)": (4240.4, -4000.0), "(6,R)": (3936.5, 1000.0), "(7,R)": (4736.0, 1000.0)}.items():
        assert used.loc[mode, "f916 [Hz]"] == pytest.approx(f0, abs=4.0)
        assert used.loc[mode, "slope [Hz/m]"] == pytest.approx(slope, abs=700.0 if mode == "(7,R)" else 300.0)
        assert 2.0 < used.loc[mode, "sigma [Hz]"] < 4.5
    assert used["n_assigned"].sum() == 300 and set(used.index[used.n_assigned > 0]) == {"(2,C)", "(6,R)", "(7,R)"}
    # probabilities: rows sum to 1 with the background
    total = ds["probability"].sum("mode") + ds["p_background"]
    np.testing.assert_allclose(total.values, 1.0, atol=1e-12)


def test_separated_synthetic_campaigns_accuracy_and_calibration(make_events):
    rng = np.random.default_rng(61)
    accs, probs = [], []
    for _ in range(8):
        ev = make_events(rng, SEPARATED)
        res = assign_modes(ev, TABLE2)
        cmp = compare_assignment(res)
        accs.append(cmp["accuracy"])
        probs.append(cmp["mean_probability"])
        assert res.events.attrs["converged"] == 1
    print(f"\nseparated synthetic campaigns: accuracy min {min(accs):.4f}, mean posterior {np.mean(probs):.4f}")
    assert min(accs) > 0.97
    assert abs(np.mean(probs) - np.mean(accs)) < 0.02


def test_balanced_campaigns_over_the_full_diameter_range(make_events, modal_test):
    """Three modes with 40 events each on 870-916 mm wheels, decoy candidates = all 21 modal-test modes in the
    band.  A staged start alone fails on some seeds (a mode with 2 events in the first window gets a wrong slope);
    the better of the two starts is kept.  The (7,R) line runs to 4690 Hz at 870 mm, 23 Hz from the (5,1) decoy,
    so an event there may be flagged ambiguous, but none is assigned wrongly."""
    spec = {"(2,C)": (4240.4, -4000.0, 40, 0.870, 0.916), "(7,R)": (4736.0, 1000.0, 40, 0.870, 0.916),
            "(6,R)": (3936.5, 1000.0, 40, 0.870, 0.916)}
    accs = []
    for seed in range(6):
        res = assign_modes(make_events(np.random.default_rng(seed), spec), modal_test)
        cmp = compare_assignment(res)
        accs.append(cmp["accuracy"])
        assert cmp["accuracy"] > 0.97 and cmp["accuracy_assigned"] == 1.0
        assert len(res.events.attrs["starts_log_posterior"].split(",")) == 2
    print(f"\nbalanced full-range campaigns: accuracy {np.round(accs, 4).tolist()}")


def test_overlapping_modes_probabilities_calibrated(make_events):
    """Two parallel lines 8 Hz apart with 3 Hz scatter: the Bayes accuracy is Phi(4/3) = 0.909; EM's mean
    assignment probability must match its own accuracy (calibration) within 0.03 and the accuracy must be within
    0.03 of the Bayes rate (pooled over 10 campaigns of 300 events)."""
    rng = np.random.default_rng(7)
    modal = {"(2,C)": 4000.0, "(3,C)": 4008.0}
    modes = {"(2,C)": (4000.0, -2000.0, 150, 0.870, 0.916), "(3,C)": (4008.0, -2000.0, 150, 0.870, 0.916)}
    correct, pmax = [], []
    for _ in range(10):
        ev = make_events(rng, modes)
        res = assign_modes(ev, modal, slopes={"(2,C)": -2000.0, "(3,C)": -2000.0}, intercept_prior_sd=5.0)
        ds = res.events
        correct.append(ds["assigned_mode"].values == ds["mode_given"].values)
        pmax.append(ds["assignment_probability"].values)
    acc, mp = np.concatenate(correct).mean(), np.concatenate(pmax).mean()
    bayes = stats.norm.cdf(4.0 / 3.0)
    print(f"\noverlapping modes: argmax accuracy {acc:.4f}, mean assignment probability {mp:.4f}, Bayes {bayes:.4f}")
    assert abs(mp - acc) < 0.03
    assert abs(acc - bayes) < 0.03
    assert int(res.events.attrs["n_ambiguous"]) > 0          # many events below min_probability 0.9


def test_outlier_is_flagged_unassigned_and_kept(shipped, shipped_fit):
    events, modal = shipped
    a = events.isel(event=np.flatnonzero(events["wheel_type"].values == "A"))
    odd = a.isel(event=[0]).assign_coords(event=["OUTLIER"])
    odd["frequency"] = ("event", [6700.0])                  # > 1000 Hz from every candidate (nearest 5639.4 Hz)
    odd["diameter"] = ("event", [0.905])
    with_outlier = xr.concat([a, odd], dim="event")
    res = assign_modes(with_outlier, modal)
    ds = res.events
    assert ds.sizes["event"] == 301 and "OUTLIER" in ds["event"].values
    o = ds.sel(event="OUTLIER")
    assert bool(o["unassigned"]) and bool(o["no_fit"]) and float(o["min_abs_z"]) > 4
    assert float(o["p_background"]) > 0.99
    assert "every mode" in str(o["reason"].values)
    assert ds.attrs["n_unassigned"] == 1
    # the other events and the fitted lines are unaffected (the background absorbs the outlier)
    base = shipped_fit
    np.testing.assert_array_equal(ds["assigned_mode"].values[:-1], base.events["assigned_mode"].values)
    c, c0 = res.components.set_index("mode"), base.components.set_index("mode")
    for m in ("(2,C)", "(6,R)", "(7,R)"):
        assert c.loc[m, "f916 [Hz]"] == pytest.approx(c0.loc[m, "f916 [Hz]"], abs=0.05)
        assert c.loc[m, "sigma [Hz]"] == pytest.approx(c0.loc[m, "sigma [Hz]"], abs=0.05)


def test_priors_anchor_a_mode_with_few_events(make_events):
    rng = np.random.default_rng(3)
    modes = dict(SEPARATED)
    modes["(7,R)"] = (4736.0 + 6.0, 1000.0, 2, 0.900, 0.905)   # only 2 events, 11-16 mm from 916
    ev = make_events(rng, modes)
    res = assign_modes(ev, TABLE2, slopes={"(2,C)": -4000.0, "(6,R)": 1000.0, "(7,R)": 1000.0},
                       slope_prior_sd=300.0)                 # 0.3 Hz/mm
    c = res.components.set_index("mode")
    # a line through 2 points 11-16 mm away would be free; the MAP line stays near the modal test and prior
    assert abs(c.loc["(7,R)", "slope [Hz/m]"] - 1000.0) < 3 * 300.0
    assert abs(c.loc["(7,R)", "f916 [Hz]"] - 4736.0) < 20.0
    assert c.loc["(7,R)", "n_assigned"] == 2
    assert c.loc["(2,C)", "prior_slope [Hz/m]"] == pytest.approx(-4000.0, rel=1e-12)   # SI in, SI out
    assert c.loc["(2,C)", "prior_slope_sd [Hz/m]"] == pytest.approx(300.0, rel=1e-12)
    # empty decoy components stay exactly at their priors' means up to the weak data pull (none here)
    assert c.loc["(5,1)", "f916 [Hz]"] == pytest.approx(4666.9, abs=1e-6)
    assert c.loc["(5,1)", "slope [Hz/m]"] == pytest.approx(0.0, abs=1e-6)
    assert compare_assignment(res)["accuracy"] > 0.97


def test_iteration_report_and_non_convergence_warning(make_events):
    ev = make_events(np.random.default_rng(5), SEPARATED)
    with pytest.warns(AssignmentWarning, match="not converged"):
        res = assign_modes(ev, TABLE2, max_iter=1, continuation=None)
    assert res.events.attrs["converged"] == 0 and res.events.attrs["iterations"] == 1
    res = assign_modes(ev, TABLE2)
    assert res.events.attrs["converged"] == 1 and 1 < res.events.attrs["iterations"] < 500
    assert res.events.attrs["iterations_total"] >= res.events.attrs["iterations"]


def test_errors(shipped, make_events):
    events, modal = shipped
    with pytest.raises(ModelError, match="no events of wheel type 'Z'"):
        assign_modes(events, modal, wheel_type="Z")
    rng = np.random.default_rng(9)
    far = make_events(rng, {"(2,C)": (3200.0, 0.0, 30, 0.905, 0.916)})   # > 700 Hz from every candidate
    with pytest.raises(ModelError, match="far from every candidate mode"):
        assign_modes(far, TABLE2)
    bad = make_events(rng, SEPARATED)
    f = bad["frequency"].values.copy()
    f[3] = np.nan
    bad["frequency"] = ("event", f)
    with pytest.raises(DataError, match="non-finite") as info:
        assign_modes(bad, TABLE2)
    assert info.value.problems[0].column == "frequency" and info.value.problems[0].row == int(bad["row"][3])
    ok = make_events(rng, SEPARATED)
    with pytest.raises(ModelError, match="modes"):
        assign_modes(ok, TABLE2, modes=["(9,R)"])
    with pytest.raises(ModelError, match="slopes"):
        assign_modes(ok, TABLE2, modes=["(2,C)", "(6,R)"], slopes={"(7,R)": 1000.0})
    with pytest.raises(ModelError, match="wheel_type"):
        assign_modes(ok.drop_vars("wheel_type"), TABLE2)
    assert assign_modes(ok.drop_vars("wheel_type"), TABLE2, wheel_type=None).events.sizes["event"] == 200


def test_label_frequencies_reproduces_the_decisions(shipped, shipped_fit):
    """The observation model applied to the assigned events themselves returns their decisions: the same fitted
    mixture, the same rule (argmax, |z| > z_max to every mode, probability < min_probability)."""
    from workbench.campaign.assignment import UNASSIGNED, label_frequencies
    ds = shipped_fit.events
    got = label_frequencies(shipped_fit, ds["frequency"].values, ds["diameter"].values)
    want = np.where(ds["unassigned"].values, UNASSIGNED, ds["assigned_mode"].values.astype(str))
    assert (got == want).all()
    # broadcasting over a grid of runs, NaN = no squeal
    comp = shipped_fit.components.set_index("mode")
    f = np.array([[comp.loc["(2,C)", "f916 [Hz]"], np.nan, 5990.0]])
    lab = label_frequencies(shipped_fit, f, np.array([[0.916]]))
    assert lab.shape == (1, 3) and lab[0, 0] == "(2,C)" and lab[0, 1] == "" and lab[0, 2] == UNASSIGNED
    # on the (2,C) line at a worn diameter: still (2,C), whatever mode the model says it is
    d = 0.880
    on_line = comp.loc["(2,C)", "f916 [Hz]"] + comp.loc["(2,C)", "slope [Hz/m]"] * (d - 0.916)
    assert label_frequencies(shipped_fit, on_line, d) == "(2,C)"
    # with the recorded frequency's scatter (the observation model of a model run): 5 sigma_k off the line is no
    # fit for the rule itself, but with 25 Hz of scatter part of the recordings land in the line's window
    from workbench.campaign.assignment import label_probabilities
    s = comp.loc["(2,C)", "sigma [Hz]"]
    off = on_line + 5.0 * s
    assert label_frequencies(shipped_fit, off, d) == UNASSIGNED
    k = list(shipped_fit.components["mode"]).index("(2,C)")
    p0 = label_probabilities(shipped_fit, off, d, 0.0)
    p25 = label_probabilities(shipped_fit, off, d, 25.0)
    assert p0[-1] == 1.0 and 0.05 < p25[k] < 0.95 and p25.sum() == pytest.approx(1.0, abs=1e-6)
    with pytest.raises(ModelError, match="frequency_sd"):
        label_probabilities(shipped_fit, off, d, -1.0)
    with pytest.raises(ModelError, match="diameter"):
        label_probabilities(shipped_fit, off, np.nan, 25.0)


def test_recording_scatter_bounds_the_measurement_scatter(shipped, shipped_fit):
    """The observation model's recorded-frequency scatter is the pooled fitted sd of the events' lines.
    The shipped campaign's generator scatters every frequency by 3 Hz (data/synthetic/generate.py) about its line:
    the bound is that 3 Hz within the sampling error of ~300 events and the MAP prior (a real expectation), and at
    it a squeal exactly on the (2,C) line is labelled (2,C), as every event on it was (with 25 Hz, the likelihood's
    sigma_f, 60 % of such squeal would be unassigned: the contradiction the bound removes)."""
    from workbench.campaign.assignment import label_probabilities, recording_scatter
    s = recording_scatter(shipped_fit)
    assert 2.6 < s < 3.8
    comp = shipped_fit.components.set_index("mode")
    d = 0.900
    on_line = comp.loc["(2,C)", "f916 [Hz]"] + comp.loc["(2,C)", "slope [Hz/m]"] * (d - 0.916)
    k = list(shipped_fit.components["mode"]).index("(2,C)")
    assert label_probabilities(shipped_fit, on_line, d, s)[k] > 0.95
    assert label_probabilities(shipped_fit, on_line, d, 25.0)[k] < 0.6


def test_recording_scatter_refuses_what_it_cannot_bound(shipped_fit):
    """No assigned event, or components without the fitted sd: a ModelError naming the assignment."""
    import dataclasses

    from workbench.campaign.assignment import recording_scatter
    comp = shipped_fit.components.copy()
    comp["n_assigned"] = 0
    with pytest.raises(ModelError, match="no event is assigned"):
        recording_scatter(dataclasses.replace(shipped_fit, components=comp))
    with pytest.raises(ModelError, match="n_assigned"):
        recording_scatter(dataclasses.replace(shipped_fit, components=comp.drop(columns=["n_assigned"])))
