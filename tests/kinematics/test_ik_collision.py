"""Collision geometry against brute-force sampling, and avoidance on a small arm."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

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


@given(vec, vec)
def test_segment_box_distance_matches_sampling(a, b):
    box = ik.Box(np.array([0.1, -0.2, 0.0]), np.array([0.3, 0.2, 0.4]))
    s, d, n = _seg_box(a[None], b[None], box)
    u = np.linspace(0, 1, 2001)
    brute = np.min(_box_sdf(a + u[:, None] * (b - a), box)[0])
    assert abs(d[0] - brute) < 1e-3 * (1 + np.linalg.norm(b - a))
    assert abs(np.linalg.norm(n[0]) - 1) < 1e-9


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
