"""The Jacobian iteration shared by :func:`kinematics.ik.solve` and :func:`kinematics.ik.track`.

:class:`Problem` groups the bound tasks by priority level and evaluates them (stacked residuals
and Jacobians, residuals per task, reached flags) on any subset of targets; :func:`attempt`
iterates bounded prioritized steps from start poses until each target is reached, settles or runs
out of iterations (one DLS target takes the leaner loops of :mod:`.single`).
"""

from __future__ import annotations

import numpy as np

from .limits import bounded_step
from .single import (
    MAX_STEP,
    attempt_one,
    attempt_positions,
    lean_supported,
    wish_checks,
    wish_state,
)

__all__ = ["Problem", "attempt", "attempt_batched", "DEFAULT_ITERATIONS", "STALL_ITERATIONS"]

#: Default iterations per attempt, per method.
DEFAULT_ITERATIONS = {"dls": 60, "sdls": 200, "pinv": 60, "transpose": 400}

#: Iterations without progress after which a target of a batched solve counts as settled (a
#: target left unreached then gets its restarts). Before it, the batched loop stopped a target
#: only on a zero step, so every unreachable one ran all its iterations: the README's 720-target
#: workspace map took 22-26 s; this rule alone brought it to 10 s with the same reachable set
#: (8 lost 2 of the 720).
STALL_ITERATIONS = 12


class Problem:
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


def attempt(prob, op, method, q, rows, iters, damping, mu, record=False):
    """Iterate from q (n, k) for target rows (n,); returns final q and per-target info.

    One DLS target without collision rows takes the single-target loops of :mod:`.single`,
    everything else :func:`attempt_batched`. The batched loop runs one target too (the tests
    hold the two to the same answers), but not as fast: measured with ``bench/ik.py``'s
    ``single_loop_*`` figures (the 200 arm reaches, the same problems from the same analytic
    starts, CPU time), the batched loop on one target takes several times the single-target
    loop's time at the same success (numpy's per-call cost on (1, r, k) stacks, masks instead
    of column selection, null-space bases instead of projections), so the two stay separate
    (the figures: ``bench/RESULTS.md``, issue 21).
    """
    if len(q) == 1 and method == "dls" and prob.collision is None:
        if prob.positions_only:
            return attempt_positions(prob, q, iters, damping, mu)
        return attempt_one(prob, q, rows, iters, damping, mu)
    return attempt_batched(prob, op, method, q, rows, iters, damping, mu, record)


def attempt_batched(prob, op, method, q, rows, iters, damping, mu, record=False):
    """The batched Jacobian loop: iterate from q (n, k) for target rows (n,), every target's
    step in one stacked operation (:func:`.limits.bounded_step`); returns final q and
    per-target info (the keys of :func:`.single.attempt_one`'s)."""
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
    wishes = wish_checks(prob)
    wish_best, last_wish = np.full(n, np.inf), np.full(n, np.inf)
    wish_q, has_wish_q, wish_stall = np.empty_like(q), np.zeros(n, dtype=bool), np.zeros(n, dtype=int)
    keep = np.zeros(n, dtype=bool)
    lam0 = damping * damping
    lo, hi = model.lower, model.upper
    for it in range(iters + 1):
        _st, levels, resid, reached, err2 = prob.evaluate(q[act], rows[act])
        info["score"][act] = prob.score
        info["reached"][act] = reached
        progress = np.broadcast_to(np.asarray(prob.progress, dtype=float), (len(act),))
        improved = progress < best_progress[act] * (1 - 1e-9)
        best_progress[act] = np.where(improved, progress, best_progress[act])
        stall[act] = np.where(improved, 0, stall[act] + 1)
        if wishes:
            wsc, met = wish_state(wishes, resid, len(act))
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
        _st, levels, *_ = prob.evaluate(q[act], rows[act])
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
