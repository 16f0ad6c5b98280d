"""The analytic start of the Jacobian solvers (``kinematics.ik.seed``) and the closed-form pieces
of the two-bone solve it relies on, against scipy and brute force."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from figures import human, reach
from kinematics import ik
from kinematics.errors import SolverError, UnknownNameError
from kinematics.ik import analytic, seed, solvers

_SEQS = [((i, si), (j, sj), (k, sk))
         for i, j, k in itertools.product(range(3), repeat=3) if i != j and j != k
         for si, sj, sk in itertools.product((1.0, -1.0), repeat=3)]


@pytest.fixture(scope="module")
def fig():
    return human.build()


@settings(max_examples=80, deadline=None)
@given(st.sampled_from(_SEQS), st.lists(st.floats(-1, 1), min_size=4, max_size=4))
def test_euler_candidates_compose_back(codes, qv):
    """Both closed-form solutions rebuild the matrix (scipy composes the three rotations)."""
    q = np.array(qv)
    if np.linalg.norm(q) < 1e-6:
        return
    L = Rotation.from_quat(q / np.linalg.norm(q)).as_matrix()
    cands = analytic._euler_candidates(L, list(codes))
    if cands is None:  # gimbal lock: the general path decides
        return
    E = np.eye(3)
    for c in cands:
        R = Rotation.identity()
        for (axis, sign), angle in zip(codes, c):
            R = R * Rotation.from_rotvec(E[axis] * sign * angle)
        np.testing.assert_allclose(R.as_matrix(), L, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-7, 7), min_size=6, max_size=6), st.lists(st.floats(-3, 3), min_size=3, max_size=3),
       st.lists(st.floats(0.05, 3), min_size=6, max_size=6))
def test_pick_finite_matches_the_54_row_search(cv, cur, bounds):
    """The per-angle shift choice picks what the search over every +-2 pi shift picks."""
    cands = np.array(cv).reshape(2, 3)
    lower = -np.array(bounds[:3])
    upper = np.array(bounds[3:])
    current = np.array(cur)
    got, viol = analytic._pick_finite(cands.tolist(), current, lower, upper)
    wrapped = (cands + np.pi) % (2 * np.pi) - np.pi
    rows = (wrapped[:, None, :] + analytic._SHIFTS[None]).reshape(-1, 3)
    ref, ref_viol = analytic._pick_angles(rows, current, lower, upper, shifted=True)
    assert viol == ref_viol
    v = lambda x: np.sum(np.maximum(lower - x, 0) + np.maximum(x - upper, 0))
    assert v(got) == pytest.approx(v(ref), abs=1e-9)
    assert np.sum(np.abs(got - current)) == pytest.approx(np.sum(np.abs(ref - current)), abs=1e-9)


def _arm_targets(fig, n, seed_=5, joints=("right_clavicle", "right_shoulder", "right_elbow", "right_wrist")):
    sk = fig.skeleton
    idx = [i for i, d in enumerate(sk.dofs) if d.split(".")[0] in joints]
    rng = np.random.default_rng(seed_)
    P = np.tile(sk.defaults, (n, 1))
    P[:, idx] = sk.lower[idx] + (sk.upper[idx] - sk.lower[idx]) * rng.random((n, len(idx)))
    return [d for d in sk.dofs if d.split(".")[0] in fig.chains["right_arm"]], sk.site_positions(P, ["right_hand"])[:, 0]


def test_analytic_start_places_the_hand_exactly(fig):
    """Targets the shoulder and elbow alone reach: the start is on them unless a shoulder limit
    clips the answer (the start keeps the rest pose's bending plane, not the generating one)."""
    sk = fig.skeleton
    arm, targets = _arm_targets(fig, 40, joints=("right_shoulder", "right_elbow"))
    exact = 0
    for t in targets:
        tasks, pose0, _F, model = solvers.prepare(sk, ik.Position(t, site="right_hand"), None, arm)
        q0 = np.clip(model.q_from_pose(pose0)[0], model.lower, model.upper)
        q, n = seed.analytic_start(sk, tasks, model, q0)
        assert n == 1
        assert np.all(q >= model.lower) and np.all(q <= model.upper)
        # only the shoulder's three DOFs and the elbow's hinge moved
        moved = {model.dof_names[i] for i in np.flatnonzero(q != q0)}
        assert moved <= {"right_shoulder.flexion", "right_shoulder.twist", "right_shoulder.pivot",
                         "right_elbow.flexion"}
        # the same answer as the public two-bone solve; on target (Skeleton's own FK) unless a
        # limit clipped it
        ref, info = analytic.two_bone(sk, sk.defaults, "right_shoulder", "right_elbow", t, site="right_hand")
        np.testing.assert_allclose(model.pose_from_q(q[None])[0], ref, atol=1e-12)
        x = sk.site_positions(ref, ["right_hand"])[0]
        if not info["limited"]:
            assert np.linalg.norm(x - t) < 1e-9
            exact += 1
    assert exact >= 0.3 * len(targets)


def test_default_solve_starts_analytically_and_polishes(fig):
    sk = fig.skeleton
    arm, targets = _arm_targets(fig, 60)
    its, its_pose = [], []
    for t in targets:
        r = ik.solve(sk, ik.Position(t, site="right_hand"), dofs=arm)
        r_pose = ik.solve(sk, ik.Position(t, site="right_hand"), dofs=arm, start="pose")
        assert r.reached and r.start == "analytic"
        assert r_pose.reached and r_pose.start == "pose"
        assert np.all(r.pose >= sk.lower - 1e-12) and np.all(r.pose <= sk.upper + 1e-12)
        assert np.linalg.norm(sk.site_positions(r.pose, ["right_hand"])[0] - t) <= 1e-4 + 1e-12
        its.append(r.iterations)
        its_pose.append(r_pose.iterations)
    # the start does the travelling: far fewer iterations than from the rest pose
    assert np.median(its) <= 1 and np.median(its_pose) >= 3
    assert np.mean(its) < 0.5 * np.mean(its_pose)


def test_whole_body_reach_keeps_feet_and_starts_analytically(fig):
    sk = fig.skeleton
    feet0 = sk.site_positions(sk.defaults, ["left_sole", "right_sole"])
    rng = np.random.default_rng(11)
    for _ in range(12):
        P = sk.defaults.copy()
        idx = [i for i, d in enumerate(sk.dofs) if d.split(".")[0] in fig.chains["right_arm"] + fig.chains["left_arm"]]
        P[idx] = sk.lower[idx] + (sk.upper[idx] - sk.lower[idx]) * rng.random(len(idx))
        h = sk.site_positions(P, ["left_hand", "right_hand"])
        r = reach.reach(fig, {"left_hand": h[0], "right_hand": h[1]})
        assert r.reached and r.start == "analytic"
        feet = sk.site_positions(r.pose, ["left_sole", "right_sole"])
        assert np.max(np.linalg.norm(feet - feet0, axis=1)) <= 1e-4


def test_no_analytic_start_when_something_else_rides_the_limb(fig):
    sk = fig.skeleton
    arm, targets = _arm_targets(fig, 1)
    t = targets[0]
    # an orientation goal on the wrist sits on the shoulder's subtree: the step would move it
    ori = ik.Orientation(np.eye(3), site="right_hand")
    r = ik.solve(sk, [ik.Position(t, site="right_hand"), ori], dofs=arm)
    assert r.start == "pose"
    # already on target: nothing to place
    here = sk.site_positions(sk.defaults, ["right_hand"])[0]
    assert ik.solve(sk, ik.Position(here, site="right_hand"), dofs=arm).start == "pose"
    # with collision avoidance, a placed arm that would cut through the box is not used: the
    # solve slides around it from the pose as given
    box = ik.Box(centre=np.array([0.33, -0.2, 1.15]), half_extents=np.array([0.03, 0.1, 0.1]))
    r = reach.reach(fig, "right_hand", [0.45, -0.2, 1.15], keep_feet=False, spine=False, obstacles=[box])
    assert r.start == "pose"
    assert r.reached and r.penetration <= 1e-3


def test_analytic_start_with_collision_when_the_placed_limb_is_clear(fig):
    """An obstacle away from the placed arm keeps the analytic start; the result is the same
    reach as without the obstacle, and clear of it."""
    sk = fig.skeleton
    target = np.array([0.35, -0.35, 1.05])
    box = ik.Box(centre=np.array([0.3, 0.4, 1.0]), half_extents=np.array([0.1, 0.1, 0.1]))  # by the left side
    free = reach.reach(fig, "right_hand", target, keep_feet=False, spine=False)
    r = reach.reach(fig, "right_hand", target, keep_feet=False, spine=False, obstacles=[box])
    assert free.start == "analytic" and r.start == "analytic"
    assert r.reached and r.penetration == 0.0
    assert np.linalg.norm(sk.site_positions(r.pose, ["right_hand"])[0] - target) < 1e-3
    assert r.iterations <= free.iterations + 2


def test_start_option_is_validated(fig):
    sk = fig.skeleton
    with pytest.raises(UnknownNameError, match="analytic, pose"):
        ik.solve(sk, ik.Position([0.3, -0.3, 1.0], site="right_hand"), start="guess")


def test_wishes_get_iterations_once_the_goals_are_reached(fig):
    """A look-at is a wish (it does not decide ``reached``): a solve whose goals are reached at
    the start, analytically or because the hand is already there, still turns the head."""
    sk = fig.skeleton
    here = sk.site_positions(sk.defaults, ["right_hand"])[0]
    for target, start in ((here, "pose"), ([0.45, -0.25, 1.2], "analytic")):
        r = reach.reach(fig, "right_hand", target, look=True)
        assert r.reached and r.start == start
        assert r.residuals["look"] < np.radians(1)
        assert r.residuals["right_hand"] <= 1e-4
        assert r.residuals["pin:left_foot"] < 1e-4 and r.residuals["pin:right_foot"] < 1e-4
        # checked with Skeleton's own FK: the head's forward axis (+X), from between the eyes,
        # points at the target
        head = sk.fk(r.pose)[sk.joint_index("head")]
        eyes = sk.site_positions(r.pose, ["left_eye", "right_eye"]).mean(axis=0)
        to_target = np.asarray(target) - eyes
        assert head[:3, 0] @ to_target / np.linalg.norm(to_target) > np.cos(np.radians(1))


def test_frame_goals_start_from_their_position_part(fig):
    """A hand frame (position and orientation): the limb is placed on the position, the
    iterations turn the wrist; both parts end within tolerance."""
    sk = fig.skeleton
    arm = [d for d in sk.dofs if d.split(".")[0] in fig.chains["right_arm"]]
    idx = sk.dof_indices(arm)
    rng = np.random.default_rng(2)
    its = {"analytic": [], "pose": []}
    for _ in range(15):
        P = sk.defaults.copy()
        P[idx] = sk.lower[idx] + (sk.upper[idx] - sk.lower[idx]) * rng.random(len(idx))
        T = sk.site_transforms(P, ["right_hand"])[0]
        quat = Rotation.from_matrix(T[:3, :3]).as_quat(scalar_first=True)
        for start, iterations in its.items():
            r = ik.solve(sk, ik.Frame(T[:3, 3], quat, site="right_hand"), dofs=arm, start=start)
            assert r.reached and r.start == start
            got = sk.site_transforms(r.pose, ["right_hand"])[0]
            assert np.linalg.norm(got[:3, 3] - T[:3, 3]) <= 1e-4 + 1e-12
            assert Rotation.from_matrix(got[:3, :3] @ T[:3, :3].T).magnitude() <= 1e-3 + 1e-9
            iterations.append(r.iterations)
    assert np.mean(its["analytic"]) < np.mean(its["pose"])


def test_a_target_on_the_shoulder_centre_is_solved_not_raised(fig):
    """The two-bone step cannot aim at its own root's centre; the solve iterates instead."""
    sk = fig.skeleton
    arm = [d for d in sk.dofs if d.split(".")[0] in fig.chains["right_arm"]]
    shoulder = sk.fk(sk.defaults)[sk.joint_index("right_shoulder"), :3, 3]
    r = ik.solve(sk, ik.Position(shoulder, site="right_hand"), dofs=arm)
    assert r.start == "pose"
    assert np.all(np.isfinite(r.pose)) and not r.reached  # the hand cannot fold onto the shoulder
    with pytest.raises(SolverError, match="root joint"):
        analytic.two_bone(sk, sk.defaults, "right_shoulder", "right_elbow", shoulder, site="right_hand")


def test_batched_unreachable_targets_settle_early(fig):
    """A batched target that stops improving settles (and gets its restarts) instead of running
    every iteration: twice the arm's reach ends 'unreachable', well before the iteration cap."""
    sk = fig.skeleton
    arm = [d for d in sk.dofs if d.split(".")[0] in fig.chains["right_arm"]]
    shoulder = sk.fk(sk.defaults)[sk.joint_index("right_shoulder"), :3, 3]
    near = sk.site_positions(sk.defaults, ["right_hand"])[0] + [0.15, 0.0, 0.1]
    far = shoulder + np.array([1.4, -0.2, 0.0])  # about twice the arm's length away
    r = ik.solve(sk, ik.Position(np.stack([near, far]), site="right_hand"), dofs=arm, restarts=0,
                 max_iterations=200)
    assert r.reached[0] and not r.reached[1]
    assert r.why[1] in ("unreachable", "limits")
    assert r.iterations[1] < 80  # 98 without the stall rule (it ran until the step vanished)


def test_batched_analytic_start_equals_the_single_target_one(fig):
    """The vectorised two-bone step over a batch gives each target the start a single-target
    solve computes for it; the batched solve then reaches them all, from about one iteration."""
    sk = fig.skeleton
    arm, targets = _arm_targets(fig, 40, seed_=21)
    rng = np.random.default_rng(5)
    targets = np.concatenate([targets, rng.uniform([-0.3, -1.0, 0.2], [0.9, 0.6, 2.0], (20, 3))])
    tasks, pose0, F, model = solvers.prepare(sk, ik.Position(targets, site="right_hand"), None, arm)
    q0 = np.broadcast_to(np.clip(model.q_from_pose(pose0), model.lower, model.upper), (F, model.k)).copy()
    Q, n = seed.analytic_start_many(sk, tasks, model, q0)
    assert n == F
    for f, t in enumerate(targets):
        t1, _, _, m1 = solvers.prepare(sk, ik.Position(t, site="right_hand"), None, arm)
        q1, _ = seed.analytic_start(sk, t1, m1, q0[f])
        np.testing.assert_allclose(Q[f], q1, atol=1e-12)
    r = ik.solve(sk, ik.Position(targets[:40], site="right_hand"), dofs=arm)
    assert r.start == "analytic" and r.reached.all() and r.iterations.mean() < 2


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-2.0, 2.5), min_size=3, max_size=3))
def test_any_target_gives_a_finite_in_limit_pose(fig, xyz):
    """Near, far, behind, inside the body: the analytic start never breaks a solve."""
    sk = fig.skeleton
    arm = [d for d in sk.dofs if d.split(".")[0] in fig.chains["right_arm"]]
    r = ik.solve(sk, ik.Position(np.array(xyz), site="right_hand"), dofs=arm, max_iterations=30, restarts=0)
    assert np.all(np.isfinite(r.pose))
    assert np.all(r.pose >= sk.lower - 1e-12) and np.all(r.pose <= sk.upper + 1e-12)
    assert r.reached or r.why in ("unreachable", "limits", "singular", "iterations")


