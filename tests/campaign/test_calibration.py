"""Calibration on a bank whose model is known: the MAP recovers the hyperparameter that decides the mode, the
posterior table says it moved, emcee's diagnostics are computed, held-out scores beat the baselines, the Sobol
indices name the input that decides the mode."""
import numpy as np
import pytest

from tests.campaign.test_runbank import _fake_bank
from workbench.campaign.calibration import (
    Likelihood,
    class_matrix,
    cross_validate,
    fit_map,
    laplace_draws,
    posterior_table,
    sample_posterior,
    simulate_observed,
    sobol_indices,
)
from workbench.campaign.scoring import log_loss, majority_baseline
from workbench.campaign.uncertainty import load_uncertainty


@pytest.fixture(scope="module")
def setup():
    model = load_uncertainty()
    bank = _fake_bank(model, E=150, S=128, seed=3, slope=4.0)
    truth = model.prior_median()
    truth[model.index("mu0")] = 0.70
    obs, freq = simulate_observed(bank, model, truth, seed=5)
    return model, bank, truth, tuple(obs)


def test_likelihood_prefers_truth(setup):
    model, bank, truth, obs = setup
    like = Likelihood(bank, model, obs, None, None)
    far = truth.copy()
    far[model.index("mu0")] = 0.56
    assert like.log_posterior(truth) > like.log_posterior(far) + 5


def test_map_laplace_recovers_mu0(setup):
    model, bank, truth, obs = setup
    like = Likelihood(bank, model, obs, None, None)
    fit = fit_map(like, n_starts=3)
    draws, ess = laplace_draws(like, fit, 1000)
    j = model.index("mu0")
    lo, hi = np.percentile(draws[:, j], [0.5, 99.5])      # one campaign: the 99 % interval (SBC checks 95 %)
    assert lo < 0.70 < hi and hi - lo < 0.15
    tab = posterior_table(model, draws, "MAP + Laplace")
    row = tab.set_index("parameter").loc["mu0"]
    assert bool(row["moved"]) and row["prior_median"] == pytest.approx(0.64, abs=1e-6)
    assert ess > 20


def test_emcee_diagnostics(setup):
    model, bank, truth, obs = setup
    like = Likelihood(bank, model, obs, None, None)
    fit = fit_map(like, n_starts=2)
    post = sample_posterior(like, fit, n_walkers=18, n_steps=400)
    assert post.theta.shape[1] == len(model.hyper)
    assert np.isfinite(post.rhat).all() and np.isfinite(post.ess).all() and 0 < post.acceptance < 1
    assert np.isfinite(post.autocorrelation).all() and (post.autocorrelation >= 1).all()
    # two independent computations of the same posterior: emcee and the importance-corrected Laplace draws
    j = model.index("mu0")
    lap, _ = laplace_draws(like, fit, 1000)
    lo, hi = np.percentile(lap[:, j], [2.5, 97.5])
    assert abs(np.median(post.theta[:, j]) - np.median(lap[:, j])) < 0.5 * (hi - lo)


def test_vectorised_likelihood_equals_the_weights(setup):
    """Likelihood.per_event_many (log weights as G + F phi(theta)) equals the direct sum over runbank.log_weights'
    self-normalised weights for several theta."""
    from workbench.campaign.runbank import normalised_weights
    model, bank, truth, obs = setup
    like = Likelihood(bank, model, obs, None, None)
    rng = np.random.default_rng(1)
    thetas = model.prior_sample(rng.uniform(0.05, 0.95, (5, len(model.hyper))))
    y = np.array([bank.modes.index(o) for o in obs])
    for t, got in zip(thetas, like.per_event_many(thetas)):
        w = normalised_weights(bank, model, t)
        q = model.creepage_weights(t)
        hit = ((bank.code == y[:, None, None]) * q).sum(axis=2)
        squeal = ((bank.code != bank.modes.index("stable")) * q).sum(axis=2)
        assert np.allclose(got, np.log(np.maximum((w * hit).sum(1) / (w * squeal).sum(1), 1e-15)), atol=1e-5)
    assert np.allclose(like.per_event(thetas[0]), like.per_event_many(thetas[:1])[0])


def test_emcee_de_snooker_from_laplace(setup):
    """Differential-evolution / snooker moves started from the importance-corrected Laplace draws: converged
    (split R-hat < 1.1 for every parameter) and the same mu0 posterior as the Laplace draws."""
    model, bank, truth, obs = setup
    like = Likelihood(bank, model, obs, None, None)
    fit = fit_map(like, n_starts=2)
    post = sample_posterior(like, fit, n_walkers=24, n_steps=1500, moves="de-snooker", init="laplace")
    assert (post.rhat < 1.1).all(), dict(zip(model.names, post.rhat))
    j = model.index("mu0")
    lap, _ = laplace_draws(like, fit, 1000)
    lo, hi = np.percentile(lap[:, j], [2.5, 97.5])
    assert abs(np.median(post.theta[:, j]) - np.median(lap[:, j])) < 0.25 * (hi - lo)
    with pytest.raises(Exception, match="moves"):
        sample_posterior(like, fit, n_steps=10, moves="gibbs")


def test_cross_validation_beats_majority(setup):
    model, bank, truth, obs = setup
    classes = ("a", "b", "c", "other", "stable")
    y = np.array([classes.index(o) for o in obs])
    from workbench.campaign.scoring import stratified_folds
    folds = stratified_folds(y, 5, 0)
    cv = cross_validate(bank, model, obs, folds, n_starts=2)
    held, fits = cv.held_out, cv.fits
    P = class_matrix(held, classes)
    assert np.allclose(P.sum(axis=1), 1) and len(fits) == 5
    maj = majority_baseline(np.array(obs, dtype=object), classes, n_splits=5, seed=0)
    assert log_loss(np.array(obs, dtype=object), P, classes) < log_loss(np.array(obs, dtype=object),
                                                                        maj.probabilities, classes)


