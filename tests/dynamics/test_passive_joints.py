"""The relaxed body's passive joints: the literature's moment curves reproduced by MuJoCo's tendon
springs, joint-group limits enforced, everything switched on for the passive mode only."""

import mujoco
import numpy as np
import pytest
from scipy.optimize import brentq

from dynamics.groups import group_angles, group_excess
from dynamics.model import build_model
from dynamics.passive_joints import load_passive, passive_body
from dynamics.simulate import passive
from kinematics.errors import DataFileError


def riener_edrich_knee(phi_k, phi_h=0.0, phi_a=0.0):
    """Riener & Edrich 1999, Table 2 (degrees in, N m flexing out), typed in from the paper's form."""
    return (np.exp(1.800 - 0.0460 * phi_a - 0.0352 * phi_k + 0.0217 * phi_h)
            - np.exp(-3.971 - 0.0004 * phi_a + 0.0495 * phi_k - 0.0128 * phi_h)
            - 4.820 + np.exp(2.220 - 0.150 * phi_k))


def riener_edrich_ankle(phi_a, phi_k=0.0):
    """Plantar-flexing moment, phi_a plantar flexion + (degrees)."""
    return np.exp(2.1016 - 0.0843 * phi_a - 0.0176 * phi_k) - np.exp(-7.9763 + 0.1949 * phi_a + 0.0008 * phi_k) - 1.792


def _passive_force(fm, pose, dof):
    d = mujoco.MjData(fm.model)
    d.qpos[:] = fm.to_qpos(pose)
    mujoco.mj_forward(fm.model, d)
    return d.qfrc_passive[fm.pose_map.vadr[list(fm.dofs).index(dof)]]


@pytest.mark.parametrize("dof, curve, sign", [("left_knee.flexion", riener_edrich_knee, 1.0),
                                               ("right_ankle.flexion", riener_edrich_ankle, -1.0)])
def test_springs_give_the_published_moment_at_the_knots(figure, fm, dof, curve, sign):
    sk = figure.skeleton
    step = load_passive()["knot_step_deg"]
    zero = brentq(curve, -19.0, 60.0)  # the curve's rest angle (the knots start there)
    for k in (-1, 1, 2, 3):
        phi = zero + k * step
        p = np.array(sk.defaults, float)
        p[sk.dof_index(dof)] = sign * np.radians(phi)  # our ankle: dorsiflexion +
        lo, hi = sk.lower[sk.dof_index(dof)], sk.upper[sk.dof_index(dof)]
        if not lo <= p[sk.dof_index(dof)] <= hi:
            continue
        assert _passive_force(fm, p, dof) == 0.0  # tracking: no springs
        with passive_body(fm):
            got = _passive_force(fm, p, dof)
        assert got == pytest.approx(sign * curve(phi), rel=1e-9, abs=1e-9)


def test_passive_mode_restores_the_tracking_model(figure):
    fm = build_model(figure)
    m = fm.model
    before = (m.tendon_stiffness.copy(), m.tendon_limited.copy(), m.dof_damping.copy(), m.opt.timestep)
    assert not before[0].any() and not before[1].any()  # inert in the compiled model
    passive(fm, figure.pose("relaxed_stand"), duration=0.05)
    after = (m.tendon_stiffness, m.tendon_limited, m.dof_damping, m.opt.timestep)
    for a, b in zip(before, after):
        assert np.array_equal(a, b)
    with passive_body(fm):
        assert m.tendon_limited.sum() == 7 and (m.dof_damping[6:] == 0.1).all() and (m.dof_damping[:6] == 0).all()


def test_group_limit_holds_a_straight_leg_kicked_up(figure):
    """The hamstrings stop a straight leg near 90 deg; without the group limit the per-DOF ranges
    let it swing to 125."""
    fm = build_model(figure)
    sk = figure.skeleton
    p = figure.pose("relaxed_stand").copy()
    p[sk.dof_index("left_thigh.flexion")] = np.radians(80.0)
    p[sk.dof_index("left_knee.flexion")] = 0.0
    v = np.zeros(fm.model.nv)
    v[fm.pose_map.vadr[sk.dof_index("left_thigh.flexion")]] = 20.0
    res = passive(fm, p, duration=0.4, drop_height=0.3, velocity=v)
    assert max(group_excess(sk, res.poses).values()) <= 5.0
    tid = mujoco.mj_name2id(fm.model, mujoco.mjtObj.mjOBJ_TENDON, "group:left hamstrings")
    fm.model.tendon_range[tid] = [-100.0, 100.0]  # the group limit out of reach
    free = passive(fm, p, duration=0.4, drop_height=0.3, velocity=v)
    assert group_excess(sk, free.poses)["left hamstrings"] > 20.0
    assert np.degrees(group_angles(sk, free.poses)["left hip flexion"].max()) > 110.0


def test_bad_passive_table_names_the_field(tmp_path):
    bad = tmp_path / "p.yaml"
    bad.write_text("damping_Nms_per_rad: 0.1\nknot_step_deg: 10\nmax_stiffness_Nm_per_rad: 300\n"
                   "curves:\n  knee: {model: hill, range_deg: [0, 130]}\n")
    with pytest.raises(DataFileError, match=r"curves\.knee\.model: 'hill'"):
        load_passive(bad)
    bad.write_text("damping_Nms_per_rad: -1\nknot_step_deg: 10\nmax_stiffness_Nm_per_rad: 300\ncurves: {}\n")
    with pytest.raises(DataFileError, match="damping_Nms_per_rad: -1"):
        load_passive(bad)
