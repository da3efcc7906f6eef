"""The squeal model on the wheelset FE's modal model through the documented API: psi across the tread
(``fe_modal_model`` + ``modal_model_at_offset``) and the ensemble of updated geometries (``cached_ensemble`` +
``ensemble_modes`` / ``sample_modes`` of the shipped ``data/wheel/wheelset_update.json``).

Expectations: the contact's (2,C) is a circumferential mode whose radial part psi3 changes continuously across the
tread (the FE field is continuous), so the loop gain of its backward-wave crossing does too (between two grid
positions it lies between their values); at the paper's case (Sec. 5.2) the squealing mode of wheel type A is the
(2,C) backward wave wherever an instability exists in the squeal band, at the paper's contact (105 mm) and 10 mm
either side, and the modal model at 105 mm gives the same stability chart as the reference contact.  For every
member of the ensemble, new and worn, with the modes of the modal test (Table 2, the unobserved excluded) the
squealing mode above the adhesion optimum is the (2,C) backward wave (Sec. 5.2); with the unobserved modes
included, whatever else wins there is an unobserved mode (measured: the FE's (3,C) near 6 kHz in the updated
geometry, labelled (3,C)#2 by ``squeal_labels``), never another Table 2 mode; and the (2,C)B crossing lies just
above its wave resonance f_(2,C) - 2 Omega / 2 pi (the contact-coupled resonance, Sec. 5.2) by nearly the same
amount in every member: the geometry moves the crossing with the mode.
"""
import numpy as np
import pytest

from workbench import datasets
from workbench.case import paper_case
from workbench.labels import base_mode, split_wave
from workbench.physics.wheel import with_paper_rules
from workbench.wheelfe.ensemble import cached_ensemble, ensemble_modes, sample_modes
from workbench.wheelfe.wheelset_model import fe_modal_model, modal_model_at_offset

SWEEP = np.round(np.arange(0.003, 0.0151, 0.001), 6)
OFFSETS = np.round(np.arange(0.090, 0.1205, 0.001), 6)


def _model(ds):
    """The ``load_wheel_modes`` schema with the paper's damping rules (Sec. 4.2)."""
    keep = ds[["frequency", "damping_ratio", "modal_mass", "psi"]]
    coords = {c: ds[c] for c in ("n", "family", "m") if c in ds.coords}
    return with_paper_rules(keep.assign_coords(**coords))


@pytest.fixture(scope="module")
def fe():
    # harmonics 0..2 to 4.6 kHz: (0,C), the n = 0, 1 modes and every n = 2 mode up to and including (2,C)
    return fe_modal_model(n_max=2, f_max=4.6e3, offsets=OFFSETS)


@pytest.mark.slow
def test_psi_across_the_tread_drives_the_loop_gain_continuously(fe):
    p = fe.psi_tread.sel(mode="(2,C)")
    assert np.allclose(p.sel(direction=1), 1.0)                       # circumferential at every position
    p3 = p.sel(direction=3).values
    assert np.all(np.isfinite(p3)) and np.ptp(p3) > 0                 # it does change across the tread ...
    assert np.max(np.abs(np.diff(p3))) < 0.01                          # ... continuously (1 mm steps)
    h = {}
    for y in (0.104, 0.1045, 0.105):
        case = paper_case(wheel_modes=_model(modal_model_at_offset(fe, y)))
        u = case.unstable_frequency(mode="(2,C)", wave="backward")
        assert u["unstable"]
        h[y] = float(np.real(u["loop_gain"]))
    lo, hi = sorted((h[0.104], h[0.105]))
    assert lo - 1e-6 <= h[0.1045] <= hi + 1e-6


@pytest.mark.slow
def test_dominant_squeal_mode_at_the_paper_case_across_the_tread(fe):
    ref = paper_case(wheel_modes=_model(fe)).stability_chart(SWEEP)
    charts = {y: paper_case(wheel_modes=_model(modal_model_at_offset(fe, y))).stability_chart(SWEEP)
              for y in (0.095, 0.105, 0.115)}
    # the modal model at 105 mm is the reference contact's: the same chart
    assert list(charts[0.105].dominant_mode.values) == list(ref.dominant_mode.values)
    np.testing.assert_allclose(charts[0.105].max_loop_gain.values, ref.max_loop_gain.values, rtol=1e-6)
    for y, ch in charts.items():
        squeal = [str(x) for x in ch.dominant_squeal_mode.values if str(x) != "stable"]
        assert squeal and set(squeal) == {"(2,C)B"}, (y, squeal)


@pytest.fixture(scope="module")
def ensemble(tmp_path_factory):
    return cached_ensemble(datasets.fetch("wheel/wheelset_update.json"), n_members=3, diameters=(0.916, 0.8976),
                           folder=tmp_path_factory.mktemp("ensemble"))


def _observed(modes):
    """The modes with a Table 2 match and every n < 2 mode (as ``fe_modal_model(unobserved="exclude")``)."""
    keep = [bool(str(t)) or int(n) < 2 for t, n in zip(modes.table2.values, modes.n.values)]
    return modes.isel(mode=np.nonzero(keep)[0])


@pytest.mark.slow
def test_ensemble_members_squeal_in_the_2C_mode(ensemble):
    offsets = []
    for k in range(ensemble.sizes["member"]):
        for diameter in (0.916, 0.9068):                              # new, and worn between the sweep's nodes
            every = ensemble_modes(ensemble, k, diameter)
            for modes, unobserved in ((_observed(every), False), (every, True)):
                case = paper_case(wheel_modes=_model(modes), diameter=diameter)
                ch = case.stability_chart(SWEEP)
                above = [str(x) for c, x in zip(ch.creepage.values, ch.dominant_squeal_mode.values) if c >= 0.007]
                if not unobserved:
                    # the modes of the modal test: (2,C)B squeals above the adhesion optimum (Sec. 5.2)
                    assert set(above) == {"(2,C)B"}, (k, diameter, above)
                else:
                    # with the unobserved modes: anything else that wins is one of them (a mode not in Table 2)
                    other = {base_mode(split_wave(x)[0]) for x in above} - {"(2,C)"}
                    t2 = {str(t) for t in modes.table2.values if str(t)}
                    assert not (other & t2), (k, diameter, other)
                rate = case.mobility_operator.rotation_rate
                f_wave = float(modes.frequency.sel(mode="(2,C)")) - 2 * rate / (2 * np.pi)
                f = ch.frequency.values[ch.label.values.astype(str) == "(2,C)B"]
                offsets += list(f - f_wave)
    # the (2,C)B crossing is the contact-coupled resonance just above its wave resonance, in every member alike
    assert offsets and np.all(np.array(offsets) > 0) and np.ptp(offsets) < 5.0
    # random members (the calibration's sampling) are usable modal models of the squeal model
    for m in sample_modes(ensemble, np.random.default_rng(1), 0.916, size=2):
        ch = paper_case(wheel_modes=_model(m)).stability_chart(SWEEP)
        assert np.isfinite(ch.max_squeal_loop_gain.values).any()
