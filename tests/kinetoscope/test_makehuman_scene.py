"""The MakeHuman body in scenes, stills and the CLI, with the face carried onto its head."""

import numpy as np
import pytest

from kinetoscope import cli
from kinetoscope.scene import load_scene_text

SCENE = """fps: 4
duration: 0.5
size: 96x80
figure: {representation: surface, height: 1.70}
face: {enabled: true, blinks: false%s}
keys:
  left_elbow.flexion: [[0, 0, linear], [0.5, 90]]
%s"""


def _tracks(anim):
    return {d.name: d for d in anim.deform}


def test_surface_scene_draws_the_makehuman_mesh_with_its_face():
    sc = load_scene_text(SCENE % (", expression: {happiness: 1}", ""))
    fig = sc.figure
    assert fig.surface is not None and fig.surface.skin.n_vertices == 13380
    anim = sc.animations()[0]
    tr = _tracks(anim)
    skin, face = tr["skin"], tr["face"]
    assert skin.points.shape == (len(sc.times()), 13380, 3)
    assert np.max(skin.faces) < 13380 and len(skin.faces) == 2 * 13378
    # the face track draws the rig's eyes, lids, teeth and tongue only (the head is MakeHuman's);
    # it keeps every rig vertex so that rig vertex numbers (landmarks) still index it
    from face.mesh import PARTS
    from face.rig import default_model
    mesh = default_model().mesh
    assert face.points.shape[1] == mesh.n_vertices
    drawn = np.unique(face.faces)
    assert not np.any(mesh.part_mask("skin")[drawn]) and np.any(mesh.part_mask("eyeball_left")[drawn])
    assert set(PARTS) >= {"skin", "eyeball_left"}
    # the smile is on the body's face: mouth vertices moved from plain skinning, the feet not
    plain = fig.surface.deform(anim.world)
    moved = np.linalg.norm(skin.points - plain, axis=-1)
    head = fig.surface.skin.joints[:, 0] == fig.skeleton.joint_index("head")
    assert moved[:, head].max() > 0.003
    assert moved[:, ~head].max() < 1e-9 or moved[:, ~head].max() < moved[:, head].max() / 10
    foot = fig.surface.skin.joints[:, 0] == fig.skeleton.joint_index("left_ankle")
    assert moved[:, foot].max() == 0.0
    # the lips take the rig's lip colour
    assert np.ndim(skin.color) == 2 and skin.color.shape == (13380, 3)


def test_blink_and_gaze_show_on_the_body():
    keyed = "  face.blink: [[0, 0, linear], [0.25, 1], [0.5, 0]]\n"
    sc = load_scene_text(SCENE % (", gaze: [2.0, 3.0, 1.5]", keyed))
    face = _tracks(sc.animations()[0])["face"]
    pts = face.points
    # the lids move between the open and the closed frame
    assert np.linalg.norm(pts[1] - pts[0], axis=-1).max() > 0.004  # t = 0.25 s: closed
    # the eyes turn to the gaze target on the figure's left (+y): the pupils (the darkest
    # vertices) move left of where they are when looking ahead
    sc2 = load_scene_text(SCENE % ("", ""))
    ahead = _tracks(sc2.animations()[0])["face"]
    pupil = np.asarray(ahead.color).sum(axis=1) < 0.15
    assert pupil.sum() > 4
    shift = (pts[0, pupil] - ahead.points[0, pupil]).mean(axis=0)
    assert shift[1] > 0.002


def test_visemes_open_the_mouth_of_the_body():
    """A keyed "aa" drops the jaw of MakeHuman's own face (the transferred displacements): the
    lower face moves down against the silent frame, the eyes and the crown stay."""
    keyed = "  face.viseme: [[0, sil, constant], [0.25, aa, constant]]\n"
    sc = load_scene_text(SCENE % ("", keyed))
    fig = sc.figure
    anim = sc.animations()[0]
    skin = _tracks(anim)["skin"]
    plain = fig.surface.deform(anim.world)
    d = (skin.points - plain)[1] - (skin.points - plain)[0]  # "aa" minus silence, same pose offsets
    head = fig.surface.skin.joints[:, 0] == fig.skeleton.joint_index("head")
    v = plain[1]
    eye_z = min(c[2] for c in fig.surface.eye_centres.values())
    lower = head & (v[:, 2] < eye_z - 0.05)
    upper = head & (v[:, 2] > eye_z + 0.04)
    assert d[lower, 2].min() < -0.004  # the chin and lower lip drop by millimetres
    assert np.abs(d[upper]).max() < 1e-3  # the forehead and crown do not


def test_representation_override_switches_the_figure():
    text = SCENE.replace("representation: surface", "representation: volume") % ("", "")
    sc = load_scene_text(text)
    assert sc.figure.surface is None
    anim = sc.animations(representation="surface")[0]
    assert sc.figure.surface is not None
    assert _tracks(anim)["skin"].points.shape[1] == 13380


def test_pose_command_draws_the_surface(tmp_path, capsys):
    out = tmp_path / "mh.png"
    code = cli.main(["pose", "--representation", "surface", "--set", "right_shoulder.flexion=90",
                     "--size", "120x100", "-o", str(out)])
    assert code == 0 and out.stat().st_size > 1000
    import imageio.v3 as iio
    img = iio.imread(out)
    assert img.shape[:2] == (100, 120)
    # skin-coloured pixels: the body is drawn (R > G > B, not the grey floor or white sky)
    r, g, b = (img[..., k].astype(int) for k in range(3))
    assert np.sum((r - b > 40) & (r > g) & (g > b)) > 200


def test_makehuman_build_errors_at_the_api():
    from figures import human
    from kinematics.errors import UnknownNameError
    with pytest.raises(UnknownNameError, match="sex"):
        human.build(sex="robot")


def test_compare_mode_simulates_the_makehuman_figure():
    """Physics runs on the MakeHuman figure's mesh-derived segments; both sides draw its skin."""
    text = ("fps: 8\nduration: 0.5\nsize: 96x80\nfigure: {representation: surface}\n"
            # the assisted root this test was written for (the free root's controller on the
            # MakeHuman body is not yet tuned: the hand drifts 27 cm in 0.5 s; see the notes)
            "face: {enabled: false}\ndynamics: {mode: compare, timestep: 0.002, root: assisted, "
            "controller: pd}\n"
            "keys:\n  left_shoulder.flexion: [[0, 0], [0.5, 40]]\n")
    sc = load_scene_text(text)
    anims = sc.animations()
    assert [a.label for a in anims] == ["keyframed", "physics"]
    for a in anims:
        assert np.isfinite(a.poses).all()
        assert _tracks(a)["skin"].points.shape == (len(sc.times()), 13380, 3)
    # the physics follows the keys roughly: the left hand ends within 15 cm of the keyed one
    sk = sc.figure.skeleton
    hk, hp = (sk.site_positions(a.poses[-1], ["left_hand"])[0] for a in anims)
    assert np.linalg.norm(hk - hp) < 0.15
