"""The articulated human: the joint table of parametric keyframe animation (Magnenat-Thalmann &
Thalmann) with a 6-DOF pelvis root and a neck / head, sized from stature and body mass.

>>> from figures import human
>>> fig = human.build(height=1.75, mass=70.0, build="average")
>>> q = fig.pose({"left_shoulder.flexion": 90, "right_elbow.flexion": 45})
>>> hand = fig.skeleton.site_positions(q, ["right_hand"])[0]     # metres, world frame
>>> round(float(sum(s.mass for s in fig.segments.values())), 9)
70.0

Conventions (DESIGN.md): Z up, +X forward, +Y to the figure's left. At the rest pose (all DOFs
zero, ``pelvis.tz`` = pelvis height) the figure stands in the anatomical position with every joint
frame aligned with the world axes. DOFs per joint are applied pivot, flexion, twist; positive
flexion is anatomical flexion, positive pivot abduction, positive twist internal rotation; the
same angles on the left and right give mirror images. All tables live in ``data/``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from kinematics.errors import DataFileError, unknown_name
from kinematics.skeleton import Dof, Joint, Site, Skeleton

from .anthropometry import BUILDS, Segment, joint_centres, segments, site_table, tables

__all__ = ["Figure", "Segment", "build", "BUILDS", "EFFECTORS", "CHAINS", "FACE_MOUNT"]

#: effector name -> site name (targets for inverse kinematics)
EFFECTORS: dict[str, str] = {
    "left_hand": "left_hand",
    "right_hand": "right_hand",
    "left_foot": "left_sole",
    "right_foot": "right_sole",
    "head": "head_centre",
    "left_eye": "left_eye",
    "right_eye": "right_eye",
    "pelvis": "pelvis_centre",
}

#: chain name -> joint names from base to tip (what an IK task may move)
CHAINS: dict[str, list[str]] = {
    "left_arm": ["left_clavicle", "left_shoulder", "left_elbow", "left_wrist"],
    "right_arm": ["right_clavicle", "right_shoulder", "right_elbow", "right_wrist"],
    "left_leg": ["left_thigh", "left_knee", "left_ankle"],
    "right_leg": ["right_thigh", "right_knee", "right_ankle"],
    "spine": ["vertebra_1", "vertebra_2", "vertebra_3", "vertebra_4", "vertebra_5"],
    "neck": ["neck", "head"],
    "eyes": ["neck", "head"],  # the eyes are sites on the head: gaze turns the neck and head
}

FACE_MOUNT = "face_mount"


@dataclass(eq=False)
class Figure:
    """A sized human figure.

    Attributes
    ----------
    skeleton : Skeleton
        The joint tree (26 joints, 59 DOFs).
    height, mass : float
        Stature (m) and body mass (kg).
    build : str
        slim, average, muscled or heavy.
    segments : dict of str to Segment
        One rigid body per joint (dimensions, mass, COM, inertia in the joint frame).
    effectors : dict of str to str
        Effector name -> site name.
    chains : dict of str to list of str
        Chain name -> joint names from base to tip.
    face_mount : str
        The site (on joint ``head``) whose frame carries the face.
    table_numbers : dict of str to int or None
        Each joint's number in the original joint table (None for the added neck and head).
    """

    skeleton: Skeleton
    height: float
    mass: float
    build: str
    segments: dict[str, Segment]
    effectors: dict[str, str] = field(default_factory=lambda: dict(EFFECTORS))
    chains: dict[str, list[str]] = field(default_factory=lambda: {k: list(v) for k, v in CHAINS.items()})
    face_mount: str = FACE_MOUNT
    table_numbers: dict[str, int | None] = field(default_factory=dict)

    def pose(self, name_or_dict: str | Mapping[str, float] | None = None, degrees: bool = True) -> np.ndarray:
        """A (D,) pose: a library pose by name (``"t_pose"``) or DOF values by name.

        Parameters
        ----------
        name_or_dict : str or mapping, optional
            A pose in ``data/poses/`` or ``{"joint.dof": value}`` (unnamed DOFs at their rest value).
        degrees : bool
            Values in the mapping are degrees (library files are always degrees).
        """
        from . import poses  # local import: poses imports this module

        if name_or_dict is None:
            return self.skeleton.defaults.copy()
        if isinstance(name_or_dict, str):
            return poses.load(name_or_dict, self)
        return self.skeleton.pose(name_or_dict, degrees=degrees)

    def effector_positions(self, poses, names=None) -> np.ndarray:
        """World positions of effectors (all, or ``names``), shape (F, E, 3) or (E, 3)."""
        if names is not None and not isinstance(names, (str, list, tuple)):
            raise unknown_name("effector", names, list(self.effectors))
        names = list(self.effectors) if names is None else ([names] if isinstance(names, str) else list(names))
        sites = []
        for n in names:
            if not isinstance(n, str) or n not in self.effectors:
                raise unknown_name("effector", n, list(self.effectors))
            sites.append(self.effectors[n])
        return self.skeleton.site_positions(poses, sites)


def _rom_limits(joint: str, dof: str) -> tuple[float, float]:
    """Limits (radians) of ``joint.dof`` from rom.yaml, (-inf, inf) for the root's translations."""
    rom = tables()["rom"]
    if joint == "pelvis":
        if dof in ("tx", "ty", "tz"):
            return -np.inf, np.inf
        lo, hi = rom["pelvis"][dof]
        return np.deg2rad(lo), np.deg2rad(hi)
    for group in ("spine", "cervical"):
        spec = rom[group]
        if joint in spec["joints"]:
            lo, hi = spec[dof]
            share = float(spec["share"])
            return np.deg2rad(lo * share), np.deg2rad(hi * share)
    kind = joint.split("_", 1)[1] if joint.startswith(("left_", "right_")) else joint
    try:
        lo, hi = rom[kind][dof]
    except KeyError:
        raise DataFileError(f"rom.yaml: no range for {joint}.{dof} (looked under {kind!r})") from None
    return np.deg2rad(lo), np.deg2rad(hi)


