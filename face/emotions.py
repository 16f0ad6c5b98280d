"""The seven emotion prototypes (EMFACS) and their per-region layering.

``data/face/emotions.yaml`` gives each emotion as a FACS string (happiness ``6+12``, sadness
``1+4+15``, surprise ``1+2+5B+26``, fear ``1+2+4+5+7+20+26``, anger ``4+5+7+23``, disgust
``9+15+16``, contempt ``R12A+R14A``). Emotions blend additively: each AU's intensity is the sum
of ``weight * intensity`` over the emotions, clipped to 1.

Layering by region. Every AU belongs to one region (``brow``, ``eyes`` or ``mouth``; column
``region`` of the AU table). A region layer (control ``<region>_<emotion>``, e.g.
``brow_surprise``) takes precedence over the base blend in its region: with layer weights
summing to ``r`` (capped at 1) the region's AUs are ``(1 - r) * base + layers``. Precedence, from
lowest to highest, as :func:`face.controls.resolve_controls` applies it:

1. base emotion blend (``happiness``, ``anger``, ...),
2. region layers (``brow_<emotion>``, ``eyes_<emotion>``, ``mouth_<emotion>``) replace the base
   in their region,
3. explicit action units and ARKit weights are added on top (then clipped to 0..1),
4. speech: visemes act on the mouth; the mood's mouth (steps 1-3) is damped while speaking,
5. blinks combine with the lid opening by maximum (never stacking on closed eyes),
6. gaze targets set the eye angles; Parke parameters and muscles given directly are added last.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from kinematics.errors import unknown_name
from kinematics.frozen import freeze

from ._data import face_yaml
from .facs import au_table, parse_facs

__all__ = ["EMOTIONS", "REGIONS", "emotion_table", "emotion_aus", "blend_emotions"]

#: Emotion names in table order.
EMOTIONS = ("happiness", "sadness", "surprise", "fear", "anger", "disgust", "contempt")
#: Layering regions.
REGIONS = ("brow", "eyes", "mouth")


@lru_cache(maxsize=1)
def emotion_table() -> dict[str, str]:
    """Emotion name -> FACS string (from ``data/face/emotions.yaml``)."""
    return freeze({k: str(v) for k, v in face_yaml("emotions.yaml").items()})


def emotion_aus(name: str) -> dict[str, float]:
    """AU controls of one emotion at full intensity, e.g. ``{"au6": 1.0, "au12": 1.0}``."""
    table = emotion_table()
    if name not in table:
        raise unknown_name("emotion", name, table)
    out: dict[str, float] = {}
    for a in parse_facs(table[name]):
        out[a.control] = out.get(a.control, 0.0) + a.intensity
    return out


def _au_region(control: str) -> str:
    n = int(control[2:].split("_")[0])
    return au_table()[n]["region"]


def blend_emotions(weights: dict, layers: dict | None = None, frames: int | None = None) -> dict[str, np.ndarray]:
    """AU controls from a base emotion blend and per-region layers.

    Parameters
    ----------
    weights : dict of str to float or (F,) array
        Base blend, emotion -> weight (0..1).
    layers : dict of str to dict, optional
        Region -> {emotion: weight}: ``{"brow": {"surprise": 1.0}}``. Takes precedence over the
        base in that region (see the module notes).
    frames : int, optional
        Broadcast to F frames.

    Returns
    -------
    dict of str to (F,) array
        AU control -> intensity (not yet clipped).
    """
    F = frames if frames is not None else max([np.size(v) for v in weights.values()] +
                                              [np.size(w) for d in (layers or {}).values() for w in d.values()] + [1])
    base: dict[str, np.ndarray] = {}
    for emo, w in weights.items():
        w = np.broadcast_to(np.asarray(w, float), (F,))
        for ctl, a in emotion_aus(emo).items():
            base[ctl] = base.get(ctl, np.zeros(F)) + w * a
    for region, lay in (layers or {}).items():
        if region not in REGIONS:
            raise unknown_name("face region", region, REGIONS)
        r = np.zeros(F)
        add: dict[str, np.ndarray] = {}
        for emo, w in lay.items():
            w = np.broadcast_to(np.asarray(w, float), (F,))
            r = r + w
            for ctl, a in emotion_aus(emo).items():
                if _au_region(ctl) == region:
                    add[ctl] = add.get(ctl, np.zeros(F)) + w * a
        r = np.clip(r, 0.0, 1.0)
        for ctl in list(base):
            if _au_region(ctl) == region:
                base[ctl] = base[ctl] * (1.0 - r)
        for ctl, v in add.items():
            base[ctl] = base.get(ctl, np.zeros(F)) + v
    return base
