"""The application's cached figure: each caller gets its own copy."""

import numpy as np

from kinetoscope.bodies import build_figure


def test_editing_one_figure_does_not_change_later_ones():
    a = build_figure()
    a.effectors["right_hand"] = "left_heel"
    a.chains["right_arm"].append("head")
    a.skeleton.defaults[0] = 99.0
    b = build_figure()
    assert b.effectors["right_hand"] != "left_heel"
    assert "head" not in b.chains["right_arm"]
    assert b.skeleton.defaults[0] != 99.0
    np.testing.assert_array_equal(b.skeleton.fk(b.skeleton.defaults)[:, 3, 3], 1.0)
