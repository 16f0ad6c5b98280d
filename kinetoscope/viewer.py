"""Interactive viewing: a window with a time slider, play / pause and frame stepping, and Jupyter.

``kinetoscope view SCENE`` (or :func:`view_scene`) opens a pyvista window when a display exists:

* the slider at the bottom scrubs through the frames;
* ``space`` plays / pauses at the scene's frame rate;
* ``Right`` / ``Left`` step one frame; ``Home`` goes back to the first frame.

The window reuses the off-screen renderer's actors (:class:`kinetoscope.render.Renderer`): moving
the slider only updates transforms and points.

In Jupyter, :func:`notebook` returns the pyvista plotter of one frame, to display with any of
pyvista's notebook backends::

    from kinetoscope.scene import load_scene
    from kinetoscope.viewer import notebook
    pl = notebook(load_scene("data/scenes/demo.yaml"), time=1.9)
    pl.show(jupyter_backend="static")     # a picture; "trame" or "html" for an interactive 3-D view

(``trame`` needs ``pip install 'pyvista[jupyter]'``.)
"""

from __future__ import annotations

import os

import numpy as np

from kinematics.errors import KinetoscopeError

from .render import Renderer, ensure_offscreen

__all__ = ["Viewer", "view_scene", "view_animations", "notebook", "has_display"]


def has_display() -> bool:
    """Whether an interactive window can open (an X11 / Wayland display, or Windows / macOS)."""
    if os.name == "nt" or os.uname().sysname == "Darwin":
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def view_scene(scene, fps: float | None = None) -> None:
    """Open ``scene`` in an interactive window (blocks until it is closed).

    Raises
    ------
    KinetoscopeError
        Without a display (the message points to ``render`` and the Jupyter path).
    """
    view_animations(scene.animations(fps=fps), scene.size, float(fps or scene.fps))


class Viewer:
    """The interactive viewer's state and controls around a :class:`Renderer`.

    Built once: a frame slider at the bottom (scrubbing only updates transforms and points),
    keys Space (play / pause), Right / Left (step), Home (first frame), and a timer that advances
    the frame while playing. :meth:`show` opens the window; everything else works off screen too,
    which is how the controls are tested.

    Parameters
    ----------
    animations : sequence of Animation
        One per viewport, side by side.
    size : (int, int)
        Pixels of one viewport.
    fps : float
        Playback rate.
    off_screen : bool
        Build without a window (tests, or a display-less machine).
    """

    def __init__(self, animations, size=(640, 480), fps: float = 24.0, off_screen: bool = False):
        n_views = len(animations)
        self.renderer = Renderer(animations, size=(size[0] * n_views, size[1]), off_screen=off_screen)
        self.plotter = self.renderer.plotter
        self.n_frames = self.renderer.n_frames
        self.frame = 0
        self.playing = False
        self.fps = float(fps)
        self.slider = self.plotter.add_slider_widget(
            self.show_frame, [0, max(self.n_frames - 1, 1)], value=0, title="frame",
            pointa=(0.1, 0.06), pointb=(0.9, 0.06), fmt="%.0f", style="modern",
            interaction_event="always")
        self.plotter.add_key_event("space", self.toggle)
        self.plotter.add_key_event("Right", lambda: self.step(1))
        self.plotter.add_key_event("Left", lambda: self.step(-1))
        self.plotter.add_key_event("Home", lambda: self.step(-self.frame))
        self.renderer.set_frame(0)

    def show_frame(self, i: float) -> None:
        """Display frame ``i`` (rounded and clipped to the clip); the slider's callback."""
        self.frame = int(np.clip(round(i), 0, self.n_frames - 1))
        self.renderer.set_frame(self.frame)
        self.plotter.render()

    def step(self, delta: int) -> None:
        """Move ``delta`` frames, wrapping around, and move the slider with it."""
        self.show_frame((self.frame + delta) % self.n_frames)
        self.slider.GetRepresentation().SetValue(self.frame)

    def toggle(self) -> None:
        """Play or pause."""
        self.playing = not self.playing

    def tick(self, _step=None) -> None:
        """Timer callback: advance one frame while playing."""
        if self.playing:
            self.step(1)

    def show(self) -> None:
        """Open the window and run until it is closed."""
        self.plotter.add_timer_event(max_steps=10 ** 9, duration=max(1, int(1000 / self.fps)),
                                     callback=self.tick)
        self.plotter.show()


def view_animations(animations, size=(640, 480), fps: float = 24.0) -> None:
    """Open animations (side by side) in an interactive window."""
    if not has_display():
        raise KinetoscopeError("no display to open a window on (DISPLAY is not set); render to a "
                               "file with `kinetoscope render SCENE -o out.mp4`, or use "
                               "kinetoscope.viewer.notebook in Jupyter")
    Viewer(animations, size=size, fps=fps).show()


def notebook(scene, time: float = 0.0, fps: float | None = None, size=None):
    """A pyvista plotter showing the scene at ``time`` seconds, for ``plotter.show(jupyter_backend=...)``.

    Parameters
    ----------
    scene : kinetoscope.scene.Scene
    time : float
        Seconds (the nearest frame is shown).
    fps : float, optional
        Sample rate used to evaluate the scene.
    size : (int, int), optional
        Plot size in pixels (default the scene's).

    Returns
    -------
    pyvista.Plotter
    """
    ensure_offscreen()
    anims = scene.animations(fps=fps)
    ren = Renderer(anims, size=size or scene.size, off_screen=True)
    frame = int(np.clip(round(time * (fps or scene.fps)), 0, ren.n_frames - 1))
    ren.set_frame(frame)
    return ren.plotter
