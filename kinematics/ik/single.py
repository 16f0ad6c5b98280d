"""Single-target fast paths of the Jacobian solvers.

One target (``F = 1``) is the common interactive case ("put the hand on the cup") and there the
cost is numpy call overhead, not arithmetic. These functions run the same algorithm as the
batched loop in :mod:`.solvers` — Levenberg-Marquardt damped least squares with error clamping,
strict priority levels by null-space projection, joint limits by an active set —
on 2-D arrays with ``ndarray.dot``, select the free columns instead of masking them, project
each level off the rows of the levels above instead of forming null-space bases, warm-start
the active set from the previous iteration, and (``attempt_positions``) cut the common case of
position tasks on one level to the few numpy calls it needs. Everything constant over a solve
(task slots, targets, weights, tolerance keys, column masks, the posture Jacobian) is gathered
once (:func:`_lean_plan`), and bounds are applied with ``minimum`` / ``maximum`` and tested with
``count_nonzero``: at 3-51 columns numpy's per-call overhead, not arithmetic, is the cost.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg.lapack import dposv as _dposv

from .tasks import rotvec_from_matrix, rotvec_one

__all__ = ["attempt_one", "attempt_positions", "positions_residuals", "wish_checks", "wish_state",
           "lean_supported", "MAX_STEP"]

#: Trust region of one iteration: the largest change of any solved DOF (radians, or metres for
#: a translation). A damped step over several priority levels can still ask for a DOF to swing
#: from limit to limit (measured: 3-4 rad steps with pins + balance + reach + look), which
#: thrashes and ends far from easy targets; scaling the whole step (every level by the same
#: factor, so the priority structure and the limits still hold) keeps it a descent step.
MAX_STEP = 0.5


def _spd_solve(A, b):
    """Solve ``A x = b`` for a small symmetric positive definite A (a damped normal matrix) by
    Cholesky, straight through LAPACK ``dposv`` (a fifth of ``np.linalg.solve``'s call overhead
    on these 3-48 row systems); a matrix that is not numerically positive definite falls back
    to the LU solve."""
    _, x, info = _dposv(A, b)
    if info != 0:
        return np.linalg.solve(A, b)
    return x


#: Identities by size for the damped normal matrices: ``AAᵀ + λ²·I`` is one multiply-add,
#: cheaper than a copy plus a strided update of its diagonal (measured 0.9 against 1.4 µs).
_EYES: dict = {}


def _eye(n):
    """A cached n x n identity (read only by its callers)."""
    eye = _EYES.get(n)
    if eye is None:
        eye = _EYES[n] = np.eye(n)
    return eye


def _dls2(J, e, lam2):
    """Damped least squares on 2-D arrays (one target): ``Jᵀ(JJᵀ + λ²I)⁻¹e``."""
    r, k = J.shape
    if r <= k:
        A = J.dot(J.T)
        A.flat[:: r + 1] += lam2
        return J.T.dot(_spd_solve(A, e))
    A = J.T.dot(J)
    A.flat[:: k + 1] += lam2
    return _spd_solve(A, J.T.dot(e))


def _step_one(levels, lam2s, free, fixed, posture_last=False):
    """Prioritized DLS step for one target over the free DOFs (2-D, columns selected).

    Each level is solved with its rows projected off the row spaces of the levels above:
    ``Ã = A − Σ Aᵢᵀ-projections``, ``x = Ãᵀ(ÃÃᵀ + λ²I)⁻¹r``, so ``x`` lies in their null space
    and the levels above are untouched (to round-off). The projected rows of successive levels
    are mutually orthogonal, so each projection is one small ``r x r`` solve; no null-space
    basis (a complete QR of a k x k matrix per level) is formed — the same step as the basis
    form (``N Aᵀ(A N Aᵀ + λ²I)⁻¹r`` either way) with fewer and smaller LAPACK calls. A posture
    pull (``J = √w·I``) on the last level is its own least-squares step, projected the same way.
    """
    dq = fixed.copy()
    cols = np.nonzero(free)[0]
    if cols.size == 0:
        return dq
    every = cols.size == dq.size
    moved = bool(np.count_nonzero(fixed))  # dq is still zero until a level (or a locked DOF) moves it
    last = len(levels) - 1
    proj = []  # (Ã, G⁻¹Ã) of the levels above: y -> y − Ãᵀ(G⁻¹Ã y) projects y off their rows
    for li, (J, e) in enumerate(levels):
        if li == last and posture_last and proj:
            y = e / J[0, 0] - dq  # J = √w·I: the residual over √w, without a k x k product
            if not every:
                y = y[cols]
            for Ai, Mi in proj:
                y -= Ai.T.dot(Mi.dot(y))
            if every:
                dq += y
            else:
                dq[cols] += y
            break
        r = e - J.dot(dq) if moved else e
        A = J if every else J[:, cols]
        for Ai, Mi in proj:
            A = A - A.dot(Ai.T).dot(Mi)
        nr = A.shape[0]
        if nr <= A.shape[1]:
            AAt = A.dot(A.T)  # shared by the damped solve and the projection below
            x = A.T.dot(_spd_solve(AAt + lam2s[li] * _eye(nr), r))
        else:
            AAt = None
            x = _dls2(A, r, lam2s[li])
        if every:
            dq += x
        else:
            dq[cols] += x
        moved = True
        if li < last:
            G = A.dot(A.T) if AAt is None else AAt
            # a relative floor keeps a rank-deficient level solvable; its leak into the levels
            # above is below sqrt(1e-14) of the step (and the next iteration corrects it)
            G.ravel()[:: nr + 1] += 1e-14 * max(float(G.trace()), 1e-300)  # a view: G is contiguous
            proj.append((A, _spd_solve(G, A)))
    return dq


def _bounded_one(levels, lam2s, q, lo, hi, max_passes=2, posture_last=False, warm=None):
    """Active-set bounded step for one target (see :func:`.limits.bounded_step`).

    The initial locks are the DOFs on a limit that the top level's error gradient pushes
    outward, plus (``warm``) the DOFs locked in the previous iteration that still sit on their
    limit, which saves most re-solves. A warm lock whose DOF the remaining error's gradient pulls
    back inside is released for the next iteration (not re-solved now). Two passes settle
    almost every step (measured: same iterations and success as eight on the whole-body set);
    what still crosses after them is clipped and starts locked in the next iteration.
    """
    k = q.shape[0]
    los, his = lo - q, hi - q
    at_lo, at_hi = los > -1e-12, his < 1e-12
    J0, e0 = levels[0]
    g = J0.T.dot(e0)
    lock = (at_lo & (g < 0)) | (at_hi & (g > 0))
    warm_only = None
    if warm is not None:
        warm_only = warm & (at_lo | at_hi)
        warm_only &= ~lock
        lock |= warm_only
    free = ~lock
    fixed = np.zeros(k)
    dq = _step_one(levels, lam2s, free, fixed, posture_last)
    lo_t, hi_t = los - 1e-12, his + 1e-12
    for _ in range(max_passes):
        cross = dq < lo_t
        cross |= dq > hi_t
        cross &= free
        if not np.count_nonzero(cross):
            break
        # clip the crossing DOFs onto their bound: one where over whole vectors, no fancy indexing
        fixed = np.where(cross, np.minimum(np.maximum(dq, los), his), fixed)
        free ^= cross  # cross ⊆ free
        dq = _step_one(levels, lam2s, free, fixed, posture_last)
    locked = ~free
    if warm_only is not None and np.count_nonzero(warm_only):
        # release warm locks the remaining error pulls inward (the goal levels decide). They
        # are not re-solved now (a third solve per iteration, measured 23% of the whole-body
        # time for +0.2 iterations): they start free in the next iteration.
        goal = levels[:-1] if posture_last else levels
        gr = sum(J.T.dot(e - J.dot(dq)) for J, e in goal)
        release = warm_only & ((at_lo & (gr > 1e-12)) | (at_hi & (gr < -1e-12)))
        locked &= ~release
    return np.minimum(np.maximum(dq, los, out=dq), his, out=dq), locked  # np.clip, no wrapper


_LEAN_KINDS = {"position", "frame", "pin", "orientation", "posture"}


def lean_supported(tasks) -> bool:
    """Can :func:`_lean_evaluate` handle these tasks (one target, shared targets)?"""
    return all(t.kind in _LEAN_KINDS and t.batch == 1 for t in tasks)


def _joint_masks(model, joint):
    """Column masks (k, 1) of the solved DOFs that rotate / translate ``joint``, ``None`` for
    "every DOF rotates it" / "none translates it"; computed once per compiled model."""
    masks = model.__dict__.setdefault("_lean_masks", {})
    got = masks.get(joint)
    if got is None:
        rotm, trm, any_tr = model._masks[joint]
        got = masks[joint] = (None if bool(np.all(rotm == 1.0)) else rotm[0].copy(),
                              trm[0].copy() if any_tr else None)
    return got


def _lean_plan(prob):
    """Per-problem constants of :func:`_lean_evaluate`, gathered once per solve.

    One entry per level, a list of task tuples: for a posture ``(None, name, reference of the
    solved DOFs, clamp, √w·I)``; otherwise ``(name, weight, √w, goal, level factor, pos, ori,
    checks)`` with ``pos = (ext, point, target, clamp, rotation mask, translation mask,
    coefficient)`` and ``ori = (ext, target, local rotation, clamp, rotation mask,
    coefficient)`` (``None`` when absent; a mask is ``None`` when every DOF moves the joint) and
    ``checks`` the (residual key, tolerance) pairs.
    """
    plan = getattr(prob, "_lean", None)
    if plan is not None:
        return plan
    model = prob.model
    k = model.k
    # constant per compiled model (reused across solves): the column masks per joint and the
    # posture Jacobians √w·I (read only)
    eyes = model.__dict__.setdefault("_lean_eyes", {})

    def joint_masks(joint):
        return _joint_masks(model, joint)

    plan = []
    for lv, group in zip(prob.levels, prob.by_level):
        entries = []
        for t in group:
            sw = math.sqrt(t.weight)
            if t.kind == "posture":
                ref = t.reference[model.active]
                if t.dof_weights is not None:  # per-DOF weights: J = diag(√(w w_d)), rows scaled alike
                    s = np.sqrt(t.weight * t.dof_weights[model.active])
                    entries.append((None, t.name, ref, t.clamp, np.diag(s), s))
                    continue
                eye = eyes.get(sw)
                if eye is None:
                    eye = np.eye(k)
                    if t.weight != 1.0:
                        eye *= sw
                    eye.setflags(write=False)
                    eyes[sw] = eye
                entries.append((None, t.name, ref, t.clamp, eye, sw))
                continue
            kind = t.kind
            pos = t if kind == "position" else (None if kind == "orientation" else t.pos)
            ori = t if kind == "orientation" else (None if kind == "position" else t.ori)
            if kind == "pin" and not t.orient:
                ori = None
            rw = t.rotation_weight if (pos is not None and ori is not None) else 1.0
            pe = oe = None
            keys = []
            if pos is not None:
                rm, tm = joint_masks(pos.joint)
                pe = (model.ext(pos.joint), np.asarray(pos.point, float), np.asarray(pos.target, float).reshape(3),
                      pos.clamp, rm, tm, sw)
                keys.append("")
            if ori is not None:
                rm = joint_masks(ori.joint)[0]
                oe = (model.ext(ori.joint), np.asarray(ori.target, float).reshape(3, 3), ori.rot, ori.clamp, rm,
                      rw * sw)
                keys.append(".rotation" if pos is not None else "")
            tols = t.tolerances
            checks = [(t.name + sfx, tols.get(sfx, t.tolerance)) for sfx in keys]
            entries.append((t.name, t.weight, sw, bool(t.goal), 1e-8 ** lv, pe, oe, checks))
        plan.append(entries)
    prob._lean = plan
    return plan


def _lean_evaluate(prob, q):
    """Task rows of one target straight from :meth:`KinematicModel.fk_one` (2-D, no ModelState).

    Same rows, clamping, weights, tolerances and scores as ``_Problem.evaluate`` for Position,
    Frame, Pin, Orientation and Posture tasks (to round-off: the weights are folded into one
    coefficient per row block, and the rows of a level are concatenated in one call).

    Returns
    -------
    levels : list of (J (r, k), e (r,))
    err2 : list of float
    reached : bool
    score, progress : float
    resid : dict
        Residual per task name (and ``.rotation`` suffix), as ``IKResult.residuals``.
    """
    model = prob.model
    WR, WP, axes, pivots = model.fk_one(q)
    k = q.shape[0]
    reached, score, progress = True, 0.0, 0.0
    levels, err2, resid = [], [], {}
    mom = None  # v x p per DOF, shared by every point task of this evaluation
    for entries in _lean_plan(prob):
        Js, es, e2 = [], [], 0.0
        for entry in entries:
            if entry[0] is None:  # posture
                _, name, ref, clamp, eye, sw = entry
                e = ref - q
                n = math.sqrt(float(e.dot(e)))
                resid[name] = n
                if n > clamp:
                    e = e * (clamp / n)
                Js.append(eye)
                es.append(e * sw if isinstance(sw, np.ndarray) or sw != 1.0 else e)
                continue
            name, w, sw, goal, fl, pe, oe, checks = entry
            vals = []
            te2 = 0.0
            Ja = None
            if pe is not None:
                ext, p, tgt, clamp, rm, tm, c = pe
                x = WR[ext].dot(p)
                x += WP[ext]
                d = tgt - x
                n = math.sqrt(float(d.dot(d)))
                vals.append(n)
                if n > clamp:
                    d *= clamp / n
                # v x (x - p) = v x x - v x p per DOF: v x x is one (k, 3) x (3, 3) product
                if mom is None:
                    mom = (axes[:, :, None] * pivots[:, None, :]).reshape(k, 9).dot(_EPS)
                x0, x1, x2 = x.tolist()
                lin = axes.dot(np.array([[0.0, -x2, x1], [x2, 0.0, -x0], [-x1, x0, 0.0]]))
                lin -= mom
                if rm is not None:
                    lin *= rm
                    if oe is not None:
                        Ja = axes * rm
                elif oe is not None:
                    Ja = axes
                if tm is not None:
                    lin += axes * tm
                if c != 1.0:
                    lin *= c
                    d *= c
                Js.append(lin.T)
                es.append(d)
                te2 += float(d.dot(d))
            if oe is not None:
                ext, T, rot, clamp, rm, c = oe
                E = T.dot(WR[ext].dot(rot).T)
                wv = rotvec_one(E)
                if wv is None:
                    wv = rotvec_from_matrix(E[None])[0]
                n = math.sqrt(float(wv.dot(wv)))
                vals.append(n)
                if n > clamp:
                    wv = wv * (clamp / n)
                if Ja is None:
                    Ja = axes if rm is None else axes * rm
                if c != 1.0:
                    Ja = Ja * c
                    wv = wv * c
                Js.append(Ja.T)
                es.append(wv)
                te2 += float(wv.dot(wv))
            # damping sees wishes (goal=False) too, as _Problem.evaluate
            e2 += w * te2
            for (key, tol), v in zip(checks, vals):
                resid[key] = v
                if goal:
                    reached &= v <= tol
                    score += w * fl * v * v
                    progress += w * v * v
        levels.append((Js[0], es[0]) if len(Js) == 1 else (np.concatenate(Js, 0), np.concatenate(es)))
        err2.append(e2)
    return levels, err2, reached, score, progress, resid


def wish_checks(prob) -> list[tuple[str, float, float]]:
    """(residual key, tolerance, weight) of the wishes: tasks with ``goal=False`` other than the
    posture pull (a look-at), which do not decide ``reached``."""
    return [(t.name + sfx, tol, t.weight) for t in prob.tasks if not t.goal and t.kind != "posture"
            for sfx, tol in t.tolerances.items()]


def wish_state(wishes, resid, n=1) -> tuple[np.ndarray, np.ndarray]:
    """For n targets: (weighted sums of squared wish residuals (n,), every wish within its
    tolerance (n,)); ``resid`` maps residual keys to floats or (n,) arrays."""
    score, met = np.zeros(n), np.ones(n, dtype=bool)
    for key, tol, w in wishes:
        v = resid.get(key)
        if v is None:
            continue
        v = np.broadcast_to(np.asarray(v, dtype=float).reshape(-1), (n,))
        score += w * v * v
        met &= v <= tol
    return score, met


def attempt_one(prob, q, rows, iters, damping, mu):
    """:func:`_attempt` for one target with DLS: 2-D arrays and a column-selected active set.

    Once the goals are reached, iterations go on while a wish (a look-at) is unmet and still
    improving (its weighted squared residual falls by 1e-6 within three iterations), and the
    reached iterate best for the wishes is returned: a solve that starts with its goals reached
    (an analytic start, a hand already on its target) still turns the head.
    """
    model = prob.model
    q = q[0].copy()
    wishes = wish_checks(prob)
    wish_best, wish_q, wish_stall = np.inf, None, 0
    info = {
        "iterations": np.zeros(1, dtype=int),
        "reached": np.zeros(1, dtype=bool),
        "settled": np.zeros(1, dtype=bool),
        "singular": np.zeros(1, dtype=bool),
        "limited": np.zeros(1, dtype=bool),
        "score": np.full(1, np.inf),
        "history": [],
    }
    lam0 = damping * damping
    lo, hi = model.lower, model.upper
    kicked = False
    best, stall, best_q, best_score = np.inf, 0, q.copy(), np.inf
    warm = None
    lean = getattr(prob, "lean", False)
    for it in range(iters + 1):
        if lean:
            lv2, err2, ok, lex, sc, res = _lean_evaluate(prob, q)
            # the final residuals come with this evaluation (no extra batched evaluate)
            info["resid"] = (q.copy(), res, ok)
            lam2s = [lam0 + mu * e2 for e2 in err2]  # floats (0.0 for the posture level)
        else:
            _, levels, resid, reached, err2 = prob.evaluate(q[None], rows)
            lv2 = [(J[0], e[0]) for J, e, _ in levels]
            ok, lex, sc = bool(reached[0]), float(prob.score[0]), float(prob.progress[0])
            lam2s = [lam0 + mu * float(np.ravel(e2)[0]) if e2 is not None else lam0 for e2 in err2]
        info["score"][0] = lex
        info["reached"][0] = ok
        if ok:
            if not wishes:  # nothing left to improve once the goals hold
                break
            wsc, met = wish_state(wishes, res if lean else resid)
            wsc, met = float(wsc[0]), bool(met[0])
            if met:
                break
            if wsc < wish_best * (1 - 1e-6):
                wish_best, wish_q, wish_stall = wsc, q.copy(), 0
            else:
                wish_stall += 1
                if wish_stall >= 3:
                    break
        if it == iters:
            break
        dq, locked = _bounded_one(lv2, lam2s, q, lo, hi, posture_last=prob.posture_last, warm=warm)
        warm = locked
        step = float(np.maximum.reduce(np.abs(dq))) if dq.size else 0.0
        if step > MAX_STEP:  # trust region: see MAX_STEP
            dq *= MAX_STEP / step
            step = MAX_STEP
        if ok:  # goals held, iterating for the wishes: no goal-stall bookkeeping
            if step < 1e-9:
                break
            info["history"].append(step)
            info["iterations"][0] += 1
            q += dq
            continue
        if step < 1e-9 and not kicked and it == 0:  # singular start (straight chain pulled along itself)
            rng = np.random.default_rng(it)
            dq = np.clip(1e-2 * rng.standard_normal(dq.shape), lo - q, hi - q)
            kicked, step, stall = True, 1.0, 0
        # stalled (no progress in the score for a while): stop and let a restart try
        if sc < best * (1 - 1e-9):  # progress (plain sum) decides stalling ...
            best, stall = sc, 0
        else:
            stall += 1
        if lex < best_score:  # ... the priority-weighted score decides which iterate is best
            best_score, best_q = lex, q.copy()
        if step < 1e-9 or stall >= 8:
            if best_score < lex:
                q = best_q  # the nudge or a limit bounce made it worse: keep the best iterate
                info["score"][0] = best_score
            info["settled"][0] = True
            g = sum(J.T.dot(e) for J, e in lv2)
            gl = np.linalg.norm(np.where(locked, g, 0.0))
            info["limited"][0] = gl > 0.1 * max(np.linalg.norm(g), 1e-12) + 1e-9
            break
        info["history"].append(step)
        info["iterations"][0] += 1
        q += dq
    if wish_q is not None and (not info["reached"][0] or wish_state(wishes, res if lean else resid)[0][0] > wish_best):
        # the wishes' best iterate among those that held the goals (the final residuals are
        # evaluated again at the returned pose)
        q = wish_q
        info["reached"][0] = True
        info["settled"][0] = False
    elif not info["reached"][0] and best_score < lex * (1 - 1e-12):
        q = best_q  # an earlier iterate was better (a limit bounce): return that one
        info["score"][0] = best_score
    if not info["reached"][0] and not info["settled"][0]:
        J = lv2[-1][0]
        s = np.linalg.svd(J, compute_uv=False)
        info["singular"][0] = bool(s.size and s[-1] < 1e-3 * max(s[0], 1e-12))
    return q[None], info


def positions_residuals(prob, q):
    """Residuals and reached flag of position tasks at one pose (the lean path's final check)."""
    WR, WP, _, _ = prob.model.fk_one(q)
    resid, ok = {}, True
    for t in prob.tasks:
        e = prob.model.ext(t.joint)
        d = np.asarray(t.target, float).reshape(3) - (WR[e].dot(t.point) + WP[e])
        n = float(np.sqrt(d.dot(d)))
        resid[t.name] = np.array([n])
        ok &= n <= t.tolerance
    return resid, np.array([ok])


def _solve3(A, b, lam2=0.0):
    """Solve ``(A + lam2 I) x = b`` for a 3x3 symmetric positive definite system with scalar
    arithmetic (no LAPACK call; the damping goes on the diagonal as Python floats)."""
    a00, a01, a02, _, a11, a12, _, _, a22 = A.ravel().tolist()
    if lam2:
        a00 += lam2
        a11 += lam2
        a22 += lam2
        A = A + lam2 * _EYE3  # only read by the singular fallback below
    c00 = a11 * a22 - a12 * a12
    c01 = a02 * a12 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    det = a00 * c00 + a01 * c01 + a02 * c02
    if not abs(det) > 1e-300:
        return np.linalg.lstsq(A, b, rcond=None)[0]
    c11 = a00 * a22 - a02 * a02
    c12 = a01 * a02 - a00 * a12
    c22 = a00 * a11 - a01 * a01
    b0, b1, b2 = b.tolist()
    return np.array([c00 * b0 + c01 * b1 + c02 * b2, c01 * b0 + c11 * b1 + c12 * b2,
                     c02 * b0 + c12 * b1 + c22 * b2]) / det


def attempt_positions(prob, q, iters, damping, mu):
    """The lean loop: one target, position tasks on one level, DLS with the active set.

    Same algorithm as :func:`attempt_one` (adaptive damping, error clamping, bounded step,
    singular-start nudge, stall detection) with the per-iteration work cut to the few numpy
    calls it needs: task constants are gathered once per attempt, the Jacobian rows come from
    one Levi-Civita product (:data:`_EPS`), bounds are checked with ``count_nonzero`` and
    applied with ``minimum`` / ``maximum`` (ufuncs, no Python wrappers), and the counters are
    plain Python values until the end.

    It stays beside :func:`attempt_one` (which runs these problems too, to the same answers:
    ``tests/kinematics/test_ik_speed_paths.py``) because the measurement did not allow merging
    them (issue 21): on the 200 arm targets of ``bench/ik.py`` from the same analytic starts,
    ``attempt_one`` takes 1.02-1.03x this loop's CPU time (``general_loop_over_positions_loop``) and
    the whole ``ik.solve`` 1.04-1.12x in two interleaved runs at load 13 (``bench/RESULTS.md``).
    """
    model = prob.model
    fk = model.fk_one
    q = q[0].copy()
    k = q.shape[0]
    lo, hi = model.lower, model.upper
    items = []
    for t in prob.tasks:
        rm, tm = _joint_masks(model, t.joint)
        items.append((model.ext(t.joint), np.asarray(t.point, float), np.asarray(t.target, float).reshape(3),
                      math.sqrt(t.weight), t.weight, t.tolerance, t.clamp, rm, tm))
    one = len(items) == 1
    info = {
        "iterations": np.zeros(1, dtype=int), "reached": np.zeros(1, dtype=bool),
        "settled": np.zeros(1, dtype=bool), "singular": np.zeros(1, dtype=bool),
        "limited": np.zeros(1, dtype=bool), "score": np.full(1, np.inf), "history": [],
    }
    history = info["history"]
    n_iter = 0
    lam0 = damping * damping
    kicked = False
    best, stall, best_q = np.inf, 0, q.copy()
    J = None
    score = np.inf
    for it in range(iters + 1):
        WR, WP, axes, pivots = fk(q)
        Js, es, ns = [], [], []
        reached = True
        score = 0.0
        e2 = 0.0
        for ext, p, tgt, sw, w, tol, clamp, rm, tm in items:
            x = WR[ext].dot(p)
            x += WP[ext]
            err = tgt - x
            n2 = float(err.dot(err))
            n = math.sqrt(n2)
            ns.append(n)
            reached &= n <= tol
            score += w * n2
            if n > clamp:
                err *= clamp / n
                n2 = clamp * clamp
            # rows of v x (x - p) per DOF: (v_j r_k) contracted with the Levi-Civita symbol
            r = x - pivots
            lin = (axes[:, :, None] * r[:, None, :]).reshape(k, 9).dot(_EPS)
            if rm is not None:
                lin *= rm
            if tm is not None:
                lin += axes * tm
            Js.append(lin.T * sw if sw != 1.0 else lin.T)
            es.append(err * sw if sw != 1.0 else err)
            e2 += w * n2
        if reached or it == iters:
            info["resid"] = (q.copy(), {t.name: np.array([r]) for t, r in zip(prob.tasks, ns)}, reached)
            break
        if one:
            J, e = Js[0], es[0]
        else:
            J, e = np.concatenate(Js, 0), np.concatenate(es)
        lam2 = lam0 + mu * e2
        los, his = lo - q, hi - q
        at_lo, at_hi = los > -1e-12, his < 1e-12
        if np.count_nonzero(at_lo) or np.count_nonzero(at_hi):
            g = J.T.dot(e)
            free = ~((at_lo & (g < 0)) | (at_hi & (g > 0)))
            all_free = bool(free.all())
        else:
            g = None
            free = None  # every DOF free
            all_free = True
        fixed = None
        r3 = J.shape[0] == 3
        for _ in range(9):
            if fixed is None and all_free:  # nothing locked: no column selection
                A = J.dot(J.T)
                if r3:
                    dq = J.T.dot(_solve3(A, e, lam2))
                else:
                    A.flat[:: A.shape[0] + 1] += lam2
                    dq = J.T.dot(_spd_solve(A, e))
            else:
                if free is None:
                    free = np.ones(k, dtype=bool)
                cols = np.nonzero(free)[0]
                dq = np.zeros(k) if fixed is None else fixed.copy()
                if cols.size:
                    Jc = J[:, cols]
                    rhs = e if fixed is None else e - J.dot(fixed)
                    A = Jc.dot(Jc.T)
                    if r3:
                        y = _solve3(A, rhs, lam2)
                    else:
                        A.flat[:: A.shape[0] + 1] += lam2
                        y = _spd_solve(A, rhs)
                    dq[cols] += Jc.T.dot(y)
            # the bounded step, and whether any DOF crossed (it then differs from dq)
            dqc = np.minimum(np.maximum(dq, los), his)
            if not np.count_nonzero(dqc != dq):
                break
            cross = dqc != dq
            if free is None:
                free = np.ones(k, dtype=bool)
            cross &= free
            if not np.count_nonzero(cross):
                break
            if fixed is None:
                fixed = np.zeros(k)
            fixed[cross] = dqc[cross]
            free &= ~cross
            all_free = False
        dq = dqc  # np.clip(dq, los, his), without its wrapper
        step = float(np.maximum.reduce(np.abs(dq))) if k else 0.0
        if step > MAX_STEP:  # trust region: see MAX_STEP
            dq *= MAX_STEP / step
            step = MAX_STEP
        if step < 1e-9 and not kicked and it == 0:  # singular start
            rng = np.random.default_rng(it)
            dq = np.clip(1e-2 * rng.standard_normal(dq.shape), los, his)
            kicked, step, stall = True, 1.0, 0
        if score < best * (1 - 1e-9):
            best, stall, best_q = score, 0, q.copy()
        else:
            stall += 1
        if step < 1e-9 or stall >= 8:
            if stall >= 8 and best < score:
                q = best_q  # the nudge or a limit bounce made it worse: keep the best iterate
                score = best
            info["settled"][0] = True
            if g is None:
                g = J.T.dot(e)
            gl = 0.0 if free is None else np.linalg.norm(np.where(~free, g, 0.0))
            info["limited"][0] = gl > 0.1 * max(np.linalg.norm(g), 1e-12) + 1e-9
            break
        history.append(step)
        n_iter += 1
        q += dq
    info["score"][0] = score
    info["reached"][0] = reached
    info["iterations"][0] = n_iter
    if not reached and not info["settled"][0] and J is not None:
        s = np.linalg.svd(J, compute_uv=False)
        info["singular"][0] = bool(s.size and s[-1] < 1e-3 * max(s[0], 1e-12))
    return q[None], info


#: Levi-Civita symbol as a (9, 3) matrix: ``(a[:, :, None] * b[:, None, :]).reshape(-1, 9) @ _EPS``
#: is the row-wise cross product ``a x b`` (one product instead of four fancy-indexed copies).
_EPS = np.zeros((9, 3))
_EPS[5, 0], _EPS[7, 0] = 1.0, -1.0  # x = a_y b_z - a_z b_y
_EPS[6, 1], _EPS[2, 1] = 1.0, -1.0  # y = a_z b_x - a_x b_z
_EPS[1, 2], _EPS[3, 2] = 1.0, -1.0  # z = a_x b_y - a_y b_x


_EYE3 = np.eye(3)
