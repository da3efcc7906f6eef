"""Element / assembly checks: exact mass integrals, rigid-body modes, symmetry and definiteness."""
import numpy as np
import pytest
import scipy.linalg as sla

from workbench.wheelfe.assemble import Material, assemble
from workbench.wheelfe.element import gauss_3x3, q8_shape
from workbench.wheelfe.mesh import rectangle_mesh
from workbench.wheelfe.model import polar_inertia, solid_mass

RHO = 7850.0
A_IN, A_OUT, Z0, Z1 = 0.10, 0.16, -0.02, 0.07  # a thick ring / hub cross-section [m]


@pytest.fixture(scope="module")
def ring():
    mesh = rectangle_mesh(A_IN, A_OUT, Z0, Z1, 5, 6)
    return mesh, assemble(mesh, Material(density=RHO))


def test_shape_functions_partition_of_unity():
    pts, _ = gauss_3x3()
    N, dN = q8_shape(pts)
    # exact identities -> round-off tolerance 1e-14
    assert np.allclose(N.sum(axis=1), 1.0, atol=1e-14)
    assert np.allclose(dN.sum(axis=1), 0.0, atol=1e-14)


def _pattern(mesh, ur=None, uz=None, uth=None):
    v = np.zeros((mesh.n_nodes, 3))
    r, z = mesh.nodes[:, 0], mesh.nodes[:, 1]
    for c, f in enumerate((ur, uz, uth)):
        if f is not None:
            v[:, c] = f(r, z)
    return v.ravel()


def test_mass_exact_circumferential_integral(ring):
    mesh, model = ring
    h = Z1 - Z0
    int_r = h * (A_OUT**2 - A_IN**2) / 2  # int r dA
    int_r3 = h * (A_OUT**4 - A_IN**4) / 4  # int r^3 dA
    mass = 2 * np.pi * RHO * int_r
    J = 2 * np.pi * RHO * int_r3
    # rectangles: the Gauss rule is exact for these polynomials -> relative tolerance 1e-10
    one = lambda r, z: np.ones_like(r)  # noqa: E731
    # n = 0, uniform axial translation: full mass (factor 2 pi)
    v = _pattern(mesh, uz=one)
    assert v @ model.mass(0) @ v == pytest.approx(mass, rel=1e-10)
    # n = 0 torsion, rigid rotation u_theta = r: polar inertia J = 2 pi int rho r^3 dA
    v = _pattern(mesh, uth=lambda r, z: r)
    assert v @ model.mass(0) @ v == pytest.approx(J, rel=1e-10)
    assert polar_inertia(mesh, RHO) == pytest.approx(J, rel=1e-10)
    assert solid_mass(mesh, RHO) == pytest.approx(mass, rel=1e-10)
    # n > 0, uniform pattern U_z = 1 (u_z = cos n theta): half the mass (factor pi)
    for n in (1, 2, 7):
        v = _pattern(mesh, uz=one)
        assert v @ model.mass(n) @ v == pytest.approx(mass / 2, rel=1e-10)
    # n = 1 rigid translation in x (U_r = 1, U_th = -1): the full mass
    v = _pattern(mesh, ur=one, uth=lambda r, z: -np.ones_like(r))
    assert v @ model.mass(1) @ v == pytest.approx(mass, rel=1e-10)


def test_rigid_body_patterns_have_no_strain_energy(ring):
    mesh, model = ring
    one = lambda r, z: np.ones_like(r)  # noqa: E731
    cases = [
        (0, _pattern(mesh, uz=one)),  # axial translation
        (0, _pattern(mesh, uth=lambda r, z: r)),  # rotation about the axis
        (1, _pattern(mesh, ur=one, uth=lambda r, z: -np.ones_like(r))),  # translation x
        (1, _pattern(mesh, ur=lambda r, z: -z, uz=lambda r, z: r, uth=lambda r, z: z)),  # rotation about y
    ]
    for n, v in cases:
        K = model.stiffness(n)
        # zero up to round-off relative to the stiffness scale: 1e-9
        scale = abs(K).max() * np.linalg.norm(v)
        assert np.linalg.norm(K @ v) < 1e-9 * scale, n


def test_symmetry_and_definiteness():
    mesh = rectangle_mesh(0.1, 0.16, 0.0, 0.05, 3, 3)
    model = assemble(mesh)
    inner = mesh.node_sets["inner"]
    fixed = (3 * inner[:, None] + np.arange(3)).ravel()
    free = np.setdiff1d(np.arange(mesh.ndof), fixed)
    expected_rigid = {0: 2, 1: 2, 2: 0, 5: 0}
    for n, nrig in expected_rigid.items():
        K = model.stiffness(n).toarray()
        M = model.mass(n).toarray()
        # symmetric to round-off (relative 1e-12)
        assert np.abs(K - K.T).max() <= 1e-12 * np.abs(K).max()
        assert np.abs(M - M.T).max() <= 1e-12 * np.abs(M).max()
        # M positive definite (Cholesky succeeds)
        sla.cholesky(M)
        # free K: positive semi-definite with exactly the rigid-body null space of this harmonic
        lam = sla.eigh(K, M, eigvals_only=True)
        tol = 1e-8 * lam.max()
        assert lam.min() > -tol
        assert np.sum(np.abs(lam) < tol) == nrig, n
        # clamped inner edge: positive definite
        sla.cholesky(K[np.ix_(free, free)])


def test_modal_sum_equals_static_harmonic_compliance():
    """K(n)^-1 at a DOF = sum over ALL mass-normalised modes of phi^2 / omega^2 (normalisation chain check)."""
    from workbench.wheelfe.modes import clamp_dofs, solve_harmonic

    mesh = rectangle_mesh(0.1, 0.2, 0.0, 0.03, 4, 2)
    model = assemble(mesh)
    fixed = clamp_dofs(mesh.node_sets["inner"])
    node = int(mesh.node_sets["outer"][0])
    for n in (0, 2):
        modes = solve_harmonic(model, n, 1e9, fixed)  # small problem: dense solve, every mode
        assert len(modes.frequency) == mesh.ndof - len(fixed)
        lam = (2 * np.pi * modes.frequency) ** 2
        free = np.setdiff1d(np.arange(mesh.ndof), fixed)
        Kf = model.stiffness(n).toarray()[np.ix_(free, free)]
        for comp in (0, 1, 2):
            dof = 3 * node + comp
            k = int(np.nonzero(free == dof)[0][0])
            static = np.linalg.solve(Kf, np.eye(len(free))[:, k])[k]
            modal = np.sum(modes.shapes[:, node, comp] ** 2 / lam)
            # complete modal sum: equal to round-off (relative 1e-8)
            assert modal == pytest.approx(static, rel=1e-8), (n, comp)
