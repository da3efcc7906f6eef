"""The uncertainty model file: the shipped default loads, a bad file is a DataError naming every problem, the
densities are normalised and the creepage weights are the log-normal's cell probabilities."""
import math

import numpy as np
import pytest
from scipy import integrate, stats

from workbench.campaign.uncertainty import HYPERPARAMETERS, check_theta, load_uncertainty
from workbench.errors import DataError, ModelError


@pytest.fixture(scope="module")
def model():
    return load_uncertainty()


def test_default_loads_with_sources(model):
    assert model.names == HYPERPARAMETERS
    for h in model.hyper:
        assert h.source.strip() and h.low < h.high
    # the paper's mu0 is the prior mean; the exponent spans Hertz 1/3 .. the paper's two points
    mu = model.hyper[model.index("mu0")]
    assert mu.params["mean"] == 0.64 and (mu.low, mu.high) == (0.50, 0.78)
    p = model.hyper[model.index("kh_exponent")]
    assert p.low == pytest.approx(1 / 3) and p.high == pytest.approx(math.log(8 / 6) / math.log(24 / 13), abs=1e-4)
    assert len(model.digest) == 64


@pytest.mark.parametrize("name", HYPERPARAMETERS)
def test_prior_densities_integrate_to_one(model, name):
    h = model.hyper[model.index(name)]
    val, _ = integrate.quad(lambda x: math.exp(float(h.logpdf(x))), h.low, h.high, limit=200)
    assert val == pytest.approx(1.0, rel=1e-4)
    # ppf inverts the CDF: the median of a symmetric truncated normal is its mean
    if h.prior == "normal" and abs(h.params["mean"] - 0.5 * (h.low + h.high)) < 1e-12:
        assert float(h.ppf(0.5)) == pytest.approx(h.params["mean"])


def test_creepage_weights_are_lognormal_cells(model):
    theta = model.prior_median()
    w = model.creepage_weights(theta)
    assert w.shape == model.creepage_grid().shape and w.sum() == pytest.approx(1.0) and (w > 0).all()
    med, s = theta[model.index("creepage_median")], theta[model.index("creepage_sigma")]
    g = model.creepage_grid()
    # the mean of log creepage under the weights is close to log median (grid covers +-3 sigma)
    assert np.sum(w * np.log(g)) == pytest.approx(math.log(med), abs=0.05)
    # the weight of the first cell is the log-normal CDF at the first edge
    edge = 0.5 * (np.log(g[0]) + np.log(g[1]))
    assert w[0] == pytest.approx(stats.norm.cdf((edge - math.log(med)) / s))


def test_truncated_input_density_normalised(model):
    x = np.linspace(0.50, 0.78, 20001)
    d = np.exp(model.input_logpdf("mu0", x, 0.52))
    assert np.trapezoid(d, x) == pytest.approx(1.0, rel=1e-4)


BAD = """
title = "bad"
[hyper.creepage_median]
prior = "lognormal"
median = 0.02
sigma = 0.35
low = 0.003
high = 0.015
source = "x"
[hyper.mu0]
prior = "gaussian"
low = 0.5
high = 0.78
source = "x"
[hyper.bogus]
prior = "uniform"
"""


def test_bad_file_lists_every_problem(tmp_path):
    f = tmp_path / "u.toml"
    f.write_text(BAD)
    with pytest.raises(DataError) as exc:
        load_uncertainty(f)
    cols = {p.column for p in exc.value.problems}
    assert "hyper.bogus" in cols and "hyper.kh_scatter" in cols and "input.creepage" in cols
    assert all(p.file == str(f) for p in exc.value.problems)


def test_bad_values_named(tmp_path, model):
    text = open(model.file).read().replace('prior = "gaussian"', "").replace("mean = 0.64", "mean = 0.90")
    f = tmp_path / "u.toml"
    f.write_text(text)
    with pytest.raises(DataError) as exc:
        load_uncertainty(f)
    (p,) = exc.value.problems
    assert p.column == "hyper.mu0.mean" and p.value == 0.90 and "inside" in p.rule
    f.write_text("[hyper\n")
    with pytest.raises(DataError, match="TOML"):
        load_uncertainty(f)
    with pytest.raises(DataError, match="not found"):
        load_uncertainty(tmp_path / "missing.toml")


def test_check_theta(model):
    t = model.prior_median()
    check_theta(model, t)
    t[model.index("mu0")] = 0.9
    with pytest.raises(ModelError, match="mu0"):
        check_theta(model, t)
