"""Radians in every Python function: the figure's pose helpers read and write radians, degrees
only with ``degrees=True`` (scipy's convention)."""

import numpy as np
import pytest

from figures import human, poses

FIG = human.build()
SK = FIG.skeleton


def test_figure_pose_reads_radians_like_the_skeleton():
    values = {"left_elbow.flexion": 1.2, "pelvis.tx": 0.3}
    q = FIG.pose(values)
    np.testing.assert_array_equal(q, SK.pose(values))
    assert q[SK.dof_index("left_elbow.flexion")] == 1.2
    assert q[SK.dof_index("pelvis.tx")] == 0.3


def test_degrees_only_when_asked():
    q = FIG.pose({"left_elbow.flexion": 90, "pelvis.tx": 0.3}, degrees=True)
    assert q[SK.dof_index("left_elbow.flexion")] == pytest.approx(np.pi / 2)
    assert q[SK.dof_index("pelvis.tx")] == 0.3   # translations stay metres


def test_pose_module_reads_and_writes_radians():
    q = poses.set_dofs(FIG, SK.defaults, {"left_elbow.flexion": 0.5})
    assert q[SK.dof_index("left_elbow.flexion")] == 0.5
    assert poses.to_dict(SK, q, changed_only=True) == {"left_elbow.flexion": 0.5}
    np.testing.assert_array_equal(poses.from_dict(SK, {"left_elbow.flexion": 0.5}), q)
    d = poses.to_dict(SK, q, changed_only=True, degrees=True)
    assert d["left_elbow.flexion"] == pytest.approx(np.degrees(0.5))
    np.testing.assert_allclose(poses.set_dofs(SK, SK.defaults, d, degrees=True), q)
