"""Unstructured quadratic quadrilateral mesh of a user polygon (r, z) via gmsh (optional dependency).

For cross-sections that the parametric ``geometry.WheelGeometry`` cannot describe (a digitised drawing of the
actual wheel): ``polygon_mesh(points, ...)`` meshes the closed polygon with gmsh (Frontal-Delaunay for quads,
full recombination, second-order *incomplete* = 8-node serendipity quads, gmsh element type 16, whose node order
-- corners then mid-sides 01, 12, 23, 30 -- is that of ``element.NODE_XI``) and returns a ``mesh.Mesh`` with the
named sets the modal model needs: node set "bore" (nodes on r = bore_radius, clamped), point "contact" (boundary
node nearest to the given contact point), element set "rim" (elements whose centroid lies at r >= rim_radius:
region of the classification energy shares) and line "web_line" (nodes nearest to points sampled along the given
web centre polyline, for the nodal-circle count).  Straight polygon edges only (approximate arcs by points).

``wheel_outline(geometry)`` gives the outline polygon of a parametric wheel (sharp corners; curved web faces are
sampled), used to check the polygon path against the mapped mesher (tests/wheelfe/test_polygon.py).
"""

from __future__ import annotations

import numpy as np

from .mesh import Mesh, orient_elements

__all__ = ["polygon_mesh", "wheel_outline"]


def wheel_outline(geometry, samples: int = 12) -> np.ndarray:
    """Counter-clockwise outline (K, 2) [r, z] of a ``WheelGeometry`` without fillets."""
    g = geometry
    if g.fillet_rim or g.fillet_hub:
        raise ValueError("wheel_outline: fillets are not drawn (use fillet radii 0)")
    R_in, rho, rb = g.rim_inner_radius, g.hub_outer_radius, g.bore_radius
    t = np.linspace(0.0, 1.0, samples + 1)
    r_web = rho + (R_in - rho) * t
    left = np.column_stack([r_web, g.web_face(r_web, -1)])
    right = np.column_stack([r_web, g.web_face(r_web, +1)])
    zf = g.hub_z_back + g.hub_length
    pts = [
        (rb, g.hub_z_back),
        (rho, g.hub_z_back),
        *left[:, :][::1].tolist(),
        (R_in, 0.0),
        (g.radius + g.flange_height, 0.0),
        (g.radius + g.flange_height, g.flange_tip_width),
        (float(g.tread_radius(g.flange_root)), g.flange_root),
        (float(g.tread_radius(g.contact_offset)), g.contact_offset),
        (float(g.tread_radius(g.rim_width)), g.rim_width),
        (R_in, g.rim_width),
        *right[::-1].tolist(),
        (rho, zf),
        (rb, zf),
    ]
    pts = np.array(pts, float)
    # counter-clockwise in (r, z)
    area2 = np.sum(pts[:, 0] * np.roll(pts[:, 1], -1) - np.roll(pts[:, 0], -1) * pts[:, 1])
    return pts if area2 > 0 else pts[::-1]


