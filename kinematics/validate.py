"""Input checks for every public entry point: one function per kind of value.

Each function takes the value and the name of the argument it came from, and returns the value
in the form the caller computes with (float64 arrays, Python ints and floats, a valid name), or
raises an error of the :mod:`kinematics.errors` family that names the argument, shows the bad
value and says what would be valid. The same rules hold everywhere:

* **real numbers only**: strings (even ``"1.0"``), bytes, complex numbers, booleans, ``None``,
  dicts and other objects are refused, and so are ragged nested lists;
* **finite**: NaN and infinities are refused (:class:`~kinematics.errors.ShapeError`);
* **shape** and **range** as the caller states them (:class:`~kinematics.errors.ShapeError`,
  :class:`~kinematics.errors.LimitError`);
* **size**: a call that would allocate more than :func:`memory_budget` bytes is refused before it
  allocates (:class:`~kinematics.errors.MemoryBudgetError`, with the size in the message).

Functions
---------
real_array, finite_array
    The array conversions everything else builds on.
poses, quaternions, points, times
    Arrays of a kind: ``(F, D)`` poses, ``(..., 4)`` quaternions, ``(..., 3)`` points, time arrays.
count, number, positive
    Scalars: a non-negative integer, a finite real in a range, a finite positive real.
choice
    A name from a list of valid names, with a "did you mean" suggestion.
check_budget, memory_budget
    The size budget.

Examples
--------
>>> from kinematics import validate
>>> validate.count(3, "max_iterations")
3
>>> validate.count(-1, "max_iterations")
Traceback (most recent call last):
...
kinematics.errors.LimitError: max_iterations: -1 is below 0; a whole number >= 0 is required
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Iterable, Mapping

import numpy as np

from .errors import (
    LimitError,
    MemoryBudgetError,
    ShapeError,
    UnknownNameError,
    unknown_name,
)

__all__ = [
    "MEMORY_BUDGET_BYTES",
    "MEMORY_BUDGET_ENV",
    "MIN_KEY_SPACING",
    "MAX_COORDINATE",
    "memory_budget",
    "check_budget",
    "real_array",
    "finite_array",
    "poses",
    "quaternions",
    "points",
    "times",
    "count",
    "number",
    "positive",
    "choice",
    "finite_output",
    "as_error",
    "frame_count",
    "number_text",
]

#: Default size budget (bytes) of one call's largest allocation: 2 GiB. Override it for the whole
#: process by assigning this attribute or by setting the environment variable named by
#: :data:`MEMORY_BUDGET_ENV` (bytes, or with a K / M / G / T suffix: ``"8G"``).
MEMORY_BUDGET_BYTES = 2 * 1024**3

#: Environment variable that overrides :data:`MEMORY_BUDGET_BYTES`.
MEMORY_BUDGET_ENV = "KINETOSCOPE_MEMORY_BUDGET"

#: Largest coordinate magnitude (metres) accepted for points of paths and targets: a million
#: kilometres. Squares of larger numbers (1e200) overflow float64 in norms and arc lengths.
MAX_COORDINATE = 1e9

#: Closest two key times may be (seconds). Closer keys make slopes overflow (a cubic's
#: coefficients divide by the spacing squared) and no animation needs them.
MIN_KEY_SPACING = 1e-9

_SUFFIX = {"": 1, "B": 1, "K": 1024, "KB": 1024, "KIB": 1024, "M": 1024**2, "MB": 1024**2, "MIB": 1024**2,
           "G": 1024**3, "GB": 1024**3, "GIB": 1024**3, "T": 1024**4, "TB": 1024**4, "TIB": 1024**4}


def _fmt_bytes(n: float) -> str:
    for unit, size in (("TiB", 1024**4), ("GiB", 1024**3), ("MiB", 1024**2), ("KiB", 1024)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{int(n)} bytes"


def memory_budget() -> int:
    """The size budget in bytes: :data:`MEMORY_BUDGET_ENV` if set, else :data:`MEMORY_BUDGET_BYTES`.

    Raises
    ------
    LimitError
        If the environment variable is set but is not a positive size.
    """
    raw = os.environ.get(MEMORY_BUDGET_ENV)
    if raw is None or not raw.strip():
        return int(MEMORY_BUDGET_BYTES)
    text = raw.strip().upper().replace(" ", "")
    num = text.rstrip("KMGTIB")
    suffix = text[len(num):]
    try:
        value = float(num) * _SUFFIX[suffix]
    except (KeyError, ValueError):
        value = float("nan")
    if not math.isfinite(value) or value <= 0 or not num.isascii():
        raise LimitError(f"{MEMORY_BUDGET_ENV}={raw!r} is not a size; give bytes or e.g. '512M', '8G'")
    return int(value)


def check_budget(nbytes: float, what: str) -> None:
    """Refuse, before allocating, work whose largest array would exceed the budget.

    Parameters
    ----------
    nbytes : float
        The size the call would allocate (bytes; a float so that products cannot overflow).
    what : str
        What would be allocated, for the message ("site_positions: 1000000 poses x 26 joints").

    Raises
    ------
    MemoryBudgetError
        Naming ``what``, the size and the budget, and how to raise it.
    """
    budget = memory_budget()
    if not nbytes <= budget:  # also catches NaN
        raise MemoryBudgetError(
            f"{what} would allocate {_fmt_bytes(float(nbytes))}, over the memory budget of "
            f"{_fmt_bytes(budget)}; split the work into smaller batches or raise the budget "
            f"(kinematics.validate.MEMORY_BUDGET_BYTES or the {MEMORY_BUDGET_ENV} environment variable)"
        )


def _show(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _kind_of(value) -> str:
    if isinstance(value, (str, np.str_)):
        return "a string"
    if isinstance(value, (bytes, bytearray)):
        return "bytes"
    if isinstance(value, Mapping):
        return "a mapping"
    if value is None:
        return "None"
    return f"a {type(value).__name__}"


def real_array(value, name: str) -> np.ndarray:
    """``value`` as a float64 array, refusing anything that is not an array of real numbers.

    Parameters
    ----------
    value : array_like
        Numbers: a scalar, a (nested) list / tuple of them, or a numeric ndarray.
    name : str
        The argument's name, for the message.

    Returns
    -------
    ndarray of float64
        NaN and infinities are not checked here (see :func:`finite_array`).

    Raises
    ------
    ShapeError
        Strings, bytes, booleans, complex numbers, ``None``, mappings, other objects, ragged lists.
    """
    if isinstance(value, np.ndarray):
        arr = value
    else:
        if isinstance(value, (str, bytes, bytearray, Mapping, set, frozenset)) or value is None:
            raise ShapeError(f"{name}: {_kind_of(value)} ({_show(value)}) is not a number or an array of numbers")
        try:
            arr = np.asarray(value)
        except (ValueError, TypeError) as e:  # ragged nesting, objects numpy cannot hold
            raise ShapeError(f"{name}: {_show(value)} is not a rectangular array of numbers ({e})") from None
    kind = arr.dtype.kind
    if kind == "f":
        return arr if arr.dtype == np.float64 else arr.astype(np.float64)
    if kind in "iu":
        return arr.astype(np.float64)
    if kind == "O":
        flat = arr.ravel()
        for x in flat:
            if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
                raise ShapeError(f"{name}: entry {_show(x)} ({_kind_of(x)}) is not a real number; "
                                 "give real numbers only (arrays must be rectangular)")
        try:
            return arr.astype(np.float64)
        except (ValueError, TypeError, OverflowError) as e:
            raise ShapeError(f"{name}: {_show(value)} cannot be read as real numbers ({e})") from None
    what = {"U": "strings", "S": "bytes", "c": "complex numbers", "b": "booleans",
            "M": "dates", "m": "time deltas", "V": "raw records"}.get(kind, f"dtype {arr.dtype}")
    raise ShapeError(f"{name}: holds {what} ({_show(value)}); real numbers are required"
                     + (" (the imaginary part is not dropped silently)" if kind == "c" else ""))


def finite_array(value, name: str) -> np.ndarray:
    """:func:`real_array`, then refuse NaN and infinities (naming the first bad index)."""
    arr = real_array(value, name)
    if arr.size and not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))
        first = tuple(int(i) for i in bad[0]) if arr.ndim else ()
        raise ShapeError(f"{name}: non-finite value {arr[first] if arr.ndim else arr} at index {first}; "
                         "all values must be finite numbers")
    return arr


def _range(arr: np.ndarray, name: str, lo, hi, what: str = "value") -> None:
    if lo is not None and arr.size and np.any(arr < lo):
        i = tuple(int(k) for k in np.argwhere(arr < lo)[0]) if arr.ndim else ()
        raise LimitError(f"{name}: {what} {arr[i] if arr.ndim else float(arr):.6g}"
                         f"{' at index ' + str(i) if i else ''} is below {lo:.6g}; valid: "
                         + (f"at least {lo:.6g}" if hi is None else f"[{lo:.6g}, {hi:.6g}]"))
    if hi is not None and arr.size and np.any(arr > hi):
        i = tuple(int(k) for k in np.argwhere(arr > hi)[0]) if arr.ndim else ()
        raise LimitError(f"{name}: {what} {arr[i] if arr.ndim else float(arr):.6g}"
                         f"{' at index ' + str(i) if i else ''} is above {hi:.6g}; valid: "
                         + (f"at most {hi:.6g}" if lo is None else f"[{lo:.6g}, {hi:.6g}]"))


def poses(value, n_dofs: int, name: str = "poses") -> tuple[np.ndarray, bool]:
    """Poses of a ``n_dofs``-DOF skeleton.

    Parameters
    ----------
    value : array_like, shape (D,) or (F, D)
        Radians / metres.
    n_dofs : int
        D.
    name : str
        The argument's name.

    Returns
    -------
    poses : ndarray, shape (F, D)
        Finite float64 (one pose comes back as F = 1).
    single : bool
        Whether one (D,) pose was given.
    """
    arr = real_array(value, name)
    if arr.ndim not in (1, 2) or arr.shape[-1] != n_dofs:
        raise ShapeError(f"{name}: shape {arr.shape} is not (F, {n_dofs}) or ({n_dofs},) "
                         f"(this skeleton has {n_dofs} DOFs)")
    arr = finite_array(arr, name)
    single = arr.ndim == 1
    return (arr[None] if single else arr), single


def quaternions(value, name: str = "q") -> np.ndarray:
    """Quaternions ``(..., 4)`` (w, x, y, z), finite, any norm. Where a *unit* quaternion (a
    rotation) is meant, use :func:`kinematics.rotations.check_unit_quat`, the one unit check."""
    arr = finite_array(value, name)
    if arr.ndim < 1 or arr.shape[-1] != 4:
        raise ShapeError(f"{name}: shape {arr.shape} is not (..., 4) (quaternions w, x, y, z)")
    return arr


def points(value, name: str = "points", dim: int = 3, min_count: int = 0, max_abs: float | None = None,
           ndim: int | None = None) -> np.ndarray:
    """Points ``(..., dim)``, finite, at least ``min_count`` of them, each coordinate within
    ``max_abs`` (metres) if given. ``ndim`` fixes the number of dimensions (2 for an (N, 3) list)."""
    arr = finite_array(value, name)
    if arr.ndim < 1 or arr.shape[-1] != dim or (ndim is not None and arr.ndim != ndim):
        want = f"(N, {dim})" if ndim == 2 else (f"({dim},)" if ndim == 1 else f"(..., {dim})")
        raise ShapeError(f"{name}: shape {arr.shape} is not {want}")
    n = arr.size // dim
    if n < min_count:
        raise ShapeError(f"{name}: {n} point(s); at least {min_count} are required")
    if max_abs is not None:
        _range(np.abs(arr), name, None, max_abs, "coordinate magnitude")
    return arr


def times(value, name: str = "times", increasing: bool = False, min_spacing: float = MIN_KEY_SPACING,
          lo: float | None = None, hi: float | None = None) -> np.ndarray:
    """Times (seconds), finite, within ``[lo, hi]``; with ``increasing``, a 1-D strictly increasing
    sequence whose neighbours are at least ``min_spacing`` apart (key times)."""
    arr = finite_array(value, name)
    _range(arr, name, lo, hi, "time")
    if increasing:
        if arr.ndim != 1:
            raise ShapeError(f"{name}: shape {arr.shape} is not (N,)")
        dt = np.diff(arr)
        bad = ~(dt >= min_spacing)
        if np.any(bad):
            i = int(np.argmax(bad)) + 1
            how = "duplicates" if dt[i - 1] == 0 else ("comes before" if dt[i - 1] < 0 else
                                                       f"is only {dt[i - 1]:.3g} s after")
            raise ShapeError(f"{name}: time {arr[i]!r} at index {i} {how} the previous time {arr[i - 1]!r}; "
                             f"times must increase by at least {min_spacing:g} s")
    return arr


def _scalar(value, name: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Real, np.ndarray)):
        raise ShapeError(f"{name}: {_kind_of(value)} ({_show(value)}) is not a real number")
    arr = real_array(value, name)
    if arr.ndim != 0 and arr.size != 1:
        raise ShapeError(f"{name}: shape {arr.shape} is not a single number")
    return float(arr.reshape(()))


def number(value, name: str, lo: float | None = None, hi: float | None = None) -> float:
    """A finite real number in ``[lo, hi]`` (either bound may be None)."""
    x = _scalar(value, name)
    if not math.isfinite(x):
        raise ShapeError(f"{name}: {x} is not a finite number")
    _range(np.asarray(x), name, lo, hi)
    return x


def positive(value, name: str, hi: float | None = None, allow_zero: bool = False) -> float:
    """A finite number ``> 0`` (``>= 0`` with ``allow_zero``), at most ``hi`` if given."""
    x = _scalar(value, name)
    if not math.isfinite(x) or x < 0 or (x == 0 and not allow_zero):
        need = "finite and >= 0" if allow_zero else "finite and > 0"
        raise LimitError(f"{name}: {x!r} is not a valid value; it must be {need}"
                         + (f" and at most {hi:g}" if hi is not None else ""))
    if hi is not None and x > hi:
        raise LimitError(f"{name}: {x:g} is above {hi:g}; valid: (0, {hi:g}]")
    return x


def count(value, name: str, lo: int = 0, hi: int | None = None) -> int:
    """A whole number in ``[lo, hi]`` (an integral float such as ``3.0`` is accepted)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Integral, numbers.Real)):
        raise ShapeError(f"{name}: {_kind_of(value)} ({_show(value)}) is not a whole number")
    if isinstance(value, numbers.Integral):
        n = int(value)
    else:
        x = float(value)
        if not math.isfinite(x) or x != math.floor(x):
            raise ShapeError(f"{name}: {value!r} is not a whole number")
        n = int(x)
    if n < lo:
        raise LimitError(f"{name}: {n} is below {lo}; a whole number >= {lo} is required"
                         + (f" (and <= {hi})" if hi is not None else ""))
    if hi is not None and n > hi:
        raise LimitError(f"{name}: {n} is above {hi}; valid: {lo}..{hi}")
    return n


