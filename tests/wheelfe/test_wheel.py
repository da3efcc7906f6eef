"""The wheel model: mesh, classification, contact Dataset (schema, convention, invariance), convergence."""

import numpy as np
import pytest

from workbench.wheelfe import WheelGeometry, wheel_mesh, wheel_modal_model
from workbench.wheelfe.assemble import assemble
from workbench.wheelfe.contact import contact_amplitudes, field_at
from workbench.wheelfe.modes import clamp_dofs, solve_harmonic


@pytest.fixture(scope="module")
def small_model():
    ds, sol = wheel_modal_model(n_max=3, f_max=3.0e3, return_solution=True)
    return ds, sol


def test_mesh_named_points():
    g = WheelGeometry()
    mesh = wheel_mesh(g)
    r, z = mesh.nodes[mesh.points["contact"]]
    # the contact node is placed exactly (a block edge sits at the contact): round-off tolerance 1e-12 m
    assert r == pytest.approx(g.radius, abs=1e-12) and z == pytest.approx(0.105, abs=1e-12)
    assert np.allclose(mesh.nodes[mesh.node_sets["bore"], 0], g.bore_radius, atol=1e-12)
    # nested refinement: every element split 2 x 2
    assert wheel_mesh(g, refine=2).n_elements == 4 * mesh.n_elements
    from workbench.errors import ModelError

    with pytest.raises(ModelError):
        WheelGeometry(web_z_rim=0.2)


def test_dataset_schema(small_model):
    ds, _ = small_model
    assert ds.sizes["direction"] == 3 and list(ds.direction.values) == [1, 2, 3]
    for v in ("frequency", "damping_ratio", "modal_mass", "psi"):
        assert v in ds and "units" in ds[v].attrs
    assert set(ds.family.values) <= {"axial", "radial", "circumferential"}
    assert np.all(np.diff(ds.frequency.values) >= 0)
    assert len(set(ds.mode.values)) == ds.sizes["mode"]
    assert np.all(np.isnan(ds.damping_ratio.values))
    # normalisation: largest |psi| = +1 exactly (to round-off 1e-12)
    assert np.allclose(ds.psi.max("direction"), 1.0, atol=1e-12)
    # shares sum to 1 (round-off 1e-9)
    assert np.allclose(ds.energy_share.sum("motion"), 1.0, atol=1e-9)
    # key labels present at the default geometry below 3 kHz
    for lab in ("(2,0)", "(3,0)", "(0,C)", "(2,R)", "(2,1)"):
        assert lab in ds.mode.values
    assert ds.family.sel(mode="(0,C)").item() == "circumferential"
    # (0,C): pure torsion -> only psi1
    assert np.allclose(ds.psi.sel(mode="(0,C)").values, [1, 0, 0], atol=1e-9)
    J = ds.attrs["polar_inertia"]
    # a 916 mm freight wheel: ~300-400 kg, J ~ 30-60 kg m^2 (plausibility band, not a tolerance)
    assert 250 < ds.attrs["mass"] < 450 and 25 < J < 70


def test_psi_psi_over_mass_is_normalisation_invariant(small_model):
    ds, sol = small_model
    node = sol.mesh.points["contact"]
    # the mass-normalised amplitudes, in the same mode order as the Dataset (sorted by frequency)
    rows = sorted(
        ((h.n, f, h.shapes[i]) for h in sol.harmonics for i, f in enumerate(h.frequency)), key=lambda x: (x[1], x[0])
    )
    assert len(rows) == ds.sizes["mode"]
    for k, (n, f, shape) in enumerate(rows):
        phi = contact_amplitudes(n, shape, node)
        psi = ds.psi.values[k]
        m = ds.modal_mass.values[k]
        assert ds.frequency.values[k] == pytest.approx(f, rel=1e-12)
        # psi_i psi_j / m = phi_i phi_j (mass-normalised): round-off tolerance 1e-10 relative to |phi|^2
        assert np.allclose(np.outer(psi, psi) / m, np.outer(phi, phi), atol=1e-10 * np.sum(phi**2))


def test_sign_convention_sine_partner(small_model):
    _, sol = small_model
    node = sol.mesh.points["contact"]
    h = sol.harmonics[2]
    shape = h.shapes[0]
    n = 2
    cos_partner = field_at(n, shape[node], 0.0)
    # sine partner: the cosine partner rotated a quarter wavelength in the sense of rotation (-z): -pi/(2n)
    sin_partner = field_at(n, shape[node], 0.0, rotation=-np.pi / (2 * n))
    psi = contact_amplitudes(n, shape, node)
    # exact identities of the convention (round-off 1e-12)
    assert np.allclose([psi[1], psi[2]], [cos_partner[1], cos_partner[0]], atol=1e-12)
    assert psi[0] == pytest.approx(sin_partner[2], abs=1e-12)
    assert abs(cos_partner[2]) < 1e-12 and np.allclose(sin_partner[:2], 0, atol=1e-12)


