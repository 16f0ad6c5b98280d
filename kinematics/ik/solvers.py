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

import weakref

import numpy as np

from .. import validate
from ..errors import SolverError, check_finite, unknown_name
from .checks import check_arguments, into_limits
from .limits import STRATEGY, bounded_step, random_in_limits
from .model import KinematicModel
from .priority import OPERATORS
from .result import IKResult
from .seed import analytic_start, analytic_start_many
from .single import (MAX_STEP, _attempt_one, _attempt_positions, _positions_residuals, _wish_checks,
                     _wish_state, lean_supported)
from .tasks import Task

__all__ = ["solve", "METHODS", "DEFAULT_METHOD", "prepare"]

JACOBIAN_METHODS = ("dls", "sdls", "pinv", "transpose")
METHODS = JACOBIAN_METHODS + ("ccd", "fabrik", "two_bone")
DEFAULT_METHOD = "dls"

#: Default iterations per attempt, per method.
_DEFAULT_ITERS = {"dls": 60, "sdls": 200, "pinv": 60, "transpose": 400}


def _resolve_dofs(skeleton, dofs, joints) -> np.ndarray:
    if dofs is None:
        parents = np.asarray(skeleton.parents)
        anc = set()
        for j in joints:
            j = int(j)
            while j >= 0 and j not in anc:
                anc.add(j)
                j = int(parents[j])
        dj = np.asarray(skeleton.dof_joint)
        return np.array([d for d in range(len(skeleton.dofs)) if int(dj[d]) in anc], dtype=int)
    try:
        key = tuple(dofs)
        hash(key)
    except TypeError:
        key = None
    cache = _dof_lists(skeleton)
    if key is not None and key in cache:
        return cache[key]
    index = _dof_index(skeleton)
    out = []
    for d in dofs:
        if isinstance(d, (int, np.integer)):
            if not 0 <= int(d) < len(skeleton.dofs):
                raise SolverError(f"dofs: index {d} out of range 0..{len(skeleton.dofs) - 1}")
            out.append(int(d))
        else:
            i = index.get(d)
            if i is None:
                raise unknown_name("DOF", d, skeleton.dofs, where="dofs")
            out.append(i)
    arr = np.array(out, dtype=int)
    arr.setflags(write=False)  # shared by every solve that names the same DOFs
    if key is not None:
        if len(cache) > 64:
            cache.clear()
        cache[key] = arr
    return arr


_DOF_LISTS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _dof_lists(skeleton) -> dict:
    """Resolved ``dofs=`` name lists, remembered per skeleton (a reach resolves the same list
    every call)."""
    try:
        return _DOF_LISTS.setdefault(skeleton, {})
    except TypeError:
        return {}


_DOF_INDEX: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _dof_index(skeleton) -> dict:
    """DOF name -> index, built once per skeleton."""
    try:
        idx = _DOF_INDEX.get(skeleton)
        if idx is None:
            idx = _DOF_INDEX[skeleton] = {n: i for i, n in enumerate(skeleton.dofs)}
        return idx
    except TypeError:  # not weak-referenceable
        return {n: i for i, n in enumerate(skeleton.dofs)}


