"""The demo motion the tests and benchmarks track: from a relaxed stand, wave with the right hand,
reach forward, and stand again, keyed from the pose library (``figure.pose``) and in-betweened by
``kinematics.curves`` (auto-clamped Bezier) in a ``kinematics.clip.Clip``; feet planted."""

from __future__ import annotations

import numpy as np

from kinematics.clip import Clip
from kinematics.curves import Channel

from .ground import lowest_points

__all__ = ["wave_clip", "SINK"]

#: How far (m) the grounded demo's feet sit in the floor.
SINK = 0.001


def wave_clip(figure, duration: float = 3.0, waves: int = 2, grounded: bool = True,
              sink: float = SINK) -> Clip:
    """A few-second wave-and-reach clip on ``figure.skeleton``.

    Keys: ``relaxed_stand`` at 0, ``wave`` at 0.2 T, ``waves`` side-to-side swings of the
    forearm (shoulder twist 25 degrees inward from the wave pose and back) until 0.55 T,
    ``reach_forward`` at 0.75 T, ``relaxed_stand`` at T. Keys are clamped to the joint limits.

    Parameters
    ----------
    figure : Figure
        Provides the pose library (``figure.pose(name)``) and the skeleton.
    duration : float
        Seconds, T.
    waves : int
        Side-to-side swings.
    grounded : bool
        Set ``pelvis.tz`` at every key so that the lowest volume sits ``SINK`` (1 mm) into the
        floor: MuJoCo's soft contacts are then firmly active. Exactly touching (0 mm) puts every
        contact on its activation boundary, where round-off decides whether it exists and an
        open-loop replay becomes chaotic. Otherwise the library poses as they are.
    sink : float
        With ``grounded``, how far (m) the lowest volume sits in the floor at every key; a
        larger value makes a keyframed motion that visibly penetrates the floor.

    Returns
    -------
    Clip
    """
    T = float(duration)
    sk = figure.skeleton
    stand, wave, reach = (figure.pose(n) for n in ("relaxed_stand", "wave", "reach_forward"))
    twist = sk.dof_index("right_shoulder.twist")
    swing_t = np.linspace(0.2 * T, 0.55 * T, 2 * waves + 1)
    swings = np.tile(wave, (len(swing_t), 1))
    # swing the forearm inward and back (shoulder twist; the wave pose sits near its -90 limit)
    swings[:, twist] += np.radians(25.0) * (np.arange(len(swing_t)) % 2)
    times = np.concatenate([[0.0], swing_t, [0.75 * T, T]])
    poses, _ = sk.clamp(np.vstack([stand, swings, reach, stand]))
    if grounded:  # pelvis.tz moves every volume straight up or down: one shift per key
        poses[:, sk.dof_index("pelvis.tz")] -= lowest_points(figure, poses).min(axis=1) + float(sink)
    # Blender's auto-clamped Bezier handles: smooth, and no overshoot past a key at an extreme
    # (Catmull-Rom would carry a knee or elbow key at 0 a little past its limit)
    channels = {name: Channel.from_arrays(times, poses[:, i], interpolation="bezier", handle_type="auto_clamped")
                for i, name in enumerate(sk.dofs)}
    return Clip(sk, channels, duration=T, name="wave_reach")
