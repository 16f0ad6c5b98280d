"""The articulated human: the joint table of parametric keyframe animation (Magnenat-Thalmann &
Thalmann) with a 6-DOF pelvis root and a neck / head, sized from stature and body mass.

>>> from figures import human
>>> fig = human.build(height=1.75, mass=70.0, build="average")
>>> q = fig.pose({"left_shoulder.flexion": 90, "right_elbow.flexion": 45}, degrees=True)
>>> hand = fig.skeleton.site_positions(q, ["right_hand"])[0]     # metres, world frame
>>> round(float(sum(s.mass for s in fig.segments.values())), 9)
70.0

Conventions (docs/design.md): Z up, +X forward, +Y to the figure's left. At the rest pose (all DOFs
zero, ``pelvis.tz`` = pelvis height) the figure stands in the anatomical position with every joint
frame aligned with the world axes. DOFs per joint are applied pivot, flexion, twist; positive
flexion is anatomical flexion, positive pivot abduction, positive twist internal rotation; the
same angles on the left and right give mirror images. All tables live in ``data/``.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from kinematics.errors import KinetoscopeError, unknown_name
from kinematics.skeleton import Skeleton

from .anthropometry import BUILDS, Segment, segments, tables
from .joint_tree import CHAINS, EFFECTORS, FACE_MOUNT, Figure, build_skeleton

__all__ = ["Figure", "Segment", "build", "build_skeleton", "BUILDS", "SURFACES", "EFFECTORS", "CHAINS",
           "FACE_MOUNT"]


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
          surface: str | None = None, hands: bool = False) -> Figure:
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
        Years, 10-90 (MakeHuman's child 10, young 25, old 90, blended between); MakeHuman figure
        only (default 25).
    surface : {"volumes", "makehuman"}, optional
        ``"makehuman"``: skeleton, segments and skin from the MakeHuman body morphed to this
        person (:mod:`figures.makehuman`). Default: ``"makehuman"`` when ``sex`` or ``age`` is
        given, else ``"volumes"`` (joint centres from the anthropometric tables).
    hands : bool, optional
        Fingers after each wrist (thumb CMC, MCP, IP; four fingers MCP, PIP, DIP; 20 DOFs a
        hand; :mod:`figures.hand_tree`). Off by default: the plain joint table. The application
        (scenes, the demo, the CLI) builds its figures with hands.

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
        return build_figure(height, mass, build, "male" if sex is None else sex, 25.0 if age is None else age,
                            hands=bool(hands))
    if sex is not None or age is not None:
        raise unknown_name("surface", surface, ("makehuman",),
                           where="human.build(sex=/age=...) needs surface='makehuman'")
    segs = segments(height, mass, build, hands=bool(hands))  # checks height, mass and build first
    skel = build_skeleton(height, fit, hands=bool(hands))
    if fit:
        segs = _fit_segments(segs, skel, build_skeleton(height, hands=bool(hands)))
    numbers = {spec["name"]: spec.get("number") for spec in tables()["joints"]["joints"]}
    return Figure(skeleton=skel, height=float(height), mass=float(mass), build=build, segments=segs,
                  table_numbers=numbers)
