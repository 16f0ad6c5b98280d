"""A bare skeleton (no figure): fixed or free base, hinges and slides, FK oracle, a run."""

import mujoco
import numpy as np
import pytest

from dynamics.inverse import inverse_dynamics
from dynamics.model import build_model
from dynamics.simulate import passive, replay
from kinematics.skeleton import Dof, Joint, Site, Skeleton


def arm():
    return Skeleton([
        Joint("base", None, offset=(0, 0, 1.0), dofs=[Dof("yaw", axis=(0, 0, 1))]),
        Joint("shoulder", "base", offset=(0, 0.1, 0), rest_rotation=(np.cos(0.2), 0, np.sin(0.2), 0),
              dofs=[Dof("pivot", axis=(1, 0, 0), lower=-1, upper=1), Dof("flexion", axis=(0, 1, 0))]),
        Joint("slider", "shoulder", offset=(0, 0, -0.3), dofs=[Dof("extend", "translation", axis=(0, 0, -1),
                                                                     lower=0.0, upper=0.2)]),
        Joint("elbow", "slider", offset=(0, 0, -0.05), dofs=[Dof("flexion", axis=(0, -1, 0))]),
    ], sites=[Site("hand", "elbow", offset=(0, 0, -0.25))])


def test_fixed_base_skeleton_matches_our_fk():
    sk = arm()
    fm = build_model(sk, floor=False)
    assert not fm.free_root and fm.model.nq == sk.n_dofs == fm.model.nu
    rng = np.random.default_rng(0)
    P = rng.uniform(-1, 1, (200, sk.n_dofs))
    P[:, sk.dof_index("slider.extend")] = rng.uniform(0, 0.2, 200)
    q = fm.to_qpos(P)
    assert np.array_equal(fm.from_qpos(q), P)
    assert np.abs(fm.joint_positions(q) - sk.joint_positions(P)).max() < 1e-12
    d = mujoco.MjData(fm.model)
    d.qpos[:] = q[7]
    mujoco.mj_kinematics(fm.model, d)
    assert np.allclose(d.site_xpos[fm.site_ids["hand"]], sk.site_positions(P[7], ["hand"])[0], atol=1e-12)


def test_bare_skeleton_runs_and_inverts():
    fm = build_model(arm(), floor=False)
    res = passive(fm, duration=0.5)
    assert np.isfinite(res.qpos).all() and res.contact_bodies == ()
    assert res.com.shape == (len(res.times), 3)
    t = np.linspace(0, 1, 11)
    ref = {"elbow.flexion": 0.5 * np.sin(3 * t), "shoulder.flexion": 0.2 * t}
    inv = inverse_dynamics(fm, ref, times=t)
    assert inv.root_wrench is None
    back = replay(fm, inv)
    assert np.abs(back.poses - inv.poses).max() < 1e-8
    rows = inv.strength()
    assert {r["dof"] for r in rows} == set(fm.actuated_dofs)
    assert all(r["limit_Nm"] is None for r in rows if r["dof"].startswith(("base", "slider")))


def test_skeleton_free_root_requires_the_pattern():
    from kinematics.errors import SkeletonError
    with pytest.raises(SkeletonError, match="free root"):
        build_model(arm(), free_root=True)
