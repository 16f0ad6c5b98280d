"""Bad input through the Python API: every public entry point, fed by hypothesis.

Each call must either return finite output that satisfies its contract or raise an error of the
project's family (:class:`kinematics.errors.KinetoscopeError`): never another exception, never a
NaN or infinity from finite input, never longer than the per-example deadline (10 s). The inputs
mix valid values with wrong types (strings, unicode digits, control characters, complex numbers,
None, booleans, mappings), NaN and infinities, huge and tiny magnitudes, empty and ragged arrays.

CI runs a fixed seed with few examples; ``KINETOSCOPE_FUZZ=long`` runs a random seed with many
more (see docs/robustness.md).
"""

from __future__ import annotations

import math
import os
import resource
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, example, given, settings
from hypothesis import strategies as st

from kinematics.errors import KinetoscopeError

LONG = os.environ.get("KINETOSCOPE_FUZZ", "") == "long"
FUZZ = settings(
    # the long profile's count can be bounded on a shared machine: KINETOSCOPE_FUZZ_EXAMPLES=150
    max_examples=int(os.environ.get("KINETOSCOPE_FUZZ_EXAMPLES", "400")) if LONG else 25,
    deadline=10_000,  # ms per example: a call that hangs fails the test
    derandomize=not LONG,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.data_too_large],
    database=None,
    # CI reports a failing example as found (shrinking a slow IK example can take minutes);
    # the long profile shrinks it to the smallest one
    phases=list(Phase) if LONG else [Phase.explicit, Phase.reuse, Phase.generate],
)


@pytest.fixture(scope="module", autouse=True)
def _bounded_memory():
    """Cap this process's data segment while fuzzing: a call that allocates without bound ends in a
    MemoryError (a failure here) instead of swapping the machine. The soft limit goes back after."""
    soft, hard = resource.getrlimit(resource.RLIMIT_DATA)
    with open("/proc/self/statm") as f:
        used = int(f.read().split()[1]) * resource.getpagesize()
    cap = used + 6 * 1024**3
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(resource.RLIMIT_DATA, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_DATA, (soft, hard))


# ------------------------------------------------------------------------------------ inputs

WEIRD_TEXT = st.text(alphabet=list("0123456789.e+-x ") + ["\u0661", "\u0662", "\n", "\x00", "\t", "\u00a0", "_",
                                                           "\u2212", "\uff11"], max_size=8)
EXTREME = st.sampled_from([0.0, -0.0, 1.0, -1.0, 0.5, 1e-300, 5e-324, -5e-324, 1e200, -1e200, 1e308, -1e308,
                           math.nan, math.inf, -math.inf, 3.0, 720.0, 1e9])
FLOATS = st.one_of(EXTREME, st.floats(allow_nan=True, allow_infinity=True, width=64),
                   st.floats(-10, 10))
SMALL_FLOATS = st.floats(-3, 3)


def junk():
    """Values of the wrong kind for any numeric argument."""
    return st.one_of(
        WEIRD_TEXT,
        st.none(),
        st.booleans(),
        st.complex_numbers(allow_nan=False, allow_infinity=False, max_magnitude=10),
        st.just({}),
        st.just({"a": 1}),
        st.just([]),
        st.just([[1.0, 2.0], [3.0]]),  # ragged
        st.just([[1.0, 2.0, 3.0], [1.0, "x", 3.0]]),
        st.just(np.zeros((0, 3))),
        st.just(np.array([1 + 2j, 3.0, 0.0, 0.0])),
        st.just(np.array(["1", "0", "0", "0"])),
        st.just(object()),
        st.integers(-(2**70), 2**70),
    )


def arrays(shape, elements=FLOATS):
    """Arrays of exactly ``shape`` (a tuple) with possibly extreme elements."""
    n = int(np.prod(shape)) if shape else 1
    if n <= 12:
        return st.lists(elements, min_size=n, max_size=n).map(lambda v: np.array(v, dtype=float).reshape(shape))

    # long arrays (poses): a mild base with a few drawn entries planted in it; drawing every one of
    # 59 x 2 numbers costs hypothesis more time than the calls under test
    def plant(args):
        scale, edits = args
        out = np.linspace(-scale, scale, n)
        for i, v in edits:
            out[i % n] = v
        return out.reshape(shape)

    return st.tuples(st.floats(0, 0.5), st.lists(st.tuples(st.integers(0, n - 1), elements), max_size=4)).map(plant)


