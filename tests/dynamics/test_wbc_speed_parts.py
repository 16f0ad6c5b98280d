"""The whole-body controller's cheaper per-step pieces against MuJoCo's own functions."""

import mujoco
import numpy as np
import pytest

from dynamics.wbc import qp
from dynamics.wbc.controller import momentum_rows


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_momentum_rows_match_mujoco(fm, seed):
    # a random posture and velocity of the free-root figure: H and Jcom as mj_angmomMat and
    # mj_jacSubtreeCom compute them (an independent route: per-body Jacobians)
    m = fm.model
    d = mujoco.MjData(m)
    rng = np.random.default_rng(seed)
    d.qpos[:] = m.qpos0
    d.qpos[:3] = rng.normal(size=3)
    q = rng.normal(size=4)
    d.qpos[3:7] = q / np.linalg.norm(q)
    d.qvel[:] = rng.normal(size=m.nv)
    mujoco.mj_integratePos(m, d.qpos, d.qvel, 0.3)  # every joint away from its zero
    mujoco.mj_step1(m, d)
    H_ref = np.zeros((3, m.nv)); J_ref = np.zeros((3, m.nv))
    mujoco.mj_angmomMat(m, d, H_ref, 1)
    mujoco.mj_jacSubtreeCom(m, d, J_ref, 1)
    H, Jcom = momentum_rows(m, d)
    assert np.abs(H_ref).max() > 1.0
    np.testing.assert_allclose(H, H_ref, atol=1e-12 * np.abs(H_ref).max())
    np.testing.assert_allclose(Jcom, J_ref, atol=1e-12)


def test_direct_quadprog_matches_qpsolvers():
    # the controller's condensed QP shape: pyramids and f_z >= 0 on 8 points, no equalities;
    # and a problem with equalities (the whole problem's path)
    import qpsolvers
    rng = np.random.default_rng(3)
    nf = 24
    G, lb = qp._cone_rows(0, nf, 0, 0.7)
    B = rng.normal(size=(nf, nf))
    P = B @ B.T + np.eye(nf)
    g = rng.normal(size=nf) * 10
    g[2::3] += 50.0  # pushes some normal forces onto their bound
    h = np.zeros(len(G))
    x = qp._quadprog(P, g, G, h, None, None, lb)
    ref = qpsolvers.solve_qp(P, g, np.array(G), h, None, None, np.array(lb), solver="daqp")
    np.testing.assert_allclose(x, ref, atol=1e-8)
    assert (x[2::3] >= -1e-12).all() and (x[2::3] < 1e-9).any()
    A = rng.normal(size=(2, nf)); b = rng.normal(size=2)
    x = qp._quadprog(P, g, np.array(G), h, A, b, lb)
    ref = qpsolvers.solve_qp(P, g, np.array(G), h, A, b, np.array(lb), solver="daqp")
    np.testing.assert_allclose(x, ref, atol=1e-8)
    # infeasible: None, not an exception
    assert qp._quadprog(P, g, np.array(G), h, np.eye(nf)[2:3], np.array([-1.0]), lb) is None


@pytest.mark.parametrize("solver", ["daqp", "proxqp"])
def test_condensed_backends_take_the_cached_rows(solver):
    # the condensed QP hands the cached (read-only) pyramid rows to the backend: every backend
    # must accept them (daqp refused read-only buffers) and reach quadprog's solution
    import qpsolvers
    if solver not in qpsolvers.available_solvers:
        pytest.skip(f"{solver} not installed")
    rng = np.random.default_rng(4)
    nf = 12
    G, lb = qp._cone_rows(0, nf, 0, 0.7)
    B = rng.normal(size=(nf, nf))
    P = B @ B.T + np.eye(nf)
    g = rng.normal(size=nf)
    x = qp._backend(solver, P, g, G, np.zeros(len(G)), None, None, lb, None)
    ref = qp._quadprog(P, g, G, np.zeros(len(G)), None, None, lb)
    np.testing.assert_allclose(x, ref, atol=1e-5)
