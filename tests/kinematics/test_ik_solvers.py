"""IK solvers on small skeletons: every method, limits, priorities, batching, tracking, errors."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from kinematics import ik
from kinematics.errors import ShapeError, SolverError, UnknownNameError
from kinematics.skeleton import Dof, Joint, Skeleton


def chain(n=10, length=0.1, limit=None):
    """n links along +X, each joint a 3-DOF (z, y, x) ball, optionally limited."""
    lo, hi = (-limit, limit) if limit is not None else (-np.inf, np.inf)

    def dofs():
        return [Dof("rz", axis=(0, 0, 1), lower=lo, upper=hi), Dof("ry", axis=(0, 1, 0), lower=lo, upper=hi),
                Dof("rx", axis=(1, 0, 0), lower=lo, upper=hi)]

    js = [Joint("j0", None, dofs=dofs())]
    for i in range(1, n):
        js.append(Joint(f"j{i}", f"j{i - 1}", offset=(length, 0, 0), dofs=dofs()))
    js.append(Joint("tip", f"j{n - 1}", offset=(length, 0, 0)))
    return Skeleton(js)


def planar(limits=True):
    """A 3-link planar arm (rotations about Z) with optional limits."""
    lim = dict(lower=-np.radians(100), upper=np.radians(100)) if limits else {}
    return Skeleton([
        Joint("a", None, dofs=[Dof("r", axis=(0, 0, 1), **lim)]),
        Joint("b", "a", offset=(0.3, 0, 0), dofs=[Dof("r", axis=(0, 0, 1), **lim)]),
        Joint("c", "b", offset=(0.25, 0, 0), dofs=[Dof("r", axis=(0, 0, 1), **lim)]),
        Joint("tip", "c", offset=(0.15, 0, 0)),
    ])


def _bent_targets(sk, n, seed, scale=0.5):
    rng = np.random.default_rng(seed)
    P = np.zeros((n, sk.n_dofs))
    P.reshape(n, -1, 3)[..., :2] = rng.uniform(-scale, scale, (n, sk.n_dofs // 3, 2))
    return sk.joint_positions(P)[:, -1]


@pytest.mark.parametrize("method", ["ccd", "fabrik"])
def test_ccd_and_fabrik_converge_on_ten_links(method):
    sk = chain()
    for t in _bent_targets(sk, 4, seed=2):
        r = ik.solve(sk, ik.Position(t, joint="tip"), method=method)
        assert r.reached, r.summary()
        assert np.linalg.norm(sk.joint_positions(r.pose)[-1] - t) <= 1e-4


def test_fabrik_keeps_its_cones():
    sk = chain()
    cone = np.radians(25)
    rng = np.random.default_rng(4)
    for t in list(_bent_targets(sk, 2, seed=9, scale=0.3)) + [rng.normal(size=3) * 0.6]:
        r = ik.solve(sk, ik.Position(t, joint="tip"), method="fabrik", cone=cone, max_iterations=60)
        J = sk.joint_positions(r.pose)
        b = np.diff(J, axis=0)
        b /= np.linalg.norm(b, axis=1, keepdims=True)
        ang = np.arccos(np.clip(np.sum(b[1:] * b[:-1], 1), -1, 1))
        assert ang.max() <= cone + 1e-6
        assert np.arccos(np.clip(b[0, 0], -1, 1)) <= cone + 1e-6  # first bone vs its rest direction


@pytest.mark.parametrize("method", ["dls", "sdls", "pinv", "transpose"])
def test_jacobian_methods_converge(method):
    sk = chain(n=5)
    for t in _bent_targets(sk, 3, seed=1):
        r = ik.solve(sk, ik.Position(t, joint="tip"), method=method, max_iterations=600)
        assert r.reached, (method, r.summary())
        assert r.method == method and r.limits == "active-set+restarts"


def test_limits_inside_the_solve_and_no_nan():
    sk = planar()
    rng = np.random.default_rng(0)
    q = rng.uniform(sk.lower, sk.upper, (50, 3))
    targets = sk.joint_positions(q)[:, -1]
    r = ik.solve(sk, ik.Position(targets, joint="tip"))
    assert np.all(r.pose >= sk.lower - 1e-12) and np.all(r.pose <= sk.upper + 1e-12)
    assert r.success_rate == 1.0
    # degenerate: target on the base, far away, at the base of an unlimited arm
    for t in ([0, 0, 0.2], [5, 5, 0], [0, 0, 3]):
        r = ik.solve(planar(False), ik.Position(t, joint="tip"))
        assert np.all(np.isfinite(r.pose)) and np.isfinite(r.residuals["position:tip"])
        assert not r.reached and r.why in ("unreachable", "limits", "singular", "iterations")


def test_batched_equals_single():
    sk = chain(n=4)
    targets = _bent_targets(sk, 6, seed=3)
    rb = ik.solve(sk, ik.Position(targets, joint="tip"), restarts=0, start="pose")
    for i, t in enumerate(targets):
        # the same algorithm from the same start (a batched solve has no analytic start)
        r1 = ik.solve(sk, ik.Position(t, joint="tip"), restarts=0, start="pose")
        assert np.allclose(r1.pose, rb.pose[i], atol=1e-9)
        assert r1.iterations == rb.iterations[i]


def test_orientation_frame_and_aim_tasks():
    sk = chain(n=4, length=0.2)
    rng = np.random.default_rng(8)
    P = rng.uniform(-0.5, 0.5, sk.n_dofs)
    W = sk.fk(P)[-1]
    quat = Rotation.from_matrix(W[:3, :3]).as_quat()[[3, 0, 1, 2]]
    r = ik.solve(sk, ik.Frame(W[:3, 3], quat, joint="tip"))
    assert r.reached
    got = sk.fk(r.pose)[-1]
    assert np.allclose(got[:3, 3], W[:3, 3], atol=1e-4)
    assert Rotation.from_matrix(got[:3, :3] @ W[:3, :3].T).magnitude() < 1e-3
    r = ik.solve(sk, ik.Orientation(W[:3, :3], joint="tip"))
    assert r.reached and r.residuals["orientation:tip"] < 1e-3
    target = np.array([0.3, 0.5, 0.4])
    r = ik.solve(sk, ik.Aim(target, joint="tip", axis=(1, 0, 0)))
    got = sk.fk(r.pose)[-1]
    d = (target - got[:3, 3]) / np.linalg.norm(target - got[:3, 3])
    assert np.degrees(np.arccos(np.clip(got[:3, 0] @ d, -1, 1))) < 0.2


def test_strict_priority_keeps_the_top_level():
    """Two conflicting position tasks: the level-0 one is met exactly, the other as well as it can."""
    sk = chain(n=4, length=0.2)
    mid_target = np.array([0.2, 0.2, 0.0])
    r = ik.solve(sk, [ik.Position(mid_target, joint="j2", level=0),
                      ik.Position([0.0, 0.6, 0.3], joint="tip", level=1)], restarts=0)
    assert r.residuals["position:j2"] < 1e-5
    # same weights in one level: a compromise that misses the first target
    r2 = ik.solve(sk, [ik.Position(mid_target, joint="j2"), ik.Position([0.0, 0.6, 0.3], joint="tip")],
                  restarts=0)
    assert r2.residuals["position:j2"] > 1e-3


def test_pin_holds_and_weights_bias():
    sk = chain(n=4, length=0.2)
    start = np.full(sk.n_dofs, 0.1)
    r = ik.solve(sk, [ik.Pin(joint="j2", level=0), ik.Position([0.3, 0.4, 0.2], joint="tip", level=1)],
                 pose=start)
    before = sk.fk(start)[2]
    after = sk.fk(r.pose)[2]
    assert np.linalg.norm(after[:3, 3] - before[:3, 3]) < 1e-4
    assert np.allclose(after[:3, :3], before[:3, :3], atol=1e-3)


def test_center_of_mass_inside_support():
    sk = Skeleton([
        Joint("base", None, dofs=[Dof("f", axis=(0, 1, 0))]),
        Joint("top", "base", offset=(0, 0, 1.0)),
    ])
    masses, coms = {"base": 1.0}, {"base": np.array([0.0, 0.0, 0.5])}
    square = np.array([[0.1, -0.1], [0.2, -0.1], [0.2, 0.1], [0.1, 0.1]])
    r = ik.solve(sk, [ik.CenterOfMass(masses, coms, square, margin=0.0)])
    x = sk.fk(r.pose)[0, :3, :3] @ coms["base"]
    assert 0.1 - 1e-4 <= x[0] <= 0.2 + 1e-4
    assert r.reached


def test_track_is_warm_started_and_continuous():
    sk = chain(n=5)
    t = np.linspace(0, 1, 25)
    path = np.stack([0.3 + 0.05 * np.cos(2 * np.pi * t), 0.1 * np.sin(2 * np.pi * t), 0.05 * t], 1)
    r = ik.track(sk, [ik.Position(path, joint="tip")])
    assert r.pose.shape == (25, sk.n_dofs) and np.all(r.reached)
    assert np.max(np.abs(np.diff(r.pose, axis=0))) < 0.3
    assert np.median(r.iterations[1:]) <= 4


def test_errors_name_the_problem():
    sk = planar()
    with pytest.raises(UnknownNameError, match="did you mean 'dls'"):
        ik.solve(sk, ik.Position([0.3, 0, 0], joint="tip"), method="dsl")
    with pytest.raises(UnknownNameError, match="tpi"):
        ik.solve(sk, ik.Position([0.3, 0, 0], joint="tpi"))
    with pytest.raises(SolverError, match="no tasks"):
        ik.solve(sk, [])
    with pytest.raises(ShapeError):
        ik.Position([0.3, np.nan, 0], joint="tip")
    with pytest.raises(SolverError, match="weight"):
        ik.Position([0.3, 0, 0], joint="tip", weight=-1)
    with pytest.raises(SolverError, match="unknown option"):
        ik.solve(sk, ik.Position([0.3, 0, 0], joint="tip"), bogus=1)
    with pytest.raises(SolverError, match="disagree"):
        ik.solve(sk, [ik.Position(np.zeros((3, 3)), joint="tip"), ik.Position(np.zeros((4, 3)), joint="c")])


@given(st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi))
def test_unlimited_planar_reaches_any_reachable_point(a, b, c):
    sk = planar(False)
    t = sk.joint_positions(np.array([a, b, c]))[-1]
    r = ik.solve(sk, ik.Position(t, joint="tip"))
    assert r.reached


@pytest.mark.parametrize("method, option, value", [
    ("ccd", "collision", "not a collision model"),
    ("ccd", "restarts", 3),
    ("ccd", "seed", 1),
    ("ccd", "damping", 0.1),
    ("ccd", "start", "pose"),
    ("fabrik", "restarts", 4),
    ("fabrik", "collision", object()),
    ("fabrik", "seed", 0),
    ("two_bone", "damping", 1e-3),
    ("two_bone", "start", "analytic"),
    ("two_bone", "max_iterations", 10),
    ("two_bone", "restarts", 0),
    ("sdls", "damping", 0.1),       # only dls damps
    ("pinv", "mu", 0.2),
    ("dls", "cone", 0.5),           # a fabrik option
])
def test_options_a_method_does_not_use_are_refused_by_name(method, option, value):
    sk = planar()
    with pytest.raises(SolverError, match=f"{method!r} got .*{option}"):
        ik.solve(sk, ik.Position([0.3, 0.2, 0], joint="tip"), method=method, **{option: value})


def test_options_a_method_uses_are_accepted():
    sk = planar()
    t = ik.Position([0.3, 0.2, 0], joint="tip")
    assert ik.solve(sk, t, method="ccd", max_iterations=50, tolerance=1e-4).reached
    assert ik.solve(sk, t, method="fabrik", max_iterations=50).reached
    assert ik.solve(sk, t, method="dls", restarts=0, seed=3, damping=1e-3, mu=0.5, start="pose").reached


def test_track_refuses_damping_for_methods_that_do_not_damp():
    sk = planar()
    t = ik.Position(np.array([[0.3, 0.2, 0.0], [0.31, 0.2, 0.0]]), joint="tip")
    with pytest.raises(SolverError, match="'pinv' got option.*damping"):
        ik.track(sk, t, method="pinv", damping=0.1)
    assert ik.track(sk, t, method="dls", damping=1e-3, mu=0.5).reached.all()
