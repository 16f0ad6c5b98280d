"""The face shows on the body: in a close-up (``camera: {preset: face}``) of the demo at frame 40,
the eye whites and the irises are visible on the stick, volume and surface figures (their colours
counted in the eyes' band of the face), and not when the face is switched off."""

import numpy as np
import pytest
from scipy import ndimage

from kinematics.data import data_path
from kinetoscope.render import Renderer
from kinetoscope.scene import load_scene

SIZE = (480, 360)


def _close_up(representation, face=True, frame=40):
    scene = load_scene(data_path("scenes", "demo.yaml"))
    scene.spec["camera"]["preset"] = "face"
    scene.spec["face"]["enabled"] = face
    anims = scene.animations(representation=representation, frames=(frame, frame + 1))
    for a in anims:
        a.aids.time = False
    with Renderer(anims, size=SIZE) as ren:
        return next(ren.frames([0]))


def eye_pixels(img):
    """(iris blobs: list of pixel counts, eye-white pixels next to them).

    Irises are the rig's blues (b clearly above r and g); whites are bright, unsaturated pixels
    in the band of rows and columns around each iris (inside the face, so not the background)."""
    x = img.astype(int)
    r, g, b = x[..., 0], x[..., 1], x[..., 2]
    iris = (b > r + 30) & (b > g + 12) & (b > 60)
    white = (x.min(axis=2) > 130) & (x.max(axis=2) - x.min(axis=2) < 28)
    lab, n = ndimage.label(iris)
    sizes = ndimage.sum(iris, lab, range(1, n + 1)) if n else np.zeros(0)
    blobs = [k + 1 for k in np.argsort(-sizes)[:2] if sizes[k] >= 6]
    whites = []
    for k in blobs:
        rows, cols = np.nonzero(lab == k)
        h, w = np.ptp(rows) + 1, np.ptp(cols) + 1
        band = np.zeros_like(white)
        band[max(rows.min() - h // 2, 0):rows.max() + h // 2 + 1,
             max(cols.min() - w, 0):cols.max() + w + 1] = True
        whites.append(int(np.sum(white & band)))
    return [int(sizes[k - 1]) for k in blobs], whites


@pytest.mark.parametrize("representation", ["stick", "volume", "surface"])
def test_eye_whites_and_irises_show_in_a_face_close_up(representation):
    irises, whites = eye_pixels(_close_up(representation))
    assert len(irises) == 2, irises                      # both eyes
    assert min(irises) >= 25, irises
    assert min(whites) >= 10, whites                     # the white beside each iris


def test_without_the_face_no_eyes_show():
    """The counter finds no eyes on the bare MakeHuman head (the test can fail)."""
    irises, _ = eye_pixels(_close_up("surface", face=False))
    assert sum(irises) < 25


def test_the_blink_closes_the_lids_over_the_eyes_on_the_surface_figure():
    """At the demo's keyed blink (frame 63) the rig's lids, drawn in MakeHuman's eye sockets,
    cover the irises that show at frame 40: the lids are what one sees."""
    irises, _ = eye_pixels(_close_up("surface", frame=63))
    assert sum(irises) < 12, irises
