"""Every reproducer of issue 22 (bad input through the Python API), as a test.

Each bad input raises the project's error naming the argument; each valid one gives correct,
finite output. Oracles: scipy's Rotation / Slerp for the rotations.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

import face
from figures import human
from figures.reach import reach
from kinematics import ik, validate
from kinematics import rotations as R
from kinematics.channel_stack import ChannelStack
from kinematics.curves import Channel, Key
from kinematics.easing import ease
from kinematics.errors import (
    KeyframeError,
    KinetoscopeError,
    LimitError,
    MemoryBudgetError,
    ShapeError,
    SolverError,
    UnknownNameError,
)
from kinematics.fitting import bake
from kinematics.paths import Path
from kinematics.rotation_channel import RotationChannel
from kinematics.skeleton import LimitWarning


@pytest.fixture(scope="module")
def fig():
    return human.build()


def _target_task(fig):
    return ik.Position([0.4, -0.3, 1.0], site=fig.effectors["right_hand"])


# ------------------------------------------------------------------ crashes outside the family


def test_reach_with_a_zero_orientation_is_refused(fig):
    with pytest.raises(ShapeError, match="zero quaternion"):
        reach(fig, "right_hand", [0.4, -0.3, 1.0], orientation=[0, 0, 0, 0])


def test_negative_max_iterations_is_refused(fig):
    with pytest.raises(SolverError, match="max_iterations: -1"):
        ik.solve(fig.skeleton, [_target_task(fig)], max_iterations=-1)


def test_fabrik_with_an_unknown_dof_names_it(fig):
    with pytest.raises(UnknownNameError, match="unknown DOF 'nope.x'"):
        ik.solve(fig.skeleton, [_target_task(fig)], method="fabrik", dofs=["nope.x"])


def test_pose_of_a_number_is_refused(fig):
    with pytest.raises(ShapeError, match="mapping"):
        fig.pose(4)


def test_fk_of_a_dict_is_refused(fig):
    with pytest.raises(ShapeError, match="poses: a mapping"):
        fig.skeleton.fk({"pelvis.tx": 0})


def test_channel_stack_with_zero_channels_is_refused():
    with pytest.raises(KeyframeError, match="no channel"):
        ChannelStack.from_arrays([0.0, 1.0], np.zeros((0, 2)))


def test_physics_options_that_overflowed_are_refused(fig):
    from dynamics.model import build_model
    from dynamics.simulate import track

    with pytest.raises(LimitError, match=r"servo_frequency: 1e\+300 Hz"):
        build_model(fig, servo_frequency=1e300)
    fm = build_model(fig)
    with pytest.raises(ShapeError, match=r"reference: shape \(0, 59\) has no frames"):
        track(fm, np.zeros((0, 59)), fps=30)


# ------------------------------------------------------------------ physics that should be refused


@pytest.mark.parametrize("friction", [10.0, 3.0, 1000.0, 0.0, -1.0])
def test_frictions_that_sank_or_launched_the_figure_are_refused(fig, friction):
    """10 sank a standing figure 0.55 m, 3 sank it 3 cm, 1000 fell through, 0 and -1 launched it 7 m;
    inside [0.2, 2] it stands within 1 mm (tests/dynamics/test_wbc_walk_parts.py)."""
    from dynamics.model import build_model

    with pytest.raises(LimitError, match=rf"friction: {friction:g} is outside the documented range \[0.2, 2\]"):
        build_model(fig, friction=friction)


def test_a_run_that_gains_energy_from_nowhere_is_stopped(fig):
    """'Extend that scan ... to energy gained from nowhere': negative joint damping pumps a passive
    figure to 500 J above its start without tripping the speed or NaN checks; the energy scan stops
    it (more in tests/dynamics/test_energy_scan.py)."""
    import dynamics.passive_joints as pj
    from dynamics.model import build_model
    from dynamics.simulate import passive
    from kinematics.errors import SimulationError

    fm = build_model(fig)
    table = dict(pj.load_passive())
    table["damping_Nms_per_rad"] = -0.5  # passive() sets the joints' damping from this table
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(pj, "load_passive", lambda path=None: table)
        with pytest.raises(SimulationError, match=r"t = 0\.\d+ s \(step \d+\): the mechanical energy rose"):
            passive(fm, duration=0.5)


# ------------------------------------------------------------------ accepted silently before


def test_complex_poses_are_refused(fig):
    with pytest.raises(ShapeError, match="complex"):
        fig.skeleton.fk(np.zeros(fig.skeleton.n_dofs) + 1j)


def test_nan_damping_is_refused(fig):
    with pytest.raises(SolverError, match="damping: nan"):
        ik.solve(fig.skeleton, [_target_task(fig)], damping=float("nan"))


def test_nan_facs_scale_is_refused():
    with pytest.raises(ShapeError, match="scale: nan"):
        face.facs_controls("12", scale=float("nan"))


@pytest.mark.parametrize("text", ["\u0661\u0662", "6\n+12", "12\n", "\uff11\uff12"])
def test_facs_strings_with_unicode_digits_or_control_characters_are_refused(text):
    with pytest.raises(UnknownNameError, match="bad token"):
        face.facs_controls(text)
    assert face.facs_controls("6+12") == {"au6": 1.0, "au12": 1.0}


def test_string_angles_are_refused(fig):
    with pytest.raises(ShapeError, match="string"):
        fig.skeleton.pose({"left_elbow.flexion": "1.0"})
    with pytest.raises(ShapeError, match="strings"):
        fig.skeleton.fk(np.array(["1"] * fig.skeleton.n_dofs))
    with pytest.raises(ShapeError, match="not a finite number"):
        face.parse_settings(["jaw_rotation=\u0661"])


def test_a_pose_beyond_the_range_of_motion_is_reported(fig):
    sk = fig.skeleton
    with pytest.warns(LimitWarning, match=r"left_elbow.flexion' = 720 deg is outside its range of motion \[0, 145\]"):
        fig.pose({"left_elbow.flexion": 720}, degrees=True)
    with pytest.raises(LimitError, match="left_elbow.flexion"):
        sk.pose({"left_elbow.flexion": 720}, degrees=True, limits="raise")
    with pytest.warns(LimitWarning, match="clipped"):
        q = sk.pose({"left_elbow.flexion": 720}, degrees=True, limits="clip")
    assert q[sk.dof_index("left_elbow.flexion")] == pytest.approx(np.deg2rad(145))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sk.pose({"left_elbow.flexion": 45}, degrees=True)  # inside: no report


# ------------------------------------------------------------------ runaway time or memory


def test_a_path_to_1e200_is_refused_before_any_work():
    with pytest.raises(LimitError, match="coordinate magnitude 1e\\+200"):
        Path([[0, 0, 0], [1e200, 0, 0]])


def test_bake_at_1e9_fps_is_refused_by_the_budget_with_the_size():
    ch = Channel.from_arrays([0.0, 1.0], [0.0, 1.0])
    with pytest.raises(MemoryBudgetError, match=r"1e\+09 frames .* would allocate [0-9.]+ GiB"):
        bake(ch, fps=1e9)


def test_site_positions_on_a_million_poses_is_refused_by_the_budget(fig):
    sk = fig.skeleton
    poses = np.broadcast_to(sk.defaults, (1_000_000, sk.n_dofs))  # a view: no 472 MB copy in the test
    with pytest.raises(MemoryBudgetError, match=r"1000000 poses x 26 joints would allocate [0-9.]+ GiB"):
        sk.site_positions(poses)


def test_skinning_twenty_thousand_frames_is_refused_by_the_budget(fig):
    from figures.skin import build_skin

    skin = build_skin(fig)
    poses = np.broadcast_to(fig.skeleton.defaults, (20_000, fig.skeleton.n_dofs))
    with pytest.raises(MemoryBudgetError, match=r"Skin.deform: 20000 frames x \d+ vertices would allocate"):
        skin.deform_poses(poses)


def test_a_60_s_physics_run_stores_what_was_asked_not_3_kb_a_step():
    """'A 60 s physics run keeps about 3 KB per step': the run keeps ``record_every``-th rows and its
    peak (tracemalloc) is those rows plus one checking block. A small two-link model keeps the 60 s
    (30,000 steps) cheap; the human figure is measured in tests/dynamics/test_record_every.py."""
    import tracemalloc

    from dynamics.model import build_model
    from dynamics.simulate import passive
    from kinematics.skeleton import Dof, Joint, Skeleton

    sk = Skeleton([Joint("base", None, offset=(0, 0, 1.0), dofs=[Dof("yaw", axis=(0, 0, 1))]),
                   Joint("arm", "base", offset=(0, 0, -0.3), dofs=[Dof("flexion", axis=(0, 1, 0))])])
    fm = build_model(sk, floor=False)
    fields = ("times", "qpos", "qvel", "actuator_force", "applied", "contact_force", "in_contact", "step_index")
    every_step = passive(fm, duration=1.0)
    per_row = sum(getattr(every_step, k).nbytes for k in fields) / len(every_step.times)
    tracemalloc.start()
    try:
        n = len(every_step.times) - 1  # steps a second (the passive mode steps at most 1 ms)
        res = passive(fm, duration=60.0, record_every=n)  # one row a second
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert res.n_steps == 60 * n and len(res.times) == 61
    stored = sum(getattr(res, k).nbytes for k in fields)
    assert stored == pytest.approx(61 * per_row)
    assert peak < (60 * n + 1) * per_row / 4  # not every step, even for a moment


def test_the_budget_is_overridable(monkeypatch, fig):
    sk = fig.skeleton
    poses = np.broadcast_to(sk.defaults, (2000, sk.n_dofs))
    monkeypatch.setenv(validate.MEMORY_BUDGET_ENV, "1M")
    assert validate.memory_budget() == 1024**2
    with pytest.raises(MemoryBudgetError, match="1 MiB"):
        sk.fk(poses)
    monkeypatch.setenv(validate.MEMORY_BUDGET_ENV, "8G")
    assert sk.fk(poses).shape == (2000, 26, 4, 4)
    monkeypatch.setenv(validate.MEMORY_BUDGET_ENV, "lots")
    with pytest.raises(LimitError, match="not a size"):
        validate.memory_budget()


# ------------------------------------------------------------------ misleading messages


def test_reach_with_the_pelvis_says_why(fig):
    assert "pelvis" in fig.effectors
    with pytest.raises(SolverError, match="'pelvis' is the root of the body"):
        reach(fig, "pelvis", [0.0, 0.0, 1.0])


def test_ik_results_lie_inside_the_limits_to_the_last_ulp(fig):
    sk = fig.skeleton
    # a target far out of reach drives the arm to its limits
    res = reach(fig, "right_hand", [0.0, -3.0, 1.2])
    assert not sk.violations(res.pose)
    sk.validate(res.pose)  # the result passes the skeleton's own check

    # the clip itself: a solved DOF one ulp above its upper limit comes back on the limit
    from kinematics.ik.checks import into_limits
    from kinematics.ik.result import IKResult

    i = sk.dof_index("right_elbow.flexion")
    pose = sk.defaults.copy()
    pose[i] = np.nextafter(sk.upper[i], np.inf)
    out = into_limits(sk, IKResult(pose=pose, residuals={}, iterations=1, reached=True, why="", method="dls",
                                   limits="", dofs=("right_elbow.flexion",)))
    assert out.pose[i] == sk.upper[i]


# ------------------------------------------------------------------ silent NaN or wrong output


def test_antipodal_slerp_is_a_finite_full_turn():
    u = np.linspace(0.0, 1.0, 9)
    q = R.slerp([1, 0, 0, 0], [-1, 0, 0, 0], u, shortest=False)
    assert np.all(np.isfinite(q))
    assert np.allclose(np.linalg.norm(q, axis=-1), 1.0)
    # a constant-speed full turn: the 4-D angle from q0 grows as pi u
    assert np.allclose(np.arccos(np.clip(q[:, 0], -1, 1)), np.pi * u, atol=1e-12)
    # with shortest=True the two keys are the same rotation: scipy's Slerp agrees (identity)
    ours = R.slerp([1, 0, 0, 0], [-1, 0, 0, 0], u)
    sp = Slerp([0, 1], Rotation.from_quat([[0, 0, 0, 1], [0, 0, 0, -1]]))(u)
    assert np.allclose(R.quat_angle(ours, R.from_scipy(sp)), 0.0, atol=1e-12)


@pytest.mark.parametrize("eps", [1e-3, 1e-6, 1e-9, 1e-12])
def test_near_antipodal_slerp_matches_scipy_and_turns_smoothly(eps):
    rng = np.random.default_rng(3)
    q0 = R.quat_normalize(rng.normal(size=4))
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    # q1 = -q0 turned by eps: the long way round from q0 is nearly a full turn
    q1 = -R.quat_multiply(q0, R.quat_from_axis_angle(axis, eps))
    u = np.linspace(0.0, 1.0, 2001)
    ours = R.slerp(q0, q1, u, shortest=False)
    assert np.all(np.isfinite(ours)) and np.allclose(np.linalg.norm(ours, axis=-1), 1.0)
    assert np.allclose(ours[0], q0) and np.allclose(ours[-1], q1, atol=1e-9)
    # oracle: the long way is the rotation vector (eps - 2 pi) about the axis, scaled by u
    rel = Rotation.from_rotvec(np.outer(u, axis) * (eps - 2 * np.pi))
    oracle = R.as_scipy(q0) * rel
    # which great circle the keys name is known to rounding (1e-16) over their offset eps/2 from
    # exact opposition: the tolerance follows that conditioning
    assert np.allclose(R.quat_angle(ours, R.from_scipy(oracle)), 0.0, atol=max(1e-6, 1e-13 / eps))
    # no snap: every step turns by the same small angle
    steps = R.quat_angle(ours[1:], ours[:-1])
    assert steps.max() < 2.5 * (2 * np.pi - eps) / 2000


def test_shortest_slerp_matches_scipy_on_random_pairs():
    rng = np.random.default_rng(0)
    a, b = R.quat_normalize(rng.normal(size=(200, 4))), R.quat_normalize(rng.normal(size=(200, 4)))
    u = rng.uniform(size=200)
    ours = R.slerp(a, b, u)
    ref = np.array([R.from_scipy(Slerp([0, 1], Rotation.concatenate([R.as_scipy(x), R.as_scipy(y)]))(t))
                    for x, y, t in zip(a, b, u)])
    assert np.allclose(R.quat_angle(ours, ref), 0.0, atol=1e-9)


def test_squad_through_nearly_opposite_controls_stays_smooth():
    q0 = np.array([1.0, 0, 0, 0])
    q1 = R.quat_from_axis_angle([0, 0, 1], 0.2)
    s0 = R.quat_from_axis_angle([1, 0, 0], np.pi - 1e-9)
    s1 = -R.quat_from_axis_angle([1, 0, 0], np.pi - 2e-9)
    u = np.linspace(0, 1, 1001)
    q = R.squad(q0, q1, s0, s1, u)
    assert np.all(np.isfinite(q)) and np.allclose(np.linalg.norm(q, axis=-1), 1.0)
    # the inner slerp turns the long way (a full turn over the segment), smoothly: no step comes
    # near the half-turn jump that the old lerp fallback made where the controls nearly cancel
    steps = R.quat_angle(q[1:], q[:-1])
    assert steps.max() < 0.2 and steps.max() < 30 * np.median(steps)


@pytest.mark.parametrize("interp", ["slerp", "squad", "bezier"])
def test_rotation_channel_through_a_half_turn_and_back(interp):
    rc = RotationChannel([Key(0, [1, 0, 0, 0], interp), Key(1, [0, 1, 0, 0], interp), Key(2, [1, 0, 0, 0], interp)])
    t = np.linspace(0, 2, 201)
    q = rc(t)
    assert np.all(np.isfinite(q)) and np.allclose(np.linalg.norm(q, axis=-1), 1.0)
    angle = 2 * np.arccos(np.clip(np.abs(q[:, 0]), 0, 1))
    assert angle[100] == pytest.approx(np.pi) and angle[0] == angle[-1] == 0.0
    assert np.allclose(angle, angle[::-1], atol=1e-9)  # there and back alike
    assert R.quat_angle(q[1:], q[:-1]).max() < 0.05  # no snap


def test_quat_normalize_is_scale_safe():
    assert np.allclose(R.quat_normalize([1e200, 0, 0, 0]), [1, 0, 0, 0])
    assert np.allclose(R.quat_normalize([1e-300, 1e-300, 0, 0]), [2**-0.5, 2**-0.5, 0, 0])
    assert np.allclose(R.quat_normalize([1e308, 1e308, -1e308, 0]), np.array([1, 1, -1, 0]) / np.sqrt(3))
    with pytest.raises(ShapeError, match="zero quaternion"):
        R.quat_normalize([0, 0, 0, 0])


def test_ease_refuses_nan():
    with pytest.raises(ShapeError, match="u: non-finite"):
        ease("quad_in", [np.nan])


def test_keys_1e_300_seconds_apart_are_refused():
    with pytest.raises(KeyframeError, match="at least 1e-09 s apart"):
        Channel.from_arrays([0, 1e-300], [0, 1])
    ch = Channel.from_arrays([0, 1e-6], [0, 1])  # close but fine: finite everywhere
    assert np.all(np.isfinite(ch(np.linspace(0, 1e-6, 5))))


def test_a_path_of_two_equal_points_is_refused():
    with pytest.raises(KeyframeError, match="lie within 0 m"):
        Path([[0, 0, 0], [0, 0, 0]])
    p = Path([[0, 0, 0], [1e-6, 0, 0]])  # tiny but real: finite frames
    assert np.all(np.isfinite(p.frames([0.0, p.length])))


def test_every_error_here_is_a_value_error_too():
    assert issubclass(MemoryBudgetError, LimitError) and issubclass(LimitError, KinetoscopeError)
    assert issubclass(KinetoscopeError, ValueError)
