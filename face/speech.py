"""Visemes and lip sync: Oculus 15 (default) and MPEG-4 14, ARPAbet, timed phoneme files.

A phoneme file has one ``start end phoneme`` per line (seconds, ARPAbet; ``#`` starts a comment).
Each phoneme maps to an Oculus viseme (``data/face/arpabet.csv``). Coarticulation is a cross-fade:
at every boundary between two phonemes the outgoing viseme's weight falls and the incoming one's
rises along a sine ease over ``2 h`` seconds centred on the boundary, with
``h = min(coarticulation, half of either phoneme's duration)``. Weights always sum to 1, and at
the middle of each phoneme its own viseme has weight exactly 1 -- so the lips are fully closed at
the middle of every p, b and m (viseme ``PP`` sets ``lips_together`` and cancels the jaw opening,
see :func:`face.controls.resolve_controls`).

>>> from face.speech import VISEMES, mpeg4_viseme
>>> VISEMES[:4], mpeg4_viseme("PP")
(('sil', 'PP', 'FF', 'TH'), 1)
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from kinematics.errors import DataFileError, unknown_name
from kinematics.frozen import freeze

from ._data import face_csv, face_yaml

__all__ = ["VISEMES", "viseme_table", "mpeg4_viseme", "MPEG4_VISEMES", "arpabet_table",
           "phoneme_viseme", "Phoneme", "read_phonemes", "parse_phonemes", "viseme_weights",
           "viseme_channels"]


@lru_cache(maxsize=1)
def viseme_table() -> dict[str, dict]:
    """Oculus viseme -> ``{"mpeg4": int, "mpeg4_name": str, "targets": {...}}``."""
    return freeze({str(k): dict(v) for k, v in face_yaml("visemes.yaml").items()})


#: The Oculus / Meta 15 visemes, in order (index = the ``face.viseme`` channel value).
VISEMES = ("sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "I", "O", "U")

#: MPEG-4's visemes 0 (none) .. 14 by number -> their phoneme names.
MPEG4_VISEMES = {0: "none", 1: "p b m", 2: "f v", 3: "T D", 4: "t d", 5: "k g", 6: "tS dZ S",
                 7: "s z", 8: "n l", 9: "r", 10: "A:", 11: "e", 12: "I", 13: "Q", 14: "U"}


def mpeg4_viseme(oculus: str) -> int:
    """MPEG-4 viseme number (0..14) of an Oculus viseme name."""
    t = viseme_table()
    if oculus not in t:
        raise unknown_name("viseme", oculus, VISEMES)
    return int(t[oculus]["mpeg4"])


@lru_cache(maxsize=1)
def arpabet_table() -> dict[str, str]:
    """ARPAbet phoneme (upper case, no stress digit) -> Oculus viseme."""
    rows = face_csv("arpabet.csv")
    out = {}
    for line, *fields in rows:
        if fields[0].lower() == "phoneme":
            continue
        if len(fields) != 2 or fields[1] not in VISEMES:
            raise DataFileError(f"arpabet.csv:{line}: expected 'phoneme,viseme' with a viseme in {VISEMES}")
        out[fields[0].upper()] = fields[1]
    return freeze(out)


def phoneme_viseme(phoneme: str) -> str:
    """Oculus viseme of an ARPAbet phoneme (stress digits and case ignored)."""
    key = str(phoneme).upper().rstrip("012")
    table = arpabet_table()
    if key not in table:
        raise unknown_name("ARPAbet phoneme", phoneme, sorted(table))
    return table[key]


@dataclass(frozen=True)
class Phoneme:
    """One timed phoneme: start and end (seconds), ARPAbet label and its viseme."""

    start: float
    end: float
    phoneme: str
    viseme: str


def parse_phonemes(text: str, source: str = "<phonemes>") -> list[Phoneme]:
    """Parse ``start end phoneme`` lines.

    Raises
    ------
    DataFileError
        Naming ``source:line``: wrong field count, non-numbers, ``end <= start``, overlap with
        the previous phoneme, or an unknown phoneme (with the valid ones).
    """
    out: list[Phoneme] = []
    table = arpabet_table()
    for i, raw in enumerate(str(text).splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        f = line.split()
        where = f"{source}:{i}"
        if len(f) != 3:
            raise DataFileError(f"{where}: expected 'start end phoneme', got {raw.strip()!r}")
        try:
            t0, t1 = float(f[0]), float(f[1])
        except ValueError:
            raise DataFileError(f"{where}: start and end must be numbers (seconds), got {f[0]!r} {f[1]!r}") from None
        if not (np.isfinite(t0) and np.isfinite(t1)) or t1 <= t0 or t0 < 0:
            raise DataFileError(f"{where}: need 0 <= start < end, got start {t0:g}, end {t1:g}")
        if out and t0 < out[-1].end - 1e-9:
            raise DataFileError(f"{where}: starts at {t0:g} s, before the previous phoneme ends ({out[-1].end:g} s)")
        key = f[2].upper().rstrip("012")
        if key not in table:
            e = unknown_name("ARPAbet phoneme", f[2], sorted(table), where=where)
            raise DataFileError(str(e)) from None
        out.append(Phoneme(t0, t1, f[2], table[key]))
    return out


def read_phonemes(path) -> list[Phoneme]:
    """Read a phoneme file (see :func:`parse_phonemes`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise DataFileError(f"{p}: cannot read ({exc.strerror})") from None
    return parse_phonemes(text, source=str(p))


def _segments(phonemes: list[Phoneme]) -> list[tuple[float, float, str]]:
    """Phonemes with the gaps filled by silence."""
    segs: list[tuple[float, float, str]] = []
    t = 0.0
    for ph in phonemes:
        if ph.start > t + 1e-9:
            segs.append((t, ph.start, "sil"))
        segs.append((ph.start, ph.end, ph.viseme))
        t = ph.end
    if segs and segs[-1][2] != "sil":
        # trailing silence; the last segment holds for ever
        segs.append((t, t + 1.0, "sil"))
    return segs


def viseme_weights(phonemes: list[Phoneme], times, coarticulation: float = 0.06) -> np.ndarray:
    """Viseme weights over time with coarticulation cross-fades.

    Parameters
    ----------
    phonemes : list of Phoneme
    times : (F,) float
        Seconds.
    coarticulation : float
        Half-width of each cross-fade, seconds (capped at half of either neighbour's duration).

    Returns
    -------
    (F, 15) float
        Weights per :data:`VISEMES`, each row summing to 1 (silence before and after the speech).
    """
    from kinematics import validate

    t = np.atleast_1d(validate.times(times, "times"))
    if t.ndim != 1:
        from kinematics.errors import ShapeError
        raise ShapeError(f"times: shape {t.shape} is not (F,)")
    validate.number(coarticulation, "coarticulation", lo=0.0, hi=10.0)
    segs = _segments(phonemes)
    W = np.zeros((len(t), len(VISEMES)))
    if not segs:
        W[:, 0] = 1.0
        return W
    n = len(segs)
    # half-widths of the fades at each inner boundary
    h = [min(coarticulation, 0.5 * (segs[i][1] - segs[i][0]), 0.5 * (segs[i + 1][1] - segs[i + 1][0]))
         for i in range(n - 1)]
    # a trailing silence after the last phoneme, faded like any boundary

    def rise(b, hw):
        if hw <= 0:
            return (t >= b).astype(float)
        u = np.clip((t - (b - hw)) / (2 * hw), 0.0, 1.0)
        return 0.5 - 0.5 * np.cos(np.pi * u)

    for i, (s0, s1, vis) in enumerate(segs):
        up = rise(s0, h[i - 1]) if i > 0 else rise(s0, min(coarticulation, 0.5 * (s1 - s0)))
        if i == 0 and s0 <= 0.0:
            up = np.ones_like(t)
        down = 1.0 - rise(s1, h[i]) if i < n - 1 else 1.0  # the last segment holds
        W[:, VISEMES.index(vis)] += up * down
    W[:, 0] += np.clip(1.0 - W.sum(1), 0.0, None)
    return W


def viseme_channels(phonemes: list[Phoneme], coarticulation: float = 0.06) -> dict:
    """Lip sync as curve channels ``face.viseme_<name>`` (sine-eased keys at each fade).

    Sampling these channels gives the same weights as :func:`viseme_weights`.

    Returns
    -------
    dict of str to kinematics.curves.Channel
    """
    from kinematics.curves import Channel, Key
    segs = _segments(phonemes)
    if not segs:
        return {}
    n = len(segs)
    h = [min(coarticulation, 0.5 * (segs[i][1] - segs[i][0]), 0.5 * (segs[i + 1][1] - segs[i + 1][0]))
         for i in range(n - 1)]
    keys: dict[str, dict[float, float]] = {}
    for i, (s0, s1, vis) in enumerate(segs):
        k = keys.setdefault(vis, {})
        hw0 = h[i - 1] if i > 0 else min(coarticulation, 0.5 * (s1 - s0))
        hw1 = h[i] if i < n - 1 else 0.0
        if i == 0 and s0 <= 0.0:
            k[0.0] = k.get(0.0, 0.0) + 1.0
        else:
            k[s0 - hw0] = k.get(s0 - hw0, 0.0)
            k[s0 + hw0] = k.get(s0 + hw0, 0.0) + 1.0
        if i < n - 1:  # the last segment holds (constant extrapolation)
            k[s1 - hw1] = max(k.get(s1 - hw1, 0.0), 1.0)
            k[s1 + hw1] = k.get(s1 + hw1, 0.0)
    out = {}
    for vis, kk in keys.items():
        ts = sorted(kk)
        out[f"face.viseme_{vis}"] = Channel([Key(tt, min(kk[tt], 1.0), "sine_in_out") for tt in ts])
    return out