def build_skeleton(height: float = 1.75) -> Skeleton:
    """The human joint tree for a stature (joint table + anthropometry + ROM limits)."""
    jt = tables()["joints"]
    centres = joint_centres(height)
    joints = []
    for spec in jt["joints"]:
        name = spec["name"]
        parent = spec["parent"]
        if name not in centres:
            raise DataFileError(f"anthropometry.yaml: joint {name!r} has no joint centre")
        offset = np.zeros(3) if parent is None else centres[name] - centres[parent]
        dofs = []
        for d in spec["dofs"]:
            kind = d.get("kind", "rotation")
            lo, hi = _rom_limits(name, d["name"])
            default = 0.0
            if parent is None and d["name"] == "tz":
                default = float(centres[name][2])  # the pelvis stands at its height above the floor
            dofs.append(Dof(d["name"], kind, tuple(d["axis"]), lo, hi, default))
        joints.append(Joint(name, parent, offset=offset, dofs=dofs))
    sites = [Site(n, j, offset=p - centres[j]) for n, (j, p) in site_table(height).items()]
    return Skeleton(joints, sites, mirror=jt.get("mirror") or {})


def build(height: float = 1.75, mass: float = 70.0, build: str = "average") -> Figure:
    """Build a human figure.

    Parameters
    ----------
    height : float
        Stature (m), 0.3-3.0.
    mass : float
        Body mass (kg), 1-500.
    build : {"slim", "average", "muscled", "heavy"}
        Changes volumes and the distribution of mass over the segments, not the joint tree.

    Returns
    -------
    Figure
    """
    segs = segments(height, mass, build)  # checks height, mass and build first
    skel = build_skeleton(height)
    numbers = {spec["name"]: spec.get("number") for spec in tables()["joints"]["joints"]}
    return Figure(skeleton=skel, height=float(height), mass=float(mass), build=build, segments=segs,
                  table_numbers=numbers)
