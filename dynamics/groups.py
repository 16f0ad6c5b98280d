"""Anatomical ranges of joint groups: motions that several of our DOFs share.

The body's range of motion is a property of groups, not of single hinges: the trunk bends about
80-90 degrees forward over all five lumbar and thoracic vertebrae together (our vertebra_1..5
share it), the hip flexes about 120-125 degrees where our skeleton splits it into the pelvic
``hip`` tilt and the ``thigh`` (hip joint) flexion. Source: the shared reference
(``reference/body.md``, range-of-motion table; ``data/rom.yaml``'s spine rule: +80/-25 flexion,
+-30 lateral bend, +-30 axial rotation over the five vertebrae).
"""

from __future__ import annotations

import numpy as np

__all__ = ["JOINT_GROUPS", "group_angles", "group_excess"]

_V = [f"vertebra_{i}" for i in range(1, 6)]

#: name -> (DOFs summed, lower, upper) in degrees.
JOINT_GROUPS = {
    "trunk flexion": ([f"{v}.flexion" for v in _V], -25.0, 80.0),
    "trunk lateral bend": ([f"{v}.pivot" for v in _V], -30.0, 30.0),
    "trunk rotation": ([f"{v}.twist" for v in _V], -30.0, 30.0),
    "left hip flexion": (["left_hip.flexion", "left_thigh.flexion"], -30.0, 125.0),
    "right hip flexion": (["right_hip.flexion", "right_thigh.flexion"], -30.0, 125.0),
}


def group_angles(skeleton, poses) -> dict:
    """Each group's summed angle per frame, ``{name: (F,)}``, radians (groups whose DOFs the
    skeleton lacks are left out)."""
    P = np.atleast_2d(np.asarray(poses, dtype=float))
    out = {}
    for name, (dofs, _, _) in JOINT_GROUPS.items():
        if all(d in skeleton.dofs for d in dofs):
            out[name] = P[:, [skeleton.dof_index(d) for d in dofs]].sum(axis=1)
    return out


def group_excess(skeleton, poses) -> dict:
    """How far each group goes past its anatomical range over the frames, ``{name: degrees}``
    (0 where it stays inside)."""
    out = {}
    for name, a in group_angles(skeleton, poses).items():
        _, lo, hi = JOINT_GROUPS[name]
        deg = np.degrees(a)
        out[name] = float(max(0.0, (deg - hi).max(), (lo - deg).max()))
    return out
