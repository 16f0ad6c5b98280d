"""The articulated human: the joint table of parametric keyframe animation (Magnenat-Thalmann &
Thalmann) with a 6-DOF pelvis root and a neck / head, sized from stature and body mass.

>>> from figures import human
>>> fig = human.build(height=1.75, mass=70.0, build="average")
>>> q = fig.pose({"left_shoulder.flexion": 90, "right_elbow.flexion": 45}, degrees=True)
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

from kinematics.errors import DataFileError, KinetoscopeError, LimitError, unknown_name
from kinematics.skeleton import Dof, Joint, Site, Skeleton

from .anthropometry import BUILDS, Segment, joint_centres, segments, site_table, tables

__all__ = ["Figure", "Segment", "build", "BUILDS", "SURFACES", "EFFECTORS", "CHAINS", "FACE_MOUNT"]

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
    surface : figures.makehuman.body.Body or None
        The skinned MakeHuman body when built with ``surface="makehuman"`` (None otherwise).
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
    surface: object = None

    def pose(self, name_or_dict: str | Mapping[str, float] | None = None, degrees: bool = False) -> np.ndarray:
        """A (D,) pose: a library pose by name (``"t_pose"``) or DOF values by name.

        Parameters
        ----------
        name_or_dict : str or mapping, optional
            A pose in ``data/poses/`` or ``{"joint.dof": value}`` (unnamed DOFs at their rest value).
        degrees : bool, optional
            Rotation values in the mapping are degrees instead of radians (translations are always
            metres; library pose files always hold degrees and are converted when read).
        """
        from . import poses  # local import: poses imports this module

        if name_or_dict is None:
            return self.skeleton.defaults.copy()
        if isinstance(name_or_dict, str):
            return poses.load(name_or_dict, self)
        return self.skeleton.pose(name_or_dict, degrees=degrees)

    def effector_positions(self, poses, names=None) -> np.ndarray:
        """World positions of effectors (all, or ``names``), shape (F, E, 3) or (E, 3)."""
        names = list(self.effectors) if names is None else ([names] if isinstance(names, str) else list(names))
        sites = []
        for n in names:
            if n not in self.effectors:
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


def _fitted_centres(centres: dict, fit: Mapping[str, float] | None) -> dict:
    """Joint centres with the offsets named in ``fit`` set to those lengths (directions kept).

    ``fit`` maps a joint name to the length (m) of its offset from its parent joint (``left_knee``:
    the thigh). Every joint keeps its own offset from its parent otherwise, so the children of a
    fitted joint move with it.
    """
    if not fit:
        return centres
    jt = tables()["joints"]
    parent = {spec["name"]: spec["parent"] for spec in jt["joints"]}
    for name, value in fit.items():
        if name in site_table():
            continue
        if name not in parent:
            raise unknown_name("joint or site", name, list(parent) + list(site_table()), where="build(fit=...)")
        if parent[name] is None:
            raise LimitError(f"build(fit=...): {name!r} is the root; it has no offset to fit")
    out = {}
    for spec in jt["joints"]:  # parents come first in the table
        n, p = spec["name"], spec["parent"]
        if p is None:
            out[n] = centres[n].copy()
            continue
        off = centres[n] - centres[p]
        if n in fit:
            off = _fitted_offset(off, fit[n], n)
        out[n] = out[p] + off
    return out


def _fitted_offset(off: np.ndarray, value, name: str) -> np.ndarray:
    """An offset set to a length (direction kept) or replaced by a vector (rest frame, m)."""
    v = np.asarray(value, dtype=np.float64)
    if v.shape == (3,):
        if not np.all(np.isfinite(v)) or np.linalg.norm(v) >= 2.0:
            raise LimitError(f"build(fit=...): offset {v.tolist()} m for {name!r} must be finite and shorter than 2 m")
        return v.copy()
    if v.shape != () or not np.isfinite(v) or not 0.0 < float(v) < 2.0:
        raise LimitError(f"build(fit=...): {value!r} for {name!r} is neither a length in (0, 2) m nor a 3-vector")
    n = np.linalg.norm(off)
    return off * (float(v) / n) if n > 0 else off


def build_skeleton(height: float = 1.75, fit: Mapping[str, float] | None = None) -> Skeleton:
    """The human joint tree for a stature (joint table + anthropometry + ROM limits).

    ``fit`` (joint name -> length of its offset from its parent, metres) changes those offsets;
    see :func:`build`.
    """
    jt = tables()["joints"]
    base = joint_centres(height)
    centres = _fitted_centres(base, fit)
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
    sites = [Site(n, j, offset=_fitted_offset(p - base[j], fit[n], n) if fit and n in fit else p - base[j])
             for n, (j, p) in site_table(height).items()]
    skel = Skeleton(joints, sites, mirror=jt.get("mirror") or {})
    if fit:
        # the feet stand on the floor in the rest pose whatever the fitted legs
        lift = -float(skel.site_positions(skel.defaults, ["left_sole", "right_sole"])[:, 2].min())
        if abs(lift) > 0:
            joints[0] = Joint(joints[0].name, None, offset=joints[0].offset, dofs=[
                Dof(d.name, d.kind, d.axis, d.lower, d.upper, d.default + (lift if d.name == "tz" else 0.0))
                for d in joints[0].dofs])
            skel = Skeleton(joints, sites, mirror=jt.get("mirror") or {})
    return skel


def _fit_segments(segs: dict, fitted: Skeleton, plain: Skeleton) -> dict:
    """Segments stretched along their axis to the fitted bone lengths (radii and masses kept)."""
    import dataclasses

    out = {}
    for name, seg in segs.items():
        j = plain.joint_index(seg.joint)
        kids = [c for c in range(plain.n_joints) if plain.parents[c] == j]
        k = 1.0
        if kids:
            # the child joint the segment reaches towards gives the stretch
            d = seg.end - seg.start
            best = max(kids, key=lambda c: float(np.dot(plain.joints[c].offset, d)))
            a, b = np.linalg.norm(plain.joints[best].offset), np.linalg.norm(fitted.joints[best].offset)
            if a > 0 and np.dot(plain.joints[best].offset, d) > 0:
                k = b / a
        out[name] = dataclasses.replace(seg, start=seg.start * k, end=seg.end * k, com=seg.com * k,
                                        radii=np.where(np.abs(seg.end - seg.start) > 1e-9,
                                                       seg.radii * k, seg.radii))
    return out


#: ``surface=`` choices of :func:`build`: the segment-volume figure, or the MakeHuman body.
SURFACES = ("volumes", "makehuman")


def build(height: float = 1.75, mass: float = 70.0, build: str = "average",
          fit: Mapping[str, float] | None = None, sex=None, age=None,
          surface: str | None = None) -> Figure:
    """Build a human figure.

    Parameters
    ----------
    height : float
        Stature (m), 0.3-3.0.
    mass : float
        Body mass (kg), 1-500.
    build : {"slim", "average", "muscled", "heavy"}
        Changes volumes and the distribution of mass over the segments, not the joint tree.
    fit : mapping of str to float or (3,) array, optional
        Measured proportions: joint name -> length (m) of that joint's offset from its parent
        (``{"left_knee": 0.44}`` is a 44 cm thigh, ``"left_elbow"`` the upper arm, ``"neck"``
        the top of the trunk), or the offset itself as a vector in the rest frame (m); a site
        name sets that site's offset from its joint (``"left_sole"``: the ankle's height above
        the floor). Lengths keep the anthropometric figure's directions; children move
        with their fitted parents; the segment volumes follow the new lengths; ``pelvis.tz``'s
        rest value puts the soles on the floor. Masses still come from ``mass``. Used by
        :mod:`figures.retarget` to match a motion-capture skeleton.
    sex : {"female", "male"} or float in [0, 1], optional
        MakeHuman figure only (default male).
    age : float, optional
        Years, 25-90; MakeHuman figure only (default 25).
    surface : {"volumes", "makehuman"}, optional
        ``"makehuman"``: skeleton, segments and skin from the MakeHuman body morphed to this
        person (:mod:`figures.makehuman`). Default: ``"makehuman"`` when ``sex`` or ``age`` is
        given, else ``"volumes"`` (joint centres from the anthropometric tables).

    Returns
    -------
    Figure
    """
    if surface is None:
        surface = "makehuman" if (sex is not None or age is not None) else "volumes"
    if surface not in SURFACES:
        raise unknown_name("surface", surface, SURFACES, where="human.build(surface=...)")
    if surface == "makehuman":
        if fit:
            raise KinetoscopeError("human.build: fit= sizes the anthropometric figure; it cannot be "
                                   "combined with surface='makehuman' (valid: surface='volumes')")
        from .makehuman.figure import build_figure
        return build_figure(height, mass, build, "male" if sex is None else sex, 25.0 if age is None else age)
    if sex is not None or age is not None:
        raise unknown_name("surface", surface, ("makehuman",),
                           where="human.build(sex=/age=...) needs surface='makehuman'")
    segs = segments(height, mass, build)  # checks height, mass and build first
    skel = build_skeleton(height, fit)
    if fit:
        segs = _fit_segments(segs, skel, build_skeleton(height))
    numbers = {spec["name"]: spec.get("number") for spec in tables()["joints"]["joints"]}
    return Figure(skeleton=skel, height=float(height), mass=float(mass), build=build, segments=segs,
                  table_numbers=numbers)
