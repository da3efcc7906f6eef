"""The batched kernel (squeal.kernel, batch_charts(method="fast")) against its reference, the refined stability_chart
of each row (batch_charts(method="reference")), over random rows drawn across the declared input ranges: wheel type
A's in-service diameters 870-916 mm (the FE sweep), the field's wheel loads (paper Sec. 5.1: 11.9-29.7 kN -> kH by
the paper's calibration, half-axes by Hertz), speeds 40-80 km/h, and per-mode perturbations of the modal model
(damping x0.5-2 capped at 1, natural frequency +-1 %, modal mass x0.8-1.25, about 5 % of the modes left out)."""
import numpy as np
import pytest

from workbench import paper
from workbench.physics.assembly import RailTable, total_mobility_rows
from workbench.physics.contact import ContactParams
from workbench.physics.creep import CreepLaw
from workbench.physics.rail import TrackParams
from workbench.physics.wheel import WheelRows
from workbench.squeal.batch import ChartBatch, batch_charts
from workbench.squeal.features import operator_at
from workbench.squeal.kernel import creep_factor_rows
from workbench.squeal.loopgain import creep_factors
from workbench.wheel_model import sweep_modes

PRIOR = np.linspace(0.005, 0.010, 41)          # the campaign's default creepage prior


def random_rows(n, seed, fe=None):
    """``n`` SYNTHETIC rows: the FE-sweep modal model (``fe``: that of ``sweep_modes``, default the shipped one)
    at random diameters, random loads and speeds, perturbed."""
    rng = np.random.default_rng(seed)
    sm = sweep_modes() if fe is None else sweep_modes(fe=fe)
    d = rng.uniform(paper.get("field.diameter_min"), paper.get("field.diameter_max"), n)
    q = rng.uniform(paper.get("field.wheel_load_min"), paper.get("field.wheel_load_max"), n)
    v = rng.uniform(40.0, 80.0, n) / 3.6
    m = sm.at(d)
    shape = m["frequency"].shape
    active = rng.random(shape) > 0.05
    base_contact, base_creep = ContactParams.from_toml(), CreepLaw.from_toml()
    contact = [base_contact.at_load(x) for x in q]
    creep = [base_creep.replace(wheel_load=x, speed=s, a=c.a, b=c.b) for x, s, c in zip(q, v, contact)]
    return ChartBatch(labels=sm.labels, n=sm.n,
                      frequency=m["frequency"] * (1 + rng.uniform(-0.01, 0.01, shape)),
                      damping_ratio=np.minimum(   # a damping ratio stays <= 1 (workbench.ranges)
                          m["damping_ratio"] * np.exp(rng.uniform(np.log(0.5), np.log(2.0), shape)), 1.0),
                      modal_mass=m["modal_mass"] * np.exp(rng.uniform(np.log(0.8), np.log(1.25), shape)),
                      psi=m["psi"], speed=v, radius=d / 2, contact=contact, creep=creep, track=TrackParams.from_toml(),
                      active=active)


def test_row_mobilities_are_the_operators():
    """Eqs. 1-4 of many rows at once (and the rail table) give each row's ContactMobility (to the rail table's
    interpolation error) and its frequency derivative."""
    batch = random_rows(4, seed=3)
    wheels = WheelRows(batch.n, 2 * np.pi * batch.frequency, batch.damping_ratio, batch.modal_mass, batch.psi,
                       batch.speed / batch.radius, batch.active)
    rail = RailTable(batch.track)
    k11 = np.array([c.k_longitudinal for c in batch.contact])
    k33 = np.array([c.kh for c in batch.contact])
    f = np.linspace(20.0, 6000.0, 3001)
    for r in range(batch.rows):
        y = total_mobility_rows(f, np.full(f.size, r), wheels, k11, k33, rail, derivative=True)
        ref = batch.operator(r)(f)
        for name, (i, j) in (("Y11", (0, 0)), ("Y31", (2, 0)), ("Y33", (2, 2))):
            np.testing.assert_allclose(y[name], ref[i, j], rtol=1e-8)
        h = 1e-4
        yp = total_mobility_rows(f + h, np.full(f.size, r), wheels, k11, k33, rail)
        ym = total_mobility_rows(f - h, np.full(f.size, r), wheels, k11, k33, rail)
        for name in ("Y11", "Y31", "Y33"):
            fd = (yp[name] - ym[name]) / (2 * h)
            assert np.median(np.abs(fd - y["d" + name]) / np.abs(y["d" + name])) < 1e-5


def test_creep_factors_of_many_laws_are_each_laws():
    batch = random_rows(6, seed=4)
    g, mu = creep_factor_rows(batch.creep, PRIOR)
    for r, law in enumerate(batch.creep):
        g1, mu1 = creep_factors(law, PRIOR)
        np.testing.assert_allclose(g[r], g1, rtol=1e-14)
        np.testing.assert_allclose(mu[r], mu1, rtol=1e-14)


