"""The whole-body controller on the free-root figure: standing, tracking, pushes, the QP's physics,
the contact schedule, the cheat report and bad input. Short runs (1-2 s of simulated time each)."""

import mujoco
import numpy as np
import pytest

from dynamics.ground import stand_on_floor
from dynamics.simulate import Push, track
from dynamics.wbc import (
    ContactOverride,
    WBCGains,
    apply_overrides,
    derive_schedule,
    feet_of,
)
from dynamics.wbc.cheat import cheat_report
from dynamics.wbc.controller import reference_derivatives, skew_rows
from dynamics.wbc.qp import QPSetup, Task, assemble, solve
from dynamics.wbc.support import clip_to_polygon, convex_hull
from kinematics.errors import LimitError, UnknownNameError


def _standing(figure, sink=0.001):
    return stand_on_floor(figure, figure.pose("relaxed_stand"), sink)


def _feet_xy(res, figure):
    sk = figure.skeleton
    P = sk.joint_positions(res.poses[::10])
    return np.stack([P[:, sk.joint_index(j), :2] for j in ("left_ankle", "right_ankle")], 1)


def test_free_root_wbc_tracks_the_wave_with_feet_planted(fm, figure, clip):
    res = track(fm, clip, duration=1.2)  # default: free root, whole-body controller
    assert res.fell_at is None and res.root_wrench is None
    assert not np.any(res.applied[:, fm.pose_map.free_vadr:fm.pose_map.free_vadr + 6])  # nothing acts on the root
    e = np.degrees(res.poses - res.reference_poses)[:, fm.pose_map.act_dof]
    assert np.sqrt(np.mean(e ** 2)) <= 1.0
    feet = _feet_xy(res, figure)
    assert np.linalg.norm(feet - feet[:1], axis=-1).max() <= 0.01
    # the floor carries the body: vertical contact force ~ body weight on average
    weight = fm.model.body_subtreemass[0] * 9.81
    assert np.mean(res.contact_force[:-1, :, 2].sum(axis=1)) == pytest.approx(weight, rel=0.05)
    ctl = res.controller
    assert ctl["qp_failures"] == 0 and len(ctl["qp_ms"]) > 0 and ctl["control_rate_hz"] >= 200


@pytest.mark.parametrize("k", range(8))
def test_push_150N_from_8_directions_recovered_feet_in_place(fm, figure, k):
    a = 2 * np.pi * k / 8
    ref = np.tile(_standing(figure), (2, 1))
    push = Push("pelvis", force=(150 * np.cos(a), 150 * np.sin(a), 0.0), time=0.1, duration=0.1)
    res = track(fm, ref, times=[0.0, 0.8], pushes=[push])
    assert res.fell_at is None
    feet = _feet_xy(res, figure)
    assert np.linalg.norm(feet - feet[:1], axis=-1).max() <= 0.01
    # the pelvis was moved by the push, toward it, and is coming back to rest
    pel = res.qpos[:, :2] - res.qpos[0, :2]
    peak = pel[np.argmax(np.linalg.norm(pel, axis=1))]
    assert peak @ np.array([np.cos(a), np.sin(a)]) > 0.005
    assert np.linalg.norm(res.qvel[-1, :2]) < 0.1


def test_one_qp_step_obeys_the_equations_of_motion_and_the_cones(fm, figure):
    m, d = fm.model, mujoco.MjData(fm.model)
    d.qpos[:] = fm.to_qpos(_standing(figure))
    d.qvel[:] = np.random.default_rng(0).normal(0, 0.2, m.nv)
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv)); mujoco.mj_fullM(m, d, M)
    h = d.qfrc_bias - d.qfrc_passive
    jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    rows = []
    for f in feet_of(figure):
        b = fm.body_ids[f.joint]
        mujoco.mj_jacBody(m, d, jp, jr, b)
        rows.append((jp[None] - skew_rows(f.corners @ d.xmat[b].reshape(3, 3).T) @ jr[None]).reshape(-1, m.nv))
        # the corner Jacobian is MuJoCo's point Jacobian
        p = d.xpos[b] + d.xmat[b].reshape(3, 3) @ f.corners[1]
        J = np.zeros((3, m.nv)); mujoco.mj_jac(m, d, J, None, p, b)
        assert np.allclose(rows[-1][3:6], J, atol=1e-12)
    Jc = np.vstack(rows)
    act = fm.pose_map.act_dofadr
    setup = QPSetup(root=slice(0, 6), act=act, tau_pos=np.full(len(act), 500.0), tau_neg=np.full(len(act), 500.0))
    target = np.zeros(m.nv); target[6:] = np.random.default_rng(1).normal(0, 2, m.nv - 6)
    x = solve(assemble(setup, M, h, Jc, [Task(None, target, 1.0)]))
    qdd, f = x[:m.nv], x[m.nv:]
    tau = M[act] @ qdd + h[act] - Jc[:, act].T @ f
    full = np.zeros(m.nv); full[act] = tau
    assert np.allclose(M @ qdd + h, full + Jc.T @ f, atol=1e-6 * np.abs(h).max())  # root rows unactuated
    F = f.reshape(-1, 3)
    assert (F[:, 2] >= -1e-9).all()
    assert (np.abs(F[:, :2]) <= 0.7 / np.sqrt(2) * F[:, 2:3] + 1e-6).all()
    assert (np.abs(tau) <= 500 + 1e-6).all()


