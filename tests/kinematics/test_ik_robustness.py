"""Regression tests for the IK robustness reports of the application developer.

a. three or more priority levels (pins > hand > posture, and pins + balance > hand > look >
   posture) must keep the pins;
b. batched solves with a different start pose per row must agree with the single solves;
c. easy reaches must end reached (< 1 mm), not "limits" at a fraction of a millimetre.
"""

import numpy as np
import pytest

from figures import human, reach
from kinematics import ik
from kinematics.ik.single import MAX_STEP


@pytest.fixture(scope="module")
def fig():
    return human.build()


def _feet(fig):
    return [fig.effectors["left_foot"], fig.effectors["right_foot"]]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_three_levels_keep_the_pins(fig, seed):
    sk = fig.skeleton
    p0 = sk.defaults
    feet = _feet(fig)
    f0 = sk.site_positions(p0, feet)
    h0 = sk.site_positions(p0, ["right_hand"])[0]
    rng = np.random.default_rng(seed)
    for _ in range(4):
        t = h0 + rng.uniform(-0.6, 0.6, 3)
        tasks = [ik.Pin(site=feet[0], level=0), ik.Pin(site=feet[1], level=0),
                 ik.Position(t, site="right_hand", level=1, name="hand"),
                 ik.Posture(p0, weight=0.02, level=2)]
        r = ik.solve(sk, tasks, pose=p0)
        drift = np.abs(sk.site_positions(r.pose, feet) - f0).max()
        assert drift <= 1e-4, (t, drift)
        assert np.all(np.isfinite(r.pose))


def test_four_levels_with_balance_and_look_reach_an_easy_target(fig):
    # used to thrash with limit-to-limit steps (3-4 rad) and stop 0.1-470 mm away, why="limits"
    sk = fig.skeleton
    feet = _feet(fig)
    f0 = sk.site_positions(sk.defaults, feet)
    r = reach.reach(fig, "right_hand", [0.45, -0.1, 0.9], look=True, balance=True, restarts=0)
    assert r.reached, (r.why, r.residuals["right_hand"])
    assert r.residuals["right_hand"] < 1e-3
    assert np.abs(sk.site_positions(r.pose, feet) - f0).max() <= 1e-4
    # the trust region bounds every step
    assert np.all(np.asarray(r.step_norms) <= MAX_STEP + 1e-12)


def test_batched_rows_with_their_own_start_poses_match_single_solves(fig):
    sk = fig.skeleton
    arm = [d for d in sk.dofs if d.split(".")[0] in fig.chains["right_arm"]]
    idx = sk.dof_indices(arm)
    rng = np.random.default_rng(11)
    n = 12
    P = np.tile(sk.defaults, (n, 1))
    P[:, idx] = sk.lower[idx] + (sk.upper[idx] - sk.lower[idx]) * rng.random((n, len(idx)))
    T = sk.site_positions(P, ["right_hand"])[:, 0]
    S = np.tile(sk.defaults, (n, 1))  # every row starts from its own in-limit arm pose
    S[:, idx] = sk.lower[idx] + (sk.upper[idx] - sk.lower[idx]) * rng.random((n, len(idx)))
    rb = ik.solve(sk, ik.Position(T, site="right_hand", name="h", tolerance=1e-3), pose=S, dofs=arm)
    assert np.all(np.isfinite(rb.pose))
    err = np.linalg.norm(sk.site_positions(rb.pose, ["right_hand"])[:, 0] - T, axis=1)
    singles = [ik.solve(sk, ik.Position(T[i], site="right_hand", name="h", tolerance=1e-3),
                        pose=S[i], dofs=arm) for i in range(n)]
    assert rb.reached.tolist() == [s.reached for s in singles]
    assert np.all(err[rb.reached] <= 1e-3)
    assert rb.reached.mean() >= 0.9
    # whole body, pins per row captured from each row's own start
    feet = _feet(fig)
    sp = sk.dof_indices([d for d in sk.dofs if d.split(".")[0] in fig.chains["spine"]])
    S2 = np.tile(sk.defaults, (n, 1))
    S2[:, sp] = 0.3 * (sk.lower[sp] + (sk.upper[sp] - sk.lower[sp]) * rng.random((n, len(sp))))
    tasks = [ik.Pin(site=feet[0], level=0), ik.Pin(site=feet[1], level=0),
             ik.Position(T, site="right_hand", level=1, name="h", tolerance=1e-3),
             ik.Posture(sk.defaults, weight=0.02, level=2)]
    r = ik.solve(sk, tasks, pose=S2)
    drift = np.abs(sk.site_positions(r.pose, feet) - sk.site_positions(S2, feet)).max()
    assert drift <= 1e-4
    assert r.reached.mean() >= 0.9


def test_easy_reaches_are_reached(fig):
    bad = []
    for x in (0.3, 0.45):
        for y in (-0.35, -0.1):
            for z in (0.9, 1.25):
                for kw in ({}, {"look": True}, {"look": True, "balance": True}):
                    r = reach.reach(fig, "right_hand", [x, y, z], **kw)
                    if not (r.reached and r.residuals["right_hand"] < 1e-3):
                        bad.append(((x, y, z), kw, r.why, r.residuals["right_hand"]))
    assert not bad, bad


def test_batched_four_level_reaches_agree_and_keep_the_feet(fig):
    # before the damping / clamping / trust-region fixes: row 1 ended 383 mm away ("limits")
    # in the batched call, and single solves of rows 0-1 stopped 0.13 mm / 333 mm away
    sk = fig.skeleton
    feet = _feet(fig)
    f0 = sk.site_positions(sk.defaults, feet)
    T = np.array([[0.45, -0.1, 0.9], [0.3, -0.1, 0.9], [0.3, -0.35, 1.25], [0.45, -0.35, 0.9]])
    r = reach.reach(fig, "right_hand", T, look=True, balance=True)
    assert r.reached.all(), (r.why, r.residuals["right_hand"])
    assert np.all(r.residuals["right_hand"] < 1e-3)
    assert np.abs(sk.site_positions(r.pose, feet) - f0).max() <= 1e-4
    for t in T[:2]:
        s = reach.reach(fig, "right_hand", t, look=True, balance=True)
        assert s.reached and s.residuals["right_hand"] < 1e-3
