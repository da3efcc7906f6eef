"""Harmonic FE modes -> the wheel modal model at the contact point (xarray, schema of DESIGN.md).

Dataset: dims ``mode`` (labels "(2,C)", "(7,R)", "(3,1)", "(0,C)", ...; a repeated label gets "#2", "#3" in
frequency order) and ``direction`` (1, 2, 3); coords ``n``, ``family`` ("axial" | "radial" | "circumferential"),
``m`` (nodal circles of axial modes, -1 otherwise), ``motion``; variables ``frequency`` [Hz], ``damping_ratio``
[1] (NaN: the paper's damping rules, Table 2 / Eq. 12, are applied elsewhere), ``modal_mass`` [kg], ``psi``
(mode, direction) [1], and the classification evidence ``energy_share`` (mode, motion) [1], ``rigid_fraction``
and ``ambiguous`` (mode) (see ``classify``).

Sign convention at the contact (theta = 0 of the FE harmonic field), the workbench convention of
``workbench.physics.wheel`` (right-handed e1, e2 = e3 x e1, e3):

* direction 1 = +theta (circumferential), 2 = +z (axial, from the back of flange towards the field face, i.e.
  outboard), 3 = +r (radial, outward from the axle; into the rail).  (r, theta, z) is right-handed, so
  e3 x e1 = r x theta = z = e2.  Direction 1 is the direction of travel for a wheel whose rotation vector points
  along -z (the tread then passes the contact moving in -e1 relative to the axle, as physics.wheel assumes); for the
  opposite sense of rotation flip directions 1 and 2 together (psi1 psi3 and psi2 psi3 keep their meaning relative
  to the rotation; this is a mirror image).
* n > 0: every row is ONE doublet of two modes with equal frequency and modal mass.  The cosine partner is the FE
  field ``(U_r cos n th, U_z cos n th, U_th sin n th)``; the sine partner is the cosine partner rotated by a
  quarter wavelength IN THE SENSE OF WHEEL ROTATION, i.e. by -pi/(2n) about +z:
  ``u'(th) = u(th + pi/(2n)) = (-U_r sin n th, -U_z sin n th, U_th cos n th)``.  ``psi2 = U_z`` and
  ``psi3 = U_r`` are the axial and radial amplitudes of the cosine partner at the contact, ``psi1 = +U_th`` the
  circumferential amplitude of the sine partner at the contact.  (The cosine partner has no circumferential
  motion at theta = 0 and the sine partner no axial/radial motion there.)  Intrinsic check: an inextensional
  radial mode (eps_th = 0: U_th = -U_r / n) has psi1 = -psi3 / n (psi1 psi3 < 0); an extensional /
  circumferential mode such as (2,C) has psi1 psi3 > 0 (tests/wheelfe/test_wheel.py).
* n = 0: no partner; psi = (U_th, U_z, U_r) of the mode itself ((0,C) torsion has only psi1, the others psi1 = 0).

Normalisation: each mode is scaled so that its contact amplitude of largest magnitude is +1 and
``modal_mass = phi^T M(n) phi`` of the scaled field (M(n) with the exact circumferential integral, so this is the
kinetic-energy mass of one partner: ``T = omega^2 modal_mass / 2`` for unit contact amplitude).  Hence
``psi_i psi_j / modal_mass`` equals the product of the contact amplitudes of the unit-mass-normalised mode (the
receptance residue), independent of the scaling.  A mode with no motion at the contact (relative amplitude below
1e-9) keeps unit modal mass and its (tiny) psi.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .classify import MOTIONS, RimProjector, classify, region_mass

__all__ = ["contact_amplitudes", "modal_model_dataset", "CONVENTION"]

CONVENTION = (
    "direction 1 = +theta, 2 = +z (back of flange -> field face, outboard), 3 = +r (outward); wheel rotation "
    "vector along -z (direction 1 = travel); n>0 rows are doublets: psi2, psi3 = axial, radial amplitude of the "
    "cosine partner (U cos n th) at theta=0, psi1 = circumferential amplitude of the sine partner (cosine partner "
    "rotated a quarter wavelength in the sense of rotation, -pi/(2n) about +z) = +U_theta; inextensional modes "
    "psi1 = -psi3/n; n=0: psi = (U_th, U_z, U_r); scaled so the largest |psi| = +1, modal_mass = phi^T M phi of "
    "the scaled field (workbench.physics.wheel convention)"
)


def contact_amplitudes(n: int, shape: np.ndarray, node: int) -> np.ndarray:
    """(psi1, psi2, psi3) of a (n_nodes, 3) shape at ``node`` with the sign convention of this module."""
    ur, uz, uth = shape[node]
    # n > 0: sine partner u'(th) = u(th + pi/(2n)) has u'_th(0) = U_th sin(pi/2) = +U_th; n = 0: u_th = U_th
    return np.array([uth, uz, ur])


def modal_model_dataset(solution, material, contact_node: int | None = None, region: str = "rim") -> xr.Dataset:
    """Build the wheel modal model Dataset from a ``modes.ModalSolution``."""
    mesh = solution.mesh
    node = mesh.points["contact"] if contact_node is None else int(contact_node)
    projector = RimProjector(mesh.nodes, region_mass(mesh, material, region))
    line = mesh.lines["web_line"]
    rows = []
    for h in solution.harmonics:
        for i, f in enumerate(h.frequency):
            shape = h.shapes[i]
            c = classify(h.n, shape, projector, line)
            a = contact_amplitudes(h.n, shape, node)
            k = int(np.argmax(np.abs(a)))
            scale_ref = np.max(np.abs(shape))
            if abs(a[k]) > 1e-9 * scale_ref:
                s = 1.0 / a[k]
            else:
                s = 1.0
            rows.append(dict(n=h.n, f=f, psi=a * s, mass=s**2, cls=c))
    rows.sort(key=lambda d: (d["f"], d["n"]))
    labels, seen = [], {}
    for d in rows:
        lab = d["cls"].label
        seen[lab] = seen.get(lab, 0) + 1
        labels.append(lab if seen[lab] == 1 else f"{lab}#{seen[lab]}")
    nm = len(rows)
    ds = xr.Dataset(
        data_vars=dict(
            frequency=("mode", np.array([d["f"] for d in rows]), {"units": "Hz", "long_name": "natural frequency"}),
            damping_ratio=(
                "mode",
                np.full(nm, np.nan),
                {"units": "1", "long_name": "modal damping ratio (not set by the FE)"},
            ),
            modal_mass=(
                "mode",
                np.array([d["mass"] for d in rows]),
                {"units": "kg", "long_name": "modal mass for the psi normalisation"},
            ),
            psi=(
                ("mode", "direction"),
                np.array([d["psi"] for d in rows]).reshape(nm, 3),
                {"units": "1", "long_name": "contact-point mode-shape amplitude", "convention": CONVENTION},
            ),
            energy_share=(
                ("mode", "motion"),
                np.array([d["cls"].shares for d in rows]).reshape(nm, 4),
                {"units": "1", "long_name": "kinetic-energy share of rigid rim-section motions (classify.MOTIONS)"},
            ),
            rigid_fraction=(
                "mode",
                np.array([d["cls"].rigid_fraction for d in rows]),
                {"units": "1", "long_name": "share of the rim kinetic energy in rigid rim-section motion"},
            ),
            ambiguous=(
                "mode",
                np.array([d["cls"].ambiguous for d in rows], dtype=bool),
                {"long_name": "largest share below 2/3, or rim-rotation mode without web nodal circle labelled (n,R)"},
            ),
        ),
        coords=dict(
            mode=("mode", labels),
            direction=(
                "direction",
                np.array([1, 2, 3]),
                {"long_name": "1 = circumferential (+theta), 2 = axial (+z), 3 = radial (+r)"},
            ),
            motion=("motion", list(MOTIONS)),
            n=("mode", np.array([d["n"] for d in rows], dtype=int), {"long_name": "nodal diameters"}),
            family=("mode", [d["cls"].family for d in rows]),
            m=(
                "mode",
                np.array([d["cls"].m for d in rows], dtype=int),
                {"long_name": "nodal circles (axial), -1 otherwise"},
            ),
        ),
        attrs=dict(
            title="wheel modal model from the axisymmetric harmonic FE (workbench.wheelfe)",
            convention=CONVENTION,
            contact_r=float(mesh.nodes[node, 0]),
            contact_z=float(mesh.nodes[node, 1]),
            f_max=float(solution.f_max),
        ),
    )
    return ds


def field_at(n: int, node_amplitude: np.ndarray, theta: float, rotation: float = 0.0) -> np.ndarray:
    """Physical (u_r, u_z, u_th) at angle ``theta`` of the harmonic field with node amplitudes (U_r, U_z, U_th),
    rotated rigidly by ``rotation`` about +z (``u'(theta) = u(theta - rotation)``; the sine partner of this module
    is ``rotation = -pi / (2 n)``).  n = 0: u_th = U_th."""
    ur, uz, uth = node_amplitude
    a = n * (theta - rotation)
    if n == 0:
        return np.array([ur, uz, uth])
    return np.array([ur * np.cos(a), uz * np.cos(a), uth * np.sin(a)])
