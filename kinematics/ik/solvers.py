"""``solve``: the IK entry point, and the iterative Jacobian solvers behind it.

The Jacobian solvers (``"dls"`` — the default —, ``"sdls"``, ``"pinv"``, ``"transpose"``) share
one loop, batched over independent targets: evaluate the compiled model once per iteration, stack
the tasks level by level, take one bounded prioritized step (:mod:`.limits`), drop the targets that
are done (one target takes the leaner path of :mod:`.single`). Targets that end unreached are
restarted from library poses whose effector lies nearest the target, then from random in-limit
poses, and the best attempt is kept. ``"ccd"``, ``"fabrik"`` and ``"two_bone"`` dispatch to their
own modules.

Damping of ``"dls"`` adapts to the error (Sugihara's Levenberg-Marquardt rule,
``λ² = μ|e|² + λ₀²``): large steps far away are damped, and near the target it becomes
Gauss-Newton with quadratic convergence. Together with error clamping this settles on unreachable
targets without oscillating.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import validate
from ..errors import SolverError, unknown_name
from . import analytic, ccd, fabrik
from .checks import check_arguments, into_limits
from .iterate import DEFAULT_ITERATIONS, Problem, attempt
from .limits import STRATEGY, random_in_limits
from .priority import OPERATORS
from .problem import prepare
from .reach_bound import beyond_reach
from .result import IKResult
from .seed import analytic_start, analytic_start_many
from .single import positions_residuals

__all__ = ["solve", "METHODS", "JACOBIAN_METHODS", "METHOD_OPTIONS", "DEFAULT_METHOD", "STARTS", "prepare"]

JACOBIAN_METHODS = ("dls", "sdls", "pinv", "transpose")
METHODS = JACOBIAN_METHODS + ("ccd", "fabrik", "two_bone")
DEFAULT_METHOD = "dls"

#: The options of :func:`solve` each method uses (beyond ``skeleton``, ``tasks``, ``pose`` and
#: ``method``); any other option given is refused by name rather than silently ignored. Only
#: ``"dls"`` damps (``damping``, ``mu``): the other Jacobian operators take no damping.
_JACOBIAN_OPTIONS = frozenset({"dofs", "max_iterations", "restarts", "seed", "collision", "start",
                               "tolerance"})
METHOD_OPTIONS = {
    "dls": _JACOBIAN_OPTIONS | {"damping", "mu"},
    "sdls": _JACOBIAN_OPTIONS,
    "pinv": _JACOBIAN_OPTIONS,
    "transpose": _JACOBIAN_OPTIONS,
    "ccd": frozenset({"dofs", "max_iterations", "tolerance"}),
    "fabrik": frozenset({"dofs", "max_iterations", "tolerance", "cone", "cones", "base"}),
    "two_bone": frozenset({"root", "mid", "pole", "swivel", "softness", "tolerance"}),
}


def solve(skeleton, tasks, pose=None, method: str = DEFAULT_METHOD, dofs=None,
          max_iterations: int | None = None, restarts: int | None = None, seed: int | None = None,
          damping: float | None = None, collision=None, start: str | None = None,
          **options) -> IKResult:
    """Solve inverse kinematics for one target set or many independent ones.

    Parameters
    ----------
    skeleton : kinematics.skeleton.Skeleton
    tasks : Task or sequence of Task
        Position, Orientation, Frame, Aim, Pin, CenterOfMass, Posture. Targets of shape (F, ...)
        make a batched solve of F independent problems (vectorised over targets).
    pose : ndarray, shape (D,) or (F, D), optional
        Start pose (and the values of DOFs not solved); default ``skeleton.defaults``.
    method : str
        ``"dls"`` (default: damped least squares with adaptive damping and error clamping),
        ``"sdls"`` (Buss & Kim selective damping), ``"pinv"``, ``"transpose"``, ``"ccd"``,
        ``"fabrik"``, ``"two_bone"`` (analytic, see :func:`kinematics.ik.analytic.two_bone`).
    dofs : sequence of str or int, optional
        DOFs to solve for; default every DOF on the tasks' chains up to the root (not
        ``"two_bone"``).
    max_iterations : int, optional
        Per attempt; a per-method default otherwise (not ``"two_bone"``: it is closed-form).
    restarts : int, optional
        Extra attempts from random in-limit poses for targets left unreached (Jacobian methods;
        default 4).
    seed : int, optional
        Seed of the restart poses (same seed, same result; Jacobian methods; default 0).
    damping : float, optional
        λ₀, the damping floor of ``"dls"`` (metres; default 1e-3).
    collision : kinematics.ik.collision.CollisionModel, optional
        Body primitives and obstacles to keep apart (adds top-priority inequality rows; Jacobian
        methods).
    start : {"analytic", "pose"}, optional
        Where a Jacobian solve starts iterating. ``"analytic"`` (default): from
        ``pose`` with each limb that carries a position goal or a frame goal's position part (a
        ball root and a hinge middle joint, like shoulder-elbow or thigh-knee, with nothing
        else on it) first placed by
        :func:`kinematics.ik.analytic.two_bone`; the iterations then only polish
        (:mod:`kinematics.ik.seed`; vectorised over the targets of a batched solve that shares
        one start pose). ``"pose"``: from ``pose`` exactly. Batched solves with a start pose per
        target, and targets already within tolerance, start from ``pose``; with ``collision``,
        so does every target whose placed limb would cut into an obstacle or the body (the
        one-sided pushes could not bring it back around).
        ``IKResult.start`` says which start was used (``"analytic"`` when any target had it).
        Jacobian methods only.
    **options
        Method-specific: ``mu`` (dls error damping factor), ``cones`` / ``cone`` / ``base``
        (fabrik), ``root`` / ``mid`` / ``pole`` / ``swivel`` / ``softness`` (two_bone),
        ``tolerance`` override for all tasks.

    An option the chosen method does not use (:data:`METHOD_OPTIONS`) is refused by name: a CCD
    solve given ``collision=`` or ``restarts=`` would otherwise ignore it silently.

    Returns
    -------
    IKResult

    Raises
    ------
    SolverError
        Unknown method (the message lists the valid ones), no tasks, options the method does
        not use (named, with the ones it does).
    """
    if not isinstance(method, str) or method not in METHODS:
        raise unknown_name("IK method", method, METHODS, where="solve")
    named = {"dofs": dofs, "max_iterations": max_iterations, "restarts": restarts, "seed": seed,
             "damping": damping, "collision": collision, "start": start}
    given = {k for k, v in named.items() if v is not None} | set(options)
    unused = given - METHOD_OPTIONS[method]
    if unused:
        known = set().union(*METHOD_OPTIONS.values())
        what = "unknown option(s)" if unused - known else "option(s) it does not use:"
        raise SolverError(f"solve: method {method!r} got {what} {', '.join(sorted(unused))}; "
                          f"it takes: {', '.join(sorted(METHOD_OPTIONS[method]))}")
    with validate.as_error(SolverError):
        check_arguments(skeleton, pose, dofs, max_iterations, 4 if restarts is None else restarts,
                        seed, 1e-3 if damping is None else damping, options)
    if method in ("ccd", "fabrik", "two_bone"):
        solvers: dict[str, Callable] = {"ccd": ccd.solve_ccd, "fabrik": fabrik.solve_fabrik,
                                        "two_bone": analytic.solve_two_bone}
        fn = solvers[method]
        passed = {k: v for k, v in named.items() if v is not None}
        return into_limits(skeleton, fn(skeleton, tasks, pose=pose, **passed, **options))
    restarts = 4 if restarts is None else restarts
    seed = 0 if seed is None else seed
    damping = 1e-3 if damping is None else damping
    start = "analytic" if start is None else start
    extra = collision.joints if collision is not None else ()
    tasks, pose0, F, model = prepare(skeleton, tasks, pose, dofs, extra)
    tol_override = options.pop("tolerance", None)
    if tol_override is not None:
        for t in tasks:
            t.tolerance = float(tol_override)
    mu = float(options.pop("mu", 0.5))
    if start not in STARTS:
        raise unknown_name("IK start", start, STARTS, where="solve")
    iters = int(max_iterations or DEFAULT_ITERATIONS[method])
    return into_limits(skeleton, _jacobian_solve(model, tasks, pose0, F, method, iters, int(restarts), seed,
                                                 float(damping), mu, collision, start=start, skeleton=skeleton))


#: Starts of a Jacobian solve (see :func:`solve`).
STARTS = ("analytic", "pose")


def _jacobian_solve(model, tasks, pose0, F, method, iters, restarts, seed, damping, mu, collision,
                    start="pose", skeleton=None):
    prob = Problem(model, tasks, F, collision)
    prob.need_blocks = method == "sdls"
    op = OPERATORS[method]
    k = model.k
    q0 = model.q_from_pose(pose0)
    if q0.shape[0] != F:
        q0 = np.broadcast_to(q0, (F, k)).copy()
    q0 = np.minimum(np.maximum(q0, model.lower), model.upper)
    rows_all = np.arange(F)
    q_start, used = q0, "pose"
    if start == "analytic" and skeleton is not None:
        if F == 1:
            qa, seeded = analytic_start(skeleton, tasks, model, q0[0])
            qa = qa[None]
        else:
            qa, seeded = analytic_start_many(skeleton, tasks, model, q0)
        if seeded and collision is not None:
            # a placed limb may pass through an obstacle, where the one-sided pushes cannot get it
            # back around: keep it only for the targets where nothing penetrates
            st = model.evaluate(qa, rows_all if prob.batched_base else None)
            keep = np.any(qa != q0, axis=1) & (collision.penetration(model, st) <= 0.0)
            qa = np.where(keep[:, None], qa, q0)
            seeded = int(keep.sum())
        if seeded:
            q_start, used = qa, "analytic"
    q, info = attempt(prob, op, method, q_start, rows_all, iters, damping, mu, record=F == 1)
    iterations = info["iterations"]
    restarts_used = np.zeros(F, dtype=int)
    rng = ranked = pinned = None
    for r in range(0 if info["reached"].all() else restarts):  # (no set-up when every target is reached)
        todo = np.nonzero(~info["reached"])[0]
        if todo.size == 0:
            break
        if rng is None:  # set up only when some target needs a restart
            rng = np.random.default_rng(seed)
            pinned = np.zeros(k, dtype=bool)
            for t in tasks:
                if t.kind == "pin":
                    rotm, trm, _ = model._masks[t.joints[0]]
                    pinned |= (rotm[0, :, 0] + trm[0, :, 0]) > 0
        if r < _SEED_RESTARTS:
            if ranked is None:
                ranked = _rank_seeds(model, tasks, F, q0)
            start = _seed_library(model)[ranked[todo, r]]
            trans = model.active_is_trans
            start[:, trans] = q0[todo][:, trans]  # a restart does not teleport the root
        else:
            start = random_in_limits(rng, model.lower, model.upper, todo.size, model.active_is_trans, q0[todo])
        if pinned.any():  # DOFs that move a pinned point restart where they were
            start[:, pinned] = q0[todo][:, pinned]
        q2, info2 = attempt(prob, op, method, start, rows_all[todo], iters, damping, mu, record=F == 1)
        restarts_used[todo] += 1
        iterations[todo] += info2["iterations"]
        better = info2["reached"] | (info2["score"] < info["score"][todo] - 1e-15)
        sel = todo[better]
        q[sel] = q2[better]
        for key in ("reached", "score", "settled", "singular", "limited"):
            info[key][sel] = info2[key][better]
        if F == 1 and better[0]:
            info["history"] = info2["history"]
            info["resid"] = info2.get("resid")
    # Final evaluation: residuals at the returned poses, and why the others stopped.
    last = info.get("resid")
    if (prob.positions_only or prob.lean) and last is not None and not np.count_nonzero(last[0] != q[0]):
        # one target: plain floats (or (1,) arrays) straight from the last lean evaluation
        resid, reached = {n: np.reshape(v, 1) for n, v in last[1].items()}, np.array([last[2]])
    elif prob.positions_only:
        resid, reached = positions_residuals(prob, q[0])
    else:
        st, _levels, resid, reached, _ = prob.evaluate(q, rows_all)
    single = F == 1 and pose0.shape[0] == 1 and all(t.batch == 1 for t in tasks)
    # a target beyond the chain's reach (bone lengths from a fixed or pinned point) is
    # unreachable whatever the solver stopped on
    beyond = (beyond_reach(skeleton, tasks, pose0, model.active) > 0.0
              if skeleton is not None and not np.all(reached) else np.zeros(F, dtype=bool))
    if single:  # one target: plain Python, no object arrays
        ok = bool(reached[0])
        if ok:
            why1 = ""
        elif beyond[0]:
            why1 = "unreachable"
        elif collision is not None and resid["penetration"][0] > collision.tolerance:
            why1 = "collision"
        elif info["limited"][0]:
            why1 = "limits"
        elif not info["settled"][0]:
            why1 = "singular" if info["singular"][0] else "iterations"
        else:
            why1 = "unreachable"
        pose = model.base[0].copy()
        pose[model.active] = q[0]
        return IKResult(
            pose=pose, residuals={n: float(v[0]) for n, v in resid.items()},
            iterations=int(iterations[0]), reached=ok, why=why1,
            method=method, limits=STRATEGY, restarts_used=int(restarts_used[0]),
            step_norms=np.asarray(info["history"]),
            penetration=float(resid["penetration"][0]) if "penetration" in resid else 0.0,
            dofs=model.dof_names, start=used)
    why = np.where(reached, "", "unreachable").astype(object)
    nr = ~reached
    why[nr & info["limited"]] = "limits"
    why[nr & ~info["settled"] & info["singular"]] = "singular"
    why[nr & ~info["settled"] & ~info["singular"] & ~info["limited"]] = "iterations"
    if collision is not None:
        pen = resid["penetration"]
        why[nr & (pen > collision.tolerance)] = "collision"
    why[nr & beyond] = "unreachable"
    pose = model.pose_from_q(q)
    return IKResult(pose=pose, residuals=resid, iterations=iterations, reached=reached,
                    why=why.astype(str), method=method, limits=STRATEGY, restarts_used=restarts_used,
                    penetration=resid.get("penetration", np.zeros(F)), dofs=model.dof_names, start=used)


_SEED_RESTARTS = 2
_N_SEEDS = 256


def _seed_library(model) -> np.ndarray:
    """In-limit poses of the solved DOFs (n, k), drawn once per model with a fixed seed."""
    lib = getattr(model, "_seed_q", None)
    if lib is None:
        rng = np.random.default_rng(12345)
        lib = random_in_limits(rng, model.lower, model.upper, _N_SEEDS, model.active_is_trans,
                               np.zeros(model.k))
        model._seed_q = lib
    return lib.copy()


def _rank_seeds(model, tasks, F, q0) -> np.ndarray:
    """Seed indices (F, _SEED_RESTARTS) whose effector points lie nearest each target.

    A restart from the library pose whose hand is already near the target starts in the right
    basin (above the head, behind the back) instead of at the singular, limit-bound rest pose.
    """
    lib = _seed_library(model)
    cost = np.zeros((F, len(lib)))
    for t in tasks:
        pos = t if t.kind == "position" else getattr(t, "pos", None)
        if pos is None or not t.goal:
            continue
        key = (pos.joint, tuple(np.round(pos.point, 12)))
        pts = model._seed_points.get(key)
        if pts is None:
            st = model.evaluate(lib) if model.base.shape[0] == 1 else _eval_on_first(model, lib)
            pts = model.point_jacobian(st, pos.joint, pos.point)[0]
            model._seed_points[key] = pts
        tgt = np.broadcast_to(pos.target, (F, 3))
        cost += t.weight * np.sum((tgt[:, None, :] - pts[None]) ** 2, -1)
    n = min(_SEED_RESTARTS, len(lib))
    return np.argsort(cost, axis=1)[:, :n]


def _eval_on_first(model, lib):
    """Evaluate library poses on the first base pose of a batched model."""
    rows = np.zeros(len(lib), dtype=int)
    return model.evaluate(lib, rows=rows)