def polygon_mesh(
    points,
    element_size: float,
    bore_radius: float | None = None,
    contact: tuple[float, float] | None = None,
    rim_radius: float | None = None,
    web_line: np.ndarray | None = None,
    tol: float = 1e-9,
) -> Mesh:
    """Mesh the closed polygon ``points`` (K, 2) [r, z] (module docstring).  Needs ``pip install gmsh``."""
    try:
        import gmsh
    except ImportError as exc:  # pragma: no cover - optional dependency
        raise ImportError("polygon_mesh needs the optional dependency gmsh (pip install gmsh)") from exc
    pts = np.asarray(points, float)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
        raise ValueError("points must be (K >= 3, 2) [r, z]")
    if np.allclose(pts[0], pts[-1]):
        pts = pts[:-1]
    if np.any(pts[:, 0] <= 0):
        raise ValueError("the polygon must lie at r > 0")
    started = gmsh.isInitialized()
    if not started:
        gmsh.initialize(["-noenv"])
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("wheelfe_polygon")
        tags = [gmsh.model.geo.addPoint(float(r), float(z), 0.0, element_size) for r, z in pts]
        lines = [gmsh.model.geo.addLine(tags[i], tags[(i + 1) % len(tags)]) for i in range(len(tags))]
        loop = gmsh.model.geo.addCurveLoop(lines)
        surf = gmsh.model.geo.addPlaneSurface([loop])
        gmsh.model.geo.synchronize()
        gmsh.model.mesh.setRecombine(2, surf)
        gmsh.option.setNumber("Mesh.Algorithm", 8)
        gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 1)
        gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 1)  # all quadrilaterals
        gmsh.option.setNumber("Mesh.ElementOrder", 2)
        gmsh.option.setNumber("Mesh.SecondOrderIncomplete", 1)  # 8-node serendipity
        gmsh.option.setNumber("Mesh.MeshSizeMax", element_size)
        gmsh.model.mesh.generate(2)
        node_tags, coords, _ = gmsh.model.mesh.getNodes()
        etypes, _, enodes = gmsh.model.mesh.getElements(2)
        if 16 not in list(etypes):
            raise RuntimeError("gmsh produced no 8-node quadrilaterals")
        conn = np.asarray(enodes[list(etypes).index(16)], dtype=np.int64).reshape(-1, 8)
        if any(t != 16 for t in etypes):
            raise RuntimeError("gmsh left non-quadrilateral elements in the mesh")
    finally:
        gmsh.model.remove() if gmsh.isInitialized() else None
        if not started:
            gmsh.finalize()
    xyz = np.asarray(coords).reshape(-1, 3)
    index = {int(t): i for i, t in enumerate(node_tags)}
    elements = np.vectorize(index.__getitem__)(conn)
    used = np.unique(elements)
    renum = -np.ones(len(xyz), int)
    renum[used] = np.arange(len(used))
    nodes = xyz[used, :2]
    elements = orient_elements(nodes, renum[elements])
    mesh = Mesh(nodes=nodes, elements=elements, element_block=np.zeros(len(elements), int), block_names=("polygon",))
    rb = float(pts[:, 0].min()) if bore_radius is None else float(bore_radius)
    mesh.node_sets["bore"] = mesh.nodes_at_radius(rb, tol=1e-7)
    # boundary nodes: on an edge used by one element only
    edges = np.concatenate(
        [elements[:, [0, 4, 1]], elements[:, [1, 5, 2]], elements[:, [2, 6, 3]], elements[:, [3, 7, 0]]]
    )
    key = np.sort(edges[:, [0, 2]], axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    boundary = np.unique(edges[cnt[inv.ravel()] == 1])
    mesh.node_sets["boundary"] = boundary
    if contact is not None:
        d = np.linalg.norm(nodes[boundary] - np.asarray(contact, float), axis=1)
        mesh.points["contact"] = int(boundary[np.argmin(d)])
    centroid_r = nodes[elements[:, :4], 0].mean(axis=1)
    mesh.element_sets["rim"] = centroid_r >= (rim_radius if rim_radius is not None else -np.inf)
    if web_line is not None:
        wl = np.asarray(web_line, float)
        seg = np.linalg.norm(np.diff(wl, axis=0), axis=1)
        s = np.concatenate([[0], np.cumsum(seg)])
        ss = np.linspace(0, s[-1], max(2, int(np.ceil(s[-1] / (element_size / 2))) + 1))
        samp = np.column_stack([np.interp(ss, s, wl[:, 0]), np.interp(ss, s, wl[:, 1])])
        near = np.array([int(np.argmin(np.linalg.norm(nodes - p, axis=1))) for p in samp])
        _, first = np.unique(near, return_index=True)
        line = near[np.sort(first)]
        mesh.lines["web_line"] = line
        mesh.lines["radial_line"] = line
    return mesh
