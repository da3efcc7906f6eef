"""Simulation-based calibration (Talts et al. 2018, "Validating Bayesian inference algorithms with simulation-based
calibration"): replicate campaigns drawn from the run bank's model at hyperparameters drawn from the prior; the
importance-corrected Laplace posterior's central 95 % intervals must cover the truth in 95 % of the
(replicate, parameter) cases within the binomial tolerance."""
import numpy as np
import pytest
import xarray as xr
from scipy import stats
from scipy.stats import qmc

from workbench.campaign.calibration import Likelihood, fit_map, laplace_draws, simulate_observed
from workbench.campaign.runbank import build_run_bank
from workbench.campaign.uncertainty import load_uncertainty

N_REPLICATES = 20
N_EVENTS = 60


@pytest.mark.slow
def test_sbc_coverage(tmp_path_factory):
    model = load_uncertainty()
    rng = np.random.default_rng(7)
    ev = xr.Dataset({"diameter": ("event", rng.uniform(0.870, 0.916, N_EVENTS)),
                     "wheel_load": ("event", rng.uniform(13e3, 24e3, N_EVENTS))},
                    coords={"event": [f"s{i}" for i in range(N_EVENTS)]})
    bank = build_run_bank(ev, model, n_samples=32, seed=11, scheduler="sync")
    truths = model.prior_sample(qmc.Sobol(len(model.hyper), scramble=True, seed=3).random(N_REPLICATES))
    covered = np.zeros((N_REPLICATES, len(model.hyper)), bool)
    for r, theta in enumerate(truths):
        obs, freq = simulate_observed(bank, model, theta, seed=100 + r)
        freq = freq + 3.0 * np.random.default_rng(r).standard_normal(freq.size)
        like = Likelihood(bank, model, tuple(obs), freq)
        fit = fit_map(like, n_starts=2, seed=r)
        draws, _ = laplace_draws(like, fit, 1000, seed=r)
        lo, hi = np.percentile(draws, [2.5, 97.5], axis=0)
        covered[r] = (lo <= theta) & (theta <= hi)
    k, n = int(covered.sum()), covered.size
    p = stats.binomtest(k, n, 0.95).pvalue
    per = dict(zip(model.names, covered.mean(axis=0)))
    assert p > 0.01, f"coverage {k}/{n} = {k / n:.3f} (binomial p = {p:.3g}); per parameter {per}"
