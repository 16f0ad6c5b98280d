"""Anatomical ranges of joint groups: motions that several of our DOFs share.

The body's range of motion is a property of groups, not of single hinges: the trunk bends about
80-90 degrees forward over all five lumbar and thoracic vertebrae together (our vertebra_1..5
share it), the hip flexes about 120-125 degrees where our skeleton splits it into the pelvic
``hip`` tilt and the ``thigh`` (hip joint) flexion, and with the knee straight the hamstrings stop
hip flexion at about 90 degrees (the straight-leg raise). Source: the shared reference
(``reference/body.md`` range-of-motion table and ``reference/control.md``, "Passive figure";
``data/rom.yaml``'s spine rule: +80/-25 flexion, +-30 lateral bend, +-30 axial rotation over the
five vertebrae).

A group's angle is a weighted sum of DOF angles (:data:`JOINT_GROUPS`): the femur's flexion on
the pelvis is ``thigh.flexion - hip.flexion`` (a positive ``hip.flexion`` tilts the half pelvis,
and the thigh with it, backwards); the hamstrings' angle is that minus ``HAMSTRING_KNEE`` times
the knee's flexion (90 degrees with the knee straight, 125 with it bent 90 degrees).

The passive figure enforces the groups as MuJoCo fixed tendons with soft limits
(:func:`tendon_xml`, switched on by :func:`dynamics.passive_joints.passive_body`); tracking and
inverse dynamics only measure them (:func:`group_excess`).
"""

from __future__ import annotations

from typing import NamedTuple
from xml.sax.saxutils import quoteattr

import numpy as np

__all__ = ["JointGroup", "JOINT_GROUPS", "HAMSTRING_KNEE", "group_angles", "group_excess", "group_tendons",
           "tendon_xml", "GROUP_PREFIX"]

_V = [f"vertebra_{i}" for i in range(1, 6)]

#: Knee flexion's weight in the hamstrings' group: (125 - 90) / 90.
HAMSTRING_KNEE = 35.0 / 90.0

#: The tendon name prefix of the group limits in the MJCF.
GROUP_PREFIX = "group:"


class JointGroup(NamedTuple):
    """One group: ``terms`` ``[(dof, coefficient), ...]`` summed, its range in degrees (``-inf`` /
    ``inf``: no bound on that side)."""

    terms: tuple
    lower: float
    upper: float


def _hip(side: str) -> tuple:
    return ((f"{side}_thigh.flexion", 1.0), (f"{side}_hip.flexion", -1.0))


#: name -> :class:`JointGroup` (DOF terms, lower, upper in degrees).
JOINT_GROUPS = {
    "trunk flexion": JointGroup(tuple((f"{v}.flexion", 1.0) for v in _V), -25.0, 80.0),
    "trunk lateral bend": JointGroup(tuple((f"{v}.pivot", 1.0) for v in _V), -30.0, 30.0),
    "trunk rotation": JointGroup(tuple((f"{v}.twist", 1.0) for v in _V), -30.0, 30.0),
    "left hip flexion": JointGroup(_hip("left"), -30.0, 125.0),
    "right hip flexion": JointGroup(_hip("right"), -30.0, 125.0),
    "left hamstrings": JointGroup(_hip("left") + (("left_knee.flexion", -HAMSTRING_KNEE),), -np.inf, 90.0),
    "right hamstrings": JointGroup(_hip("right") + (("right_knee.flexion", -HAMSTRING_KNEE),), -np.inf, 90.0),
}


def _present(skeleton, group: JointGroup) -> bool:
    return all(d in skeleton.dofs for d, _ in group.terms)


def group_angles(skeleton, poses) -> dict:
    """Each group's angle per frame.

    Parameters
    ----------
    skeleton : Skeleton
    poses : array_like, shape (F, D) or (D,)
        Radians.

    Returns
    -------
    dict
        ``{name: (F,)}`` radians; groups whose DOFs the skeleton lacks are left out.
    """
    P = np.atleast_2d(np.asarray(poses, dtype=float))
    out = {}
    for name, g in JOINT_GROUPS.items():
        if _present(skeleton, g):
            idx = [skeleton.dof_index(d) for d, _ in g.terms]
            out[name] = P[:, idx] @ np.array([c for _, c in g.terms])
    return out


def group_excess(skeleton, poses) -> dict:
    """How far each group goes past its anatomical range over the frames.

    Returns
    -------
    dict
        ``{name: degrees}`` (0 where it stays inside).
    """
    out = {}
    for name, a in group_angles(skeleton, poses).items():
        g = JOINT_GROUPS[name]
        deg = np.degrees(a)
        out[name] = float(max(0.0, (deg - g.upper).max(), (g.lower - deg).max()))
    return out


def group_tendons(skeleton) -> list[tuple[str, JointGroup]]:
    """The groups the skeleton has, as ``(tendon name, group)`` (the name ``GROUP_PREFIX + group``)."""
    return [(GROUP_PREFIX + name, g) for name, g in JOINT_GROUPS.items() if _present(skeleton, g)]


#: A one-sided group's open end in the MJCF tendon range, degrees (MuJoCo needs finite numbers).
_OPEN_DEG = 1e4


def tendon_xml(skeleton, fmt) -> list[str]:
    """The ``<fixed>`` tendons of the group limits (``limited="false"``: the passive mode switches
    them on), one string per tendon, ranges in radians.

    Parameters
    ----------
    skeleton : Skeleton
    fmt : callable
        Number formatting (:func:`dynamics.mjcf.format_numbers`).
    """
    out = []
    for name, g in group_tendons(skeleton):
        lo, hi = (np.radians(np.clip(v, -_OPEN_DEG, _OPEN_DEG)) for v in (g.lower, g.upper))
        joints = "".join(f'<joint joint={quoteattr(d)} coef="{fmt(c)}"/>' for d, c in g.terms)
        out.append(f'<fixed name={quoteattr(name)} limited="false" range="{fmt([lo, hi])}">{joints}</fixed>')
    return out
