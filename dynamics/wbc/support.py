"""The support polygon of the stance feet, and clipping a desired centre of pressure into it."""

from __future__ import annotations

import numpy as np

__all__ = ["convex_hull", "clip_to_polygon"]


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull of 2-D points (Andrew's monotone chain).

    Parameters
    ----------
    points : ndarray, shape (K, 2)

    Returns
    -------
    ndarray, shape (H, 2)
        Hull vertices, counter-clockwise, no repeat.
    """
    p = np.unique(np.asarray(points, dtype=float), axis=0)
    if len(p) < 3:
        return p

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def half(pts):
        out = []
        for x in pts:
            while len(out) >= 2 and cross(out[-2], out[-1], x) <= 0:
                out.pop()
            out.append(x)
        return out

    lower, upper = half(p), half(p[::-1])
    return np.array(lower[:-1] + upper[:-1])


def clip_to_polygon(x: np.ndarray, hull: np.ndarray, shrink: float = 0.8) -> np.ndarray:
    """``x`` if it lies inside the hull shrunk about its centroid by ``shrink``, else the nearest
    point of that shrunk hull.

    Parameters
    ----------
    x : ndarray, shape (2,)
    hull : ndarray, shape (H, 2)
        Counter-clockwise (from :func:`convex_hull`).
    shrink : float
        Scale about the centroid (a margin inside the feet's edges).

    Returns
    -------
    ndarray, shape (2,)
    """
    if len(hull) == 0:
        return np.asarray(x, float)
    c = hull.mean(axis=0)
    H = c + shrink * (hull - c)
    if len(H) < 3:
        if len(H) == 1:
            return H[0].copy()
        a, b = H[0], H[1]
        t = np.clip(np.dot(x - a, b - a) / max(np.dot(b - a, b - a), 1e-12), 0, 1)
        return a + t * (b - a)
    a, b = H, np.roll(H, -1, axis=0)
    e = b - a
    inside = np.all(e[:, 0] * (x[1] - a[:, 1]) - e[:, 1] * (x[0] - a[:, 0]) >= 0)
    if inside:
        return np.asarray(x, float)
    t = np.clip(np.einsum("ij,ij->i", x - a, e) / np.maximum(np.einsum("ij,ij->i", e, e), 1e-12), 0, 1)
    proj = a + t[:, None] * e
    return proj[np.argmin(np.linalg.norm(proj - x, axis=1))]
