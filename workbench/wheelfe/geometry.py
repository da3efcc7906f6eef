"""Parametric cross-section of a 916 mm freight wheel (wheel type A of the paper) and its mapped mesh.

The paper (Sec. 4.2, Fig. 4) shows the cross-section but prints no drawing, so EVERY dimension below is an
assumption, chosen typical of a 36 inch (914-916 mm) AAR-style freight wheel with a 140 mm (5.5 in) rim; they are
the parameters of the model updating against Table 2 (``update.py``, not part of this first step).

Coordinates: r radial [m] from the axle axis; z axial [m] with z = 0 on the back face of the rim on the flange
side ("back of flange") and +z pointing from the flange side towards the field (outer) face of the rim, i.e.
outboard for a wheel on a wheelset.  The tread is a 1:20 cone, radius decreasing towards +z.

Blocks (all mapped, quadratic serendipity elements, shared nodes on common edges):

* ``rim_*``: columns of the rim between the rim underside (r = R - rim_depth) and the tread line, split at the
  flange throat, at both faces of the web and at the contact point (so that a tread node sits exactly at the
  contact point, ``contact_offset`` from the back of flange);
* ``flange_*``: above the rim columns in [0, flange_root], up to the flange tip (flat tip of width
  ``flange_tip_width`` on the back-face side; the rounded tip and the flange face are approximated by a straight
  face from the tip to the throat);
* ``web``: the plate from the hub to the rim; centreline ``z_c(t) = web_z_hub + (web_z_rim - web_z_hub) t +
  4 web_dish t (1 - t)`` (t = 0 at the hub, 1 at the rim: straight if web_dish = 0, curved otherwise), axial
  thickness varying linearly from ``web_thickness_hub`` to ``web_thickness_rim``;
* ``fillet_rim`` / ``fillet_hub`` (only when the radii are > 0; default 0 = sharp corners): circular-arc fillets
  of the web to the rim underside / hub surface, tangent to both, meshed uniformly in arc angle.  Sharp
  re-entrant corners are stress singularities that limit the eigenvalue convergence rate to ~h^1.1; with fillets
  it is ~h^2.5-3 (tests/wheelfe/test_wheel.py).  With the default dimensions, 15/25 mm fillets improve the (n,R)
  family (RMS vs Table 2 ~1 %) but stiffen the (n,1), (n,2) modes (+4..31 %), so they are left at 0 by default
  pending the model updating (``update.py``).
* ``hub_*``: three columns of the hub, r from the bore to the hub outer radius, split at the web faces.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from .. import paper
from ..errors import ModelError
from .mesh import Block, Mesh, mesh_blocks, ruled_block, segment

__all__ = ["WheelGeometry", "wheel_mesh", "base_divisions", "DEFAULT_ELEMENT_SIZE"]

#: Target element edge length [m] at refine = 1 (quadratic elements; converged to ~0.1 % below 6 kHz, see
#: benchmarks/wheelfe.py and tests/wheelfe/test_convergence.py).
DEFAULT_ELEMENT_SIZE = 0.012


@dataclass(frozen=True)
class WheelGeometry:
    """Dimensions [m] of the wheel cross-section.  All defaults are ASSUMPTIONS (no drawing in the paper)."""

    #: Rolling diameter at the contact point (paper Sec. 4.2: "a 916 mm freight wheel"; taken at the contact point;
    #: read from ``data/paper/wheel.toml``).
    diameter: float = field(default_factory=lambda: paper.get("wheel.diameter"))
    #: Axial width of the rim including the flange, back of flange to field face (assumed AAR 5.5 in = 140 mm).
    rim_width: float = 0.140
    #: Axial distance of the contact point from the back of flange (paper Sec. 4.2: 105 mm; ``data/paper/wheel.toml``).
    contact_offset: float = field(default_factory=lambda: paper.get("wheel.contact_from_back_of_flange"))
    #: Tread conicity (1:20 cone), radius decreases towards the field face.
    tread_taper: float = 1.0 / 20.0
    #: Radial depth of the rim, tread at the contact point to the (flat) rim underside (assumed 55 mm).
    rim_depth: float = 0.055
    #: Flange tip height above the tread at the contact point (assumed 28 mm).
    flange_height: float = 0.028
    #: Axial position of the flange throat (flange-to-tread junction) from the back of flange (assumed 40 mm).
    flange_root: float = 0.040
    #: Axial width of the (flat) flange tip from the back of flange (assumed 18 mm; approximates the rounded tip).
    flange_tip_width: float = 0.018
    #: Axial thickness of the web at the rim underside (assumed 22 mm).
    web_thickness_rim: float = 0.022
    #: Axial thickness of the web at the hub (assumed 30 mm).
    web_thickness_hub: float = 0.030
    #: Axial position of the web centreline at the rim underside (assumed 70 mm, mid-rim).
    web_z_rim: float = 0.070
    #: Axial position of the web centreline at the hub (assumed 80 mm: a 10 mm offset hub-to-rim).
    web_z_hub: float = 0.080
    #: Mid-web bulge of the centreline, +z towards the field side (assumed 0: straight tapered web).
    web_dish: float = 0.0
    #: Axial length of the hub (assumed 180 mm).
    hub_length: float = 0.180
    #: Axial position of the flange-side face of the hub (assumed -10 mm: hub centred on the web at the hub).
    hub_z_back: float = -0.010
    #: Outer radius of the hub (assumed 140 mm).
    hub_outer_radius: float = 0.140
    #: Bore radius (half the 200 mm bore of ``data/paper/wheel.toml``, an assumption; the wheel FE is clamped there).
    bore_radius: float = field(default_factory=lambda: paper.get("wheel.bore_diameter") / 2)
    #: Radius of the circular fillets web-to-rim underside, both faces (0 = sharp corner).
    fillet_rim: float = 0.0
    #: Radius of the circular fillets web-to-hub, both faces (0 = sharp corner).
    fillet_hub: float = 0.0

    def __post_init__(self):
        problems = []
        R = self.radius
        if not 0 < self.bore_radius < self.hub_outer_radius < self.rim_inner_radius < R:
            problems.append("need 0 < bore_radius < hub_outer_radius < rim underside radius < tread radius")
        fr, fh = self.fillet_rim, self.fillet_hub
        if not (fr == 0 or fr >= 5e-4) or not (fh == 0 or fh >= 5e-4):
            problems.append("fillet radii must be 0 (sharp corner) or >= 0.5 mm (no sliver elements)")
        if problems:
            raise ModelError("geometry", "invalid WheelGeometry: " + "; ".join(problems))
        zw1, zw2, zh1, zh2 = _web_ends(self)
        if not 0 < self.flange_root < zw1 < zw2 < self.rim_width:
            problems.append("need 0 < flange_root < web incl. fillets (at rim) < rim_width")
        if zw1 < self.contact_offset < zw2:
            problems.append("the contact point must not lie above the web (incl. fillets): it is a column break")
        if fr + fh >= self.rim_inner_radius - self.hub_outer_radius:
            problems.append("fillets longer than the web")
        if not self.flange_root <= self.contact_offset < self.rim_width:
            problems.append("contact point must lie on the tread: flange_root <= contact_offset < rim_width")
        if abs(self.contact_offset - zw1) < 1e-6 or abs(self.contact_offset - zw2) < 1e-6:
            problems.append("contact point must not coincide with a web face")
        if not 0 < self.flange_tip_width < self.flange_root:
            problems.append("need 0 < flange_tip_width < flange_root")
        if not self.flange_height > 0 or not self.rim_depth > 0:
            problems.append("flange_height and rim_depth must be > 0")
        if not self.hub_z_back < zh1 < zh2 < self.hub_z_back + self.hub_length:
            problems.append("web at the hub must lie inside the hub length")
        if problems:
            raise ModelError("geometry", "invalid WheelGeometry: " + "; ".join(problems))

    @property
    def radius(self) -> float:
        return self.diameter / 2

    @property
    def rim_inner_radius(self) -> float:
        return self.radius - self.rim_depth

    def tread_radius(self, z):
        """Radius of the tread cone (and of its extension under the flange) at axial position z.

        Parameters
        ----------
        z : array_like
            Axial position [m] from the back of the flange.

        Returns
        -------
        numpy.ndarray
            Radius [m].
        """
        return self.radius + (self.contact_offset - np.asarray(z)) * self.tread_taper

    def web_face(self, r, side: int):
        """Axial position of the web face at radius r without fillets.

        Parameters
        ----------
        r : array_like
            Radius [m].
        side : int
            -1: flange side, +1: field side.

        Returns
        -------
        numpy.ndarray
            z [m].
        """
        t = (np.asarray(r) - self.hub_outer_radius) / (self.rim_inner_radius - self.hub_outer_radius)
        return self.web_centre(t) + side * self.web_thickness(t) / 2

    def web_centre(self, t):
        """Axial position of the web centreline at the relative radius ``t`` (0 hub, 1 rim).

        Parameters
        ----------
        t : array_like
            Relative radial position in [0, 1].

        Returns
        -------
        numpy.ndarray
            z [m].
        """
        t = np.asarray(t)
        return self.web_z_hub + (self.web_z_rim - self.web_z_hub) * t + 4 * self.web_dish * t * (1 - t)

    def web_thickness(self, t):
        """Axial web thickness at the relative radius ``t`` (linear taper hub -> rim).

        Parameters
        ----------
        t : array_like
            Relative radial position in [0, 1].

        Returns
        -------
        numpy.ndarray
            Thickness [m].
        """
        t = np.asarray(t)
        return self.web_thickness_hub + (self.web_thickness_rim - self.web_thickness_hub) * t

    def to_dict(self) -> dict:
        """The dimensions as a dict.

        Returns
        -------
        dict
            Field name -> value [m] (tread_taper [1]).
        """
        return asdict(self)

    def replace(self, **kw) -> "WheelGeometry":
        """A validated copy with some dimensions changed (same class: a subclass stays a subclass).

        Parameters
        ----------
        **kw
            Field name -> new value [m].

        Returns
        -------
        WheelGeometry
            The changed copy.
        """
        d = self.to_dict()
        d.update(kw)
        return type(self)(**d)


def _div(length: float, h: float, refine: int = 1, nmin: int = 1) -> int:
    return refine * max(nmin, math.ceil(length / h - 1e-9))


def _web_ends(g: WheelGeometry):
    """Axial extent of the web incl. fillets at the rim underside (zw1, zw2) and at the hub surface (zh1, zh2)."""
    r_hi = g.rim_inner_radius - g.fillet_rim
    r_lo = g.hub_outer_radius + g.fillet_hub
    zw1 = float(g.web_face(r_hi, -1)) - g.fillet_rim
    zw2 = float(g.web_face(r_hi, +1)) + g.fillet_rim
    zh1 = float(g.web_face(r_lo, -1)) - g.fillet_hub
    zh2 = float(g.web_face(r_lo, +1)) + g.fillet_hub
    return zw1, zw2, zh1, zh2


def _breaks(g: WheelGeometry):
    zw1, zw2, zh1, zh2 = _web_ends(g)
    rim = sorted({0.0, g.flange_root, zw1, zw2, g.contact_offset, g.rim_width})
    hub = [g.hub_z_back, zh1, zh2, g.hub_z_back + g.hub_length]
    return rim, hub, (zw1, zw2)


def base_divisions(geometry: WheelGeometry | None = None, element_size: float = DEFAULT_ELEMENT_SIZE) -> dict:
    """Element divisions of every block edge at refine = 1 (``wheel_mesh`` multiplies them by ``refine``).

    Keys: "web_t" (across the web, shared by the rim and hub columns over the web), "rim_r", "flange_r", "web_r",
    "hub_r" and the tuples "rim_cols", "hub_cols" (per column, web column included).  Pass a fixed dict to
    ``wheel_mesh(divisions=...)`` to keep the topology while the dimensions change (model updating: no jumps of
    the discretisation error).
    """
    g = geometry or WheelGeometry()
    h = element_size
    rim, hub, (zw1, zw2) = _breaks(g)
    web_t = _div(max(g.web_thickness_rim, g.web_thickness_hub), h, nmin=2)
    rim_cols = tuple(
        web_t if (abs(za - zw1) < 1e-12 and abs(zb - zw2) < 1e-12) else _div(zb - za, h)
        for za, zb in zip(rim[:-1], rim[1:])
    )
    hub_cols = tuple(web_t if i == 1 else _div(zb - za, h) for i, (za, zb) in enumerate(zip(hub[:-1], hub[1:])))
    return dict(
        web_t=web_t,
        rim_r=_div(float(g.tread_radius(0.0) - g.rim_inner_radius), h, nmin=2),
        flange_r=_div(g.flange_height, h),
        web_r=_div(g.rim_inner_radius - g.hub_outer_radius - g.fillet_rim - g.fillet_hub, h),
        fillet_rim=_div(np.pi / 2 * g.fillet_rim, h, nmin=2) if g.fillet_rim > 0 else 0,
        fillet_hub=_div(np.pi / 2 * g.fillet_hub, h, nmin=2) if g.fillet_hub > 0 else 0,
        hub_r=_div(g.hub_outer_radius - g.bore_radius, h, nmin=2),
        rim_cols=rim_cols,
        hub_cols=hub_cols,
    )


def wheel_mesh(
    geometry: WheelGeometry | None = None,
    refine: int = 1,
    element_size: float = DEFAULT_ELEMENT_SIZE,
    divisions: dict | None = None,
) -> Mesh:
    """Mapped mesh of the wheel cross-section.

    Element divisions are ``refine * max(nmin, ceil(L / element_size))`` per block edge (``base_divisions``; or
    ``refine * divisions[...]`` when a fixed ``divisions`` dict is given), so ``refine = 2`` splits every element of
    ``refine = 1`` into 2 x 2 (nested meshes for the convergence study).

    Named sets of the returned mesh: node_sets "bore" (clamped), "tread"; points "contact"; lines "web_line"
    (web mid-surface from hub to rim underside, ordered by r, used to count nodal circles) and "radial_line" (the
    same continued through the rim above the web up to the tread); element_sets "rim" (rim + flange: region of the
    energy shares), "web", "hub".

    Parameters
    ----------
    geometry : WheelGeometry, optional
        Dimensions [m]; default ``WheelGeometry()``.
    refine : int
        Nested refinement factor.
    element_size : float
        Target element edge length [m] at refine = 1.
    divisions : dict, optional
        Fixed divisions (``base_divisions``) instead of those of ``element_size``.

    Returns
    -------
    Mesh
        The mapped quadratic mesh with the named sets above.
    """
    g = geometry or WheelGeometry()
    if refine < 1 or int(refine) != refine:
        raise ModelError("refine", "must be a positive integer")
    refine = int(refine)
    R_in = g.rim_inner_radius
    base = base_divisions(g, element_size) if divisions is None else dict(divisions)
    breaks, hz, (zw1, zw2) = _breaks(g)
    if len(base["rim_cols"]) != len(breaks) - 1:
        raise ValueError("divisions do not fit this geometry (number of rim columns changed)")
    n_web_t = refine * base["web_t"]
    n_rim_r = refine * base["rim_r"]
    n_fl_r = refine * base["flange_r"]

    # ---- rim columns
    blocks: list[Block] = []
    rim_names, flange_names = [], []
    col_info = []
    for k, (za, zb) in enumerate(zip(breaks[:-1], breaks[1:])):
        is_web = abs(za - zw1) < 1e-12 and abs(zb - zw2) < 1e-12
        ns = n_web_t if is_web else refine * base["rim_cols"][k]
        bottom = segment((R_in, za), (R_in, zb))
        top = segment((float(g.tread_radius(za)), za), (float(g.tread_radius(zb)), zb))
        name = f"rim_{len(rim_names)}"
        blocks.append(ruled_block(name, bottom, top, ns, n_rim_r, along="t"))
        rim_names.append(name)
        col_info.append((name, za, zb, ns))
        if zb <= g.flange_root + 1e-12:
            r_tip = g.radius + g.flange_height
            ta, tb = za / g.flange_root * g.flange_tip_width, zb / g.flange_root * g.flange_tip_width
            fb = segment((float(g.tread_radius(za)), za), (float(g.tread_radius(zb)), zb))
            ft = segment((r_tip, ta), (r_tip, tb))
            fname = f"flange_{len(flange_names)}"
            blocks.append(ruled_block(fname, fb, ft, ns, n_fl_r, along="t"))
            flange_names.append(fname)

    # ---- web: s across the thickness (s = 0 at the flange-side face), t from the hub side to the rim side;
    # straight part between the fillets, fillet blocks with circular-arc faces (uniform in arc angle), tangent to
    # the web face and to the rim underside / hub surface
    n_web_r = refine * base["web_r"]
    r_lo = g.hub_outer_radius + g.fillet_hub
    r_hi = R_in - g.fillet_rim

    def face(sign):
        def curve(t):
            r = r_lo + (r_hi - r_lo) * t
            return r, g.web_face(r, sign)

        return curve

    web_names = ["web"]
    blocks.append(ruled_block("web", face(-1), face(+1), n_web_t, n_web_r, along="s"))
    if g.fillet_rim > 0:
        Rf = g.fillet_rim
        nf = base.get("fillet_rim") or _div(np.pi / 2 * Rf, element_size, nmin=2)

        def rim_fillet(sign):
            def curve(t):
                phi = np.asarray(t) * np.pi / 2
                r = r_hi + Rf * np.sin(phi)
                return r, g.web_face(r_hi, sign) + sign * Rf * (1 - np.cos(phi))

            return curve

        blocks.append(ruled_block("fillet_rim", rim_fillet(-1), rim_fillet(+1), n_web_t, refine * nf, along="s"))
        web_names.append("fillet_rim")
    if g.fillet_hub > 0:
        Rh = g.fillet_hub
        nh = base.get("fillet_hub") or _div(np.pi / 2 * Rh, element_size, nmin=2)

        def hub_fillet(sign):
            def curve(t):
                psi = (1 - np.asarray(t)) * np.pi / 2
                r = g.hub_outer_radius + Rh * (1 - np.sin(psi))
                return r, g.web_face(r_lo, sign) + sign * Rh * (1 - np.cos(psi))

            return curve

        blocks.append(ruled_block("fillet_hub", hub_fillet(-1), hub_fillet(+1), n_web_t, refine * nh, along="s"))
        web_names.append("fillet_hub")

    # ---- hub columns: s along z, t from the bore (0) to the hub outer radius (1)
    n_hub_r = refine * base["hub_r"]
    hub_names = []
    for i, (za, zb) in enumerate(zip(hz[:-1], hz[1:])):
        ns = n_web_t if i == 1 else refine * base["hub_cols"][i]
        bottom = segment((g.bore_radius, za), (g.bore_radius, zb))
        top = segment((g.hub_outer_radius, za), (g.hub_outer_radius, zb))
        name = f"hub_{i}"
        blocks.append(ruled_block(name, bottom, top, ns, n_hub_r, along="t"))
        hub_names.append(name)

    mesh = mesh_blocks(blocks)

    # ---- named sets
    mesh.node_sets["bore"] = mesh.nodes_at_radius(g.bore_radius)
    tread = []
    for name, za, zb, _ in col_info:
        if za >= g.flange_root - 1e-12:
            tread.append(mesh.grids[name][:, -1])
    tread = np.unique(np.concatenate(tread))
    tread = tread[np.argsort(mesh.nodes[tread, 1])]
    mesh.node_sets["tread"] = tread
    target = np.array([g.radius, g.contact_offset])
    mesh.points["contact"] = int(tread[np.argmin(np.linalg.norm(mesh.nodes[tread] - target, axis=1))])

    web_line = np.concatenate([mesh.grids[nm][mesh.grids[nm].shape[0] // 2, :] for nm in web_names])
    rim_col = next(name for name, za, zb, _ in col_info if za <= g.web_z_rim <= zb)
    rg = mesh.grids[rim_col]
    zs = mesh.nodes[rg[rg[:, 0] >= 0, 0], 1]
    rows = np.nonzero(rg[:, 0] >= 0)[0]
    i_mid = rows[np.argmin(np.abs(zs - g.web_z_rim))]
    rim_line = rg[i_mid, :]
    line = np.concatenate([web_line[web_line >= 0], rim_line[rim_line >= 0]])
    _, first = np.unique(line, return_index=True)
    line = line[np.sort(first)]
    mesh.lines["radial_line"] = line[np.argsort(mesh.nodes[line, 0], kind="stable")]
    wl = np.unique(web_line[web_line >= 0])
    mesh.lines["web_line"] = wl[np.argsort(mesh.nodes[wl, 0], kind="stable")]

    mesh.element_sets["rim"] = mesh.block_mask(*rim_names, *flange_names)
    mesh.element_sets["web"] = mesh.block_mask(*web_names)
    mesh.element_sets["hub"] = mesh.block_mask(*hub_names)
    mesh.divisions = base
    return mesh
