"""Render the MakeHuman figure's pictures into ``docs/images/`` (``python -m kinetoscope.makehuman_images``).

* ``makehuman_builds.png`` -- slim, average, muscled, heavy (columns); a man and a woman of 25,
  then of 90 years (rows), all 1.75 m;
* ``makehuman_people.png`` -- a woman and a man at 10, 25 and 90 years, average build, each at
  MakeHuman's own stature for that person, one camera for all (sizes compare);
* ``makehuman_face.png`` -- face close-ups: neutral, smiling, speaking ("aa", "oo"), a blink and a
  sideways gaze, all on the MakeHuman head;
* ``makehuman_face_modes.png`` -- the two ways of putting the face on, compared (transfer, replace);
* ``makehuman_skinning.png`` -- LBS and DQS at a deep elbow, knee and shoulder bend;
* ``makehuman_reach.png`` -- a whole-body reach to a target; ``makehuman_walk.png`` -- a walk frame.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from figures import human

from . import camera as cameras
from .animation import DeformTrack
from .readme_images import panel_label, write_png
from .stills import pose_animation, render_images

__all__ = ["render_all", "builds_image", "people_image", "face_image", "skinning_image",
           "reach_image", "walk_image", "face_modes_image"]

VIEW = (1.0, -0.28, 0.1)


def _figure(build="average", sex="male", age=25.0, height=1.75):
    return human.build(height=height, mass=70.0, build=build, sex=sex, age=age)


def _panel(fig, pose=None, size=(240, 480), face=True, direction=VIEW, targets=None):
    pose = fig.skeleton.defaults.copy() if pose is None else pose
    return pose_animation(fig, pose, "surface", face=face, direction=direction,
                          aspect=size[0] / size[1], fov=np.radians(28.0), targets=targets,
                          extra_points=None if targets is None else targets)


FOV = float(np.radians(28.0))  # the whole-figure panels' vertical field of view


def _same_camera(anims, figs, size, direction=VIEW, fov=FOV):
    """One fixed camera for every panel, fitted to the tallest figure: the sizes compare."""
    tall = max(range(len(figs)), key=lambda k: figs[k].height)
    pts = anims[tall].deform[0].points[0]
    pos, focal = cameras.frame_points(pts, fov=fov, direction=direction, aspect=size[0] / size[1],
                                      margin=1.08)
    for a in anims:
        a.camera = cameras.fixed(1, pos, focal, fov=fov)
    return anims


def builds_image(path: Path, size=(200, 400)) -> Path:
    rows = []
    for age in (25.0, 90.0):
        for sex in ("male", "female"):
            figs = [_figure(b, sex, age) for b in human.BUILDS]
            anims = _same_camera([_panel(f, size=size) for f in figs], figs, size)
            imgs = render_images(anims, size)
            rows.append(np.concatenate([panel_label(i, f"{sex} {age:.0f}, {b}")
                                        for i, b in zip(imgs, human.BUILDS)], axis=1))
    return write_png(np.concatenate(rows, axis=0), path)


def own_stature(sex: str, age: float) -> float:
    """MakeHuman's own stature (m) of an average-build person of that sex and age (no height
    target, no scaling)."""
    from figures.makehuman.body import build_body
    return round(build_body(None, sex, age, "average").stature, 3)


def people_image(path: Path, size=(200, 400)) -> Path:
    people = [(s, a) for s in ("female", "male") for a in (10.0, 25.0, 90.0)]
    figs = [_figure("average", s, a, own_stature(s, a)) for s, a in people]
    anims = _same_camera([_panel(f, size=size) for f in figs], figs, size)
    imgs = render_images(anims, size)
    return write_png(np.concatenate([panel_label(i, f"{s}, {a:.0f} y, {f.height:.2f} m")
                                     for i, (s, a), f in zip(imgs, people, figs)], axis=1), path)


def _face_closeup(fig, settings=(), expression=None, pose=None, size=(300, 320), mode="transfer",
                  direction=(1.0, 0.3, 0.08)):
    from face.api import face_from_settings

    from .makehuman_face import FaceOnBody
    # the settings are written in degrees (the gaze panel)
    model, verts, _ = face_from_settings(expression=expression, settings=list(settings), degrees=True)
    pose = fig.skeleton.defaults.copy() if pose is None else pose
    anim = pose_animation(fig, pose, "surface", face=False, aspect=size[0] / size[1], fov=np.radians(22.0))
    fob = FaceOnBody(fig.surface, model, mode)
    skin, parts = fob.tracks(anim.deform[0], np.asarray(verts, float)[None], anim.world)
    anim.deform = [skin, parts]
    head = skin.points[0][fig.surface.skin.joints[:, 0] == fig.skeleton.joint_index("head")]
    pos, focal = cameras.frame_points(head, fov=np.radians(22.0), direction=direction, aspect=size[0] / size[1],
                                      margin=1.04)
    anim.camera = cameras.fixed(1, pos, focal, fov=np.radians(22.0))
    anim.floor["enabled"] = False
    return anim


#: (caption, expression, settings) of the face panels
FACE_PANELS = (("neutral", None, ()), ("smiling", "happiness", ()), ('saying "aa"', None, ("viseme_aa=1",)),
               ('saying "oo"', None, ("viseme_U=1",)), ("blink", None, ("blink=1",)),
               ("gaze to its left", None, ("eye_yaw_left=25", "eye_yaw_right=25")))


def face_image(path: Path, size=(300, 320)) -> Path:
    fig = _figure("average", "female")
    anims, labels = [], []
    for caption, expr, settings in FACE_PANELS:
        anims.append(_face_closeup(fig, settings, expr, size=size))
        labels.append(caption)
    imgs = render_images(anims, size)
    return write_png(np.concatenate([panel_label(i, t) for i, t in zip(imgs, labels)], axis=1), path)


def face_modes_image(path: Path, size=(300, 320)) -> Path:
    fig = _figure("average", "female")
    anims, labels = [], []
    for mode in ("transfer", "replace"):
        for caption, expr, settings in (FACE_PANELS[0], FACE_PANELS[1], FACE_PANELS[2]):
            anims.append(_face_closeup(fig, settings, expr, size=size, mode=mode))
            labels.append(f"{mode}: {caption}")
    imgs = render_images(anims, size)
    row = lambda a, b: np.concatenate([panel_label(i, t) for i, t in zip(imgs[a:b], labels[a:b])], axis=1)
    return write_png(np.concatenate([row(0, 3), row(3, 6)], axis=0), path)


#: (caption, DOF values in degrees, joint to look at) of the skinning panels
BENDS = (("elbow 140 deg", {"left_elbow.flexion": 140, "left_shoulder.pivot": 80}, "left_elbow",
          (0.15, 0.25, 1.0)),
         ("knee 130 deg", {"left_knee.flexion": 130, "left_thigh.flexion": 60}, "left_knee", (0.2, 1.0, 0.1)),
         ("shoulder 170 deg", {"left_shoulder.pivot": 170}, "left_shoulder", (1.0, 0.35, 0.1)))


def skinning_image(path: Path, size=(260, 260)) -> Path:
    fig = _figure("muscled", "male")
    sk = fig.skeleton
    anims, labels = [], []
    for method in ("lbs", "dqs"):
        for caption, values, joint, d in BENDS:
            pose = fig.pose(values, degrees=True)
            world = sk.fk(pose[None])
            pts = fig.surface.deform(world, method)
            anim = pose_animation(fig, pose, "surface", face=False, aspect=1.0, fov=np.radians(24.0))
            anim.deform = [DeformTrack("skin", np.asarray(fig.surface.faces), pts, anim.deform[0].color)]
            c = world[0, sk.joint_index(joint), :3, 3]
            near = pts[0][np.linalg.norm(pts[0] - c, axis=1) < 0.2]
            pos, focal = cameras.frame_points(near, fov=np.radians(24.0), direction=d, aspect=1.0, margin=1.25)
            anim.camera = cameras.fixed(1, pos, focal, fov=np.radians(24.0))
            anim.floor["enabled"] = False
            anims.append(anim)
            labels.append(f"{method.upper()}: {caption}")
    imgs = render_images(anims, size)
    row = lambda a, b: np.concatenate([panel_label(i, t) for i, t in zip(imgs[a:b], labels[a:b])], axis=1)
    return write_png(np.concatenate([row(0, 3), row(3, 6)], axis=0), path)


#: the reach target (world, m): in front, at chest height, to the figure's right
REACH_TARGET = (0.5, -0.3, 1.3)


def reach_image(path: Path, size=(480, 480)) -> Path:
    from figures.reach import reach
    fig = _figure("average", "female")
    res = reach(fig, "right_hand", REACH_TARGET, look=True)
    target = np.asarray(REACH_TARGET, float)[None]
    anim = _panel(fig, res.pose, size=size, direction=(0.7, -0.7, 0.25), targets=target)
    img = render_images([anim], size)[0]
    hand = float(np.max(res.residuals["right_hand"]))
    return write_png(panel_label(img, f"reach, looking: hand {1000 * hand:.2f} mm from the target"), path)


def walk_image(path: Path, size=(480, 480), time: float = 1.25) -> Path:
    from kinematics.data import data_path

    from .render import Renderer
    from .scene import load_scene
    scene = load_scene(data_path("scenes", "walk.yaml"))
    anims = scene.animations(representation="surface")
    for a in anims:
        a.aids.time = False
    with Renderer(anims, size=size) as ren:
        ren.set_frame(int(round(time * scene.fps)))
        img = ren.image()
    return write_png(panel_label(img, f"walk, t = {time:.2f} s"), path)


JOBS = {"builds": builds_image, "people": people_image, "face": face_image, "face_modes": face_modes_image,
        "skinning": skinning_image, "reach": reach_image, "walk": walk_image}


def render_all(out_dir: str | Path = "docs/images", only=None) -> list[Path]:
    """Render the pictures (all, or the names in ``only``) into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [JOBS[n](out / f"makehuman_{n}.png") for n in (only or JOBS)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m kinetoscope.makehuman_images", description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="docs/images")
    ap.add_argument("--only", nargs="*", choices=sorted(JOBS))
    args = ap.parse_args(argv)
    for p in render_all(args.out, args.only):
        print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
