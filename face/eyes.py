"""Eyes: gaze at a 3-D point (with vergence and limits), blinks, winks and automatic blinking.

The eyeballs, pupils and lids themselves are procedural (Parke's operation 1, in
:mod:`face.rig`); this module computes the parameters that drive them.
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import LimitError
from kinematics.validate import check_shape

__all__ = ["gaze_angles", "blink_curve", "auto_blinks", "BLINK_INTERVAL"]

#: Default interval between automatic blinks, seconds (uniformly drawn).
BLINK_INTERVAL = (4.0, 13.0)


def gaze_angles(model, target, transform=None) -> dict[str, np.ndarray]:
    """Eye yaw and pitch that look at a point, per eye, clipped to the eye limits.

    Each eye aims separately from its own centre, so a near target makes the eyes converge
    (vergence) and a far one makes them parallel.

    Parameters
    ----------
    model : FaceModel
    target : (3,) or (F, 3) float
        Point to look at, metres: in the face frame, or in the world when ``transform`` is given.
    transform : (4, 4) float, optional
        Face frame -> world transform (the face mount).

    Returns
    -------
    dict
        ``eye_yaw_left``, ``eye_pitch_left``, ``eye_yaw_right``, ``eye_pitch_right``: (F,) radians
        (or scalars for a (3,) target), within the ranges of the expression table.
    """
    t = check_shape(target, (3,), "gaze target")
    single = t.ndim == 1
    t = np.atleast_2d(t)
    if transform is not None:
        T = np.asarray(transform, float)
        R = T[:3, :3]
        t = (t - T[:3, 3]) @ R  # world -> face frame (R orthonormal up to the mount's scale)
        scale2 = np.einsum("ij,ij->j", R, R)
        t = t / scale2
    out = {}
    for eye in model.mesh.eyes:
        side = "left" if eye.side > 0 else "right"
        d = t - eye.centre
        yaw = np.arctan2(d[:, 1], d[:, 0])
        pitch = np.arctan2(d[:, 2], np.hypot(d[:, 0], d[:, 1]))
        iy, ip = model.index(f"eye_yaw_{side}"), model.index(f"eye_pitch_{side}")
        yaw = np.clip(yaw, model.lower[iy], model.upper[iy])
        pitch = np.clip(pitch, model.lower[ip], model.upper[ip])
        out[f"eye_yaw_{side}"] = yaw[0] if single else yaw
        out[f"eye_pitch_{side}"] = pitch[0] if single else pitch
    return out


def blink_curve(u: np.ndarray) -> np.ndarray:
    """Lid closure during one blink at normalised time ``u`` in [0, 1]: quick close, slower open.

    Closing takes the first 35 % (sine ease), opening the rest; 0 outside [0, 1].
    """
    u = np.asarray(u, float)
    close = np.sin(np.clip(u / 0.35, 0.0, 1.0) * np.pi / 2) ** 2
    opening = np.cos(np.clip((u - 0.35) / 0.65, 0.0, 1.0) * np.pi / 2) ** 2
    out = np.where(u < 0.35, close, opening)
    return np.where((u >= 0.0) & (u <= 1.0), out, 0.0)


def auto_blinks(times, seed: int = 0, interval=BLINK_INTERVAL, duration: float = 0.15,
                closed=None, closed_threshold: float = 0.5) -> np.ndarray:
    """Automatic blinking at seeded random intervals.

    Parameters
    ----------
    times : (F,) float
        Sample times, seconds (any order).
    seed : int
        Same seed, same blinks.
    interval : (float, float)
        Uniform range of the gap between blink starts, seconds (4-13 s by default).
    duration : float
        Length of one blink, seconds.
    closed : (F,) float, optional
        Lid closure the expression already has at each time (0 open .. 1 closed). A blink whose
        start finds the eye at least ``closed_threshold`` closed is dropped: blinks never stack
        on expressions that already close the eyes.

    Returns
    -------
    (F,) float
        Blink closure 0..1 (both eyes).
    """
    from kinematics import validate

    # within a million seconds (11.6 days): the blinks are drawn one by one up to the last time,
    # and times of 1e9 s meant half a billion of them (a hang, then gigabytes)
    t = validate.times(times, "times", lo=-1e6, hi=1e6)
    seed = validate.count(seed, "seed", lo=0)
    lo, hi = float(interval[0]), float(interval[1])
    if not (0.0 < lo <= hi):
        raise LimitError(f"blink interval {interval!r}: need 0 < min <= max seconds")
    if duration <= 0 or duration >= lo:
        raise LimitError(f"blink duration {duration:g} s must be > 0 and shorter than the interval's minimum {lo:g} s")
    if t.size == 0:
        return np.zeros(0)
    rng = np.random.default_rng(seed)
    t_end = float(t.max())
    n = int(np.ceil(max(t_end, 0.0) / lo)) + 2
    starts = np.cumsum(rng.uniform(lo, hi, n))
    starts = starts[starts <= t_end]
    out = np.zeros_like(t)
    if closed is not None:
        c = np.asarray(closed, float)
        order = np.argsort(t)
        c_at = np.interp(starts, t[order], c[order]) if len(starts) else starts
        starts = starts[c_at < closed_threshold]
    for s in starts:  # a handful of blinks per minute: a loop over blinks, not frames
        out = np.maximum(out, blink_curve((t - s) / duration))
    return out
