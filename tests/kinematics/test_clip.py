"""kinematics.clip: sampling, defaults, timing, looping, blending, cross-fades, additive layers and
whole-joint quaternion in-betweening."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from kinematics import rotations as R
from kinematics.clip import Additive, Blend, Clip, CrossFade, additive, blend, crossfade
from kinematics.curves import Channel, Key
from kinematics.errors import KinetoscopeError, SkeletonError, UnknownNameError
from kinematics.skeleton import Dof, Joint, Skeleton

DEG = np.pi / 180


def make_skeleton():
    """A root (3 translations, yaw/pitch/roll), a 3-DOF shoulder, a 2-DOF elbow, a 1-DOF wrist."""
    return Skeleton([
        Joint("pelvis", None, offset=(0, 0, 1.0), dofs=[
            Dof("tx", "translation", (1, 0, 0)), Dof("ty", "translation", (0, 1, 0)),
            Dof("tz", "translation", (0, 0, 1), default=1.0),
            Dof("yaw", axis=(0, 0, 1)), Dof("pitch", axis=(0, 1, 0)), Dof("roll", axis=(1, 0, 0)),
        ]),
        Joint("shoulder", "pelvis", offset=(0, 0.2, 0.5), dofs=[
            Dof("pivot", axis=(-1, 0, 0)), Dof("flexion", axis=(0, -1, 0)), Dof("twist", axis=(0, 0, -1), default=0.2),
        ]),
        Joint("elbow", "shoulder", offset=(0, 0, -0.3), dofs=[Dof("flexion", axis=(0, -1, 0)), Dof("twist", axis=(0, 0, 1))]),
        Joint("wrist", "elbow", offset=(0, 0, -0.25), dofs=[Dof("flexion", axis=(0, 1, 0), default=-0.1)]),
    ])


SK = make_skeleton()
ROT = ["pelvis.yaw", "pelvis.pitch", "pelvis.roll", "shoulder.pivot", "shoulder.flexion", "shoulder.twist",
       "elbow.flexion", "elbow.twist", "wrist.flexion"]


def joint_quat(pose, joint):
    """The joint's rotation from its DOF angles, composed in DOF order (intrinsic)."""
    idx = [i for i in range(SK.n_dofs) if SK.dof_joint[i] == SK.joint_index(joint) and not SK.dof_is_translation[i]]
    q = R.quat_identity(pose.shape[:-1])
    for i in idx:
        q = R.quat_multiply(q, R.quat_from_axis_angle(SK.dof_axis[i], pose[..., i]))
    return q


def key_poses(rng, k=4):
    times = np.cumsum(rng.uniform(0.3, 1.0, size=k)) - 0.3
    poses = np.tile(SK.defaults, (k, 1))
    poses[:, :3] = rng.uniform(-1, 1, size=(k, 3))
    cols = [SK.dof_index(d) for d in ROT]
    poses[:, cols] = rng.uniform(-80, 80, size=(k, len(cols))) * DEG
    poses[:, SK.dof_index("shoulder.flexion")] = rng.uniform(95, 160, size=k) * DEG  # beyond 90: other Euler branch
    return times, poses


angle_lists = st.lists(st.floats(-170, 170, allow_nan=False), min_size=2, max_size=5)


# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["per_dof", "slerp", "squad"])
def test_passes_through_key_poses(mode):
    times, poses = key_poses(np.random.default_rng(1), k=5)
    clip = Clip.from_poses(SK, times, poses, interpolation="catmull_rom", joint_interpolation=mode)
    np.testing.assert_allclose(clip.sample(times=times), poses, atol=1e-9)
    frames = clip.sample(fps=24)
    assert frames.shape == (int(np.floor(times[-1] * 24 + 1e-9)) + 1, SK.n_dofs)
    assert np.all(np.isfinite(frames))
    fk = SK.fk(frames)
    assert fk.shape == (frames.shape[0], len(SK.joints), 4, 4)


@given(angle_lists, st.sampled_from(["per_dof", "slerp", "squad"]))
def test_keys_reproduced_property(angles, mode):
    times = np.arange(len(angles), dtype=float)
    poses = [{"shoulder.flexion": a, "shoulder.pivot": a / 3, "elbow.flexion": abs(a) / 2} for a in angles]
    clip = Clip.from_poses(SK, times, poses, degrees=True, interpolation="linear", joint_interpolation=mode)
    got = clip.sample(times=times)
    np.testing.assert_allclose(got[:, SK.dof_index("shoulder.flexion")], np.radians(angles), atol=1e-9)
    np.testing.assert_allclose(got[:, SK.dof_index("elbow.flexion")], np.radians(np.abs(angles)) / 2, atol=1e-9)