def maybe(valid, *others):
    """Mostly valid-looking values, with junk and extremes mixed in."""
    return st.one_of(valid, *others, junk())


def unit_quats(shape=()):
    return arrays(shape + (4,), SMALL_FLOATS).filter(lambda q: np.all(np.linalg.norm(q, axis=-1) > 1e-3)).map(
        lambda q: q / np.linalg.norm(q, axis=-1, keepdims=True))


QUAT = maybe(unit_quats(), unit_quats((3,)), arrays((4,)), arrays((2, 4)), arrays((3,)))
VEC3 = maybe(arrays((3,), SMALL_FLOATS), arrays((3,)), arrays((2, 3)), arrays((4,)))
U = maybe(st.floats(0, 1), arrays((5,), st.floats(0, 1)), FLOATS, arrays((3,)))
COUNT = maybe(st.integers(-3, 50), st.sampled_from([0, 10**12, 2**63, -(2**40)]), FLOATS)


# ------------------------------------------------------------------------------------ checks


def _finite(value, where="result"):
    """Assert every number reachable in ``value`` is finite."""
    if value is None or isinstance(value, (str, bytes, bool)):
        return
    if isinstance(value, dict):
        for k, v in value.items():
            _finite(v, f"{where}[{k!r}]")
        return
    if isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _finite(v, f"{where}[{i}]")
        return
    if isinstance(value, (int, float, np.number, np.ndarray)):
        arr = np.asarray(value)
        if arr.dtype.kind in "fc":
            assert np.all(np.isfinite(arr)), f"{where}: non-finite output {arr.ravel()[:8]}"
        return
    from kinematics.ik import IKResult

    if isinstance(value, IKResult):
        pose = value.pose
        _finite(pose, f"{where}.pose")
        _finite(value.residuals, f"{where}.residuals")


