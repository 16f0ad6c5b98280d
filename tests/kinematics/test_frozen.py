"""Cached objects are read-only: what one caller edits cannot change what the next one gets."""

import copy
import pickle

import numpy as np
import pytest

from kinematics.frozen import FrozenDict, FrozenList, freeze


def test_freeze_refuses_every_mutation_and_reads_as_usual():
    t = freeze({"a": [1, {"b": np.zeros(3)}], "c": (np.ones(2), [3])})
    assert isinstance(t, dict) and isinstance(t["a"], list)   # reading code is unchanged
    assert t["a"][1]["b"].tolist() == [0, 0, 0] and t["c"][1] == [3]
    for mutate in (lambda: t.__setitem__("x", 1), lambda: t.pop("a"), lambda: t.update(x=1),
                   lambda: t.setdefault("x", 1), lambda: t.clear(), lambda: t.__delitem__("a"),
                   lambda: t["a"].append(1), lambda: t["a"].__setitem__(0, 2),
                   lambda: t["a"].extend([1]), lambda: t["a"].sort(), lambda: t["c"][1].pop(),
                   lambda: t["a"][1].__setitem__("b", 1)):
        with pytest.raises(TypeError, match="read-only"):
            mutate()
    with pytest.raises(ValueError, match="read-only"):
        t["a"][1]["b"][0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        t["c"][0] += 1.0


def test_copies_of_frozen_objects_are_plain_and_writable():
    t = freeze({"a": [1, 2], "n": np.arange(3.0)})
    for c in (copy.deepcopy(t), pickle.loads(pickle.dumps(t))):
        assert type(c) is dict and type(c["a"]) is list
        c["a"].append(3)
        c["n"][0] = 5.0
    assert t["a"] == [1, 2] and t["n"][0] == 0.0
    assert type(dict(t)) is dict and type(list(t["a"])) is list
    assert isinstance(t, FrozenDict) and isinstance(t["a"], FrozenList)
