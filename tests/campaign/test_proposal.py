"""The targeted second proposal and the balance-heuristic combination of two banks (workbench.campaign.proposal):
the targeted densities are normalised and their inverse CDF draws from them, the combined bank reproduces an
exactly known expectation of a toy model, its weights are bounded by (n1 + n2) / n1 times the broad bank's, and it
has a larger effective sample size near the posterior."""
import math

import numpy as np
import pytest
from scipy import stats

from tests.campaign.test_runbank import _fake_bank
from workbench.campaign.calibration import Likelihood, simulate_observed
from workbench.campaign.proposal import combine_banks, targeted_inputs, targeted_proposal
from workbench.campaign.runbank import RunBank, build_run_bank, log_weights, predictive
from workbench.campaign.uncertainty import CALIBRATED, load_uncertainty
from workbench.errors import ModelError


@pytest.fixture(scope="module")
def model():
    return load_uncertainty()


def _theta(model, mu0=0.70):
    t = model.prior_median()
    t[model.index("mu0")] = mu0
    return t


def _draws(model, mu0=0.70, n=40, seed=0):
    """Posterior-like draws: mu0 about 0.70 (sd 0.01), the others at their prior medians."""
    d = np.tile(model.prior_median(), (n, 1))
    d[:, model.index("mu0")] = mu0 + 0.01 * np.random.default_rng(seed).standard_normal(n)
    return d


def _targeted_fake(model, broad: RunBank, prop, seed=5) -> RunBank:
    """A targeted bank of the same toy model as ``_fake_bank`` (slope 0): mode b where mu0 > 0.64 and the creepage
    is above 0.6 %, mode c where the unobserved modes are in and the creepage is above 2 %."""
    E, S = broad.code.shape[:2]
    inputs, lq = targeted_inputs(prop, E, S, np.array([True, False]), seed=seed)
    g = broad.creepage
    code = np.zeros(broad.code.shape, np.int16)
    code[(inputs["mu0"] > 0.64)[..., None] & (g > 0.006)[None, None, :]] = 1
    code[(inputs["unobserved"] > 0.5)[..., None] & (g > 0.02)[None, None, :]] = 2
    freq = np.where(code == 1, 4000.0, 3000.0).astype(np.float32)
    return RunBank(broad.events, broad.diameter, broad.wheel_load, broad.speed, broad.modes, code, freq, inputs, g,
                   log_proposal=lq)


def test_targeted_density_normalised_and_ppf_draws_from_it(model):
    prop = targeted_proposal(model, _draws(model))
    for name in CALIBRATED:
        if name == "unobserved":
            x = prop.ppf(name, (np.arange(1000) + 0.5) / 1000)
            assert x.mean() == pytest.approx(prop.p_unobserved, abs=1e-3)
            assert np.exp(prop.logpdf(name, [0.0, 1.0])).sum() == pytest.approx(1.0)
            continue
        e = model.inputs[name]
        g = np.linspace(e["low"], e["high"], 20001)
        pdf = np.exp(prop.logpdf(name, g))
        assert np.trapezoid(pdf, g) == pytest.approx(1.0, abs=2e-3)
        x = prop.ppf(name, (np.arange(4000) + 0.5) / 4000)        # stratified uniforms through the inverse CDF
        assert x.min() >= e["low"] and x.max() <= e["high"]
        assert x.mean() == pytest.approx(np.trapezoid(g * pdf, g), abs=2e-3 * (e["high"] - e["low"]))
    # the mixture over the draws of the target's truncated normals (moments by scipy, independent of the grid)
    e = model.inputs["mu0"]
    tn = [stats.truncnorm((e["low"] - m) / e["sd"], (e["high"] - m) / e["sd"], loc=m, scale=e["sd"])
          for m in prop.draws[:, model.index("mu0")]]
    mean = np.mean([t.mean() for t in tn])
    sd = math.sqrt(np.mean([t.var() + t.mean() ** 2 for t in tn]) - mean ** 2)
    x = prop.ppf("mu0", (np.arange(4000) + 0.5) / 4000)
    assert np.mean(x) == pytest.approx(mean, abs=1e-4) and np.std(x) == pytest.approx(sd, rel=1e-2)


