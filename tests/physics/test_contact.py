"""Tests of the contact springs (paper Sec. 4.4, Eqs. 13, 14) and their mobilities."""
import numpy as np
import pytest

from workbench.errors import ModelError
from workbench.physics.contact import (
    ContactParams,
    half_axes_from_load,
    kh_calibration,
    kh_from_load,
    power_law_exponent,
    spring_mobility,
    tangential_stiffness,
)

C = ContactParams.from_toml()


def test_from_toml_paper_case():
    assert (C.kh, C.a, C.b, C.poisson, C.wheel_load) == (8e8, 4.5e-3, 2.5e-3, 0.3, 20e3)
    assert ContactParams.from_toml(case="low").kh == 6e8
    with pytest.raises(ModelError):
        ContactParams.from_toml(case="medium")


def test_eq_14_kl1_is_1_25_kh():
    ratio = C.k_longitudinal / C.kh
    print(f"K_L1/K_H = {ratio:.4f}, K_L2/K_H = {C.k_lateral / C.kh:.4f}")
    assert round(ratio, 2) == 1.25
    expected = 1 + 0.3 / 0.7 * (0.25 + np.arctan(4.5 / 2.5) / np.pi)  # Eq. 13
    assert ratio == pytest.approx(expected, rel=1e-15)


def test_lateral_spring_interchanges_a_and_b():
    assert C.k_lateral == pytest.approx(tangential_stiffness(C.kh, C.b, C.a, C.poisson, 1), rel=1e-15)
    assert C.k_lateral / C.kh == pytest.approx(1 + 0.3 / 0.7 * (0.25 + np.arctan(2.5 / 4.5) / np.pi))
    circ = ContactParams(a=3e-3, b=3e-3)   # circular contact: both directions alike
    assert circ.k_lateral == pytest.approx(circ.k_longitudinal)
    assert tangential_stiffness(1.0, 1.0, 1.0, 0.0) == 1.0  # nu = 0: K_L = K_H


def test_mindlin_form_is_reciprocal():
    m = C.replace(tangential_form="mindlin")
    assert m.k_longitudinal * C.k_longitudinal == pytest.approx(C.kh**2, rel=1e-15)
    assert round(m.k_longitudinal / m.kh, 2) == 0.80
    # circular contact: Mindlin's 2 (1 - nu) / (2 - nu) for two like bodies
    assert tangential_stiffness(1.0, 1.0, 1.0, 0.3, form="mindlin") == pytest.approx(2 * 0.7 / 1.7, rel=1e-14)
    with pytest.raises(ModelError):
        C.replace(tangential_form="johnson")


def test_mobilities():
    f = np.linspace(10.0, 6000.0, 50)
    y = C.mobility(f)
    w = 2 * np.pi * f
    assert y.shape == (3, 3, f.size)
    np.testing.assert_allclose(y[2, 2], 1j * w / 8e8, rtol=1e-15)
    np.testing.assert_allclose(y[0, 0], 1j * w / C.k_longitudinal, rtol=1e-15)
    np.testing.assert_allclose(y[1, 1], 1j * w / C.k_lateral, rtol=1e-15)
    off = ~np.eye(3, dtype=bool)
    assert np.all(y[off] == 0)                                          # Y_c,13 = Y_c,31 = 0 (Sec. 4.4)
    assert np.all(y[2, 2].real == 0) and np.all(y[2, 2].imag > 0)  # a spring: pure positive-imaginary mobility
    loads = C.at_load(np.array([13e3, 24e3]))                     # one spring per load: broadcast over loads
    assert loads.mobility(np.array([[100.0], [200.0]])).shape == (3, 3, 2, 2)
    assert spring_mobility(np.ones((2, 3)), np.array([1e8, 2e8, 4e8])).shape == (2, 3)
    with pytest.raises(ModelError):
        C.mobility([-1.0, 10.0])


def test_kh_calibration_is_the_paper_file():
    assert kh_calibration() == ((13e3, 6e8), (24e3, 8e8))            # Sec. 4.4 (RsGeo), data/paper/contact.toml
    assert ContactParams() == C                                         # the defaults are the paper's case
    assert power_law_exponent(((1.0, 1.0), (2.0, 4.0))) == pytest.approx(2.0)


def test_power_law_through_both_points():
    p = power_law_exponent()
    print(f"kH power-law exponent p = {p:.4f}")
    assert p == pytest.approx(np.log(8 / 6) / np.log(24 / 13), rel=1e-15)
    assert round(p, 2) == 0.47
    np.testing.assert_allclose(kh_from_load([13e3, 24e3]), [6e8, 8e8], rtol=1e-14)
    assert kh_from_load(24e3) / kh_from_load(13e3) == pytest.approx(4 / 3)


def test_hertz_law():
    ratio = kh_from_load(24e3, "hertz") / kh_from_load(13e3, "hertz")
    assert round(float(ratio), 2) == 1.23                   # DESIGN: Hertz 1.23 vs 1.33 calibrated
    assert float(kh_from_load(24e3, "hertz")) == pytest.approx(8e8)
    assert float(kh_from_load(8 * 20e3, "hertz", reference=(20e3, 7e8))) == pytest.approx(14e8)
    with pytest.raises(ModelError):
        kh_from_load(20e3, "linear")
    with pytest.raises(ModelError):
        kh_from_load(0.0)


def test_half_axes_and_at_load():
    a, b = half_axes_from_load(20e3)
    assert (a, b) == pytest.approx((4.5e-3, 2.5e-3))
    a, b = half_axes_from_load(160e3)
    assert (a, b) == pytest.approx((9e-3, 5e-3))
    c13 = C.at_load(13e3)
    assert c13.kh == pytest.approx(6e8) and c13.wheel_load == 13e3
    assert c13.a / c13.b == pytest.approx(1.8)
    assert C.at_load(24e3, method="hertz").kh == pytest.approx(8e8)
    loads = np.array([13e3, 20e3, 24e3])
    assert C.at_load(loads).k_longitudinal.shape == (3,)


@pytest.mark.parametrize("field,value", [("kh", -1.0), ("kh", 0.0), ("a", -1e-3), ("b", 0.0),
                                         ("poisson", 0.5), ("poisson", -0.1), ("tangential_form", "x")])
def test_invalid(field, value):
    with pytest.raises(ModelError) as err:
        C.replace(**{field: value})
    assert err.value.argument == field


def test_split_of_many_loads_equals_at_load_per_load():
    """``at_load`` of an array of loads, split: the parameters of ``at_load`` of each load alone (to rounding)."""
    base = ContactParams()
    q = np.array([9e3, 13e3, 20e3, 24e3, 31e3])
    for c, qq in zip(base.at_load(q).split(), q):
        one = base.at_load(float(qq))
        for k in ("kh", "a", "b", "poisson", "wheel_load"):
            assert getattr(c, k) == pytest.approx(getattr(one, k), rel=1e-15)
        assert isinstance(c.kh, float) and c.tangential_form == one.tangential_form
