"""The interactive viewer's controls, exercised off screen: slider, stepping, play / pause."""

import numpy as np

from kinetoscope.scene import load_scene_text
from kinetoscope.viewer import Viewer

SCENE = ("fps: 4\nduration: 1\nface: {enabled: false}\nsize: 96x80\n"
         "keys:\n  right_shoulder.pivot: [[0, 0], [1, 150]]\n")


def _image(viewer):
    return viewer.plotter.screenshot(None, return_img=True).astype(int)


def test_slider_step_and_play_move_the_figure():
    anims = load_scene_text(SCENE).animations()
    v = Viewer(anims, size=(96, 80), fps=4, off_screen=True)
    try:
        n = v.n_frames
        assert n >= 4 and v.frame == 0
        first = _image(v)
        v.step(1)
        assert v.frame == 1
        assert v.slider.GetRepresentation().GetValue() == 1
        v.show_frame(n - 0.6)                   # the slider's callback rounds and clips
        assert v.frame == n - 1
        v.show_frame(n + 7)
        assert v.frame == n - 1
        last = _image(v)
        assert np.abs(first - last).sum() > 0   # the raised arm changed the picture
        v.step(1)                               # stepping past the end wraps to the start
        assert v.frame == 0
        v.tick()                                # paused: the timer does not advance
        assert v.frame == 0
        v.toggle()
        v.tick()
        v.tick()
        assert v.playing and v.frame == 2
        v.step(-3)
        assert v.frame == n - 1                 # and backwards wraps too
    finally:
        v.plotter.close()
