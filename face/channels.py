"""Keyframing a face like the body: channels ``face.<control>`` sampled into parameter frames.

>>> from kinematics.curves import Channel, Key
>>> from face.channels import FaceTrack
>>> track = FaceTrack({"face.au12": Channel([Key(0.0, 0.0, "sine_in_out"), Key(1.0, 1.0)]),
...                    "face.jaw_rotation": Channel([Key(0.0, 0.0), Key(1.0, 0.2)])})
>>> track.params([0.0, 0.5, 1.0]).shape[0]
3
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from kinematics.errors import unknown_name

from .controls import control_names, resolve_controls, split_control
from .eyes import BLINK_INTERVAL, auto_blinks

__all__ = ["FaceTrack"]


class FaceTrack:
    """A face animation: curve channels per control, optional lip sync and automatic blinks.

    Parameters
    ----------
    channels : mapping of str to Channel, optional
        ``"face.<control>"`` (or ``"<control>"``) -> a :class:`kinematics.curves.Channel` of
        scalars (see :mod:`face.controls` for the names).
    model : FaceModel, optional
        The default face model if omitted.
    phonemes : list of face.speech.Phoneme, optional
        Lip sync (viseme weights with coarticulation) evaluated at the sample times.
    auto_blink : bool
        Add seeded automatic blinks (suppressed while the expression closes the eyes).
    blink_seed : int
    blink_interval : (float, float)
        Seconds between blinks.
    speech_damping : float
        See :func:`face.controls.resolve_controls`.
    """

    def __init__(self, channels: Mapping | None = None, model=None, phonemes=None, auto_blink: bool = False,
                 blink_seed: int = 0, blink_interval=BLINK_INTERVAL, speech_damping: float = 2.0 / 3.0,
                 coarticulation: float = 0.06):
        if model is None:
            from .rig import default_model
            model = default_model()
        self.model = model
        self.channels: dict = {}
        self.phonemes = list(phonemes) if phonemes else []
        self.auto_blink = bool(auto_blink)
        self.blink_seed = int(blink_seed)
        self.blink_interval = tuple(blink_interval)
        self.speech_damping = float(speech_damping)
        self.coarticulation = float(coarticulation)
        for k, ch in (channels or {}).items():
            self.set(k, ch)

    def set(self, name: str, channel) -> None:
        """Bind a channel to a control (validated name)."""
        key = split_control(name)
        if key not in control_names(self.model):
            raise unknown_name("face channel", name, [f"face.{n}" for n in control_names(self.model)])
        self.channels[key] = channel

    @property
    def channel_names(self) -> tuple[str, ...]:
        """Bound channels as ``face.<control>``."""
        return tuple(f"face.{k}" for k in self.channels)

    def controls(self, times) -> dict[str, np.ndarray]:
        """Control values at the times: name -> (F,)."""
        t = np.atleast_1d(np.asarray(times, float))
        out = {k: np.asarray(ch(t), float).reshape(len(t)) for k, ch in self.channels.items()}
        if self.phonemes:
            from .speech import VISEMES, viseme_weights
            W = viseme_weights(self.phonemes, t, self.coarticulation)
            for j, v in enumerate(VISEMES):
                out[f"viseme_{v}"] = out.get(f"viseme_{v}", 0.0) + W[:, j]
        return out

    def params(self, times) -> np.ndarray:
        """Rig parameters at the times, (F, P)."""
        t = np.atleast_1d(np.asarray(times, float))
        p = resolve_controls(self.model, self.controls(t), frames=len(t), speech_damping=self.speech_damping)
        if self.auto_blink:
            m = self.model
            closed = np.zeros(len(t))
            for s in ("left", "right"):
                closed = np.maximum(closed, 1.0 - p[:, m.index(f"eyelid_opening_{s}")])
                closed = np.maximum(closed, p[:, m.index(f"blink_{s}")])
            b = auto_blinks(t, seed=self.blink_seed, interval=self.blink_interval, closed=closed)
            for s in ("left", "right"):
                i = m.index(f"blink_{s}")
                p[:, i] = np.maximum(p[:, i], b)
        return p

    def deform(self, times) -> np.ndarray:
        """Vertex positions at the times, (F, N, 3) metres."""
        return self.model.deform(self.params(times))

    def sample(self, fps: float, duration: float) -> tuple[np.ndarray, np.ndarray]:
        """Times ``0, 1/fps, ... <= duration`` and their (F, P) parameters."""
        n = int(np.floor(duration * fps + 1e-9)) + 1
        t = np.arange(n) / float(fps)
        return t, self.params(t)
