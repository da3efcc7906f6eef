"""Tests of the Polach/Kraft creep law (paper Secs. 3, 3.1, 5.2, 7) and the Kalker table lookup."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from workbench import datasets
from workbench.errors import ModelError
from workbench.physics.creep import KALKER_TABLE, CreepLaw, direction_coefficient, kalker_coefficients

LAW = CreepLaw.from_toml()
creepages = st.floats(-0.5, 0.5, allow_nan=False)
laws = st.builds(
    lambda mu0, ka, ks_frac, speed, load, friction: LAW.replace(mu0=mu0, k_a=ka, k_s=ka * ks_frac, speed=speed,
                                                                wheel_load=load, friction=friction),
    st.floats(0.05, 0.8), st.floats(0.3, 1.0), st.floats(0.2, 1.0), st.floats(1.0, 40.0),
    st.floats(5e3, 60e3), st.sampled_from(["kraft", "polach", "constant"]))


def test_paper_case_from_toml():
    assert LAW == CreepLaw()  # the defaults are the paper's case
    assert (LAW.mu0, LAW.k_a, LAW.k_s, LAW.c11, LAW.friction) == (0.64, 1.0, 0.7, 5.31, "kraft")
    assert LAW.shear_modulus == 79.0e9 and LAW.wheel_load == 20e3
    assert LAW.speed == pytest.approx(60 / 3.6)
    assert float(LAW.k) == pytest.approx(0.85)  # Eq. 5


def test_adhesion_optimum_sec_3_1():
    lam, mu = LAW.optimum()
    print(f"adhesion optimum {100 * lam:.3f} %  mu1 = {mu:.4f}")
    assert abs(lam - 0.0062) < 1e-4           # paper: 0.62 %
    assert round(100 * lam, 3) == 0.614        # ours, G = 79 GPa
    assert abs(float(LAW.gradient(lam))) < 1e-9
    assert mu == pytest.approx(float(LAW.mu1(lam)))
    grid = np.linspace(0.001, 0.05, 20001)
    assert mu >= LAW.mu1(grid).max()


def test_steepest_falling_gradient_sec_5_2():
    lam, grad = LAW.steepest_falling_gradient()
    print(f"steepest falling gradient {grad:.3f} at {100 * lam:.3f} %")
    assert abs(lam - 0.0101) < 1e-4            # paper: 1.01 %
    assert abs(grad - (-6.1)) < 0.05           # paper: -6.1
    assert abs(float(LAW.curvature(lam))) < 1e-6 * 1e4
    grid = np.linspace(LAW.optimum()[0], 0.2, 40001)
    assert grad <= LAW.gradient(grid).min() + 1e-9


def test_initial_slope_is_linear_theory():
    # Eqs. 7-8 for lambda -> 0: mu -> mu0, eps -> c lambda / mu0, mu1 -> (2/pi)(k_A + k_S) c lambda,
    # c = G pi a b C11 / (4 Q)  =>  slope = k G a b C11 / Q with k = (k_A + k_S)/2 (Eq. 5).
    expected = 0.85 * 79e9 * 4.5e-3 * 2.5e-3 * 5.31 / 20e3
    assert float(LAW.initial_slope) == pytest.approx(expected, rel=1e-14)
    assert float(LAW.gradient(0.0)) == pytest.approx(expected, rel=1e-14)
    assert float(LAW.mu1(0.0)) == 0.0
    for lam in (1e-6, 1e-7):
        assert float(LAW.mu1(lam)) / lam == pytest.approx(expected, rel=1e-3)


@settings(max_examples=200, deadline=None)
@given(laws, creepages)
def test_odd_even_bounded(law, lam):
    assert float(law.mu1(-lam)) == -float(law.mu1(lam))
    assert float(law.gradient(-lam)) == float(law.gradient(lam))
    assert float(law.curvature(-lam)) == -float(law.curvature(lam))
    assert abs(float(law.mu1(lam))) <= law.mu0 * (1 + 1e-12)
    assert np.sign(float(law.mu1(lam))) == np.sign(lam)


@settings(max_examples=200, deadline=None)
@given(laws, creepages)
def test_gradient_matches_finite_difference(law, lam):
    # 4th-order central difference of mu1, an independent check of the analytic derivative.  The step is small
    # against both creepage scales of the law: mu0 / initial slope (Eq. 8) and the Kraft velocity 0.138 / V0.
    slope = float(law.initial_slope)
    scale = min(law.mu0 / slope, 0.138 / law.speed)
    h = 1e-3 * scale
    f = law.mu1
    fd = (8 * (f(lam + h) - f(lam - h)) - (f(lam + 2 * h) - f(lam - 2 * h))) / (12 * h)
    g = float(law.gradient(lam))
    assert abs(fd - g) <= 1e-6 * abs(g) + 1e-9 * slope
    # curvature (complex step) against a 4th-order central difference of the analytic gradient; Eq. 6 has a kink
    # in |v| at v = 0, so with it the curvature jumps at lambda = 0 and the stencil must not straddle zero.
    if law.friction == "polach" and abs(lam) < 3 * h:
        return
    f = law.gradient
    d2 = (8 * (f(lam + h) - f(lam - h)) - (f(lam + 2 * h) - f(lam - 2 * h))) / (12 * h)
    c = float(law.curvature(lam))
    assert abs(d2 - c) <= 1e-6 * abs(c) + 1e-9 * slope / scale


def test_g_is_load_over_speed_times_gradient():
    lam = np.array([0.002, 0.0101, -0.02])
    np.testing.assert_allclose(LAW.g(lam), 20e3 / (60 / 3.6) * LAW.gradient(lam), rtol=1e-15)
    np.testing.assert_allclose(LAW.g(lam, normal_force=24e3), 24e3 / (60 / 3.6) * LAW.gradient(lam), rtol=1e-15)


def test_broadcast_over_operating_points():
    loads = np.array([13e3, 20e3, 24e3])[:, None]
    lam = np.linspace(-0.02, 0.02, 7)[None, :]
    law = LAW.replace(wheel_load=loads)
    out = law.mu1(lam)
    assert out.shape == (3, 7)
    np.testing.assert_allclose(out[1], LAW.mu1(lam[0]), rtol=1e-15)
    assert law.gradient(lam).shape == (3, 7)
    with pytest.raises(ModelError):
        law.optimum()


def test_other_friction_laws():
    pol = LAW.replace(friction="polach")
    np.testing.assert_allclose(pol.friction_coefficient(0.01), 0.64 * (0.6 * np.exp(-0.6 * 0.01 * 60 / 3.6) + 0.4))
    lam, mu = pol.optimum()
    assert 0 < lam < 0.05 and 0 < mu < 0.64
    const = LAW.replace(friction="constant")
    assert float(const.friction_coefficient(0.3)) == 0.64
    with pytest.raises(ModelError):  # with k_A >= k_S and constant friction the curve rises monotonically
        const.optimum()
    kraft = LAW.friction_coefficient(np.array([0.0, 0.01]))
    v = 0.01 * 60 / 3.6
    np.testing.assert_allclose(kraft, [0.64, 0.64 * (1 - 0.5 * np.exp(-0.138 / v) - 0.5 * np.exp(-6.9 / v))])


@pytest.mark.parametrize("bad", [1.0, -1.0, 1.5, np.nan, [0.1, 1.2]])
def test_creepage_outside_range(bad):
    with pytest.raises(ModelError) as err:
        LAW.mu1(bad)
    assert err.value.argument == "creepage"
    with pytest.raises(ModelError):
        LAW.gradient(bad)


@pytest.mark.parametrize("field,value", [("mu0", -0.3), ("mu0", 0.0), ("speed", 0.0), ("speed", -1.0),
                                         ("shear_modulus", -1.0), ("wheel_load", 0.0), ("k_s", 1.2),
                                         ("a", -1e-3), ("c11", 0.0), ("friction", "coulomb")])
def test_invalid_parameters(field, value):
    with pytest.raises(ModelError) as err:
        LAW.replace(**{field: value})
    assert err.value.argument == field


def test_kalker_nodes_exact():
    import pandas as pd
    df = pd.read_csv(datasets.fetch(KALKER_TABLE), comment="#")
    c11, c22, c23 = kalker_coefficients(df.iloc[:, 0].to_numpy(), df.iloc[:, 1].to_numpy())
    np.testing.assert_array_equal(c11, df.iloc[:, 2].to_numpy())
    np.testing.assert_array_equal(c22, df.iloc[:, 3].to_numpy())
    np.testing.assert_array_equal(c23, df.iloc[:, 4].to_numpy())


def test_kalker_table_1():
    c11, c22, c23 = (float(x) for x in kalker_coefficients(1.8, 0.3))
    print(f"Kalker a/b = 1.8, nu = 0.3: C11 = {c11:.3f}, C22 = {c22:.3f}, C23 = {c23:.3f}")
    # by hand: g = b/a = 0.5556 between 0.6 and 0.5; nu 0.3 = 0.25 + 0.2 (0.5 - 0.25)
    t = (0.6 - 1 / 1.8) / 0.1

    def at(lo, hi):
        return lo + t * (hi - lo)

    hand = at(4.78, 5.10) + 0.2 * (at(5.80, 6.11) - at(4.78, 5.10))
    assert c11 == pytest.approx(hand, rel=1e-12)
    assert abs(c11 - 5.1) < 0.05 and abs(c11 - 5.31) > 0.15   # not the paper's 5.31 (DESIGN pitfall)
    assert kalker_coefficients(1.0, 0.25)[0] == pytest.approx(4.12)
    with pytest.raises(ModelError):
        kalker_coefficients(20.0, 0.3)
    with pytest.raises(ModelError):
        kalker_coefficients(1.8, 0.6)


def test_combined_creepage_sec_7():
    assert float(direction_coefficient(0.0, 5.31, 4.8)) == pytest.approx(5.31)
    assert float(direction_coefficient(np.pi / 2, 5.31, 4.8)) == pytest.approx(4.8)
    assert float(direction_coefficient(np.deg2rad(180), 5.31, 4.8)) == pytest.approx(5.31)
    lam = np.linspace(-0.03, 0.03, 13)
    np.testing.assert_allclose(LAW.mu_resultant(lam, 0.0, c22=4.8), LAW.mu1(lam), rtol=1e-15)
    np.testing.assert_allclose(LAW.gradient_resultant(lam, np.pi, c22=4.8), LAW.gradient(lam), rtol=1e-12)
    phi = np.deg2rad(np.array([0.0, 90.0, 186.3]))
    out = LAW.mu_resultant(lam[:, None], phi[None, :])
    assert out.shape == (13, 3)
    # Sec. 7 case, constant friction: mu_r saturates towards mu0
    const = LAW.replace(friction="constant", mu0=0.5)
    assert float(const.mu_resultant(0.5, np.deg2rad(186.3))) == pytest.approx(0.5, rel=5e-3)
    with pytest.raises(ModelError):
        direction_coefficient(np.nan, 5.31, 4.8)


def test_optima_of_many_laws_agree_with_brentq_per_law():
    """The vectorised adhesion maximum (bisection of the same brackets) against ``optimum`` (brentq) law by law,
    over random laws of the three friction laws, including constant friction where there is no maximum in (0, 1)
    for some parameters (NaN there, where ``optimum`` raises)."""
    from workbench.physics.creep import law_groups, optimum_creepages
    rng = np.random.default_rng(3)
    laws = [LAW.replace(wheel_load=float(rng.uniform(8e3, 4e4)), speed=float(rng.uniform(3.0, 30.0)),
                        mu0=float(rng.uniform(0.2, 0.6)), k_s=float(rng.uniform(0.05, 1.0)),
                        a=float(rng.uniform(3e-3, 6e-3)), friction=fr)
            for _ in range(40) for fr in ("kraft", "polach", "constant")]
    got = optimum_creepages(laws)
    for law, lam in zip(laws, got):
        try:
            ref = law.optimum()[0]
        except ModelError:
            assert np.isnan(lam)
            continue
        assert lam == pytest.approx(ref, rel=1e-11, abs=0)
        assert law.gradient(lam) == pytest.approx(0.0, abs=1e-9 * law.initial_slope)
    assert np.isfinite(got).sum() >= 80                       # Kraft and Polach laws all have a maximum
    rows, group = law_groups(laws)[0]
    lam, mu1 = group.optima()
    assert lam.shape == (rows.size,)
    np.testing.assert_allclose(mu1, group.mu1(lam), rtol=1e-15)


def test_split_gives_the_scalar_laws():
    """A law with array fields split into its scalar laws: each equal to the law built and validated alone."""
    q = np.array([1.2e4, 2.0e4, 3.1e4])
    v = np.array([8.0, 16.7, 22.0])
    parts = LAW.replace(wheel_load=q, speed=v).split()
    assert len(parts) == 3
    for law, qq, vv in zip(parts, q, v):
        assert law == LAW.replace(wheel_load=float(qq), speed=float(vv))
        assert law.mu1(0.006) == LAW.replace(wheel_load=float(qq), speed=float(vv)).mu1(0.006)