def choice(value, name: str, valid: Iterable[str], kind: str = "name") -> str:
    """``value`` if it is one of ``valid``; else :class:`~kinematics.errors.UnknownNameError`
    naming ``name`` with a "did you mean" suggestion and the valid names."""
    valid = list(valid)
    if not isinstance(value, str):
        listing = ", ".join(valid[:40]) + (", ..." if len(valid) > 40 else "")
        raise UnknownNameError(f"{name}: {_kind_of(value)} ({_show(value)}) is not a {kind} name; valid: {listing}")
    if value not in valid:
        raise unknown_name(kind, value, valid, where=name)
    return value


def finite_output(out, what: str):
    """Return ``out`` if every number in it is finite, else raise :class:`ShapeError`: the inputs
    were finite but too large (or too close) for float64 (a result never comes back as NaN/inf)."""
    arr = np.asarray(out)
    if arr.dtype.kind in "fc" and arr.size and not np.isfinite(arr).all():
        raise ShapeError(f"{what}: the result overflowed float64 (inputs too large in magnitude); "
                         "scale the inputs down")
    return out


class as_error:
    """Context manager re-raising a validator's error as another class of the family, for entry
    points whose documented error is more specific (``with as_error(SolverError): ...``); the
    message is kept."""

    def __init__(self, cls):
        self.cls = cls

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        from .errors import KinetoscopeError

        # an unknown name keeps its own class (callers catch UnknownNameError for suggestions)
        if (exc is not None and isinstance(exc, KinetoscopeError) and not isinstance(exc, self.cls)
                and not isinstance(exc, (UnknownNameError, MemoryBudgetError))):
            raise self.cls(str(exc)) from None
        return False


