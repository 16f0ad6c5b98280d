"""The single-target prioritized step (``single._step_one`` / ``_bounded_one``) against the
batched null-space-basis step of :mod:`kinematics.ik.priority` / :mod:`kinematics.ik.limits`,
including a rank-deficient top level (two pinned feet give one)."""

import numpy as np
import pytest

from kinematics.ik import limits, priority, single


def _levels(rng, k, rows=(12, 6), rank_drop=False):
    levels = []
    for r in rows:
        J = rng.standard_normal((r, k))
        if rank_drop and not levels:
            J[-1] = J[0] + J[1]  # a redundant row, as two pinned feet give
        levels.append((J, rng.standard_normal(r)))
    return levels


def test_eye_cache_is_identity():
    np.testing.assert_array_equal(single._eye(5), np.eye(5))
    assert single._eye(5) is single._eye(5)


@pytest.mark.parametrize("seed", range(8))
def test_step_one_matches_basis_form(seed):
    """Row projection (single) and orthonormal null-space basis (priority) give the same step."""
    rng = np.random.default_rng(seed)
    k = 30
    levels = _levels(rng, k)
    lam2s = [1e-6, 0.05]
    free = np.ones(k, bool)
    free[rng.choice(k, 5, replace=False)] = False
    fixed = np.where(free, 0.0, 0.01 * rng.standard_normal(k))
    got = single._step_one(levels, lam2s, free, fixed)
    want = priority.basis_step([(J[None], e[None], None) for J, e in levels], free[None].astype(float),
                                     fixed[None], priority.OPERATORS["dls"],
                                     [np.array([l2]) for l2 in lam2s])[0]
    np.testing.assert_allclose(got, want, atol=1e-8)
    # locked DOFs keep their fixed step
    np.testing.assert_array_equal(got[~free], fixed[~free])


@pytest.mark.parametrize("seed", range(6))
def test_lower_level_leaves_top_level_untouched(seed):
    """Adding a second level (and a posture pull) does not change what the top level sees, even
    with a rank-deficient top level."""
    rng = np.random.default_rng(100 + seed)
    k = 25
    levels = _levels(rng, k, rank_drop=True)
    free = np.ones(k, bool)
    fixed = np.zeros(k)
    top = single._step_one(levels[:1], [1e-6], free, fixed)
    w = 1e-3
    post = (np.sqrt(w) * np.eye(k), np.sqrt(w) * rng.standard_normal(k))
    both = single._step_one(levels + [post], [1e-6, 0.05, 0.0], free, fixed, posture_last=True)
    J0 = levels[0][0]
    np.testing.assert_allclose(J0 @ both, J0 @ top, atol=1e-6)


@pytest.mark.parametrize("seed", range(6))
def test_bounded_one_respects_limits(seed):
    rng = np.random.default_rng(200 + seed)
    k = 20
    levels = _levels(rng, k, rows=(6, 3))
    q = rng.uniform(-0.5, 0.5, k)
    lo, hi = q - rng.uniform(0.0, 0.05, k), q + rng.uniform(0.0, 0.05, k)
    lo[:2] = q[:2]  # two DOFs on their lower limit
    dq, locked = single._bounded_one(levels, [1e-4, 1e-2], q, lo, hi)
    assert np.all(q + dq >= lo - 1e-12) and np.all(q + dq <= hi + 1e-12)
    on_bound = np.isclose(q + dq, lo, atol=1e-12) | np.isclose(q + dq, hi, atol=1e-12)
    assert np.all(on_bound[locked])
    # the batched active-set step solves the same bounded problem
    ref, _ = limits.bounded_step([(J[None], e[None], None) for J, e in levels], priority.OPERATORS["dls"],
                                 [np.array([1e-4]), np.array([1e-2])], q[None], lo, hi)
    assert np.all(q + ref[0] >= lo - 1e-12) and np.all(q + ref[0] <= hi + 1e-12)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("name", ["dls", "pinv", "transpose"])
def test_batched_projected_step_matches_basis_form(seed, name):
    """The batched step projects rows instead of forming null-space bases: the same step as the
    SVD basis form for several targets at once with locked DOFs (a rank-deficient top level is
    covered by the single-target tests above: both forms regularise it alike)."""
    rng = np.random.default_rng(300 + seed)
    F, k = 4, 24
    levels = [(rng.standard_normal((F, r, k)), rng.standard_normal((F, r)), None) for r in (12, 6)]
    free = np.ones((F, k))
    for f in range(F):
        free[f, rng.choice(k, 4, replace=False)] = 0.0
    fixed = np.where(free > 0, 0.0, 0.01 * rng.standard_normal((F, k)))
    lam2s = [np.full(F, 1e-6), np.full(F, 0.05)]
    op = priority.OPERATORS[name]
    got = priority.prioritized_step(levels, free, fixed, op, lam2s)
    want = priority.basis_step(levels, free, fixed, op, lam2s)
    np.testing.assert_allclose(got, want, atol=1e-7)
    # with a posture pull last: its least-squares step, projected onto the null space of the
    # levels above (over the free DOFs), computed here with numpy's pseudo-inverse
    w = 1e-3
    post = (np.sqrt(w) * np.broadcast_to(np.eye(k), (F, k, k)), np.sqrt(w) * rng.standard_normal((F, k)), None)
    base = priority.prioritized_step(levels, free, fixed, priority.OPERATORS["dls"], lam2s)
    got = priority.prioritized_step(levels + [post], free, fixed, priority.OPERATORS["dls"],
                                    lam2s + [np.zeros(F)], posture_last=True)
    for f in range(F):
        cols = free[f] > 0
        A = np.concatenate([J[f][:, cols] for J, _, _ in levels])
        N = np.eye(cols.sum()) - np.linalg.pinv(A) @ A
        y = post[1][f][cols] / np.sqrt(w) - base[f][cols]
        np.testing.assert_allclose(got[f][cols] - base[f][cols], N @ y, atol=1e-9)
        np.testing.assert_array_equal(got[f][~cols], fixed[f][~cols])


def test_batched_step_with_every_dof_locked_is_the_fixed_step():
    rng = np.random.default_rng(9)
    F, k = 3, 8
    levels = [(rng.standard_normal((F, r, k)), rng.standard_normal((F, r)), None) for r in (4, 2)]
    fixed = 0.01 * rng.standard_normal((F, k))
    got = priority.prioritized_step(levels, np.zeros((F, k)), fixed, priority.OPERATORS["dls"],
                                    [np.full(F, 1e-6), np.full(F, 1e-2)])
    np.testing.assert_array_equal(got, fixed)
