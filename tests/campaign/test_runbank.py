"""The run bank's reweighting: probabilities sum to 1, P = 0 exactly where no sample gives a mode, the importance
estimate agrees with direct sampling from the target, Kish's ESS, and the disk cache with its checksum."""
import numpy as np
import pytest
import xarray as xr

from workbench.campaign.runbank import (
    RunBank,
    build_run_bank,
    cache_dir,
    draw_inputs,
    kish_ess,
    normalised_weights,
    predictive,
)
from workbench.campaign.uncertainty import load_uncertainty


@pytest.fixture(scope="module")
def model():
    return load_uncertainty()


def _fake_bank(model, E=30, S=256, seed=0, slope=0.0):
    """A bank whose 'model' is a known function of the inputs: mode 1 where mu0 > 0.64 + slope (D - 0.893 m) and
    the creepage is above 0.6 %, mode 0 elsewhere except the unobserved switch, which makes mode 2 at high
    creepage.  Diameters 870-916 mm."""
    inputs = draw_inputs(model, E, S, np.array([True, False]), seed)
    g = model.creepage_grid()
    d = np.linspace(0.870, 0.916, E)
    code = np.zeros((E, S, g.size), np.int16)
    code[(inputs["mu0"] > 0.64 + slope * (d[:, None] - 0.893))[..., None] & (g > 0.006)[None, None, :]] = 1
    code[(inputs["unobserved"] > 0.5)[..., None] & (g > 0.02)[None, None, :]] = 2
    freq = np.where(code == 1, 4000.0, 3000.0).astype(np.float32)
    return RunBank(np.array([f"e{i}" for i in range(E)]), d, np.full(E, 20e3), np.full(E, 16.7),
                   ("a", "b", "c", "stable"), code, freq, inputs, g)


def test_probabilities_sum_to_one_and_zero_only_if_never(model):
    bank = _fake_bank(model)
    p = predictive(bank, model, model.prior_median())
    assert np.allclose(p.probability.sum(axis=1), 1.0)
    assert (p.probability[:, 3] == 0).all()          # "stable" is never produced by this bank
    assert (p.probability[:, :3] > 0).all() and (p.se >= 0).all()
    assert ((1 <= p.ess) & (p.ess <= bank.n_samples)).all()


def test_reweighting_matches_direct_sampling(model):
    """P(mode b) at theta by reweighting vs the exact value of the fake model: P(mu0 > 0.64) P(creepage > 0.6 %)
    under the target distributions (independent computation with scipy), within 4 standard errors."""
    from scipy import stats
    bank = _fake_bank(model, E=40, S=512)
    theta = model.prior_median()
    theta[model.index("mu0")] = 0.68
    p = predictive(bank, model, theta)
    e = model.inputs["mu0"]
    lo, hi, sd = e["low"], e["high"], e["sd"]
    tn = stats.truncnorm((lo - 0.68) / sd, (hi - 0.68) / sd, loc=0.68, scale=sd)
    q = model.creepage_weights(theta)
    g = model.creepage_grid()
    exact = tn.sf(0.64) * q[g > 0.006].sum()
    est = p.probability[:, 1].mean()
    se = np.sqrt(np.mean(p.se[:, 1] ** 2) / p.probability.shape[0])
    assert abs(est - exact) < 4 * se + 1e-3
    # the per-event standard errors (delta method of independent sampling) are conservative for scrambled Sobol
    # points, which integrate more accurately than independent draws: the 40 errors are within them
    z = (p.probability[:, 1] - exact) / p.se[:, 1]
    assert np.sqrt(np.mean(z ** 2)) < 1.5


def test_kish_ess():
    assert kish_ess(np.ones(64)) == pytest.approx(64)
    w = np.zeros(64)
    w[3] = 1
    assert kish_ess(w) == pytest.approx(1)


def test_weights_normalised_and_prefer_the_target(model):
    bank = _fake_bank(model, E=5, S=128)
    theta = model.prior_median()
    theta[model.index("mu0")] = 0.55
    w = normalised_weights(bank, model, theta)
    assert np.allclose(w.sum(axis=1), 1)
    x = bank.inputs["mu0"]
    assert np.sum(w * x) / 5 < x.mean()                # the reweighted mean moves towards 0.55


@pytest.mark.slow
def test_real_bank_and_cache(model, tmp_path, monkeypatch):
    monkeypatch.setenv("WORKBENCH_CACHE_DIR", str(tmp_path))
    ev = xr.Dataset({"diameter": ("event", [0.90, 0.915]), "wheel_load": ("event", [15e3, 22e3])},
                    coords={"event": ["a", "b"]})
    b1 = build_run_bank(ev, model, n_samples=16, scheduler="sync")
    assert b1.code.shape == (2, 16, model.creepage_grid().size) and b1.elapsed_s > 0
    assert b1.modes[-1] == "stable" and str(cache_dir()).startswith(str(tmp_path))
    b2 = build_run_bank(ev, model, n_samples=16, scheduler="sync")
    assert b2.elapsed_s == 0 and np.array_equal(b1.code, b2.code)
    # a corrupted cache file is not used: the bank is recomputed
    f = next(tmp_path.rglob("bank_*.npz"))
    f.write_bytes(f.read_bytes()[:-10] + b"0123456789")
    b3 = build_run_bank(ev, model, n_samples=16, scheduler="sync")
    assert b3.elapsed_s > 0 and np.array_equal(b1.code, b3.code)
    p = predictive(b1, model, model.prior_median())
    assert np.allclose(p.probability.sum(axis=1), 1)


