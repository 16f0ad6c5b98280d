"""The passive figure falls like a body: impacts within 1 cm of the floor at every step, joint
groups within their anatomical range, collapsing at the knees and hips."""

import numpy as np
import pytest

from dynamics.ground import lowest_points
from dynamics.groups import JOINT_GROUPS, group_angles, group_excess
from dynamics.simulate import passive


@pytest.mark.parametrize("drop", [0.0, 1.0])
def test_ragdoll_impacts_within_1cm_and_groups_within_range(figure, fm, drop):
    res = passive(fm, figure.pose("relaxed_stand"), duration=1.6, drop_height=drop)
    P = res.poses  # every simulation step
    assert lowest_points(figure, P).min() >= -0.01
    assert max(group_excess(figure.skeleton, P).values()) <= 5.0
    sk = figure.skeleton
    # it collapsed: pelvis near the floor, knees and hips bent (not folded at the hips with straight legs)
    assert res.qpos[-1, 2] < 0.3
    knee = np.degrees(P[-1, [sk.dof_index("left_knee.flexion"), sk.dof_index("right_knee.flexion")]])
    assert (knee > 45).all()
    assert (np.degrees(group_angles(sk, P[-1])["left hip flexion"]) > 30).all()


def test_group_excess_counts_the_sum(figure):
    sk = figure.skeleton
    p = np.array(sk.defaults, float)
    for i in range(1, 6):
        p[sk.dof_index(f"vertebra_{i}.flexion")] = np.radians(18.0)  # 90 deg in total
    assert group_excess(sk, p)["trunk flexion"] == pytest.approx(90.0 - JOINT_GROUPS["trunk flexion"][2])
    assert group_excess(sk, sk.defaults)["trunk flexion"] == 0.0
