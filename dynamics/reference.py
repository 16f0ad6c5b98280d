"""Keyframed motion as a reference for physics: a Clip, an ``(F, D)`` array or a dict, resampled to
the simulation timestep.

Accepted inputs (:func:`sample_reference`):

* an object with ``sample(fps)`` (``kinematics.clip.Clip``): sampled directly at ``1 / timestep``
  (the clip's own curves, no second interpolation). If it names its DOFs (``.dofs``), they are
  checked against the figure's.
* an ``(F, D)`` array over the figure's DOFs with ``fps`` or ``times``;
* a mapping ``{dof name: (F,) values}`` with ``fps`` or ``times`` (DOFs not given stay at the
  skeleton defaults).

Arrays and mappings are resampled with a C2 cubic spline (``scipy.interpolate.CubicSpline``), so
inverse dynamics sees continuous accelerations.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from scipy.interpolate import CubicSpline

from kinematics.errors import KeyframeError, LimitError, ShapeError, unknown_name

__all__ = ["sample_reference"]


def _times(n: int, fps, times) -> np.ndarray:
    if times is not None:
        t = np.asarray(times, dtype=float)
        if t.shape != (n,):
            raise ShapeError(f"times: shape {t.shape} does not match the {n} frames given")
        if not np.all(np.isfinite(t)):
            raise KeyframeError("times: all times must be finite")
        if n > 1 and np.any(np.diff(t) <= 0):
            k = int(np.flatnonzero(np.diff(t) <= 0)[0])
            raise KeyframeError(f"times: not strictly increasing at index {k + 1} ({t[k]} then {t[k + 1]})")
        return t
    if fps is None:
        raise KeyframeError("a pose array needs fps= or times= to place its frames in time")
    fps = float(fps)
    if not np.isfinite(fps) or fps <= 0:
        raise LimitError(f"fps: {fps!r} is not a positive frame rate")
    return np.arange(n) / fps


def sample_reference(fm, reference, *, timestep: float | None = None, fps=None, times=None,
                     duration: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Resample a keyframed motion onto the simulation's time grid.

    Parameters
    ----------
    fm : FigureModel
        The compiled figure (its ``dofs`` and ``model.opt.timestep``).
    reference : Clip, array_like (F, D) or mapping
        The keyframed motion (see the module notes).
    timestep : float, optional
        Grid spacing in seconds; default the model's timestep.
    fps, times : optional
        Frame rate (Hz) or frame times (s, (F,)) of an array / mapping input.
    duration : float, optional
        Seconds to keep from the start (default: the whole motion).

    Returns
    -------
    times : ndarray, shape (N,)
        ``k * timestep`` from the first frame's time.
    poses : ndarray, shape (N, D)
        Reference poses over ``fm.dofs``.

    Raises
    ------
    UnknownNameError
        A DOF the figure does not have.
    ShapeError, KeyframeError, LimitError
        Bad shapes, non-finite values, unsorted times, a zero or negative timestep / fps.
    """
    h = float(fm.model.opt.timestep if timestep is None else timestep)
    if not np.isfinite(h) or h <= 0:
        raise LimitError(f"timestep: {h!r} s is not a positive finite number of seconds")
    D = len(fm.dofs)
    if hasattr(reference, "sample") and callable(reference.sample):
        sk = getattr(reference, "skeleton", None)
        names = getattr(sk, "dofs", None) if sk is not None else getattr(reference, "dofs", None)
        if names is not None and not isinstance(names, (str, bytes)):
            for n in names:  # a clip of another skeleton: its DOFs must be the figure's, in order
                if n not in fm.dofs:
                    raise unknown_name("DOF", n, fm.dofs, "clip")
            if tuple(names) != tuple(fm.dofs):
                raise ShapeError(f"clip: its skeleton's {len(names)} DOFs are not the figure's {len(fm.dofs)} "
                                 "DOFs in the same order; build the clip on figure.skeleton")
        poses = np.asarray(reference.sample(1.0 / h), dtype=float)
        if poses.ndim != 2 or poses.shape[1] != D:
            raise ShapeError(f"clip.sample: shape {poses.shape} is not (F, {D}) over the figure's DOFs")
        t = np.arange(len(poses)) * h
    else:
        if isinstance(reference, Mapping):
            cols = {}
            n = None
            for name, vals in reference.items():
                if name not in fm.dofs:
                    raise unknown_name("DOF", name, fm.dofs, "reference")
                v = np.asarray(vals, dtype=float).reshape(-1)
                if n is not None and len(v) != n:
                    raise ShapeError(f"reference[{name!r}]: {len(v)} frames, expected {n} like the others")
                n = len(v)
                cols[fm.dofs.index(name)] = v
            if not cols:
                raise KeyframeError("reference: an empty mapping keys no DOF")
            raw = np.tile(np.asarray(fm.skeleton.defaults, dtype=float), (n, 1))
            for i, v in cols.items():
                raw[:, i] = v
        else:
            raw = np.asarray(reference, dtype=float)
            if raw.ndim == 1:
                raw = raw[None]
            if raw.ndim != 2 or raw.shape[1] != D:
                raise ShapeError(f"reference: shape {raw.shape} is not (F, {D}) over the figure's DOFs")
        if not np.all(np.isfinite(raw)):
            f, d = np.argwhere(~np.isfinite(raw))[0]
            raise ShapeError(f"reference: non-finite value at frame {f}, DOF {fm.dofs[d]!r}")
        src_t = _times(len(raw), fps, times)
        span = src_t[-1] - src_t[0]
        n_out = int(np.floor(span / h + 1e-9)) + 1
        t = src_t[0] + np.arange(n_out) * h
        poses = raw[[0] * n_out] if len(raw) == 1 else CubicSpline(src_t, raw, axis=0)(t)
    if not np.all(np.isfinite(poses)):
        f, d = np.argwhere(~np.isfinite(poses))[0]
        raise ShapeError(f"reference: non-finite value at frame {f}, DOF {fm.dofs[d]!r}")
    if duration is not None:
        if not np.isfinite(duration) or duration <= 0:
            raise LimitError(f"duration: {duration!r} s must be positive")
        keep = int(np.floor(duration / h + 1e-9)) + 1
        t, poses = t[:keep], poses[:keep]
    return t - t[0], poses
