"""Closed grid topologies shared by every procedural part of the face.

Every part of the procedural head (skin, eyeballs, eyelids, teeth, tongue, eyebrows) is a grid of
``R`` rows by ``C`` periodic columns closed by one pole vertex at each end: the topology of a UV
sphere, or of a tube swept along a path with its two ends capped. Building all parts from this one
function keeps every part watertight (each edge shared by exactly two triangles) by construction.
"""

from __future__ import annotations

import numpy as np

__all__ = ["capped_grid_faces", "capped_grid_vertex_count"]


def capped_grid_vertex_count(rows: int, cols: int) -> int:
    """Number of vertices of a capped grid: two poles plus ``rows * cols`` ring vertices."""
    return rows * cols + 2


def capped_grid_faces(rows: int, cols: int, offset: int = 0) -> np.ndarray:
    """Triangles of a closed grid: pole, ``rows`` rings of ``cols`` vertices, pole.

    Vertex order: index 0 is the first pole, then ring ``r`` column ``c`` at ``1 + r*cols + c``,
    then the last pole at ``1 + rows*cols``.

    Parameters
    ----------
    rows, cols : int
        Ring count (>= 1) and vertices per ring (>= 3).
    offset : int
        Added to every index (the part's first vertex in a combined mesh).

    Returns
    -------
    (2*cols*rows, 3) int64
        Triangles, consistently oriented (outward when rings run from the first pole to the
        last with columns turning counter-clockwise seen from the first pole's side).
    """
    r = np.arange(rows - 1)[:, None]
    c = np.arange(cols)[None, :]
    cn = (c + 1) % cols
    a = 1 + r * cols + c
    b = 1 + r * cols + cn
    d = 1 + (r + 1) * cols + c
    e = 1 + (r + 1) * cols + cn
    quads1 = np.stack([a, d, e], axis=-1).reshape(-1, 3)
    quads2 = np.stack([a, e, b], axis=-1).reshape(-1, 3)
    c1 = np.arange(cols)
    top = np.stack([np.zeros(cols, dtype=np.int64), 1 + c1, 1 + (c1 + 1) % cols], axis=-1)
    last = 1 + rows * cols
    base = 1 + (rows - 1) * cols
    bottom = np.stack([np.full(cols, last), base + (c1 + 1) % cols, base + c1], axis=-1)
    return np.concatenate([top, quads1, quads2, bottom]).astype(np.int64) + offset
