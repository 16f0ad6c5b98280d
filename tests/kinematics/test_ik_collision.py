"""Collision geometry against brute-force sampling, and avoidance on a small arm."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from kinematics import ik
from kinematics.ik.collision import _box_sdf, _seg_box, _seg_seg
from kinematics.skeleton import Dof, Joint, Skeleton

vec = st.lists(st.floats(-1, 1), min_size=3, max_size=3).map(np.array)


@given(vec, vec, vec, vec)
def test_segment_segment_distance_matches_sampling(p1, q1, p2, q2):
    s, t = _seg_seg(p1[None], q1[None], p2[None], q2[None])
    d = np.linalg.norm(p1 + s[0] * (q1 - p1) - p2 - t[0] * (q2 - p2))
    u = np.linspace(0, 1, 201)
    A = p1 + u[:, None] * (q1 - p1)
    B = p2 + u[:, None] * (q2 - p2)
    brute = np.min(np.linalg.norm(A[:, None] - B[None], axis=-1))
    assert d <= brute + 1e-9
    assert d >= brute - 0.02 * (np.linalg.norm(q1 - p1) + np.linalg.norm(q2 - p2)) - 1e-9


@given(vec, vec, st.sampled_from([0.0, 1e-9, 0.05, 1.0]), st.integers(0, 2**31 - 1))
def test_segment_box_distance_is_the_minimum_along_the_segment(a, b, scale, rot_seed):
    """The exact (candidate-point) minimum: never above the SDF at any of 2,001 samples, and
    below the best sample by at most the sample spacing / 2 (the SDF is 1-Lipschitz), for
    rotated boxes, segments through the box, points (zero length) and parallel edges."""
    R = Rotation.random(random_state=rot_seed).as_matrix() if rot_seed % 3 else None
    box = ik.Box(np.array([0.1, -0.2, 0.0]), np.array([0.3, 0.2, 0.4]), R)
    b = a + scale * (b - a)
    s, d, n = _seg_box(a[None], b[None], box)
    u = np.linspace(0, 1, 2001)
    brute = np.min(_box_sdf(a + u[:, None] * (b - a), box)[0])
    length = np.linalg.norm(b - a)
    assert d[0] <= brute + 1e-12
    assert d[0] >= brute - length / 4000 - 1e-12
    assert 0.0 <= s[0] <= 1.0
    d_at, n_at = _box_sdf((a + s[0] * (b - a))[None], box)
    assert abs(d_at[0] - d[0]) < 1e-12  # the distance is the SDF at the returned point
    assert abs(np.linalg.norm(n[0]) - 1) < 1e-9
    if d[0] > 1e-9:  # outside the normal is unique: from the box toward the point
        assert np.allclose(n[0], n_at[0], atol=1e-9)


def test_segment_box_distance_batched_matches_one_at_a_time():
    rng = np.random.default_rng(4)
    box = ik.Box(np.array([0.0, 0.1, 0.2]), np.array([0.05, 0.2, 0.1]), Rotation.random(random_state=1).as_matrix())
    a = rng.uniform(-0.5, 0.5, (40, 3))
    b = a + rng.uniform(-0.5, 0.5, (40, 3))
    s, d, n = _seg_box(a, b, box)
    R = box.rotation
    inside = 0
    for i in range(40):
        si, di, ni = _seg_box(a[i:i + 1], b[i:i + 1], box)
        # each segment's answer does not depend on the others (to the round-off of the batched
        # product into the box frame)
        assert abs(si[0] - s[i]) < 1e-9 and abs(di[0] - d[i]) < 1e-12
        if d[i] > 1e-9:  # outside, the normal is unique (from the box toward the point)
            assert np.allclose(ni[0], n[i], atol=1e-9)
            continue
        # Inside, the deepest point of a segment lies where two faces are equally near (the
        # minimum of the largest of linear pieces is where two cross), so the normal is any of
        # those faces' and round-off picks one: each answer must be the outward normal of a face
        # at the nearest distance from the point.
        inside += 1
        p = a[i] + s[i] * (b[i] - a[i])
        q = np.abs((p - box.centre) @ R) - box.half_extents
        nearest = np.flatnonzero(q >= q.max() - 1e-9)
        for normal in (ni[0], n[i]):
            k = int(np.argmax(np.abs(normal @ R)))
            assert k in nearest and np.isclose(abs(normal @ R[:, k]), 1.0, atol=1e-9)
            assert np.sign(normal @ R[:, k]) == np.sign((p - box.centre) @ R[:, k])
    assert inside > 0  # the case is exercised


def test_arm_avoids_sphere_obstacle():
    sk = Skeleton([
        Joint("shoulder", None, dofs=[Dof("z", axis=(0, 0, 1)), Dof("y", axis=(0, 1, 0))]),
        Joint("elbow", "shoulder", offset=(0.3, 0, 0), dofs=[Dof("z", axis=(0, 0, 1), lower=-2.6, upper=2.6)]),
        Joint("hand", "elbow", offset=(0.3, 0, 0)),
    ])
    body = [ik.Capsule("shoulder", np.zeros(3), np.array([0.3, 0, 0]), 0.03),
            ik.Capsule("elbow", np.zeros(3), np.array([0.3, 0, 0]), 0.03)]
    ball = ik.Sphere(np.array([0.25, 0.12, 0.0]), 0.06)
    plane = ik.Plane(np.array([0, 0, -0.2]), np.array([0, 0, 1.0]))
    cm = ik.CollisionModel(sk, body, [ball, plane], self_collision=False)
    target = np.array([0.2, 0.35, 0.0])
    free = ik.solve(sk, ik.Position(target, joint="hand"), pose=np.array([0.0, 0.0, 0.3]))
    r = ik.solve(sk, ik.Position(target, joint="hand"), pose=np.array([0.0, 0.0, 0.3]), collision=cm)
    assert r.penetration <= 1e-3
    assert r.reached and np.linalg.norm(sk.joint_positions(r.pose)[-1] - target) < 1e-3
    assert "penetration" in r.residuals and free.penetration == 0.0
