"""The near/far split of the wheel's modal sum (physics.panel_rows) against the exact sum of Eqs. 1-4, where the
split is hardest: many modes in dense clusters (every mode four times, 3.7 Hz apart), panel ends on resonances,
heavy damping (zeta up to 1), the lowest panel (0.1 Hz up), points at the panel ends; and against the same sum in
extended precision (numpy.longdouble), which shows that the split's error is that of the double-precision sum
itself (rounding in ``w^2 - u^2`` near a resonance), not of the interpolation."""
import numpy as np
import pytest

from workbench.physics.panel_rows import build_panels, mode_poles, wheel_mobility_panels
from workbench.physics.wheel import WheelRows, wheel_mobility_rows

NAMES = ("Y11", "Y31", "Y33")


def dense_rows(seed=7, copies=4):
    """SYNTHETIC wheels: the kernel test's random rows with every mode ``copies`` times (copy j 3.7 j Hz up, mass
    x copies) and some modes critically damped."""
    from tests.squeal.test_kernel import random_rows
    b = random_rows(3, seed=seed)
    rng = np.random.default_rng(seed)
    rep = lambda a: np.concatenate([a] * copies, axis=1)  # noqa: E731
    shift = np.concatenate([np.full(len(b.labels), 3.7 * j) for j in range(copies)])
    zeta = rep(b.damping_ratio)
    zeta[rng.random(zeta.shape) < 0.05] = 1.0
    return WheelRows(np.concatenate([b.n] * copies), 2 * np.pi * (rep(b.frequency) + shift), zeta,
                     rep(b.modal_mass) * copies, rep(b.psi), b.speed / b.radius, rep(b.active))


def exact_longdouble(f, row, wheels):
    """Eqs. 1 and 3 (``wheel_mobility_rows``' sums) in numpy.longdouble, point by point."""
    t = wheels._terms
    out = {k: np.zeros(f.size, complex) for k in NAMES}
    for p, (x, r) in enumerate(zip(f, row)):
        om = 2 * np.longdouble(np.pi) * np.longdouble(x)
        w2, zw, sh = (t[k][r].astype(np.longdouble) for k in ("w2", "zw", "shift"))
        inv = []
        for sign in (1, -1):
            u = om + sign * sh
            a, b = w2 - u * u, zw * u
            q = 1 / (a * a + b * b)
            inv.append((a * q, -b * q))
        (pr, pi), (mr, mi) = inv
        for k, w in (("Y11", "w11"), ("Y31", "w31"), ("Y33", "w33")):
            ww = t[w][r].astype(np.longdouble)
            if k == "Y31":
                re, im = (ww * (pr - mr)).sum(), (ww * (pi - mi)).sum()
                out[k][p] = complex(float(om * re), float(om * im))
            else:
                re, im = (ww * (pr + mr)).sum(), (ww * (pi + mi)).sum()
                out[k][p] = complex(float(-om * im), float(om * re))
    return out


def panel_layouts(wheels, width=100.0):
    """The kernel's equal panels of 0.1-6000 Hz, and panels with an end on a resonance of every row."""
    R = wheels.omega.shape[0]
    edges = np.linspace(0.1, 6000.0, int(np.ceil(5999.9 / width)) + 1)
    yield np.repeat(np.arange(R), edges.size - 1), np.tile(edges[:-1], R), np.tile(edges[1:], R)
    res = np.real(mode_poles(wheels))[..., 0]                     # backward-wave resonances [Hz]
    rows, lo, hi = [], [], []
    for r in range(R):
        e = np.unique(np.concatenate([[0.1], np.sort(res[r][(res[r] > 1) & (res[r] < 6000)])[::5], [6000.0]]))
        rows.append(np.full(e.size - 1, r))
        lo.append(e[:-1])
        hi.append(e[1:])
    yield np.concatenate(rows), np.concatenate(lo), np.concatenate(hi)


