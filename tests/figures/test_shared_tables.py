"""The figure's cached data tables are read-only (one caller cannot change them for everyone)."""

import pytest

from figures import human, poses
from figures.anthropometry import tables


def test_cached_tables_refuse_writes():
    rom = tables()["rom"]
    with pytest.raises(TypeError, match="read-only"):
        rom["pelvis"] = {}
    joints = tables()["joints"]["joints"]
    with pytest.raises(TypeError, match="read-only"):
        joints.append({"name": "tail"})
    with pytest.raises(TypeError, match="read-only"):
        joints[0]["dofs"][0]["axis"] = [9, 9, 9]
    assert len(human.build().skeleton.joints) == 26


def test_a_pose_read_is_the_callers_own():
    doc = poses.read("wave")
    doc["angles"]["right_elbow.flexion"] = 0.0   # the caller's copy
    assert poses.read("wave")["angles"]["right_elbow.flexion"] != 0.0