def test_sobol_names_the_deciding_input(setup):
    model, bank, truth, obs = setup
    S = sobol_indices(bank, model, truth, ["b"], n_rows=4096)
    # the fake model's mode b depends on mu0, the creepage and (through the threshold) the diameter only
    top = S[S["mode"] == "b"].sort_values("S1", ascending=False)["input"].iloc[:3].tolist()
    assert set(top) == {"mu0", "creepage", "diameter"}


def test_shrink_to_campaign():
    """Dirichlet shrinkage of the Monte Carlo estimates: rows sum to 1, a = 0 is the identity, an event's zero
    becomes a pi / (n + a) exactly, a mode no event produces stays 0."""
    from workbench.campaign.calibration import shrink_to_campaign
    from workbench.campaign.runbank import Predictive
    P = np.array([[1.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.0, 1.0, 0.0]])
    pred = Predictive(("a", "b", "stable"), P, np.zeros_like(P), np.array([4.0, 9.0, 1.0]), np.full(P.shape, np.nan),
                      np.zeros(8))
    s = shrink_to_campaign(pred, 1.0).probability
    assert np.allclose(s.sum(axis=1), 1.0) and (s[:, 2] == 0).all()
    assert s[0, 1] == pytest.approx(0.5 / 5)                    # pi_b = 0.5, n = 4, a = 1
    assert np.allclose(shrink_to_campaign(pred, 0.0).probability, P)


def test_shrunk_cross_validation_uses_each_folds_share(setup):
    """With a pseudocount the held-out predictions are the raw ones shrunk towards the fold fit's campaign share:
    its posterior predictive averaged over ALL events (recomputed here from the fold's fit), which uses no
    held-out mode.  A zero of the raw estimate becomes positive when another event produces the mode, a mode no
    event produces ("d") stays 0, and rows still sum to 1."""
    from workbench.campaign.calibration import posterior_predictive, shrink_to_campaign
    from workbench.campaign.runbank import RunBank
    from workbench.campaign.scoring import stratified_folds
    model, bank, truth, obs = setup
    code = bank.code.copy()
    code[:5][code[:5] == 2] = 0                                      # events 0-4 never produce "c"
    code[code == 3] = 4                                              # "stable" moves up: "d" is never produced
    bank = RunBank(bank.events, bank.diameter, bank.wheel_load, bank.speed, ("a", "b", "c", "d", "stable"), code,
                   bank.frequency, bank.inputs, bank.creepage)
    obs = tuple("a" if (i < 5 and o == "c") else o for i, o in enumerate(obs))
    classes = ("a", "b", "c", "other", "stable")
    folds = stratified_folds(np.array([classes.index(o) for o in obs]), 5, 0)
    cv = cross_validate(bank, model, obs, folds, n_starts=2, pseudocount=1.0)
    held, raw = cv.held_out, cv.raw
    assert np.allclose(held.probability.sum(axis=1), 1) and np.allclose(raw.probability.sum(axis=1), 1)
    n = held.ess[:, None]
    for j, k in enumerate(np.unique(folds)):
        train = folds != k
        like = Likelihood(bank.subset(np.flatnonzero(train)), model, tuple(np.array(obs, dtype=object)[train]))
        draws, _ = laplace_draws(like, cv.fits[j], 16, seed=int(k))
        pi = posterior_predictive(bank, model, draws).probability.mean(axis=0)
        implied = (held.probability * (n + 1.0) - n * raw.probability)[folds == k]
        assert np.allclose(implied, pi[None, :], atol=1e-9)
    zero = raw.probability[:, :3] == 0
    assert zero.any() and (held.probability[:, :3][zero] > 0).all()
    assert (held.probability[:, 3] == 0).all()                       # "d": no run of any event is "d"
    share = np.array([0.2, 0.3, 0.5, 0.0, 0.0])
    s = shrink_to_campaign(raw, 2.0, share=share)
    assert np.allclose(s.probability[0], (raw.ess[0] * raw.probability[0] + 2.0 * share) / (raw.ess[0] + 2.0))
    with pytest.raises(Exception, match="share"):
        shrink_to_campaign(raw, 1.0, share=np.ones(3))


def test_fold_bank_labels_and_mode_check(setup):
    """``cross_validate(fold_bank=)``: each fold fits on the fold's own labels (None: left out of the fit) and its
    own bank; a bank whose modes differ from the campaign's is refused."""
    from workbench.campaign.runbank import RunBank
    from workbench.campaign.scoring import stratified_folds
    model, bank, truth, obs = setup
    classes = ("a", "b", "c", "other", "stable")
    folds = stratified_folds(np.array([classes.index(o) for o in obs]), 5, 0)
    seen = []

    def same(train):
        seen.append(int(train.sum()))
        return bank, [None if i % 7 == 0 else o for i, o in enumerate(obs)]
    cv = cross_validate(bank, model, obs, folds, n_starts=1, fold_bank=same)
    assert len(seen) == 5 and all(n == int((folds != k).sum()) for n, k in zip(seen, np.unique(folds)))
    assert np.allclose(cv.held_out.probability.sum(axis=1), 1)
    other = RunBank(bank.events, bank.diameter, bank.wheel_load, bank.speed, ("x", "b", "c", "stable"), bank.code,
                    bank.frequency, bank.inputs, bank.creepage)
    with pytest.raises(Exception, match="fold_bank"):
        cross_validate(bank, model, obs, folds, n_starts=1, fold_bank=lambda train: (other, obs))