def test_batched_wishes_get_iterations_too(fig):
    """Batched: targets reached at the analytic start still turn the head to look at them."""
    T = np.array([[0.45, -0.25, 1.2], [0.35, -0.45, 0.9], [0.3, -0.1, 1.6]])
    r = reach.reach(fig, "right_hand", T, look=True)
    assert r.start == "analytic" and np.all(r.reached)
    assert np.all(np.asarray(r.residuals["look"]) < np.radians(1))
    assert np.all(np.asarray(r.residuals["right_hand"]) <= 1e-4)


def test_posture_dof_weights_hold_chosen_dofs_nearer_their_reference(fig):
    """Per-DOF posture weights (mink's per-DOF posture cost): a heavy weight on the clavicle keeps
    it nearer rest while the hand still reaches; all-ones weights are the uniform posture."""
    sk = fig.skeleton
    tgt = [0.45, -0.25, 1.2]
    cl = sk.dof_indices([d for d in sk.dofs if d.startswith("right_clavicle")])
    heavy = {sk.dofs[i]: 1000.0 for i in cl}
    plain = reach.reach(fig, "right_hand", tgt, start="pose")
    held = reach.reach(fig, "right_hand", tgt, start="pose", posture_dof_weights=heavy)
    assert plain.reached and held.reached
    assert np.abs(held.pose[cl]).sum() < 0.5 * np.abs(plain.pose[cl]).sum()
    ones = reach.reach(fig, "right_hand", tgt, start="pose", posture_dof_weights=np.ones(sk.n_dofs))
    np.testing.assert_allclose(ones.pose, plain.pose, atol=1e-12)
    # batched: the same weights through the batched step
    T = np.array([tgt, [0.35, -0.45, 0.9]])
    rb = reach.reach(fig, "right_hand", T, start="pose", posture_dof_weights=heavy)
    assert np.all(rb.reached)
    with pytest.raises(SolverError, match="right_clavicle.flexion"):
        reach.reach(fig, "right_hand", tgt, posture_dof_weights={"right_clavicle.flexion": -1.0})
    with pytest.raises(UnknownNameError):
        reach.reach(fig, "right_hand", tgt, posture_dof_weights={"right_clavicle.flex": 2.0})
    with pytest.raises(SolverError, match="not a finite weight"):
        reach.reach(fig, "right_hand", tgt, posture_dof_weights={"right_clavicle.flexion": "heavy"})
    with pytest.raises(SolverError, match="neither a mapping"):
        reach.reach(fig, "right_hand", tgt, posture_dof_weights="heavy")


