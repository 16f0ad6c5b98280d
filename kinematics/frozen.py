"""Read-only views of cached objects, so that what one caller gets cannot change what the next gets.

Functions that build something once and hand the same object to every caller (``lru_cache`` over
a data table, the default face) return it through :func:`freeze`: numpy arrays become read-only,
dicts and lists become :class:`FrozenDict` / :class:`FrozenList` (still ``dict`` / ``list``, so
reading code is unchanged, but every mutating method raises), and the attributes of dataclass
instances are frozen the same way. A caller that wants to edit takes a copy: ``dict(d)``,
``list(l)``, ``a.copy()``, or ``copy.deepcopy(x)`` (a deep copy of a frozen container is a plain,
writable one).

>>> from kinematics.frozen import freeze
>>> t = freeze({"a": [1, 2]})
>>> t["a"].append(3)
Traceback (most recent call last):
...
TypeError: this list is shared through a cache and read-only; copy it (list(x)) to edit
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["freeze", "freeze_attributes", "FrozenDict", "FrozenList"]


def _refuse_dict(self, *args, **kwargs):
    raise TypeError("this dict is shared through a cache and read-only; copy it (dict(x)) to edit")


def _refuse_list(self, *args, **kwargs):
    raise TypeError("this list is shared through a cache and read-only; copy it (list(x)) to edit")


class FrozenDict(dict):
    """A ``dict`` whose mutating methods raise :class:`TypeError` (hashable it is not)."""

    __slots__ = ()
    __setitem__ = __delitem__ = __ior__ = _refuse_dict
    clear = pop = popitem = setdefault = update = _refuse_dict

    def __reduce__(self):
        # copies (copy.copy, copy.deepcopy, pickle) are plain, writable dicts
        return (dict, (dict(self),))


class FrozenList(list):
    """A ``list`` whose mutating methods raise :class:`TypeError`."""

    __slots__ = ()
    __setitem__ = __delitem__ = __iadd__ = __imul__ = _refuse_list
    append = extend = insert = pop = remove = clear = sort = reverse = _refuse_list

    def __reduce__(self):
        return (list, (list(self),))


def freeze(obj, _seen: set | None = None):
    """``obj`` made read-only all the way down; returns the frozen object.

    Arrays are frozen in place (``writeable = False``); dicts, lists and sets are replaced by
    :class:`FrozenDict`, :class:`FrozenList` and ``frozenset``; tuples are rebuilt only if an
    element was replaced; dataclass instances are frozen in place (:func:`freeze_attributes`).
    Anything else (numbers, strings, slices, functions, foreign objects) is returned as is.
    """
    seen = set() if _seen is None else _seen
    if id(obj) in seen:
        return obj
    if isinstance(obj, np.ndarray):
        obj.flags.writeable = False
        return obj
    if isinstance(obj, (FrozenDict, FrozenList)):
        return obj
    if isinstance(obj, dict):
        seen.add(id(obj))
        return FrozenDict({k: freeze(v, seen) for k, v in obj.items()})
    if isinstance(obj, list):
        seen.add(id(obj))
        return FrozenList(freeze(v, seen) for v in obj)
    if isinstance(obj, (set, frozenset)):
        return frozenset(obj)
    if isinstance(obj, tuple):
        seen.add(id(obj))
        items = [freeze(v, seen) for v in obj]
        if all(a is b for a, b in zip(items, obj)):
            return obj
        return type(obj)(*items) if hasattr(obj, "_fields") else type(obj)(items)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return freeze_attributes(obj, seen)
    return obj


def freeze_attributes(obj, _seen: set | None = None):
    """Freeze every attribute of ``obj`` in place (see :func:`freeze`) and return ``obj``.

    For objects built once and shared (a cached model): their arrays and containers become
    read-only. Rebinding an attribute is still possible; changing shared data is not.
    """
    seen = set() if _seen is None else _seen
    seen.add(id(obj))
    for name, value in list(vars(obj).items()):
        frozen = freeze(value, seen)
        if frozen is not value:
            object.__setattr__(obj, name, frozen)
    return obj
