"""Retargeting a source skeleton's motion onto the human.

Per bone, the source's reference pose is aligned with the figure's: at the reference the figure
stands in the matching pose (T-pose, A-pose or the anatomical rest), turned to the source's
heading, and each figure bone is turned by the smallest rotation that points it along the source
bone. Over the motion each figure bone then follows its source joint's world rotation, so it
points where the source bone points. The figure is solved from the pelvis outwards: a joint's
local rotation is its target relative to its parent's *reached* frame, decomposed onto the
joint's own DOFs (:mod:`kinematics.decompose`). Before a ball joint whose child is a hinge (the
thigh above the knee, the shoulder above the elbow) is decomposed, it is turned about its own bone
so the hinge axis is square to the plane of the two bones: the hinge can then bend the child
along the source's child bone. The feet (the one-DOF ankle and toe) are the exception: they turn
with the source's feet relative to the reference pose rather than along its foot bones.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from kinematics.decompose import EulerAxes, decompose
from kinematics.errors import KinetoscopeError, unknown_name
from kinematics.rotations import (
    matrix_from_quat,
    quat_from_matrix,
    quat_from_rotvec,
    quat_from_two_vectors,
    rotvec_from_quat,
)
from kinematics.skeleton import Dof, Joint, Skeleton

from .. import human
from .. import poses as pose_lib
from .contacts import REACH_TOLERANCE, detect_contacts, hold_feet
from .maps import ResolvedMap, get_map, resolve

__all__ = ["retarget", "Retargeted", "ROM_POLICIES", "ROOT_MODES", "REFERENCES", "FIGURE_TIPS"]

#: What to do with frames outside the figure's range of motion.
ROM_POLICIES = ("clamp", "keep", "extend")
#: Root motion: kept as is, extracted to :attr:`Retargeted.root_path` (and removed), or removed.
ROOT_MODES = ("keep", "extract", "in_place")
#: The figure's reference pose matched to the source's ("auto" picks from the source's arms).
REFERENCES = ("auto", "t_pose", "a_pose", "rest")

#: The point each figure joint's bone runs to (a child joint or a site).
FIGURE_TIPS = {
    "vertebra_1": "neck", "vertebra_2": "neck", "vertebra_3": "neck", "vertebra_4": "neck",
    "vertebra_5": "neck", "neck": "head", "head": "head_top",
    "left_clavicle": "left_shoulder", "left_shoulder": "left_elbow", "left_elbow": "left_wrist",
    "left_wrist": "left_hand", "left_hip": "left_thigh", "left_thigh": "left_knee", "left_knee": "left_ankle",
    "left_ankle": "left_toe", "left_toe": "left_toe_tip",
    "right_clavicle": "right_shoulder", "right_shoulder": "right_elbow", "right_elbow": "right_wrist",
    "right_wrist": "right_hand", "right_hip": "right_thigh", "right_thigh": "right_knee",
    "right_knee": "right_ankle", "right_ankle": "right_toe", "right_toe": "right_toe_tip",
}
_MID = "<between the hips>"
_FEET = ("_ankle", "_toe")
#: Ball joints whose child is a hinge: parent -> (child hinge).
_HINGES = {"left_thigh": "left_knee", "right_thigh": "right_knee",
           "left_shoulder": "left_elbow", "right_shoulder": "right_elbow"}


@dataclass(eq=False)
class Retargeted:
    """The retargeted motion.

    Attributes
    ----------
    figure : figures.human.Figure
        The human it was solved for (fitted when ``fit``; with ``rom="extend"`` its limits cover
        the motion).
    poses : ndarray, shape (F, D)
        Radians / metres in ``figure.skeleton.dofs`` order, one per source frame.
    fps : float
    root_path : ndarray, shape (F, 3) or None
        With ``root="extract"``: the pelvis translation taken out of the poses.
    report : dict
        ``rom`` (per DOF out of range: frames, min, max, lower, upper, in degrees for rotations),
        ``rom_policy``, ``contacts`` (frames each foot point, ``left_heel``, ``left_toe_tip``..., is
        held), ``contact_masks`` (those frames, (F,) bool), ``hold_residual_m`` (per point, (F,)
        metres from where it is held), ``unheld`` (per point the legs could not hold inside their
        limits: frames and largest miss), ``source_contacts`` (frames in
        contact per source point), ``foot_slide_m`` (the largest slide of a heel or toe tip over
        one of :mod:`figures.lint`'s contact phases, the measure ``kinetoscope lint`` uses), ``direction_error_deg`` (per group, the mean
        angle between figure and source bone), ``decomposition_residual_deg`` (per joint, mean),
        ``scale`` (root path scale), ``reference``, ``unmapped``.
    source_points : dict of str to ndarray (F, 3)
        Source landmarks in the figure's world (scaled like the root path): ``left_ankle``, ...
    """

    figure: object
    poses: np.ndarray
    fps: float
    root_path: np.ndarray | None
    report: dict
    source_points: dict = field(default_factory=dict)

    @property
    def times(self) -> np.ndarray:
        """Frame times (s), shape (F,)."""
        return np.arange(self.poses.shape[0]) / self.fps

    @cached_property
    def clip(self):
        """The motion as a :class:`~kinematics.clip.Clip` (linear through every frame)."""
        from kinematics.clip import Clip

        q, t = self.poses, self.times
        if q.shape[0] == 1:
            q, t = np.repeat(q, 2, axis=0), np.array([0.0, 1.0 / self.fps])
        return Clip.from_poses(self.figure.skeleton, t, q, interpolation="linear", fps=self.fps, name="retarget")


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n < 1e-12, 1.0, n)


def _rot_about(axis, angle):
    """(F, 3, 3) rotations about unit axes (F, 3) by angles (F,)."""
    return matrix_from_quat(quat_from_rotvec(axis * angle[..., None]))


def _point(skel, W, poses, name, is_site):
    """World position (F, 3) of a joint or site from world transforms W (F, J, 4, 4)."""
    if is_site:
        st = skel.sites[name]
        Wj = W[:, skel.joint_index(st.joint)]
        return np.einsum("fij,j->fi", Wj[:, :3, :3], st.offset) + Wj[:, :3, 3]
    return W[:, skel.joint_index(name), :3, 3]


def _source_height(skel, q) -> float:
    pts = skel.joint_positions(q[None])[0]
    if skel.sites:
        pts = np.concatenate([pts, skel.site_positions(q[None])[0]])
    return float(np.ptp(pts[:, 2]))


def _figure_reference(ref: str, src_arm_angle: float | None) -> str:
    if ref != "auto":
        return ref
    if src_arm_angle is None:
        return "rest"
    # the source's upper arm angle from straight down: ~90 deg T-pose, ~45 A-pose, ~0 arms down
    if src_arm_angle > 67.5:
        return "t_pose"
    if src_arm_angle > 22.5:
        return "a_pose"
    return "rest"


def retarget(source, joint_map="cmu", *, figure=None, height: float = 1.75, mass: float = 70.0,
             fit: bool = False, reference: str = "auto", source_reference="rest", rom: str = "clamp",
             root: str = "keep", feet: bool = True, scale: float = 1.0, heading: str = "x") -> Retargeted:
    """Retarget a motion onto the human.

    Parameters
    ----------
    source : kinematics.bvh.Bvh or str or PathLike
        The source motion (a path is read with ``kinematics.bvh.read(path, scale)``).
    joint_map : str, JointMap or path
        ``"cmu"``, ``"mixamo"``, ``"kinect"``, a YAML map file, or a
        :class:`~figures.retarget.maps.JointMap`.
    figure : figures.human.Figure, optional
        The figure to drive; default ``human.build(height, mass)`` (fitted with ``fit``).
    height, mass : float
        Of the figure built here (m, kg).
    fit : bool
        Build the figure with the source's segment lengths (normalised to ``height``), so hands,
        feet and head land where the source's do (:func:`figures.human.build` ``fit=``).
    reference : {"auto", "t_pose", "a_pose", "rest"}
        The figure pose that matches the source's reference pose; ``auto`` looks at the source's
        upper arms (horizontal: T-pose, 45 deg: A-pose, down: the anatomical rest).
    source_reference : "rest" or int
        The source's reference pose: its rest pose (all channels zero: the T-pose of CMU and
        Mixamo files) or a frame index of the motion.
    rom : {"clamp", "keep", "extend"}
        Frames outside the figure's limits are reported per DOF and then clamped, kept, or the
        returned figure's limits are extended to cover them.
    root : {"keep", "extract", "in_place"}
        Root translation kept; extracted into ``root_path`` (the poses keep the height only);
        or removed (in place: the horizontal travel is dropped).
    feet : bool
        Detect the source's foot contacts, put the figure's feet on the floor there and hold
        them still by inverse kinematics of the legs.
    scale : float
        Metres per file unit when ``source`` is a path.
    heading : {"x", "source"}
        ``x`` (default) turns the motion about the vertical so the figure faces +X at the first
        frame (Kinetoscope's forward); ``source`` keeps the file's heading.

    Returns
    -------
    Retargeted

    Raises
    ------
    UnknownNameError
        An unknown map, policy or reference; the map's hip joints are not in the source.
    KinetoscopeError
        A source reference frame out of range.
    """
    from kinematics import bvh as bvh_mod

    if not isinstance(source, bvh_mod.Bvh):
        source = bvh_mod.read(source, scale=scale)
    for val, valid, what in ((rom, ROM_POLICIES, "ROM policy"), (root, ROOT_MODES, "root mode"),
                             (heading, ("x", "source"), "heading"),
                             (reference, REFERENCES, "reference pose")):
        if val not in valid:
            raise unknown_name(what, val, valid, where="retarget")
    jm = get_map(joint_map)
    ssk = source.skeleton
    rmap = resolve(jm, ssk, source.file_names)
    tips = _group_tips(rmap)
    Q_src = source.poses
    F = Q_src.shape[0]
    if isinstance(source_reference, str):
        if source_reference != "rest":
            raise unknown_name("source reference", source_reference, ["rest", "<frame index>"], where="retarget")
        q_sref = ssk.defaults.copy()
    else:
        k = int(source_reference)
        if not 0 <= k < F:
            raise KinetoscopeError(f"retarget: source_reference frame {k} outside 0..{F - 1}")
        q_sref = Q_src[k].copy()

    W_src = np.array(ssk.fk(Q_src))
    W_sref = np.ascontiguousarray(ssk.fk(q_sref[None]))
    if heading == "x":
        # turn the whole motion about the vertical so the source faces +X at its first frame
        lv = W_src[0, ssk.joint_index(rmap.hips[0]), :3, 3] - W_src[0, ssk.joint_index(rmap.hips[1]), :3, 3]
        yaw = np.arctan2(-lv[0], lv[1])  # heading of the forward direction (left x up)
        c, sn = np.cos(-yaw), np.sin(-yaw)
        Rz = np.array([[c, -sn, 0.0], [sn, c, 0.0], [0.0, 0.0, 1.0]])
        W_src[..., :3, :] = np.einsum("ij,fkjl->fkil", Rz, W_src[..., :3, :])

    def src_mid(ref=False):
        return 0.5 * (src_pt(rmap.hips[0], ref=ref) + src_pt(rmap.hips[1], ref=ref))

    def src_pt(name, is_site=False, ref=False):
        if name == _MID:
            return src_mid(ref)
        if ref:
            return _point(ssk, W_sref, q_sref[None], name, is_site)[0]
        return _point(ssk, W_src, Q_src, name, is_site)

    H_src = _source_height(ssk, q_sref)
    if not H_src > 0:
        raise KinetoscopeError("retarget: the source's reference pose has no height (all joints level)")

    # the source's upper-arm angle from down, for the automatic reference pose
    arm = None
    for g in rmap.groups:
        if g.figure == ("left_shoulder",):
            d = src_pt(g.tip, g.tip_is_site, ref=True) - src_pt(g.source[0], ref=True)
            arm = float(np.degrees(np.arccos(np.clip(-_unit(d)[2], -1, 1))))
    fig_ref = _figure_reference(reference, arm)

    # ---- source landmarks above the source's floor (source units) and the foot contacts on them
    floor_src = _source_floor(ssk, W_src, Q_src)
    src_land = {"pelvis": src_mid()}
    for g in rmap.groups:
        for fj, sj in zip(g.figure, g.source):
            src_land[fj] = src_pt(sj)
        src_land[tips[g.figure[-1]]] = src_pt(g.tip, g.tip_is_site)
    src_land = {k: v - [0.0, 0.0, floor_src] for k, v in src_land.items()}
    src_contacts = detect_contacts(src_land, source.fps, H_src) if feet else {}

    # ---- the figure (fitted to the source's proportions when asked)
    kH = height / H_src if figure is None else figure.height / H_src
    if figure is None:
        stance = {}  # the ankles' height above the floor while the heel is down (source units)
        for side in ("left", "right"):
            c = src_contacts.get(f"{side}_heel")
            if c is not None and c["mask"].any():
                stance[side] = float(np.median(src_land[f"{side}_ankle"][c["mask"], 2]))
        fit_lengths = _fit_lengths(rmap, ssk, W_sref, q_sref, kH, height, stance, tips) if fit else None
        figure = human.build(height=height, mass=mass, fit=fit_lengths)
    sk = figure.skeleton
    q_fref = _figure_pose(figure, fig_ref)
    W_fref = np.ascontiguousarray(sk.fk(q_fref[None]))[0]

    def fig_pt_ref(name):
        if name in sk.sites:
            return sk.site_positions(q_fref[None], [name])[0, 0]
        return W_fref[sk.joint_index(name), :3, 3]

    # ---- heading of the source at its reference: figure body frame -> source facing
    lh, rh = rmap.hips
    left = src_pt(lh, ref=True) - src_pt(rh, ref=True)
    left[2] = 0.0
    left = _unit(left)
    up = np.array([0.0, 0.0, 1.0])
    fwd = np.cross(left, up)
    Yf = np.stack([fwd, left, up], axis=1)

    # ---- per-group alignment and world targets D (F, 3, 3) of each group's last figure joint
    targets: dict[str, np.ndarray] = {}
    chains: dict[str, tuple[str, ...]] = {}
    chord_dir: dict[str, np.ndarray] = {}
    bone_pairs = []  # (group label, figure first, figure tip, source first (F, 3), source tip (F, 3))
    spine = next((g for g in rmap.groups if len(g.figure) > 1), None)
    for g in rmap.groups:
        last_f, last_s = g.figure[-1], g.source[-1]
        f_first = g.figure[0]
        f_tip = tips[last_f]
        tip_ref, tip_t = src_pt(g.tip, g.tip_is_site, ref=True), src_pt(g.tip, g.tip_is_site)
        fig_first = f_first
        if len(g.figure) > 1:
            # a chain's chord runs from the pelvis (between the hips) to the tip, in both bodies
            fig_first = "pelvis"
            first_ref, first_t = src_mid(ref=True), src_mid()
        elif f_first.endswith("_clavicle") and spine is not None:
            # the clavicle's bone starts where the figure's clavicle joint is, carried by the
            # source's chest (the last spine joint): the shoulder then lands on the source's
            chest = ssk.joint_index(spine.source[-1])
            fneck = fig_pt_ref(tips[spine.figure[-1]])
            sneck = src_pt(spine.tip, spine.tip_is_site, ref=True)
            first_ref = sneck + Yf @ (fig_pt_ref(f_first) - fneck) / kH
            Wc = W_sref[0, chest]
            local = Wc[:3, :3].T @ (first_ref - Wc[:3, 3])
            first_t = np.einsum("fij,j->fi", W_src[:, chest, :3, :3], local) + W_src[:, chest, :3, 3]
        else:
            first_ref, first_t = src_pt(g.source[0], ref=True), src_pt(g.source[0])
        b_fig = Yf @ (fig_pt_ref(f_tip) - fig_pt_ref(fig_first))
        d_src = tip_ref - first_ref
        if np.linalg.norm(d_src) < 1e-6 * H_src:
            # a zero-length source bone (CMU's hand, an end site on the joint): no direction to
            # align with; the figure bone keeps its reference direction relative to the joint
            Rmin = np.eye(3)
        elif last_f.endswith(_FEET):
            # the one-DOF ankle and toe cannot point a foot anywhere; and skeletons draw the foot
            # bone differently (CMU's ankle-to-toe bone is 10 deg steeper than ours at rest). So
            # the foot turns with the source's foot *relative to the reference*: the source's
            # reference foot is the figure's neutral foot, and the ankle stays in its range.
            Rmin = np.eye(3)
            bone_pairs.append(("+".join(g.figure), fig_first, f_tip, first_t, tip_t))
        else:
            Rmin = matrix_from_quat(quat_from_two_vectors(_unit(b_fig), _unit(d_src)))
            bone_pairs.append(("+".join(g.figure), fig_first, f_tip, first_t, tip_t))
        A = W_sref[0, ssk.joint_index(last_s), :3, :3].T @ Rmin @ Yf @ W_fref[sk.joint_index(last_f), :3, :3]
        D = W_src[:, ssk.joint_index(last_s), :3, :3] @ A
        if len(g.figure) > 1:
            chains[g.figure[0]] = g.figure
            chord_dir[g.figure[0]] = _unit(tip_t - first_t)
        elif (len(g.source) > 1 or f_first.endswith("_clavicle")) and not np.allclose(Rmin, np.eye(3)):
            # several source joints (or a moved start): the last joint's rotation, turned so the
            # bone runs from the start to the tip as the source's chain does in every frame
            b_loc = _unit(fig_pt_ref(f_tip) - fig_pt_ref(f_first)) @ W_fref[sk.joint_index(last_f), :3, :3]
            D = _turn_onto(D, b_loc, _unit(tip_t - first_t))
        targets[last_f] = D
    root_j = ssk.joint_index(rmap.root)
    A_pel = W_sref[0, root_j, :3, :3].T @ Yf @ W_fref[0, :3, :3]
    D_pelvis = W_src[:, root_j, :3, :3] @ A_pel

    # ---- root path: the figure's pelvis (between its thighs) at the source's mid-hip point
    mid = 0.5 * (src_pt(lh) + src_pt(rh))
    fig_leg = (np.linalg.norm(sk.joint("left_knee").offset) + np.linalg.norm(sk.joint("left_ankle").offset))
    src_leg = None
    for g in rmap.groups:
        if g.figure == ("left_thigh",):
            knee = g.tip
            gk = next((x for x in rmap.groups if x.figure == ("left_knee",)), None)
            a = np.linalg.norm(src_pt(knee, ref=True) - src_pt(g.source[0], ref=True))
            b = np.linalg.norm(src_pt(gk.tip, gk.tip_is_site, ref=True) - src_pt(knee, ref=True)) if gk else a
            src_leg = a + b
    s = fig_leg / src_leg if src_leg else kH
    Q = np.tile(sk.defaults, (F, 1))
    Q[:, sk.dof_indices(["pelvis.tx", "pelvis.ty"])] = s * mid[:, :2]
    Q[:, sk.dof_index("pelvis.tz")] = s * (mid[:, 2] - floor_src)
    # ---- rotations, from the pelvis outwards
    # A walk of its own, not the FK engine (issue 21): each joint's angles are solved from its
    # parent's world rotation as solved so far (decomposition residuals included), so the tree
    # is solved in order; FK of the finished pose cannot give the frames the solve needs.
    Wr = np.empty((F, sk.n_joints, 3, 3))
    residual = {}
    pel_rot = np.flatnonzero((sk.dof_joint == 0) & ~sk.dof_is_translation)
    dec = decompose(D_pelvis, sk.dof_axis[pel_rot], name="pelvis")
    Q[:, pel_rot] = dec.angles
    Wr[:, 0] = EulerAxes(sk.dof_axis[pel_rot]).to_matrix(dec.angles)
    residual["pelvis"] = float(np.degrees(dec.residual.mean()))
    chain_local: dict[str, np.ndarray] = {}
    for j in range(1, sk.n_joints):
        name = sk.joint_names[j]
        p = int(sk.parents[j])
        idx = np.flatnonzero((sk.dof_joint == j) & ~sk.dof_is_translation)
        if name in chains:
            chain_local.update(_spread(sk, chains[name], tips[chains[name][-1]], Wr[:, p], targets[chains[name][-1]],
                                       chord_dir[name]))
        if name in chain_local:
            local = chain_local[name]
        elif name in targets:
            D = targets[name]
            if name in _HINGES and _HINGES[name] in targets:
                D = _square_hinge(sk, name, _HINGES[name], D, targets[_HINGES[name]])
            local = np.swapaxes(Wr[:, p], -1, -2) @ D
        else:
            Wr[:, j] = Wr[:, p]
            continue
        if idx.size == 0:
            Wr[:, j] = Wr[:, p]
            continue
        bone = None
        if idx.size < 3 and name in FIGURE_TIPS:
            tip = FIGURE_TIPS[name]
            bone = _unit(sk.sites[tip].offset if tip in sk.sites else sk.joint(tip).offset)
        dec = decompose(local, sk.dof_axis[idx], bone=bone, name=name)
        Q[:, idx] = dec.angles
        residual[name] = float(np.degrees(dec.residual.mean()))
        Wr[:, j] = Wr[:, p] @ EulerAxes(sk.dof_axis[idx]).to_matrix(dec.angles)

    # ---- range of motion
    # the pelvis turns freely (+-180 deg): a subject turning past 180 deg keeps turning, so its
    # free rotations stay unwrapped (wrapped into +-180 they would jump a full turn in one
    # frame, and every curve through them would spin the figure round); the figure's limits on
    # them are widened to cover the turn, and a turn is not a range-of-motion violation
    free = np.flatnonzero((sk.dof_joint == 0) & ~sk.dof_is_translation
                          & (sk.lower <= -np.pi + 1e-9) & (sk.upper >= np.pi - 1e-9))
    Q[:, free] = np.unwrap(Q[:, free], axis=0)
    rom_report = {k: v for k, v in _rom_report(sk, Q).items() if sk.dof_index(k) not in set(free.tolist())}
    if rom == "clamp":
        if free.size and (Q[:, free].min() < -np.pi or Q[:, free].max() > np.pi):
            wide = np.zeros(sk.n_dofs, bool)
            wide[free] = True
            sk = _extended(sk, np.where(wide, Q, sk.defaults[None]))
            figure = dataclasses.replace(figure, skeleton=sk)
        Q = np.clip(Q, sk.lower, sk.upper)
    elif rom == "extend":
        sk = _extended(sk, Q)
        figure = dataclasses.replace(figure, skeleton=sk)

    # ---- source landmarks in the figure's world (for feet and for checking)
    src_points = {k: v * s for k, v in src_land.items()}

    dir_before = _direction_errors(sk, Q, bone_pairs)
    # ---- feet on the floor, held during contacts
    held, slide, resid = {}, 0.0, {}
    if feet:
        # with "extend" the legs may go a little past the retarget's own range to keep a foot
        # planted; the returned limits then cover what the legs did
        hold_sk = _extended(sk, Q, margin=np.radians(20.0)) if rom == "extend" else sk
        Q, slide, held, resid = hold_feet(dataclasses.replace(figure, skeleton=hold_sk), Q, src_contacts,
                                          source.fps)
        if rom == "extend":
            sk = _extended(sk, Q)
            figure = dataclasses.replace(figure, skeleton=sk)
        if rom != "keep":
            Q = np.clip(Q, sk.lower, sk.upper)  # the legs' solve keeps to the limits; this removes round-off

    # ---- root motion
    root_path = None
    txy = sk.dof_indices(["pelvis.tx", "pelvis.ty"])
    if root == "extract":
        root_path = Q[:, sk.dof_indices(["pelvis.tx", "pelvis.ty", "pelvis.tz"])].copy()
        Q[:, txy] = 0.0
    elif root == "in_place":
        Q[:, txy] = 0.0

    report = {
        "map": rmap.name,
        "reference": fig_ref,
        "rom_policy": rom,
        "rom": rom_report,
        "contacts": {k: int(v.sum()) for k, v in held.items()},
        "source_contacts": {k: int(v["mask"].sum()) for k, v in src_contacts.items()},
        "foot_slide_m": float(slide),
        "unheld": {k: {"frames": int((r > REACH_TOLERANCE).sum()), "max_m": float(r.max(initial=0.0))}
                   for k, r in resid.items() if (r > REACH_TOLERANCE).any()},
        "direction_error_deg": dir_before,
        "direction_error_after_feet_deg": _direction_errors(sk, Q, bone_pairs) if feet else dir_before,
        "decomposition_residual_deg": residual,
        "scale": float(s),
        "source_height": H_src,
        "unmapped": rmap.unmapped,
        "frames": F,
    }
    out = Retargeted(figure, Q, float(source.fps), root_path, report, src_points)
    out.report["contact_masks"] = held
    out.report["hold_residual_m"] = resid
    return out


def _turn_onto(D, b_local, want):
    """Targets D (F, 3, 3) turned by the smallest rotation that takes D b_local onto want (F, 3)."""
    cur = D @ b_local
    ax = np.cross(cur, want)
    s = np.linalg.norm(ax, axis=-1)
    c = np.einsum("fi,fi->f", cur, want)
    ang = np.arctan2(s, c)
    ax = ax / np.where(s < 1e-12, 1.0, s)[:, None]
    return _rot_about(ax, ang) @ D


def _path_offset(sk, top: str, tip: str) -> np.ndarray:
    """Offset (top's frame) from joint ``top`` to joint ``tip`` below it, through joints at rest."""
    v, cur = np.zeros(3), tip
    while cur != top:
        v = v + sk.joint(cur).offset
        cur = sk.joint(cur).parent
    return v


def _group_tips(rmap) -> dict:
    """Each group's figure tip: the figure joint driven from the group's source tip, if a group
    further down starts there (pymo's spine runs to ``Head``: the tip is the figure's head), else
    :data:`FIGURE_TIPS`."""
    from ..anthropometry import tables

    parent = {spec["name"]: spec["parent"] for spec in tables()["joints"]["joints"]}

    def below(a, b):  # a strictly below b
        cur = parent.get(a)
        while cur is not None:
            if cur == b:
                return True
            cur = parent.get(cur)
        return False

    out = {}
    for g in rmap.groups:
        t = FIGURE_TIPS[g.figure[-1]]
        for h in rmap.groups:
            if h is not g and h.source[0] == g.tip and below(h.figure[0], g.figure[-1]):
                t = h.figure[0]
        out[g.figure[-1]] = t
    return out


def _spread(sk, chain, tip, W_base, D_top, chord, iterations: int = 4) -> dict:
    """Local rotations (F, 3, 3) of a chain (the vertebrae) from its base frame to the top target.

    The rotation from the base frame to the top target is spread evenly over the joints; the
    joints below the top are then turned together until the chain's chord (first joint to the
    tip beyond the top) runs along ``chord``, and the top joint takes what is left, so the top
    frame is exactly the target.
    """
    k = len(chain)
    L = np.swapaxes(W_base, -1, -2) @ D_top
    part = matrix_from_quat(quat_from_rotvec(rotvec_from_quat(quat_from_matrix(L)) / k))
    offs = [sk.joint(c).offset for c in chain[1:]] + [_path_offset(sk, chain[-1], tip)]
    corr = np.broadcast_to(np.eye(3), W_base.shape).copy()
    for _ in range(iterations):
        # world frames of chain[0..k-1]: base @ corr-adjusted partial rotations; the top is D_top
        frames, R = [], W_base @ corr @ part
        for i in range(k - 1):
            frames.append(R)
            R = R @ part
        frames.append(D_top)
        vec = W_base @ sk.joint(chain[0]).offset + sum(frames[i] @ offs[i] for i in range(k))
        corr = _correct(W_base, corr, vec, chord)
    out, R = {}, W_base
    locs = [corr @ part] + [part] * (k - 2)
    for i, c in enumerate(chain[:-1]):
        out[c] = locs[i]
        R = R @ locs[i]
    out[chain[-1]] = np.swapaxes(R, -1, -2) @ D_top
    return out


def _correct(W_base, corr, vec, chord):
    """corr turned (in the base frame) by the smallest rotation taking the chord vec onto chord."""
    v = _unit(vec)
    ax = np.cross(v, chord)
    s = np.linalg.norm(ax, axis=-1)
    c = np.einsum("fi,fi->f", v, chord)
    ax = ax / np.where(s < 1e-12, 1.0, s)[:, None]
    Rw = _rot_about(ax, np.arctan2(s, c))  # world turn
    return np.swapaxes(W_base, -1, -2) @ Rw @ W_base @ corr


def _source_floor(ssk, W, Q) -> float:
    """The source's floor height: the low percentile of its lowest joint / end site over the motion."""
    z = W[:, :, 2, 3]
    if ssk.sites:
        z = np.concatenate([z, ssk.site_positions(Q)[..., 2]], axis=1)
    return float(np.percentile(z.min(axis=1), 5))


def _figure_pose(figure, name: str) -> np.ndarray:
    if name == "rest":
        return figure.skeleton.defaults.copy()
    return pose_lib.load(name, figure)


def _square_hinge(sk, parent: str, child: str, Dp, Dc):
    """Turn the parent's target about its bone so the child's hinge axis is square to both bones."""
    b_p = _unit(sk.joint(child).offset)  # the parent's bone, towards the hinge
    tip = FIGURE_TIPS[child]
    b_c = _unit(sk.joint(tip).offset)
    ci = sk.joint_index(child)
    hinge = sk.dof_axis[np.flatnonzero((sk.dof_joint == ci) & ~sk.dof_is_translation)[0]]
    d_p = Dp @ b_p
    d_c = Dc @ b_c
    n = np.cross(d_p, d_c)
    sn = np.linalg.norm(n, axis=-1)
    n = n / np.where(sn < 1e-12, 1.0, sn)[:, None]
    # positive flexion turns b_p towards b_c about +hinge, so the hinge wants d_p x d_c
    hw = Dp @ hinge
    phi = np.arctan2(np.einsum("fi,fi->f", d_p, np.cross(hw, n)), np.einsum("fi,fi->f", hw, n))
    # a straight limb has no plane: keep the source's own twist there, blend in as it bends
    w = np.clip((sn - np.sin(np.radians(3.0))) / (np.sin(np.radians(12.0)) - np.sin(np.radians(3.0))), 0.0, 1.0)
    return _rot_about(d_p, phi * w) @ Dp


def _rom_report(sk, Q) -> dict:
    out = {}
    bad = (Q < sk.lower - 1e-12) | (Q > sk.upper + 1e-12)
    for d in np.flatnonzero(bad.any(axis=0)):
        conv = (lambda x: float(x)) if sk.dof_is_translation[d] else (lambda x: float(np.degrees(x)))
        out[sk.dofs[d]] = {"frames": int(bad[:, d].sum()), "min": conv(Q[:, d].min()), "max": conv(Q[:, d].max()),
                           "lower": conv(sk.lower[d]), "upper": conv(sk.upper[d])}
    return out


def _extended(sk: Skeleton, Q, margin: float = 0.0) -> Skeleton:
    """The skeleton with its limits widened to cover poses Q, then by ``margin`` on every DOF."""
    lo = np.minimum(sk.lower, Q.min(axis=0)) - margin
    hi = np.maximum(sk.upper, Q.max(axis=0)) + margin
    joints = []
    for j, joint in enumerate(sk.joints):
        dofs = []
        for d in joint.dofs:
            i = sk.dof_index(f"{joint.name}.{d.name}")
            dofs.append(Dof(d.name, d.kind, d.axis, float(lo[i]), float(hi[i]), d.default))
        joints.append(Joint(joint.name, joint.parent, joint.offset, joint.rest_rotation, dofs))
    return Skeleton(joints, list(sk.sites.values()), mirror={a: b for a, b in sk.mirror.items() if a != b})


def _direction_errors(sk, Q, bone_pairs) -> dict:
    """Mean angle (deg) between each figure bone and its source bone over the frames."""
    W = np.ascontiguousarray(sk.fk(Q))
    out = {}
    for label, f_first, f_tip, s_first, s_tip in bone_pairs:
        a = (sk.site_positions(Q, [f_tip])[:, 0] if f_tip in sk.sites else W[:, sk.joint_index(f_tip), :3, 3])
        a = a - W[:, sk.joint_index(f_first), :3, 3]
        c = np.einsum("fi,fi->f", _unit(a), _unit(s_tip - s_first))
        out[label] = float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))).mean())
    return out


