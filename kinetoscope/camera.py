"""Camera paths: fixed, orbit, follow a point with spring-damper smoothing, look-at.

Every function returns a :class:`kinetoscope.animation.CameraPath` holding one eye position and one
looked-at point per frame. The follow camera is a critically (or otherwise) damped spring pulled
toward ``target + offset``; it is integrated exactly for a piecewise-constant input (zero-order
hold) and run over all frames at once with :func:`scipy.signal.lfilter`, so it is stable at any
frame rate and has no Python loop over frames. Fields of view (``fov``) are radians.
"""

from __future__ import annotations

import numpy as np

from kinematics import validate
from kinematics.errors import KinetoscopeError, ShapeError

from .animation import CameraPath

__all__ = ["fixed", "orbit", "follow", "look_at", "spring_damper", "frame_points", "DEFAULT_FOV"]

#: Vertical field of view of every camera unless given (radians, as every angle in Python; scene
#: files give it in degrees and the scene converts).
DEFAULT_FOV = float(np.radians(30.0))


_NO = object()


def _camera_args(times=_NO, n_frames=None, up=(0, 0, 1), fov=30.0, **positive):
    """Checked frame times (F,) or count, up vector (3,), field of view and positive scalars."""
    out = {}
    if times is not _NO:
        t = validate.times(times, "camera times", lo=-1e9, hi=1e9)
        if t.ndim != 1 or t.size == 0:
            raise ShapeError(f"camera times: shape {t.shape} is not (F,) with F >= 1")
        out["times"] = t
    if n_frames is not None:
        out["n_frames"] = validate.count(n_frames, "camera n_frames", lo=1)
        validate.check_budget(48.0 * out["n_frames"], f"camera: {out['n_frames']} frames")
    u = validate.points(up, "camera up", ndim=1)
    if not np.linalg.norm(u) > 0:
        raise ShapeError(f"camera up: {u.tolist()} is not a non-zero vector")
    out["up"] = u
    out["fov"] = validate.number(fov, "camera fov", lo=1e-3, hi=179.0)
    for k, v in positive.items():
        out[k] = validate.number(v, f"camera {k}", lo=0.0, hi=validate.MAX_COORDINATE)
    return out


def _points(p, n: int, field: str) -> np.ndarray:
    arr = validate.points(p, f"camera {field}", max_abs=validate.MAX_COORDINATE)
    if arr.shape == (3,):
        return np.broadcast_to(arr, (n, 3)).copy()
    if arr.shape != (n, 3):
        raise KinetoscopeError(f"camera {field}: shape {arr.shape} is not (3,) or ({n}, 3)")
    return arr


def fixed(n_frames: int, position, target, up=(0, 0, 1), fov: float = DEFAULT_FOV) -> CameraPath:
    """A camera that does not move. ``target`` may be (3,) or per frame (F, 3)."""
    a = _camera_args(n_frames=n_frames, up=up, fov=fov)
    n_frames, up, fov = a["n_frames"], a["up"], a["fov"]
    return CameraPath(_points(position, n_frames, "position"), _points(target, n_frames, "target"),
                      np.asarray(up, float), float(fov))


def look_at(n_frames: int, position, target, up=(0, 0, 1), fov: float = DEFAULT_FOV) -> CameraPath:
    """A camera standing at ``position`` and turning to keep ``target`` (F, 3) in the centre."""
    return fixed(n_frames, position, target, up, fov)


def orbit(times, target, radius: float = 4.0, height: float = 1.4, period: float = 10.0,
          start_position=None, up=(0, 0, 1), fov: float = DEFAULT_FOV) -> CameraPath:
    """Circle around ``target`` once per ``period`` seconds at ``radius`` and ``height``.

    Parameters
    ----------
    times : ndarray, shape (F,)
        Seconds.
    target : array_like, shape (3,) or (F, 3)
    start_position : array_like, shape (3,), optional
        Where the orbit starts (its azimuth is used); default: in front-left of the figure.
    """
    a = _camera_args(times, up=up, fov=fov, radius=radius, height=abs(validate.number(height, "camera height")))
    t, up, fov, radius = a["times"], a["up"], a["fov"], a["radius"]
    period = validate.positive(period, "camera period", hi=1e9)
    tgt = _points(target, len(t), "target")
    az0 = -0.6
    if start_position is not None:
        d = np.asarray(start_position, float) - tgt[0]
        az0 = float(np.arctan2(d[1], d[0]))
    az = az0 + 2.0 * np.pi * t / period
    pos = np.stack([tgt[:, 0] + radius * np.cos(az), tgt[:, 1] + radius * np.sin(az),
                    np.full_like(t, height)], axis=-1)
    return CameraPath(pos, tgt, np.asarray(up, float), float(fov))


