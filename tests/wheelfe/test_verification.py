"""FE against closed-form thin-plate and thin-ring results."""

import numpy as np
import pytest

from workbench.wheelfe.analytic import (
    annular_plate_frequencies,
    rectangle_torsion_constant,
    ring_inplane_frequency,
    ring_outofplane_frequency,
)
from workbench.wheelfe.assemble import Material, assemble
from workbench.wheelfe.classify import component_shares, nodal_circles
from workbench.wheelfe.mesh import rectangle_mesh
from workbench.wheelfe.modes import clamp_dofs, solve_harmonic

E, NU, RHO = 210e9, 0.3, 7850.0


def test_annular_plate_clamped_inner_free_outer():
    a, b, h = 0.06, 0.30, 0.004  # h / b = 0.013
    mesh = rectangle_mesh(a, b, 0.0, h, 60, 2)
    model = assemble(mesh, Material(E, NU, RHO))
    M_all = model.M0
    fixed = clamp_dofs(mesh.node_sets["inner"])
    worst = 0.0
    for n in range(0, 5):
        ref = annular_plate_frequencies(n, a, b, h, E, NU, RHO, n_roots=3)
        modes = solve_harmonic(model, n, 1.05 * ref[-1], fixed)
        # transverse (axial) modes only, ordered; m from the sign changes of U_z on the mid-plane line
        fe, ms = [], []
        for f, s in zip(modes.frequency, modes.shapes):
            if component_shares(s, M_all)[0] > 0.9:
                fe.append(f)
                ms.append(nodal_circles(s, mesh.lines["mid_radial"]))
        assert ms[:3] == [0, 1, 2]
        err = np.abs(np.array(fe[:3]) / ref - 1)
        worst = max(worst, err.max())
        # Kirchhoff theory neglects shear and rotary inertia: FE (3D solid) within 1 % for (n, m) n <= 4, m <= 2
        pct = np.round(100 * (np.array(fe[:3]) / ref - 1), 3)
        print(f"plate n={n}: FE {np.round(fe[:3], 2)} Hz, Kirchhoff {np.round(ref, 2)} Hz, err % {pct}")
        assert np.all(err < 0.01), (n, fe[:3], ref)
    print("annular plate worst relative error", worst)


def test_thin_ring_in_plane_and_out_of_plane():
    R, a = 0.5, 0.01  # square section a x a, R / a = 50
    mesh = rectangle_mesh(R - a / 2, R + a / 2, -a / 2, a / 2, 4, 4)
    model = assemble(mesh, Material(E, NU, RHO))
    A, Iy = a * a, a**4 / 12
    J = rectangle_torsion_constant(a, a)
    for n in range(2, 6):
        f_in = ring_inplane_frequency(n, R, E, RHO, A, Iy)
        f_out = ring_outofplane_frequency(n, R, E, NU, RHO, A, Iy, J)
        modes = solve_harmonic(model, n, 1.2 * max(f_in, f_out), None)
        found = {"in": None, "out": None}
        for f, s in zip(modes.frequency, modes.shapes):
            ax = component_shares(s, model.M0)[0]
            key = "out" if ax > 0.5 else "in"
            if found[key] is None and f > 1.0:
                found[key] = f
        print(
            f"ring n={n}: in-plane FE {found['in']:.2f} Hz vs {f_in:.2f} Hz ({100 * (found['in'] / f_in - 1):+.3f} %), "
            f"out-of-plane FE {found['out']:.2f} Hz vs {f_out:.2f} Hz ({100 * (found['out'] / f_out - 1):+.3f} %)"
        )
        # thin-ring theory (R/a = 50) neglects shear, rotary inertia and curvature corrections of order
        # (a/R)^2 n^2: observed < 0.2 % for n = 2..5; tolerance 0.5 % in and out of plane
        assert found["in"] == pytest.approx(f_in, rel=0.005), n
        assert found["out"] == pytest.approx(f_out, rel=0.005), n


def test_n0_torsion_of_clamped_free_annulus():
    """n = 0 torsion (u_theta = U_theta, factor 2 pi) against the exact Bessel solution."""
    from workbench.wheelfe.analytic import annulus_torsion_frequencies

    a, b, h = 0.1, 0.45, 0.03
    mesh = rectangle_mesh(a, b, 0.0, h, 24, 2)
    model = assemble(mesh, Material(E, NU, RHO))
    ref = annulus_torsion_frequencies(a, b, E, NU, RHO, n_roots=3)
    modes = solve_harmonic(model, 0, 1.02 * ref[-1], clamp_dofs(mesh.node_sets["inner"]))
    fe = [f for f, s in zip(modes.frequency, modes.shapes) if component_shares(s, model.M0)[2] > 0.999]
    # pure torsion decouples exactly from the axisymmetric motion for n = 0
    assert len(fe) >= 3
    err = np.array(fe[:3]) / ref - 1
    print("torsion n=0: FE", np.round(fe[:3], 2), "exact", np.round(ref, 2), "err %", np.round(100 * err, 4))
    # exact elasticity solution, converged quadratic mesh (24 elements radially): within 0.1 %
    assert np.all(np.abs(err) < 1e-3)
