"""Joint-tree walks outside the FK engine were replaced by the engine (issue 21): same numbers.

Each test keeps the walk as it was written before the change as its oracle and compares the
engine's result with it to 1e-12, on trees with oblique axes, rest rotations and translations.
"""

import numpy as np
from hypothesis import given, settings

from kinematics.skeleton import Dof, Joint, Skeleton

from .test_fk_kernels import trees


def _old_rest_walk(sk: Skeleton) -> np.ndarray:
    """The rest-frame walk ``Skeleton._build_mirror`` made before issue 21 (J, 3, 3)."""
    rw = np.empty_like(sk._rest_mats)
    for i in range(sk.n_joints):
        p = sk.parents[i]
        rw[i] = sk._rest_mats[i] if p < 0 else rw[p] @ sk._rest_mats[i]
    return rw


@settings(max_examples=40, deadline=None)
@given(trees())
def test_rest_world_rotations_equal_the_old_walk(skel):
    np.testing.assert_allclose(skel.rest_world_rotations(), _old_rest_walk(skel), rtol=0, atol=1e-12)


def _mirrored_tilted_tree() -> Skeleton:
    """A left/right pair under tilted rest rotations (mirror images), so the mirror's signs depend
    on the composed rest frames."""
    def quat(axis, ang):
        a = np.asarray(axis, float) / np.linalg.norm(axis)
        return np.r_[np.cos(ang / 2), np.sin(ang / 2) * a]

    joints = [Joint("root", None, dofs=[Dof("tx", "translation", (1, 0, 0)), Dof("yaw", axis=(0, 0, 1))])]
    for side, s in (("left", 1.0), ("right", -1.0)):
        # mirror image of a rotation about (x, y, z) by a is about (-x, y, -z) by a
        joints.append(Joint(f"{side}_a", "root", (0.1, 0.2 * s, 0.0), rest_rotation=quat((s, 0.3, s * 0.2), 0.7),
                            dofs=[Dof("p", axis=(1, 0, 0)), Dof("f", axis=(0, 1, 0)), Dof("t", axis=(0, 0, 1))]))
        joints.append(Joint(f"{side}_b", f"{side}_a", (0.05, 0.1 * s, -0.3), rest_rotation=quat((s, -0.5, s), 0.4),
                            dofs=[Dof("f", axis=(0, 1, 0)), Dof("s", "translation", (0, 0, 1))]))
    return Skeleton(joints, mirror={"left_a": "right_a", "left_b": "right_b"})


def test_mirror_from_the_engine_matches_the_old_walk_and_reflects():
    sk = _mirrored_tilted_tree()
    np.testing.assert_allclose(sk.rest_world_rotations(), _old_rest_walk(sk), rtol=0, atol=1e-12)
    q = np.random.default_rng(3).uniform(-1, 1, (20, sk.n_dofs))
    perm = [sk.joint_index(sk.mirror[n]) for n in sk.joint_names]
    got = sk.joint_positions(sk.mirror_pose(q))[:, perm]
    np.testing.assert_allclose(got, sk.joint_positions(q) * [1, -1, 1], atol=1e-12)


def test_the_human_with_hands_rest_frames_and_mirror():
    from figures import human

    sk = human.build(hands=True).skeleton
    np.testing.assert_allclose(sk.rest_world_rotations(), _old_rest_walk(sk), rtol=0, atol=1e-12)
    q = sk.defaults + np.random.default_rng(0).uniform(-0.3, 0.3, (4, sk.n_dofs))
    perm = [sk.joint_index(sk.mirror[n]) for n in sk.joint_names]
    np.testing.assert_allclose(sk.joint_positions(sk.mirror_pose(q))[:, perm],
                               sk.joint_positions(q) * [1, -1, 1], atol=1e-12)


@settings(max_examples=20, deadline=None)
@given(trees())
def test_rest_world_rotations_are_the_engine_at_the_zero_pose(skel):
    """The rest frames are FK's rotations at the all-zero pose (every DOF at 0 is the identity)."""
    W = skel.fk(np.zeros(skel.n_dofs))
    np.testing.assert_allclose(skel.rest_world_rotations(), W[:, :3, :3], rtol=0, atol=1e-12)
