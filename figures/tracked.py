"""Tracked joint positions -> the human's joint angles.

A sequence of 3-D joint positions (a Kinect v2 skeleton recording, markers) is fitted by inverse
kinematics over time (:func:`kinematics.ik.track`: every frame starts from the previous frame's
solution, so the angles move continuously): each recorded joint pulls its figure point (a joint
centre or a site), a faint pull toward the standing pose settles what the points leave free,
every DOF stays inside its limits, and the fitted angles are smoothed over time (a Gaussian of
``smooth`` seconds). The figure
is sized from the recording (median bone lengths, :func:`figures.human.build` ``fit=``).

Kinect v2's camera frame (X to the sensor's left, Y up, Z away from the sensor) is turned into
Kinetoscope's Z-up frame here: ``(x, y, z) -> (-z, -x, y)``, so a performer facing the sensor
faces +X.

>>> from figures import tracked
>>> fit = tracked.fit_kinect("Ges04_comehere.csv")          # doctest: +SKIP
>>> fit.poses.shape, fit.median_residual                      # doctest: +SKIP
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from kinematics import ik
from kinematics.errors import DataFileError, ShapeError, unknown_name
from kinematics.validate import check_finite

from . import human

__all__ = ["KINECT_JOINTS", "KINECT_POINTS", "KINECT_TO_ZUP", "TrackedFit", "read_kinect_csv", "fit_positions",
           "fit_kinect"]

#: Kinect v2's 25 joints in its own order (JointType).
KINECT_JOINTS = ("SpineBase", "SpineMid", "Neck", "Head", "ShoulderLeft", "ElbowLeft", "WristLeft", "HandLeft",
                 "ShoulderRight", "ElbowRight", "WristRight", "HandRight", "HipLeft", "KneeLeft", "AnkleLeft",
                 "FootLeft", "HipRight", "KneeRight", "AnkleRight", "FootRight", "SpineShoulder", "HandTipLeft",
                 "ThumbLeft", "HandTipRight", "ThumbRight")

#: Kinect joint -> (figure joint or site, weight). Hand tips and thumbs are left out (noisy).
KINECT_POINTS = {
    "SpineBase": ("pelvis", 1.0), "SpineMid": ("vertebra_3", 0.5), "SpineShoulder": ("neck", 1.0),
    "Neck": ("head", 0.5), "Head": ("head_centre", 1.0),
    "ShoulderLeft": ("left_shoulder", 1.0), "ElbowLeft": ("left_elbow", 1.0), "WristLeft": ("left_wrist", 1.0),
    "HandLeft": ("left_hand", 0.5),
    "ShoulderRight": ("right_shoulder", 1.0), "ElbowRight": ("right_elbow", 1.0),
    "WristRight": ("right_wrist", 1.0), "HandRight": ("right_hand", 0.5),
    "HipLeft": ("left_thigh", 1.0), "KneeLeft": ("left_knee", 1.0), "AnkleLeft": ("left_ankle", 1.0),
    "FootLeft": ("left_toe", 0.5),
    "HipRight": ("right_thigh", 1.0), "KneeRight": ("right_knee", 1.0), "AnkleRight": ("right_ankle", 1.0),
    "FootRight": ("right_toe", 0.5),
}

#: (3, 3) Kinect camera frame -> Z-up: ``(x, y, z) -> (-z, -x, y)`` (a rotation).
KINECT_TO_ZUP = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


@dataclass(eq=False)
class TrackedFit:
    """Joint angles fitted to tracked positions.

    Attributes
    ----------
    figure : figures.human.Figure
        The sized figure.
    poses : ndarray, shape (F, D)
        In the limits, radians / metres.
    times : ndarray, shape (F,)
        Seconds from the first frame.
    targets : dict of str to ndarray (F, 3)
        The recorded positions used (Z-up, metres), by figure point.
    residuals : dict of str to ndarray (F,)
        Per figure point and frame, the distance (m) between the fitted point and the recording.
    """

    figure: object
    poses: np.ndarray
    times: np.ndarray
    targets: dict
    residuals: dict

    @property
    def median_residual(self) -> float:
        """Median over all points and frames (m)."""
        return float(np.median(np.concatenate(list(self.residuals.values()))))

    @property
    def fps(self) -> float:
        """Mean frame rate of the recording."""
        return float((len(self.times) - 1) / (self.times[-1] - self.times[0])) if len(self.times) > 1 else 30.0

    @cached_property
    def clip(self):
        """The fit as a :class:`~kinematics.clip.Clip` through every frame (linear)."""
        from kinematics.clip import Clip

        return Clip.from_poses(self.figure.skeleton, self.times - self.times[0], self.poses,
                               interpolation="linear", fps=self.fps, name="tracked")


def read_kinect_csv(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read a Kinect v2 recording (LabanotationSuite's CSV).

    Each row: a timestamp (100 ns ticks), then per joint x, y, z (m, camera frame) and a tracking
    state (0 not tracked, 1 inferred, 2 tracked), in :data:`KINECT_JOINTS` order.

    Returns
    -------
    times : ndarray, shape (F,)
        Seconds from the first row.
    positions : ndarray, shape (F, 25, 3)
        Camera frame, metres.
    state : ndarray, shape (F, 25) of int

    Raises
    ------
    DataFileError
        Naming the line: a row without 1 + 25 x 4 numbers, text in a number.
    """
    p = Path(path)
    try:
        lines = p.read_text(encoding="utf-8").splitlines()
    except FileNotFoundError:
        raise DataFileError(f"{str(p)!r}: no such Kinect recording") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataFileError(f"{str(p)!r}: cannot read ({exc})") from None
    rows = []
    want = 1 + 4 * len(KINECT_JOINTS)
    for k, line in enumerate(lines):
        if not line.strip():
            continue
        parts = line.strip().rstrip(",").split(",")
        if len(parts) != want:
            raise DataFileError(f"{p}:{k + 1}: {len(parts)} values; a Kinect v2 row has {want} "
                                "(timestamp, then x, y, z, state for 25 joints)")
        try:
            rows.append([float(v) for v in parts])
        except ValueError:
            bad = next(v for v in parts if not _is_number(v))
            raise DataFileError(f"{p}:{k + 1}: {bad!r} is not a number") from None
    if len(rows) < 2:
        raise DataFileError(f"{p}: {len(rows)} rows; need at least 2 frames")
    a = np.array(rows)
    times = (a[:, 0] - a[0, 0]) * 1e-7
    if np.any(np.diff(times) <= 0):
        k = int(np.argmax(np.diff(times) <= 0)) + 1
        raise DataFileError(f"{p}: timestamps must increase (row {k + 1} does not)")
    body = a[:, 1:].reshape(len(a), len(KINECT_JOINTS), 4)
    return times, body[..., :3], body[..., 3].astype(int)


