"""IK on the human figure: the issue's reach tests (arm, both hands with feet pinned, unreachable,
two-bone, look-at, collision) and the figures.reach helpers."""

import numpy as np
import pytest
from scipy.optimize import minimize

from figures import human, reach
from kinematics import ik
from kinematics.errors import SolverError, UnknownNameError


@pytest.fixture(scope="module")
def fig():
    return human.build()


def _arm_dofs(fig, side="right"):
    return [d for d in fig.skeleton.dofs if d.split(".")[0] in fig.chains[f"{side}_arm"]]


def _random_poses(sk, dofs, n, seed):
    rng = np.random.default_rng(seed)
    idx = sk.dof_indices(dofs)
    P = np.tile(sk.defaults, (n, 1))
    P[:, idx] = sk.lower[idx] + (sk.upper[idx] - sk.lower[idx]) * rng.random((n, len(idx)))
    return P


def test_right_arm_200_random_reachable_targets(fig):
    sk = fig.skeleton
    arm = _arm_dofs(fig)
    P = _random_poses(sk, arm, 200, seed=7)
    targets = sk.site_positions(P, ["right_hand"])[:, 0]
    errors, inside = [], []
    for t in targets:
        r = ik.solve(sk, ik.Position(t, site="right_hand"), dofs=arm)
        x = sk.site_positions(r.pose, ["right_hand"])[0]  # oracle: the skeleton's own FK
        errors.append(np.linalg.norm(x - t))
        inside.append(np.all(r.pose >= sk.lower - 1e-12) and np.all(r.pose <= sk.upper + 1e-12))
        assert np.all(np.isfinite(r.pose))
    assert np.mean(np.array(errors) < 1e-3) >= 0.995
    assert all(inside)


def test_batched_arm_matches_reachability_and_limits(fig):
    sk = fig.skeleton
    arm = _arm_dofs(fig)
    P = _random_poses(sk, arm, 100, seed=11)
    targets = sk.site_positions(P, ["right_hand"])[:, 0]
    r = ik.solve(sk, ik.Position(targets, site="right_hand"), dofs=arm)
    assert r.pose.shape == (100, sk.n_dofs)
    x = sk.site_positions(r.pose, ["right_hand"])[:, 0]
    assert np.mean(np.linalg.norm(x - targets, axis=1) < 1e-3) >= 0.99
    assert np.all(r.pose >= sk.lower - 1e-12) and np.all(r.pose <= sk.upper + 1e-12)
    assert np.array_equal(r.reached, r.residuals["position:right_hand"] <= 1e-4)


def test_both_hands_with_feet_pinned(fig):
    sk = fig.skeleton
    upper = [d for d in sk.dofs if d.split(".")[0] in
             fig.chains["right_arm"] + fig.chains["left_arm"] + fig.chains["spine"]]
    P = _random_poses(sk, upper, 100, seed=3)
    # keep the spine modest so the hands stay where a standing person reaches
    spine = sk.dof_indices([d for d in upper if d.startswith("vertebra")])
    P[:, spine] *= 0.5
    hands = sk.site_positions(P, ["left_hand", "right_hand"])
    feet0 = sk.site_positions(sk.defaults, ["left_sole", "right_sole"])
    ok = 0
    for i in range(len(P)):
        r = reach.reach(fig, {"left_hand": hands[i, 0], "right_hand": hands[i, 1]})
        feet = sk.site_positions(r.pose, ["left_sole", "right_sole"])
        assert np.max(np.linalg.norm(feet - feet0, axis=1)) <= 1e-4
        got = sk.site_positions(r.pose, ["left_hand", "right_hand"])
        ok += np.max(np.linalg.norm(got - hands[i], axis=1)) < 1e-3
    assert ok >= 99