def spring_damper(goal: np.ndarray, dt: float, stiffness: float = 20.0,
                  damping: float = 1.0) -> np.ndarray:
    """Smooth a per-frame goal path with a mass-spring-damper, ``x'' = k (g - x) - 2ζ√k x'``.

    The continuous system is discretised exactly under a zero-order hold on the goal and run
    through :func:`scipy.signal.lfilter` along the frame axis; the state starts at rest on the
    first goal.

    Parameters
    ----------
    goal : ndarray, shape (F, k)
    dt : float
        Seconds per frame.
    stiffness : float
        k in 1/s² (higher follows more tightly); 0 freezes the camera at the first goal.
    damping : float
        Damping ratio ζ (1 = critical: no overshoot).

    Returns
    -------
    ndarray, shape (F, k)
    """
    g = np.asarray(goal, dtype=float)
    if stiffness <= 0 or len(g) < 2:
        return np.broadcast_to(g[:1], g.shape).copy()
    w = np.sqrt(stiffness)
    a = np.array([[0.0, 1.0], [-stiffness, -2.0 * damping * w]])
    b = np.array([[0.0], [stiffness]])
    c = np.array([[1.0, 0.0]])
    # imported here, not at the top: scipy.signal is slow to import (its array-API docstring
    # processing; measured in bench/RESULTS.md), paid by every `kinetoscope` command otherwise
    from scipy import signal

    num, den = signal.ss2tf(*signal.cont2discrete((a, b, c, np.zeros((1, 1))), dt, "zoh")[:4])
    # run on the offset from the first goal so the rest state is zero
    delta = g - g[0]
    out = signal.lfilter(num[0], den, delta, axis=0)
    return g[0] + out


def follow(times, target, offset=(3.2, -2.4, 0.6), stiffness: float = 20.0,
           damping: float = 1.0, up=(0, 0, 1), fov: float = DEFAULT_FOV) -> CameraPath:
    """Follow a moving point (a joint's path) with a spring-damper smoothed eye and focus.

    Parameters
    ----------
    times : ndarray, shape (F,)
    target : ndarray, shape (F, 3)
        The followed point per frame (e.g. the pelvis).
    offset : array_like, shape (3,)
        Eye position relative to the followed point.
    """
    a = _camera_args(times, up=up, fov=fov, stiffness=stiffness, damping=damping)
    t, up, fov, stiffness, damping = a["times"], a["up"], a["fov"], a["stiffness"], a["damping"]
    offset = validate.points(offset, "camera offset", ndim=1, max_abs=validate.MAX_COORDINATE)
    tgt = _points(target, len(t), "target")
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    if not dt > 0:
        raise ShapeError("camera times: need increasing frame times to follow a target")
    focal = spring_damper(tgt, dt, stiffness, damping)
    return CameraPath(focal + np.asarray(offset, float), focal, np.asarray(up, float), float(fov))


def frame_points(points: np.ndarray, fov: float = DEFAULT_FOV, direction=(0.8, -0.6, 0.25),
                 margin: float = 1.1, aspect: float = 4 / 3, up=(0.0, 0.0, 1.0)) -> tuple[np.ndarray, np.ndarray]:
    """Eye and focal point that fit ``points`` (N, 3) in view (vertical field of view ``fov``,
    radians), looking along ``-direction``.

    The points are expressed in the camera's basis (right, up, toward the eye); the focal point
    is the centre of their extent across the view, and the distance is the smallest at which
    every point lies inside both the vertical field of view and the horizontal one
    (``aspect`` = width / height), scaled by ``margin``.

    Returns
    -------
    position, focal : ndarray, shape (3,)
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    back = np.asarray(direction, float)
    back = back / np.linalg.norm(back)
    right = np.cross(np.asarray(up, float), back)
    if np.linalg.norm(right) < 1e-9:          # looking straight down: any right vector will do
        right = np.cross([0.0, 1.0, 0.0], back)
    right /= np.linalg.norm(right)
    upv = np.cross(back, right)
    x, y, z = pts @ right, pts @ upv, pts @ back
    cx, cy = 0.5 * (x.min() + x.max()), 0.5 * (y.min() + y.max())
    centre_z = 0.5 * (z.min() + z.max())
    tv = np.tan(fov / 2.0)
    th = tv * aspect
    # eye at centre + dist * back: a point is at depth (dist - (z - centre_z)) from the eye
    need = np.maximum(np.abs(x - cx) * margin / th, np.abs(y - cy) * margin / tv) + (z - centre_z)
    dist = float(need.max())
    focal = cx * right + cy * upv + centre_z * back
    return focal + dist * back, focal