def test_mesh_convergence_rate():
    """Frequencies of n = 2 and n = 7 wheel modes at refine 1, 2, 4 (nested meshes)."""
    f = {}
    for ref in (1, 2, 4):
        mesh = wheel_mesh(refine=ref)
        model = assemble(mesh)
        fixed = clamp_dofs(mesh.node_sets["bore"])
        f[ref] = np.concatenate([solve_harmonic(model, n, 5.0e3, fixed).frequency[:3] for n in (2, 7)])
    d12 = f[1] - f[2]
    d24 = f[2] - f[4]
    # conforming elements + consistent mass: upper bounds, monotone (tolerance 1e-9 relative for round-off)
    assert np.all(d12 > -1e-9 * f[4]) and np.all(d24 > -1e-9 * f[4])
    rate = np.log2(d12 / d24)
    print("frequencies refine 1/2/4:", f, "observed rates:", rate)
    # Quadratic elements give eigenvalue errors ~ h^4 only for smooth solutions (see test_smooth_convergence_rate);
    # the wheel section has sharp re-entrant 90 degree corners (web-rim, web-hub, no fillets) whose stress
    # singularity r^(lambda - 1), lambda = 0.5445, limits the eigenvalue rate to 2 lambda = 1.09.  Observed
    # 1.1-1.3: accept 0.9 < rate < 2.
    assert np.all((rate > 0.9) & (rate < 2.0))
    # the default mesh is within 1 % of refine 4 for these modes (<= 5 kHz)
    assert np.all(np.abs(f[1] / f[4] - 1) < 0.01)


def test_mesh_convergence_rate_with_fillets():
    """Fillets (15 mm rim, 25 mm hub) remove the web-corner singularities: the rate rises from ~1.1 to ~2.5-3."""
    g = WheelGeometry(fillet_rim=0.015, fillet_hub=0.025)
    f = {}
    for ref in (1, 2, 4):
        mesh = wheel_mesh(g, refine=ref)
        model = assemble(mesh)
        fixed = clamp_dofs(mesh.node_sets["bore"])
        f[ref] = np.concatenate([solve_harmonic(model, n, 5.0e3, fixed).frequency[:3] for n in (2, 7)])
    rate = np.log2((f[1] - f[2]) / (f[2] - f[4]))
    print("with fillets: observed rates", rate)
    # remaining weaker singularities (flange throat, clamped bore edges) keep it below 4: accept rate > 2.2
    assert np.all(rate > 2.2)
    # default mesh within 0.3 % of refine 4
    assert np.all(np.abs(f[1] / f[4] - 1) < 0.003)


def test_smooth_convergence_rate():
    """Free thick ring (convex corners only, no singularity): the h^4 rate of quadratic elements."""
    from workbench.wheelfe.mesh import rectangle_mesh

    f = []
    for k in (2, 4, 8):
        mesh = rectangle_mesh(0.3, 0.36, 0.0, 0.08, k, k)
        modes = solve_harmonic(assemble(mesh), 2, 1.0e4, None, f_min=1.0)
        f.append(modes.frequency[:3])
    f = np.array(f)
    rate = np.log2((f[0] - f[1]) / (f[1] - f[2]))
    print("smooth rates", rate)
    # asymptotic h^4; with 2, 4, 8 elements across the section accept 3.5 < rate < 4.5
    assert np.all((rate > 3.5) & (rate < 4.5))


def test_intrinsic_sign_of_psi1_psi3():
    """physics.wheel convention: inextensional radial modes psi1 = -psi3/n, (2,C) psi1 psi3 > 0."""
    ds = wheel_modal_model(n_max=4, f_max=4.6e3)
    c = ds.sel(mode="(2,C)")
    assert c.psi.sel(direction=1) * c.psi.sel(direction=3) > 0
    # the in-plane rim-bending family (radial translation of the rim dominant) is nearly inextensional:
    # psi1 = -psi3/n at the rim's neutral axis; the tread lies ~25 mm outside it, where the section rotation
    # changes u_theta (more so for larger n): the sign is asserted for all, the value within 15 % for n = 2 only
    sel = (ds.family == "radial") & (ds.energy_share.sel(motion="radial") > 0.7) & (ds.n >= 2)
    labels = ds.mode.values[sel.values]
    assert len(labels) >= 2
    for lab in labels:
        r = ds.sel(mode=lab)
        ratio = float(-r.psi.sel(direction=1) * r.n / r.psi.sel(direction=3))
        print(lab, "-n psi1/psi3 =", round(ratio, 3))
        assert ratio > 0, (lab, ratio)
        if int(r.n) == 2:
            assert ratio == pytest.approx(1.0, abs=0.15), (lab, ratio)