def test_combined_weights_reproduce_the_exact_expectation(model):
    """P(mode b | theta) of the toy model is P(mu0 > 0.64) P(creepage > 0.6 %) under the target (scipy); the
    balance-heuristic estimate from the broad + targeted banks agrees within 4 standard errors, has a larger ESS
    than the broad bank alone, and every weight is at most (n1 + n2) / n1 = 2 times the broad bank's."""
    broad = _fake_bank(model, E=40, S=64, seed=2)
    prop = targeted_proposal(model, _draws(model))
    comb = combine_banks(broad, _targeted_fake(model, broad, prop), model, prop)
    assert comb.n_samples == 128 and comb.log_proposal.shape == (40, 128)
    theta = _theta(model)
    e = model.inputs["mu0"]
    tn = stats.truncnorm((e["low"] - 0.70) / e["sd"], (e["high"] - 0.70) / e["sd"], loc=0.70, scale=e["sd"])
    g = model.creepage_grid()
    exact = tn.sf(0.64) * model.creepage_weights(theta)[g > 0.006].sum()
    p1, pc = predictive(broad, model, theta), predictive(comb, model, theta)
    est = pc.probability[:, 1].mean()
    se = np.sqrt(np.mean(pc.se[:, 1] ** 2) / 40)
    assert abs(est - exact) < 4 * se + 1e-3
    assert np.median(pc.ess) > 2 * np.median(p1.ess)
    # defensive bound: log q1(x) - log q_mix(x) <= log((n1 + n2) / n1) for every sample of either bank
    lq1 = sum(model.proposal_logpdf(n, comb.inputs[n]) for n in CALIBRATED)
    assert (lq1 - comb.log_proposal <= math.log(2.0) + 1e-9).all()
    # the unnormalised weights of the combined bank are p / q_mix: the target density minus the stored mixture
    lp = sum(model.input_logpdf(n, comb.inputs[n], theta[model.index(h)]) for n, h in CALIBRATED.items())
    assert np.allclose(log_weights(comb, model, theta), lp - comb.log_proposal)


def test_likelihood_on_the_combined_bank(model):
    """The calibration's vectorised likelihood uses the stored mixture density: it equals the direct sum over the
    combined bank's self-normalised weights, and subsets carry the density."""
    broad = _fake_bank(model, E=30, S=64, seed=4)
    prop = targeted_proposal(model, _draws(model))
    comb = combine_banks(broad, _targeted_fake(model, broad, prop, seed=9), model, prop)
    obs, _ = simulate_observed(comb, model, _theta(model), seed=1)
    like = Likelihood(comb, model, tuple(obs), None, None)
    thetas = np.stack([_theta(model, m) for m in (0.60, 0.66, 0.72)])
    lw = np.stack([log_weights(comb, model, t) for t in thetas])
    w = np.exp(lw - lw.max(axis=2, keepdims=True))
    w /= w.sum(axis=2, keepdims=True)
    y = np.array([comb.modes.index(o) for o in obs])
    direct = []
    for t, wt in zip(thetas, w):
        q = model.creepage_weights(t)
        hit = ((comb.code == y[:, None, None]) * q).sum(axis=2)
        squeal = ((comb.code != comb.modes.index("stable")) * q).sum(axis=2)
        direct.append(np.log((wt * hit).sum(axis=1) / (wt * squeal).sum(axis=1)))
    assert np.allclose(like.per_event_many(thetas), np.array(direct), atol=1e-5)
    sub = comb.subset([0, 5])
    assert np.array_equal(sub.log_proposal, comb.log_proposal[[0, 5]])


def test_given_inputs_need_their_density(model):
    import xarray as xr
    ev = xr.Dataset({"diameter": ("event", [0.9]), "wheel_load": ("event", [18e3])}, coords={"event": ["a"]})
    broad = _fake_bank(model, E=1, S=16)
    with pytest.raises(ModelError, match="log density"):
        build_run_bank(ev, model, n_samples=16, inputs=broad.inputs, cache=False, scheduler="sync")
