"""kinematics.rotations against scipy and MuJoCo, plus hypothesis properties."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from kinematics import rotations as R
from kinematics.errors import KinetoscopeError, ShapeError, UnknownNameError

RNG = np.random.default_rng(20261213)


def random_quats(n, rng=RNG):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def same_rotation(a, b, atol=1e-12):
    """Quaternions a and b (..., 4) name the same rotation (q ~ -q)."""
    d = np.abs(np.sum(a * b, axis=-1))
    return np.allclose(d, 1.0, atol=atol)


# hypothesis: unit quaternions from four bounded floats, away from zero norm
_comp = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
unit_quat = (
    st.tuples(_comp, _comp, _comp, _comp)
    .filter(lambda c: np.linalg.norm(c) > 0.1)
    .map(lambda c: np.asarray(c) / np.linalg.norm(c))
)
unit_u = st.floats(0.0, 1.0, allow_nan=False)


# ------------------------------------------------------------------------------------------------
# Euler angles: scipy oracle for all 24 sequences
# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("order", R.EULER_ORDERS)
def test_euler_matches_scipy(order):
    angles = RNG.uniform(-np.pi, np.pi, size=(200, 3))
    q = R.quat_from_euler(angles, order)
    ref = Rotation.from_euler(order, angles).as_quat()[:, [3, 0, 1, 2]]
    assert same_rotation(q, ref)
    assert np.all(q[:, 0] >= 0)  # canonical
    qs = random_quats(200)
    e = R.euler_from_quat(qs, order)
    np.testing.assert_allclose(e, Rotation.from_quat(qs[:, [1, 2, 3, 0]]).as_euler(order), atol=1e-12)
    assert same_rotation(R.quat_from_euler(e, order), qs)


def test_intrinsic_is_reversed_extrinsic_and_degrees():
    a = RNG.uniform(-3, 3, size=(50, 3))
    assert same_rotation(R.quat_from_euler(a, "XYZ"), R.quat_from_euler(a[:, ::-1], "zyx"))
    # "XYZ" is Rx(a) Ry(b) Rz(c): a product of elementary rotations about x, then y, then z.
    qx = R.quat_from_axis_angle([1, 0, 0], a[:, 0])
    qy = R.quat_from_axis_angle([0, 1, 0], a[:, 1])
    qz = R.quat_from_axis_angle([0, 0, 1], a[:, 2])
    assert same_rotation(R.quat_from_euler(a, "XYZ"), R.quat_multiply(R.quat_multiply(qx, qy), qz))
    np.testing.assert_allclose(
        R.quat_from_euler(np.degrees(a), "ZYX", degrees=True), R.quat_from_euler(a, "ZYX"), atol=1e-14
    )
    np.testing.assert_allclose(
        R.euler_from_quat(R.quat_from_euler(a, "ZYX"), "ZYX", degrees=True),
        np.degrees(R.euler_from_quat(R.quat_from_euler(a, "ZYX"), "ZYX")),
    )


def test_euler_broadcasts_leading_dims():
    a = RNG.uniform(-1, 1, size=(4, 5, 3))
    q = R.quat_from_euler(a, "YXZ")
    assert q.shape == (4, 5, 4)
    np.testing.assert_allclose(R.euler_from_quat(q, "YXZ"), a, atol=1e-12)
    assert R.quat_from_euler([0.1, 0.2, 0.3], "xyz").shape == (4,)
    assert R.euler_from_quat(R.quat_identity(), "xyz").shape == (3,)


@pytest.mark.parametrize("order", ["XYZ", "zyx", "ZXZ", "yzy"])
def test_gimbal_lock_choice_is_deterministic(order):
    proper = order[0].lower() == order[2].lower()
    mid = 0.0 if proper else np.pi / 2
    q = R.quat_from_euler([0.3, mid, 0.5], order)
    e = R.euler_from_quat(q, order)
    assert e[2] == 0.0  # documented: the third angle is zeroed
    assert same_rotation(R.quat_from_euler(e, order), q)
    assert R.gimbal_lock_distance(q, order) < 1e-7
    assert R.is_gimbal_locked(q, order)
    # same again: no randomness, no state
    np.testing.assert_array_equal(R.euler_from_quat(q, order), e)
    far = R.quat_from_euler([0.3, np.pi / 2 if proper else 0.0, 0.5], order)
    np.testing.assert_allclose(R.gimbal_lock_distance(far, order), np.pi / 2, atol=1e-12)
    near = R.quat_from_euler([0.3, mid + 0.01, 0.5], order)
    np.testing.assert_allclose(R.gimbal_lock_distance(near, order), 0.01, atol=1e-9)


# ------------------------------------------------------------------------------------------------
# MuJoCo oracles
# ------------------------------------------------------------------------------------------------


def test_multiply_matches_mujoco():
    a, b = random_quats(100), random_quats(100)
    ours = R.quat_multiply(a, b)
    for i in range(100):
        ref = np.zeros(4)
        mujoco.mju_mulQuat(ref, a[i], b[i])
        np.testing.assert_allclose(ours[i], ref, atol=1e-15)


def test_matrix_matches_mujoco():
    q = random_quats(100)
    m = R.matrix_from_quat(q)
    for i in range(100):
        ref = np.zeros(9)
        mujoco.mju_quat2Mat(ref, q[i])
        np.testing.assert_allclose(m[i], ref.reshape(3, 3), atol=1e-15)


def test_axis_angle_matches_mujoco():
    axes = RNG.normal(size=(100, 3))
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    angles = RNG.uniform(-2 * np.pi, 2 * np.pi, size=100)
    ours = R.quat_from_axis_angle(axes, angles)
    for i in range(100):
        ref = np.zeros(4)
        mujoco.mju_axisAngle2Quat(ref, axes[i], angles[i])
        np.testing.assert_allclose(ours[i], ref, atol=1e-15)


def test_rotate_matches_mujoco_and_matrix():
    q = random_quats(50)
    v = RNG.normal(size=(50, 3))
    ours = R.quat_rotate(q, v)
    np.testing.assert_allclose(ours, np.einsum("nij,nj->ni", R.matrix_from_quat(q), v), atol=1e-14)
    for i in range(50):
        ref = np.zeros(3)
        mujoco.mju_rotVecQuat(ref, v[i], q[i])
        np.testing.assert_allclose(ours[i], ref, atol=1e-14)


# ------------------------------------------------------------------------------------------------
# conversions
# ------------------------------------------------------------------------------------------------


def test_matrix_round_trip_and_drift_repair():
    q = random_quats(200)
    m = R.matrix_from_quat(q)
    np.testing.assert_allclose(R.quat_from_matrix(m), R.quat_canonical(q), atol=1e-14)
    # A drifting matrix (e.g. after many float products) comes back to the nearest rotation.
    drift = m + 1e-5 * RNG.normal(size=m.shape)
    fixed = R.orthonormalize_matrix(drift)
    np.testing.assert_allclose(np.swapaxes(fixed, -1, -2) @ fixed, np.broadcast_to(np.eye(3), m.shape), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(fixed), 1.0, atol=1e-14)
    qd = R.quat_from_matrix(drift)
    assert np.max(R.quat_angle(qd, q)) < 1e-4
    np.testing.assert_allclose(np.linalg.norm(qd, axis=-1), 1.0, atol=1e-15)
    # 10,000 products of a rotation with itself accumulate drift; the repair removes it.
    step = R.matrix_from_quat(R.quat_from_axis_angle([1, 2, 3], 0.1))
    acc = np.eye(3)
    for _ in range(2000):
        acc = acc @ (step + 1e-9)
    qa = R.quat_from_matrix(acc)
    np.testing.assert_allclose(np.linalg.norm(qa), 1.0, atol=1e-15)


def test_bad_matrices_raise():
    with pytest.raises(ShapeError, match="det"):
        R.quat_from_matrix(np.diag([1.0, 1.0, -1.0]))  # a reflection
    with pytest.raises(ShapeError, match="not a rotation"):
        R.quat_from_matrix(2.0 * np.eye(3))
    with pytest.raises(ShapeError, match="not a rotation"):
        R.quat_from_matrix(np.eye(3) + 1e-4, orthonormalize=False)
    with pytest.raises(ShapeError, match=r"\(\.\.\., 3, 3\)"):
        R.quat_from_matrix(np.eye(4))


def test_rotvec_axis_angle_log_exp():
    q = random_quats(300)
    rv = R.rotvec_from_quat(q)
    np.testing.assert_allclose(rv, Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_rotvec(), atol=1e-12)
    assert same_rotation(R.quat_from_rotvec(rv), q)
    axis, angle = R.axis_angle_from_quat(q)
    assert np.all((angle >= 0) & (angle <= np.pi))
    np.testing.assert_allclose(np.linalg.norm(axis, axis=-1), 1.0)
    assert same_rotation(R.quat_from_axis_angle(axis, angle), q)
    # exp(log(q)) is q itself, sign included
    np.testing.assert_allclose(R.quat_exp(R.quat_log(q)), q, atol=1e-14)
    np.testing.assert_allclose(R.quat_exp(R.quat_log(-q)), -q, atol=1e-14)
    # identity and -identity, tiny angles
    np.testing.assert_array_equal(R.quat_log(R.quat_identity()), [0.0, 0.0, 0.0])
    np.testing.assert_allclose(R.quat_exp(R.quat_log([-1.0, 0, 0, 0])), [-1.0, 0, 0, 0], atol=1e-15)
    ax, an = R.axis_angle_from_quat(R.quat_identity())
    np.testing.assert_array_equal(ax, [1.0, 0.0, 0.0])
    assert an == 0.0
    tiny = R.quat_from_rotvec([1e-10, 0.0, 0.0])
    np.testing.assert_allclose(R.rotvec_from_quat(tiny), [1e-10, 0, 0], rtol=1e-12)


def test_scipy_boundary():
    q = random_quats(10)
    r = R.as_scipy(q)
    np.testing.assert_allclose(r.as_quat(), q[:, [1, 2, 3, 0]])
    np.testing.assert_allclose(R.from_scipy(r), q)
    np.testing.assert_allclose(R.from_scipy(R.as_scipy(q[0])), q[0])
    np.testing.assert_allclose(r.as_matrix(), R.matrix_from_quat(q), atol=1e-15)


def test_products_conjugate_inverse_canonical_angle():
    a, b, c = random_quats(20), random_quats(20), random_quats(20)
    np.testing.assert_allclose(
        R.quat_multiply(R.quat_multiply(a, b), c), R.quat_multiply(a, R.quat_multiply(b, c)), atol=1e-15
    )
    np.testing.assert_allclose(R.quat_multiply(a, R.quat_conjugate(a)), R.quat_identity(20), atol=1e-15)
    s = 3.0 * a
    np.testing.assert_allclose(R.quat_multiply(s, R.quat_inverse(s)), R.quat_identity(20), atol=1e-14)
    # Hamilton order: (a b) applies b first
    v = RNG.normal(size=(20, 3))
    np.testing.assert_allclose(
        R.quat_rotate(R.quat_multiply(a, b), v), R.quat_rotate(a, R.quat_rotate(b, v)), atol=1e-14
    )
    can = R.quat_canonical(-np.abs(a))
    assert np.all(can[:, 0] >= 0)
    np.testing.assert_array_equal(R.quat_canonical([0.0, 0.0, -0.6, 0.8]), [0.0, 0.0, 0.6, -0.8])
    ang = R.quat_angle(a, b)
    ref = (Rotation.from_quat(a[:, [1, 2, 3, 0]]).inv() * Rotation.from_quat(b[:, [1, 2, 3, 0]])).magnitude()
    np.testing.assert_allclose(ang, ref, atol=1e-12)
    np.testing.assert_allclose(R.quat_angle(a, -a), 0.0, atol=1e-7)
    # broadcasting: one quaternion against many vectors
    assert R.quat_rotate(a[0], v).shape == (20, 3)
    assert R.quat_multiply(a[:, None], b[None]).shape == (20, 20, 4)
    assert R.quat_identity((2, 3)).shape == (2, 3, 4)


def test_continuous_flips_hemisphere():
    q = random_quats(30)
    signs = RNG.choice([-1.0, 1.0], size=30)
    seq = R.slerp(q[0], q[1], np.linspace(0, 1, 30)) * signs[:, None]
    c = R.quat_continuous(seq)
    assert np.all(np.sum(c[1:] * c[:-1], axis=-1) >= 0)
    assert same_rotation(c, seq)
    np.testing.assert_array_equal(c[0], seq[0])


def test_bad_input_messages():
    with pytest.raises(UnknownNameError, match="did you mean") as exc:
        R.quat_from_euler([0, 0, 0], "XYx")
    assert "xyz" in str(exc.value) and "ZYZ" in str(exc.value)
    with pytest.raises(UnknownNameError):
        R.euler_from_quat(R.quat_identity(), "abc")
    with pytest.raises(ShapeError, match="zero quaternion"):
        R.matrix_from_quat([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ShapeError, match=r"index \(1,\)"):
        R.slerp(np.array([[1.0, 0, 0, 0], [2.0, 0, 0, 0]]), R.quat_identity(), 0.5)
    with pytest.raises(ShapeError, match=r"\(\.\.\., 4\)"):
        R.quat_multiply([1.0, 0.0, 0.0], R.quat_identity())
    with pytest.raises(ShapeError, match="non-finite"):
        R.quat_rotate([np.nan, 0, 0, 1], [1, 0, 0])
    with pytest.raises(ShapeError, match="zero rotation axis"):
        R.quat_from_axis_angle([0, 0, 0], 1.0)
    with pytest.raises(ShapeError):
        R.quat_normalize([0.0, 0, 0, 0])
    with pytest.raises(ShapeError):
        R.quat_inverse([0.0, 0, 0, 0])
    assert issubclass(ShapeError, KinetoscopeError) and issubclass(ShapeError, ValueError)
    # four-decimal input is accepted and renormalised
    np.testing.assert_allclose(np.linalg.norm(R.slerp([0.7071, 0.7071, 0, 0], R.quat_identity(), 0.3)), 1.0)


# ------------------------------------------------------------------------------------------------
# interpolation
# ------------------------------------------------------------------------------------------------


def test_slerp_matches_scipy_slerp():
    keys = random_quats(51)
    times = np.arange(51.0)
    u = RNG.uniform(0, 1, size=50)
    ours = R.slerp(keys[:-1], keys[1:], u)
    ref = Slerp(times, Rotation.from_quat(keys[:, [1, 2, 3, 0]]))(times[:-1] + u).as_quat()[:, [3, 0, 1, 2]]
    assert same_rotation(ours, ref, atol=1e-12)


def test_slerp_short_path_and_small_angle():
    q0 = R.quat_from_axis_angle([0, 0, 1], 0.0)
    q1 = R.quat_from_axis_angle([0, 0, 1], 3.0)
    mid_short = R.slerp(q0, -q1, 0.5)  # -q1: same rotation, opposite hemisphere
    assert same_rotation(mid_short, R.quat_from_axis_angle([0, 0, 1], 1.5))
    long = R.slerp(q0, -q1, 0.5, shortest=False)
    np.testing.assert_allclose(R.quat_angle(long), 2 * np.pi - 3.0 - (2 * np.pi - 3.0) / 2, atol=1e-12)
    # nearly identical keys: finite, unit, between them
    qa = R.quat_from_rotvec([0.3, 0.2, 0.1])
    qb = R.quat_from_rotvec([0.3 + 1e-12, 0.2, 0.1])
    out = R.slerp(qa, qb, np.linspace(0, 1, 5))
    assert np.all(np.isfinite(out))
    np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1.0, atol=1e-15)
    np.testing.assert_allclose(out, np.broadcast_to(qa, out.shape), atol=1e-11)
    np.testing.assert_allclose(R.slerp(qa, qa, 0.37), qa, atol=1e-15)
    n = R.nlerp(qa, R.quat_identity(), np.linspace(0, 1, 5))
    np.testing.assert_allclose(n[0], qa, atol=1e-15)
    np.testing.assert_allclose(n[-1], R.quat_identity(), atol=1e-15)


def test_slerp_broadcasting_shapes():
    q = random_quats(6).reshape(2, 3, 4)
    assert R.slerp(q[0, 0], q[0, 1], np.linspace(0, 1, 7)).shape == (7, 4)
    assert R.slerp(q[0], q[1], 0.5).shape == (3, 4)
    assert R.slerp(q[0], q[1], np.zeros((5, 3))).shape == (5, 3, 4)


@given(unit_quat, unit_quat, unit_u)
def test_slerp_unit_norm_and_endpoints(q0, q1, u):
    out = R.slerp(q0, q1, [0.0, u, 1.0])
    np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1.0, atol=1e-14)
    np.testing.assert_allclose(out[0], q0, atol=1e-12)
    assert same_rotation(out[2], q1, atol=1e-12)
    # the short path: never further than the endpoints' angle
    assert R.quat_angle(q0, out[1]) <= R.quat_angle(q0, q1) + 1e-9


@given(unit_quat, unit_quat)
def test_slerp_constant_angular_speed(q0, q1):
    total = R.quat_angle(q0, q1)
    u = np.linspace(0.0, 1.0, 11)
    path = R.slerp(q0, q1, u)
    steps = R.quat_angle(path[:-1], path[1:])
    np.testing.assert_allclose(steps, total / 10, atol=1e-7)
    np.testing.assert_allclose(R.quat_angle(q0, path), u * total, atol=1e-7)


@given(unit_quat, unit_quat)
def test_multiply_and_rotate_preserve_unit_norm(a, b):
    np.testing.assert_allclose(np.linalg.norm(R.quat_multiply(a, b)), 1.0, atol=1e-14)
    v = np.array([0.3, -1.2, 2.0])
    np.testing.assert_allclose(np.linalg.norm(R.quat_rotate(a, v)), np.linalg.norm(v), rtol=1e-14)


@given(st.lists(unit_quat, min_size=2, max_size=6), unit_u)
def test_squad_passes_through_keys(keys, u):
    keys = R.quat_continuous(np.array(keys))
    s = R.squad_control_points(keys)
    q0, q1, s0, s1 = keys[:-1], keys[1:], s[:-1], s[1:]
    np.testing.assert_allclose(R.squad(q0, q1, s0, s1, 0.0), q0, atol=1e-10)
    np.testing.assert_allclose(R.squad(q0, q1, s0, s1, 1.0), q1, atol=1e-10)
    mid = R.squad(q0, q1, s0, s1, u)
    np.testing.assert_allclose(np.linalg.norm(mid, axis=-1), 1.0, atol=1e-14)


def test_squad_is_c1_on_uniform_keys():
    keys = R.quat_continuous(R.quat_from_rotvec(RNG.uniform(-1, 1, size=(4, 3))))
    s = R.squad_control_points(keys)
    h = 1e-6
    # left derivative at key 1 (end of segment 0) vs right derivative (start of segment 1)
    left = (R.squad(keys[0], keys[1], s[0], s[1], 1.0) - R.squad(keys[0], keys[1], s[0], s[1], 1.0 - h)) / h
    right = (R.squad(keys[1], keys[2], s[1], s[2], h) - R.squad(keys[1], keys[2], s[1], s[2], 0.0)) / h
    np.testing.assert_allclose(left, right, atol=1e-4)
    # and without the control points (plain slerp per segment) the velocity jumps
    ls = (keys[1] - R.slerp(keys[0], keys[1], 1 - h)) / h
    rs = (R.slerp(keys[1], keys[2], h) - keys[1]) / h
    assert np.max(np.abs(ls - rs)) > 1e-2


@given(st.lists(unit_quat, min_size=2, max_size=5), unit_u)
def test_bezier_endpoints_and_norm(controls, u):
    c = R.quat_continuous(np.array(controls))
    out = R.quat_bezier(c, [0.0, u, 1.0])
    np.testing.assert_allclose(out[0], c[0], atol=1e-12)
    np.testing.assert_allclose(out[-1], c[-1], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1.0, atol=1e-14)


def test_bezier_degree_one_is_slerp_and_batches():
    q = random_quats(2)
    u = np.linspace(0, 1, 9)
    np.testing.assert_allclose(R.quat_bezier(R.quat_continuous(q), u), R.slerp(q[0], q[1], u), atol=1e-14)
    ctrl = R.quat_continuous(random_quats(4 * 5).reshape(5, 4, 4))
    assert R.quat_bezier(ctrl, np.full(5, 0.3)).shape == (5, 4)


def test_axis_angle_inbetweening():
    ax0, ax1 = np.array([1.0, 0, 0]), np.array([0.0, 1.0, 0])
    axis, angle = R.axis_angle_inbetween(ax0, 0.4, ax1, 1.2, np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(axis[0], ax0, atol=1e-15)
    np.testing.assert_allclose(axis[1], [np.sqrt(0.5), np.sqrt(0.5), 0], atol=1e-15)
    np.testing.assert_allclose(axis[2], ax1, atol=1e-15)
    np.testing.assert_allclose(angle, [0.4, 0.8, 1.2])
    q0 = R.quat_from_axis_angle(ax0, 0.4)
    q1 = R.quat_from_axis_angle(ax1, 1.2)
    u = np.linspace(0, 1, 21)
    ai = R.quat_axis_angle_inbetween(q0, q1, u)
    assert same_rotation(ai[0], q0) and same_rotation(ai[-1], q1)
    # not the great circle: it leaves slerp's path in between
    assert np.max(R.quat_angle(ai, R.slerp(q0, q1, u))) > 1e-2
    # same axis: both methods agree (angle interpolation about a fixed axis)
    qa = R.quat_from_axis_angle([0, 0, 1], 0.2)
    qb = R.quat_from_axis_angle([0, 0, 1], 1.4)
    assert same_rotation(R.quat_axis_angle_inbetween(qa, qb, u), R.slerp(qa, qb, u), atol=1e-12)
    # antiparallel axes take a deterministic perpendicular, results stay unit
    ax, _ = R.axis_angle_inbetween([0, 0, 1], 0.5, [0, 0, -1], 0.5, 0.5)
    np.testing.assert_allclose(np.linalg.norm(ax), 1.0)
    assert abs(ax[2]) < 1e-12


def test_aircraft_euler_vs_slerp():
    """Parent's aircraft keyed from Euler (90, 0, 0) to (0, 90, 90) degrees.

    Intrinsic XYZ (= fixed angles about z, y, x): the two keys are 90 degrees apart. (In fixed
    x-y-z angles the same numbers are exactly 180 degrees apart, where "the shortest rotation"
    is not unique, so that reading makes a poor test.)
    """
    e0, e1 = np.radians([90.0, 0.0, 0.0]), np.radians([0.0, 90.0, 90.0])
    u = np.linspace(0.0, 1.0, 401)
    euler_path = R.quat_from_euler((1 - u)[:, None] * e0 + u[:, None] * e1, "XYZ")
    q0, q1 = euler_path[0], euler_path[-1]
    slerp_path = R.slerp(q0, q1, u)
    euler_len = R.quat_angle(euler_path[:-1], euler_path[1:]).sum()
    slerp_len = R.quat_angle(slerp_path[:-1], slerp_path[1:]).sum()
    direct = R.quat_angle(q0, q1)
    np.testing.assert_allclose(direct, np.pi / 2, atol=1e-12)
    np.testing.assert_allclose(slerp_len, direct, rtol=1e-9)
    assert euler_len > 1.2 * slerp_len  # ~116 degrees of turning instead of 90
    # the Euler in-between swings far (> 30 degrees) from the great-circle orientation
    assert np.max(R.quat_angle(euler_path, slerp_path)) > np.radians(30)


def test_bezier_control_points_interpolate_and_c1():
    keys = R.quat_continuous(R.quat_from_rotvec(RNG.uniform(-1.2, 1.2, size=(5, 3))))
    a, b = R.quat_bezier_control_points(keys)

    def seg(n, u):
        return R.quat_bezier(np.stack([keys[n], a[n], b[n + 1], keys[n + 1]]), u)

    for n in range(4):
        np.testing.assert_allclose(seg(n, 0.0), keys[n], atol=1e-12)
        np.testing.assert_allclose(seg(n, 1.0), keys[n + 1], atol=1e-12)
    h = 1e-6
    for n in (1, 2, 3):
        left = (seg(n - 1, 1.0) - seg(n - 1, 1.0 - h)) / h
        right = (seg(n, h) - seg(n, 0.0)) / h
        np.testing.assert_allclose(left, right, atol=1e-4)


def test_quat_from_two_vectors():
    a = RNG.normal(size=(50, 3))
    b = RNG.normal(size=(50, 3))
    q = R.quat_from_two_vectors(a, b)
    np.testing.assert_allclose(
        R.quat_rotate(q, a / np.linalg.norm(a, axis=-1, keepdims=True)),
        b / np.linalg.norm(b, axis=-1, keepdims=True), atol=1e-14,
    )
    # shortest: the angle equals the angle between the vectors
    cosab = np.sum(a * b, axis=-1) / np.linalg.norm(a, axis=-1) / np.linalg.norm(b, axis=-1)
    np.testing.assert_allclose(R.quat_angle(q), np.arccos(cosab), atol=1e-7)
    flip = R.quat_from_two_vectors([0, 0, 1.0], [0, 0, -2.0])
    np.testing.assert_allclose(R.quat_rotate(flip, [0, 0, 1.0]), [0, 0, -1.0], atol=1e-15)


def test_non_broadcasting_shapes_raise_shape_error():
    with pytest.raises(ShapeError, match=r"slerp: leading dimensions do not broadcast \(q0 \(3,\), q1 \(3,\), u \(5,\)\)"):
        R.slerp(random_quats(3), random_quats(3), np.zeros(5))
    with pytest.raises(ShapeError, match="quat_multiply"):
        R.quat_multiply(random_quats(3), random_quats(2))
    with pytest.raises(ShapeError, match="quat_rotate"):
        R.quat_rotate(random_quats(3), np.zeros((2, 3)))


@given(unit_quat, st.sampled_from(R.EULER_ORDERS))
def test_euler_round_trip_and_ranges(q, order):
    e = R.euler_from_quat(q, order)
    assert same_rotation(R.quat_from_euler(e, order), q, atol=1e-10)
    assert np.all(np.abs(e[[0, 2]]) <= np.pi + 1e-12)
    if order[0].lower() == order[2].lower():
        assert -1e-12 <= e[1] <= np.pi + 1e-12
    else:
        assert abs(e[1]) <= np.pi / 2 + 1e-12
    assert 0.0 <= R.gimbal_lock_distance(q, order) <= np.pi / 2 + 1e-12


@given(unit_quat)
def test_matrix_round_trip_property(q):
    m = R.matrix_from_quat(q)
    np.testing.assert_allclose(m @ m.T, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(m), 1.0, atol=1e-14)
    np.testing.assert_allclose(R.quat_from_matrix(m), R.quat_canonical(q), atol=1e-14)


def test_skew_is_the_cross_product_and_the_one_kernel_is_used():
    from kinematics.ik import model as ik_model
    from kinematics.rotations import skew
    rng = np.random.default_rng(5)
    a, b = rng.normal(size=(2, 7, 3))
    np.testing.assert_allclose(skew(a) @ b[..., None], np.cross(a, b)[..., None], atol=1e-15)
    q = rng.normal(size=(7, 4)) * 3.0   # any norm: normalised first
    from scipy.spatial.transform import Rotation
    np.testing.assert_allclose(ik_model.matrix_from_wxyz(q),
                               Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix(), atol=1e-12)
    assert not hasattr(ik_model, "_skew")   # one implementation, in kinematics.rotations