def _is_number(v: str) -> bool:
    try:
        float(v)
        return True
    except ValueError:
        return False


def _fill_untracked(P: np.ndarray, ok: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Positions (F, 3) with untracked frames interpolated in time from the tracked ones."""
    if ok.all() or not ok.any():
        return P
    out = P.copy()
    for c in range(3):
        out[:, c] = np.interp(times, times[ok], P[ok, c])
    return out


def _fit_lengths(targets: dict, height: float) -> dict:
    """Figure offset lengths (m) from the median recorded bone lengths."""
    plain = human.build_skeleton(height)

    def med(a, b):
        return float(np.median(np.linalg.norm(targets[a] - targets[b], axis=1)))

    fit = {}
    for side in ("left", "right"):
        for a, b in ((f"{side}_thigh", f"{side}_knee"), (f"{side}_knee", f"{side}_ankle"),
                     (f"{side}_shoulder", f"{side}_elbow"), (f"{side}_elbow", f"{side}_wrist")):
            if a in targets and b in targets:
                fit[b] = med(a, b)
        if "left_thigh" in targets and "right_thigh" in targets:
            half = 0.5 * med("left_thigh", "right_thigh")
            k = half / abs(plain.joint(f"{side}_hip").offset[1])
            fit[f"{side}_hip"] = float(np.linalg.norm(plain.joint(f"{side}_hip").offset) * k)
            fit[f"{side}_thigh"] = float(np.linalg.norm(plain.joint(f"{side}_thigh").offset) * k)
    if "pelvis" in targets and "neck" in targets:
        P = plain.joint_positions(plain.defaults[None])[0]
        trunk = np.linalg.norm(P[plain.joint_index("neck")] - P[plain.joint_index("pelvis")])
        k = med("pelvis", "neck") / trunk
        for j in ("vertebra_1", "vertebra_2", "vertebra_3", "vertebra_4", "vertebra_5", "neck"):
            fit[j] = float(np.linalg.norm(plain.joint(j).offset) * k)
    return {k: v for k, v in fit.items() if 0.01 < v < 1.5}


def fit_positions(targets: dict, times, height: float | None = None, mass: float = 70.0, weights: dict | None = None,
                  smooth: float = 0.05, fit: bool = True, iterations: int = 12, stride: int = 4) -> TrackedFit:
    """Fit the human to tracked positions of its joints / sites.

    Parameters
    ----------
    targets : dict of str to array_like (F, 3)
        Figure joint or site name -> recorded positions (Z-up, metres).
    times : array_like, shape (F,)
        Seconds, increasing.
    height : float, optional
        Stature (m); default estimated from the recording (head centre to ankles, plus the
        ankle height), 1.75 if that is impossible.
    mass : float
    weights : dict of str to float, optional
        Per point (default 1).
    smooth : float
        Gaussian smoothing of the fitted angles over time (s, standard deviation); 0 for none.
    fit : bool
        Size the figure's bones from the median recorded lengths.
    iterations : int
        IK iterations per frame.
    stride : int
        Every ``stride``-th frame is a key frame solved in sequence (1: every frame).

    Returns
    -------
    TrackedFit
    """
    times = check_finite(times, "times")
    T = {k: check_finite(v, f"targets[{k!r}]") for k, v in targets.items()}
    F = times.shape[0]
    for k, v in T.items():
        if v.shape != (F, 3):
            raise ShapeError(f"targets[{k!r}]: shape {v.shape} is not (F, 3) = ({F}, 3)")
    probe = human.build()
    names = list(probe.skeleton.joint_names) + list(probe.skeleton.site_names)
    for k in T:
        if k not in names:
            raise unknown_name("figure joint or site", k, names, where="fit_positions targets")
    if height is None:
        height = 1.75
        if "head_centre" in T and "left_ankle" in T and "right_ankle" in T:
            ank = 0.5 * (T["left_ankle"] + T["right_ankle"])
            span = np.median(np.linalg.norm(T["head_centre"] - ank, axis=1))
            height = float(np.clip(span / (0.936 - 0.039), 1.0, 2.3))  # anthropometry's fractions
    fig = human.build(height=height, mass=mass, fit=_fit_lengths(T, height) if fit else None)
    sk = fig.skeleton
    weights = dict(weights or {})
    # start: standing, the pelvis on the recorded pelvis, turned to the recorded hips
    q0 = np.tile(sk.defaults, (F, 1))
    if "pelvis" in T:
        q0[:, sk.dof_indices(["pelvis.tx", "pelvis.ty", "pelvis.tz"])] = T["pelvis"]
    if "left_thigh" in T and "right_thigh" in T:
        left = T["left_thigh"] - T["right_thigh"]
        q0[:, sk.dof_index("pelvis.yaw")] = np.unwrap(np.arctan2(-left[:, 0], left[:, 1]))

    def tasks():
        out = []
        for k, v in T.items():
            kw = {"site" if k in sk.sites else "joint": k, "weight": float(weights.get(k, 1.0)), "tolerance": 1e-3}
            t = ik.Position(v, **kw)
            t._kw = kw
            out.append(t)
        return out

    # the DOFs that move some recorded point (the joints on the way up from each to the root)
    moved = set()
    for k in T:
        j = sk.joint_index(sk.sites[k].joint if k in sk.sites else k)
        while j >= 0:
            moved.add(j)
            j = int(sk.parents[j])
    dofs = [d for d in sk.dofs if int(sk.dof_joint[sk.dof_index(d)]) in moved]
    # Key frames (every ``stride``-th) are solved one after another, each warm-started from the
    # one before, so the angles move continuously; a faint pull toward the standing pose settles
    # what the points leave free (the twist of a straight limb). The frames between start from
    # the key frames' angles, interpolated, and are solved together (vectorised over frames).
    posture = ik.Posture(sk.defaults, weight=0.02)
    keys = np.unique(np.concatenate([np.arange(0, F, max(1, int(stride))), [F - 1]]))
    key_tasks = [ik.Position(t.target[keys], **t._kw) for t in tasks()]
    res = ik.track(sk, key_tasks + [posture], pose=q0[0], dofs=dofs, max_iterations=iterations)
    Qk = res.pose
    Q = np.stack([np.interp(np.arange(F), keys, Qk[:, d]) for d in range(sk.n_dofs)], axis=1)
    if len(keys) < F:
        Q = ik.solve(sk, tasks() + [posture], pose=Q, dofs=dofs, start="pose", restarts=0,
                     max_iterations=iterations).pose
    if smooth > 0 and F > 3:
        from scipy.ndimage import gaussian_filter1d

        dt = float(np.median(np.diff(times)))
        Q = gaussian_filter1d(Q, sigma=max(smooth / dt, 1e-6), axis=0, mode="nearest")
    Q = np.clip(Q, sk.lower, sk.upper)
    resid = {}
    for k, v in T.items():
        p = sk.site_positions(Q, [k])[:, 0] if k in sk.sites else sk.joint_positions(Q)[:, sk.joint_index(k)]
        resid[k] = np.linalg.norm(p - v, axis=1)
    return TrackedFit(fig, Q, times, T, resid)


def fit_kinect(path_or_positions, times=None, state=None, **kwargs) -> TrackedFit:
    """Fit a Kinect v2 recording (a CSV path, or positions (F, 25, 3) in the camera frame).

    Untracked joints (state 0) are filled in from the neighbouring frames; the other keyword
    arguments go to :func:`fit_positions`.
    """
    if isinstance(path_or_positions, (str, os.PathLike)):
        times, P, state = read_kinect_csv(path_or_positions)
    else:
        P = check_finite(path_or_positions, "positions")
        if P.ndim != 3 or P.shape[1:] != (len(KINECT_JOINTS), 3):
            raise ShapeError(f"positions: shape {P.shape} is not (F, 25, 3)")
        times = check_finite(times, "times")
        state = np.full(P.shape[:2], 2) if state is None else np.asarray(state)
    Pz = P @ KINECT_TO_ZUP.T
    # the floor: the recording's lowest ankle height, less the figure's ankle height above it
    targets = {}
    for i, name in enumerate(KINECT_JOINTS):
        if name in KINECT_POINTS:
            targets[KINECT_POINTS[name][0]] = _fill_untracked(Pz[:, i], state[:, i] > 0, times)
    weights = {KINECT_POINTS[n][0]: KINECT_POINTS[n][1] for n in KINECT_POINTS}
    weights.update(kwargs.pop("weights", {}) or {})
    return fit_positions(targets, times, weights=weights, **kwargs)