def _explained(batch, r, creepage, ref_gain, fast_gain, fast_f, band):
    """Why a row and creepage differ: 'tie' (the reference's two largest loop gains within 1e-6), 'missed' (the
    fast crossing is real, found by a dense evaluation of the analytic H around it, and larger than the
    reference's), or None."""
    from workbench.squeal import stability_chart
    from workbench.squeal.stability import instabilities_table
    op = batch.operator(r)
    chart = stability_chart(op, batch.creep[r], [creepage])
    tab = instabilities_table(chart)
    tab = tab[(tab.frequency >= band[0]) & (tab.frequency <= band[1])]
    gains = np.sort(tab.loop_gain.values)[::-1]
    if gains.size >= 2 and (gains[0] - gains[1]) <= 1e-6 * gains[0]:
        return "tie"
    if np.isfinite(fast_gain) and (not np.isfinite(ref_gain) or fast_gain > ref_gain):
        x = fast_f + np.linspace(-0.05, 0.05, 20001)
        o = operator_at(op, x)
        g, mu = creep_factors(batch.creep[r], creepage)
        H = o.A * g + o.B * mu
        change = np.flatnonzero(np.diff(np.sign(H.imag)) != 0)
        if change.size and np.any(H.real[change] > 1.0):
            return "missed"
    return None


def _compare(batch, creepage):
    fast = batch_charts(batch, creepage, method="fast")
    ref = batch_charts(batch, creepage, method="reference")
    stats = {"rows": batch.rows, "points": 0, "tie": 0, "missed": 0, "max_df": 0.0, "max_dg": 0.0}
    for which, gain, freq, band in (("dominant_mode", "max_loop_gain", "dominant_frequency", (0.0, np.inf)),
                                    ("dominant_squeal_mode", "max_squeal_loop_gain", "dominant_squeal_frequency",
                                     (500.0, 6000.0))):
        a, b = ref[which].values, fast[which].values
        stats["points"] += a.size
        for r, c in zip(*np.nonzero(a != b)):
            why = _explained(batch, r, creepage[c], ref[gain].values[r, c], fast[gain].values[r, c],
                             fast[freq].values[r, c], band)
            assert why is not None, (f"row {r}, creepage {creepage[c]}: reference {a[r, c]} "
                                     f"{ref[gain].values[r, c]}, fast {b[r, c]} {fast[gain].values[r, c]}")
            stats[why] += 1
        same = (a == b) & (a != "stable")
        df = np.abs(fast[freq].values - ref[freq].values)[same]
        dg = (np.abs(fast[gain].values - ref[gain].values) / ref[gain].values)[same]
        assert np.array_equal(np.isnan(fast[gain].values[a == b]), np.isnan(ref[gain].values[a == b]))
        assert df.max(initial=0) < 1e-3 and dg.max(initial=0) < 1e-4
        stats["max_df"] = max(stats["max_df"], df.max(initial=0))
        stats["max_dg"] = max(stats["max_dg"], dg.max(initial=0))
    return stats


@pytest.mark.slow
def test_fast_equals_reference_over_random_rows():
    """>= 200 random rows at the campaign's 41 creepages: the same dominant mode (overall and in the squeal band)
    at every creepage, frequencies within 1e-3 Hz, loop gains within 1e-4 relative; a difference must be a near-tie
    of the reference's two largest loop gains or a real crossing the reference's grid missed (and rare)."""
    stats = _compare(random_rows(200, seed=11), PRIOR)
    print(f"\nfast vs reference, 41 creepages: {stats}")
    assert stats["tie"] + stats["missed"] <= 0.002 * stats["points"]


@pytest.mark.slow
def test_fast_equals_reference_with_the_wheelset_modal_model():
    """The same over the wheelset FE's modal model (85 modes, ``sweep_modes(fe="wheelset")``). With the kernel's
    former bracket margin (5 % + 0.01) row 143 missed a real (4,1)B crossing at Re H 1.027 (creepage 0.5875 %):
    its interpolated Re H underestimated the root's by 8-10 % (the chord of H's circle through the resonance)."""
    stats = _compare(random_rows(200, seed=11, fe="wheelset"), PRIOR)
    print(f"\nfast vs reference, wheelset modal model, 41 creepages: {stats}")
    assert stats["tie"] + stats["missed"] <= 0.002 * stats["points"]


@pytest.mark.slow
def test_fast_equals_reference_at_401_creepages():
    """The same at 401 creepages (0.3-1.5 %), where the creepage-free analysis matters most."""
    stats = _compare(random_rows(16, seed=12), np.linspace(0.003, 0.015, 401))
    print(f"\nfast vs reference, 401 creepages: {stats}")
    assert stats["tie"] + stats["missed"] <= 0.002 * stats["points"]


