"""Labanotation's directions as vectors, vectors as directions, and moves along the sphere.

The 27 direction symbols are 9 directions (place and the eight horizontal points of the
compass: forward, left forward, left, ... right forward) times 3 levels (low, middle, high). A
limb's direction is the unit vector from its proximal joint towards its extremity in a frame
with +X the performer's front, +Y the performer's left and +Z up (docs/design.md's frame is
Labanotation's). Place high points straight up, place low straight down; "place middle" is the
proximal joint itself and is no direction a straight limb can take, which leaves the 26 classes
of :data:`CLASSES`.

Quantising a vector follows LabanotationSuite: the azimuth falls into 45 degree sectors centred
on the eight points (forward is -22.5..22.5 degrees); the polar angle from the vertical gives the
level in 45 degree bands: below 22.5 place high, below 67.5 high, below 112.5 middle, below 157.5
low, else place low.

>>> import numpy as np
>>> from figures.laban import directions
>>> directions.classify(directions.vector("right_forward", "high"))
('right_forward', 'high')
>>> np.round(directions.vector("left", "low"), 3).tolist()
[0.0, 0.707, -0.707]
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import LimitError
from kinematics.validate import check_finite, check_shape

__all__ = ["DIRECTIONS", "LEVELS", "AZIMUTH", "ELEVATION", "CLASSES", "vector", "vectors", "classify",
           "classify_many", "sphere_path"]

#: The nine directions, place first then counter-clockwise from forward (seen from above).
DIRECTIONS = ("place", "forward", "left_forward", "left", "left_backward", "backward", "right_backward",
              "right", "right_forward")
#: The three levels.
LEVELS = ("low", "middle", "high")
#: Azimuth of each horizontal direction (radians, counter-clockwise from +X, left positive).
AZIMUTH = {d: np.radians(45.0 * k) for k, d in enumerate(DIRECTIONS[1:])}
AZIMUTH = {d: (a if a <= np.pi else a - 2 * np.pi) for d, a in AZIMUTH.items()}
#: Elevation of each level above the horizontal (radians) for the eight horizontal directions.
ELEVATION = {"low": -np.pi / 4, "middle": 0.0, "high": np.pi / 4}
#: The 26 (direction, level) classes a straight limb can take.
CLASSES = tuple((d, lv) for d in DIRECTIONS for lv in LEVELS if not (d == "place" and lv == "middle"))


def vector(direction: str, level: str) -> np.ndarray:
    """Unit vector (3,) of a direction and level (Z up, +X forward, +Y left).

    Raises
    ------
    ValueError (KinetoscopeError)
        For "place middle" (no direction) — names are checked by :mod:`figures.laban.score`.
    """
    if direction == "place":
        if level == "middle":
            raise LimitError("'place middle' is the proximal joint itself: no direction for a limb")
        return np.array([0.0, 0.0, 1.0 if level == "high" else -1.0])
    az, el = AZIMUTH[direction], ELEVATION[level]
    return np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])


def vectors(classes) -> np.ndarray:
    """Unit vectors (N, 3) of a sequence of (direction, level) pairs."""
    return np.array([vector(d, lv) for d, lv in classes]).reshape(-1, 3)


def classify_many(v) -> tuple[np.ndarray, np.ndarray]:
    """Quantise vectors (..., 3) into direction and level indices.

    Parameters
    ----------
    v : array_like, shape (..., 3)
        Limb vectors in the body frame (any length but zero).

    Returns
    -------
    direction : ndarray of int, shape (...)
        Index into :data:`DIRECTIONS`.
    level : ndarray of int, shape (...)
        Index into :data:`LEVELS`.
    """
    v = check_shape(check_finite(v, "limb vectors"), (3,), "limb vectors")
    n = np.linalg.norm(v, axis=-1)
    u = v / np.where(n > 0, n, 1.0)[..., None]
    theta = np.degrees(np.arccos(np.clip(u[..., 2], -1.0, 1.0)))
    phi = np.degrees(np.arctan2(u[..., 1], u[..., 0]))
    sector = np.mod(np.floor((phi + 22.5) / 45.0).astype(int), 8)  # 0 forward, 1 left forward, ...
    band = np.digitize(theta, [22.5, 67.5, 112.5, 157.5])  # 0 place high .. 4 place low
    direction = np.where((band == 0) | (band == 4), 0, sector + 1)
    level = np.choose(band, [2, 2, 1, 0, 0])
    return direction, level


def classify(v) -> tuple[str, str]:
    """The (direction, level) names of one vector (3,)."""
    d, lv = classify_many(np.asarray(v, float).reshape(1, 3))
    return DIRECTIONS[int(d[0])], LEVELS[int(lv[0])]


def sphere_path(a, b, s, via=None) -> np.ndarray:
    """Points along the great circle from unit vector ``a`` to ``b`` at fractions ``s``.

    A limb moving between two directions stays on the sphere around its proximal joint and takes
    the shorter arc, so "backward" to "right backward" passes behind the body, never through the
    front as an interpolation of the azimuth would.

    Parameters
    ----------
    a, b : array_like, shape (3,)
        Unit vectors (normalised here).
    s : array_like, shape (N,)
        Fractions of the way, 0..1 (eased by the caller).
    via : array_like, shape (3,), optional
        For (nearly) opposite ``a`` and ``b``, whose shorter arc is undefined: the direction the
        arc passes through at its middle (default: any perpendicular, +X preferred).

    Returns
    -------
    ndarray, shape (N, 3)
        Unit vectors.
    """
    a = np.asarray(a, float) / np.linalg.norm(a)
    b = np.asarray(b, float) / np.linalg.norm(b)
    s = np.atleast_1d(np.asarray(s, float))
    c = float(np.clip(a @ b, -1.0, 1.0))
    if c < -0.999:
        m = np.array([1.0, 0.0, 0.0]) if via is None else np.asarray(via, float)
        m = m - (m @ a) * a
        if np.linalg.norm(m) < 1e-6:
            m = np.cross(a, [0.0, 1.0, 0.0])
        m /= np.linalg.norm(m)
        first, second = s <= 0.5, s > 0.5
        out = np.empty((len(s), 3))
        out[first] = sphere_path(a, m, 2 * s[first])
        out[second] = sphere_path(m, b, 2 * s[second] - 1)
        return out
    ang = np.arccos(c)
    if ang < 1e-9:
        return np.tile(a, (len(s), 1))
    w0 = np.sin((1 - s) * ang) / np.sin(ang)
    w1 = np.sin(s * ang) / np.sin(ang)
    return w0[:, None] * a + w1[:, None] * b
