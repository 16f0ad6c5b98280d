"""Tape measurements of a MakeHuman body: girths of the waist, thigh and upper arm.

A girth is measured as a tape measure would take it: the skin is cut by a plane across the limb
(or the trunk), the cut segments near the axis are kept, and the length of their convex hull in
the plane is the girth (a tape spans the hollows). Bind (mesh) pose, metres.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import ConvexHull

__all__ = ["GIRTHS", "girth", "girths", "section_axis"]

#: girth name -> (joint, next joint, fraction along the bone, keep radius in m)
GIRTHS = {
    "waist": ("vertebra_2", "vertebra_3", 0.0, 0.25),
    "left_thigh": ("left_thigh", "left_knee", 0.4, 0.12),
    "left_upper_arm": ("left_shoulder", "left_elbow", 0.5, 0.08),
}


def section_axis(body, name: str) -> tuple[np.ndarray, np.ndarray, float]:
    """(point (3,), unit normal (3,), keep radius) of the cut for girth ``name`` (bind pose)."""
    a, b, frac, radius = GIRTHS[name]
    sk = body.skeleton
    w = sk.fk(body.bind_pose)
    pa, pb = w[sk.joint_index(a), :3, 3], w[sk.joint_index(b), :3, 3]
    n = pb - pa
    n /= np.linalg.norm(n)
    if name == "waist":  # a horizontal tape around the trunk
        n = np.array([0.0, 0.0, 1.0])
    return pa + frac * (pb - pa), n, radius


def girth(body, name: str, vertices: np.ndarray | None = None) -> float:
    """Girth ``name`` (one of :data:`GIRTHS`) of the body's skin (or of ``vertices`` (V, 3)), m."""
    point, normal, radius = section_axis(body, name)
    v = body.skin.vertices if vertices is None else vertices
    seg = trimesh.intersections.mesh_plane(trimesh.Trimesh(v, body.skin.faces, process=False),
                                           normal, point)
    pts = seg.reshape(-1, 3)
    pts = pts[np.linalg.norm(pts - point, axis=1) < radius]
    u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    t = np.cross(normal, u)
    xy = np.stack([(pts - point) @ u, (pts - point) @ t], axis=1)
    hull = ConvexHull(xy)
    return float(hull.area)  # in 2-D, ConvexHull.area is the perimeter


def girths(body) -> dict[str, float]:
    """Every girth of :data:`GIRTHS`, metres."""
    return {n: girth(body, n) for n in GIRTHS}