def test_contact_schedule_from_the_keys_and_overrides(figure):
    sk = figure.skeleton
    stand = _standing(figure)
    t = np.arange(0, 1.0, 0.01)
    P = np.tile(stand, (len(t), 1))
    lift = (t > 0.4) & (t < 0.7)  # the left leg lifts (thigh and knee flex) in the middle
    P[lift, sk.dof_index("left_thigh.flexion")] = np.radians(40)
    P[lift, sk.dof_index("left_knee.flexion")] = np.radians(60)
    s = derive_schedule(figure, t, P)
    assert s.feet == ("left", "right")
    assert s.stance[:, 1].all()
    near = np.convolve(np.abs(np.diff(lift.astype(int), prepend=0)), np.ones(7), "same") > 0  # +-3 frames
    assert not s.stance[lift & ~near, 0].any() and s.stance[~lift & ~near, 0].all()
    assert len(s.phases("left")) == 2
    o = apply_overrides(s, [ContactOverride("right", 0.2, 0.3, stance=False), {"foot": "left", "start": 0.5}])
    assert not o.stance[(t >= 0.2) & (t <= 0.3), 1].any() and o.stance[t >= 0.5, 0].all()
    with pytest.raises(UnknownNameError, match="contacts\\[0\\].foot.*'lefty'"):
        apply_overrides(s, [ContactOverride("lefty")])


def test_convex_hull_and_clipping():
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], float)
    H = convex_hull(pts)
    assert len(H) == 4
    assert np.allclose(clip_to_polygon(np.array([0.5, 0.6]), H), [0.5, 0.6])
    assert np.allclose(clip_to_polygon(np.array([3.0, 0.5]), H, shrink=0.8), [0.9, 0.5])


def test_bad_gains_and_contacts_name_the_field(fm, clip):
    for bad in (float("nan"), -1.0):
        with pytest.raises(LimitError, match="posture_kp"):
            WBCGains(posture_kp=bad)
    with pytest.raises(LimitError, match="com_k"):
        track(fm, clip, duration=0.1, gains={"com_k": float("nan")})
    with pytest.raises(UnknownNameError, match="'middle'"):
        track(fm, clip, duration=0.1, contacts=[{"foot": "middle", "start": 0.0, "end": 1.0}])
    with pytest.raises(UnknownNameError, match="pelvs"):
        track(fm, clip, duration=0.1, pushes=[Push("pelvs", force=(1, 0, 0))])
    with pytest.raises(LimitError, match="wbc"):
        track(fm, clip, duration=0.1, root="assisted", controller="wbc")


def test_cheat_report_zero_for_standing_weight_for_floating(fm, figure):
    stand = _standing(figure)
    t = np.arange(0, 0.3, fm.model.opt.timestep)
    qref = fm.to_qpos(np.tile(stand, (len(t), 1)))
    s = derive_schedule(figure, t, fm.from_qpos(qref))
    rep = cheat_report(fm, qref, s)
    assert rep.force_norm.max() < 1e-3 and not rep.pull.any() and not rep.slip.any()
    # the same pose 10 cm in the air, held still: the hand of god carries the whole weight
    air = stand.copy(); air[figure.skeleton.dof_index("pelvis.tz")] += 0.1
    qa = fm.to_qpos(np.tile(air, (len(t), 1)))
    sa = derive_schedule(figure, t, fm.from_qpos(qa))
    assert not sa.stance.any()
    ra = cheat_report(fm, qa, sa)
    weight = fm.model.body_subtreemass[1] * 9.81
    assert np.allclose(ra.wrench[:, :3], [0, 0, weight], rtol=1e-9, atol=1e-6) and ra.no_support.all()
    # standing but the keys slide the body sideways fast (1.5 g): the feet would have to slip
    slide = np.tile(stand, (len(t), 1))
    slide[:, figure.skeleton.dof_index("pelvis.ty")] += 0.5 * 15.0 * t ** 2
    qs = fm.to_qpos(slide)
    rs = cheat_report(fm, qs, apply_overrides(derive_schedule(figure, t, slide), [{"foot": "left"}, {"foot": "right"}]))
    assert rs.slip[1:-1].all() and rs.force_norm[1:-1].min() > 0.3 * weight
    # the slack is along the sliding direction (+y)
    assert (rs.wrench[1:-1, 1] > 0).all()
    assert reference_derivatives(fm, qs)[1][5, fm.pose_map.free_vadr + 1] == pytest.approx(15.0, rel=1e-6)
