"""Rendering on pixels: where the figure is, that it moves, that the smile changes the mouth;
GIF / MP4 / PNG outputs read back with imageio; atomic writes."""

import imageio.v2 as iio2
import imageio.v3 as iio
import numpy as np
import pytest

from kinetoscope import bodies, camera
from kinetoscope.animation import Animation
from kinetoscope.render import Renderer, output_kind, vertex_normals, write_animation

SIZE = (160, 120)
FLOORLESS = {"enabled": False}


@pytest.fixture(scope="module")
def figure():
    return bodies.build_figure()


def _anim(figure, poses, cam=None):
    poses = np.atleast_2d(poses)
    n = len(poses)
    cam = cam or camera.fixed(n, [4.0, 0.0, 0.9], [0.0, 0.0, 0.9], fov=np.radians(30))
    a = Animation(np.arange(n) / 24.0, figure.skeleton.fk(poses),
                  bodies.rigid_parts(figure, "volume"), camera=cam, floor=FLOORLESS)
    a.aids.time = False
    return a


def _background(img):
    return np.all(img > 245, axis=-1)


def _patch(img, rc, half=4):
    r, c = (int(round(v)) for v in rc)
    return img[max(r - half, 0):r + half + 1, max(c - half, 0):c + half + 1].astype(int)


def test_figure_is_where_it_should_be(figure):
    sk = figure.skeleton
    pose = sk.defaults
    with Renderer([_anim(figure, pose)], size=SIZE) as ren:
        img = next(ren.frames([0]))
        inside = ren.project(sk.joint_positions(pose)[[sk.joint_index("pelvis"),
                                                       sk.joint_index("vertebra_4"),
                                                       sk.joint_index("left_knee")]])
    bg = _background(img)
    for r, c in inside:
        assert not bg[int(round(r)), int(round(c))], (r, c)
    # the figure faces the camera and is centred: the outer columns are background
    assert bg[:, :30].all() and bg[:, -30:].all()
    # it spans most of the image height (1.75 m in a 2.1 m view)
    rows = np.flatnonzero(~bg.all(axis=1))
    assert rows.max() - rows.min() > 0.7 * SIZE[1]


def test_moving_an_arm_changes_pixels_there_only(figure):
    sk = figure.skeleton
    down = sk.defaults.copy()
    up = sk.pose({"right_shoulder.pivot": 90.0}, degrees=True)
    with Renderer([_anim(figure, np.stack([down, up]))], size=SIZE) as ren:
        a, b = list(ren.frames([0, 1]))
        hand = ren.project(sk.site_positions(up, ["right_hand"]))[0]
        foot = ren.project(sk.site_positions(up, ["left_heel"]))[0]
    assert np.abs(_patch(a, hand) - _patch(b, hand)).mean() > 40
    assert np.abs(_patch(a, foot) - _patch(b, foot)).mean() < 1


def test_frames_differ_when_the_figure_moves(figure):
    sk = figure.skeleton
    poses = np.stack([sk.pose({"left_elbow.flexion": v, "pelvis.yaw": v / 3}, degrees=True)
                      for v in (0.0, 60.0, 120.0)])
    with Renderer([_anim(figure, poses)], size=SIZE) as ren:
        imgs = list(ren.frames())
    assert all(np.abs(imgs[i].astype(int) - imgs[i + 1]).sum() > 1000 for i in range(2))