def prepare(skeleton, tasks, pose=None, dofs=None, extra_joints=()):
    """Validate and bind tasks, pick the solved DOFs, compile the model.

    Returns
    -------
    tasks : list of Task
    pose0 : ndarray, shape (Fb, D)
    F : int
        Number of independent targets.
    model : KinematicModel
    """
    if isinstance(tasks, Task):
        tasks = [tasks]
    tasks = list(tasks)
    if not tasks:
        raise SolverError("solve: no tasks given; pass Position/Orientation/Aim/Pin/... tasks")
    for i, t in enumerate(tasks):
        if not isinstance(t, Task):
            raise SolverError(f"tasks[{i}]: {t!r} is not a kinematics.ik task")
    D = len(skeleton.dofs)
    if pose is None:  # the skeleton's defaults are finite by construction
        pose0 = np.asarray(skeleton.defaults, dtype=float)
    else:
        pose0 = check_finite(pose, "pose")
    if pose0.shape[-1:] != (D,) or pose0.ndim > 2:
        raise SolverError(f"pose: shape {pose0.shape} is not ({D},) or (F, {D})")
    pose0 = np.atleast_2d(pose0)
    for t in tasks:
        t.bind(skeleton, pose0)
    names = [t.name for t in tasks]
    seen = {}
    for t in tasks:  # unique residual keys
        n = t.name
        if names.count(n) > 1:
            seen[n] = seen.get(n, 0) + 1
            t.name = f"{n}#{seen[n]}"
    batches = {t.batch for t in tasks} | {pose0.shape[0]}
    batches.discard(1)
    if len(batches) > 1:
        raise SolverError(f"solve: targets and pose disagree on the number of targets: {sorted(batches)}")
    F = batches.pop() if batches else 1
    joints = sorted({j for t in tasks for j in t.joints} | set(int(j) for j in extra_joints))
    active = _resolve_dofs(skeleton, dofs, joints)
    if active.size == 0:
        raise SolverError("solve: no DOF moves any task's joint; pass dofs=")
    model = _model(skeleton, joints, active, pose0)
    return tasks, pose0, F, model


_MODELS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _model(skeleton, joints, active, pose0) -> KinematicModel:
    """A compiled model, reused across solves with the same joints and DOFs (set-up is the
    expensive part of a small solve)."""
    try:
        cache = _MODELS.setdefault(skeleton, {})
    except TypeError:  # not weak-referenceable: no cache
        return KinematicModel(skeleton, joints, active, pose0)
    key = (tuple(joints), np.asarray(active, dtype=np.int64).tobytes())
    model = cache.get(key)
    if model is None:
        if len(cache) > 32:
            cache.clear()
        model = cache[key] = KinematicModel(skeleton, joints, active, pose0)
    else:
        model.set_base(pose0)
    return model


