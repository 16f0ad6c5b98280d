"""The compiled IK model against the skeleton's own FK and Jacobian (the oracle)."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from kinematics.ik.model import KinematicModel
from kinematics.skeleton import Dof, Joint, Site, Skeleton


def tree():
    """A small branching tree with translations, rest rotations and odd axes."""
    s = np.sqrt(0.5)
    return Skeleton([
        Joint("root", None, dofs=[Dof("tx", "translation", (1, 0, 0)), Dof("ty", "translation", (0, 1, 0)),
                                  Dof("yaw", axis=(0, 0, 1))]),
        Joint("a", "root", offset=(0.1, 0.0, 0.2), rest_rotation=(s, 0, s, 0),
              dofs=[Dof("p", axis=(1, 0, 0)), Dof("f", axis=(0, 1, 0)), Dof("t", axis=(0, 0, 1))]),
        Joint("b", "a", offset=(0.0, 0.0, 0.3), dofs=[Dof("f", axis=(0.6, 0.8, 0.0))]),
        Joint("c", "b", offset=(0.05, 0.0, 0.25), dofs=[Dof("s", "translation", (0, 0, 1)), Dof("f", axis=(0, 1, 0))]),
        Joint("d", "root", offset=(-0.1, 0.1, 0.0), dofs=[Dof("f", axis=(0, 1, 0)), Dof("p", axis=(1, 0, 0))]),
        Joint("e", "d", offset=(0.0, 0.2, -0.1)),
    ], sites=[Site("tip", "c", offset=(0.01, 0.02, 0.1))])


@given(st.integers(0, 10_000), st.integers(1, 4))
def test_model_matches_skeleton_fk_and_jacobian(seed, n):
    sk = tree()
    rng = np.random.default_rng(seed)
    poses = rng.uniform(-2, 2, (n, sk.n_dofs))
    # solve a random subset of DOFs; the rest come from the base pose
    active = np.sort(rng.choice(sk.n_dofs, size=rng.integers(1, sk.n_dofs + 1), replace=False))
    js = [sk.joint_index("c"), sk.joint_index("e")]
    m = KinematicModel(sk, js, active, poses) if _moves(sk, active, js) else None
    if m is None:
        return
    q = m.q_from_pose(poses)
    state = m.evaluate(q)
    W = np.asarray(sk.fk(poses))
    point = rng.normal(size=3) * 0.1
    for name in ("c", "e"):
        j = sk.joint_index(name)
        x, Jv, Jw = m.point_jacobian(state, j, point)
        ref_x = np.einsum("fij,j->fi", W[:, j, :3, :3], point) + W[:, j, :3, 3]
        Jref = np.asarray(sk.jacobian(poses, name, point))
        assert np.allclose(x, ref_x, atol=1e-12)
        assert np.allclose(Jv, Jref[:, :3][:, :, active], atol=1e-12)
        assert np.allclose(Jw, Jref[:, 3:][:, :, active], atol=1e-12)
        assert np.allclose(m.rotation(state, j), W[:, j, :3, :3], atol=1e-12)


def _moves(sk, active, joints):
    """Every solved DOF must move a task joint (the model refuses idle DOFs)."""
    anc = set()
    for j in joints:
        while j >= 0:
            anc.add(int(j))
            j = int(sk.parents[j])
    return all(int(sk.dof_joint[a]) in anc for a in active)


def test_single_and_batched_evaluation_agree():
    sk = tree()
    rng = np.random.default_rng(1)
    base = rng.uniform(-1, 1, sk.n_dofs)
    active = sk.dof_indices(["a.p", "a.f", "b.f", "c.s", "c.f"])
    m = KinematicModel(sk, [sk.joint_index("c")], active, base)
    q = rng.uniform(-1, 1, (3, len(active)))
    batched = m.evaluate(q)
    for i in range(3):
        one = m.evaluate(q[i:i + 1])
        j = sk.joint_index("c")
        assert np.allclose(one.rot[:, m.ext(j)], batched.rot[i:i + 1, m.ext(j)], atol=1e-14)
        assert np.allclose(one.axes, batched.axes[i:i + 1], atol=1e-14)
        assert np.allclose(one.pivots, batched.pivots[i:i + 1], atol=1e-14)
