"""Volume-preserving squash and stretch for a segment or a prop.

The cel animator's squash and stretch: scale by ``s`` along an axis and by ``1 / sqrt(s)`` across
it, so the volume stays the same (the determinant of the linear part is ``s * (1/sqrt(s))**2 = 1``).
The deformation is one affine map, so it is returned as a (4, 4) matrix: compose it into a
renderer's ``actor.user_matrix`` (``world @ squash``) or apply it to vertices / a trimesh.
"""

from __future__ import annotations

import numpy as np
import trimesh

from kinematics.errors import ShapeError, unknown_name
from kinematics.validate import check_finite, check_shape

__all__ = ["squash_stretch_matrix", "squash_stretch", "segment_squash_matrix"]


def squash_stretch_matrix(s, axis=(0.0, 0.0, 1.0), center=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Affine matrices that stretch by ``s`` along ``axis`` about ``center`` and squash across.

    Parameters
    ----------
    s : float or array_like, shape (...)
        Stretch factors along the axis (> 0; ``s < 1`` squashes). One matrix per value.
    axis : array_like, shape (3,)
        Stretch direction (any non-zero length; normalised here).
    center : array_like, shape (3,)
        The fixed point (e.g. a segment's proximal joint or a ball's contact point), metres.

    Returns
    -------
    ndarray, shape (..., 4, 4)
        ``T(c) @ [A 0; 0 1] @ T(-c)`` with ``A = s a a^T + (I - a a^T) / sqrt(s)``, ``det A = 1``.

    Raises
    ------
    ShapeError
        For a non-positive or non-finite ``s``, a zero axis, or wrong shapes.
    """
    s = check_finite(s, "s")
    if np.any(s <= 0.0):
        bad = s[s <= 0.0].ravel()[0] if s.ndim else s
        raise ShapeError(f"s: stretch factor {float(bad)} must be > 0 (1 keeps the shape)")
    a = check_shape(axis, (3,), "axis")
    c = check_shape(center, (3,), "center")
    if a.ndim != 1 or c.ndim != 1:
        raise ShapeError(f"axis and center must each be one (3,) vector; got {a.shape}, {c.shape}")
    n = float(np.linalg.norm(a))
    if n == 0.0:
        raise ShapeError("axis: (0, 0, 0) has no direction; give a non-zero vector")
    a = a / n
    aa = np.outer(a, a)
    across = 1.0 / np.sqrt(s)
    lin = s[..., None, None] * aa + across[..., None, None] * (np.eye(3) - aa)
    m = np.zeros(s.shape + (4, 4))
    m[..., :3, :3] = lin
    # Fixed point c: x' = A (x - c) + c.
    m[..., :3, 3] = c - lin @ c
    m[..., 3, 3] = 1.0
    return m


def squash_stretch(target, s, axis=(0.0, 0.0, 1.0), center=(0.0, 0.0, 0.0)):
    """Apply squash and stretch to points or to a trimesh.

    Parameters
    ----------
    target : trimesh.Trimesh or array_like, shape (V, 3)
        What to deform (not modified).
    s : float or array_like, shape (F,)
        Stretch factor(s); an (F,) array gives F deformed copies of the points.
    axis, center
        As in :func:`squash_stretch_matrix`.

    Returns
    -------
    trimesh.Trimesh or ndarray, shape (V, 3) or (F, V, 3)
        A deformed copy of the mesh (scalar ``s`` only), or the deformed points.
    """
    m = squash_stretch_matrix(s, axis, center)
    if isinstance(target, trimesh.Trimesh):
        if m.ndim != 2:
            raise ShapeError(f"s: a trimesh takes one stretch factor, got shape {np.shape(s)}")
        out = target.copy()
        out.apply_transform(m)
        return out
    pts = check_shape(target, (3,), "points")
    flat = pts.reshape(-1, 3)
    out = np.einsum("...ij,vj->...vi", m[..., :3, :3], flat) + m[..., None, :3, 3]
    return out.reshape(m.shape[:-2] + pts.shape)


def segment_squash_matrix(segment, s, anchor: str = "start") -> np.ndarray:
    """Squash-and-stretch matrices along a figure segment's own axis, in its joint frame.

    Parameters
    ----------
    segment : Segment
        A figure segment (``start``, ``end`` in its joint frame).
    s : float or array_like, shape (...)
        Stretch factors.
    anchor : {"start", "center", "end"}
        The point that stays fixed: the proximal end (the joint), the middle, or the distal end.

    Returns
    -------
    ndarray, shape (..., 4, 4)
        Joint-frame matrices: a segment mesh's world placement becomes ``world[j] @ m``.
    """
    start = check_shape(segment.start, (3,), f"segment {segment.name!r} start")
    end = check_shape(segment.end, (3,), f"segment {segment.name!r} end")
    anchors = {"start": start, "center": 0.5 * (start + end), "end": end}
    if anchor not in anchors:
        raise unknown_name("anchor", anchor, tuple(anchors), where="segment_squash_matrix")
    axis = end - start
    if not np.any(axis):
        raise ShapeError(f"segment {segment.name!r}: start == end, it has no axis to stretch along")
    return squash_stretch_matrix(s, axis, anchors[anchor])
