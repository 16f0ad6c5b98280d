"""Field specs of a YAML document: scalars (:class:`Field`), mappings (:class:`Struct`), lists
(:class:`ListOf`) and name -> value maps (:class:`MapOf`), each checking a :class:`Located`
value and raising the error that names its line, its field, the bad value and what is valid.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from kinematics.curves import INTERPOLATIONS as CURVE_INTERPOLATIONS
from kinematics.easing import EASINGS

from .located_yaml import Located, yaml11_bool

__all__ = ["Field", "Struct", "ListOf", "MapOf", "short_repr", "suggest", "INTERPOLATIONS"]

#: Interpolation names a key may give besides the easings (kinematics.curves' own, in its order).
INTERPOLATIONS = tuple(n for n in CURVE_INTERPOLATIONS if n not in EASINGS or n == "linear")


def suggest(value: object, choices: Sequence[str]) -> str:
    """`` (did you mean ...?)`` for the closest of ``choices``, or an empty string."""
    close = difflib.get_close_matches(str(value), list(choices), n=2, cutoff=0.6)
    return f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""


@dataclass
class Field:
    """One scalar-ish field.

    Parameters
    ----------
    kind : str
        ``number``, ``int``, ``bool``, ``str``, ``choice``, ``vec3``, ``vec2``, ``colour``,
        ``size``, ``range2`` (two increasing numbers), ``any`` (checked later), ``number_or_str``.
    doc : str
        One line for the README table.
    default : object
        Value used when absent (``None``: absent stays ``None``).
    required : bool
    choices : tuple of str
        For ``choice``.
    aliases : dict of str to str
        For ``choice``: other accepted names -> the choice they stand for.
    lo, hi : float
        Inclusive numeric bounds.
    """

    kind: str
    doc: str = ""
    default: Any = None
    required: bool = False
    choices: tuple = ()
    lo: float | None = None
    hi: float | None = None
    aliases: dict = field(default_factory=dict)

    def type_text(self) -> str:
        if self.kind == "choice":
            also = "".join(f" (`{a}` = `{c}`)" for a, c in self.aliases.items())
            return " \\| ".join(self.choices) + also
        if self.kind == "interpolation":
            return " \\| ".join(INTERPOLATIONS) + " \\| an easing name"
        if self.kind == "easing":
            return "easing name"
        if self.kind == "vec3" and (self.lo is not None or self.hi is not None):
            return (f"[x, y, z], each in [{'' if self.lo is None else f'{self.lo:g}'}, "
                    f"{'' if self.hi is None else f'{self.hi:g}'}]")
        rng = ""
        if self.lo is not None or self.hi is not None:
            rng = f" in [{'' if self.lo is None else self.lo}, {'' if self.hi is None else self.hi}]"
        return {"vec3": "[x, y, z]", "vec2": "[a, b]", "size": "[W, H] or \"WxH\"",
                "colour": "colour name, #hex or [r, g, b] 0..1", "range2": "[low, high]",
                "number_or_str": "number or name"}.get(self.kind, self.kind) + rng

    def check(self, value: Any, path: tuple, loc: Located) -> Any:
        if value is None:
            if self.required:
                raise loc.error(path, "is required")
            if self.default is not None and self.kind in ("colour", "size"):
                return self.check(self.default, path, loc)
            return self.default
        k = self.kind
        if k == "any":
            return value
        if k == "bool":
            if yaml11_bool(value) is None:
                raise loc.error(path, f"{value!r} is not a boolean; valid: true, false")
            return yaml11_bool(value)
        if k == "str":
            if not isinstance(value, str):
                raise loc.error(path, f"{value!r} is not a string")
            return value
        if k == "choice":
            if isinstance(value, str) and value in self.aliases:
                return self.aliases[value]
            if not isinstance(value, str) or value not in self.choices:
                names = tuple(self.choices) + tuple(self.aliases)
                also = "".join(f" (or {a} for {c})" for a, c in self.aliases.items())
                raise loc.error(path, f"{value!r} is not valid{suggest(value, names)}; "
                                      f"valid: {', '.join(self.choices)}{also}")
            return value
        if k in ("interpolation", "easing"):
            valid = tuple(dict.fromkeys(INTERPOLATIONS + tuple(EASINGS))) if k == "interpolation" \
                else tuple(EASINGS)
            if not isinstance(value, str) or value not in valid:
                more = [e for e in EASINGS if e not in INTERPOLATIONS]
                listing = (f"{', '.join(INTERPOLATIONS)}, or an easing: {', '.join(more)}"
                           if k == "interpolation" else ", ".join(EASINGS))
                raise loc.error(path, f"{value!r} is not a{'n interpolation' if k == 'interpolation' else 'n easing'}"
                                      f"{suggest(value, valid)}; valid: {listing}")
            return value
        if k in ("number", "int"):
            return self._number(value, path, loc, integer=(k == "int"))
        if k == "number_or_str":
            if isinstance(value, str):
                return value
            return self._number(value, path, loc)
        if k in ("vec3", "vec2", "range2"):
            n = 3 if k == "vec3" else 2
            if not isinstance(value, list) or len(value) != n:
                raise loc.error(path, f"{value!r} is not a list of {n} numbers")
            out = [self._number(v, path + (i,), loc) for i, v in enumerate(value)]
            if k == "range2" and not out[0] <= out[1]:
                raise loc.error(path, f"{value!r}: the low end must not exceed the high end")
            return out
        if k == "size":
            return _check_size(value, path, loc)
        if k == "colour":
            return _check_colour(value, path, loc)
        raise AssertionError(f"unknown field kind {k!r}")

    def _number(self, value: Any, path: tuple, loc: Located, integer: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise loc.error(path, f"{short_repr(value)} is not a number{_text_number_hint(value)}")
        if not math.isfinite(value):
            raise loc.error(path, f"{value!r} is not a finite number")
        if integer and int(value) != value:
            raise loc.error(path, f"{value!r} is not a whole number")
        if (self.lo is not None and value < self.lo) or (self.hi is not None and value > self.hi):
            raise loc.error(path, f"{value!r} is out of range; valid: "
                                  f"{'' if self.lo is None else self.lo}..{'' if self.hi is None else self.hi}")
        return int(value) if integer else float(value)


def _text_number_hint(value: Any) -> str:
    # YAML 1.1 (PyYAML) reads `1e5` (no dot) as text; say so rather than leave "not a number"
    if isinstance(value, str):
        try:
            float(value)
        except ValueError:
            return ""
        return f" (YAML reads {value} as text; write it with a dot, e.g. {float(value)!r})"
    return ""


def _check_size(value: Any, path: tuple, loc: Located) -> tuple[int, int]:
    if isinstance(value, str):
        parts = value.lower().split("x")
        try:
            w, h = (int(p) for p in parts)
        except ValueError:
            raise loc.error(path, f"{value!r} is not a size; valid: \"WxH\" such as \"640x480\" "
                                  "or [640, 480]") from None
    elif isinstance(value, list) and len(value) == 2 and all(isinstance(v, int) and not isinstance(v, bool) for v in value):
        w, h = value
    else:
        raise loc.error(path, f"{value!r} is not a size; valid: \"WxH\" such as \"640x480\" or [640, 480]")
    if not (16 <= w <= 7680 and 16 <= h <= 4320):
        raise loc.error(path, f"{value!r}: width and height must be within 16..7680 and 16..4320")
    return int(w), int(h)


def _check_colour(value: Any, path: tuple, loc: Located) -> tuple[float, float, float]:
    from matplotlib import colors as mcolors

    if isinstance(value, list):
        if len(value) == 3 and all(isinstance(v, (int, float)) and not isinstance(v, bool) and 0 <= v <= 1 for v in value):
            return tuple(float(v) for v in value)
        raise loc.error(path, f"{value!r} is not a colour; valid: a name ('tan'), '#rrggbb' or [r, g, b] in 0..1")
    if isinstance(value, str) and mcolors.is_color_like(value):
        return tuple(float(c) for c in mcolors.to_rgb(value))
    names = list(mcolors.CSS4_COLORS)
    raise loc.error(path, f"{value!r} is not a colour{suggest(value, names)}; valid: a name "
                          "('tan', 'steelblue'), '#rrggbb' or [r, g, b] in 0..1")


@dataclass
class Struct:
    """A mapping with fixed field names. Unknown names are errors (with a suggestion)."""

    fields: dict[str, Any]
    doc: str = ""
    shorthand: Callable[[Any], Any] | None = None   # turns a scalar form into the mapping form

    def check(self, value: Any, path: tuple, loc: Located) -> dict:
        if value is None:
            value = {}
        if self.shorthand is not None and not isinstance(value, dict):
            value = self.shorthand(value)
        if not isinstance(value, dict):
            raise loc.error(path, f"{short_repr(value)} is not a mapping; valid fields: "
                                  f"{', '.join(self.fields)}")
        for name in value:
            if name not in self.fields:
                raise loc.error(path + (name,), f"unknown field {name!r}"
                                f"{suggest(name, list(self.fields))}; valid: {', '.join(self.fields)}")
        return {name: spec.check(value.get(name), path + (name,), loc)
                for name, spec in self.fields.items()}


@dataclass
class ListOf:
    """A list whose items follow ``item``. A single item where a list is expected is accepted."""

    item: Any
    doc: str = ""
    default: Any = field(default_factory=list)

    def check(self, value: Any, path: tuple, loc: Located) -> list:
        if value is None:
            return list(self.default)
        if not isinstance(value, list):
            value = [value]
        return [self.item.check(v, path + (i,), loc) for i, v in enumerate(value)]


@dataclass
class MapOf:
    """A mapping of free names (checked later, e.g. ``joint.dof``) to values following ``item``."""

    item: Any
    doc: str = ""

    def check(self, value: Any, path: tuple, loc: Located) -> dict:
        if value is None:
            return {}
        if not isinstance(value, dict):
            raise loc.error(path, f"{short_repr(value)} is not a mapping of names to values")
        return {str(k): self.item.check(v, path + (k,), loc) for k, v in value.items()}


def short_repr(value: Any) -> str:
    text = repr(value)
    return text if len(text) < 60 else text[:57] + "..."
