"""The single-target fast paths of kinematics.ik agree with the general ones (to round-off).

Oracles: the serial slot walk of ``KinematicModel.fk_one`` for its 4x4 homogeneous walk, the
batched ``KinematicModel.evaluate`` and ``_Problem.evaluate`` for the lean task rows, LAPACK
(``numpy.linalg.solve``) for the scalar 3x3 solve, and the general one-target loop for the
position-only loop.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from figures import human, reach
from kinematics import ik
from kinematics.errors import UnknownNameError
from kinematics.ik import iterate, problem, single


@pytest.fixture(scope="module")
def fig():
    return human.build()


def _whole_body(fig):
    sk = fig.skeleton
    h = sk.site_positions(sk.defaults, ["left_hand", "right_hand"]) + [0.2, 0.0, 0.2]
    tasks, dofs = reach.reach_tasks(fig, {"left_hand": h[0], "right_hand": h[1]})
    tasks, pose0, F, model = problem.prepare(sk, tasks, None, dofs)
    return iterate.Problem(model, tasks, F, None), pose0


def test_homogeneous_fk_matches_serial_walk(fig):
    prob, pose0 = _whole_body(fig)
    model = prob.model
    assert model._use_h  # the whole figure takes the 4x4 walk
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = model.q_from_pose(pose0)[0] + 0.4 * rng.standard_normal(model.k)
        a = model.fk_one(q)
        model._use_h = False
        try:
            b = model.fk_one(q)
        finally:
            model._use_h = True
        for x, y in zip(a, b):
            np.testing.assert_allclose(np.array(x), np.array(y), atol=1e-12)


def test_fk_one_matches_batched_evaluate(fig):
    prob, pose0 = _whole_body(fig)
    model = prob.model
    q = model.q_from_pose(pose0) + 0.3 * np.random.default_rng(2).standard_normal((2, model.k))
    st_b = model.evaluate(q)  # F = 2: the padded batched walk
    WR, WP, axes, pivots = model.fk_one(q[1])
    np.testing.assert_allclose(np.array(WR), st_b.rot[1], atol=1e-12)
    np.testing.assert_allclose(np.array(WP), st_b.pos[1], atol=1e-12)
    np.testing.assert_allclose(axes, st_b.axes[1], atol=1e-12)
    np.testing.assert_allclose(pivots, st_b.pivots[1], atol=1e-12)


def test_lean_rows_match_problem_evaluate(fig):
    prob, pose0 = _whole_body(fig)
    model = prob.model
    q = np.clip(model.q_from_pose(pose0)[0] + 0.2 * np.random.default_rng(3).standard_normal(model.k),
                model.lower, model.upper)
    levels, err2, ok, score, progress, resid = single._lean_evaluate(prob, q)
    model._use_h = False  # the reference goes through the batched ModelState path anyway
    try:
        _, ref_levels, ref_resid, ref_reached, ref_err2 = prob.evaluate(q[None], np.arange(1))
    finally:
        model._use_h = True
    assert len(levels) == len(ref_levels)
    for (J, e), (Jr, er, _) in zip(levels, ref_levels):
        np.testing.assert_allclose(J, Jr[0], atol=1e-12)
        np.testing.assert_allclose(e, er[0], atol=1e-12)
    for a, b in zip(err2, ref_err2):
        assert a == pytest.approx(float(np.ravel(b)[0]) if b is not None else 0.0, rel=1e-12, abs=1e-15)
    assert ok == bool(ref_reached[0])
    assert score == pytest.approx(float(prob.score[0]), rel=1e-12)
    assert progress == pytest.approx(float(prob.progress[0]), rel=1e-12)
    assert set(resid) == set(ref_resid)
    for key, v in resid.items():
        assert v == pytest.approx(float(ref_resid[key][0]), rel=1e-12, abs=1e-15)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-2, 2), min_size=12, max_size=12), st.floats(0, 1.0))
def test_solve3_matches_lapack(vals, lam2):
    M = np.array(vals[:9]).reshape(3, 3)
    A = M @ M.T + 1e-3 * np.eye(3)
    b = np.array(vals[9:])
    x = single._solve3(A, b, lam2)
    D = A + lam2 * np.eye(3)
    ref = np.linalg.solve(D, b)  # LAPACK
    scale = np.linalg.cond(D) * max(1.0, float(np.abs(ref).max()))
    np.testing.assert_allclose(x, ref, atol=1e-12 * scale)


def test_positions_loop_agrees_with_general_loop(fig):
    """The position-only loop reaches what the general one-target loop reaches (their active
    sets differ, so their paths may), and its pose is checked with Skeleton's own FK."""
    sk = fig.skeleton
    arm = [d for d in sk.dofs if d.split(".")[0] in fig.chains["right_arm"]]
    idx = sk.dof_indices(arm)
    rng = np.random.default_rng(4)
    for _ in range(8):
        P = sk.defaults.copy()
        P[idx] = sk.lower[idx] + (sk.upper[idx] - sk.lower[idx]) * rng.random(len(idx))
        target = sk.site_positions(P, ["right_hand"])[0]
        tasks, pose0, F, model = problem.prepare(sk, ik.Position(target, site="right_hand"), None, arm)
        prob = iterate.Problem(model, tasks, F, None)
        assert prob.positions_only and prob.lean
        q0 = np.clip(model.q_from_pose(pose0), model.lower, model.upper)
        qa, ia = single.attempt_positions(prob, q0, 60, 1e-3, 0.5)
        _qb, ib = single.attempt_one(prob, q0, np.arange(1), 60, 1e-3, 0.5)
        assert bool(ia["reached"][0]) == bool(ib["reached"][0])
        assert np.all(qa >= model.lower - 1e-12) and np.all(qa <= model.upper + 1e-12)
        got = sk.site_positions(model.pose_from_q(qa)[0], ["right_hand"])[0]
        err = float(np.linalg.norm(got - target))
        if ia["reached"][0]:  # the residual the loop reports is the true hand error
            reported = float(np.ravel(next(iter(ia["resid"][1].values())))[0])
            assert err == pytest.approx(reported, abs=1e-12)
            assert err <= 1e-4
        assert len(ia["history"]) == ia["iterations"][0]