def frame_count(start: float, end: float, fps, what: str, bytes_per_frame: float = 128.0) -> int:
    """The number of frames ``start + i / fps`` up to ``end``, refused over the memory budget.

    Parameters
    ----------
    start, end : float
        Seconds, finite, ``end >= start``.
    fps : float
        Frames per second, finite and > 0.
    what : str
        The call, for the message.
    bytes_per_frame : float
        What one frame costs the caller (all its arrays), so that the budget sees the real size.

    Returns
    -------
    int
    """
    fps = positive(fps, "fps")
    start = number(start, "start")
    end = number(end, "end")
    if end < start:
        raise LimitError(f"{what}: end {end!r} is before start {start!r}; need start <= end")
    n = math.floor((end - start) * fps + 1e-9) + 1.0 if math.isfinite((end - start) * fps) else math.inf
    check_budget(n * float(bytes_per_frame), f"{what}: {n:.4g} frames at {fps:g} fps")
    return int(n)


_NUMBER_TEXT = None


def number_text(text, name: str) -> float:
    """A number written as text (a file, the command line): ASCII digits only, no control
    characters, finite. Python's ``float`` also reads ``"١٢"`` (Arabic-Indic digits), ``"1_0"`` and
    ``" 1\\n"``; a setting typed that way is a mistake, not a number."""
    global _NUMBER_TEXT
    import re

    if _NUMBER_TEXT is None:
        _NUMBER_TEXT = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)
    if isinstance(text, numbers.Real) and not isinstance(text, (bool, np.bool_)):
        return number(text, name)
    if not isinstance(text, str):
        raise ShapeError(f"{name}: {_kind_of(text)} ({_show(text)}) is not a number")
    if not _NUMBER_TEXT.fullmatch(text.strip(" ")):
        raise ShapeError(f"{name}: {text!r} is not a number (write it with ASCII digits, e.g. 0.5 or -1e-3)")
    return number(float(text), name)


def check_finite(values, field: str) -> np.ndarray:
    """Return ``values`` as a float64 array, raising :class:`ShapeError` if any entry is NaN or infinite.

    Parameters
    ----------
    values : array_like
        Numbers to check.
    field : str
        Name used in the message ("times", "key 3 value", ...).

    Strings, complex numbers, booleans, objects and ragged lists are refused too
    (:func:`kinematics.validate.finite_array`).
    """
    return finite_array(values, field)


def check_shape(values, trailing: tuple[int, ...], field: str) -> np.ndarray:
    """Return ``values`` as float64, raising :class:`ShapeError` unless its trailing shape matches.

    Parameters
    ----------
    values : array_like
        The array.
    trailing : tuple of int
        Required trailing dimensions, e.g. ``(4,)`` for quaternions or ``(4, 4)`` for transforms.
    field : str
        Name used in the message.
    """
    arr = real_array(values, field)
    n = len(trailing)
    if arr.ndim < n or tuple(arr.shape[arr.ndim - n:]) != tuple(trailing):
        want = "(..., " + ", ".join(str(t) for t in trailing) + ")"
        raise ShapeError(f"{field}: shape {arr.shape} is not {want}")
    return check_finite(arr, field)