def test_smile_changes_the_mouth_pixels(figure):
    from kinetoscope.face_track import face_api
    from kinetoscope.stills import face_animation
    api = face_api()
    neutral = api.model.params({})
    smile = api.model.params({"zygomatic_major_left": 1.0, "zygomatic_major_right": 1.0})
    imgs, corners, brows = [], None, None
    for p in (neutral, smile):
        anim = face_animation(figure, p)
        anim.aids.time = False
        with Renderer([anim], size=(160, 160)) as ren:
            imgs.append(next(ren.frames([0])))
            if corners is None:
                face = next(d for d in anim.deform if d.name == "face")
                lm = api.model.mesh.landmarks
                corners = ren.project(face.points[0][[lm["mouth_corner_left"], lm["mouth_corner_right"]]])
                brows = ren.project(face.points[0][[lm["brow_outer_left"], lm["brow_outer_right"]]])
    diff = np.abs(imgs[0].astype(int) - imgs[1])
    mouth = np.mean([_patch(diff, c, 5).mean() for c in corners])
    brow = np.mean([_patch(diff, c, 5).mean() for c in brows])
    assert mouth > 4 * max(brow, 0.5)


def test_gif_mp4_png_and_frames_folder(tmp_path, figure):
    sk = figure.skeleton
    poses = np.stack([sk.pose({"right_elbow.flexion": v}, degrees=True) for v in (0, 30, 60, 90, 120)])
    anim = _anim(figure, poses)
    gif = write_animation(anim, tmp_path / "a.gif", size=SIZE).path
    assert iio.imread(gif, index=None).shape == (5, SIZE[1], SIZE[0], 3)
    mp4 = write_animation(anim, tmp_path / "a.mp4", size=SIZE, fps=12).path
    reader = iio2.get_reader(mp4)
    assert reader.count_frames() == 5 and reader.get_meta_data()["fps"] == pytest.approx(12)
    png = write_animation(anim, tmp_path / "a.png", size=SIZE, still=2).path
    assert iio.imread(png).shape[:2] == (SIZE[1], SIZE[0])
    res = write_animation(anim, tmp_path / "frames", size=SIZE, frames=(1, 4))
    assert sorted(p.name for p in res.path.iterdir()) == [f"frame_{i:05d}.png" for i in (1, 2, 3)]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.gif", "a.mp4", "a.png", "frames"]


def test_interrupted_render_leaves_no_file(tmp_path, figure, monkeypatch):
    sk = figure.skeleton
    anim = _anim(figure, np.stack([sk.defaults] * 4))
    calls = {"n": 0}
    original = Renderer.image

    def failing(self):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return original(self)

    monkeypatch.setattr(Renderer, "image", failing)
    for name in ("b.mp4", "b.gif"):
        calls["n"] = 0
        with pytest.raises(KeyboardInterrupt):
            write_animation(anim, tmp_path / name, size=SIZE)
    assert list(tmp_path.iterdir()) == []


def test_output_kind_and_bad_extension(tmp_path):
    from kinematics.errors import KinetoscopeError
    assert output_kind(tmp_path / "x.png", 1) == "png"
    assert output_kind(tmp_path / "x.png", 3) == "frames"
    assert output_kind(str(tmp_path) + "/", 3) == "frames"
    assert output_kind(tmp_path / "x.MP4", 3) == "mp4"
    with pytest.raises(KinetoscopeError, match="valid: .png"):
        output_kind(tmp_path / "x.avi", 3)


def test_vertex_normals_of_a_sphere_point_outward():
    import trimesh
    s = trimesh.creation.icosphere(3)
    n = vertex_normals(np.asarray(s.vertices), np.asarray(s.faces))
    np.testing.assert_allclose(np.sum(n * s.vertices, axis=1), 1.0, atol=0.01)


def test_scene_lights_replace_the_default_kit(figure):
    sk = figure.skeleton
    imgs = []
    for intensity in (0.25, 1.0):
        anim = _anim(figure, sk.defaults)
        anim.lights = [{"type": "headlight", "position": [0, 0, 0], "color": (1.0, 1.0, 1.0),
                        "intensity": intensity}]
        with Renderer([anim], size=SIZE) as ren:
            imgs.append(next(ren.frames([0])).astype(float))
    body = ~_background(imgs[1].astype(np.uint8))
    assert imgs[0][body].mean() < 0.6 * imgs[1][body].mean()
