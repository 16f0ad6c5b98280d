"""Every figure builder hands each caller its own figure (issue 21: "nothing shared is writable").

``human.build(sex=...)`` (the MakeHuman body) is built once per parameter set and cached; a
caller that edited the figure it got (its effectors, chains, segments) changed the figure every
later caller got, as ``parts.build_figure().effectors`` once did.
"""

import numpy as np
import pytest

from figures import human


@pytest.mark.parametrize("kwargs", [{}, {"sex": "male"}, {"hands": True}])
def test_editing_one_figure_does_not_change_later_ones(kwargs):
    a = human.build(**kwargs)
    seg = next(iter(a.segments))
    mass = a.segments[seg].mass
    a.effectors["right_hand"] = "left_heel"
    a.chains["right_arm"].append("head")
    a.segments[seg].mass = 1e6
    a.table_numbers["pelvis"] = -7
    b = human.build(**kwargs)
    assert b is not a
    assert b.effectors["right_hand"] != "left_heel"
    assert "head" not in b.chains["right_arm"]
    assert b.segments[seg].mass == mass
    assert b.table_numbers.get("pelvis") != -7
    # the skeleton's arrays are read-only for everyone, so they may be shared
    with pytest.raises(ValueError):
        b.skeleton.defaults[0] = 1.0
    np.testing.assert_array_equal(b.skeleton.fk(b.skeleton.defaults)[:, 3, 3], 1.0)


def test_the_makehuman_copy_is_the_same_body():
    a, b = human.build(sex="male"), human.build(sex="male")
    np.testing.assert_array_equal(a.surface.vertices, b.surface.vertices)
    assert a.skeleton.dofs == b.skeleton.dofs
    np.testing.assert_array_equal(a.skeleton.fk(a.skeleton.defaults), b.skeleton.fk(b.skeleton.defaults))