def test_unkeyed_dofs_hold_defaults():
    clip = Clip(SK, {"elbow.flexion": [Key(0.0, 0.0), Key(2.0, 1.0)]})
    out = clip.sample(fps=10)
    keyed = SK.dof_index("elbow.flexion")
    others = [i for i in range(SK.n_dofs) if i != keyed]
    np.testing.assert_array_equal(out[:, others], np.broadcast_to(SK.defaults[others], (out.shape[0], len(others))))
    np.testing.assert_allclose(out[:, keyed], np.linspace(0, 1, 21), atol=1e-12)
    assert SK.defaults[SK.dof_index("shoulder.twist")] == 0.2
    # whole-joint mode: an unkeyed DOF of a keyed joint holds its default at every key
    c2 = Clip(SK, {"shoulder.flexion": [Key(0.0, 0.0), Key(1.0, 1.0)]}, joint_interpolation="slerp")
    np.testing.assert_allclose(c2.sample(times=[0.0, 1.0])[:, SK.dof_index("shoulder.twist")], 0.2, atol=1e-12)
    empty = Clip(SK)
    assert empty.duration == 0.0
    np.testing.assert_array_equal(empty.sample(times=0.3), SK.defaults)


def test_sampling_shapes_and_duration():
    clip = Clip(SK, {"pelvis.tx": [(0.0, 0.0), (1.5, 3.0)]}, fps=10)
    assert clip.duration == 1.5
    assert clip.sample().shape == (16, SK.n_dofs)
    np.testing.assert_allclose(clip.frame_times(4), [0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5])
    assert clip.sample(times=0.75).shape == (SK.n_dofs,)
    np.testing.assert_allclose(clip.sample(times=0.75)[0], 1.5)
    assert Clip(SK, {"pelvis.tx": [(0.0, 0.0)]}, duration=2.0).sample(fps=2).shape == (5, SK.n_dofs)


def test_bad_names_and_options():
    with pytest.raises(UnknownNameError, match="did you mean 'elbow.flexion'"):
        Clip(SK, {"elbow.flexon": [Key(0, 0.0)]})
    with pytest.raises(UnknownNameError, match="elbow"):
        Clip(SK, {}, joint_interpolation={"elbw": "slerp"})
    with pytest.raises(UnknownNameError, match="slerp"):
        Clip(SK, {}, joint_interpolation="slurp")
    with pytest.raises(UnknownNameError, match="cycle_offset"):
        Clip(SK, {"pelvis.tx": [(0, 0.0), (1, 1.0)]}).looped("cycl")
    with pytest.raises(KinetoscopeError, match="zero duration"):
        Clip(SK, {"pelvis.tx": [(0, 0.0)]}).looped("cycle").sample(times=[0.5])
    with pytest.raises(KinetoscopeError, match="fps"):
        Clip(SK, fps=0)
    with pytest.raises(KinetoscopeError, match="scalars"):
        Clip(SK, {"pelvis.tx": Channel([Key(0, [0.0, 1.0])])})
    skew = Skeleton([Joint("j", None, dofs=[Dof("a", axis=(1, 1, 0)), Dof("b", axis=(0, 0, 1))])])
    with pytest.raises(SkeletonError, match="coordinate"):
        Clip(skew, {"j.a": [(0, 0.0), (1, 1.0)]}, joint_interpolation="slerp")


def test_offset_and_scale():
    clip = Clip(SK, {"pelvis.tx": [Key(0, 0.0, "catmull_rom"), Key(1, 2.0, "catmull_rom"), Key(2, 1.0)]})
    t = np.linspace(0, 2, 17)
    base = clip.sample(times=t)
    late = clip.shifted(1.5)
    np.testing.assert_allclose(late.sample(times=t + 1.5), base)
    assert late.end == 3.5
    slow = clip.scaled(2.0)
    assert slow.duration == 4.0
    np.testing.assert_allclose(slow.sample(times=2 * t), base)
    assert slow.sample().shape[0] == 4 * 30 + 1
    np.testing.assert_allclose(clip.scaled(0.5).shifted(1.0).sample(times=1.0 + t / 2), base)