@pytest.mark.parametrize("kw", [{"weight": 0.0}, {"weight": -1.0}, {"weight": float("nan")},
                                {"weight": float("inf")}, {"level": -1}, {"level": 1001},
                                {"level": True}, {"tolerance": -1e-3}, {"tolerance": float("nan")}])
def test_plain_float_task_arguments_are_still_checked(kw):
    """The constructors' fast path for plain floats and ints takes only valid values: every
    invalid one still gets the validators' error, naming the field."""
    with pytest.raises(ValueError, match="Position." + next(iter(kw))):
        ik.Position([0.1, 0.2, 0.3], site="right_hand", **kw)


def test_plain_float_task_arguments_match_the_checked_ones(fig):
    """The same values through the fast path (floats) and the checked path (numpy scalars)
    give the same task and the same solve."""
    sk = fig.skeleton
    target = np.array([0.35, -0.3, 1.25])
    fast = ik.Position(target, site="right_hand", weight=2.0, level=1, tolerance=1e-3)
    slow = ik.Position(target.tolist(), site="right_hand", weight=np.float64(2.0), level=np.int64(1),
                       tolerance=np.float64(1e-3))
    assert (fast.weight, fast.level, fast.tolerance) == (slow.weight, slow.level, slow.tolerance)
    assert type(slow.weight) is float and type(slow.level) is int
    np.testing.assert_array_equal(fast.target, slow.target)
    a, b = ik.solve(sk, fast), ik.solve(sk, slow)
    np.testing.assert_array_equal(a.pose, b.pose)
    with pytest.raises(UnknownNameError, match="no_such_joint"):
        ik.solve(sk, ik.Position(target, joint="no_such_joint"))
