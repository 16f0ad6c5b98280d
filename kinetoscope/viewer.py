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

__all__ = ["view_scene", "view_animations", "notebook", "has_display"]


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


def view_animations(animations, size=(640, 480), fps: float = 24.0) -> None:
    """Open animations (side by side) in an interactive window."""
    if not has_display():
        raise KinetoscopeError("no display to open a window on (DISPLAY is not set); render to a "
                               "file with `kinetoscope render SCENE -o out.mp4`, or use "
                               "kinetoscope.viewer.notebook in Jupyter")
    n_views = len(animations)
    ren = Renderer(animations, size=(size[0] * n_views, size[1]), off_screen=False)
    pl = ren.plotter
    n = ren.n_frames
    state = {"frame": 0, "playing": False}

    def show(i: float) -> None:
        state["frame"] = int(np.clip(round(i), 0, n - 1))
        ren.set_frame(state["frame"])
        pl.render()

    slider = pl.add_slider_widget(show, [0, max(n - 1, 1)], value=0, title="frame",
                                  pointa=(0.1, 0.06), pointb=(0.9, 0.06), fmt="%.0f",
                                  style="modern", interaction_event="always")

    def step(delta: int) -> None:
        show((state["frame"] + delta) % n)
        slider.GetRepresentation().SetValue(state["frame"])

    def toggle() -> None:
        state["playing"] = not state["playing"]

    def tick(_step=None) -> None:
        if state["playing"]:
            step(1)

    pl.add_key_event("space", toggle)
    pl.add_key_event("Right", lambda: step(1))
    pl.add_key_event("Left", lambda: step(-1))
    pl.add_key_event("Home", lambda: step(-state["frame"]))
    pl.add_timer_event(max_steps=10 ** 9, duration=max(1, int(1000 / fps)), callback=tick)
    ren.set_frame(0)
    pl.show()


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
