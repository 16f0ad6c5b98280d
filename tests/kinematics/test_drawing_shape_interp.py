"""3-D shape interpolation between meshes with different vertex and facet counts: two trimesh
primitives, and two conformations of the face (composed here, at test level: kinematics does not
import face or trimesh)."""

import numpy as np
import pytest
import trimesh

from kinematics.drawing.shape_interp import APPEAR, DISAPPEAR, MATCHED, shape_blend
from kinematics.errors import DrawingError


def _area(v, f):
    return 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)


def _check_ends(blend, a, b):
    """Each end reproduces its mesh: every facet covered by the blend's facets that lie in it
    (barycentric coordinates of their corners in [0, 1], in its plane), with the same area."""
    for t, mesh, src in ((0.0, a, blend.source_a), (1.0, b, blend.source_b)):
        v = blend.at(t)
        own = src >= 0
        tri = mesh.vertices[mesh.faces[src[own]]]                       # (n, 3, 3) source facets
        corners = v[blend.faces[own]]                                   # (n, 3, 3) blend facets
        for k in range(3):
            bary = trimesh.triangles.points_to_barycentric(tri, corners[:, k])
            assert bary.min() > -1e-9 and bary.max() < 1 + 1e-9
            back = np.einsum("ni,nij->nj", bary, tri)
            np.testing.assert_allclose(back, corners[:, k], atol=1e-12)  # in the facet's plane
        area = np.bincount(src[own], weights=_area(v, blend.faces[own]), minlength=len(mesh.faces))
        np.testing.assert_allclose(area, mesh.area_faces, rtol=1e-9, atol=1e-15)


def _on_convex_surface(points, mesh):
    """Oracle for a convex mesh: the largest plane distance over its facets is 0 on the surface."""
    n = mesh.face_normals
    d = np.einsum("fi,fi->f", n, mesh.triangles[:, 0])
    return np.max(points @ n.T - d, axis=1)


@pytest.mark.parametrize("make_b", [
    lambda: trimesh.creation.icosphere(subdivisions=2, radius=0.6),
    lambda: trimesh.creation.cylinder(radius=0.5, height=1.2, sections=24),
])
def test_box_to_primitive(make_b):
    a = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    b = make_b()
    assert len(a.faces) != len(b.faces) and len(a.vertices) != len(b.vertices)
    blend = shape_blend(a.vertices, a.faces, b.vertices, b.faces)
    c = blend.counts
    # the box is refined 4 to 1 while it has under a quarter of the primitive's facets
    n_a = 12
    while 4 * n_a < len(b.faces):
        n_a *= 4
    assert c["matched"] + c["disappear"] == n_a             # blend facets lying in the box at t = 0
    assert c["matched"] + c["appear"] == len(b.faces)       # ... and in the primitive at t = 1
    assert c["appear"] + c["disappear"] > 0
    _check_ends(blend, a, b)
    # every vertex starts on the box and ends on the primitive (convex: plane-distance oracle)
    np.testing.assert_allclose(_on_convex_surface(blend.at(0.0), a), 0.0, atol=1e-9)
    np.testing.assert_allclose(_on_convex_surface(blend.at(1.0), b), 0.0, atol=1e-9)
    # in between: a closed-looking shape between the two (no collapse, no explosion)
    mid = blend.at(0.5)
    r = np.linalg.norm(mid, axis=1)
    assert r.min() > 0.3 and r.max() < 0.9
    assert 0.8 * min(a.area, b.area) < _area(mid, blend.faces).sum()
    frames = blend.at(np.linspace(0, 1, 11))
    assert frames.shape == (11, len(blend.start), 3) and np.all(np.isfinite(frames))


def test_other_order_turns_appear_into_disappear():
    a = trimesh.creation.icosphere(subdivisions=1)
    b = trimesh.creation.box()
    blend = shape_blend(a.vertices, a.faces, b.vertices, b.faces, refine=False)
    assert blend.counts["disappear"] == len(a.faces) - len(b.faces) and blend.counts["appear"] == 0
    _check_ends(blend, a, b)
    refined = shape_blend(a.vertices, a.faces, b.vertices, b.faces)   # box: 12 -> 48 facets
    assert refined.counts["matched"] + refined.counts["appear"] == 48
    _check_ends(refined, a, b)
    assert set(np.unique(blend.kind)) <= {MATCHED, DISAPPEAR, APPEAR}


def test_same_mesh_blends_to_itself():
    a = trimesh.creation.icosphere(subdivisions=2)
    blend = shape_blend(a.vertices, a.faces, a.vertices, a.faces)
    assert blend.counts == {"matched": len(a.faces), "disappear": 0, "appear": 0}
    assert len(blend.start) == len(a.vertices)  # corners weld back into the mesh's vertices
    np.testing.assert_allclose(blend.start, blend.end)


def test_two_face_conformations():
    import face.mesh as face_mesh  # composed at test level
    fa = face_mesh.build_face({}, resolution=0.5).to_trimesh(part="skin")
    fb = face_mesh.build_face({"jaw_width": 1.25, "nose_length": 1.2}, resolution=0.6).to_trimesh(part="skin")
    assert len(fa.faces) != len(fb.faces)
    blend = shape_blend(fa.vertices, fa.faces, fb.vertices, fb.faces)
    _check_ends(blend, fa, fb)
    # most facets find a partner: the two heads have the same layout
    assert blend.counts["matched"] > 0.7 * len(fa.faces)
    # half way, every vertex lies between its two ends and the head keeps its size
    mid = blend.at(0.5)
    np.testing.assert_allclose(mid, 0.5 * (blend.start + blend.end))
    ext = np.ptp(mid, axis=0)
    assert np.all(ext > 0.95 * np.minimum(np.ptp(fa.vertices, axis=0), np.ptp(fb.vertices, axis=0)))
    # matched corners move a short way (correspondence found on the same part of the head)
    m = blend.faces[blend.kind == MATCHED].ravel()
    travel = np.linalg.norm(blend.end[m] - blend.start[m], axis=1)
    assert np.median(travel) < 0.01  # metres


def test_bad_meshes():
    a = trimesh.creation.box()
    with pytest.raises(DrawingError, match="vertex"):
        shape_blend(a.vertices, a.faces + 100, a.vertices, a.faces)
    with pytest.raises(DrawingError, match="finite"):
        shape_blend(np.full((4, 3), np.nan), [[0, 1, 2]], a.vertices, a.faces)