def test_fast_equals_reference_quick():
    """A few rows in the fast loop (the full comparison is slow)."""
    stats = _compare(random_rows(3, seed=5), PRIOR[::4])
    assert stats["tie"] + stats["missed"] == 0


def dense_edge_rows(n, seed, copies=4):
    """SYNTHETIC rows where the panels' far part is hardest: every mode ``copies`` times (copy j 3.7 j Hz up, mass
    x copies: clusters of near modes) and one copy of every fifth mode moved next to the squeal band's ends and the
    highest frequency (500 Hz, 6000 Hz) and a panel end (multiples of the 100 Hz panels)."""
    b = random_rows(n, seed)
    rng = np.random.default_rng(seed)
    rep = lambda a: np.concatenate([a] * copies, axis=1)  # noqa: E731
    labels = [lab if j == 0 else f"{lab.partition('#')[0]}#{10 * j + int(lab.partition('#')[2] or 1)}"
              for j in range(copies) for lab in b.labels]
    f = rep(b.frequency) + np.concatenate([np.full(len(b.labels), 3.7 * j) for j in range(copies)])
    m = len(b.labels)
    edges = np.array([499.0, 501.5, 5998.0, 5999.5, 1000.1, 2500.05, 4199.9])
    moved = np.arange(m, 2 * m, 5)
    f[:, moved] = edges[np.arange(moved.size) % edges.size] * (1 + rng.uniform(-1e-4, 1e-4, (n, moved.size)))
    return ChartBatch(labels=labels, n=np.concatenate([b.n] * copies), frequency=f, damping_ratio=rep(b.damping_ratio),
                      modal_mass=rep(b.modal_mass) * copies, psi=rep(b.psi), speed=b.speed, radius=b.radius,
                      contact=b.contact, creep=b.creep, track=b.track, active=rep(b.active))


def test_panels_equal_the_exact_modal_sum_at_their_worst():
    """The kernel on its panels (near modes exact, the far ones interpolated: physics.panel_rows) against the same
    kernel on the exact modal sum (panel_width=0), with dense clusters of modes and modes at the band ends and the
    panel ends: the same dominant modes and shares, frequencies and loop gains equal to the rounding of the sum."""
    from workbench.squeal.kernel import KernelOptions
    batch = dense_edge_rows(6, seed=21)
    lam = np.linspace(0.003, 0.015, 61)
    a = batch_charts(batch, lam)
    b = batch_charts(batch, lam, options=KernelOptions(panel_width=0.0))
    assert (a["dominant_mode"].values != "stable").mean() > 0.3       # the comparison is not vacuous
    for which, gain, freq in (("dominant_mode", "max_loop_gain", "dominant_frequency"),
                              ("dominant_squeal_mode", "max_squeal_loop_gain", "dominant_squeal_frequency")):
        assert np.array_equal(a[which].values, b[which].values)
        np.testing.assert_allclose(a[gain].values, b[gain].values, rtol=1e-9)
        np.testing.assert_allclose(a[freq].values, b[freq].values, rtol=0, atol=1e-8)
    np.testing.assert_allclose(a["dominant_share"].values, b["dominant_share"].values, rtol=1e-9)


@pytest.mark.slow
def test_fast_equals_reference_with_dense_modes():
    """The fast kernel against the refined reference on rows with four times the modes (clusters, band edges)."""
    stats = _compare(dense_edge_rows(4, seed=22), PRIOR[::2])
    print(f"\nfast vs reference, dense modes: {stats}")
    assert stats["tie"] + stats["missed"] <= 0.002 * stats["points"]


def test_circle_of_the_live_screen_is_the_circle_through_its_points():
    """The screen's largest Re H on the circle through three points of H = A g + B mu: points placed on known
    circles (centre c, radius rho) give Re c + rho; collinear points give inf (no bound)."""
    from workbench.squeal.kernel import _circle_max_rows
    rng = np.random.default_rng(4)
    n = 50
    g, mu = rng.uniform(1e3, 1e4, (n, 1)), rng.uniform(0.1, 0.4, (n, 1))
    c = rng.normal(size=n) + 1j * rng.normal(size=n)
    rho = rng.uniform(0.1, 2.0, n)
    H = c[:, None] + rho[:, None] * np.exp(1j * rng.uniform(0, 2 * np.pi, (n, 3)))
    B = rng.normal(size=(n, 3)) + 1j * rng.normal(size=(n, 3))        # any B; A then gives these H
    A = (H - B * mu) / g
    np.testing.assert_allclose(_circle_max_rows(A, B, g, mu)[:, 0], c.real + rho, rtol=1e-9)
    line = _circle_max_rows(np.array([[1 + 1j, 2 + 2j, 3 + 3j]]), np.zeros((1, 3)), np.ones((1, 1)), np.ones((1, 1)))
    assert np.isinf(line).all()