@pytest.mark.slow
def test_distributed_address_gives_the_sync_bank(model, tmp_path, monkeypatch):
    """A distributed scheduler ADDRESS (a LocalCluster's, as a user passes with --scheduler tcp://...) runs the
    bank with the same result as the synchronous scheduler."""
    distributed = pytest.importorskip("distributed")
    monkeypatch.setenv("WORKBENCH_CACHE_DIR", str(tmp_path))
    ev = xr.Dataset({"diameter": ("event", [0.88, 0.91]), "wheel_load": ("event", [14e3, 21e3])},
                    coords={"event": ["a", "b"]})
    ref = build_run_bank(ev, model, n_samples=16, scheduler="sync", cache=False)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as lc:
        b = build_run_bank(ev, model, n_samples=16, scheduler=lc.scheduler_address, cache=False, chunk_rows=8)
    assert b.modes == ref.modes
    np.testing.assert_array_equal(b.code, ref.code)


def test_observation_bank_labels_runs_by_the_assignment(model):
    """A run gets the probabilities of the labels its squeal would be recorded with: the fake model's mode "a" at
    3000 Hz on the line of a mode at 3000 Hz, its "b" at 4000 Hz on the other line, a run at a frequency no line
    fits "unassigned", stable runs "stable"; with a recorded-frequency scatter the probabilities are the rule's
    labels integrated over the scatter (checked against a fine-grid integral of ``label_frequencies``)."""
    import pandas as pd
    import xarray as xr
    from scipy import stats

    from workbench.campaign.assignment import UNASSIGNED, ModeAssignment, label_frequencies
    from workbench.campaign.runbank import observation_bank
    bank = _fake_bank(model, E=6, S=8)
    code = bank.code.copy()
    freq = bank.frequency.copy()
    code[0, 0, :] = 3                                     # stable
    freq[0, 0, :] = np.nan
    freq[1, 1, :] = 3600.0                                # a squeal between the two lines
    freq[2, 2, :] = 3030.0                                # 30 Hz off a 5 Hz line
    bank = RunBank(bank.events, bank.diameter, bank.wheel_load, bank.speed, bank.modes, code, freq, bank.inputs,
                   bank.creepage)
    comp = pd.DataFrame({"mode": ["(4,1)", "(2,C)"], "f916 [Hz]": [3000.0, 4000.0], "slope [Hz/m]": [0.0, 0.0],
                         "sigma [Hz]": [5.0, 5.0], "weight": [0.5, 0.49]})
    ev = xr.Dataset(attrs=dict(reference_diameter=0.916, z_max=4.0, min_probability=0.9, background_weight=0.01,
                               background_log_density=-np.log(5500.0)))
    a = ModeAssignment(ev, comp)
    seen = observation_bank(bank, a)
    assert seen.modes == ("(4,1)", "(2,C)", UNASSIGNED, "stable")
    LP = seen.label_probability
    assert LP.shape == code.shape + (4,) and np.allclose(LP.sum(axis=-1), 1.0)
    lab = np.array(seen.modes, dtype=object)[seen.code]
    want = np.where(freq == 3000.0, "(4,1)", np.where(freq == 4000.0, "(2,C)", UNASSIGNED))
    want[0, 0, :] = "stable"
    assert (lab == want).all() and set(np.unique(LP)) == {0.0, 1.0}       # sd = 0: one-hot
    assert np.array_equal(seen.frequency, bank.frequency, equal_nan=True) and seen.inputs is bank.inputs
    # 25 Hz of recorded-frequency scatter: P((4,1)) of the run 30 Hz off = the share of N(3030, 25^2) that the
    # events' rule labels (4,1), by a fine grid (independent of the quadrature)
    wide = observation_bank(bank, a, 25.0).label_probability
    grid = np.linspace(3030 - 6 * 25, 3030 + 6 * 25, 4001)
    inside = label_frequencies(a, grid, 0.916) == "(4,1)"
    exact = float(np.sum(stats.norm.pdf(grid, 3030, 25) * inside) * (grid[1] - grid[0]))
    assert 0.2 < exact < 0.4 and abs(wide[2, 2, 0, 0] - exact) < 0.04
    assert abs(wide[2, 2, 0, 2] - (1 - exact)) < 0.04                    # the rest: unassigned
    assert wide[0, 0, 0, 3] == 1.0 and wide[1, 1, 0, 2] == pytest.approx(1.0)


def test_given_squeal_ess_is_that_of_the_recorded_outcome(model):
    """Conditioned on squeal, P(m | squeal) = sum_s (w_s r_s)(h_sm / r_s) / sum_s w_s r_s is a self-normalised
    estimate with weights w_s r_s (r_s the sample's squeal share): its ESS is Kish's of w r.  Samples that never
    squeal drop out of it; a squeal share that is the same for every sample (it depends on the creepage alone)
    leaves the ESS unchanged, Kish's ESS being invariant to a constant factor."""
    E, S = 12, 128
    inputs = draw_inputs(model, E, S, np.array([True, False]), 3)
    g = model.creepage_grid()
    code = np.zeros((E, S, g.size), np.int16)
    code[:, :, g < 0.005] = 1                                      # stable below 0.5 % creepage: r_s the same
    never = inputs["unobserved"] > 0.5                             # ... and these samples never squeal
    code[:6][never[:6]] = 1
    bank = RunBank(np.array([f"e{i}" for i in range(E)]), np.linspace(0.870, 0.916, E), np.full(E, 20e3),
                   np.full(E, 16.7), ("a", "stable"), code, np.full(code.shape, 4000.0, np.float32), inputs, g)
    theta = model.prior_median()
    w = normalised_weights(bank, model, theta)
    p = predictive(bank, model, theta, given_squeal=True)
    assert np.allclose(p.ess[:6], kish_ess(w[:6] * ~never[:6]))
    assert (p.ess[:6] < predictive(bank, model, theta).ess[:6]).all()
    assert np.allclose(p.ess[6:], kish_ess(w[6:]))
