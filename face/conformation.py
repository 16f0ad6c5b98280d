"""Parke's conformation parameters: the table in ``data/face/conformation.yaml`` and its checks.

Conformation says *who* the face is (head proportions, nose, lips, jaw, eyes); expression says
what it does now. The two stay independent: the muscles and action units are placed from the
landmarks of whatever conformation was built, so the same smile works on every head.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache

from kinematics.errors import LimitError, ShapeError, unknown_name
from kinematics.frozen import freeze

from ._data import face_yaml

__all__ = ["ConformationParam", "conformation_params", "resolve_conformation"]


@dataclass(frozen=True)
class ConformationParam:
    """One conformation parameter: name, default, inclusive range and meaning."""

    name: str
    default: float
    min: float
    max: float
    doc: str


@lru_cache(maxsize=1)
def conformation_params() -> dict[str, ConformationParam]:
    """The conformation table, name -> :class:`ConformationParam` (from ``conformation.yaml``)."""
    raw = face_yaml("conformation.yaml")
    return freeze({k: ConformationParam(k, float(v["default"]), float(v["min"]), float(v["max"]),
                                        str(v["doc"])) for k, v in raw.items()})


def resolve_conformation(values: Mapping[str, float] | None = None) -> dict[str, float]:
    """Fill in defaults and validate a conformation.

    Parameters
    ----------
    values : mapping of str to float, optional
        Parameters to change; unnamed ones keep their defaults.

    Returns
    -------
    dict
        Every conformation parameter with its value.

    Raises
    ------
    UnknownNameError
        An unknown parameter name (with a suggestion and the valid names).
    LimitError
        A value outside the documented range (the message names it and the range).
    """
    table = conformation_params()
    out = {k: p.default for k, p in table.items()}
    for k, v in (values or {}).items():
        if k not in table:
            raise unknown_name("conformation parameter", k, table)
        try:
            f = float(v)
        except (TypeError, ValueError):
            raise ShapeError(f"conformation parameter {k!r}: {v!r} is not a number") from None
        p = table[k]
        if not (p.min <= f <= p.max):
            raise LimitError(f"conformation parameter {k!r} = {f:g} is outside its range [{p.min:g}, {p.max:g}]")
        out[k] = f
    return out