def test_looping_modes():
    clip = Clip(SK, {
        "pelvis.tx": [Key(0, 0.0), Key(1, 0.5), Key(2, 1.0)],
        "elbow.flexion": [Key(0, 0.1, "catmull_rom"), Key(0.7, 0.9, "catmull_rom"), Key(2, 0.1)],
    })
    t = np.linspace(0, 2, 21)[:-1]  # a period boundary belongs to the next cycle (documented)
    base = clip.sample(times=t)
    cyc = clip.looped("cycle")
    np.testing.assert_allclose(cyc.sample(times=t + 2.0), base, atol=1e-12)
    np.testing.assert_allclose(cyc.sample(times=t - 4.0), base, atol=1e-12)
    mir = clip.looped("mirror")
    np.testing.assert_allclose(mir.sample(times=2.0 + t), clip.sample(times=2.0 - t), atol=1e-12)
    np.testing.assert_allclose(mir.sample(times=4.0 + t), base, atol=1e-12)
    walk = clip.looped("cycle_offset", dofs=["pelvis.tx"])
    shifted = walk.sample(times=t + 4.0)
    tx = SK.dof_index("pelvis.tx")
    np.testing.assert_allclose(shifted[:, tx], base[:, tx] + 2.0, atol=1e-12)  # two cycles, +1 m each
    el = SK.dof_index("elbow.flexion")
    np.testing.assert_allclose(shifted[:, el], base[:, el], atol=1e-12)  # not accumulated
    # without a DOF list every DOF accumulates its (last - first): elbow's is 0 here anyway
    np.testing.assert_allclose(clip.looped("cycle_offset").sample(times=t + 2.0)[:, tx], base[:, tx] + 1.0)


def test_blending_weights():
    a = Clip(SK, {"pelvis.tx": [(0, 0.0), (1, 1.0)], "elbow.flexion": [(0, 0.4)]})
    b = Clip(SK, {"pelvis.tx": [(0, 2.0), (1, 4.0)], "wrist.flexion": [(0, 0.5)]})
    t = np.linspace(0, 1, 11)
    pa, pb = a.sample(times=t), b.sample(times=t)
    mix = blend([a, b], [1.0, 3.0])
    np.testing.assert_allclose(mix.sample(times=t), 0.25 * pa + 0.75 * pb, atol=1e-14)
    np.testing.assert_allclose(Blend([a, b], [0.2, 0.3], normalize=False).sample(times=t), 0.2 * pa + 0.3 * pb)
    # an unkeyed DOF in one clip blends with its default
    el = SK.dof_index("elbow.flexion")
    np.testing.assert_allclose(mix.sample(times=t)[:, el], 0.25 * 0.4 + 0.75 * SK.defaults[el])
    # a time-varying weight curve: all a at t = 0, all b at t = 1
    wb = Channel([Key(0.0, 0.0), Key(1.0, 1.0)])
    wa = Channel([Key(0.0, 1.0), Key(1.0, 0.0)])
    ramp = blend([a, b], [wa, wb]).sample(times=t)
    np.testing.assert_allclose(ramp, (1 - t)[:, None] * pa + t[:, None] * pb, atol=1e-14)
    with pytest.raises(KinetoscopeError, match="sum to zero"):
        blend([a, b], [1.0, -1.0]).sample(times=t)
    with pytest.raises(KinetoscopeError, match="2 motions"):
        blend([a, b], [1.0])
    other = Skeleton([Joint("r", None, dofs=[Dof("x")])])
    with pytest.raises(SkeletonError):
        blend([a, Clip(other)])


@given(st.floats(0.0, 10.0), st.floats(0.01, 10.0))
def test_blend_is_convex_combination(wa, wb):
    a = Clip(SK, {"pelvis.tx": [(0, 0.0), (1, 1.0)]})
    b = Clip(SK, {"pelvis.tx": [(0, 5.0), (1, 7.0)]})
    got = blend([a, b], [wa, wb]).sample(times=[0.5])[0, 0]
    np.testing.assert_allclose(got, (wa * 0.5 + wb * 6.0) / (wa + wb), rtol=1e-12)


def test_crossfade_endpoints_and_easing():
    a = Clip(SK, {"pelvis.tx": [(0, 0.0), (4, 4.0)]}, name="walk")
    b = Clip(SK, {"pelvis.tx": [(0, 10.0), (4, 14.0)]}, name="run")
    fade = crossfade(a, b, start=1.0, length=2.0)
    t = np.array([0.0, 0.5, 1.0, 2.0, 3.0, 4.0])
    got = fade.sample(times=t)[:, 0]
    # before the fade: a; after it: b played from its own t = 0 at the fade start
    np.testing.assert_allclose(got[:3], t[:3])
    np.testing.assert_allclose(got[4:], 10.0 + (t[4:] - 1.0))
    np.testing.assert_allclose(got[3], 0.5 * 2.0 + 0.5 * 11.0)
    assert fade.duration == 5.0  # b ends at 1 + 4
    eased = crossfade(a, b, 1.0, 2.0, easing="quad_in")
    np.testing.assert_allclose(eased.weight([1.0, 2.0, 3.0]), [0.0, 0.25, 1.0])
    np.testing.assert_allclose(eased.sample(times=[2.0])[0, 0], 0.75 * 2.0 + 0.25 * 11.0)
    cut = CrossFade(a, b, 2.0, 0.0)
    np.testing.assert_allclose(cut.sample(times=[1.99, 2.0])[:, 0], [1.99, 12.0])
    with pytest.raises(UnknownNameError, match="easing"):
        crossfade(a, b, 1.0, 1.0, easing="quad_inn")


