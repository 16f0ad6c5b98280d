"""Paths of motion and P-curves in 2-D.

A *P-curve* (Baecker's term) is a point's path through the picture together with its timing: a
curve ``p(t)`` in the plane whose marks at equal steps of time show, by their spacing, how fast
the point moves. :class:`PCurve` is one: positions keyed at times (seconds), interpolated by any
interpolation of :class:`kinematics.curves.Channel` (Catmull-Rom by default), evaluated at all
times at once. Its ``x(t)`` and ``y(t)`` are the curves drawn beside the path.

Examples
--------
>>> import numpy as np
>>> from kinematics.drawing.pcurve import PCurve
>>> pc = PCurve([0.0, 1.0, 2.0], [[0, 0], [10, 5], [20, 0]])
>>> pc(np.array([0.0, 1.0, 2.0])).tolist()
[[0.0, 0.0], [10.0, 5.0], [20.0, 0.0]]
"""

from __future__ import annotations

import numpy as np

from kinematics.curves import Channel
from kinematics.errors import DrawingError, KinetoscopeError

__all__ = ["PCurve", "trail"]


class PCurve:
    """A 2-D path with timing.

    Parameters
    ----------
    times : array_like, shape (K,)
        Strictly increasing key times, seconds (K >= 2).
    points : array_like, shape (K, 2)
        Positions at those times, drawing units.
    interpolation : str
        Any interpolation of :class:`kinematics.curves.Channel` (``catmull_rom``, ``linear``,
        ``bspline``, an easing name...).
    """

    def __init__(self, times, points, interpolation: str = "catmull_rom"):
        t = np.asarray(times, dtype=np.float64).ravel()
        p = np.asarray(points, dtype=np.float64)
        if p.shape != (len(t), 2) or len(t) < 2:
            raise DrawingError(f"P-curve: {len(t)} times and points of shape {p.shape}; need K >= 2 "
                               "times and (K, 2) points")
        try:
            self._channel = Channel.from_arrays(t, p, interpolation=interpolation)
        except KinetoscopeError as exc:
            raise DrawingError(f"P-curve: {exc}") from None
        self.times = t
        self.points = p
        self.interpolation = interpolation

    @property
    def start(self) -> float:
        return float(self.times[0])

    @property
    def end(self) -> float:
        return float(self.times[-1])

    def __call__(self, times) -> np.ndarray:
        """Positions at ``times`` (clamped to the curve's span), shape (..., 2)."""
        t = np.clip(np.asarray(times, dtype=np.float64), self.start, self.end)
        out = np.asarray(self._channel(t.ravel()), dtype=np.float64).reshape(t.shape + (2,))
        return out

    def velocity(self, times) -> np.ndarray:
        """d p / d t at ``times``, shape (..., 2), drawing units per second."""
        t = np.clip(np.asarray(times, dtype=np.float64), self.start, self.end)
        return np.asarray(self._channel.derivative(t.ravel()), dtype=np.float64).reshape(t.shape + (2,))

    def marks(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``n`` marks equally spaced in time over the curve: ``(times (n,), points (n, 2))``."""
        t = np.linspace(self.start, self.end, int(n))
        return t, self(t)

    def xy(self, times) -> tuple[np.ndarray, np.ndarray]:
        """The P-curve's component curves ``x(t)`` and ``y(t)``, each shape (...)."""
        p = self(times)
        return p[..., 0], p[..., 1]


def trail(frames_points: np.ndarray, stride: int = 1) -> np.ndarray:
    """A point's trail of marks from its positions in successive frames.

    Parameters
    ----------
    frames_points : array_like, shape (F, 2)
        The point in each frame (frames are equally spaced in time).
    stride : int
        Keep every ``stride``-th mark.

    Returns
    -------
    ndarray, shape (ceil(F / stride), 2)
    """
    p = np.asarray(frames_points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise DrawingError(f"trail: shape {p.shape} is not (F, 2)")
    return p[:: max(int(stride), 1)]
