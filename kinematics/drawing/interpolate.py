"""In-betweens of one pair of corresponding strokes: linear, by arc length, and intrinsic.

Every function takes the two key strokes and the fractions ``u`` (shape ``(F,)``, from a law of
motion) and returns all ``F`` in-betweens at once, shape ``(F, N, 2)``; ``u = 0`` gives the first
key and ``u = 1`` the second.

* :func:`linear_pair`: point matching (:func:`~kinematics.drawing.matching.match_points`), then
  ``(1 - u) A + u B`` point by point.
* :func:`arclength_pair`: points correspond by normalised arc length; both strokes are
  resampled at the union of their own vertices' arc-length fractions, so each key keeps every
  one of its vertices (the extra points lie on its segments).
* :func:`intrinsic_pair`: Sederberg, Gao, Wang & Mu (1993), "2-D shape blending: an intrinsic
  solution to the vertex path problem": interpolate the edge lengths, the first edge's angle
  and the turning angles between edges, and rebuild the polyline from an anchor vertex moving on
  a straight line. A closed polygon is closed again by the least change of edge lengths,
  weighted by ``1 / max(|L_A - L_B|, tol)^2`` as the paper does. An open stroke keeps the
  interpolated edge lengths exactly, so a limb turning about one end keeps its length where
  linear interpolation shrinks it (to ``cos 45 deg = 71 %`` half way through a 90 degree turn).
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import DrawingError

from .cel import check_stroke, polyline_lengths
from .matching import match_points

__all__ = ["METHODS", "linear_pair", "arclength_pair", "arclength_correspondence", "correspond", "intrinsic_pair", "edge_lengths",
           "inbetween_pair"]

METHODS: tuple[str, ...] = ("linear", "arclength", "intrinsic")


def _u(u) -> np.ndarray:
    u = np.atleast_1d(np.asarray(u, dtype=np.float64))
    if u.ndim != 1 or not np.all(np.isfinite(u)):
        raise DrawingError(f"in-between fractions u must be a finite (F,) array, got shape {u.shape}")
    return u


def _lerp(a: np.ndarray, b: np.ndarray, u: np.ndarray) -> np.ndarray:
    # written as a + u (b - a) would not give b bit for bit at u = 1; this form gives both keys
    w = u[:, None, None]
    return (1.0 - w) * a[None] + w * b[None]


def linear_pair(a, b, u) -> np.ndarray:
    """Point-matched linear in-betweens, shape (F, max(Na, Nb), 2)."""
    a, b = match_points(a, b)
    return _lerp(a, b, _u(u))


def _resample(p: np.ndarray, s: np.ndarray, at: np.ndarray) -> np.ndarray:
    return np.stack([np.interp(at, s, p[:, 0]), np.interp(at, s, p[:, 1])], axis=1)


def _fractions(p: np.ndarray) -> np.ndarray:
    s = polyline_lengths(p)
    if s[-1] <= 0.0:
        return np.linspace(0.0, 1.0, len(p))
    f = s / s[-1]
    f[-1] = 1.0
    return f


def arclength_pair(a, b, u) -> np.ndarray:
    """In-betweens with points corresponding by normalised arc length, shape (F, K, 2).

    ``K`` is the number of distinct arc-length fractions of both strokes' vertices; each
    stroke's own vertices appear unchanged in its resampling.
    """
    ra, rb = arclength_correspondence(a, b)
    return _lerp(ra, rb, _u(u))


def arclength_correspondence(a, b) -> tuple[np.ndarray, np.ndarray]:
    """Both strokes resampled at the union of their vertices' normalised arc lengths, (K, 2) each."""
    a, b = check_stroke(a, "stroke A"), check_stroke(b, "stroke B")
    fa, fb = _fractions(a), _fractions(b)
    at = np.unique(np.concatenate([fa, fb]))
    # a fraction within round-off of another is one point (keeps the polyline free of zero edges)
    at = at[np.concatenate([[True], np.diff(at) > 1e-12])]
    ra, rb = _resample(a, fa, at), _resample(b, fb, at)
    # the key vertices, bit for bit (np.interp at a knot returns the knot's value, but say so)
    ia = np.searchsorted(at, fa).clip(0, len(at) - 1)
    ib = np.searchsorted(at, fb).clip(0, len(at) - 1)
    ra[ia[np.isclose(at[ia], fa, rtol=0, atol=1e-12)]] = a[np.isclose(at[ia], fa, rtol=0, atol=1e-12)]
    rb[ib[np.isclose(at[ib], fb, rtol=0, atol=1e-12)]] = b[np.isclose(at[ib], fb, rtol=0, atol=1e-12)]
    return ra, rb


def correspond(a, b, method: str = "linear") -> tuple[np.ndarray, np.ndarray]:
    """The corresponding point lists of two strokes for ``method``: point matching for
    ``linear`` and ``intrinsic``, arc-length resampling for ``arclength``; (K, 2) each."""
    if method == "arclength":
        return arclength_correspondence(a, b)
    if method in METHODS:
        return match_points(a, b)
    from kinematics.errors import unknown_name
    raise unknown_name("in-betweening method", method, METHODS)


