"""The demo motion the tests and benchmarks track: a wave with the right arm and a reach forward
with the left, feet planted, built from keyframes (``kinematics.curves`` / ``kinematics.clip``)."""

from __future__ import annotations

import numpy as np

from kinematics.clip import Clip
from kinematics.curves import Channel, Key

from .ground import floor_lift

__all__ = ["wave_clip", "SINK"]

#: How far (m) the grounded demo's feet sit in the floor.
SINK = 0.001


def wave_clip(figure, duration: float = 3.0, waves: int = 3, grounded: bool = True) -> Clip:
    """A few-second wave-and-reach clip on ``figure.skeleton``.

    Parameters
    ----------
    figure : Figure
    duration : float
        Seconds (>= 1.5): 0.2 of it raising the arm, the waves, 0.2 lowering it.
    waves : int
        Side-to-side waves of the right forearm.
    grounded : bool
        Set ``pelvis.tz`` so that the lowest volume sits ``SINK`` (1 mm) into the floor at the
        default pose: MuJoCo's soft contacts are then firmly active. Exactly touching (0 mm) puts
        every contact on its activation boundary, where round-off decides whether it exists and
        open-loop replay becomes chaotic. Otherwise the default pose as built.

    Returns
    -------
    Clip
        Smooth (Catmull-Rom) channels on the arms and the upper spine; the pelvis and the legs
        stay at their defaults.
    """
    T = float(duration)
    up, down = 0.25 * T, 0.75 * T
    rad = np.radians

    def ch(pairs):
        return Channel([Key(t, rad(v), "catmull_rom") for t, v in pairs])

    wave_t = np.linspace(up, down, 2 * waves + 1)
    wave_v = [(-1) ** i * 20.0 for i in range(len(wave_t))]
    channels = {
        "right_shoulder.pivot": ch([(0, 0), (up, 100), (down, 100), (T, 0)]),
        "right_shoulder.flexion": ch([(0, 0), (up, 20), (down, 20), (T, 0)]),
        "right_elbow.flexion": ch([(0, 0), (up, 80), (down, 80), (T, 0)]),
        "right_shoulder.twist": ch([(0, 0)] + [(t, v) for t, v in zip(wave_t, wave_v)] + [(T, 0)]),
        "left_shoulder.flexion": ch([(0, 0), (0.5 * T, 70), (T, 0)]),
        "left_elbow.flexion": ch([(0, 0), (0.5 * T, 20), (T, 0)]),
        "vertebra_4.flexion": ch([(0, 0), (0.5 * T, 6), (T, 0)]),
        "neck.twist": ch([(0, 0), (up, 15), (down, 15), (T, 0)]),
    }
    if grounded:
        sk = figure.skeleton
        tz = float(sk.defaults[sk.dof_index("pelvis.tz")]) + floor_lift(figure, sk.defaults) - SINK
        channels["pelvis.tz"] = Channel([Key(0.0, tz), Key(T, tz)])
    return Clip(figure.skeleton, channels, duration=T, name="wave")