def test_additive_layer():
    walk = Clip(SK, {"pelvis.tx": [(0, 0.0), (1, 1.0)], "shoulder.flexion": [(0, 0.3), (1, 0.5)]})
    wave = Clip(SK, {"elbow.flexion": [Key(0, 0.0, "sine_in_out"), Key(0.5, 1.2, "sine_in_out"), Key(1, 0.0)],
                     "shoulder.flexion": [(0, 1.0)]})
    t = np.linspace(0, 1, 11)
    base, layer = walk.sample(times=t), wave.sample(times=t)
    out = additive(walk, wave).sample(times=t)
    np.testing.assert_allclose(out, base + layer - SK.defaults, atol=1e-14)
    # a layer sitting at its reference pose adds nothing
    np.testing.assert_allclose(Additive(walk, wave, reference=wave.sample(times=0.0)).sample(times=[0.0])[0],
                               base[0], atol=1e-14)
    half = Additive(walk, wave, reference={"shoulder.flexion": 1.0}, weight=0.5).sample(times=t)
    ref = SK.pose({"shoulder.flexion": 1.0})
    np.testing.assert_allclose(half, base + 0.5 * (layer - ref), atol=1e-14)
    sf = SK.dof_index("shoulder.flexion")
    np.testing.assert_allclose(half[:, sf], base[:, sf])  # held at the reference: no contribution
    # layers compose: base walk + wave, looped over two cycles
    looped = additive(walk.looped("cycle_offset", dofs=["pelvis.tx"]), wave.looped("cycle"))
    np.testing.assert_allclose(looped.sample(times=t[:-1] + 1.0), out[:-1] + np.eye(SK.n_dofs)[0], atol=1e-12)


def test_whole_joint_slerp_follows_great_circle():
    times, poses = key_poses(np.random.default_rng(7), k=3)
    per_dof = Clip.from_poses(SK, times, poses, interpolation="linear")
    whole = per_dof.with_joint_interpolation({"shoulder": "slerp", "pelvis": "slerp"})
    assert whole.joint_interpolation == {"pelvis": "slerp", "shoulder": "slerp"}
    u = np.linspace(0, 1, 9)
    t = times[0] + u * (times[1] - times[0])
    qk = joint_quat(poses, "shoulder")
    expected = R.slerp(qk[0], qk[1], u)
    got = joint_quat(whole.sample(times=t), "shoulder")
    np.testing.assert_allclose(np.abs(np.sum(got * expected, axis=-1)), 1.0, atol=1e-12)
    # per-DOF curves leave the great circle in between
    lin = joint_quat(per_dof.sample(times=t), "shoulder")
    assert np.max(R.quat_angle(lin, expected)) > 1e-3
    # the root's rotation likewise; its translations still follow their own curves
    qr = joint_quat(poses, "pelvis")
    np.testing.assert_allclose(
        np.abs(np.sum(joint_quat(whole.sample(times=t), "pelvis") * R.slerp(qr[0], qr[1], u), axis=-1)), 1.0, atol=1e-12)
    np.testing.assert_allclose(whole.sample(times=t)[:, :3], per_dof.sample(times=t)[:, :3])
    # angles stay continuous (no 2 pi jumps) between keys
    dense = whole.sample(times=np.linspace(times[0], times[-1], 400))
    assert np.max(np.abs(np.diff(dense, axis=0))) < 0.2


