"""The passive figure falls like a body: impacts within 1 cm of the floor at every step, joint
groups within their anatomical range, collapsing at the knees and hips."""

import mujoco
import numpy as np
import pytest

from dynamics.ground import lowest_points
from dynamics.groups import JOINT_GROUPS, group_angles, group_excess
from dynamics.simulate import passive


@pytest.mark.parametrize("drop", [0.0, 1.0])
def test_ragdoll_impacts_within_1cm_and_groups_within_range(figure, fm, drop):
    res = passive(fm, figure.pose("relaxed_stand"), duration=1.6, drop_height=drop)
    P = res.poses  # every simulation step
    assert np.allclose(np.diff(res.times), 0.001)  # the passive step (dynamics.simulate.PASSIVE_MAX_TIMESTEP)
    assert max(group_excess(figure.skeleton, P).values()) <= 5.0
    sk = figure.skeleton
    knees = np.degrees(P[:, [sk.dof_index("left_knee.flexion"), sk.dof_index("right_knee.flexion")]])
    hips = np.degrees(np.stack([group_angles(sk, P)[f"{s} hip flexion"] for s in ("left", "right")], axis=1))
    low = lowest_points(figure, P).min(axis=1)
    assert low.min() >= -0.01
    touch = np.flatnonzero(low < 1e-3)[0]  # the feet on the floor (a drop falls first)
    z = res.qpos[:, 2]
    down = touch + np.flatnonzero(z[touch:] < z[touch] - 0.3)[0]  # then the pelvis 30 cm down
    # it collapses at the knees and hips (a person buckles; not a plank folding at the hips):
    # both knees and both hips well bent by the time the pelvis has dropped 30 cm, the knees bent
    # before the hips fold past 90 degrees, the pelvis near the floor at the end
    assert (knees[down] > 45).all() and (hips[down] > 30).all()
    assert (knees.max(axis=0) > 90).all()
    assert res.qpos[-1, 2] < 0.3


def test_group_excess_counts_the_sum(figure):
    sk = figure.skeleton
    p = np.array(sk.defaults, float)
    for i in range(1, 6):
        p[sk.dof_index(f"vertebra_{i}.flexion")] = np.radians(18.0)  # 90 deg in total
    assert group_excess(sk, p)["trunk flexion"] == pytest.approx(90.0 - JOINT_GROUPS["trunk flexion"].upper)
    assert group_excess(sk, sk.defaults)["trunk flexion"] == 0.0
    # straight leg raised 100 deg: 10 past the hamstrings; with the knee bent 90, inside
    p = np.array(sk.defaults, float)
    p[sk.dof_index("left_thigh.flexion")] = np.radians(100.0)
    assert group_excess(sk, p)["left hamstrings"] == pytest.approx(10.0)
    p[sk.dof_index("left_knee.flexion")] = np.radians(90.0)
    assert group_excess(sk, p)["left hamstrings"] == 0.0


def test_hip_group_angle_is_the_femur_on_the_pelvis(figure, fm):
    """Oracle: MuJoCo's body frames. The group's angle is the femur's sagittal angle to the pelvis."""
    sk = figure.skeleton
    m, d = fm.model, mujoco.MjData(fm.model)
    rng = np.random.default_rng(1)
    for _ in range(5):
        p = np.array(sk.defaults, float)
        p[sk.dof_index("left_hip.flexion")] = rng.uniform(-0.17, 0.17)
        p[sk.dof_index("left_thigh.flexion")] = rng.uniform(-0.2, 2.0)
        d.qpos[:] = fm.to_qpos(p)
        mujoco.mj_kinematics(m, d)
        pelvis = d.xmat[fm.body_ids["pelvis"]].reshape(3, 3)
        femur = d.xpos[fm.body_ids["left_knee"]] - d.xpos[fm.body_ids["left_thigh"]]
        f0 = np.array(sk.defaults, float)
        d.qpos[:] = fm.to_qpos(f0)
        mujoco.mj_kinematics(m, d)
        rest = d.xpos[fm.body_ids["left_knee"]] - d.xpos[fm.body_ids["left_thigh"]]
        a, b = pelvis.T @ femur, pelvis.T @ rest  # in the pelvis frame (the default pelvis is the same)
        ang = np.arctan2(a[0], -a[2]) - np.arctan2(b[0], -b[2])  # forward from hanging: flexion
        assert group_angles(sk, p)["left hip flexion"][0] == pytest.approx(ang, abs=1e-6)


def test_demo_scene_passive_metrics_are_measured_every_step(tmp_path):
    """``kinetoscope simulate data/scenes/demo.yaml --mode passive``: its figure (hands and all),
    its first pose, its length; the JSON's penetration and group excess are the per-step ones.
    The copy draws volumes instead of the skin (a drawing setting: the same bodies, 25x faster to
    load)."""
    from kinematics.data import data_path
    from kinetoscope.physics import metrics, simulate_poses
    from kinetoscope.scene import load_scene
    text = data_path("scenes", "demo.yaml").read_text()
    assert "representation: surface" in text
    (tmp_path / "demo.yaml").write_text(text.replace("representation: surface", "representation: volume"))
    scene = load_scene(tmp_path / "demo.yaml")
    t = scene.times()
    p0, _ = scene.poses(t[:1])
    run = simulate_poses(scene, t, np.repeat(p0, len(t), axis=0), mode="passive")
    out = metrics(run)
    steps = run.result.poses
    assert len(steps) > 6000  # every 1 ms step of the 6.5 s, not the 24 fps frames
    low = lowest_points(scene.figure, steps).min()
    assert out["max_floor_penetration_m"] == pytest.approx(max(0.0, -low), abs=1e-12)
    assert out["max_floor_penetration_m"] <= 0.01
    assert out["rom_excess_by_group_deg"] == group_excess(scene.figure.skeleton, steps)
    assert out["max_group_excess_deg"] <= 5.0 and out["fell"]