def test_batched_analytic_start_with_collision_keeps_only_clear_placements(fig):
    """Batched, with a box: the target whose placed arm is clear starts there (0 iterations, as
    without the box); the one behind the box, whose placed forearm would cut through it, starts
    from the pose and slides around; both end reached and clear."""
    sk = fig.skeleton
    box = ik.Box(centre=np.array([0.33, -0.2, 1.15]), half_extents=np.array([0.03, 0.1, 0.1]))
    cm = ik.CollisionModel(sk, reach.body_capsules(fig, set(fig.chains["right_arm"])), [box],
                           self_collision=False)
    arm = reach.reach_dofs(fig, ["right_hand"], keep_feet=False, spine=False)
    targets = np.array([[0.3, -0.45, 0.95], [0.45, -0.2, 1.15]])
    r = ik.solve(sk, ik.Position(targets, site="right_hand"), dofs=arm, collision=cm)
    assert r.start == "analytic"
    assert r.reached.all() and np.all(r.penetration <= 1e-3)
    assert r.iterations[0] == 0 and r.iterations[1] > 0
    hands = sk.site_positions(r.pose, ["right_hand"])[:, 0]
    assert np.all(np.linalg.norm(hands - targets, axis=1) < 1e-3)


def test_compiled_two_bone_step_equals_the_python_core(fig):
    """The compiled step of the single-target start (kinematics.kernels._ik) gives the Python
    core's start (kinematics.ik.analytic.two_bone_core) on random arm starts and targets, both
    arms and legs of a whole-body reach included; the kernel is really used (the limbs pack)."""
    sk = fig.skeleton
    rng = np.random.default_rng(5)
    arm = sk.dof_indices([d for d in sk.dofs if d.split(".")[0] in fig.chains["right_arm"]])
    used = 0
    for i in range(40):
        pose = sk.defaults.copy()
        if i % 2:
            pose[arm] = sk.lower[arm] + (sk.upper[arm] - sk.lower[arm]) * rng.random(arm.size)
        hands = sk.site_positions(sk.defaults, ["left_hand", "right_hand"]) + rng.normal(0, 0.3, (2, 3))
        goal = {"right_hand": hands[1]} if i % 3 else {"left_hand": hands[0], "right_hand": hands[1]}
        tasks, dofs = reach.reach_tasks(fig, goal, keep_feet=i % 3 == 0, spine=i % 3 == 0, pose=pose)
        tasks, pose0, _F, model = solvers.prepare(sk, tasks, pose, dofs)
        q0 = np.clip(model.q_from_pose(pose0)[0], model.lower, model.upper)
        q_kernel, n_kernel = seed.analytic_start(sk, tasks, model, q0)
        packed = model.__dict__["_limb_packed"]
        used += sum(v is not None for v in packed.values())
        saved = dict(packed)
        packed.update({k: None for k in packed})  # the Python core for every limb
        try:
            q_core, n_core = seed.analytic_start(sk, tasks, model, q0)
        finally:
            packed.update(saved)
        assert n_kernel == n_core
        np.testing.assert_allclose(q_kernel, q_core, rtol=0, atol=1e-12)
    assert used >= 40