def test_unreachable_target_settles_near_best(fig):
    sk = fig.skeleton
    arm = _arm_dofs(fig)
    idx = sk.dof_indices(arm)
    W = sk.fk(sk.defaults)
    shoulder = W[sk.joint_index("right_shoulder"), :3, 3]
    target = shoulder + 2 * 0.75 * np.array([0.6, -0.5, 0.62]) / np.linalg.norm([0.6, -0.5, 0.62])
    r = ik.solve(sk, ik.Position(target, site="right_hand"), dofs=arm)
    assert r.reached is False and r.why in ("unreachable", "limits")
    got = np.linalg.norm(sk.site_positions(r.pose, ["right_hand"])[0] - target)

    # oracle: the best achievable distance inside the limits, by scipy from many starts
    def dist(x):
        p = sk.defaults.copy()
        p[idx] = x
        return np.linalg.norm(sk.site_positions(p, ["right_hand"])[0] - target)

    rng = np.random.default_rng(0)
    bounds = list(zip(sk.lower[idx], sk.upper[idx]))
    best = min(minimize(dist, sk.lower[idx] + (sk.upper[idx] - sk.lower[idx]) * rng.random(len(idx)),
                        method="L-BFGS-B", bounds=bounds).fun for _ in range(8))
    assert got <= 1.05 * best
    steps = r.step_norms
    # the last steps shrink toward zero, monotonically (no oscillation)
    assert len(steps) >= 10 and steps[-1] < 1e-4 and steps[-1] < 1e-3 * steps[0]
    assert np.all(np.diff(steps[-10:]) <= 1e-15)


def test_two_bone_exact_and_in_pole_plane(fig):
    sk = fig.skeleton
    rng = np.random.default_rng(5)
    names = ["right_shoulder.pivot", "right_shoulder.flexion", "right_shoulder.twist", "right_elbow.flexion"]
    idx = sk.dof_indices(names)
    S = sk.joint_positions(sk.defaults)[sk.joint_index("right_shoulder")]
    checked = 0
    for _ in range(60):
        P = sk.defaults.copy()
        P[idx] = sk.lower[idx] + (sk.upper[idx] - sk.lower[idx]) * rng.random(4)
        J = sk.joint_positions(P)
        target = J[sk.joint_index("right_wrist")]
        pole = J[sk.joint_index("right_elbow")] + 0.05 * rng.standard_normal(3)
        out, info = ik.two_bone(sk, sk.defaults, "right_shoulder", "right_elbow", target, pole=pole)
        if info["limited"]:
            continue
        got = sk.joint_positions(out)
        assert np.linalg.norm(got[sk.joint_index("right_wrist")] - target) < 1e-9
        n = np.cross(target - S, pole - S)
        n /= np.linalg.norm(n)
        assert abs((got[sk.joint_index("right_elbow")] - S) @ n) < 1e-9
        checked += 1
    assert checked >= 30


def test_two_bone_swivel_and_softness(fig):
    sk = fig.skeleton
    S = sk.joint_positions(sk.defaults)[sk.joint_index("right_shoulder")]
    target = S + np.array([0.35, -0.1, -0.2])
    a, _ = ik.two_bone(sk, sk.defaults, "right_shoulder", "right_elbow", target, swivel=0.0)
    b, _ = ik.two_bone(sk, sk.defaults, "right_shoulder", "right_elbow", target, swivel=0.4)
    wa = sk.joint_positions(a)[sk.joint_index("right_wrist")]
    wb = sk.joint_positions(b)[sk.joint_index("right_wrist")]
    assert np.linalg.norm(wa - target) < 1e-9 and np.linalg.norm(wb - target) < 1e-9
    ea = sk.joint_positions(a)[sk.joint_index("right_elbow")]
    eb = sk.joint_positions(b)[sk.joint_index("right_elbow")]
    assert ea[2] < eb[2] + 1e-12  # swivel 0 puts the elbow lowest
    # softness: near full extension the wrist stops short of the target, smoothly
    far = S + np.array([0.0, -0.58, 0.0])
    soft, info = ik.two_bone(sk, sk.defaults, "right_shoulder", "right_elbow", far, softness=0.05)
    hard, _ = ik.two_bone(sk, sk.defaults, "right_shoulder", "right_elbow", far)
    ds = np.linalg.norm(sk.joint_positions(soft)[sk.joint_index("right_wrist")] - S)
    dh = np.linalg.norm(sk.joint_positions(hard)[sk.joint_index("right_wrist")] - S)
    assert ds < dh and info["hinge_angle"] > 0


def test_look_at_within_one_degree(fig):
    sk = fig.skeleton
    eyes = sk.site_positions(sk.defaults, ["left_eye", "right_eye"]).mean(0)
    for direction in ([1.0, 0.3, 0.2], [1.0, -0.4, -0.3], [1.0, 0.0, 0.5]):
        target = eyes + 1.5 * np.asarray(direction) / np.linalg.norm(direction)
        origin = np.mean([sk.sites[s].offset for s in ("left_eye", "right_eye")], axis=0)
        r = ik.solve(sk, ik.Aim(target, joint="head", axis=(1, 0, 0), origin=origin),
                     dofs=[d for d in sk.dofs if d.split(".")[0] in ("neck", "head")])
        W = sk.fk(r.pose)[sk.joint_index("head")]
        fwd = W[:3, 0]
        p = W[:3, :3] @ origin + W[:3, 3]
        d = (target - p) / np.linalg.norm(target - p)
        assert np.degrees(np.arccos(np.clip(fwd @ d, -1, 1))) < 1.0


