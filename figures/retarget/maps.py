"""Joint maps: which source joints drive which joints of the human.

A map is a list of **groups**. A group says: these figure joints (one, or a chain such as the
five vertebrae) take their rotation from these source joints (one, or a chain such as CMU's
``Neck``, ``Neck1``), and the bone they carry ends at ``tip`` (a source joint or End Site):

* several source joints onto one figure joint: the figure joint takes the world orientation of
  the last of them, and its bone runs from the first source joint to the tip;
* one source joint (or a shorter chain) onto several figure joints: the rotation from the
  group's parent frame to the source's last joint is spread evenly over the figure chain (the
  spine over the vertebrae).

Besides the groups a map names the source **root** (the pelvis follows it) and the source's
left and right **hip** joints (the pelvis's width axis, and the point between them is where the
figure's pelvis goes).

Presets (:data:`PRESETS`): ``cmu`` (CMU / cgspeed BVH names, both the 131_01-style ``LeftHip,
LeftKnee ...`` and the ``LeftUpLeg, LeftLeg ...`` releases), ``mixamo`` (``mixamorig:`` names;
any ``prefix:`` is ignored), ``kinect`` (Kinect v2's 25 joints). Each slot lists alternative
names; the first one present in the source (and not used earlier in the same group) is taken,
case-insensitively, and slots with none present are dropped.

A user map is YAML::

    root: Hips
    hips: [LeftUpLeg, RightUpLeg]
    groups:
      - {figure: [vertebra_1, vertebra_2, vertebra_3, vertebra_4, vertebra_5], source: [Spine, Spine1], tip: Neck}
      - {figure: left_thigh, source: LeftUpLeg, tip: LeftLeg}
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from kinematics.errors import DataFileError, UnknownNameError, unknown_name

__all__ = ["Group", "JointMap", "ResolvedGroup", "ResolvedMap", "PRESETS", "preset", "load_map", "get_map",
           "HUMAN_JOINTS"]

#: Figure joints a group may drive (the human's joints except the pelvis, which follows the root).
HUMAN_JOINTS = ("vertebra_1", "vertebra_2", "vertebra_3", "vertebra_4", "vertebra_5", "neck", "head",
                "left_clavicle", "left_shoulder", "left_elbow", "left_wrist",
                "right_clavicle", "right_shoulder", "right_elbow", "right_wrist",
                "left_hip", "left_thigh", "left_knee", "left_ankle", "left_toe",
                "right_hip", "right_thigh", "right_knee", "right_ankle", "right_toe")

_SPINE = ["vertebra_1", "vertebra_2", "vertebra_3", "vertebra_4", "vertebra_5"]


@dataclass(frozen=True)
class Group:
    """Figure joints driven by source joints; every source slot and the tip list alternatives."""

    figure: tuple[str, ...]
    source: tuple[tuple[str, ...], ...]
    tip: tuple[str, ...]


@dataclass(frozen=True)
class JointMap:
    """A named joint map (see the module notes)."""

    name: str
    root: tuple[str, ...]
    hips: tuple[tuple[str, ...], tuple[str, ...]]
    groups: tuple[Group, ...]


@dataclass(frozen=True)
class ResolvedGroup:
    """A group with the source's actual names: ``source`` joints, ``tip`` a joint or site name."""

    figure: tuple[str, ...]
    source: tuple[str, ...]
    tip: str
    tip_is_site: bool


@dataclass
class ResolvedMap:
    """A map resolved against one source skeleton."""

    name: str
    root: str
    hips: tuple[str, str]
    groups: list[ResolvedGroup] = field(default_factory=list)
    unmapped: list[str] = field(default_factory=list)  # figure joints left at rest


def _alts(x) -> tuple[str, ...]:
    if isinstance(x, str):
        return (x,)
    return tuple(str(v) for v in x)