def outcome(fn, *args, **kwargs):
    """Call ``fn``: return its result, or None when it raised the project's error. Anything else
    (another exception, a non-finite result) fails the test."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            out = fn(*args, **kwargs)
        except KinetoscopeError as e:
            assert str(e), "the project's error must say what is wrong"
            return None
    _finite(out)
    return out


# ------------------------------------------------------------------------------------ fixtures


@pytest.fixture(scope="module")
def fig():
    from figures import human
    from kinematics.kernels import fk_module, skinning_module

    # compile (or load) the numba kernels before the first example: from a fresh checkout the
    # first FK call compiles for a minute on a loaded machine, which the per-example deadline
    # reported as a hang (the long profile, issue 22)
    fk_module()
    skinning_module()
    return human.build()


@pytest.fixture(scope="module")
def face_model():
    import face

    return face.default_model()


# ------------------------------------------------------------------------------------ rotations


@FUZZ
@given(q=QUAT)
def test_rotation_conversions(q):
    from kinematics import rotations as R

    n = outcome(R.quat_normalize, q)
    if n is not None:
        assert np.allclose(np.linalg.norm(n, axis=-1), 1.0)
    for fn in (R.matrix_from_quat, R.quat_log, R.axis_angle_from_quat, R.quat_canonical, R.as_scipy):
        outcome(fn, q)
    for order in ("ZYX", "xyz", "XYX", "bad", 3):
        outcome(R.euler_from_quat, q, order)


@FUZZ
@given(a=QUAT, b=QUAT, v=VEC3)
# found by the long profile (issue 22): quat_rotate of a 1e308 vector gave [nan, -inf, nan]
@example(a=np.array([0.0, 0.0, 0.0, 1.0]), b=None, v=np.array([0.0, 1e308, 0.0]))
@example(a=np.array([0.0, 0.0, 0.0, 1.0]), b=None, v=np.array([1.7e308, -1.7e308, 1.7e308]))
def test_rotation_products(a, b, v):
    from kinematics import rotations as R

    outcome(R.quat_multiply, a, b)
    r = outcome(R.quat_rotate, a, v)
    if r is not None and np.ndim(a) == 1 and np.ndim(v) == 1 and np.shape(v) == (3,):
        big = max(float(np.max(np.abs(v))), 1e-300)  # lengths compared scaled: |1e308 v| overflows
        assert np.isclose(np.linalg.norm(r / big), np.linalg.norm(v / big), rtol=1e-9, atol=1e-9)
    outcome(R.quat_angle, a, b)
    outcome(R.quat_from_two_vectors, v, v)
    outcome(R.quat_from_axis_angle, v, 0.3)
    outcome(R.quat_exp, v)
    outcome(R.quat_from_euler, v, "ZYX")


def test_long_profile_findings_huge_vectors_rotate_correctly_or_are_refused():
    """Found by ``KINETOSCOPE_FUZZ=long`` (issue 22): components near 1e308 overflowed inside
    ``quat_rotate`` (NaN), ``quat_from_axis_angle`` (axis lost: the identity came back),
    ``quat_from_two_vectors`` (v onto -v gave the identity) and ``quat_exp`` (NaN). scipy on the
    scaled-down vectors is the oracle."""
    from scipy.spatial.transform import Rotation

    from kinematics import rotations as R
    from kinematics.errors import ShapeError

    q = R.quat_from_axis_angle([0.3, -0.2, 0.9], 1.1)
    rot = Rotation.from_quat(np.r_[q[1:], q[0]])
    v = np.array([1e308, -3e307, 5e307])
    assert np.allclose(R.quat_rotate(q, v) / 1e308, rot.apply(v / 1e308), rtol=1e-12, atol=1e-15)
    assert np.array_equal(R.quat_rotate([0.0, 0.0, 0.0, 1.0], [0.0, 1e308, 0.0]), [0.0, -1e308, 0.0])
    with pytest.raises(ShapeError, match="overflows"):  # 45 deg about z: a component of 2.4e308
        R.quat_rotate(R.quat_from_axis_angle([0.0, 0.0, 1.0], np.pi / 4), [1.7e308, 1.7e308, 0.0])
    huge = np.array([1.7e308, -1.7e308, 1.7e308])
    assert np.allclose(R.quat_from_axis_angle(huge, 0.3), R.quat_from_axis_angle([1.0, -1.0, 1.0], 0.3),
                       rtol=0, atol=1e-15)
    turn = R.quat_from_two_vectors(huge, -huge)
    unit = huge / 1.7e308 / np.sqrt(3.0)
    assert np.allclose(R.quat_rotate(turn, unit), -unit, atol=1e-12)
    assert np.allclose(R.quat_from_two_vectors(huge, huge), [1.0, 0.0, 0.0, 0.0])
    with pytest.raises(ShapeError, match="overflows"):
        R.quat_exp(huge)


def test_long_profile_findings_an_empty_batch_of_ik_targets_is_refused(fig):
    """Found by ``KINETOSCOPE_FUZZ=long`` (issue 22): ``ik.solve`` with a ``(0, 3)`` target (or a
    ``(0, D)`` pose) raised ``IndexError``; it is refused naming the task."""
    from kinematics import ik
    from kinematics.errors import SolverError

    sk = fig.skeleton
    with pytest.raises(SolverError, match=r"tasks\[0\] has no targets \(a batch of 0\)"):
        ik.solve(sk, [ik.Position(np.zeros((0, 3)), site="right_hand")], restarts=0)
    with pytest.raises(SolverError, match=r"pose has no targets"):
        ik.solve(sk, [ik.Position([0.4, -0.3, 1.0], site="right_hand")], pose=np.zeros((0, sk.n_dofs)))


@FUZZ
@given(q0=QUAT, q1=QUAT, u=U, shortest=maybe(st.booleans()))
def test_slerp_squad(q0, q1, u, shortest):
    from kinematics import rotations as R

    s = outcome(R.slerp, q0, q1, u, shortest=bool(shortest) if isinstance(shortest, bool) else True)
    if s is not None:
        assert np.allclose(np.linalg.norm(s, axis=-1), 1.0, atol=1e-9)
    outcome(R.nlerp, q0, q1, u)
    sq = outcome(R.squad, q0, q1, q0, q1, u)
    if sq is not None:
        assert np.allclose(np.linalg.norm(sq, axis=-1), 1.0, atol=1e-9)


# ------------------------------------------------------------------------------------ curves


TIMES = maybe(arrays((3,), st.floats(-5, 5)).map(np.sort), arrays((2,)), arrays((0,)), st.just([0.0, 1e-300]),
              st.just([0.0, 1.0, 1.0]))
VALUES = maybe(arrays((3,), SMALL_FLOATS), arrays((3, 2), FLOATS), arrays((2,)), arrays((0, 2)))
INTERP = maybe(st.sampled_from(["linear", "hermite", "catmull_rom", "bezier", "tcb", "constant", "quad_in_out",
                                "elastic_out", "bogus"]))


@FUZZ
@given(t=TIMES, v=VALUES, interp=INTERP, at=U, extra=maybe(st.sampled_from(["constant", "cycle", "linear"])))
def test_channel(t, v, interp, at, extra):
    from kinematics.curves import Channel

    ch = outcome(Channel.from_arrays, t, v, interp, extrapolation=extra)
    if ch is not None:
        outcome(ch, at)
        outcome(ch.derivative, at)
        outcome(ch.derivative, at, 2)


@FUZZ
@given(t=TIMES, v=maybe(arrays((2, 3), SMALL_FLOATS), arrays((0, 3)), arrays((2, 3))), at=U)
def test_channel_stack(t, v, at):
    from kinematics.channel_stack import ChannelStack

    stack = outcome(ChannelStack.from_arrays, t, v)
    if stack is not None:
        outcome(stack, at)


@FUZZ
@given(t=TIMES, q=maybe(unit_quats((3,)), arrays((3, 4)), st.just([[1, 0, 0, 0], [0, 1, 0, 0], [1, 0, 0, 0]])),
       interp=maybe(st.sampled_from(["slerp", "squad", "bezier", "constant", "sine_in_out"])), at=U)
def test_rotation_channel(t, q, interp, at):
    from kinematics.curves import Key
    from kinematics.rotation_channel import RotationChannel

    def build():
        return RotationChannel([Key(ti, qi, interp) for ti, qi in zip(np.atleast_1d(t), q)])

    try:
        keys_ok = len(np.atleast_1d(t)) == len(q)
    except (TypeError, ValueError):  # ragged or unsized: no key list to build
        keys_ok = False
    if not keys_ok:
        return
    rc = outcome(build)
    if rc is not None:
        r = outcome(rc, at)
        if r is not None:
            assert np.allclose(np.linalg.norm(r, axis=-1), 1.0, atol=1e-9)
        outcome(rc.angular_velocity, at)


@FUZZ
@given(name=maybe(st.sampled_from(["quad_in", "elastic_out", "back_in_out", "sinusoidal", "nope"])), u=U,
       p=maybe(st.floats(-5, 5), FLOATS))
def test_ease(name, u, p):
    from kinematics.easing import ease, ease_derivative

    out = outcome(ease, name, u)
    if out is not None:
        assert np.all(np.abs(out) < 10)
    outcome(ease, "back_in", u, overshoot=p)
    outcome(ease, "elastic_in", u, amplitude=p)
    outcome(ease_derivative, name, u)


@FUZZ
@given(pts=maybe(arrays((3, 3), st.floats(-5, 5)), arrays((2, 3)), arrays((1, 3)), st.just([[0, 0, 0], [0, 0, 0]]),
                 st.just([[0, 0, 0], [1e200, 0, 0]]), arrays((4, 2))),
       s=U, interp=maybe(st.sampled_from(["catmull_rom", "linear", "bspline", "constant"])),
       param=maybe(st.sampled_from(["uniform", "chord", "centripetal"])), n=COUNT)
def test_path(pts, s, interp, param, n):
    from kinematics.paths import Path

    path = outcome(Path, pts, interp, param)
    if path is None:
        return
    assert np.isfinite(path.length) and path.length >= 0
    outcome(path.frames, s)
    outcome(path.frames, s, mode="look_ahead")
    outcome(path.at_distance, s)
    outcome(path.uniform_samples, n)
    outcome(path.p_curve, n)


@FUZZ
@given(fps=maybe(st.floats(1, 120), st.sampled_from([1e9, 1e300, 0.0, -24.0])),
       start=maybe(st.floats(-2, 2)), end=maybe(st.floats(-2, 5)))
def test_bake_resample(fps, start, end):
    from kinematics.curves import Channel
    from kinematics.fitting import bake, resample

    ch = Channel.from_arrays([0.0, 1.0, 2.0], [0.0, 1.0, 0.0], "catmull_rom")
    outcome(bake, ch, fps)
    outcome(resample, ch, fps, start, end)


# ------------------------------------------------------------------------------------ skeleton


def pose_inputs(D):
    return maybe(arrays((D,), st.floats(-0.3, 0.3)), arrays((D,)), arrays((2, D)), arrays((D - 1,)),
                 arrays((0, D)), st.just({"pelvis.tx": 0}), st.just(np.zeros(D, complex)))


@FUZZ
@given(data=st.data())
def test_skeleton(fig, data):
    sk = fig.skeleton
    p = data.draw(pose_inputs(sk.n_dofs))
    outcome(sk.fk, p)
    outcome(sk.joint_positions, p)
    outcome(sk.site_positions, p)
    outcome(sk.violations, p)
    outcome(sk.clamp, p)
    outcome(sk.mirror_pose, p)
    outcome(sk.jacobian, p, data.draw(maybe(st.sampled_from(["left_elbow", "left_elbw"]))))
    name = data.draw(maybe(st.sampled_from(["left_elbow.flexion", "pelvis.tz", "left_elbw.flexion"])))
    value = data.draw(maybe(FLOATS))
    mapping = {name: value} if isinstance(name, (str, int, float)) else name
    outcome(sk.pose, mapping)
    outcome(fig.pose, data.draw(maybe(st.just(mapping), st.sampled_from(["t_pose", "nope"]), st.just(4))))


# ------------------------------------------------------------------------------------ IK and reach


@FUZZ
@given(target=VEC3, orientation=maybe(st.none(), unit_quats(), st.just([0, 0, 0, 0]), arrays((4,))),
       effector=maybe(st.sampled_from(["right_hand", "left_foot", "pelvis", "right_hnd"])),
       opts=st.fixed_dictionaries({}, optional={
           "max_iterations": COUNT, "damping": maybe(st.floats(0, 1), FLOATS), "restarts": COUNT,
           "method": maybe(st.sampled_from(["dls", "ccd", "fabrik", "sdls", "bogus"]))}))
def test_reach(fig, target, orientation, effector, opts):
    from figures.reach import reach

    if "restarts" in opts and isinstance(opts["restarts"], int) and opts["restarts"] > 3:
        opts["restarts"] = 3  # keep examples short: the count check is not what is timed
    if "max_iterations" in opts and isinstance(opts["max_iterations"], int) and opts["max_iterations"] > 200:
        opts["max_iterations"] = 200
    res = outcome(reach, fig, effector, target, orientation=orientation, **opts)
    if res is not None:
        assert not fig.skeleton.violations(res.pose), "an IK result must lie inside the limits"


@FUZZ
@given(target=VEC3, dofs=maybe(st.none(), st.just(["nope.x"]), st.just(["right_elbow.flexion", 999]),
                               st.just("right_elbow.flexion")),
       method=st.sampled_from(["dls", "ccd", "fabrik", "two_bone"]),
       pose=maybe(st.none()), opts=st.fixed_dictionaries({}, optional={
           "tolerance": maybe(FLOATS), "seed": COUNT}))
# found by the long profile (issue 22): an empty batch of targets raised IndexError in the seeding
@example(target=np.zeros((0, 3)), dofs=None, method="dls", pose=None, opts={})
def test_ik_solve(fig, target, dofs, method, pose, opts):
    from kinematics import ik

    sk = fig.skeleton
    task = outcome(ik.Position, target, site="right_hand")
    if task is None:
        return
    outcome(ik.solve, sk, [task], pose=pose, method=method, dofs=dofs, max_iterations=50, restarts=0, **opts)


# ------------------------------------------------------------------------------------ figures


@FUZZ
@given(height=maybe(st.floats(0.3, 3.0), FLOATS), mass=maybe(st.floats(1, 500), FLOATS),
       build=maybe(st.sampled_from(["slim", "average", "heavy", "fat"])))
def test_human_build(height, mass, build):
    from figures import human

    fig = outcome(human.build, height, mass, build)
    if fig is not None:
        assert fig.skeleton.n_dofs == 59


@FUZZ
@given(data=st.data())
def test_figure_geometry_and_poses(fig, data):
    from figures import geometry, poses

    p = data.draw(pose_inputs(fig.skeleton.n_dofs))
    outcome(geometry.stick_lines, fig, p)
    outcome(poses.blend, [fig.pose(), data.draw(pose_inputs(fig.skeleton.n_dofs))], data.draw(maybe(st.floats(0, 1))))
    outcome(poses.ground, fig.skeleton, p)
    outcome(poses.validate, fig.skeleton, p)
    outcome(poses.to_dict, fig.skeleton, p)
    outcome(fig.effector_positions, p, data.draw(maybe(st.none(), st.just("right_hand"), st.just("rght_hand"))))


# ------------------------------------------------------------------------------------ face


@FUZZ
@given(text=maybe(st.sampled_from(["1+2+5B+26", "R12A+L14", "12", "", "99", "\u0661\u0662", "6\n+12", "1++2"]),
                  WEIRD_TEXT), scale=maybe(st.floats(0, 2), FLOATS))
def test_facs(text, scale):
    import face

    out = outcome(face.facs_controls, text, scale)
    if out is not None:
        assert all(isinstance(k, str) for k in out)
    outcome(face.parse_facs, text)


@FUZZ
@given(name=maybe(st.sampled_from(["face.jaw_rotation", "au12", "happiness", "face.bogus"])),
       value=maybe(st.floats(0, 1), arrays((3,), st.floats(0, 1)), FLOATS, arrays((2,)), arrays((0,))),
       setting=maybe(st.sampled_from(["jaw_rotation=0.1", "jaw_rotation=\u0661", "jaw_rotation=1_0", "x", "=",
                                      "jaw_rotation=nan"])))
def test_face(face_model, name, value, setting):
    import face
    from face.controls import resolve_controls

    key = name if isinstance(name, str) else "face.jaw_rotation"
    v = outcome(face.deform, {key: value}, model=face_model)
    if v is not None:
        assert v.shape[-1] == 3
    outcome(resolve_controls, face_model, {key: value})
    outcome(face.parse_settings, [setting])
    outcome(face.parse_settings, {key: value})


# ------------------------------------------------------------------------------------ dynamics, kinetoscope


@FUZZ
@given(text=maybe(st.just("duration: 1\nfps: 24\n"), WEIRD_TEXT, st.just("fps: 1e9\nduration: 1\n"),
                  st.just("duration: 1e300\n")))
def test_scene_text(text):
    from kinetoscope.scene import load_scene_text

    if not isinstance(text, str):
        text = repr(text)
    outcome(load_scene_text, text)


@FUZZ
@given(times=TIMES, target=VEC3, radius=maybe(st.floats(0.5, 10), FLOATS), period=maybe(st.floats(1, 20), FLOATS),
       n=COUNT, fov=maybe(st.floats(10, 90), FLOATS))
def test_camera_paths(times, target, radius, period, n, fov):
    from kinetoscope import camera

    for cam in (outcome(camera.orbit, times, target, radius, 1.4, period, fov=fov),
                outcome(camera.follow, times, target),
                outcome(camera.fixed, n, [3.0, -2.0, 1.4], target, fov=fov)):
        if cam is not None:
            assert np.shape(cam.position)[-1:] == (3,)


@FUZZ
@given(data=st.data())
def test_clip_from_poses(fig, data):
    from kinematics.clip import Clip

    t = data.draw(TIMES)
    p = data.draw(maybe(arrays((3, fig.skeleton.n_dofs), st.floats(-0.3, 0.3)), pose_inputs(fig.skeleton.n_dofs)))
    clip = outcome(Clip.from_poses, fig.skeleton, t, p)
    if clip is not None:
        outcome(clip.sample, data.draw(maybe(st.floats(1, 60), FLOATS)))
        outcome(clip.sample, None, data.draw(U))


@FUZZ
@given(times=TIMES, seed=COUNT, text=maybe(st.sampled_from(["0 0.2 AA\n0.2 0.4 M\n", "0 x AA", "", "0.2 0.1 AA"]),
                                          WEIRD_TEXT))
def test_face_time_functions(face_model, times, seed, text):
    import face

    outcome(face.auto_blinks, times, seed)
    ph = outcome(face.parse_phonemes, text)
    if ph is not None:
        outcome(face.viseme_weights, ph, times)
    outcome(face.gaze_angles, face_model, np.array([1.0, 0.0, 0.1]))
    outcome(face.gaze_angles, face_model, times)
