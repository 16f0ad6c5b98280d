"""The MakeHuman figure: a :class:`figures.human.Figure` whose skeleton, segments and surface come
from a morphed MakeHuman body (``human.build(..., surface="makehuman")`` routes here).

Segments keep the joint table's names and shapes; their axes run from each joint centre to the
next joint (or end site) of the fitted skeleton, and their masses, centres of mass and inertias
come from the mesh volume (:mod:`figures.makehuman.mass`), cut by the skin weights and scaled to
the body mass. The pelvis takes the trunk volume below the lumbosacral joint (MakeHuman weights
that region to spine05 and the pelvis bones). :func:`mass_report` compares the fractions with
Dempster's (``anthropometry.yaml``).
"""

from __future__ import annotations

import copy
from functools import lru_cache

import numpy as np

from figures.anthropometry import Segment, check_body, segment_specs
from figures.anthropometry import segments as dempster_segments

from . import body as mh_body
from . import mass as mh_mass

__all__ = ["build_figure", "mass_report", "MASS_PITCH"]

MASS_PITCH = 0.01  # m: grid spacing of the volume integration (about 60,000 points)

# segment axis end: joint -> the next joint or site along the segment
_END = {"pelvis": "vertebra_1", "vertebra_1": "vertebra_2", "vertebra_2": "vertebra_3",
        "vertebra_3": "vertebra_4", "vertebra_4": "vertebra_5", "vertebra_5": "neck",
        "neck": "head", "head": "@head_top"}
#: the same for the finger joints (hands=True): each to the next joint, the last to its tip
_HAND_END: dict[str, str] = {}
for _s in ("left", "right"):
    for _d, _js in (("thumb", ("cmc", "mcp", "ip")),) + tuple((d, ("mcp", "pip", "dip"))
                                                              for d in ("index", "middle", "ring", "little")):
        _HAND_END.update({f"{_s}_{_d}_{_js[0]}": f"{_s}_{_d}_{_js[1]}", f"{_s}_{_d}_{_js[1]}": f"{_s}_{_d}_{_js[2]}",
                     f"{_s}_{_d}_{_js[2]}": f"@{_s}_{_d}_tip"})
    _END.update({f"{_s}_clavicle": f"{_s}_shoulder", f"{_s}_shoulder": f"{_s}_elbow",
                 f"{_s}_elbow": f"{_s}_wrist", f"{_s}_wrist": f"@{_s}_fingertip",
                 f"{_s}_hip": f"{_s}_thigh", f"{_s}_thigh": f"{_s}_knee", f"{_s}_knee": f"{_s}_ankle",
                 f"{_s}_ankle": f"{_s}_toe", f"{_s}_toe": f"@{_s}_toe_tip"})


def _ends(skel, joint: str) -> tuple[np.ndarray, np.ndarray]:
    """Segment axis (start, end) in the joint's frame at the zero pose."""
    q = skel.defaults
    w = skel.fk(q)
    j = skel.joint_index(joint)
    inv = np.linalg.inv(w[j])
    target = _END[joint] if joint in _END else _HAND_END[joint]
    if target.startswith("@"):
        p = skel.site_positions(q, [target[1:]])[0]
    else:
        p = w[skel.joint_index(target), :3, 3]
    end = inv[:3, :3] @ p + inv[:3, 3]
    if joint.endswith("_ankle"):  # the foot runs from the heel to the ball
        heel = skel.site_positions(q, [joint.replace("ankle", "heel")])[0]
        start = inv[:3, :3] @ heel + inv[:3, 3]
        start[2] = end[2]
        return start, end
    return np.zeros(3), end