def _biped(name: str) -> JointMap:
    """The CMU / Mixamo-style biped names (both CMU releases and Mixamo share most of them)."""
    groups = [
        Group(tuple(_SPINE), (("lowerback", "LowerBack", "Spine"), ("Chest", "Spine", "Spine1"),
                              ("Chest2", "Spine1", "Spine2")),
              ("lowerneck", "Neck", "Head")),
        Group(("neck",), (("lowerneck", "Neck"), ("Neck", "Neck1")), ("Head",)),
        Group(("head",), (("Head",),), ("Head_end", "HeadTop_End", "HeadTop_End_end", "Head_End", "head_end")),
    ]
    for side, S in (("left", "Left"), ("right", "Right")):
        s = S[0]
        groups += [
            Group((f"{side}_clavicle",), ((f"{S}Collar", f"{S}Shoulder"),), (f"{S}Arm", f"{S}Shoulder")),
            Group((f"{side}_shoulder",), ((f"{S}Arm", f"{S}Shoulder"),), (f"{S}ForeArm", f"{S}Elbow")),
            Group((f"{side}_elbow",), ((f"{S}ForeArm", f"{S}Elbow"),), (f"{S}Hand", f"{S}Wrist")),
            Group((f"{side}_wrist",), ((f"{S}Hand", f"{S}Wrist"),),
                  (f"{s.lower()}hand", f"{S}Hand_End", f"{S}HandMiddle1", f"{S}HandIndex1", f"{S}FingerBase",
                   f"{S}Hand_end", f"{S}Wrist_end")),
            Group((f"{side}_thigh",), ((f"{S}Hip", f"{S}UpLeg"),), (f"{S}Knee", f"{S}Leg")),
            Group((f"{side}_knee",), ((f"{S}Knee", f"{S}Leg"),), (f"{S}Ankle", f"{S}Foot")),
            Group((f"{side}_ankle",), ((f"{S}Ankle", f"{S}Foot"),), (f"{S}Toe", f"{S}ToeBase", f"{S}Ankle_end",
                                                                       f"{S}Foot_end")),
            Group((f"{side}_toe",), ((f"{S}Toe", f"{S}ToeBase"),), (f"{S}Toe_end", f"{S}ToeBase_end", f"{S}Toe_End",
                                                                     f"{S}Toe_End_end", f"{S}ToeBase_End")),
        ]
    return JointMap(name, ("Hips", "hip", "Hip", "pelvis"), (("LeftHip", "LeftUpLeg"), ("RightHip", "RightUpLeg")),
                    tuple(groups))


def _kinect() -> JointMap:
    groups = [
        Group(tuple(_SPINE), (("SpineMid",),), ("SpineShoulder",)),
        Group(("neck",), (("SpineShoulder",), ("Neck",)), ("Head",)),
        Group(("head",), (("Head",),), ("Head_end",)),
    ]
    for side, S in (("left", "Left"), ("right", "Right")):
        groups += [
            Group((f"{side}_shoulder",), ((f"Shoulder{S}",),), (f"Elbow{S}",)),
            Group((f"{side}_elbow",), ((f"Elbow{S}",),), (f"Wrist{S}",)),
            Group((f"{side}_wrist",), ((f"Wrist{S}",),), (f"Hand{S}", f"HandTip{S}")),
            Group((f"{side}_thigh",), ((f"Hip{S}",),), (f"Knee{S}",)),
            Group((f"{side}_knee",), ((f"Knee{S}",),), (f"Ankle{S}",)),
            Group((f"{side}_ankle",), ((f"Ankle{S}",),), (f"Foot{S}",)),
        ]
    return JointMap("kinect", ("SpineBase",), (("HipLeft",), ("HipRight",)), tuple(groups))


#: The preset maps by name.
PRESETS: dict[str, JointMap] = {"cmu": _biped("cmu"), "mixamo": _biped("mixamo"), "kinect": _kinect()}


def preset(name: str) -> JointMap:
    """A preset map by name (:data:`PRESETS`)."""
    if name not in PRESETS:
        raise unknown_name("joint map", name, list(PRESETS))
    return PRESETS[name]


