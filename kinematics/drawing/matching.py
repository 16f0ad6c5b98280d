"""Stroke matching and point matching: making two cels correspond stroke for stroke and point
for point, so that in-betweens are the interpolation of corresponding points.

Stroke matching (cels with ``N1 > N2`` strokes; if ``N2 > N1`` the cels are interchanged): the
cel with fewer strokes receives ``N1 - N2`` more by breaking its strokes: the first
``N1 mod N2`` strokes are broken into ``(N1 div N2) + 1`` strokes, the others into ``N1 div N2``.

Point matching (strokes with ``NP1 > NP2`` points; interchanged otherwise): with
``RT = (NP1 - 1) div (NP2 - 1)`` and ``RS = (NP1 - 1) mod (NP2 - 1)``, ``RT`` points are added
to each of the first ``RS`` segments of the second stroke and ``RT - 1`` to each of the others,
equally spaced along the segment. Both strokes then have ``NP1`` points.

Examples
--------
>>> from kinematics.drawing.matching import stroke_break_counts, point_insert_counts
>>> stroke_break_counts(4, 2).tolist()        # each of the 2 strokes broken into 2
[2, 2]
>>> point_insert_counts(12, 5).tolist()       # 2, 2, 2 on the first three segments, 1 on the last
[2, 2, 2, 1]
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import DrawingError

from .cel import Cel, check_stroke, polyline_lengths

__all__ = ["stroke_break_counts", "break_stroke", "match_strokes", "point_insert_counts",
           "insert_points", "match_points", "match_cels"]


def stroke_break_counts(n1: int, n2: int) -> np.ndarray:
    """Into how many strokes each stroke of the cel with fewer strokes is broken.

    Parameters
    ----------
    n1, n2 : int
        Stroke counts of the two cels (either order), both >= 1.

    Returns
    -------
    ndarray of int, shape (min(n1, n2),)
        Pieces per stroke of the smaller cel, in its stroke order; they sum to ``max(n1, n2)``.
    """
    n1, n2 = int(n1), int(n2)
    if n1 < 1 or n2 < 1:
        raise DrawingError(f"stroke counts {n1}, {n2}: each cel needs at least one stroke")
    big, small = max(n1, n2), min(n1, n2)
    counts = np.full(small, big // small, dtype=np.int64)
    counts[: big % small] += 1
    return counts


def break_stroke(points, k: int) -> list[np.ndarray]:
    """Break a polyline into ``k`` consecutive strokes of equal arc length.

    Each piece keeps the original points that fall inside it; a break point is inserted where a
    piece ends (shared by the next piece), unless it lands on an existing point.

    Parameters
    ----------
    points : array_like, shape (N, 2)
    k : int
        Number of pieces, >= 1.

    Returns
    -------
    list of ndarray, each (M_i, 2), M_i >= 2
    """
    p = check_stroke(points)
    k = int(k)
    if k < 1:
        raise DrawingError(f"cannot break a stroke into {k} pieces; need at least 1")
    if k == 1:
        return [np.array(p)]
    s = polyline_lengths(p)
    total = s[-1]
    if total <= 0.0:  # a stroke collapsed to one place: split by index instead of by length
        s = np.arange(len(p), dtype=np.float64)
        total = s[-1]
    cuts = total * np.arange(1, k) / k
    # the break points, by linear interpolation of the polyline at arc lengths ``cuts``
    cut_pts = np.stack([np.interp(cuts, s, p[:, 0]), np.interp(cuts, s, p[:, 1])], axis=1)
    tol = 1e-12 * max(total, 1.0)
    bounds = np.concatenate([[0.0], cuts, [total]])
    bpts = np.concatenate([p[:1], cut_pts, p[-1:]])
    pieces = []
    for i in range(k):  # k is the (small) number of pieces, not a number of points
        a, b = bounds[i], bounds[i + 1]
        inner = p[(s > a + tol) & (s < b - tol)]
        pieces.append(np.concatenate([bpts[i:i + 1], inner, bpts[i + 1:i + 2]]))
    return pieces


def match_strokes(cel1: Cel, cel2: Cel) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Give two cels the same number of strokes by breaking the strokes of the one with fewer.

    Returns
    -------
    strokes1, strokes2 : list of ndarray
        The same length; ``strokes1[i]`` corresponds to ``strokes2[i]``. The cel with more
        strokes is returned unchanged; each stroke of the other is replaced in place by its
        pieces (:func:`stroke_break_counts` says how many).
    """
    a, b = list(cel1.arrays), list(cel2.arrays)
    if len(a) == len(b):
        return [np.array(x) for x in a], [np.array(x) for x in b]
    swap = len(b) > len(a)
    big, small = (b, a) if swap else (a, b)
    counts = stroke_break_counts(len(big), len(small))
    broken = [piece for stroke, k in zip(small, counts) for piece in break_stroke(stroke, k)]
    big = [np.array(x) for x in big]
    return (broken, big) if swap else (big, broken)


