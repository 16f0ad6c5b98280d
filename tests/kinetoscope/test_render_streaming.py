"""Only what is asked is computed, long renders stream, and signals stop a render cleanly (issue 22).

* ``render --frames A:B`` evaluates frames A..B-1 only (a 10-minute 240 fps scene was evaluated
  whole: 144,000 frames, for 10);
* a long animation's deforming meshes are evaluated a chunk at a time, so the memory of a render
  does not grow with the scene's length (measured with tracemalloc, bounded, not timed);
* SIGTERM, SIGHUP and SIGINT sent to a real ``kinetoscope render`` subprocess by its pid end it
  with one line on stderr and status 128 + n, leave no temporary file, and leave an existing
  output untouched.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from kinetoscope import scene as scene_mod
from kinetoscope.animation import LazyFrames
from kinetoscope.scene import load_scene_text

ROOT = Path(__file__).resolve().parents[2]

LONG_SCENE = """
name: long
fps: 240
duration: 600
size: 96x72
figure: {representation: stick}
face: {enabled: false}
keys:
  left_elbow.flexion: [[0.0, 0], [300.0, 90], [600.0, 0]]
camera: {type: fixed, position: [3.9, -3.1, 1.4], target: [0.0, 0.0, 1.0]}
"""

FACE_SCENE = """
name: face
fps: 24
duration: {duration}
size: 64x48
figure: {{representation: stick}}
face: {{enabled: true, blinks: true}}
keys:
  face.jaw_rotation: [[0.0, 0], [{half}, 10], [{duration}, 0]]
camera: {{type: fixed, position: [3.9, -3.1, 1.4], target: [0.0, 0.0, 1.0]}}
"""


def test_frames_range_evaluates_only_those_frames(tmp_path, monkeypatch):
    from kinetoscope.render import render_scene

    sc = load_scene_text(LONG_SCENE, base_dir=tmp_path)
    assert len(sc.times()) == 144_000
    seen = []
    real = scene_mod.Scene.keyed_poses

    def spy(self, times):
        seen.append(len(times))
        return real(self, times)

    monkeypatch.setattr(scene_mod.Scene, "keyed_poses", spy)
    out = render_scene(sc, tmp_path / "frames/", frames=(100, 110))
    assert seen == [10]  # 10 frames evaluated, not 144,000
    names = sorted(p.name for p in out.path.iterdir())
    assert names == [f"frame_{i:05d}.png" for i in range(100, 110)]  # the scene's frame numbers
    # the still of a .png: one frame
    seen.clear()
    render_scene(sc, tmp_path / "one.png", frames=(5000, 5001))
    assert seen == [1]


def test_frames_range_poses_equal_the_whole_scene_poses(tmp_path):
    sc = load_scene_text(FACE_SCENE.format(duration=4, half=2), base_dir=tmp_path)
    whole = sc.animations()[0]
    part = sc.animations(frames=(30, 40))[0]
    assert part.first_frame == 30 and part.n_frames == 10
    assert np.allclose(part.poses, whole.poses[30:40])
    assert np.allclose(np.asarray(part.deform[0].points), np.asarray(whole.deform[0].points[30:40]), atol=1e-12)


def test_lazy_frames_match_the_eager_array_and_hold_one_chunk():
    calls = []
    data = np.arange(200 * 5 * 3, dtype=float).reshape(200, 5, 3)

    def compute(a, b):
        calls.append((a, b))
        return data[a:b]

    lazy = LazyFrames(200, compute, chunk=32)
    assert lazy.shape == (200, 5, 3) and len(lazy) == 200
    assert all(np.array_equal(lazy[i], data[i]) for i in range(200))
    assert np.array_equal(lazy[[3, 150, -1]], data[[3, 150, -1]])
    assert np.array_equal(np.asarray(lazy), data)
    assert len(lazy._cache) <= 2
    assert calls[:7] == [(0, 32), (32, 64), (64, 96), (96, 128), (128, 160), (160, 192), (192, 200)]


def _peak_mib_while_playing(n_seconds: float) -> tuple[float, int]:
    """Peak traced memory (MiB) of evaluating a face scene and reading every frame's vertices
    in order, as the renderer does; and the frame count."""
    sc = load_scene_text(FACE_SCENE.format(duration=n_seconds, half=n_seconds / 2), base_dir=".")
    tracemalloc.start()
    try:
        anim = sc.animations()[0]
        pts = anim.deform[0].points
        total = 0.0
        for i in range(anim.n_frames):
            total += float(pts[i][0, 0])
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert np.isfinite(total)
    return peak / 2**20, anim.n_frames, pts.shape[1]


def test_memory_of_a_long_animation_stays_flat():
    short_peak, n_short, _ = _peak_mib_while_playing(3.0)
    long_peak, n_long, n_vertices = _peak_mib_while_playing(12.0)
    assert n_long == 4 * n_short == 288
    # four times the frames, about the same peak: a chunk of frames is held, not the animation
    assert long_peak < short_peak * 1.5 + 8, (short_peak, long_peak)
    eager = n_long * n_vertices * 3 * 8 / 2**20  # every frame's vertices at once (~69 MiB)
    assert long_peak < 0.75 * eager, (long_peak, eager)


# ------------------------------------------------------------------ signals on a real subprocess


SLOW_SCENE = textwrap.dedent("""
    name: slow
    fps: 24
    duration: 30
    size: 96x72
    figure: {representation: volume}
    face: {enabled: false}
    keys:
      left_elbow.flexion: [[0.0, 0], [15.0, 90], [30.0, 0]]
    camera: {type: fixed, position: [3.9, -3.1, 1.4], target: [0.0, 0.0, 1.0]}
