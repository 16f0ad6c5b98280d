"""The demo's look-at: no hitch from frame to frame, never hard on a limit, and the face rig's eyes
pointing exactly at the cup on every representation while it is within their range."""

import numpy as np
import pytest

from face import rig
from figures import gaze
from kinematics.data import data_path
from kinetoscope.scene import load_scene

CUP = np.array([0.42, -0.30, 0.85])   # the demo cup's centre (the face's gaze target)


@pytest.fixture(scope="module")
def demo_poses():
    scene = load_scene(data_path("scenes", "demo.yaml"))
    times = scene.times()
    poses, report = scene.poses(times)
    return scene, times, poses, report


def test_the_demo_look_at_has_no_hitch_and_no_joint_on_its_limit(demo_poses):
    scene, times, poses, report = demo_poses
    sk = scene.figure.skeleton
    twist, flex = gaze.gaze_dofs(scene.figure)
    idx = sk.dof_indices(twist + flex)
    q = poses[:, idx]
    # the look-at does turn the head toward the cup (down and to the figure's right) while it has
    # its full weight (3.7-4.0 s: the approach; it fades out as the hand closes and lifts the cup)
    full = (times > 3.7) & (times < 4.0)
    assert np.all(q[full, 0] < -np.radians(5)) and np.all(q[full, len(twist)] > np.radians(10))
    # and keeps looking at the cup through the lift (5.2-6.2 s), the hand holding the cup: the
    # second look-at pass after the body's IK shares the turn with the spine, the arm re-solved
    lift = (times > 5.2) & (times < 6.2)
    assert np.all(q[lift, 0] < -np.radians(5)) and np.all(q[lift, len(twist)] > np.radians(10))
    assert np.all(q[lift, len(twist) - 1] < -np.radians(1))   # vertebra_3 turns too
    # soft limits: no joint of the chain on its limit at any frame
    room = np.minimum(q - sk.lower[idx], sk.upper[idx] - q)
    assert room.min() >= gaze.SOFT_MARGIN - 1e-9
    # and none within 2 deg of its limit while a joint further down the chain has more
    margin = np.radians(2.0)
    for names in (twist, flex):
        k = sk.dof_indices(names)
        v = poses[:, k]
        side = np.where(v >= 0, sk.upper[k] - v, v - sk.lower[k])
        for a in range(len(names)):
            for b in range(a + 1, len(names)):
                assert not np.any((side[:, a] < margin) & (side[:, b] > margin)), (names[a], names[b])
    # no hitch: bounded steps and accelerations of every chain angle (the old IK look-at jumped
    # 83 -> 84; the demo's 0.9 s blends turn the head ~75 degrees in and back out while the body
    # leans into the grasp: a smoothstep of that peaks near 2.8 deg per frame at 24 fps)
    step = np.abs(np.diff(q, axis=0))
    assert step.max() < np.radians(3.0)
    assert np.abs(np.diff(q, 2, axis=0)).max() < np.radians(1.5)
    # the hand still holds the cup (the grasp's wrist frame) and the feet stay pinned
    kinds = [t["task"] for t in scene.spec["ik"]] + ["grasp"]   # the hands: grasp, after ik[]
    res = report["residual_m"]
    assert res.shape[1] == len(kinds)
    for i, k in enumerate(kinds):
        if k in ("reach", "pin", "grasp"):
            assert np.nanmax(res[:, i]) < 2e-3, k
    grasping = np.isfinite(res[:, -1])
    assert grasping[lift].all()


def _eye_errors(anim, model, cup=CUP):
    """Angle (radians) between each drawn eye's axis and the direction to the cup (3,) or
    (F, 3), (F, 2)."""
    face = next(d for d in anim.deform if d.name == "face")
    rest = np.asarray(model.mesh.vertices)
    out = []
    for side in ("left", "right"):
        ball = np.flatnonzero(model.mesh.part_mask(f"eyeball_{side}"))
        # the front pole (the pupil's centre) and the back pole of the eyeball: their midpoint is
        # the eye's centre and their difference its axis, whatever moved or scaled the eye
        front, back = ball[np.argmax(rest[ball, 0])], ball[np.argmin(rest[ball, 0])]
        axis = face.points[:, front] - face.points[:, back]
        centre = 0.5 * (face.points[:, front] + face.points[:, back])
        want = cup - centre
        c = np.sum(axis * want, 1) / np.linalg.norm(axis, axis=1) / np.linalg.norm(want, axis=1)
        out.append(np.arccos(np.clip(c, -1, 1)))
    return np.stack(out, 1), face.params


@pytest.mark.parametrize("representation", ["stick", "volume", "surface"])
def test_the_face_rig_eyes_point_exactly_at_the_cup(representation):
    scene = load_scene(data_path("scenes", "demo.yaml"))
    anim = scene.animations(representation=representation, frames=(88, 97))[0]
    model = rig.default_model()
    err, params = _eye_errors(anim, model)
    # within the eyes' range at these frames (the gaze weight is 1 from 3.5 s to 4.0 s)
    for n in ("eye_pitch_left", "eye_pitch_right", "eye_yaw_left", "eye_yaw_right"):
        i = model.index(n)
        assert np.all((params[:, i] > model.lower[i] + 1e-3) & (params[:, i] < model.upper[i] - 1e-3))
    assert err.max() < np.radians(0.05), np.degrees(err.max())


def test_the_eyes_stay_on_the_cup_through_the_lift():
    """During the carry (frames 126-149) the look-at keeps its full weight: the drawn eyes point
    at the cup exactly, within the rig's eye range (not on its limit)."""
    scene = load_scene(data_path("scenes", "demo.yaml"))
    anim = scene.animations(representation="surface", frames=(126, 150))[0]
    model = rig.default_model()
    # the cup where the hand has carried it (its drawn track, the oracle of where it is)
    cup_track = next(d for d in anim.deform if d.name == "cup").points
    cup = 0.5 * (cup_track.min(axis=1) + cup_track.max(axis=1))
    assert cup[-1, 2] - CUP[2] > 0.08                    # lifted by then
    err, params = _eye_errors(anim, model, cup)
    for n in ("eye_pitch_left", "eye_pitch_right", "eye_yaw_left", "eye_yaw_right"):
        i = model.index(n)
        assert np.all((params[:, i] > model.lower[i] + 1e-3) & (params[:, i] < model.upper[i] - 1e-3))
    assert err.max() < np.radians(0.05), np.degrees(err.max())