def edge_lengths(points) -> np.ndarray:
    """Lengths of consecutive edges, shape (..., N - 1)."""
    return np.linalg.norm(np.diff(np.asarray(points, dtype=np.float64), axis=-2), axis=-1)


def _wrap(x):
    return (x + np.pi) % (2.0 * np.pi) - np.pi


def intrinsic_pair(a, b, u, anchor: int = 0, close: bool | None = None, tol: float = 1e-4) -> np.ndarray:
    """Sederberg's intrinsic in-betweens (edge lengths and angles interpolated), shape (F, N, 2).

    Parameters
    ----------
    a, b : array_like, shape (Na, 2), (Nb, 2)
        Key strokes; point matching equalises their point counts first.
    u : array_like, shape (F,)
        Fractions of the way from ``a`` to ``b``.
    anchor : int
        The vertex that moves on a straight line (the paper's first vertex); the others are
        placed from it by the interpolated edges. Choose a limb's fixed end to turn it rigidly.
    close : bool, optional
        Re-close the polygon (least weighted change of edge lengths). Default: when both keys are
        closed (last point equal to the first).
    tol : float
        Relative floor of the closure weights' ``|L_A - L_B|`` (the paper's tolerance), times the
        largest length change.

    Returns
    -------
    ndarray, shape (F, N, 2)
    """
    a, b = match_points(a, b)
    u = _u(u)
    n = len(a)
    anchor = int(anchor) % n
    ea, eb = np.diff(a, axis=0), np.diff(b, axis=0)
    la, lb = np.linalg.norm(ea, axis=1), np.linalg.norm(eb, axis=1)
    # absolute edge angles; a zero-length edge takes its predecessor's (or successor's) direction
    ang_a, ang_b = np.arctan2(ea[:, 1], ea[:, 0]), np.arctan2(eb[:, 1], eb[:, 0])
    ang_a, ang_b = _fill_zero_edges(ang_a, la), _fill_zero_edges(ang_b, lb)
    turn_a, turn_b = _wrap(np.diff(ang_a)), _wrap(np.diff(ang_b))
    w = u[:, None]
    first = ang_a[0] + w * _wrap(ang_b[0] - ang_a[0])                       # (F, 1)
    turns = (1.0 - w) * turn_a + w * turn_b                                 # (F, N - 2)
    ang = np.concatenate([first, first + np.cumsum(turns, axis=1)], axis=1)  # (F, N - 1)
    lengths = (1.0 - w) * la + w * lb                                       # (F, N - 1)
    if close is None:
        close = bool(np.allclose(a[0], a[-1], atol=1e-9 * (1 + np.abs(a).max()))
                     and np.allclose(b[0], b[-1], atol=1e-9 * (1 + np.abs(b).max())))
    c, s = np.cos(ang), np.sin(ang)
    if close and n > 3:
        lengths = _close(lengths, c, s, np.abs(la - lb), tol)
    edges = lengths[..., None] * np.stack([c, s], axis=-1)                  # (F, N - 1, 2)
    pos = np.concatenate([np.zeros((len(u), 1, 2)), np.cumsum(edges, axis=1)], axis=1)
    anchor_pos = (1.0 - w) * a[anchor] + w * b[anchor]                      # (F, 2)
    out = pos - pos[:, anchor:anchor + 1] + anchor_pos[:, None, :]
    # the keys exactly (the rebuilt polyline is within round-off of them; make it bit-exact)
    out[u == 0.0] = a
    out[u == 1.0] = b
    return out


def _fill_zero_edges(ang: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    ok = lengths > 0.0
    if ok.all() or not ok.any():
        return ang
    idx = np.where(ok, np.arange(len(ang)), 0)
    np.maximum.accumulate(idx, out=idx)
    first_ok = int(np.argmax(ok))
    idx[: first_ok] = first_ok
    return ang[idx]


def _close(lengths, c, s, dl, tol):
    """Least change of ``lengths`` (F, E) weighted by 1/S^2 so that sum L (c, s) = 0.

    Lagrange's solution: ``L = L0 - S^2 A^T (A S^2 A^T)^-1 A L0`` with ``A = [c; s]`` per frame.
    """
    S2 = np.maximum(dl, tol * max(float(dl.max()), 1e-12)) ** 2             # (E,)
    A = np.stack([c, s], axis=1)                                            # (F, 2, E)
    M = np.einsum("fie,e,fje->fij", A, S2, A)                               # (F, 2, 2)
    r = np.einsum("fie,fe->fi", A, lengths)                                 # (F, 2) misclosure
    lam = np.linalg.solve(M + 1e-300 * np.eye(2), r[..., None])[..., 0]     # (F, 2)
    return lengths - S2 * np.einsum("fie,fi->fe", A, lam)


def inbetween_pair(a, b, u, method: str = "linear", **kwargs) -> np.ndarray:
    """Dispatch on ``method`` (one of :data:`METHODS`); returns (F, N, 2)."""
    if method == "linear":
        return linear_pair(a, b, u)
    if method == "arclength":
        return arclength_pair(a, b, u)
    if method == "intrinsic":
        return intrinsic_pair(a, b, u, **kwargs)
    from kinematics.errors import unknown_name
    raise unknown_name("in-betweening method", method, METHODS)