@pytest.mark.parametrize("layout", [0, 1])
def test_split_equals_the_exact_sum(layout):
    wheels = dense_rows()
    row, lo, hi = list(panel_layouts(wheels))[layout]
    panels = build_panels(wheels, row, lo, hi)
    assert panels.near_ok.sum(axis=1).max() >= 8                  # the dense clusters are near somewhere
    rng = np.random.default_rng(1)
    t = np.concatenate([[-1.0, 1.0], np.cos(np.pi * (np.arange(7) + 0.5) / 7), rng.uniform(-1, 1, 12)])
    pid = np.repeat(np.arange(panels.size), t.size)
    f = (0.5 * (lo + hi))[pid] + (0.5 * (hi - lo))[pid] * np.tile(t, panels.size)
    r = row[pid]
    got = wheel_mobility_panels(panels, f, r, pid, derivative=True)
    ref = wheel_mobility_rows(f, r, wheels, derivative=True)
    for k in got:
        err = np.abs(got[k] - ref[k]) / np.abs(ref[k])
        assert err.max() < 1e-11, (k, err.max())
        assert np.median(err) < 1e-14, (k, np.median(err))
    # against extended precision (a subset: the points of the worst panels): no worse than the double sum's own
    # rounding error, plus the interpolation's few 1e-15
    worst = np.argsort(-np.abs(got["Y33"] - ref["Y33"]) / np.abs(ref["Y33"]))[:40]
    some = np.unique(np.concatenate([worst, rng.choice(f.size, 160, replace=False)]))
    ld = exact_longdouble(f[some], r[some], wheels)
    for k in NAMES:
        e_split = np.abs(got[k][some] - ld[k]) / np.abs(ld[k])
        e_exact = np.abs(ref[k][some] - ld[k]) / np.abs(ld[k])
        assert e_split.max() <= 2 * e_exact.max() + 1e-14, (k, e_split.max(), e_exact.max())


def test_points_outside_the_panels_are_exact():
    """total_mobility_rows(panels=) evaluates the points outside every panel with the exact sum, inside with the
    split, and agrees with the exact sum everywhere."""
    from workbench.physics.assembly import RailTable, total_mobility_rows
    from workbench.physics.rail import TrackParams
    wheels = dense_rows(copies=1)
    panels = build_panels(wheels, np.array([0, 1]), np.array([500.0, 900.0]), np.array([600.0, 1000.0]))
    f = np.array([450.0, 550.0, 600.0, 950.0, 1200.0, 550.0])
    r = np.array([0, 0, 0, 1, 1, 2])
    assert panels.locate(f, r).tolist() == [-1, 0, 0, 1, -1, -1]
    rail, k = RailTable(TrackParams.from_toml()), np.full(3, 6e8)
    a = total_mobility_rows(f, r, wheels, k, k, rail, derivative=True, panels=panels)
    b = total_mobility_rows(f, r, wheels, k, k, rail, derivative=True)
    for name in a:
        np.testing.assert_allclose(a[name], b[name], rtol=1e-12)
        assert np.array_equal(a[name][[0, 4, 5]], b[name][[0, 4, 5]])


def test_locate_on_equal_panels_finds_every_point_inside():
    """Equal panels tiling every row the same way (the kernel's): the panel index by arithmetic is a panel that
    holds the point (lo <= f <= hi, its row) for every point of the band, also within an ulp of a panel end, and -1
    outside the band; it is the general search's panel wherever that search finds one."""
    rng = np.random.default_rng(0)
    R, M = 6, 8
    wheels = WheelRows(np.arange(M) % 3, 2 * np.pi * rng.uniform(100, 5900, (R, M)), np.full((R, M), 0.01),
                       np.ones((R, M)), rng.normal(size=(R, M, 3)), np.full(R, 30.0), np.ones((R, M), bool))
    edges = np.linspace(0.1, 6000.0, 61)
    pan = build_panels(wheels, np.repeat(np.arange(R), 60), np.tile(edges[:-1], R), np.tile(edges[1:], R))
    e = np.tile(edges, R)
    f = np.concatenate([rng.uniform(-5, 6005, 20000), e, np.nextafter(e, 0), np.nextafter(e, 1e9)])
    r = np.concatenate([rng.integers(0, R, 20000), np.tile(np.repeat(np.arange(R), 61), 3)])
    fast = pan.locate(f, r)
    assert pan._tiling() is not None
    inside = (f >= edges[0]) & (f <= edges[-1])
    assert np.all(fast[~inside] == -1) and np.all(fast[inside] >= 0)
    j = fast[inside]
    assert np.all((pan.lo[j] <= f[inside]) & (f[inside] <= pan.hi[j]) & (pan.row[j] == r[inside]))
    pan._cache["tiling"] = None                                     # the general search
    general = pan.locate(f, r)
    assert np.array_equal(general[general >= 0], fast[general >= 0])