def _fit_lengths(rmap: ResolvedMap, ssk, W_sref, q_sref, kH: float, height: float, stance: dict,
                 tips: dict) -> dict:
    """Figure offset lengths (m) from the source's reference pose, scaled by kH (m per source unit)."""
    plain = human.build_skeleton(height)
    P = plain.joint_positions(plain.defaults[None])[0]

    def fpos(n):
        if n in plain.sites:
            return plain.site_positions(plain.defaults[None], [n])[0, 0]
        return P[plain.joint_index(n)]

    def spos(n, site=False):
        return (ssk.site_positions(q_sref[None], [n])[0, 0] if site else W_sref[0, ssk.joint_index(n), :3, 3])

    fit = {}

    def scale_path(joints_on_path, f_a, f_b, length):
        d = np.linalg.norm(fpos(f_b) - fpos(f_a))
        if d < 1e-9 or length < 1e-9:
            return
        k = length / d
        for j in joints_on_path:
            if j in plain.joint_names:
                fit[j] = float(np.linalg.norm(plain.joint(j).offset) * k)

    lh, rh = rmap.hips
    width = np.linalg.norm(spos(lh) - spos(rh)) * kH
    for side in ("left", "right"):
        scale_path([f"{side}_hip", f"{side}_thigh"], "pelvis", f"{side}_thigh", width / 2)
    mid = 0.5 * (spos(lh) + spos(rh))
    for g in rmap.groups:
        f_tip = tips[g.figure[-1]]
        b = spos(g.tip, g.tip_is_site)
        between = []  # unmapped joints between the group's last joint and its tip
        if f_tip in plain.joint_names:
            cur = plain.joint(f_tip).parent
            while cur is not None and cur != g.figure[-1]:
                between.append(cur)
                cur = plain.joint(cur).parent
        if g.figure[0] == "vertebra_1":
            # the trunk: from between the hips to the top of the spine
            scale_path(list(g.figure) + between + [f_tip], "pelvis", f_tip, np.linalg.norm(b - mid) * kH)
        else:
            a = spos(g.source[0])
            scale_path(list(g.figure[1:]) + between + [f_tip], g.figure[0], f_tip, np.linalg.norm(b - a) * kH)
    fit = {k: v for k, v in fit.items() if 1e-4 < v < 2.0}
    # shoulders: where the source's are relative to the top of its spine (a vector, rest frame)
    spine = next((g for g in rmap.groups if g.figure[0] == "vertebra_1"), None)
    fitted = human.build_skeleton(height, fit)
    FP = fitted.joint_positions(fitted.defaults[None])[0]
    lh_, rh_ = spos(lh), spos(rh)
    left = lh_ - rh_
    left[2] = 0
    left /= np.linalg.norm(left)
    up = np.array([0.0, 0.0, 1.0])
    Yf = np.stack([np.cross(left, up), left, up], axis=1)
    for side in ("left", "right"):
        clav = next((g for g in rmap.groups if g.figure == (f"{side}_clavicle",)), None)
        if spine is not None and clav is not None and not clav.tip_is_site:
            v = Yf.T @ (spos(clav.tip) - spos(spine.tip, spine.tip_is_site)) * kH
            neck = FP[fitted.joint_index(tips[spine.figure[-1]])]
            cj = FP[fitted.joint_index(f"{side}_clavicle")]
            fit[f"{side}_shoulder"] = (neck + v - cj).tolist()
        h = stance.get(side, 0.0) * kH
        if 1e-3 < h < 0.5:
            fit[f"{side}_sole"] = h
    return fit