def test_reach_with_look_and_spine(fig):
    r = reach.reach(fig, "right_hand", [0.45, -0.25, 1.2], look=True)
    assert r.reached
    assert r.residuals["look"] < np.radians(1)
    assert r.residuals["pin:left_foot"] < 1e-4


def test_collision_hand_goes_around_box(fig):
    sk = fig.skeleton
    box = ik.Box(centre=np.array([0.33, -0.2, 1.15]), half_extents=np.array([0.03, 0.1, 0.1]))
    target = np.array([0.45, -0.2, 1.15])  # just behind the box, seen from the figure
    free = reach.reach(fig, "right_hand", target, keep_feet=False, spine=False)
    body = reach.body_capsules(fig, set(fig.chains["right_arm"]))
    cm = ik.CollisionModel(sk, body, [box], self_collision=False)
    pen_free = _penetration(cm, sk, free.pose)
    assert pen_free > 0.01  # without avoidance the forearm cuts through the box
    r = reach.reach(fig, "right_hand", target, keep_feet=False, spine=False, obstacles=[box])
    hand = sk.site_positions(r.pose, ["right_hand"])[0]
    assert np.linalg.norm(hand - target) < 1e-3
    assert _penetration(cm, sk, r.pose) <= 1e-3
    assert r.penetration <= 1e-3


def _penetration(cm, sk, pose):
    from kinematics.ik.model import KinematicModel

    m = KinematicModel(sk, cm.joints, sk.dof_indices_of_joints(cm.joints), pose)
    st = m.evaluate(m.q_from_pose(pose))
    return float(cm.penetration(m, st)[0])


def test_workspace_map_is_data(fig):
    wm = reach.workspace_map(fig, "right_hand", x=[0.2, 0.5, 2.0], y=[-0.3], z=[1.0, 1.3])
    assert wm.points.shape == (6, 3) and wm.shape == (3, 1, 2)
    assert wm.reachable.dtype == bool
    far = wm.points[:, 0] == 2.0
    assert not wm.reachable[far].any()
    assert wm.reachable[~far].all()


def test_reach_clip_moves_continuously(fig):
    clip = reach.reach_clip(fig, "right_hand", [0.4, -0.25, 1.1], duration=0.5, fps=20, keep_feet=False)
    assert clip.poses.shape == (11, fig.skeleton.n_dofs)
    assert clip.reached.all()
    assert np.max(np.abs(np.diff(clip.poses, axis=0))) < 0.5


def test_reach_errors(fig):
    with pytest.raises(UnknownNameError):
        reach.reach(fig, "right_hnd", [0.3, 0, 1])
    with pytest.raises(SolverError):
        reach.reach_clip(fig, "right_hand", [0.3, 0, 1], duration=0)


def test_mass_model_and_balance(fig):
    sk = fig.skeleton
    masses, coms = reach.mass_model(fig)
    assert abs(sum(masses.values()) - fig.mass) < 1e-9
    r = reach.reach(fig, "right_hand", [0.6, -0.2, 0.8], balance=True)
    W = sk.fk(r.pose)
    com = sum(m * (W[sk.joint_index(j), :3, :3] @ coms[j] + W[sk.joint_index(j), :3, 3])
              for j, m in masses.items()) / fig.mass
    poly = reach.support_polygon(fig, sk.defaults)
    from scipy.spatial import Delaunay

    assert Delaunay(poly).find_simplex(com[:2]) >= 0
    assert r.residuals["balance"] <= 1e-3


def test_reach_with_orientation_and_other_effectors(fig):
    sk = fig.skeleton
    r = reach.reach(fig, "right_hand", [0.4, -0.25, 1.1], orientation=[1, 0, 0, 0])
    assert r.reached and "right_shoulder.flexion" in r.dofs
    R = sk.site_transforms(r.pose, ["right_hand"])[0, :3, :3]
    assert np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))) < 0.1
    foot = reach.reach(fig, "left_foot", [0.2, 0.1, 0.2])  # the spine cannot help a foot
    assert foot.reached and not any(d.startswith("vertebra") for d in foot.dofs)
    assert foot.residuals["pin:right_foot"] < 1e-4
