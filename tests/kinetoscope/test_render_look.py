"""How the renderer draws, on pixels: smooth (Phong) shading instead of facets, the soft contact
shadow under the figure, and face close-ups that fill the frame."""

import numpy as np
import pytest

from kinetoscope import bodies, camera
from kinetoscope.animation import Animation, RigidPart
from kinetoscope.render import Renderer

SIZE = (160, 160)


@pytest.fixture(scope="module")
def figure():
    return bodies.build_figure()


def _background(img):
    return np.all(img > 245, axis=-1)


def _ball():
    """A coarse ball (320 triangles) filling the view, lit by the default rig."""
    import trimesh
    ball = trimesh.creation.icosphere(subdivisions=2, radius=0.3)
    part = RigidPart("ball", 0, np.asarray(ball.vertices), np.asarray(ball.faces), (0.88, 0.7, 0.55))
    return Animation(np.zeros(1), np.eye(4)[None, None], [part],
                     camera=camera.fixed(1, [1.3, 0.0, 0.0], [0.0, 0.0, 0.0], fov=np.radians(30)),
                     floor={"enabled": False})


def _roughness(img, mask):
    """Mean absolute Laplacian of the grey level inside ``mask`` (shading steps)."""
    g = img.astype(float).mean(axis=-1)
    lap = np.abs(g[1:-1, 2:] + g[1:-1, :-2] + g[2:, 1:-1] + g[:-2, 1:-1] - 4 * g[1:-1, 1:-1])
    return lap[mask[1:-1, 1:-1]].mean()


def test_body_is_phong_shaded_not_faceted():
    anim = _ball()
    anim.aids.time = False
    with Renderer([anim], size=SIZE) as ren:
        smooth = next(ren.frames([0]))
        for actor, _ in ren.viewports[0].rigid:
            actor.prop.interpolation = "flat"
        flat = next(ren.frames([0]))
    # well inside the silhouette (3 pixels from it), so the outline does not count
    from scipy.ndimage import binary_erosion
    mask = binary_erosion(~_background(smooth) & ~_background(flat), iterations=3)
    assert mask.sum() > 0.3 * mask.size
    # flat shading steps at every triangle edge; interpolated normals leave a smooth gradient
    assert _roughness(smooth, mask) < 0.5 * _roughness(flat, mask)


def test_contact_shadow_darkens_only_the_floor_under_the_figure(figure):
    sk = figure.skeleton
    pose = sk.defaults
    cam = camera.fixed(1, [3.5, -1.2, 1.6], [0.0, 0.0, 0.8], fov=np.radians(35))
    anim = Animation(np.zeros(1), sk.fk(pose[None]), bodies.rigid_parts(figure, "volume"),
                     camera=cam, floor={"enabled": True, "grid": False, "size": 6.0})
    anim.aids.time = False
    with Renderer([anim], size=SIZE) as ren:
        with_shadow = next(ren.frames([0])).astype(int)
        ren.viewports[0].shadow[0].SetVisibility(False)
        without = next(ren.frames([0])).astype(int)
        feet = ren.project(sk.site_positions(pose, ["left_heel", "right_heel"]))
    darker = (without - with_shadow).sum(axis=-1)
    assert darker.min() >= -12                     # it never brightens anything (beyond AA noise)
    assert (darker > 15).sum() > 40                # a visible patch ...
    rows, cols = np.nonzero(darker > 15)
    # ... around the feet, not up the body
    assert rows.min() > feet[:, 0].min() - 0.1 * SIZE[1]
    assert abs(np.median(cols) - feet[:, 1].mean()) < 0.2 * SIZE[0]


def test_floorless_scene_has_no_shadow(figure):
    sk = figure.skeleton
    anim = Animation(np.zeros(1), sk.fk(sk.defaults[None]), bodies.rigid_parts(figure, "volume"),
                     camera=camera.fixed(1, [4.0, 0.0, 0.9], [0.0, 0.0, 0.9]), floor={"enabled": False})
    with Renderer([anim], size=SIZE) as ren:
        assert ren.viewports[0].shadow is None


def test_face_close_up_fills_the_frame(figure):
    from kinetoscope.stills import face_animation
    anim = face_animation(figure)
    anim.aids.time = False
    with Renderer([anim], size=SIZE) as ren:
        img = next(ren.frames([0]))
    rows = np.flatnonzero(~_background(img).all(axis=1))
    # chin to crown over nearly the whole height (the neck below is cut off by the frame)
    assert rows.min() < 0.1 * SIZE[1] and rows.max() > 0.95 * SIZE[1]
