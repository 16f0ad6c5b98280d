"""Stick and volume figures: one trimesh per joint / segment, built in that joint's own frame.

Every mesh here is built once, in the frame of the joint that carries it, and is moved by that
joint's world transform: a renderer sets ``actor.user_matrix = transforms[joint_index]`` each
frame instead of rebuilding geometry (built once, then moved). :func:`posed` does the
same on the CPU and returns one combined world-space mesh, for export or a still picture.

Representations
---------------
* stick figure -- :func:`stick_lines` (points + index pairs, for line rendering) and
  :func:`stick_meshes` (a ball at every joint and a tube along every bone);
* volume figure -- :func:`volume_meshes` with ``style`` ``"capsule"``, ``"ellipsoid"``,
  ``"spheres"`` (the classic sphere figure: overlapping balls along each segment) or ``"auto"``
  (each segment's own ``shape``), sized by the figure's build through ``Segment.radius`` /
  ``Segment.radii``.

The signed distance of each segment volume (:func:`segment_sdf`) is here too: the skin
(:mod:`figures.skin`) is the smooth union of these volumes.

The figure is duck-typed: anything with ``skeleton`` (``joint_names``, ``joint_index``,
``parents``, ``sites``, ``fk``) and ``segments`` (``name``, ``joint``, ``start``, ``end``,
``radius``, ``radii``, ``shape``) as in ``figures.human`` works.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import trimesh

from kinematics.errors import ShapeError, unknown_name
from kinematics.validate import check_shape

__all__ = [
    "SegmentMesh",
    "segment_arrays",
    "VOLUME_STYLES",
    "SEGMENT_SHAPES",
    "stick_lines",
    "stick_meshes",
    "volume_meshes",
    "posed",
    "posed_vertices",
    "rest_transforms",
    "segment_sdf",
    "capsule_mesh",
    "ellipsoid_mesh",
    "sphere_chain_mesh",
    "TRUNK_JOINTS",
]

#: Valid ``style`` values of :func:`volume_meshes`.
VOLUME_STYLES = ("auto", "capsule", "ellipsoid", "spheres", "smooth")
#: The spine's joints, bottom up, whose pieces the ``"smooth"`` style draws as chest and belly.
_SPAN = (1.1, 1.45)  # how far the chest and the belly reach past their pieces' ends (x half-span)
_FILLER = 0.82  # the spine pieces under them, shrunk
TRUNK_JOINTS = ("vertebra_1", "vertebra_2", "vertebra_3", "vertebra_4", "vertebra_5")
#: Valid ``Segment.shape`` values.
SEGMENT_SHAPES = ("capsule", "ellipsoid", "sphere")


@dataclass(frozen=True)
class SegmentMesh:
    """A mesh in the local frame of one joint.

    Attributes
    ----------
    name : str
        Segment (or, for stick meshes, joint) name.
    joint : str
        Name of the joint whose frame the vertices are expressed in.
    joint_index : int
        Index of that joint in ``skeleton.joint_names``: the mesh's world placement for a pose is
        ``skeleton.fk(pose)[joint_index]`` (use it as ``actor.user_matrix``).
    mesh : trimesh.Trimesh
        The geometry, metres, in the joint frame.
    """

    name: str
    joint: str
    joint_index: int
    mesh: trimesh.Trimesh

    @property
    def vertices(self) -> np.ndarray:
        """(V, 3) vertex positions in the joint frame, metres."""
        return self.mesh.vertices

    @property
    def faces(self) -> np.ndarray:
        """(T, 3) triangle vertex indices."""
        return self.mesh.faces

    def world(self, transform) -> trimesh.Trimesh:
        """A copy of the mesh placed by one (4, 4) joint world transform."""
        t = check_shape(transform, (4, 4), f"transform of {self.name!r}")
        if t.ndim != 2:
            raise ShapeError(f"transform of {self.name!r}: shape {t.shape} is not (4, 4)")
        out = self.mesh.copy()
        out.apply_transform(t)
        return out


# ------------------------------------------------------------------------------------------
# primitive meshes
# ------------------------------------------------------------------------------------------

def _frame_along(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """(4, 4) transform taking +Z at the origin to the direction start->end at their midpoint."""
    axis = end - start
    length = float(np.linalg.norm(axis))
    m = np.eye(4)
    if length > 0.0:
        m[:3, :3] = trimesh.geometry.align_vectors([0.0, 0.0, 1.0], axis / length)[:3, :3]
    m[:3, 3] = 0.5 * (start + end)
    return m


def capsule_mesh(start, end, radius: float, sections: int = 24) -> trimesh.Trimesh:
    """A capsule (cylinder with hemispherical caps) around the segment start -> end.

    Parameters
    ----------
    start, end : array_like, shape (3,)
        Axis endpoints (the centres of the two caps), metres.
    radius : float
        Radius, metres (> 0).
    sections : int, optional
        Facets around the axis.

    Returns
    -------
    trimesh.Trimesh
        Watertight capsule.
    """
    start = check_shape(start, (3,), "capsule start")
    end = check_shape(end, (3,), "capsule end")
    _positive(radius, "capsule radius")
    length = float(np.linalg.norm(end - start))
    if length == 0.0:
        return trimesh.creation.icosphere(subdivisions=3, radius=radius).apply_translation(start)
    mesh = trimesh.creation.capsule(height=length, radius=radius, count=[sections, sections])
    return mesh.apply_transform(_frame_along(start, end))


def ellipsoid_mesh(center, radii, subdivisions: int = 3) -> trimesh.Trimesh:
    """An axis-aligned ellipsoid (semi-axes ``radii`` along the frame's x, y, z).

    Parameters
    ----------
    center : array_like, shape (3,)
        Centre, metres.
    radii : array_like, shape (3,)
        Semi-axes, metres (> 0).
    subdivisions : int, optional
        Icosphere subdivisions (3 gives 642 vertices).
    """
    center = check_shape(center, (3,), "ellipsoid center")
    radii = check_shape(radii, (3,), "ellipsoid radii")
    for k, r in enumerate(radii):
        _positive(r, f"ellipsoid radii[{k}]")
    mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=1.0)
    mesh.vertices = mesh.vertices * radii + center
    return mesh


def sphere_chain_mesh(start, end, radius: float, spacing: float = 0.9,
                      subdivisions: int = 2) -> trimesh.Trimesh:
    """The classic sphere figure's segment: overlapping balls of ``radius`` from start to end.

    Ball centres are evenly spaced with at most ``spacing * radius`` between neighbours, the
    first at ``start`` and the last at ``end``, so the chain's outline is the capsule's.

    Returns
    -------
    trimesh.Trimesh
        The balls concatenated (not merged: a union of closed shells).
    """
    start = check_shape(start, (3,), "sphere chain start")
    end = check_shape(end, (3,), "sphere chain end")
    _positive(radius, "sphere radius")
    length = float(np.linalg.norm(end - start))
    n = max(2, int(np.ceil(length / (spacing * radius))) + 1) if length > 0 else 1
    ball = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    centers = start + np.linspace(0.0, 1.0, n)[:, None] * (end - start)
    nv = len(ball.vertices)
    verts = (ball.vertices[None, :, :] + centers[:, None, :]).reshape(-1, 3)
    faces = (ball.faces[None, :, :] + nv * np.arange(n)[:, None, None]).reshape(-1, 3)
    return trimesh.Trimesh(verts, faces, process=False)


def _positive(value, field: str) -> float:
    v = float(value)
    if not np.isfinite(v) or v <= 0.0:
        raise ShapeError(f"{field}: {value!r} must be a finite positive number (metres)")
    return v


# ------------------------------------------------------------------------------------------
# figure access helpers
# ------------------------------------------------------------------------------------------

def segment_arrays(seg):
    """(start, end, radius, radii, shape) of one figure segment, validated.

    Parameters
    ----------
    seg : figures.anthropometry.Segment
        A segment of a figure.

    Returns
    -------
    start, end : ndarray, shape (3,)
        Its end points in its joint's frame (metres).
    radius : float
        Its radius (metres).
    radii : ndarray, shape (3,)
        The semi-axes of an ``ellipsoid`` segment (metres).
    shape : str
        One of :data:`SEGMENT_SHAPES`.
    """
    start = check_shape(seg.start, (3,), f"segment {seg.name!r} start")
    end = check_shape(seg.end, (3,), f"segment {seg.name!r} end")
    radius = _positive(seg.radius, f"segment {seg.name!r} radius")
    radii = check_shape(seg.radii, (3,), f"segment {seg.name!r} radii")
    shape = str(seg.shape)
    if shape not in SEGMENT_SHAPES:
        raise unknown_name("segment shape", shape, SEGMENT_SHAPES, where=f"segment {seg.name!r}")
    return start, end, radius, radii, shape


def rest_transforms(figure) -> np.ndarray:
    """World transforms of every joint at the skeleton's rest (default) pose, (J, 4, 4)."""
    skel = figure.skeleton
    return np.asarray(skel.fk(np.asarray(skel.defaults, dtype=float)), dtype=float)


def _children(skel) -> list[list[int]]:
    parents = np.asarray(skel.parents)
    kids: list[list[int]] = [[] for _ in range(len(parents))]
    for j, p in enumerate(parents):
        if p >= 0:
            kids[int(p)].append(j)
    return kids


def _end_sites(skel) -> dict[int, list[np.ndarray]]:
    """For every leaf joint, the offset of its farthest site (hand -> fingertip, toe -> toe tip).

    A leaf bone would otherwise end at the joint ball; the farthest site on that joint is where
    the limb ends (head top, finger tip, toe tip).
    """
    kids = _children(skel)
    best: dict[int, tuple[float, np.ndarray]] = {}
    for site in skel.sites.values():
        j = skel.joint_index(site.joint)
        if kids[j]:
            continue
        off = np.asarray(site.offset, dtype=float)
        d = float(np.linalg.norm(off))
        if d > 0.0 and (j not in best or d > best[j][0]):
            best[j] = (d, off)
    return {j: [off] for j, (_, off) in best.items()}


# ------------------------------------------------------------------------------------------
# stick figure
# ------------------------------------------------------------------------------------------

def stick_lines(figure, poses=None, end_sites: bool = True):
    """The stick figure as points and index pairs (for line rendering).

    Points are the joint centres (in ``skeleton.joint_names`` order) followed by the end sites of
    the leaf joints (finger tips, toe tips, head top); every non-root joint is joined to its
    parent and every end site to its joint.

    Parameters
    ----------
    figure : Figure
        The figure (``figures.human.build``).
    poses : array_like, shape (D,) or (F, D), optional
        Poses in ``skeleton.dofs`` order (radians / metres); the rest pose when omitted.
    end_sites : bool, optional
        Append the leaf joints' end sites.

    Returns
    -------
    points : ndarray, shape (P, 3) or (F, P, 3)
        World positions, metres (F axis only for a (F, D) input).
    edges : ndarray, shape (E, 2), int
        Index pairs into ``points``.
    """
    skel = figure.skeleton
    if poses is None:
        poses = np.asarray(skel.defaults, dtype=float)
    poses, _ = skel._poses(poses)  # real, finite, (F, D) or (D,): the skeleton's one pose check
    poses = poses[0] if _ else poses
    single = poses.ndim == 1
    world = np.asarray(skel.fk(np.atleast_2d(poses)), dtype=float)  # (F, J, 4, 4)
    parents = np.asarray(skel.parents)
    edges = [(int(p), j) for j, p in enumerate(parents) if p >= 0]
    pts = [world[..., :3, 3]]
    if end_sites:
        n = world.shape[1]
        for j, offs in sorted(_end_sites(skel).items()):
            for off in offs:
                pts.append((world[:, j, :3, :3] @ off + world[:, j, :3, 3])[:, None, :])
                edges.append((j, n))
                n += 1
    points = np.concatenate(pts, axis=1)
    return (points[0] if single else points), np.asarray(edges, dtype=np.int64).reshape(-1, 2)


def stick_meshes(figure, bone_radius: float | None = None, joint_radius: float | None = None,
                 sections: int = 12) -> dict[str, SegmentMesh]:
    """The stick figure as meshes: per joint, a ball at its centre and tubes to its children.

    A bone from a joint to its child is rigid in the parent joint's frame (the child's offset),
    so each joint's ball and outgoing tubes form one mesh in that joint's frame.

    Parameters
    ----------
    figure : Figure
        The figure.
    bone_radius, joint_radius : float, optional
        Tube and ball radii in metres; default 0.6 % and 1.2 % of the figure's height.
    sections : int, optional
        Facets around each tube.

    Returns
    -------
    dict of str to SegmentMesh
        Keyed by joint name, in ``skeleton.joint_names`` order.
    """
    skel = figure.skeleton
    height = float(getattr(figure, "height", 1.75))
    bone_radius = _positive(bone_radius if bone_radius is not None else 0.006 * height, "bone_radius")
    joint_radius = _positive(joint_radius if joint_radius is not None else 0.012 * height, "joint_radius")
    kids = _children(skel)
    ends = _end_sites(skel)
    world0 = rest_transforms(figure)
    out: dict[str, SegmentMesh] = {}
    ball = trimesh.creation.icosphere(subdivisions=2, radius=joint_radius)
    for j, name in enumerate(skel.joint_names):
        parts = [ball.copy()]
        # Child offsets in this joint's frame, from the rest pose (the offset is constant).
        inv = np.linalg.inv(world0[j])
        targets = [(inv @ world0[c][:, 3])[:3] for c in kids[j]] + ends.get(j, [])
        for tip in targets:
            if np.linalg.norm(tip) > 1e-9:
                tube = trimesh.creation.cylinder(radius=bone_radius, segment=[np.zeros(3), tip],
                                                 sections=sections)
                parts.append(tube)
        mesh = trimesh.util.concatenate(parts)
        out[name] = SegmentMesh(name, name, j, mesh)
    return out


# ------------------------------------------------------------------------------------------
# volume figure
# ------------------------------------------------------------------------------------------

def volume_meshes(figure, style: str = "auto", detail: int = 3) -> dict[str, SegmentMesh]:
    """The volume figure: one mesh per segment, in the frame of the joint that carries it.

    Parameters
    ----------
    figure : Figure
        The figure; its segments' ``radius`` / ``radii`` carry the build.
    style : {"auto", "capsule", "ellipsoid", "spheres", "smooth"}
        ``"capsule"``: start -> end with ``radius``; ``"ellipsoid"``: centred between start and
        end with semi-axes ``radii`` along the joint frame axes; ``"spheres"``: the classic
        sphere figure, overlapping balls of ``radius`` along start -> end; ``"auto"``: each
        segment's own ``shape`` (a ``"sphere"`` segment is one ball of ``radius`` at the middle);
        ``"smooth"``: as ``"auto"``, with the trunk as the classic mannequin's overlapping
        ellipsoids: a chest over the thorax pieces, a belly over the lumbar ones and the pelvis
        (the spine pieces under them as fillers), so the trunk reads as a trunk and not as a
        stack of discs (what the renderer draws).
    detail : int, optional
        Tessellation level (icosphere subdivisions; capsules get ``8 * detail`` sections).

    Returns
    -------
    dict of str to SegmentMesh
        Keyed by segment name. Place one with ``transforms[seg.joint_index]``.

    Raises
    ------
    UnknownNameError
        For an unknown style, or a segment on a joint the skeleton does not have.
    """
    if style not in VOLUME_STYLES:
        raise unknown_name("volume style", style, VOLUME_STYLES, where="volume_meshes(style=...)")
    skel = figure.skeleton
    out: dict[str, SegmentMesh] = {}
    trunk = _trunk_volumes(figure) if style == "smooth" else {}
    for name, seg in figure.segments.items():
        start, end, radius, radii, shape = segment_arrays(seg)
        kind = shape if style in ("auto", "smooth") else style
        if name in trunk:
            mesh = ellipsoid_mesh(trunk[name][0], trunk[name][1], subdivisions=detail + 1)
        elif kind == "capsule":
            mesh = capsule_mesh(start, end, radius, sections=8 * detail)
        elif kind == "ellipsoid":
            mesh = ellipsoid_mesh(0.5 * (start + end), radii, subdivisions=detail)
        elif kind == "spheres":
            mesh = sphere_chain_mesh(start, end, radius, subdivisions=max(1, detail - 1))
        else:  # "sphere"
            mesh = trimesh.creation.icosphere(subdivisions=detail, radius=radius)
            mesh.apply_translation(0.5 * (start + end))
        out[name] = SegmentMesh(name, seg.joint, _joint_index(skel, seg.joint, name), mesh)
    return out


def _trunk_volumes(figure) -> dict:
    """Segment name -> (centre (3,), semi-axes (3,)) in its joint's frame, for the ``"smooth"``
    style's trunk: the classic mannequin's three overlapping ellipsoids. The chest spans the
    thorax pieces and rides on the middle one, the belly spans the lumbar pieces and rides on
    the upper one, the pelvis stays as it is; the other spine pieces shrink to fillers that
    show only where the big ones part as the spine bends. Missing joints: an empty dict."""
    by_joint = {s.joint: s for s in figure.segments.values()}
    if not all(j in by_joint for j in TRUNK_JOINTS):
        return {}
    rest = rest_transforms(figure)
    skel = figure.skeleton

    def span(joints, carrier, reach):
        """Ellipsoid over the pieces on ``joints``, in ``carrier``'s frame."""
        m = rest[skel.joint_index(carrier)]
        inv = np.linalg.inv(m)
        ends = []
        for j in joints:
            w = rest[skel.joint_index(j)]
            seg = by_joint[j]
            for p in (seg.start, seg.end):
                ends.append((inv @ (w @ np.append(np.asarray(p, float), 1.0)))[:3])
        ends = np.array(ends)
        lo, hi = ends[:, 2].min(), ends[:, 2].max()
        xy = np.max([np.asarray(by_joint[j].radii[:2], float) for j in joints], axis=0)
        centre = np.array([ends[:, 0].mean(), 0.0, 0.5 * (lo + hi)])
        return centre, np.array([xy[0], xy[1], 0.5 * (hi - lo) * reach])

    out = {by_joint["vertebra_4"].name: span(("vertebra_3", "vertebra_4", "vertebra_5"), "vertebra_4", _SPAN[0]),
           by_joint["vertebra_2"].name: span(("vertebra_1", "vertebra_2"), "vertebra_2", _SPAN[1])}
    for j in ("vertebra_1", "vertebra_3", "vertebra_5"):
        seg = by_joint[j]
        mid = 0.5 * (np.asarray(seg.start, float) + np.asarray(seg.end, float))
        out[seg.name] = (mid, np.asarray(seg.radii, float) * _FILLER)
    return out


def _joint_index(skel, joint: str, segment: str) -> int:
    if joint not in skel.joint_names:
        raise unknown_name("joint", joint, skel.joint_names, where=f"segment {segment!r}")
    return int(skel.joint_index(joint))


# ------------------------------------------------------------------------------------------
# posing
# ------------------------------------------------------------------------------------------

def _stack(meshes: Mapping[str, SegmentMesh]):
    """Concatenate part meshes: vertices (V, 3), faces (T, 3), joint of each vertex (V,)."""
    if not meshes:
        raise ShapeError("meshes: empty; give at least one SegmentMesh")
    verts, faces, owner = [], [], []
    n = 0
    for part in meshes.values():
        v = np.asarray(part.mesh.vertices, dtype=float)
        verts.append(v)
        faces.append(np.asarray(part.mesh.faces) + n)
        owner.append(np.full(len(v), part.joint_index, dtype=np.int64))
        n += len(v)
    return np.concatenate(verts), np.concatenate(faces), np.concatenate(owner)


def posed_vertices(meshes: Mapping[str, SegmentMesh], transforms) -> tuple[np.ndarray, np.ndarray]:
    """World vertices of all parts for many frames at once.

    Parameters
    ----------
    meshes : mapping of str to SegmentMesh
        From :func:`volume_meshes` or :func:`stick_meshes`.
    transforms : array_like, shape (J, 4, 4) or (F, J, 4, 4)
        Joint world transforms (``skeleton.fk(poses)``).

    Returns
    -------
    vertices : ndarray, shape (V, 3) or (F, V, 3)
        Metres, world frame; parts in the mapping's order.
    faces : ndarray, shape (T, 3)
        Triangles of the combined mesh.
    """
    t = check_shape(transforms, (4, 4), "transforms")
    if t.ndim not in (3, 4):
        raise ShapeError(f"transforms: shape {t.shape} is not (J, 4, 4) or (F, J, 4, 4)")
    verts, faces, owner = _stack(meshes)
    if owner.max() >= t.shape[-3]:
        raise ShapeError(f"transforms: {t.shape[-3]} joints, but a part needs joint {int(owner.max())}")
    per_vertex = np.take(t, owner, axis=-3)  # (..., V, 4, 4)
    out = np.einsum("...vij,vj->...vi", per_vertex[..., :3, :3], verts) + per_vertex[..., :3, 3]
    return out, faces


def posed(meshes: Mapping[str, SegmentMesh], transforms) -> trimesh.Trimesh:
    """One combined world-space mesh of all parts for one pose.

    Parameters
    ----------
    meshes : mapping of str to SegmentMesh
        From :func:`volume_meshes` or :func:`stick_meshes`.
    transforms : array_like, shape (J, 4, 4)
        Joint world transforms for the pose (``figure.skeleton.fk(pose)``).

    Returns
    -------
    trimesh.Trimesh
        The posed figure (parts concatenated, not merged).
    """
    t = check_shape(transforms, (4, 4), "transforms")
    if t.ndim != 3:
        raise ShapeError(f"transforms: shape {t.shape} is not (J, 4, 4); pose one frame at a time")
    verts, faces = posed_vertices(meshes, t)
    return trimesh.Trimesh(verts, faces, process=False)


# ------------------------------------------------------------------------------------------
# signed distance of the segment volumes
# ------------------------------------------------------------------------------------------

def segment_sdf(points, start, end, radius: float, radii, shape: str) -> np.ndarray:
    """Signed distance (negative inside) from points to one segment volume, in its joint frame.

    Parameters
    ----------
    points : array_like, shape (..., 3)
        Query points in the segment's joint frame, metres.
    start, end : array_like, shape (3,)
        Segment axis endpoints.
    radius : float
        Capsule / sphere radius.
    radii : array_like, shape (3,)
        Ellipsoid semi-axes along the frame axes (centred between start and end).
    shape : {"capsule", "ellipsoid", "sphere"}

    Returns
    -------
    ndarray, shape (...)
        Exact for capsules and spheres; for ellipsoids the first-order estimate
        ``k0 (k0 - 1) / k1`` (exact on the surface, a close bound near it).
    """
    p = np.asarray(points, dtype=float)
    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)
    if shape == "capsule":
        ab = end - start
        denom = float(ab @ ab)
        rel = p - start
        u = np.clip(rel @ ab / denom, 0.0, 1.0) if denom > 0 else np.zeros(p.shape[:-1])
        return np.linalg.norm(rel - u[..., None] * ab, axis=-1) - radius
    if shape == "sphere":
        return np.linalg.norm(p - 0.5 * (start + end), axis=-1) - radius
    if shape == "ellipsoid":
        r = np.asarray(radii, dtype=float)
        q = p - 0.5 * (start + end)
        k0 = np.linalg.norm(q / r, axis=-1)
        k1 = np.linalg.norm(q / (r * r), axis=-1)
        # At the centre k0 = k1 = 0; the distance there is -min(r).
        safe = np.where(k1 > 0, k1, 1.0)
        return np.where(k1 > 0, k0 * (k0 - 1.0) / safe, -float(r.min()))
    raise unknown_name("segment shape", shape, SEGMENT_SHAPES, where="segment_sdf")
