"""Tape measurements of a MakeHuman body: girths of the waist, thigh and upper arm; the trunk's
natural waist, hip and chest; the shoulder breadth.

A girth is measured as a tape measure would take it: the skin is cut by a plane across the limb
(or the trunk), the cut segments near the axis are kept, and the length of their convex hull in
the plane is the girth (a tape spans the hollows). Bind (mesh) pose, metres.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import ConvexHull

__all__ = ["GIRTHS", "girth", "girths", "section_axis", "trunk_profile", "trunk_girths",
           "shoulder_breadth"]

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


# the arms hang beside the trunk in the mesh's A-pose: trunk cuts leave out the arm's skin
_ARM_WORDS = ("shoulder", "elbow", "wrist", "hand", "thumb", "index", "middle", "ring", "little")


def trunk_profile(body, n: int = 48) -> tuple[np.ndarray, np.ndarray]:
    """Horizontal trunk girths from below the hip joints to the shoulders (bind pose).

    The skin without the arms (faces whose vertices' dominant joint is an arm or hand joint are
    left out) is cut by ``n`` horizontal planes from 8 % of the stature below the thigh joints
    up to the shoulder joints; each cut's convex-hull perimeter within 0.3 m of the body axis.

    Returns
    -------
    z : ndarray (n,)
        Heights of the cuts, m.
    girth : ndarray (n,)
        Girths, m.
    """
    sk = body.skeleton
    w = sk.fk(body.bind_pose)
    names = sk.joint_names
    arm = np.array([any(k in names[d] for k in _ARM_WORDS) for d in range(len(names))])
    keep = ~arm[body.skin.joints[:, 0]]
    f = body.skin.faces
    mesh = trimesh.Trimesh(body.skin.vertices, f[keep[f].all(axis=1)], process=False)
    z0 = w[sk.joint_index("left_thigh"), 2, 3] - 0.08 * body.stature
    z1 = w[sk.joint_index("left_shoulder"), 2, 3]
    axis = w[sk.joint_index("pelvis"), :2, 3]
    zs = np.linspace(z0, z1, n)
    out = np.empty(n)
    for k, z in enumerate(zs):
        pts = trimesh.intersections.mesh_plane(mesh, [0.0, 0.0, 1.0], [0.0, 0.0, z]).reshape(-1, 3)[:, :2]
        pts = pts[np.linalg.norm(pts - axis, axis=1) < 0.3]
        out[k] = ConvexHull(pts).area if len(pts) >= 3 else 0.0
    return zs, out


def trunk_girths(body) -> dict[str, float]:
    """The trunk's tape girths (m): ``waist`` (the narrowest cut between the hip joints and the
    shoulders), ``hip`` (the widest below it), ``chest`` (the widest above it, up to 3 % of the
    stature below the shoulder joints, under the armpits); and the heights ``waist_z``."""
    zs, g = trunk_profile(body)
    zt = body.skeleton.fk(body.bind_pose)[body.skeleton.joint_index("left_thigh"), 2, 3]
    top = zs[-1] - 0.03 * body.stature
    mid = (zs > zt) & (zs < top)
    k = np.flatnonzero(mid)[np.argmin(g[mid])]
    return {"waist": float(g[k]), "hip": float(g[:k].max()),
            "chest": float(g[k:][zs[k:] <= top].max()), "waist_z": float(zs[k])}


def shoulder_breadth(body) -> float:
    """Distance between the two shoulder joints (biacromial breadth), m (bind pose)."""
    sk = body.skeleton
    w = sk.fk(body.bind_pose)
    return float(np.linalg.norm(w[sk.joint_index("left_shoulder"), :3, 3]
                                - w[sk.joint_index("right_shoulder"), :3, 3]))