def solve(skeleton, tasks, pose=None, method: str = DEFAULT_METHOD, dofs=None,
          max_iterations: int | None = None, restarts: int = 4, seed: int = 0,
          damping: float = 1e-3, collision=None, start: str = "analytic", **options) -> IKResult:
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
        DOFs to solve for; default every DOF on the tasks' chains up to the root.
    max_iterations : int, optional
        Per attempt; a per-method default otherwise.
    restarts : int
        Extra attempts from random in-limit poses for targets left unreached (Jacobian methods).
    seed : int
        Seed of the restart poses (same seed, same result).
    damping : float
        λ₀, the damping floor of ``"dls"`` (metres).
    collision : kinematics.ik.collision.CollisionModel, optional
        Body primitives and obstacles to keep apart (adds top-priority inequality rows).
    start : {"analytic", "pose"}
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
    **options
        Method-specific: ``mu`` (dls error damping factor), ``cones`` / ``cone`` (fabrik),
        ``pole`` / ``swivel`` / ``softness`` (two_bone), ``tolerance`` override for all tasks.

    Returns
    -------
    IKResult

    Raises
    ------
    SolverError
        Unknown method (the message lists the valid ones), no tasks, bad options.
    """
    if not isinstance(method, str) or method not in METHODS:
        raise unknown_name("IK method", method, METHODS, where="solve")
    with validate.as_error(SolverError):
        check_arguments(skeleton, pose, dofs, max_iterations, restarts, seed, damping, options)
    if method in ("ccd", "fabrik", "two_bone"):
        from . import analytic, ccd, fabrik

        fn = {"ccd": ccd.solve_ccd, "fabrik": fabrik.solve_fabrik, "two_bone": analytic.solve_two_bone}[method]
        return into_limits(skeleton, fn(skeleton, tasks, pose=pose, dofs=dofs, max_iterations=max_iterations,
                                        **options))
    extra = collision.joints if collision is not None else ()
    tasks, pose0, F, model = prepare(skeleton, tasks, pose, dofs, extra)
    tol_override = options.pop("tolerance", None)
    if tol_override is not None:
        for t in tasks:
            t.tolerance = float(tol_override)
    mu = float(options.pop("mu", 0.5))
    if options:
        raise SolverError(f"solve: unknown option(s) {sorted(options)} for method {method!r}")
    if start not in STARTS:
        raise unknown_name("IK start", start, STARTS, where="solve")
    iters = int(max_iterations or _DEFAULT_ITERS[method])
    return into_limits(skeleton, _jacobian_solve(model, tasks, pose0, F, method, iters, int(restarts), seed,
                                                 float(damping), mu, collision, start=start, skeleton=skeleton))


#: Iterations without progress after which a target of a batched solve counts as settled (a
#: target left unreached then gets its restarts). Before it, the batched loop stopped a target
#: only on a zero step, so every unreachable one ran all its iterations: the README's 720-target
#: workspace map took 22-26 s; this rule alone brought it to 10 s with the same reachable set
#: (8 lost 2 of the 720).
STALL_ITERATIONS = 12

#: Starts of a Jacobian solve (see :func:`solve`).
STARTS = ("analytic", "pose")


class _Problem:
    """Tasks grouped by level, and the bookkeeping to evaluate them on a subset of targets."""

    def __init__(self, model, tasks, F, collision):
        self.model = model
        self.tasks = tasks
        self.F = F
        self.collision = collision
        self.levels = sorted({t.level for t in tasks})
        self.by_level = [[t for t in tasks if t.level == lv] for lv in self.levels]
        self.batched_base = model.base.shape[0] > 1
        self.need_blocks = False
        # the common reach case (points to positions, one level, one target) has a lean loop
        last = self.by_level[-1] if self.by_level else []
        # a uniform posture pull alone on the last level is its own projected least-squares step;
        # per-DOF weights make it an ordinary (weighted) level
        self.posture_last = (len(self.by_level) > 1 and len(last) == 1 and last[0].kind == "posture"
                             and last[0].dof_weights is None)
        self.lean = collision is None and F == 1 and lean_supported(tasks)
        self.positions_only = (F == 1 and len(self.levels) == 1 and collision is None
                               and all(type(t).__name__ == "Position" for t in tasks))

    def evaluate(self, q, rows):
        """Levels, residual dict and reached flags at q (n, k) for target rows (n,)."""
        st = self.model.evaluate(q, rows if self.batched_base else None)
        sel = rows if self.F > 1 else None
        levels = []
        resid = {}
        reached = np.ones(len(q), dtype=bool)
        err2 = []
        score = np.zeros(len(q))
        progress = np.zeros(len(q))
        if self.collision is not None:
            ec, Jc, pen = self.collision.rows(self.model, st)
            if ec is not None:
                levels.append((Jc, ec, None))
                err2.append(None)
            resid["penetration"] = pen
            reached &= pen <= self.collision.tolerance
            score = score + 1e3 * pen * pen
        n = len(q)
        for lv, group in zip(self.levels, self.by_level):
            es, Js = [], []
            e2 = 0.0
            for t in group:
                e, J, res = t.evaluate(self.model, st, sel)
                if e.shape[0] != n:
                    e = np.broadcast_to(e, (n, e.shape[-1]))
                if J.shape[0] != n:
                    J = np.broadcast_to(J, (n,) + J.shape[1:])
                if t.weight != 1.0:
                    w = np.sqrt(t.weight)
                    e, J = e * w, J * w
                es.append(e)
                Js.append(J)
                if t.kind != "posture":
                    # adaptive damping sees every task's error, wishes (goal=False) too: an
                    # undamped look-at otherwise swings the neck from limit to limit
                    e2 = e2 + t.weight * np.einsum("fr,fr->f", e, e)
                if t.goal:
                    tols = t.tolerances
                    for suffix, v in res.items():
                        resid[t.name + suffix] = v
                        reached &= v <= tols.get(suffix, t.tolerance)
                        # lexicographic-ish: a higher level's error outweighs a lower one's
                        score = score + t.weight * 1e-8 ** lv * v * v
                        progress = progress + t.weight * v * v
                else:
                    for suffix, v in res.items():
                        resid[t.name + suffix] = v
            if len(es) == 1:
                Jl, el = Js[0], es[0]
            else:
                Jl, el = np.concatenate(Js, -2), np.concatenate(es, -1)
            blocks = None
            if self.need_blocks:  # SDLS: effector blocks of up to 3 rows per task
                blocks, r0 = [], 0
                for e in es:
                    nr = e.shape[-1]
                    blocks += [np.arange(r0 + i, r0 + min(i + 3, nr)) for i in range(0, nr, 3)]
                    r0 += nr
            levels.append((Jl, el, blocks))
            err2.append(e2)
        self.score = score
        self.progress = progress  # plain sum of squares: what stall detection watches
        return st, levels, resid, reached, err2


def _jacobian_solve(model, tasks, pose0, F, method, iters, restarts, seed, damping, mu, collision,
                    start="pose", skeleton=None):
    prob = _Problem(model, tasks, F, collision)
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
    q, info = _attempt(prob, op, method, q_start, rows_all, iters, damping, mu, record=F == 1)
    iterations = info["iterations"]
    restarts_used = np.zeros(F, dtype=int)
    rng = ranked = pinned = None
    for r in range(restarts):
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
        q2, info2 = _attempt(prob, op, method, start, rows_all[todo], iters, damping, mu, record=F == 1)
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
        resid, reached = _positions_residuals(prob, q[0])
    else:
        st, levels, resid, reached, _ = prob.evaluate(q, rows_all)
    single = F == 1 and pose0.shape[0] == 1 and all(t.batch == 1 for t in tasks)
    if single:  # one target: plain Python, no object arrays
        ok = bool(reached[0])
        if ok:
            why1 = ""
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


def _attempt(prob, op, method, q, rows, iters, damping, mu, record=False):
    """Iterate from q (n, k) for target rows (n,); returns final q and per-target info."""
    if len(q) == 1 and method == "dls" and prob.collision is None:
        if prob.positions_only:
            return _attempt_positions(prob, q, iters, damping, mu)
        return _attempt_one(prob, q, rows, iters, damping, mu)
    model = prob.model
    n = len(q)
    q = q.copy()
    info = {
        "iterations": np.zeros(n, dtype=int),
        "reached": np.zeros(n, dtype=bool),
        "settled": np.zeros(n, dtype=bool),
        "singular": np.zeros(n, dtype=bool),
        "limited": np.zeros(n, dtype=bool),
        "score": np.full(n, np.inf),
        "history": [],
    }
    act = np.arange(n)
    kicked = np.zeros(n, dtype=bool)
    # stall detection per target (the single-target loop has its own): a target whose plain
    # error sum has not improved (by 1e-9 relative) for STALL_ITERATIONS iterations has settled
    best_progress = np.full(n, np.inf)
    stall = np.zeros(n, dtype=int)
    # wishes (a look-at) keep a reached target iterating while they improve, as in the
    # single-target loop; the reached iterate best for the wishes is returned
    wishes = _wish_checks(prob)
    wish_best, last_wish = np.full(n, np.inf), np.full(n, np.inf)
    wish_q, has_wish_q, wish_stall = np.empty_like(q), np.zeros(n, dtype=bool), np.zeros(n, dtype=int)
    keep = np.zeros(n, dtype=bool)
    lam0 = damping * damping
    lo, hi = model.lower, model.upper
    for it in range(iters + 1):
        st, levels, resid, reached, err2 = prob.evaluate(q[act], rows[act])
        info["score"][act] = prob.score
        info["reached"][act] = reached
        progress = np.broadcast_to(np.asarray(prob.progress, dtype=float), (len(act),))
        improved = progress < best_progress[act] * (1 - 1e-9)
        best_progress[act] = np.where(improved, progress, best_progress[act])
        stall[act] = np.where(improved, 0, stall[act] + 1)
        if wishes:
            wsc, met = _wish_state(wishes, resid, len(act))
            last_wish[act] = wsc
            phase = reached & ~met
            better = phase & (wsc < wish_best[act] * (1 - 1e-6))
            rows_b = act[better]
            wish_best[rows_b], wish_q[rows_b], has_wish_q[rows_b] = wsc[better], q[rows_b], True
            wish_stall[act] = np.where(better, 0, np.where(phase, wish_stall[act] + 1, wish_stall[act]))
            keep = phase & (wish_stall[act] < 3)
        else:
            keep = np.zeros(len(act), dtype=bool)
        if it == iters:
            break
        if method == "dls":
            lam2s = [lam0 + mu * (e if e is not None else 0.0) * np.ones(len(act)) for e in err2]
        else:
            lam2s = [np.full(len(act), lam0) for _ in levels]
        dq, locked = bounded_step(levels, op, lam2s, q[act], lo, hi, posture_last=prob.posture_last)
        step = np.max(np.abs(dq), axis=1) if dq.shape[1] else np.zeros(len(act))
        big = step > MAX_STEP
        if big.any():  # trust region (see single.MAX_STEP): scale the whole step of those rows
            dq[big] *= (MAX_STEP / step[big])[:, None]
            step = np.minimum(step, MAX_STEP)
        settled = step < 1e-9
        # A zero step far from the goal at a singular pose (a straight chain pulled along its
        # axis) is not a minimum: nudge such targets once, off the singularity.
        kick = settled & ~reached & ~kicked[act] & (it == 0)
        settled = settled | (stall[act] >= STALL_ITERATIONS)
        if kick.any():
            rng = np.random.default_rng(it)
            dq[kick] = np.clip(1e-2 * rng.standard_normal((int(kick.sum()), dq.shape[1])),
                               lo - q[act[kick]], hi - q[act[kick]])
            kicked[act[kick]] = True
            settled = settled & ~kick
        stop = (reached & ~keep) | settled
        go = ~stop
        if record and len(act) and go[0]:
            info["history"].append(float(step[0]))
        info["iterations"][act[go]] += 1
        info["settled"][act] = settled & ~reached
        if np.any(settled & ~reached):
            s_idx = np.nonzero(settled & ~reached)[0]
            info["limited"][act[s_idx]] = _blocked(levels, locked, s_idx)
        q[act[go]] += dq[go]
        act = act[go]
        if act.size == 0:
            break
    if act.size:  # ran out of iterations: singular or still going?
        st, levels, *_ = prob.evaluate(q[act], rows[act])
        J = levels[-1][0]
        s = np.linalg.svd(J, compute_uv=False)
        info["singular"][act] = s[:, -1] < 1e-3 * np.maximum(s[:, 0], 1e-12) if s.shape[1] else False
        lam2s = [np.full(len(act), lam0) for _ in levels]
        _, locked = bounded_step(levels, op, lam2s, q[act], lo, hi, posture_last=prob.posture_last)
        info["limited"][act] = _blocked(levels, locked, np.arange(len(act)))
    if wishes:
        back = has_wish_q & (~info["reached"] | (last_wish > wish_best))
        q[back] = wish_q[back]
        info["reached"][back] = True
        info["settled"][back] = False
        info["singular"][back] = info["limited"][back] = False
    return q, info



def _blocked(levels, locked, idx):
    """Do DOFs held at a limit carry a real share of the error gradient?"""
    g = 0.0
    for J, e, _ in levels:
        g = g + np.einsum("frk,fr->fk", J[idx], e[idx])
    gl = np.linalg.norm(np.where(locked[idx], g, 0.0), axis=1)
    return gl > 0.1 * np.maximum(np.linalg.norm(g, axis=1), 1e-12) + 1e-9
