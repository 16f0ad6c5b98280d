"""Comparison metrics, ground geometry and inverse dynamics against independent oracles."""

import json

import mujoco
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from dynamics.compare import com_positions, compare, support_margin
from dynamics.demo import SINK, wave_clip
from dynamics.ground import lowest_points
from dynamics.inverse import inverse_dynamics, load_strength, strength_limits
from dynamics.simulate import lowest_point, track


def _poses(sk, n, seed):
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(sk.lower), sk.lower, -1.0)
    hi = np.where(np.isfinite(sk.upper), sk.upper, 1.0)
    return rng.uniform(lo, hi, (n, sk.n_dofs))


def test_com_matches_mujoco_subtree_com(figure, fm):
    P = _poses(figure.skeleton, 20, 5)
    ours = com_positions(figure, P)
    d = mujoco.MjData(fm.model)
    for f, q in enumerate(fm.to_qpos(P)):
        d.qpos[:] = q
        mujoco.mj_kinematics(fm.model, d)
        mujoco.mj_comPos(fm.model, d)
        # MuJoCo's whole-body COM includes the placeholder masses of segment-less bodies
        assert np.allclose(ours[f], d.subtree_com[0], atol=2e-4)


def test_lowest_points_match_mujoco_geoms(figure, fm):
    P = _poses(figure.skeleton, 20, 6)
    ours = lowest_points(figure, P).min(axis=1)
    d = mujoco.MjData(fm.model)
    for f, q in enumerate(fm.to_qpos(P)):
        d.qpos[:] = q
        mujoco.mj_kinematics(fm.model, d)
        assert ours[f] == pytest.approx(lowest_point(fm.model, d), abs=1e-9)


@given(st.integers(0, 2**31 - 1))
def test_support_margin_matches_exact_polygon_distance(seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-0.2, 0.2, (12, 2))
    hull = ConvexHull(pts)
    com = rng.uniform(-0.3, 0.3, 2)
    inside = np.all(hull.equations[:, :2] @ com + hull.equations[:, 2] <= 0)
    if inside:
        exact = -np.max(hull.equations[:, :2] @ com + hull.equations[:, 2])
    else:
        v = pts[hull.vertices]
        a, b = v, np.roll(v, -1, axis=0)
        u = np.clip(np.sum((com - a) * (b - a), axis=1) / np.sum((b - a) ** 2, axis=1), 0, 1)
        exact = -np.min(np.linalg.norm(a + u[:, None] * (b - a) - com, axis=1))
    P = np.concatenate([pts, np.zeros((12, 1))], axis=1)[None]
    got = support_margin(P, np.ones((1, 12), bool), np.array([[*com, 1.0]]))[0]
    assert got == pytest.approx(exact, abs=2e-3 * 0.4)
    assert np.isnan(support_margin(P, np.zeros((1, 12), bool), np.array([[*com, 1.0]]))[0])


def test_static_inverse_dynamics_equals_gravity_jacobian_transpose(figure, fm):
    """Holding the right arm out: mj_inverse's arm torques equal -sum_i m_i J_i^T g (our FK)."""
    sk = figure.skeleton
    pose = sk.pose({"right_shoulder.pivot": 90.0, "right_elbow.flexion": 30.0}, degrees=True)
    inv = inverse_dynamics(fm, np.tile(pose, (5, 1)), fps=100)
    g = np.array([0.0, 0.0, -9.81])
    tau = np.zeros(sk.n_dofs)
    for s in figure.segments.values():
        J = sk.jacobian(pose, s.joint, point=s.com)
        tau -= s.mass * (J[:3].T @ g)
    arm = [n for n in fm.actuated_dofs if n.startswith(("right_clavicle", "right_shoulder", "right_elbow",
                                                       "right_wrist"))]
    got = inv.joint_torques[0, [fm.actuated_dofs.index(n) for n in arm]]
    want = tau[[sk.dof_index(n) for n in arm]]
    assert np.abs(want).max() > 5.0  # N m: the shoulder really holds the arm
    assert np.allclose(got, want, atol=1e-3 * np.abs(want).max())