def point_insert_counts(np1: int, np2: int) -> np.ndarray:
    """How many points are added to each segment of the stroke with fewer points.

    Parameters
    ----------
    np1, np2 : int
        Point counts of the two strokes (either order), both >= 2.

    Returns
    -------
    ndarray of int, shape (min(np1, np2) - 1,)
        Points to add to each segment of the shorter stroke, in order: ``RT`` on the first
        ``RS`` segments, ``RT - 1`` on the others; the total is ``|np1 - np2|``.
    """
    np1, np2 = int(np1), int(np2)
    if np1 < 2 or np2 < 2:
        raise DrawingError(f"point counts {np1}, {np2}: a stroke needs at least 2 points")
    big, small = max(np1, np2), min(np1, np2)
    rt, rs = divmod(big - 1, small - 1)
    counts = np.full(small - 1, rt - 1, dtype=np.int64)
    counts[:rs] = rt
    return counts


def insert_points(points, counts) -> np.ndarray:
    """Add ``counts[i]`` equally spaced points inside segment ``i`` of a polyline.

    Parameters
    ----------
    points : array_like, shape (N, 2)
    counts : array_like of int, shape (N - 1,)

    Returns
    -------
    ndarray, shape (N + sum(counts), 2)
        The original points are kept exactly.
    """
    p = check_stroke(points)
    counts = np.asarray(counts, dtype=np.int64)
    if counts.shape != (len(p) - 1,) or np.any(counts < 0):
        raise DrawingError(f"insert counts {counts.tolist()} must be {len(p) - 1} non-negative integers")
    per_seg = counts + 1  # sub-steps per segment
    seg = np.repeat(np.arange(len(p) - 1), per_seg)
    # position of each output point (but the last) inside its segment: 0, 1/(c+1), ..., c/(c+1)
    start = np.repeat(np.cumsum(per_seg) - per_seg, per_seg)
    frac = (np.arange(per_seg.sum()) - start) / per_seg[seg]
    out = p[seg] + frac[:, None] * (p[seg + 1] - p[seg])
    out[frac == 0.0] = p[seg[frac == 0.0]]  # the original points, bit for bit
    return np.concatenate([out, p[-1:]])


def match_points(points1, points2) -> tuple[np.ndarray, np.ndarray]:
    """Give two strokes the same number of points by inserting points into the one with fewer.

    Returns
    -------
    p1, p2 : ndarray, shape (max(N1, N2), 2)
    """
    a, b = check_stroke(points1, "stroke 1"), check_stroke(points2, "stroke 2")
    if len(a) == len(b):
        return np.array(a), np.array(b)
    if len(a) > len(b):
        return np.array(a), insert_points(b, point_insert_counts(len(a), len(b)))
    return insert_points(a, point_insert_counts(len(a), len(b))), np.array(b)


def match_cels(cel1: Cel, cel2: Cel) -> list[tuple[np.ndarray, np.ndarray]]:
    """Stroke matching, then point matching of each pair of strokes.

    Returns
    -------
    list of (ndarray, ndarray)
        Corresponding strokes ``(A_i, B_i)``, each pair with the same ``(N_i, 2)`` shape.
    """
    s1, s2 = match_strokes(cel1, cel2)
    return [match_points(a, b) for a, b in zip(s1, s2)]