def test_two_dof_joint_projection():
    # keys that differ in one DOF only: the slerp stays on the joint's reachable set
    clip = Clip(SK, {"elbow.flexion": [(0, 0.2), (1, 1.4)], "elbow.twist": [(0, 0.5), (1, 0.5)]},
                joint_interpolation="slerp")
    t = np.linspace(0, 1, 11)
    np.testing.assert_allclose(clip.sample(times=t)[:, SK.dof_index("elbow.flexion")], 0.2 + 1.2 * t, atol=1e-12)
    np.testing.assert_allclose(clip.sample(times=t)[:, SK.dof_index("elbow.twist")], 0.5, atol=1e-12)
    # general keys: the slerp leaves the joint's 2-D set of rotations; the in-between is the
    # slerp with its component about the missing axis (X, appended last) dropped
    keys = {"elbow.flexion": [(0, 0.2), (1, 1.4)], "elbow.twist": [(0, -0.6), (1, 0.7)]}
    out = Clip(SK, keys, joint_interpolation={"elbow": "slerp"}).sample(times=t)
    fl, tw = SK.dof_index("elbow.flexion"), SK.dof_index("elbow.twist")
    qk = joint_quat(out[[0, -1]], "elbow")
    ref = R.slerp(qk[0], qk[1], t)
    e = R.euler_from_quat(ref, "YZX")  # flexion about -Y, twist about +Z, then the missing X
    np.testing.assert_allclose(out[:, fl], -e[:, 0], atol=1e-12)
    np.testing.assert_allclose(out[:, tw], e[:, 1], atol=1e-12)
    dev = R.quat_angle(joint_quat(out, "elbow"), ref)
    np.testing.assert_allclose(dev, np.abs(e[:, 2]), atol=1e-9)
    assert np.max(dev) > 1e-3
    sq = Clip(SK, keys, joint_interpolation={"elbow": "squad"}).sample(times=t)
    np.testing.assert_allclose(sq[[0, -1]][:, [fl, tw]], [[0.2, -0.6], [1.4, 0.7]], atol=1e-12)


def test_human_walk_keys_survive_whole_joint_interpolation():
    """Integration with the real joint tree: every joint's axes decompose, keys come back."""
    import figures.human
    fig = figures.human.build()
    half = [fig.pose(n) for n in ("walk_contact", "walk_down", "walk_passing", "walk_up")]
    sk = fig.skeleton
    keys = np.array(half + [sk.mirror_pose(p) for p in half])
    times = np.linspace(0.0, 1.0, len(keys))
    for mode in ("slerp", "squad"):
        clip = Clip.from_poses(sk, times, keys, joint_interpolation=mode)
        assert len(clip.joint_interpolation) >= 10
        np.testing.assert_allclose(clip.sample(times=times), keys, atol=1e-9)
        frames = clip.sample(fps=60)
        assert np.all(np.isfinite(frames))
        assert np.max(np.abs(np.diff(frames, axis=0))) < 0.3  # no 2 pi jumps


def test_quaternion_blend_and_crossfade():
    rng = np.random.default_rng(3)
    _, poses = key_poses(rng, k=2)
    a = Clip.from_poses(SK, [0.0], poses[:1])
    b = Clip.from_poses(SK, [0.0], poses[1:])
    qa, qb = joint_quat(poses[0], "shoulder"), joint_quat(poses[1], "shoulder")
    qb_al = qb if np.dot(qa, qb) >= 0 else -qb
    mix = blend([a, b], [1.0, 3.0], rotation_blend="quaternion").sample(times=[0.0])
    expected = R.quat_normalize(0.25 * qa + 0.75 * qb_al)
    assert R.quat_angle(joint_quat(mix[0], "shoulder"), expected) < 1e-9
    # single-DOF joints and translations still blend linearly
    lin = blend([a, b], [1.0, 3.0]).sample(times=[0.0])
    wr, tx = SK.dof_index("wrist.flexion"), SK.dof_index("pelvis.tx")
    np.testing.assert_allclose(mix[:, [wr, tx]], lin[:, [wr, tx]])
    # the linear per-DOF blend is a different rotation for poses this far apart
    assert R.quat_angle(joint_quat(lin[0], "shoulder"), expected) > 1e-3
    # quaternion cross-fade: a before, b after, the slerp in between
    fade = crossfade(a, b, 1.0, 2.0, rotation_blend="quaternion")
    out = fade.sample(times=[0.0, 2.0, 3.0])
    np.testing.assert_allclose(out[0], poses[0], atol=1e-9)
    np.testing.assert_allclose(out[2], poses[1], atol=1e-9)
    assert R.quat_angle(joint_quat(out[1], "shoulder"), R.slerp(qa, qb, 0.5)) < 1e-9
    for j in ("pelvis", "elbow"):
        assert R.quat_angle(joint_quat(out[1], j), R.slerp(joint_quat(poses[0], j), joint_quat(poses[1], j), 0.5)) < 0.2
    with pytest.raises(UnknownNameError, match="quaternion"):
        blend([a, b], rotation_blend="quat")
    with pytest.raises(KinetoscopeError, match="normalize"):
        Blend([a, b], normalize=False, rotation_blend="quaternion")
