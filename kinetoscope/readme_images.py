"""Render the README's pictures into ``docs/images/`` (run ``python -m kinetoscope.readme_images``).

* ``demo.png`` -- the built-in demo's story in three stills (the picture at the top of the README);
* ``representations.png`` -- one pose as stick, volume and surface (skin) figures, side by side;
* ``faces.png`` -- the face neutral, smiling, surprised, angry and mid-word ("aa"), side by side;
* ``face_closeups.png`` -- the demo's frame 40 through the ``face`` camera preset, as stick, volume
  and surface figures;
* ``face_compare.png`` -- the rig's own mesh (volume figure) above the rig carried onto the
  MakeHuman head (surface figure) at the demo's neutral, "hello", "OW", smile and blink frames:
  the picture the face mode was decided by (``docs/figure.md``).

Each picture is rendered by the project itself (off screen) and written atomically.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from face.api import face_from_settings
from kinematics.files import atomic_path

from .bodies import build_figure, surface_for
from .demo import DEMO_STILL_TIME
from .stills import face_animation, pose_animation, render_images

__all__ = ["render_all", "representations_image", "faces_image", "demo_image", "closeups_image", "face_compare_image", "FACES",
           "COMPARE_FRAMES"]

#: The face panels: (label, expression, FACS string, settings).
FACES = (("neutral", None, None, ()),
         ("smiling", "happiness", None, ()),
         ("surprised", "surprise", None, ()),
         ("angry", "anger", None, ()),
         ("mid-word", None, None, ("viseme_aa=1.0",)))

#: The pose shown in three representations (degrees).
SHOWCASE_POSE = {"right_shoulder.pivot": 85, "right_shoulder.twist": -80, "right_elbow.flexion": 95,
                 "left_shoulder.flexion": 35, "left_elbow.flexion": 50, "left_thigh.flexion": 25,
                 "left_knee.flexion": 35, "left_ankle.flexion": 10, "vertebra_3.pivot": -3,
                 "head.twist": -10, "head.pivot": 6}


def write_png(img: np.ndarray, path: Path) -> Path:
    import imageio.v3 as iio
    with atomic_path(path) as tmp:
        iio.imwrite(tmp, img, extension=".png")
    return path


#: Height (pixels) of the white strip under each panel that carries its caption: a caption drawn
#: over the picture would cover the chin of a face close-up or the feet of a figure.
CAPTION_HEIGHT = 30


def panel_label(img: np.ndarray, text: str) -> np.ndarray:
    """Write ``text`` centred in a white strip added under an image (matplotlib's text)."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    img = np.concatenate([img, np.full((CAPTION_HEIGHT,) + img.shape[1:], 255, img.dtype)])
    h, w = img.shape[:2]
    fig = Figure(figsize=(w / 100, h / 100), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.imshow(img)
    ax.axis("off")
    ax.text(0.5, 0.5 * CAPTION_HEIGHT / h, text, transform=ax.transAxes, ha="center",
            va="center", fontsize=13,
            color="#222222")
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def representations_image(path: Path, size=(360, 480)) -> Path:
    """Stick, volume and surface figures of :data:`SHOWCASE_POSE`, side by side, each with the
    face rig on its head (the surface is the MakeHuman body, as scenes draw it)."""
    direction = (0.9, -0.42, 0.12)
    aspect = size[0] / size[1]
    anims = []
    for rep in ("stick", "volume", "surface"):
        fig = build_figure(surface=surface_for(rep))
        pose = fig.pose(SHOWCASE_POSE, degrees=True)
        anims.append(pose_animation(fig, pose, rep, face=True, direction=direction, aspect=aspect,
                                    fov=np.radians(30)))
    imgs = render_images(anims, size)
    labelled = [panel_label(i, t) for i, t in zip(imgs, ("stick", "volume", "surface (skin)"))]
    return write_png(np.concatenate(labelled, axis=1), path)


def faces_image(path: Path, size=(300, 340)) -> Path:
    """The face neutral, smiling, surprised, angry and mid-word, side by side."""
    fig = build_figure()
    anims = []
    for _label_text, expression, au, settings in FACES:
        model, verts, _ = face_from_settings(expression=expression, au=au, settings=list(settings))
        anims.append(face_animation(fig, model=model, vertices=verts, aspect=size[0] / size[1]))
    imgs = render_images(anims, size)
    labelled = [panel_label(i, f[0]) for i, f in zip(imgs, FACES)]
    return write_png(np.concatenate(labelled, axis=1), path)


#: Times (seconds) of the three demo stills side by side at the top of the README: mid-wave,
#: smiling and saying "hello"; the hand closed on the cup (the still ``kinetoscope demo``
#: writes); the cup lifted.
STILL_TIMES = (1.9, DEMO_STILL_TIME, 6.4)


def demo_image(path: Path) -> Path:
    """The demo's story in three stills, at :data:`STILL_TIMES`, side by side."""
    from kinematics.data import data_path

    from .render import Renderer
    from .scene import load_scene
    scene = load_scene(data_path("scenes", "demo.yaml"))
    anims = scene.animations()
    for a in anims:
        a.aids.time = False
    with Renderer(anims, size=scene.size) as ren:
        stills = []
        for t in STILL_TIMES:
            ren.set_frame(int(round(t * scene.fps)))
            stills.append(ren.image())
    return write_png(np.concatenate(stills, axis=1), path)


#: Frame of the demo the face close-ups show (mid "hello", smiling).
CLOSEUP_FRAME = 40


def closeups_image(path: Path, size=(360, 300)) -> Path:
    """The demo at :data:`CLOSEUP_FRAME` through ``camera: {preset: face}``, as stick, volume and
    surface figures side by side: the face rig's eyes, lids, brows and lips on every one."""
    from kinematics.data import data_path

    from .render import Renderer
    from .scene import load_scene
    imgs = []
    for rep in ("stick", "volume", "surface"):
        scene = load_scene(data_path("scenes", "demo.yaml"))
        scene.spec["camera"]["preset"] = "face"
        anims = scene.animations(representation=rep, frames=(CLOSEUP_FRAME, CLOSEUP_FRAME + 1))
        for a in anims:
            a.aids.time = False
        with Renderer(anims, size=size) as ren:
            imgs.append(next(ren.frames([0])))
    labelled = [panel_label(i, t) for i, t in zip(imgs, ("stick", "volume", "surface (skin)"))]
    return write_png(np.concatenate(labelled, axis=1), path)


#: The demo frames of the face comparison: (frame, caption).
COMPARE_FRAMES = ((12, "neutral"), (40, "smile, 'AH'"), (46, "smile, 'OW'"), (55, "smile"), (63, "blink"))


def face_compare_image(path: Path, size=(280, 250)) -> Path:
    """The demo's face through ``camera: {preset: face}`` at :data:`COMPARE_FRAMES`: the volume
    figure (the rig's own mesh) in the top row, the surface figure (the rig carried onto the
    MakeHuman head) below, so that lids, brows and lips can be compared frame by frame."""
    from kinematics.data import data_path

    from .render import Renderer
    from .scene import load_scene
    frames = [f for f, _ in COMPARE_FRAMES]
    rows = []
    for rep in ("volume", "surface"):
        scene = load_scene(data_path("scenes", "demo.yaml"))
        scene.spec["camera"]["preset"] = "face"
        anims = scene.animations(representation=rep, frames=(min(frames), max(frames) + 1))
        for a in anims:
            a.aids.time = False
        with Renderer(anims, size=size) as ren:
            imgs = list(ren.frames([f - min(frames) for f in frames]))
        rows.append(np.concatenate([panel_label(i, f"{rep} {f}: {c}") for i, (f, c)
                                    in zip(imgs, COMPARE_FRAMES)], axis=1))
    return write_png(np.concatenate(rows, axis=0), path)


def render_all(out_dir: str | Path = "docs/images") -> list[Path]:
    """Render every README picture into ``out_dir``; returns the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [demo_image(out / "demo.png"), representations_image(out / "representations.png"),
            faces_image(out / "faces.png"), closeups_image(out / "face_closeups.png"),
            face_compare_image(out / "face_compare.png")]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m kinetoscope.readme_images", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/images", help="output folder (default docs/images)")
    ap.add_argument("--only", choices=("demo", "representations", "faces", "face_closeups", "face_compare"),
                    help="one picture only")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = {"demo": demo_image, "representations": representations_image, "faces": faces_image,
            "face_closeups": closeups_image, "face_compare": face_compare_image}
    names = [args.only] if args.only else list(jobs)
    for name in names:
        print(jobs[name](out / f"{name}.png"))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
