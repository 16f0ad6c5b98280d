"""Fitting the engine's joint tree to a (morphed) MakeHuman body.

Joint centres
    Every joint centre is the mean of the vertices MakeHuman's skeleton names for it (mostly the
    ``joint-*`` cubes), computed on the morphed mesh, so a morph moves the skeleton with the body.

The joint tree on the mesh (:func:`fit_skeleton`)
    Our joints sit on MakeHuman's bone heads (:data:`JOINT_BONES`). The mesh is modelled in an
    A-pose: arms abducted about 50 degrees, elbows bent. That pose is the **bind pose**: shoulder
    pivot and flexion and elbow flexion chosen so that, at the engine's zero pose, the upper arm
    hangs straight down and the forearm is as straight as an elbow hinge allows. The joint
    offsets are the A-pose bone vectors carried back through those rotations, so the zero pose
    stays the engine's rest pose (the anatomical position, every joint frame aligned with the
    world) and the bind pose reproduces the mesh exactly. Legs, spine and head keep the mesh's
    own geometry (the legs stand a little apart, feet flat).

Weights (:func:`merge_weights`)
    MakeHuman bones that move as one of our joints are merged onto it by adding their weight
    columns (exact under linear blend skinning for bones that move together): spine05..spine01
    -> vertebra_1..5 (lowest first), neck01-03 -> neck, the head and all face bones (jaw, eyes,
    tongue, lids, lips) -> head, upperarm01+02 and shoulder01 (the deltoid) -> shoulder,
    lowerarm01+02 -> elbow, wrist + metacarpals -> wrist, each finger bone -> its finger joint
    (with ``hands``; without them the finger bones ride on the wrist), pelvis -> hip,
    upperleg01+02 -> thigh, lowerleg01+02 -> knee, foot -> ankle, toes -> toe. Every MakeHuman
    bone not named in :data:`JOINT_BONES` goes where its parent goes. Rows are then normalised,
    cut to the four largest influences and normalised again.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from kinematics.errors import DataFileError
from kinematics.rotations import matrix_from_quat, quat_from_axis_angle
from kinematics.skeleton import Dof, Joint, Site, Skeleton

from .data import Assets

__all__ = ["JOINT_BONES", "BIND_DOFS", "bone_to_joint", "joint_centres", "merge_weights",
           "fit_skeleton", "with_root_height", "with_hand_axes", "MAX_INFLUENCES"]

MAX_INFLUENCES = 4

_SIDE = {"left": "L", "right": "R"}
#: our joint -> MakeHuman bones whose weights it takes; the first one's head is its centre (the
#: toe's centre is the mean of the five toe bones' heads). shoulder01 (the deltoid helper) goes
#: with the arm: left on the clavicle, the shoulder cap stays behind when the arm moves.
JOINT_BONES: dict[str, tuple[str, ...]] = {
    "pelvis": ("root",),
    "vertebra_1": ("spine05",), "vertebra_2": ("spine04",), "vertebra_3": ("spine03",),
    "vertebra_4": ("spine02",), "vertebra_5": ("spine01",),
    "neck": ("neck01",), "head": ("head",),
}
for _s, _c in _SIDE.items():
    JOINT_BONES.update({
        f"{_s}_clavicle": (f"clavicle.{_c}",), f"{_s}_shoulder": (f"upperarm01.{_c}", f"shoulder01.{_c}"),
        f"{_s}_elbow": (f"lowerarm01.{_c}",), f"{_s}_wrist": (f"wrist.{_c}",),
        f"{_s}_hip": (f"pelvis.{_c}",), f"{_s}_thigh": (f"upperleg01.{_c}",),
        f"{_s}_knee": (f"lowerleg01.{_c}",), f"{_s}_ankle": (f"foot.{_c}",),
        f"{_s}_toe": tuple(f"toe{k}-1.{_c}" for k in range(1, 6)),
    })

#: the hands' level of detail (figures.hand_tree): MakeHuman's finger bones (finger1 = the thumb,
#: finger2-5 = index to little; -1, -2, -3 base to tip) on our finger joints; the metacarpals of
#: the four fingers stay with the wrist. Used only when the template has the finger joints.
_DIGITS = ("thumb", "index", "middle", "ring", "little")
_DIGIT_JOINTS = {"thumb": ("cmc", "mcp", "ip")} | {d: ("mcp", "pip", "dip") for d in _DIGITS[1:]}
for _s, _c in _SIDE.items():
    for _k, _d in enumerate(_DIGITS, start=1):
        for _b, _j in enumerate(_DIGIT_JOINTS[_d], start=1):
            JOINT_BONES[f"{_s}_{_d}_{_j}"] = (f"finger{_k}-{_b}.{_c}",)

#: DOFs of the bind (A-) pose, solved from the mesh: joint -> (DOF names, child joint)
BIND_DOFS = {f"{s}_shoulder": (("pivot", "flexion"), f"{s}_elbow") for s in _SIDE} | \
            {f"{s}_elbow": (("flexion",), f"{s}_wrist") for s in _SIDE} | \
            {f"{s}_thigh": (("pivot",), f"{s}_ankle") for s in _SIDE}


def bone_to_joint(assets: Assets, joint_names) -> np.ndarray:
    """Our joint index for every MakeHuman bone (B,): the named bone's joint, else its parent's."""
    by_bone = {}
    index = {n: k for k, n in enumerate(joint_names)}
    for j, bones in JOINT_BONES.items():
        if j not in index:  # a finger joint of a figure without hands: its bones ride on the wrist
            continue
        for b in bones:
            by_bone[b] = j
    out = np.full(len(assets.bones), -1, dtype=np.int64)

    def resolve(k: int) -> int:
        if out[k] >= 0:
            return int(out[k])
        name = assets.bones[k]
        if name in by_bone:
            out[k] = index[by_bone[name]]
        elif assets.bone_parent[k] < 0:
            raise DataFileError(f"makehuman.npz: root bone {name!r} is not mapped to a joint")
        else:
            out[k] = resolve(int(assets.bone_parent[k]))
        return int(out[k])

    for k in range(len(assets.bones)):
        resolve(k)
    return out


def joint_centres(assets: Assets, vertices: np.ndarray) -> dict[str, np.ndarray]:
    """Our joint centres (3,) on a mesh pose ``vertices`` (N, 3): the heads of their bones."""
    pos = assets.joint_positions(vertices)
    head = dict(zip(assets.bones, assets.bone_head))
    out = {}
    for j, bones in JOINT_BONES.items():
        # the centre is the first bone's head; the toe joint is the mean of the five MTP heads
        centre_bones = bones if j.endswith("_toe") else bones[:1]
        out[j] = np.mean([pos[head[b]] for b in centre_bones], axis=0)
    # the pelvis (the root) sits between the hip joints; our hip (the half pelvis) above its
    # thigh joint, at the height of the lumbosacral joint (spine05's head), as in the joint table
    out["pelvis"] = 0.5 * (out["left_thigh"] + out["right_thigh"])
    for s in _SIDE:
        out[f"{s}_hip"] = np.array([out[f"{s}_thigh"][0], out[f"{s}_thigh"][1], out["vertebra_1"][2]])
    return out


def merge_weights(assets: Assets, joint_names) -> tuple[np.ndarray, np.ndarray]:
    """Body-vertex weights over our joints: (joints (V, 4) int, weights (V, 4) float).

    Rows sum to 1 (float64), largest weight first; unused slots carry weight 0 and joint 0.
    """
    nb = assets.n_body
    col = bone_to_joint(assets, joint_names)
    dense = np.zeros((nb, len(joint_names)))
    np.add.at(dense, (assets.weight_vertex, col[assets.weight_bone]), assets.weight_value)
    total = dense.sum(axis=1)
    if np.any(total <= 0):
        bad = int(np.flatnonzero(total <= 0)[0])
        raise DataFileError(f"makehuman.npz: body vertex {bad} has no skin weight")
    dense /= total[:, None]
    order = np.argsort(-dense, axis=1, kind="stable")[:, :MAX_INFLUENCES]
    w = np.take_along_axis(dense, order, axis=1)
    w /= w.sum(axis=1, keepdims=True)
    j = np.where(w > 0, order, 0)
    return j.astype(np.int64), w


def _local_rotation(dofs, values) -> np.ndarray:
    r = np.eye(3)
    for d, q in zip(dofs, values):
        r = r @ matrix_from_quat(quat_from_axis_angle(np.asarray(d.axis, float), float(q)))
    return r


def _solve_bind(dofs, target: np.ndarray) -> np.ndarray:
    """Angles of ``dofs`` turning the straight-down limb (0, 0, -1) onto the unit ``target``."""
    down = np.array([0.0, 0.0, -1.0])

    def resid(q):
        return _local_rotation(dofs, q) @ down - target

    sol = least_squares(resid, np.zeros(len(dofs)), xtol=1e-14, ftol=1e-14, gtol=1e-14)
    return sol.x


def fit_skeleton(template: Skeleton, centres: dict[str, np.ndarray],
                 sites: dict[str, tuple[str, np.ndarray]]) -> tuple[Skeleton, np.ndarray]:
    """Place ``template``'s joint tree (its DOFs and limits) on joint centres in the bind pose.

    Parameters
    ----------
    template : Skeleton
        The human joint tree (``figures.human.build_skeleton``): names, parents, DOFs, limits.
    centres : dict of str to ndarray (3,)
        Every joint's centre in the bind (mesh) pose, world, metres.
    sites : dict of str to (joint, ndarray (3,))
        Sites in the bind pose, world.

    Returns
    -------
    skeleton : Skeleton
        Same tree with offsets from the mesh; ``pelvis.tz`` defaults to the pelvis height.
    bind_pose : ndarray (D,)
        The pose (radians) whose joint centres and sites are exactly ``centres`` and ``sites``.
    """
    names = template.joint_names
    # A walk of its own, not the FK engine (issue 21): it builds the tree (offsets in the parent's
    # frame, bind angles) from world joint centres, so there is no skeleton to evaluate yet.
    world_r: dict[str, np.ndarray] = {}
    local_q: dict[str, dict[str, float]] = {}
    joints = []
    for j in template.joints:
        pr = np.eye(3) if j.parent is None else world_r[j.parent]
        offset = np.zeros(3) if j.parent is None else pr.T @ (centres[j.name] - centres[j.parent])
        r_local = np.eye(3)
        if j.name in BIND_DOFS:
            dof_names, child = BIND_DOFS[j.name]
            dofs = [next(d for d in j.dofs if d.name == n) for n in dof_names]
            d = pr.T @ (centres[child] - centres[j.name])
            q = _solve_bind(dofs, d / np.linalg.norm(d))
            local_q[j.name] = dict(zip(dof_names, q))
            # the joint's full DOF order applies (pivot, flexion, twist); others stay 0
            r_local = _local_rotation(j.dofs, [local_q[j.name].get(dd.name, 0.0) for dd in j.dofs])
        world_r[j.name] = pr @ r_local
        dofs = []
        for dd in j.dofs:
            default = dd.default
            if j.parent is None and dd.name == "tz":
                default = float(centres[j.name][2])
            elif j.parent is None and dd.name in ("tx", "ty"):
                default = float(centres[j.name]["xyz".index(dd.name[1])])
            dofs.append(Dof(dd.name, dd.kind, tuple(dd.axis), dd.lower, dd.upper, default))
        joints.append(Joint(j.name, j.parent, offset=offset, dofs=dofs))
    site_list = [Site(n, jn, offset=world_r[jn].T @ (p - centres[jn])) for n, (jn, p) in sites.items()]
    skel = Skeleton(joints, site_list, mirror=_mirror_of(names))
    bind = skel.defaults.copy()
    for jn, vals in local_q.items():
        for dn, q in vals.items():
            bind[skel.dof_index(f"{jn}.{dn}")] = q
    return skel, bind


def with_hand_axes(skel: Skeleton) -> Skeleton:
    """The finger joints' DOF axes set from this body's own hand (:func:`figures.hand_tree.digit_axes`).

    MakeHuman's hands hang with the palm toward the thigh and the fingers a little curled, not in
    the anatomical position the joint table's axes are written for; the axes are taken from the
    fitted joint centres at the zero pose (every joint frame aligned with the world there), so
    flexion curls each digit toward the palm and abduction spreads it, whatever the mesh.
    """
    from figures import hand_tree

    if not hand_tree.has_hands(skel):
        return skel
    w = skel.fk(skel.defaults)
    pos = {n: w[k, :3, 3] for k, n in enumerate(skel.joint_names)}
    axes = {}
    for side in hand_tree.SIDES:
        frame = hand_tree.hand_frame(pos[f"{side}_wrist"], pos[f"{side}_index_mcp"],
                                     pos[f"{side}_middle_mcp"], pos[f"{side}_little_mcp"], side)
        for d in hand_tree.DIGITS:
            chain = hand_tree.digit_chain(side, d)
            nxt = pos[chain[1]]
            for name, dofs in zip(chain, hand_tree.digit_axes(d, nxt - pos[chain[0]], frame)):
                axes[name] = dict(dofs)
    joints = []
    for j in skel.joints:
        if j.name in axes:
            dofs = [Dof(d.name, d.kind, tuple(axes[j.name][d.name]), d.lower, d.upper, d.default) for d in j.dofs]
        else:
            dofs = list(j.dofs)
        joints.append(Joint(j.name, j.parent, offset=j.offset, rest_rotation=j.rest_rotation, dofs=dofs))
    return Skeleton(joints, list(skel.sites.values()), mirror=_mirror_of(skel.joint_names))


def with_root_height(skel: Skeleton, tz: float) -> Skeleton:
    """The same skeleton with the root's ``tz`` rest value set to ``tz`` (metres)."""
    joints = []
    for j in skel.joints:
        dofs = [Dof(d.name, d.kind, tuple(d.axis), d.lower, d.upper, tz if (j.parent is None and d.name == "tz")
                    else d.default) for d in j.dofs]
        joints.append(Joint(j.name, j.parent, offset=j.offset, rest_rotation=j.rest_rotation, dofs=dofs))
    sites = list(skel.sites.values()) if isinstance(skel.sites, dict) else list(skel.sites)
    return Skeleton(joints, sites, mirror=_mirror_of(skel.joint_names))


def _mirror_of(names) -> dict[str, str]:
    return {n: "right_" + n[5:] for n in names if n.startswith("left_") and "right_" + n[5:] in names}
