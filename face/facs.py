"""FACS action units: the table (``data/face/action_units.yaml``) and FACS strings.

An action unit (AU) is a preset over muscle contractions and Parke parameters. Intensity runs
0..1; the FACS letters map to ``A = 0.2`` (trace, the weakest), ``B = 0.4`` (slight),
``C = 0.6`` (marked), ``D = 0.8`` (severe), ``E = 1.0`` (maximum); a bare number means ``E``.
A leading ``L`` or ``R`` makes an AU one-sided (the face's own left / right).

>>> from face.facs import parse_facs
>>> parse_facs("1+2+5B+26")
[ActionUnit(au=1, side='both', intensity=1.0), ActionUnit(au=2, side='both', intensity=1.0), ActionUnit(au=5, side='both', intensity=0.4), ActionUnit(au=26, side='both', intensity=1.0)]
>>> parse_facs("R12A+R14A")[0]
ActionUnit(au=12, side='right', intensity=0.2)
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache

from kinematics import validate
from kinematics.errors import UnknownNameError, unknown_name
from kinematics.frozen import freeze

from ._data import face_yaml

__all__ = ["INTENSITY_LETTERS", "ActionUnit", "au_table", "au_numbers", "parse_facs", "facs_controls"]

#: FACS intensity letters -> intensity (A is the weakest).
INTENSITY_LETTERS = {"A": 0.2, "B": 0.4, "C": 0.6, "D": 0.8, "E": 1.0}

_TOKEN = re.compile(r"([LR])?([0-9]+)([A-E])?", re.ASCII)


@dataclass(frozen=True)
class ActionUnit:
    """One parsed AU: number, side (``"both"``, ``"left"``, ``"right"``) and intensity 0..1."""

    au: int
    side: str
    intensity: float

    @property
    def control(self) -> str:
        """The control name: ``au12``, ``au12_left`` or ``au12_right``."""
        return f"au{self.au}" if self.side == "both" else f"au{self.au}_{self.side}"


@lru_cache(maxsize=1)
def au_table() -> dict[int, dict]:
    """AU number -> ``{"name", "region", "targets", "default_side"}`` from the shipped table."""
    raw = face_yaml("action_units.yaml")
    return freeze({int(k): {"name": v["name"], "region": v["region"], "targets": dict(v["targets"]),
                            "default_side": v.get("default_side", "both")} for k, v in raw.items()})


def au_numbers() -> tuple[int, ...]:
    """The AU numbers this face implements, ascending."""
    return tuple(sorted(au_table()))


def parse_facs(text: str) -> list[ActionUnit]:
    """Parse a FACS string such as ``"1+2+5B+26"`` or ``"R12A+R14A"``.

    Parameters
    ----------
    text : str
        AUs joined by ``+``; each ``[L|R]<number>[A-E]``. Spaces are ignored; an empty string
        gives no AUs.

    Returns
    -------
    list of ActionUnit

    Raises
    ------
    UnknownNameError
        A malformed token or an AU number not in the table; the message names the token and lists
        the valid AUs and the syntax.
    """
    if not isinstance(text, str):
        raise UnknownNameError(f"FACS string: {text!r} ({type(text).__name__}) is not a string such as '1+2+5B+26'")
    s = text.replace(" ", "")
    if not s:
        return []
    table = au_table()
    valid = [str(n) for n in sorted(table)]
    out = []
    for tok in s.split("+"):
        m = _TOKEN.fullmatch(tok.upper())
        if not m:
            raise UnknownNameError(
                f"FACS string {text!r}: bad token {tok!r}; expected [L|R]<AU>[A-E] joined by '+', "
                f"e.g. '1+2+5B+26' or 'R12A'; valid AUs: {', '.join(valid)}; letters A (weakest) .. E")
        side_l, num, letter = m.groups()
        n = int(num)
        if n not in table:
            raise unknown_name("action unit", tok, valid, where=f"FACS string {text!r}")
        side = {"L": "left", "R": "right", None: table[n]["default_side"]}[side_l]
        out.append(ActionUnit(n, side, INTENSITY_LETTERS[letter] if letter else 1.0))
    return out


def facs_controls(text: str, scale: float = 1.0) -> dict[str, float]:
    """Controls for a FACS string: ``{"au1": 1.0, "au5": 0.4, "au12_right": 0.2, ...}``.

    Repeated AUs add up (they are clipped to 1 when resolved).
    """
    scale = validate.number(scale, "facs_controls scale", lo=-100.0, hi=100.0)
    out: dict[str, float] = {}
    for a in parse_facs(text):
        out[a.control] = out.get(a.control, 0.0) + scale * a.intensity
    return out
