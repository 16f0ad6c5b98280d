"""Scene evaluation: keys in degrees, pinned feet, IK reach, the face on the head, physics, demo."""

import json

import numpy as np
import pytest

from kinematics.data import data_path
from kinetoscope import cli
from kinetoscope.scene import load_scene, load_scene_text


def test_keys_are_degrees_and_translations_are_offsets():
    sc = load_scene_text("fps: 10\nkeys:\n  left_elbow.flexion: [[0, 0, linear], [1, 90]]\n"
                         "  pelvis.tz: [[0, 0, linear], [1, -0.1]]\nface: {enabled: false}\n")
    sk = sc.figure.skeleton
    poses = sc.keyed_poses(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(poses[:, sk.dof_index("left_elbow.flexion")], np.radians([0, 45, 90]))
    base = sk.defaults[sk.dof_index("pelvis.tz")]
    np.testing.assert_allclose(poses[:, sk.dof_index("pelvis.tz")], base + np.array([0, -0.05, -0.1]))


def test_camera_fov_is_degrees_in_the_file_and_radians_in_python():
    """The scene file's ``camera.fov`` is degrees; the camera path (Python) holds radians, and the
    renderer hands VTK its degrees."""
    sc = load_scene_text("fps: 10\nduration: 0.2\ncamera: {fov: 40}\nface: {enabled: false}\n")
    t = np.array([0.0, 0.1])
    poses = sc.keyed_poses(t)
    anim = sc.animation_from_poses(t, poses)
    assert anim.camera.fov == pytest.approx(np.radians(40))
    from kinetoscope import camera
    assert camera.fixed(2, [3.0, 0, 1], [0, 0, 1]).fov == pytest.approx(np.radians(30))

def test_cycle_offset_walk_advances_each_cycle():
    sc = load_scene(data_path("scenes", "walk.yaml"))
    sk = sc.figure.skeleton
    t = np.array([0.2, 1.3, 2.4])
    tx = sc.keyed_poses(t)[:, sk.dof_index("pelvis.tx")]
    # two steps per 1.1 s cycle: the planted sole's 1.7277 m (walk.yaml's first and last tx keys)
    np.testing.assert_allclose(np.diff(tx), -1.5723 - (-3.3), atol=1e-9)
    knee = sc.keyed_poses(t)[:, sk.dof_index("left_knee.flexion")]
    np.testing.assert_allclose(knee, knee[0], atol=1e-9)


@pytest.fixture(scope="module")
def demo_motion():
    sc = load_scene(data_path("scenes", "demo.yaml"))
    times = sc.times(8)
    poses, ik = sc.poses(times)
    return sc, times, poses, ik


def test_demo_feet_stay_planted_and_hand_reaches_the_cup(demo_motion):
    sc, times, poses, _ik = demo_motion
    sk, fig = sc.figure.skeleton, sc.figure
    feet = [fig.effectors["left_foot"], fig.effectors["right_foot"]]
    keyed = sc.keyed_poses(times)
    drift = np.linalg.norm(sk.site_positions(poses, feet) - sk.site_positions(keyed, feet), axis=-1)
    assert drift.max() < 0.005
    hand = sk.site_positions(poses[-1], [fig.effectors["right_hand"]])[0]
    cup = 0.5 * (sc.props["cup"].vertices.min(0) + sc.props["cup"].vertices.max(0))
    # the hand holds the cup on its side and has lifted it 12 cm (issue 16: the demo picks it up)
    lifted = cup + [0.0, 0.0, 0.12]
    assert 0.04 < np.linalg.norm((hand - lifted)[:2]) < 0.08 and abs(hand[2] - lifted[2]) < 0.05
    # before the look-at (2.8 s, which turns the upper spine) and the reach start, the hand
    # follows the keys
    early = times < 2.8
    np.testing.assert_allclose(sk.site_positions(poses[early], [fig.effectors["right_hand"]]),
                               sk.site_positions(keyed[early], [fig.effectors["right_hand"]]), atol=0.005)


def test_demo_face_rides_the_head_and_smiles(demo_motion):
    from kinetoscope.face_track import face_api
    sc, times, poses, ik = demo_motion
    anim = sc.animation_from_poses(times, poses, ik)
    face = next(d for d in anim.deform if d.name == "face")
    assert face.points.shape[0] == len(times)
    lm = face_api().model.mesh.landmarks
    sk = sc.figure.skeleton
    head = anim.world[:, sk.joint_index("head"), :3, 3]
    chin = face.points[:, lm["chin"]]
    assert np.all(np.linalg.norm(chin - head, axis=1) < 0.15)  # mounted on the head, every frame
    # the smile: mouth corners rise relative to the upper lip from t=0 to t=2 s
    def corner_lift(f):
        p = face.points[f]
        R = anim.world[f, sk.joint_index("head"), :3, :3]
        return ((p[lm["mouth_corner_left"]] - p[lm["upper_lip"]]) @ R[:, 2])
    assert corner_lift(int(3.0 * 8)) > corner_lift(0) + 0.001  # smiling, not speaking
    assert "head" not in [r.name for r in anim.rigid]
    # face.gaze = cup, faded in from 2.8 s and held to the end: ahead at first, down at the cup on the approach
    model = face_api().model
    pitch = face.params[:, model.index("eye_pitch_left")]
    looking = np.argmin(np.abs(times - 3.9))  # the gaze at full weight, on the approach to the cup
    assert abs(pitch[0]) < 0.02 and abs(pitch[looking]) > 0.2
    # the explicit blink (face.au45 at 2.63 s) closes the eyes
    blink = face.params[:, model.index("blink_left")]
    assert blink[int(round(2.63 * 8))] > 0.5 > blink[0]


def test_simulate_and_compare_json(tmp_path, capsys, monkeypatch):
    scene = tmp_path / "s.yaml"
    scene.write_text("fps: 12\nduration: 0.5\nface: {enabled: false}\nsize: 96x80\n"
                     "keys:\n  left_shoulder.flexion: [[0, 0], [0.5, 40]]\n")
    code = cli.main(["simulate", str(scene), "--mode", "track", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    assert set(data) >= {"mode", "root", "controller", "duration_s", "fell", "fell_at_s", "rms_joint_error_deg",
                         "support_force_rms_N", "cheat_wrench_rms_N", "max_floor_penetration_m",
                         "max_rom_excess_deg", "realtime_factor"}
    assert (data["root"], data["controller"], data["support_force_rms_N"]) == ("free", "wbc", 0.0)
    assert data["mode"] == "track" and not data["fell"] and data["rms_joint_error_deg"] < 5
    import sys
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)  # a terminal: compare shows its steps
    code = cli.main(["compare", str(scene), "-o", str(tmp_path / "cmp"), "--json"])
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert code == 0
    steps = [ln for ln in captured.err.splitlines() if ln.startswith("compare ")]
    assert [s.split(":")[0] for s in steps[:3]] == ["compare 1/3", "compare 2/3", "compare 3/3"]
    assert "simulating 6 frames" in steps[0] and steps[-1].startswith("compare done")
    assert "rendering compare.mp4" in captured.err  # the video's own progress bar
    assert json.loads((tmp_path / "cmp" / "metrics.json").read_text())["simulate"]["mode"] == "track"
    import imageio.v2 as iio2
    reader = iio2.get_reader(out["video"])
    assert reader.count_frames() == 6 and reader.get_data(0).shape[1] == 192  # two viewports


def test_demo_command_renders_video_and_still(tmp_path, capsys, monkeypatch):
    import imageio.v2 as iio2

    from kinetoscope import demo
    monkeypatch.setattr(demo, "DEMO_STILL_TIME", 1.0)
    code = cli.main(["demo", "--out", str(tmp_path), "--size", "96x72", "--fps", "2"])
    out = capsys.readouterr().out.split()
    assert code == 0 and out == [str(tmp_path / "demo.mp4"), str(tmp_path / "demo.png")]
    assert iio2.get_reader(out[0]).count_frames() == 13
    assert iio2.imread(out[1]).shape[:2] == (72, 96)


def test_curves_command(tmp_path, capsys):
    code = cli.main(["curves", str(data_path("scenes", "demo.yaml")), "-o", str(tmp_path / "c.png")])
    assert code == 0 and (tmp_path / "c.png").stat().st_size > 10_000


def test_notebook_plotter_and_view_without_display(monkeypatch, capsys):
    from kinetoscope import viewer
    sc = load_scene_text("fps: 4\nduration: 1\nface: {enabled: false}\nsize: 96x80\n"
                         "keys:\n  left_elbow.flexion: [[0, 0], [1, 90]]\n")
    pl = viewer.notebook(sc, time=0.5)
    img = pl.screenshot(None, return_img=True)
    assert img.shape[:2] == (80, 96)
    pl.close()
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(viewer, "has_display", lambda: False)
    assert cli.main(["view", str(data_path("scenes", "walk.yaml"))]) == 2
    assert "no display" in capsys.readouterr().err


def test_ik_keeps_the_arm_out_of_an_avoided_prop():
    """A reach over a box: with ``avoid: true`` the hand's capsule stays out of the box."""
    from figures.reach import body_capsules
    text = """fps: 4
duration: 1
face: {enabled: false}
props:
  - {name: block, type: box, position: [0.35, -0.2, 0.0], size: [0.2, 0.2, 1.0], avoid: %s}
ik:
  - {task: pin, effector: left_foot}
  - {task: pin, effector: right_foot}
  - {task: reach, effector: right_hand, target: [0.35, -0.2, 1.05], start: 0, blend: 0}
"""
    results = {}
    for avoid in ("false", "true"):
        sc = load_scene_text(text % avoid)
        times = sc.times()
        poses, _ik = sc.poses(times)
        sk = sc.figure.skeleton
        hand = sk.site_positions(poses[-1], [sc.figure.effectors["right_hand"]])[0]
        caps = [c for c in body_capsules(sc.figure) if c.joint == "right_wrist"]
        w = sk.fk(poses[-1])[sk.joint_index("right_wrist")]
        lowest = min((w[:3, :3] @ p + w[:3, 3])[2] - c.radius for c in caps for p in (c.start, c.end))
        results[avoid] = (np.linalg.norm(hand - [0.35, -0.2, 1.05]), lowest)
    assert results["false"][0] < 0.01            # without avoidance the palm goes to the target
    assert results["true"][1] > 1.0 - 2e-3       # with it the hand stays above the box top


def test_a_broken_sibling_package_fails_loudly_instead_of_skipping_checks():
    """If ``face`` cannot be imported, loading a scene is an import error, not a scene whose face
    names and ranges went unchecked (the adapter layer that swallowed it is gone)."""
    import subprocess
    import sys
    code = ("import sys; sys.modules['face.rig'] = None\n"   # importing face.rig now fails
            "from kinetoscope.scene import load_scene_text\n"
            "load_scene_text('face: {expression: {au12: 7}}\\n')\n"
            "print('validated')\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False)
    assert out.returncode != 0 and "validated" not in out.stdout
    assert "import of face.rig halted" in out.stderr   # the ImportError itself, unswallowed
