"""Inverse dynamics, honest: rigid-body torques apart from the model's damping and armature,
self-contacts off by default, keyframed interpenetration reported."""

import copy

import mujoco
import numpy as np

from dynamics.inverse import inverse_dynamics
from dynamics.model import build_model


def test_rigid_torques_equal_mj_inverse_with_damping_and_armature_zeroed(figure, clip):
    fm = build_model(figure)
    fm.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)  # the floor's soft forces
    inv = inverse_dynamics(fm, clip, duration=0.5)
    assert np.abs(inv.sim_torques).max() > 1.0  # the damping term is not negligible
    m0 = copy.copy(fm.model)
    m0.dof_damping[:] = 0.0
    m0.dof_armature[:] = 0.0
    # as inverse_dynamics' defaults: no joint limits, no servos (whose kv enters the implicit step)
    m0.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_LIMIT) | int(mujoco.mjtDisableBit.mjDSBL_ACTUATION)
    d = mujoco.MjData(m0)
    h = m0.opt.timestep
    ref = np.empty_like(inv.rigid_torques)
    for k in range(len(ref)):  # the oracle: MuJoCo's inverse on the stripped copy
        d.qpos[:] = inv.qpos[k]
        d.qvel[:] = inv.qvel[k]
        d.qacc[:] = (inv.qvel[k + 1] - inv.qvel[k]) / h
        mujoco.mj_inverse(m0, d)
        ref[k] = d.qfrc_inverse[fm.pose_map.act_dofadr]
    scale = np.abs(ref).max()
    assert np.abs(inv.rigid_torques - ref).max() <= 1e-6 * scale
    assert np.allclose(inv.joint_torques, inv.rigid_torques + inv.sim_torques)
    # strength is judged on the rigid-body part
    row = next(r for r in inv.strength() if r["dof"] == "neck.twist")
    assert abs(row["peak_Nm"]) == np.abs(inv.rigid_torques[:, fm.actuated_dofs.index("neck.twist")]).max()


def test_hand_keyed_into_the_head_is_reported_not_a_torque(figure, fm):
    sk = figure.skeleton
    pose = figure.pose("relaxed_stand").copy()
    for dof, deg in (("right_shoulder.flexion", 40), ("right_shoulder.pivot", -40), ("right_elbow.flexion", 140),
                     ("right_shoulder.twist", 80)):
        pose[sk.dof_index(dof)] = np.radians(deg)
    pose, _ = sk.clamp(pose)
    P = np.tile(pose, (20, 1))
    inv = inverse_dynamics(fm, P, fps=100)
    hits = [e for e in inv.interpenetration if e["bodies"] == ["head", "right_wrist"]]
    assert hits and hits[0]["max_depth_m"] > 0.01 and hits[0]["frames_s"][0] == 0.0
    on = inverse_dynamics(fm, P, fps=100, self_contacts=True)
    k = fm.actuated_dofs.index("right_shoulder.flexion")
    assert not inv.self_contacts and on.self_contacts
    # with self-contacts on, the head's push on the hand reads as a large shoulder torque
    assert np.abs(on.rigid_torques[:, k]).max() > 2 * np.abs(inv.rigid_torques[:, k]).max()
    assert inv.report()["interpenetration"][0]["bodies"] == ["head", "right_wrist"]