""")


def _start_render(tmp_path: Path, out: Path) -> subprocess.Popen:
    scene = tmp_path / "slow.yaml"
    scene.write_text(SLOW_SCENE)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    if not env.get("DISPLAY"):
        env.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    return subprocess.Popen([sys.executable, "-m", "kinetoscope.cli", "render", str(scene), "-o", str(out)],
                            cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_temporary(tmp_path: Path, proc: subprocess.Popen, timeout: float = 400.0) -> None:
    """Until the render is writing (its hidden temporary exists): the signal then lands mid-render.

    The bound is generous: three renders start at once, beside the other pytest-xdist worker,
    and on a machine at load 14 their start-up took over 120 s (about 10 s of CPU each)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if list(tmp_path.glob(".out.*tmp*")):
            return
        if proc.poll() is not None:
            raise AssertionError(f"render ended early: {proc.returncode} {proc.stderr.read()}")
        time.sleep(0.05)
    proc.kill()
    raise AssertionError("the render never started writing")


def test_a_signal_stops_the_render_cleanly(tmp_path):
    sigs = (signal.SIGTERM, signal.SIGHUP, signal.SIGINT)
    runs = []
    for sig in sigs:  # three renders at once: each is mostly start-up time
        folder = tmp_path / signal.Signals(sig).name
        folder.mkdir()
        out = folder / "out.mp4"
        out.write_bytes(b"previous render")  # an existing output must survive the interruption
        runs.append((sig, folder, out, _start_render(folder, out)))
    try:
        for sig, folder, out, proc in runs:
            _wait_for_temporary(folder, proc)
            time.sleep(0.2)
            os.kill(proc.pid, sig)  # the child's own pid, not a process group
        for sig, folder, out, proc in runs:
            _, err = proc.communicate(timeout=60)
            assert proc.returncode == 128 + int(sig), err
            lines = [ln for ln in err.splitlines() if ln.strip()]
            assert lines == [f"kinetoscope render: interrupted ({signal.Signals(sig).name})"], err
            assert not [p for p in folder.iterdir() if p.name.startswith(".")], list(folder.iterdir())
            assert out.read_bytes() == b"previous render"
    finally:
        for *_, proc in runs:
            if proc.poll() is None:
                proc.kill()


def test_a_signal_swallowed_by_a_callback_still_stops_the_loop():
    """A library that catches the KeyboardInterrupt raised in its callback (VTK prints and goes on)
    does not get the command to finish: the next frame's check raises it again."""
    from kinetoscope import signals

    with signals.handling():
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.1)
        except KeyboardInterrupt:
            pass  # what a callback wrapper does
        with pytest.raises(signals.Interrupted) as got:
            signals.check()
    assert got.value.signum == signal.SIGTERM
    assert signal.getsignal(signal.SIGTERM) == signal.SIG_DFL  # the handler is put back


def test_an_unraisable_interrupt_is_dropped_and_other_unraisables_are_not(monkeypatch):
    """A signal landing where Python cannot raise (an at-fork hook as the encoder starts, a
    finaliser) printed "Exception ignored in ..." and a traceback above the one line (seen in CI
    on SIGINT); within handling() that Interrupted is dropped (it is remembered for check()), and
    any other unraisable exception still reaches the hook that was there before."""
    import gc
    import sys

    from kinetoscope import signals

    seen = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: seen.append(type(u.exc_value)))

    class Raises:
        def __init__(self, exc):
            self.exc = exc

        def __del__(self):
            raise self.exc

    with signals.handling():
        Raises(signals.Interrupted(signal.SIGINT))
        Raises(ValueError("not a signal"))
        gc.collect()
    assert seen == [ValueError]
    Raises(signals.Interrupted(signal.SIGINT))  # outside the block the previous hook is back
    gc.collect()
    assert seen == [ValueError, signals.Interrupted]