def _segments(b: mh_body.Body, height: float, mass: float, build: str, hands: bool = False):
    skel = b.skeleton
    specs = segment_specs()
    if hands:
        from figures.hand_tree import SIDES, hand_segment_specs
        specs = dict(specs)
        for side in SIDES:
            for h in hand_segment_specs(side, height):
                specs[h["name"]] = {"joint": h["joint"], "density": 1.16}
    names = skel.joint_names
    dens = np.full(len(names), 1050.0)
    by_joint = {}
    for seg_name, s in specs.items():
        dens[names.index(s["joint"])] = float(s["density"]) * 1000.0
        by_joint[s["joint"]] = seg_name
    dom = b.skin.joints[:, 0].copy()
    # the pelvis: trunk volume below the lumbosacral joint (vertebra_1's centre)
    v1 = names.index("vertebra_1")
    low = (dom == v1) & (b.skin.vertices[:, 2] < b.skin.bind[v1, 2, 3])
    dom[low] = names.index("pelvis")
    props, info = mh_mass.segment_masses(b.skin.vertices, b.skin.faces, dom, b.skin.bind, dens, mass,
                                         MASS_PITCH)
    template = dempster_segments(height, mass, build, hands=hands)
    # the bind pose and the zero pose differ only in the arms' rotations; mass properties were
    # taken in the bind-pose joint frames, which are the same rigid frames (joint-fixed)
    out = {}
    missing = [j for j in range(len(names)) if j not in props]
    for j, jn in enumerate(names):
        seg_name = by_joint[jn]
        t = template[seg_name]
        start, end = _ends(skel, jn)
        if j in props:
            p = props[j]
            m, com, inertia, vol, ext = p.mass, p.com, p.inertia, p.volume, p.extent
        else:  # no volume dominated by this joint: keep Dempster's share
            m, com, inertia = t.mass, 0.5 * (start + end), t.inertia
            vol, ext = t.mass / 1050.0, np.asarray(t.radii)
        d = end - start
        length = max(float(np.linalg.norm(d)), 1e-6)
        if jn in _PALMS:  # the wrist's end is the middle finger's MCP: the palm, not the hand
            end = _palm_end(skel, jn, hands)
            d = end - start
            length = max(float(np.linalg.norm(d)), 1e-6)
        if t.shape == "capsule":
            r = float(np.sqrt(vol / (np.pi * length)))
            radii = r + np.abs(d) / 2.0
        elif t.shape == "sphere":
            r = float((3.0 * vol / (4.0 * np.pi)) ** (1.0 / 3.0))
            radii = np.full(3, r)
        else:
            radii = np.asarray(ext, float)
            r = float(np.mean(np.sort(radii)[:2]))
        out[seg_name] = Segment(name=seg_name, joint=jn, start=start, end=end, radius=r,
                                radii=np.asarray(radii, float), shape=t.shape, mass=m,
                                com=np.asarray(com, float), inertia=np.asarray(inertia, float))
    if missing:  # renormalise so the body mass is exact
        total = sum(s.mass for s in out.values())
        for s in out.values():
            f = mass / total
            s.mass *= f
            s.inertia = s.inertia * f
    info["missing"] = [names[j] for j in missing]
    return out, info


_PALMS = ("left_wrist", "right_wrist")


def _palm_end(skel, joint: str, hands: bool) -> np.ndarray:
    """The hand segment's axis end in the wrist frame: the fingertip, or with hands the middle
    finger's MCP (the palm)."""
    _start, end = _ends(skel, joint)
    if not hands:
        return end
    w = skel.fk(skel.defaults)
    j = skel.joint_index(joint)
    mcp = w[skel.joint_index(joint.replace("wrist", "middle_mcp")), :3, 3]
    inv = np.linalg.inv(w[j])
    return inv[:3, :3] @ mcp + inv[:3, 3]


@lru_cache(maxsize=16)
def _figure(height: float, mass: float, build: str, sex: float, age: float, hands: bool = False):
    from figures.anthropometry import tables
    from figures.joint_tree import Figure

    b = mh_body.build_body(height, sex, age, build, hands=hands)
    segs, info = _segments(b, height, mass, build, hands)
    numbers = {spec["name"]: spec.get("number") for spec in tables()["joints"]["joints"]}
    fig = Figure(skeleton=b.skeleton, height=float(height), mass=float(mass), build=build, segments=segs,
                 table_numbers=numbers, surface=b)
    fig.mass_info = info
    return fig


def build_figure(height: float = 1.75, mass: float = 70.0, build: str = "average", sex="male",
                 age: float = 25.0, hands: bool = False):
    """A :class:`figures.human.Figure` fitted to a MakeHuman body (built once per arguments).

    Each call returns its own copy of the cached figure's editable parts (``effectors``,
    ``chains``, ``segments``), so a caller that edits its figure cannot change the figure every
    later caller gets; the read-only skeleton and body are shared.

    Raises
    ------
    UnknownNameError
        Unknown build or sex.
    LimitError
        Height, mass or age out of range.
    """
    from .morph import macros

    h, m = check_body(height, mass)
    mac = macros(sex, age, build)
    fig = _figure(h, m, build, mac.sex, mac.age, bool(hands))
    # the skeleton and the body are read-only (frozen, read-only arrays): shared, not copied
    return copy.deepcopy(fig, {id(fig.skeleton): fig.skeleton, id(fig.surface): fig.surface})


def mass_report(figure) -> list[dict]:
    """Per segment: mesh mass fraction vs Dempster's (``anthropometry.yaml``) for this build."""
    ref = dempster_segments(figure.height, figure.mass, figure.build)
    return [{"segment": n, "mesh": s.mass / figure.mass, "dempster": ref[n].mass / figure.mass}
            for n, s in figure.segments.items()]