def test_strength_table_has_a_source_and_scales_with_mass():
    table = load_strength()
    assert "Sarabon" in table["source"] or "Harbo" in table["source"]
    lim70 = strength_limits(["left_knee.flexion", "pelvis.tx"], 70.0)
    assert np.allclose(lim70[0], np.array(table["joints"]["knee"]["flexion"]) * 70.0)
    assert np.isnan(lim70[1]).all()
    assert np.allclose(strength_limits(["left_knee.flexion"], 35.0)[0], lim70[0] / 2)


def test_compare_report_is_json_and_tracks_the_demo(fm_pd, figure, clip):
    fm = fm_pd
    inv = inverse_dynamics(fm, clip)
    res = track(fm, clip, feedforward=True, controller="pd", root="assisted")
    cmp = compare(res, inv)
    text = cmp.to_json()
    rep = json.loads(text)
    assert rep["angle_error_deg"]["rms"] <= 0.5
    for eff in ("left_hand", "right_hand", "left_foot", "right_foot", "head"):
        assert rep["effector_drift_m"][eff]["max"] < 1e-3
    # keys sit SINK into the floor; in-betweens may dip a little deeper
    assert -0.003 < rep["floor_penetration_keyframed_m"]["figure_min_z"] <= -SINK + 1e-9
    assert rep["com_support"]["keyframed"]["frames_outside"] == 0
    assert rep["com_support"]["keyframed"]["min_margin_m"] > 0
    ratios = [r["ratio"] for r in rep["strength"] if r["ratio"] is not None]
    assert ratios == sorted(ratios, reverse=True) and ratios[0] > 0.1
    assert set(rep["strength_exceeded"]) == {r["dof"] for r in inv.strength() if r["ratio"] and r["ratio"] > 1}
    assert rep["root_residual"]["force_rms_N"] > 0
    assert rep["jerk"]["joint_rms_rad_s3"]["keyframed"] > 0
    assert rep["torque"]["inverse_dynamics"]["peak_Nm"] == pytest.approx(rep["torque"]["simulated"]["peak_Nm"],
                                                                          rel=0.02)
    plots = cmp.plots_json()
    json.dumps(plots)
    assert len(plots["times"]) == len(res.times) == len(plots["angle_error_rms_deg"])


def test_compare_reports_keyframed_penetration_and_sliding(fm_pd, figure):
    fm = fm_pd
    clip = wave_clip(figure, duration=1.5, sink=0.006)  # keys sink the lowest volume 6 mm
    res = track(fm, clip, feedforward=False, controller="pd", root="assisted")
    low = lowest_points(figure, res.reference_poses)  # checked against MuJoCo's geoms above
    feet = [i for i, s in enumerate(figure.segments.values()) if s.joint.endswith(("_ankle", "_toe"))
            and s.joint.startswith("left_")]
    rep = compare(res).report
    assert rep["floor_penetration_keyframed_m"]["figure_min_z"] == pytest.approx(low.min(), abs=1e-12)
    assert rep["feet"]["left_foot"]["max_penetration_keyframed_m"] == pytest.approx(-low[:, feet].min(), abs=1e-12)
    assert rep["feet"]["left_foot"]["max_penetration_keyframed_m"] > 0.003
    # the feet stay below the contact height all along, so sliding is the sole's whole horizontal path
    assert rep["feet"]["left_foot"]["contact_fraction_keyframed"] == 1.0
    xy = figure.skeleton.site_positions(res.reference_poses, [figure.effectors["left_foot"]])[:, 0, :2]
    path = np.linalg.norm(np.diff(xy, axis=0), axis=1).sum()
    assert rep["foot_sliding_m"]["left_foot"]["keyframed_m"] == pytest.approx(path, rel=1e-9)
    assert path > 1e-4  # the library poses bend the knees differently: keyframed feet slide
    assert rep["angle_error_deg"]["rms"] > 0.5  # no feed-forward: larger, and reported
