"""A scene prop deformed over time by a keyed FFD lattice (props[i].ffd)."""

import numpy as np
import pytest
from scipy.stats import binom

from kinematics.errors import SceneError
from kinetoscope.scene import load_scene_text

SCENE = """
fps: 4
duration: 2
figure: {representation: stick}
face: {enabled: false}
props:
  - name: blob
    type: box
    size: [0.4, 0.4, 0.4]
    position: [1.0, 0.0, 0.0]
    ffd:
      degrees: [1, 1, 2]
      interpolation: linear
      keys:
        - {time: 0}
        - time: 1
          move:
            - {point: [1, 1, 2], offset: [0.0, 0.0, 0.3]}
        - {time: 2}
  - {name: table, type: box}
"""


def test_prop_deforms_with_its_keyed_lattice():
    scene = load_scene_text(SCENE, "ffd.yaml")
    anim = scene.animations()[0]
    track = next(d for d in anim.deform if d.name == "blob")
    assert [p.name for p in anim.props] == ["table"]  # drawn once: as the deforming track
    rest = scene.props["blob"].vertices
    assert track.points.shape == (len(anim.times), len(rest), 3)
    np.testing.assert_allclose(track.points[0], rest, atol=1e-12)
    # at t = 1 the corner point (1, 1, 2) is raised 0.3 m: each vertex rises by its Bernstein
    # weight B_1^1(s) B_1^1(t) B_2^2(u) * 0.3 (binomial pmf as the oracle), linear in time
    lo, hi = rest.min(axis=0), rest.max(axis=0)
    pad = 0.01 * (hi - lo)
    stu = (rest - (lo - pad)) / ((hi - lo) + 2 * pad)
    w = binom.pmf(1, 1, stu[:, 0]) * binom.pmf(1, 1, stu[:, 1]) * binom.pmf(2, 2, stu[:, 2])
    i1 = int(np.flatnonzero(np.isclose(anim.times, 1.0))[0])
    i_half = int(np.flatnonzero(np.isclose(anim.times, 0.5))[0])
    np.testing.assert_allclose(track.points[i1] - rest, np.c_[0 * w, 0 * w, 0.3 * w], atol=1e-12)
    np.testing.assert_allclose(track.points[i_half] - rest, np.c_[0 * w, 0 * w, 0.15 * w], atol=1e-12)
    # the scene's last frame is t = 1.75 s (frames i / fps below the duration): a quarter raised
    assert anim.times[-1] == pytest.approx(1.75)
    np.testing.assert_allclose(track.points[-1] - rest, np.c_[0 * w, 0 * w, 0.075 * w], atol=1e-12)


@pytest.mark.parametrize("old, new, match", [
    ("point: [1, 1, 2]", "point: [1, 2, 2]", r"ffd\.yaml:\d+: props\[0\]\.ffd\.keys\[1\]\.move\[0\]\.point"),
    ("degrees: [1, 1, 2]", "degrees: [1, 0, 2]", r"props\[0\]\.ffd\.degrees: \[1, 0, 2\]"),
    ("- {time: 2}", "- {time: 0.5}", "increasing time"),
    ("interpolation: linear", "interpolation: wobbly", "not an interpolation"),
    ("offset: [0.0, 0.0, 0.3]", "ofset: [0.0, 0.0, 0.3]", "unknown field 'ofset'"),
])
def test_bad_ffd_fields_name_file_line_and_field(old, new, match):
    with pytest.raises(SceneError, match=match):
        load_scene_text(SCENE.replace(old, new), "ffd.yaml")