def load_map(path: str | os.PathLike) -> JointMap:
    """Read a user joint map from YAML (see the module notes).

    Raises
    ------
    DataFileError
        Unreadable file, a missing or malformed field (naming it), an unknown figure joint.
    """
    import yaml

    p = Path(path)
    try:
        doc = yaml.safe_load(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataFileError(f"{str(p)!r}: no such joint map file") from None
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise DataFileError(f"{str(p)!r}: not a readable YAML joint map ({exc})") from None
    where = str(p)
    if not isinstance(doc, dict):
        raise DataFileError(f"{where}: a joint map is a mapping with 'root', 'hips' and 'groups'")
    for key in ("root", "hips", "groups"):
        if key not in doc:
            raise DataFileError(f"{where}: missing field {key!r} (a map needs root, hips and groups)")
    hips = doc["hips"]
    if not isinstance(hips, (list, tuple)) or len(hips) != 2:
        raise DataFileError(f"{where}: hips: {hips!r} must be [left_hip_joint, right_hip_joint]")
    groups = []
    if not isinstance(doc["groups"], list):
        raise DataFileError(f"{where}: groups must be a list of {{figure, source, tip}}")
    for k, g in enumerate(doc["groups"]):
        if not isinstance(g, dict) or not {"figure", "source", "tip"} <= set(g):
            raise DataFileError(f"{where}: groups[{k}] = {g!r} needs figure, source and tip")
        fig = _alts(g["figure"])
        for j in fig:
            if j not in HUMAN_JOINTS:
                raise unknown_name("figure joint", j, HUMAN_JOINTS, where=f"{where}: groups[{k}].figure")
        src = g["source"]
        src = [src] if isinstance(src, str) else list(src)
        groups.append(Group(fig, tuple(_alts(s) for s in src), _alts(g["tip"])))
    return JointMap(str(doc.get("name", p.stem)), _alts(doc["root"]), (_alts(hips[0]), _alts(hips[1])),
                    tuple(groups))


def get_map(spec) -> JointMap:
    """A :class:`JointMap` from a preset name, a YAML path, or a JointMap."""
    if isinstance(spec, JointMap):
        return spec
    s = str(spec)
    if s in PRESETS:
        return PRESETS[s]
    if s.endswith((".yaml", ".yml")) or os.path.exists(s):
        return load_map(s)
    raise unknown_name("joint map", s, list(PRESETS) + ["<file>.yaml"])


def _key(name: str) -> str:
    """Matching key: case-insensitive, any ``prefix:`` (Mixamo's ``mixamorig:``) dropped."""
    return name.rsplit(":", 1)[-1].lower()


def _past_zero_length(skeleton, first: str, tip: str) -> tuple[str, bool]:
    """The tip, or the first descendant (joint or End Site) of it that is not where ``first`` is.

    CMU's ``lhand`` sits exactly on ``LeftWrist``: the hand's bone runs on to ``LFingers``.
    """
    import numpy as np

    q = skeleton.defaults[None]
    P = skeleton.joint_positions(q)[0]
    a = P[skeleton.joint_index(first)]
    cur = tip
    for _ in range(skeleton.n_joints):
        if np.linalg.norm(P[skeleton.joint_index(cur)] - a) > 1e-9:
            return cur, False
        ci = skeleton.joint_index(cur)
        kids = [skeleton.joint_names[c] for c in range(skeleton.n_joints) if skeleton.parents[c] == ci]
        own = [s for s in skeleton.site_names if skeleton.sites[s].joint == cur]
        if kids:
            cur = kids[0]
        elif own:
            return own[0], True
        else:
            break
    return tip, False


def resolve(jmap: JointMap, skeleton, file_names: dict[str, str] | None = None) -> ResolvedMap:
    """Resolve a map against a source skeleton's joint and site names.

    Raises
    ------
    UnknownNameError
        The root or a hip joint is not in the source (listing the source's joints).
    """
    names = {}
    for j in skeleton.joint_names:
        names.setdefault(_key(j), j)
        if file_names and j in file_names:
            names.setdefault(_key(file_names[j]), j)
    sites = {}
    for s in skeleton.site_names:
        sites.setdefault(_key(s), s)

    def find(alts, used=()):
        for a in alts:
            j = names.get(_key(a))
            if j is not None and j not in used:
                return j
        return None

    root = find(jmap.root)
    if root is None:
        root = skeleton.joint_names[0]
    hips = []
    for alts in jmap.hips:
        h = find(alts)
        if h is None:
            raise UnknownNameError(f"joint map {jmap.name!r}: none of the hip joints {list(alts)} is in the source "
                                   f"(its joints: {', '.join(skeleton.joint_names[:40])})")
        hips.append(h)
    out = ResolvedMap(jmap.name, root, (hips[0], hips[1]))
    driven = set()
    for g in jmap.groups:
        used: list[str] = []
        for slot in g.source:
            j = find(slot, used)
            if j is not None:
                used.append(j)
        if not used:
            continue
        tip = find(g.tip, used)
        is_site = False
        if tip is None:
            for a in g.tip:
                s = sites.get(_key(a))
                if s is not None:
                    tip, is_site = s, True
                    break
        if tip is None:
            # the last source joint's own End Site, else its first child joint
            last = used[-1]
            own = [s for s in skeleton.site_names if skeleton.sites[s].joint == last]
            kids = [skeleton.joint_names[c] for c in range(skeleton.n_joints)
                    if skeleton.parents[c] == skeleton.joint_index(last)]
            if own:
                tip, is_site = own[0], True
            elif kids:
                tip = kids[0]
            else:
                continue
        if not is_site:
            tip, is_site = _past_zero_length(skeleton, used[0], tip)
        out.groups.append(ResolvedGroup(tuple(g.figure), tuple(used), tip, is_site))
        driven.update(g.figure)
    out.unmapped = [j for j in HUMAN_JOINTS if j not in driven]
    return out
