"""Ensemble of updated wheelsets: posterior samples, members' modal models over the diameter, cache and checksum."""
import numpy as np
import pytest

from workbench import paper
from workbench.errors import DataError, ModelError
from workbench.physics.wheel import wheel_mobility
from workbench.wheelfe.ensemble import (
    cached_ensemble,
    ensemble_modes,
    load_ensemble,
    posterior_samples,
    sample_modes,
)
from workbench.wheelfe.wheelset_update import save_update, update_wheelset


@pytest.fixture(scope="module")
def small_update(tmp_path_factory):
    targets = paper.modal_test().frequency_measured.to_series().to_dict()
    res = update_wheelset(targets, parameters=["axle_body_radius", "web_thickness_rim", "rim_depth"], rule="label",
                          n_start=0, max_nfev=2, element_size=0.012)
    return res, save_update(res, tmp_path_factory.mktemp("upd") / "update.json")


@pytest.mark.slow
def test_posterior_samples(small_update):
    res, _ = small_update
    X = posterior_samples(res, 400, seed=1, max_std=0.02)
    x0 = (np.array([res.final[p] for p in res.parameters]) - res.lower) / (res.upper - res.lower)
    assert np.allclose(X[0], x0) and np.all((X >= 0) & (X <= 1))
    # linearised covariance s^2 (J^T J)^-1 per principal direction v_i, std capped: std_i = min(s / sv_i, cap);
    # the sample covariance of the predicted residual changes J dx then has trace sum (sv_i std_i)^2 (the cap is
    # small enough here that the box truncation removes almost nothing); sampling error of 400 draws: 20 %
    J, r = res.jacobian, res.residuals
    s = np.sqrt(float(r @ r) / (J.shape[0] - J.shape[1]))
    sv = np.linalg.svd(J, compute_uv=False)
    expected = float(np.sum((sv * np.minimum(s / sv, 0.02)) ** 2))
    pred = (X[1:] - x0) @ J.T
    assert np.trace(np.cov(pred.T)) == pytest.approx(expected, rel=0.2)
    assert np.array_equal(posterior_samples(res, 5, seed=3), posterior_samples(res, 5, seed=3))


@pytest.mark.slow
def test_ensemble_cache_checksum_and_members(small_update, tmp_path):
    res, path = small_update
    kw = dict(n_members=3, diameters=(0.916, 0.870), folder=tmp_path)
    ens = cached_ensemble(path, **kw)
    assert ens.sizes["member"] == 3 and ens.sizes["diameter"] == 2
    # member 0 is the updated geometry: its Table 2 errors are the updating's (same FE, same mesh)
    assert float(ens.rms_pct[0]) == pytest.approx(res.rms_final, rel=1e-6)
    f0 = float(ens.frequency.sel(member=0, diameter=0.916, mode="(2,0)"))
    assert f0 == pytest.approx(float(res.table.loc["(2,0)", "fe_final"]), rel=1e-9)
    # worn wheels: the rim-dominated (3,0) falls with the diameter in every member
    f30 = ens.frequency.sel(mode="(3,0)").values
    assert np.all(f30[:, 1] < f30[:, 0])
    # a second call reads the cache (same checksum), a modified file is refused
    again = cached_ensemble(path, **kw)
    assert again.attrs["sha256"] == ens.attrs["sha256"]
    nc = ens.attrs["path"]
    with open(nc, "r+b") as fh:  # flip 16 bytes near the end
        fh.seek(-64, 2)
        block = fh.read(16)
        fh.seek(-64, 2)
        fh.write(bytes(b ^ 0xFF for b in block))
    with pytest.raises(DataError):
        load_ensemble(nc)
    # one member's modal model at a worn diameter: between the sweep nodes, usable by the squeal model
    m = ensemble_modes(ens, 1, 0.893)
    fa = float(ens.frequency.sel(member=1, diameter=0.916, mode="(3,0)"))
    fb = float(ens.frequency.sel(member=1, diameter=0.870, mode="(3,0)"))
    assert float(m.frequency.sel(mode="(3,0)")) == pytest.approx(fa + (fb - fa) * 0.5, rel=1e-9)
    y = wheel_mobility(np.array([1000.0, 2000.0]), m.assign(damping_ratio=("mode", np.full(m.sizes["mode"], 1e-3))),
                       speed=20.0, radius=0.4465)
    assert np.all(np.isfinite(y))
    draws = sample_modes(ens, np.random.default_rng(0), 0.9, size=4)
    assert len(draws) == 4 and all(d.attrs["diameter"] == 0.9 for d in draws)
    with pytest.raises(ModelError):
        ensemble_modes(ens, 0, 0.95)


def _toy_ensemble(contact_scale: float):
    """Two modes, one member, two diameters; the second mode's contact amplitude scaled at both diameters."""
    import xarray as xr
    psi = np.array([[[1.0, 0.1, 0.2], [0.1, 0.0, 1.0]]] * 2)            # (diameter, mode, direction)
    mass = np.array([[120.0, 300.0]] * 2)
    psi[:, 1] *= contact_scale
    ens = xr.Dataset(
        dict(frequency=(("member", "diameter", "mode"), np.array([[[4240.0, 5100.0], [4270.0, 5130.0]]])),
             modal_mass=(("member", "diameter", "mode"), mass[None]),
             psi=(("member", "diameter", "mode", "direction"), psi[None]),
             rms_pct=("member", [4.7])),
        coords=dict(member=[0], diameter=[0.916, 0.8976], mode=["m0", "m1"], direction=[1, 2, 3],
                    n=("mode", [2, 3]), symmetry=("mode", ["S", "S"]), table2=("mode", ["(2,C)", ""])))
    return ens


def test_ensemble_modes_drops_a_mode_without_contact_motion():
    """A member's mode with a contact amplitude 1e-3 of a normal one has a contact modal mass of 300 kg / 1e-6 =
    3e8 kg, outside the squeal model's range (it once made the squeal case refuse an ensemble member): it is
    dropped and named; at amplitude 0.1 (3e4 kg) it stays, with the mass that follows from the scaling."""
    from workbench.ranges import RANGES
    keep = ensemble_modes(_toy_ensemble(0.1), 0, 0.9068)
    assert list(keep.mode.values) == ["(2,C)", "(3,R)#2"] and keep.attrs["dropped_no_contact"] == "none"
    assert float(keep.modal_mass.isel(mode=1)) == pytest.approx(300.0 / 0.1 ** 2, rel=1e-12)
    drop = ensemble_modes(_toy_ensemble(1e-3), 0, 0.9068)
    assert list(drop.mode.values) == ["(2,C)"] and drop.attrs["dropped_no_contact"] == "(3,R)#2"
    assert float(drop.modal_mass.max()) <= RANGES["modal_mass"].high
