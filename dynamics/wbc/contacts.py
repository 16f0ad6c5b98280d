"""Which foot is in stance when: the contact schedule, derived from the clip or given by hand.

A *foot* is a foot joint with a sole box (:func:`dynamics.ground.sole_boxes`), named by its side
(``"left"``, ``"right"``: the joint ``left_ankle`` is the foot ``left``). Its contact points are the
four bottom corners of the sole. The schedule derived from a clip (:func:`derive_schedule`) puts
a foot in stance where, in the keyframes, a sole corner is within ``height`` of the floor and
moves slower than ``speed`` (a rolling foot's heel or ball stays put while its centre moves); stance and swing phases shorter than
``min_phase`` seconds are merged into their neighbours (a foot does not land for 20 ms).
Overrides (:func:`apply_overrides`) set a foot's state over a time window, in Python or from a
scene's ``dynamics.contacts`` list.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from kinematics.errors import LimitError, unknown_name

from ..ground import sole_boxes

__all__ = ["Foot", "feet_of", "ContactSchedule", "derive_schedule", "apply_overrides", "ContactOverride"]


@dataclass(frozen=True)
class Foot:
    """One foot of the figure.

    Attributes
    ----------
    name : str
        ``"left"`` / ``"right"``.
    joint : str
        Its joint / MuJoCo body (``left_ankle``).
    corners : ndarray, shape (4, 3)
        Sole bottom corners in the joint frame, m.
    centre : ndarray, shape (3,)
        Sole bottom centre in the joint frame, m.
    """

    name: str
    joint: str
    corners: np.ndarray
    centre: np.ndarray


def feet_of(figure) -> tuple[Foot, ...]:
    """The figure's feet (those with a sole box), in skeleton order."""
    out = []
    for joint, (c, half) in sole_boxes(figure).items():
        sx, sy = half[0], half[1]
        z = c[2] - half[2]
        corners = np.array([[c[0] + a * sx, c[1] + b * sy, z] for a in (-1, 1) for b in (-1, 1)])
        name = joint.rsplit("_", 1)[0] if "_" in joint else joint
        out.append(Foot(name=name, joint=joint, corners=corners, centre=np.array([c[0], c[1], z])))
    return tuple(out)


@dataclass(frozen=True)
class ContactOverride:
    """Force a foot into stance (or swing) over a time window.

    Parameters
    ----------
    foot : str
        ``"left"`` / ``"right"``.
    start, end : float
        Seconds, ``start < end``.
    stance : bool
        True: in stance (planted); False: in swing (no contact force allowed).
    """

    foot: str
    start: float = 0.0
    end: float = float("inf")
    stance: bool = True


@dataclass
class ContactSchedule:
    """Stance flags per foot on the simulation grid.

    Attributes
    ----------
    feet : tuple of str
        Foot names, ``(B,)``.
    times : ndarray, shape (N,)
        s.
    stance : ndarray, shape (N, B) bool
    """

    feet: tuple
    times: np.ndarray
    stance: np.ndarray

    def phases(self, foot: str) -> list[tuple[float, float]]:
        """Stance intervals ``(start, end)`` of one foot, s."""
        k = self.feet.index(foot)
        s = np.concatenate([[False], self.stance[:, k], [False]]).astype(int)
        d = np.diff(s)
        on, off = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
        return [(float(self.times[a]), float(self.times[b])) for a, b in zip(on, off)]


def _merge_short(flags: np.ndarray, n_min: int) -> np.ndarray:
    """Flip runs shorter than ``n_min`` samples (not touching the ends) to their neighbours' value."""
    f = flags.copy()
    if n_min <= 1 or len(f) < 3:
        return f
    for _ in range(3):  # a flip can make a new short run; a few passes settle it
        edges = np.flatnonzero(np.diff(f.astype(int))) + 1
        bounds = np.concatenate([[0], edges, [len(f)]])
        changed = False
        for a, b in zip(bounds[:-1], bounds[1:]):
            if a > 0 and b < len(f) and b - a < n_min:
                f[a:b] = ~f[a]
                changed = True
        if not changed:
            break
    return f


def derive_schedule(figure, times: np.ndarray, poses: np.ndarray, *, height: float = 0.02,
                    speed: float = 0.3, min_phase: float = 0.06) -> ContactSchedule:
    """Stance from the keyframes: sole near the floor and nearly still.

    Parameters
    ----------
    figure : Figure
    times : ndarray, shape (N,)
        s (uniform).
    poses : ndarray, shape (N, D)
        The reference poses.
    height : float
        A sole corner counts as planted below this height, m ...
    speed : float
        ... moving slower than this, m/s; the foot is in stance while any corner is planted.
    min_phase : float
        Shorter stance or swing runs are merged into their neighbours, s.

    Returns
    -------
    ContactSchedule
    """
    for name, v in (("height", height), ("speed", speed), ("min_phase", min_phase)):
        if not np.isfinite(v) or v < 0:
            raise LimitError(f"contact schedule: {name} = {v!r} must be a finite number >= 0")
    sk = figure.skeleton
    feet = feet_of(figure)
    T = sk.fk(poses)  # (N, J, 4, 4)
    dt = float(times[1] - times[0]) if len(times) > 1 else 1.0
    stance = np.zeros((len(times), len(feet)), bool)
    for k, foot in enumerate(feet):
        Tj = T[:, sk.joint_index(foot.joint)]
        pts = Tj[:, None, :3, :3] @ foot.corners[None, :, :, None]
        pts = pts[..., 0] + Tj[:, None, :3, 3]
        # a corner is planted where it is low and still; the foot is in stance where any corner is
        # (a rolling foot's centre moves while its heel or ball stays put)
        vc = np.zeros(pts.shape[:2])
        if len(times) > 2:
            vc[1:-1] = np.linalg.norm(pts[2:] - pts[:-2], axis=2) / (2 * dt)
            vc[0], vc[-1] = vc[1], vc[-2]
        planted = ((pts[..., 2] < height) & (vc < speed)).any(axis=1)
        stance[:, k] = _merge_short(planted, int(round(min_phase / dt)))
    return ContactSchedule(tuple(f.name for f in feet), np.asarray(times, float), stance)


def apply_overrides(schedule: ContactSchedule, overrides: Sequence | Mapping | None) -> ContactSchedule:
    """Overrides on top of a schedule.

    Parameters
    ----------
    schedule : ContactSchedule
    overrides : sequence of ContactOverride (or dicts with the same keys), or None

    Returns
    -------
    ContactSchedule
        A new schedule.

    Raises
    ------
    UnknownNameError
        A foot the figure does not have.
    LimitError
        A window that is not ``start < end`` with finite ``start``.
    """
    st = schedule.stance.copy()
    for i, o in enumerate(overrides or ()):
        if isinstance(o, Mapping):
            o = ContactOverride(**o)
        if o.foot not in schedule.feet:
            raise unknown_name("foot", o.foot, schedule.feet, f"contacts[{i}].foot")
        if not (np.isfinite(o.start) and o.end > o.start):
            raise LimitError(f"contacts[{i}]: window {o.start!r}..{o.end!r} s must have a finite start before its end")
        k = schedule.feet.index(o.foot)
        sel = (schedule.times >= o.start - 1e-9) & (schedule.times <= o.end + 1e-9)
        st[sel, k] = bool(o.stance)
    return ContactSchedule(schedule.feet, schedule.times, st)
