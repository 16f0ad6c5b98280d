"""The human figure: the joint table, signs and mirroring, FK against scipy, anthropometry, builds."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from figures import human
from figures.anthropometry import tables
from kinematics.data import load_yaml
from kinematics.errors import LimitError, UnknownNameError

H = 1.75
FIG = human.build(height=H, mass=70.0)
SK = FIG.skeleton

# the joint table (Magnenat-Thalmann & Thalmann, as in data/joints.yaml), verbatim: joint -> (number, angles)
TABLE = {
    "vertebra_1": (2, "FTP"), "vertebra_2": (3, "FTP"), "vertebra_3": (4, "FTP"), "vertebra_4": (5, "FTP"),
    "vertebra_5": (6, "FTP"), "left_clavicle": (7, "FP"), "right_clavicle": (11, "FP"),
    "left_shoulder": (8, "FTP"), "right_shoulder": (12, "FTP"), "left_elbow": (9, "FT"),
    "right_elbow": (13, "FT"), "left_wrist": (10, "FP"), "right_wrist": (14, "FP"), "left_hip": (15, "F"),
    "right_hip": (20, "F"), "left_thigh": (16, "FTP"), "right_thigh": (21, "FTP"), "left_knee": (17, "F"),
    "right_knee": (22, "F"), "left_ankle": (18, "F"), "right_ankle": (23, "F"), "left_toe": (19, "F"),
    "right_toe": (24, "F"),
}
LETTER = {"F": "flexion", "T": "twist", "P": "pivot"}


def _random_poses(n, seed=0):
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(SK.lower), SK.lower, -1.0)
    hi = np.where(np.isfinite(SK.upper), SK.upper, 1.0)
    return rng.uniform(lo, hi, size=(n, SK.n_dofs))


def _pos(q, joint):
    return SK.joint_positions(q)[SK.joint_index(joint)]


def test_joint_table_verbatim():
    assert len(TABLE) == 23
    assert set(SK.joint_names) == set(TABLE) | {"pelvis", "neck", "head"}
    order = {"pivot": 0, "flexion": 1, "twist": 2}
    for name, (number, angles) in TABLE.items():
        dofs = [d.name for d in SK.joint(name).dofs]
        assert set(dofs) == {LETTER[c] for c in angles}, name
        assert dofs == sorted(dofs, key=order.get), f"{name}: applied pivot, flexion, twist"
        assert FIG.table_numbers[name] == number
    for name in ("neck", "head"):
        assert [d.name for d in SK.joint(name).dofs] == ["pivot", "flexion", "twist"]
    assert [d.name for d in SK.joint("pelvis").dofs] == ["tx", "ty", "tz", "yaw", "pitch", "roll"]
    assert SK.n_dofs == 59
    assert SK.joint("head").parent == "neck" and SK.joint("neck").parent == "vertebra_5"


def test_rest_pose_anatomical_position():
    q = SK.defaults
    T = SK.fk(q)
    np.testing.assert_allclose(T[:, :3, :3], np.broadcast_to(np.eye(3), T[:, :3, :3].shape), atol=0)
    assert SK.defaults[SK.dof_index("pelvis.tz")] == pytest.approx(0.530 * H)
    z = SK.site_positions(q, ["left_heel", "right_heel", "left_toe_tip", "right_toe_tip"])[:, 2]
    np.testing.assert_allclose(z, 0.0, atol=1e-12)
    # Winter's landmark heights
    for joint, frac in [("left_shoulder", 0.818), ("left_thigh", 0.530), ("left_knee", 0.285),
                        ("left_ankle", 0.039), ("head", 0.870)]:
        assert _pos(q, joint)[2] == pytest.approx(frac * H, abs=1e-9), joint
    assert SK.site_positions(q, ["head_top"])[0, 2] == pytest.approx(H)
    assert SK.site_positions(q, ["left_eye"])[0, 2] == pytest.approx(0.936 * H)
    assert SK.site_positions(q, ["left_eye"])[0, 1] > 0 > SK.site_positions(q, ["right_eye"])[0, 1]


def test_face_mount_contract():
    site = SK.sites[FIG.face_mount]
    assert FIG.face_mount == "face_mount" and site.joint == "head"
    np.testing.assert_array_equal(site.offset, 0.0)
    np.testing.assert_array_equal(site.rotation, [1, 0, 0, 0])
    head = SK.joint_positions(SK.defaults)[SK.joint_index("head")]
    np.testing.assert_allclose(head, [0, 0, 0.870 * H], atol=1e-12)
    top = SK.sites["head_top"].offset
    assert top[2] == pytest.approx(0.130 * H) and 0.130 * H == pytest.approx(0.2275)
    assert SK.sites["left_eye"].offset[2] == pytest.approx(0.066 * H)


def test_effectors_and_chains():
    for eff, site in FIG.effectors.items():
        assert site in SK.sites, eff
    assert set(FIG.effectors) == {"left_hand", "right_hand", "left_foot", "right_foot", "head", "left_eye",
                                  "right_eye", "pelvis"}
    for name, joints in FIG.chains.items():
        idx = SK.chain(joints[0], joints[-1])
        assert [SK.joint_names[i] for i in idx] == joints, name
    assert FIG.chains["left_arm"] == ["left_clavicle", "left_shoulder", "left_elbow", "left_wrist"]
    assert FIG.chains["spine"] == [f"vertebra_{i}" for i in range(1, 6)]
    assert FIG.effector_positions(SK.defaults).shape == (8, 3)
    with pytest.raises(UnknownNameError, match="left_hand"):
        FIG.effector_positions(SK.defaults, ["left_hnd"])


# ---------------------------------------------------------------- signs
def test_both_shoulders_flexed_point_forward_at_shoulder_height():
    q = FIG.pose({"left_shoulder.flexion": 90, "right_shoulder.flexion": 90}, degrees=True)
    for side in ("left", "right"):
        sh = _pos(q, f"{side}_shoulder")
        tip = SK.site_positions(q, [f"{side}_fingertip"])[0]
        d = tip - sh
        assert d[0] == pytest.approx((0.186 + 0.146 + 0.108) * H, abs=1e-9)
        np.testing.assert_allclose(d[1:], 0.0, atol=1e-12)
        assert sh[2] == pytest.approx(0.818 * H)


def test_thigh_flexion_puts_knee_forward_at_hip_height():
    q = FIG.pose({"left_thigh.flexion": 90}, degrees=True)
    hip, knee = _pos(q, "left_thigh"), _pos(q, "left_knee")
    np.testing.assert_allclose(knee - hip, [0.245 * H, 0, 0], atol=1e-12)


def test_knee_flexion_bends_shank_backward():
    q = FIG.pose({"left_knee.flexion": 90}, degrees=True)
    d = _pos(q, "left_ankle") - _pos(q, "left_knee")
    assert d[0] < -0.2 and abs(d[2]) < 1e-12


@pytest.mark.parametrize("side,sign", [("left", 1), ("right", -1)])
def test_positive_pivot_is_abduction(side, sign):
    q = FIG.pose({f"{side}_shoulder.pivot": 90, f"{side}_thigh.pivot": 30}, degrees=True)
    arm = _pos(q, f"{side}_elbow") - _pos(q, f"{side}_shoulder")
    assert sign * arm[1] == pytest.approx(0.186 * H) and abs(arm[2]) < 1e-12
    leg = _pos(q, f"{side}_knee") - _pos(q, f"{side}_thigh")
    assert sign * leg[1] > 0.1
    q = FIG.pose({f"{side}_wrist.pivot": 20}, degrees=True)  # radial deviation: toward the thumb, laterally
    assert sign * (SK.site_positions(q, [f"{side}_fingertip"])[0, 1] - _pos(q, f"{side}_wrist")[1]) > 0


@pytest.mark.parametrize("side,sign", [("left", 1), ("right", -1)])
def test_positive_twist_is_internal_rotation(side, sign):
    # elbow flexed 90: forearm forward; internal rotation of the shoulder swings it toward the body
    q = FIG.pose({f"{side}_elbow.flexion": 90, f"{side}_shoulder.twist": 45}, degrees=True)
    fore = _pos(q, f"{side}_wrist") - _pos(q, f"{side}_elbow")
    assert sign * fore[1] < -0.05
    q = FIG.pose({f"{side}_thigh.twist": 30}, degrees=True)  # toes turn in
    toe = SK.site_positions(q, [f"{side}_toe_tip"])[0] - _pos(q, f"{side}_ankle")
    assert sign * toe[1] < -0.02


def test_other_signs():
    q = FIG.pose({"left_elbow.flexion": 90}, degrees=True)
    assert (_pos(q, "left_wrist") - _pos(q, "left_elbow"))[0] > 0.2  # forearm comes forward
    q = FIG.pose({"left_ankle.flexion": 20}, degrees=True)  # dorsiflexion lifts the toes
    assert SK.site_positions(q, ["left_toe_tip"])[0, 2] > 0.02
    q = FIG.pose({"vertebra_1.flexion": 16, "neck.flexion": 20}, degrees=True)  # bending forward
    assert SK.site_positions(q, ["head_top"])[0, 0] > 0.1
    q = FIG.pose({"left_clavicle.flexion": 30}, degrees=True)  # elevation raises the shoulder
    assert _pos(q, "left_shoulder")[2] > 0.818 * H


# ---------------------------------------------------------------- FK oracle, mirror, Jacobian
def test_fk_matches_scipy_composition_1000_poses(scipy_world):
    poses = _random_poses(1000, seed=1)
    T = SK.fk(poses)
    R, p = scipy_world(SK, poses)
    for j, name in enumerate(SK.joint_names):
        np.testing.assert_allclose(T[:, j, :3, 3], p[:, j], atol=1e-12, rtol=0, err_msg=name)
        np.testing.assert_allclose(T[:, j, :3, :3], R[:, j], atol=1e-12, rtol=0, err_msg=name)


@given(st.integers(0, 2**31 - 1))
def test_same_angles_both_sides_mirror_images(seed):
    q = _random_poses(1, seed)[0]
    # put the right side's angles equal to the left side's: a left/right symmetric pose
    for d in SK.dofs:
        if d.startswith("right_"):
            q[SK.dof_index(d)] = q[SK.dof_index("left_" + d[6:])]
    midline = [d for d in SK.dofs if not d.startswith(("left_", "right_"))]
    q[SK.dof_indices(midline)] = SK.defaults[SK.dof_indices(midline)]
    P = SK.joint_positions(q)
    for n in SK.joint_names:
        if n.startswith("left_"):
            np.testing.assert_allclose(P[SK.joint_index("right_" + n[5:])], P[SK.joint_index(n)] * [1, -1, 1],
                                       atol=1e-12)


@given(st.integers(0, 2**31 - 1))
def test_mirror_pose_is_reflection(seed):
    q = _random_poses(1, seed)[0]
    m = SK.mirror_pose(q)
    SK.validate(m)  # mirrored limits are the same ranges, so an in-limit pose stays in limits
    P, Pm = SK.joint_positions(q), SK.joint_positions(m)
    perm = [SK.joint_index(SK.mirror[n]) for n in SK.joint_names]
    np.testing.assert_allclose(Pm[perm], P * [1, -1, 1], atol=1e-12)


def test_site_jacobian_matches_finite_differences():
    q = _random_poses(1, 3)[0]
    J = SK.site_jacobian(q, "right_hand")
    h = 1e-6
    E = np.eye(SK.n_dofs) * h
    num = (SK.site_positions(q + E, ["right_hand"])[:, 0] - SK.site_positions(q - E, ["right_hand"])[:, 0]) / (2 * h)
    np.testing.assert_allclose(J[:3], num.T, atol=1e-7)
    assert np.all(J[:, SK.dof_indices_of_joints([SK.joint_index("left_elbow")])] == 0)


# ---------------------------------------------------------------- anthropometry and builds
@pytest.mark.parametrize("build", human.BUILDS)
@pytest.mark.parametrize("mass", [55.0, 70.0, 110.0])
def test_segment_masses_sum_to_body_mass(build, mass):
    fig = human.build(height=1.6, mass=mass, build=build)
    segs = fig.segments
    assert sum(s.mass for s in segs.values()) == pytest.approx(mass, rel=1e-12)
    for s in segs.values():
        assert s.mass > 0 and s.radius > 0 and np.all(s.radii > 0), s.name
        assert s.joint in fig.skeleton.joint_names
        ev = np.linalg.eigvalsh(s.inertia)
        assert np.all(ev > 0) and np.allclose(s.inertia, s.inertia.T)
        assert ev.max() <= ev.sum() - ev.max() + 1e-12  # triangle inequality of principal moments


def test_builds_change_volumes_not_tree():
    figs = {b: human.build(build=b) for b in human.BUILDS}
    assert set(human.BUILDS) == set(tables()["builds"])
    ref = figs["average"].skeleton
    for f in figs.values():
        assert f.skeleton.dofs == ref.dofs
        np.testing.assert_array_equal(f.skeleton.fk(ref.defaults), ref.fk(ref.defaults))
    vol = {b: sum(s.mass / 1.0 for s in f.segments.values() if s.name.startswith("thorax")) for b, f in figs.items()}
    assert vol["muscled"] > vol["average"] > vol["slim"]
    belly = {b: figs[b].segments["lumbar_lower"].radii[0] for b in figs}
    assert belly["heavy"] > belly["average"] > belly["slim"]
    arm = {b: figs[b].segments["left_upper_arm"].radius for b in figs}
    assert arm["muscled"] > arm["average"]


def test_dempster_fractions_and_com():
    segs = FIG.segments
    assert segs["left_thigh"].mass == pytest.approx(0.100 * 70)
    assert segs["left_forearm"].mass == pytest.approx(0.016 * 70)
    thigh = segs["left_thigh"]
    np.testing.assert_allclose(thigh.com, [0, 0, -0.433 * 0.245 * H], atol=1e-12)
    assert thigh.length == pytest.approx(0.245 * H)
    right = segs["right_upper_arm"]
    assert right.joint == "right_shoulder" and right.mass == segs["left_upper_arm"].mass


def test_rom_limits_from_table():
    rom = load_yaml("rom.yaml")
    i = SK.dof_index("left_shoulder.twist")
    assert np.rad2deg([SK.lower[i], SK.upper[i]]) == pytest.approx(rom["shoulder"]["twist"])
    i = SK.dof_index("vertebra_3.flexion")
    assert np.rad2deg([SK.lower[i], SK.upper[i]]) == pytest.approx([-5, 16])
    i = SK.dof_index("right_knee.flexion")
    assert np.rad2deg([SK.lower[i], SK.upper[i]]) == pytest.approx([0, 130])
    assert np.isinf(SK.lower[SK.dof_index("pelvis.tx")])
    with pytest.raises(LimitError, match="left_knee.flexion"):
        SK.validate(FIG.pose({"left_knee.flexion": 150}, degrees=True))


def test_bad_build_and_body():
    with pytest.raises(UnknownNameError, match="did you mean 'slim'"):
        human.build(build="slm")
    with pytest.raises(LimitError, match="height"):
        human.build(height=-1.0)
    with pytest.raises(LimitError, match="mass"):
        human.build(mass=float("nan"))


def test_scales_with_height():
    small = human.build(height=1.5)
    np.testing.assert_allclose(small.skeleton.joint_positions(small.skeleton.defaults),
                               SK.joint_positions(SK.defaults) * 1.5 / H, atol=1e-12)
