"""IK benchmark: our solver against ikpy and mink on the same right arm, plus whole-body and
batched figures.

Right arm: the 9 DOFs of right_clavicle, right_shoulder, right_elbow, right_wrist of
``figures.human.build()``; 200 targets = the right_hand site at random in-limit arm poses; every
solver starts from the default pose; success = hand within 1 mm of the target (measured with
each solver's own forward kinematics: ours, ikpy's, MuJoCo's — the same geometry). Ours and mink
both stop iterating at 1 mm; ikpy runs its optimiser to its own tolerance.

- ikpy: the same chain as an ikpy ``Chain`` of URDF-like links (one revolute link per DOF, with
  the same axes and bounds), ``inverse_kinematics`` with its default optimiser.
- mink: (a) an MJCF of the arm chain alone (same bodies, hinges, ranges, site) and (b) the
  whole-figure MJCF from ``dynamics.model`` with every non-arm DOF frozen; ``solve_ik`` with the
  daqp QP and a configuration limit, iterated to 1 mm (as mink's examples do).

Whole body: both hands to targets (random upper-body poses) with both feet pinned (position and
orientation), the tasks of ``figures.reach.reach`` (hands stop at 1 mm like mink's loop). Batched: 1,000 arm targets in one ``ik.solve`` call.

A workspace map (``figures.reach.workspace_map``, 720 targets, one batched whole-body solve) is
timed too (ours only: neither peer has one).

Through the public ``figures.reach.reach`` too (``reach_arm_*``: the arm-only task,
``keep_feet=False, spine=False``, which adds reach's posture pull at the lowest priority;
``reach_whole_body_*``: the whole-body task), effectors stopping at 1 mm (``tolerance=1e-3``).

Ours runs twice, interleaved with the peers: with its default analytic start (each arm first
placed by the two-bone solution, then the Jacobian solve polishes; ``kinematics.ik.seed``) and
with ``start="pose"`` (iterating from the rest pose, as mink and ikpy do); the JSON has both.

Every interleaved solve is timed on wall time and on process CPU time (``*_cpu_*`` keys): on a
shared machine the CPU time leaves out the waits for a core. Issue 21's measurements of the
loops (``single_loop_*``, ``batched_loop_*``, ``positions_loop_*``, ``general_*``): the
single-target loops against the batched loop on one target, and against each other, on the same
problems from the same starts (:func:`loops_single_vs_batched`).

Run: ``python bench/ik.py [--n 200] [--whole 100] [--batch 1000]``. The last stdout line is JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

# Tiny matrices: BLAS threads only add synchronisation on a shared 2-core machine (both ours
# and mink's numpy parts run single-threaded).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

# bench/ holds scripts named like packages (bench/dynamics.py): keep them off the import path.
_here = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.getcwd()) != _here]

import numpy as np

from figures import human, reach
from kinematics import ik


def arm_problem(fig, n, seed=7):
    sk = fig.skeleton
    arm = [d for d in sk.dofs if d.split(".")[0] in fig.chains["right_arm"]]
    idx = sk.dof_indices(arm)
    rng = np.random.default_rng(seed)
    P = np.tile(sk.defaults, (n, 1))
    P[:, idx] = sk.lower[idx] + (sk.upper[idx] - sk.lower[idx]) * rng.random((n, len(idx)))
    return arm, idx, sk.site_positions(P, ["right_hand"])[:, 0]


def make_ours(fig, arm, start="analytic"):
    sk = fig.skeleton
    ik.solve(sk, ik.Position(sk.site_positions(sk.defaults, ["right_hand"])[0] + 0.1, site="right_hand"),
             dofs=arm, start=start)  # compile / warm the caches

    def solve(t):
        # stop at the success criterion, 1 mm, as mink's loop below does
        r = ik.solve(sk, ik.Position(t, site="right_hand", tolerance=1e-3), dofs=arm, start=start)
        return r.pose

    def error(t, pose):
        return float(np.linalg.norm(sk.site_positions(pose, ["right_hand"])[0] - t))

    return solve, error


def make_ours_reach(fig, effectors=("right_hand",), arm_only=True):
    """Ours through the public ``figures.reach.reach``: the arm-only task (``keep_feet=False,
    spine=False``: the 9 arm DOFs, and reach's posture pull) or the whole-body one (feet pinned,
    spine and legs helping), effectors stopping at 1 mm (``tolerance=1e-3``) as mink's loop."""
    sk = fig.skeleton
    flags = {"keep_feet": False, "spine": False} if arm_only else {}
    sites = [fig.effectors[e] for e in effectors]
    h0 = sk.site_positions(sk.defaults, sites) + 0.1
    reach.reach(fig, dict(zip(effectors, h0)), tolerance=1e-3, **flags)  # warm the caches

    def solve(t):
        t = np.atleast_2d(t)
        return reach.reach(fig, dict(zip(effectors, t)), tolerance=1e-3, **flags).pose

    def error(t, pose):
        return float(np.max(np.linalg.norm(sk.site_positions(pose, sites) - np.atleast_2d(t), axis=1)))

    return solve, error


def _axis_chain(fig, arm_idx):
    """(base translation, per-DOF (joint offset or 0, axis), limits, tip offset) of the arm."""
    sk = fig.skeleton
    first = sk.joint_index("right_clavicle")
    W = sk.fk(sk.defaults)
    base = W[int(sk.parents[first]), :3, 3]
    links = []
    seen = set()
    for d in arm_idx:
        j = int(sk.dof_joint[d])
        off = np.asarray(sk.joints[j].offset, float) if j not in seen else np.zeros(3)
        seen.add(j)
        links.append((sk.dofs[d], off, np.asarray(sk.dof_axis[d], float), sk.lower[d], sk.upper[d]))
    tip = np.asarray(sk.sites["right_hand"].offset, float)
    return base, links, tip


def make_ikpy(fig, arm_idx):
    import warnings

    from ikpy.chain import Chain
    from ikpy.link import OriginLink, URDFLink

    base, links, tip = _axis_chain(fig, arm_idx)
    chain_links = [OriginLink()]
    for k, (name, off, axis, lo, hi) in enumerate(links):
        o = off + (base if k == 0 else 0)
        chain_links.append(URDFLink(name=name, origin_translation=o, origin_orientation=np.zeros(3),
                                    rotation=axis, bounds=(lo, hi)))
    chain_links.append(URDFLink(name="hand", origin_translation=tip, origin_orientation=np.zeros(3),
                                joint_type="fixed"))
    mask = [False] + [True] * len(links) + [False]
    warnings.simplefilter("ignore")
    chain = Chain(chain_links, active_links_mask=mask)
    init = np.zeros(len(chain_links))

    def solve(t):
        return chain.inverse_kinematics(t, initial_position=init)

    def error(t, q):
        return float(np.linalg.norm(chain.forward_kinematics(q)[:3, 3] - t))

    return solve, error


def arm_mjcf(fig, arm_idx) -> str:
    """MJCF of the arm chain alone: one body per joint, one hinge per DOF, the hand site."""
    sk = fig.skeleton
    base, _, tip = _axis_chain(fig, arm_idx)
    joints = fig.chains["right_arm"]
    xml = ['<mujoco model="right_arm"><compiler angle="radian"/><worldbody>']
    depth = 0
    for jn in joints:
        j = sk.joint_index(jn)
        off = np.asarray(sk.joints[j].offset, float) + (base if depth == 0 else 0)
        xml.append(f'<body name="{jn}" pos="{off[0]} {off[1]} {off[2]}">'
                   '<inertial pos="0 0 0" mass="0.5" diaginertia="0.001 0.001 0.001"/>')
        for d in np.nonzero(np.asarray(sk.dof_joint) == j)[0]:
            a = sk.dof_axis[d]
            xml.append(f'<joint name="{sk.dofs[d]}" type="hinge" axis="{a[0]} {a[1]} {a[2]}" '
                       f'range="{sk.lower[d]} {sk.upper[d]}" limited="true"/>')
        depth += 1
    xml.append(f'<site name="right_hand" pos="{tip[0]} {tip[1]} {tip[2]}"/>')
    xml.append("</body>" * depth + "</worldbody></mujoco>")
    return "".join(xml)


def make_mink(model, site="right_hand", q0=None, frozen=None, max_iters=200):
    """mink's IK loop as in its examples: solve_ik (daqp) + integrate until within 1 mm."""
    import mink
    import mujoco

    cfg = mink.Configuration(model)
    task = mink.FrameTask(site, "site", position_cost=1.0, orientation_cost=0.0, lm_damping=1e-3)
    limits = [mink.ConfigurationLimit(model)]
    constraints = [mink.DofFreezingTask(model, dof_indices=frozen)] if frozen else None
    q0 = model.qpos0.copy() if q0 is None else q0
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)

    def solve(t):
        cfg.update(q0.copy())
        task.set_target(mink.SE3.from_translation(t))
        for _ in range(max_iters):
            v = mink.solve_ik(cfg, [task], 1.0, "daqp", damping=1e-6, limits=limits, constraints=constraints)
            cfg.integrate_inplace(v, 1.0)
            if np.linalg.norm(cfg.data.site_xpos[sid] - t) < 1e-3:
                break
        return cfg.data.site_xpos[sid].copy()

    def error(t, x):
        return float(np.linalg.norm(x - t))

    return solve, error


def whole_body_targets(fig, n, seed=3):
    sk = fig.skeleton
    upper = [d for d in sk.dofs if d.split(".")[0] in
             fig.chains["right_arm"] + fig.chains["left_arm"] + fig.chains["spine"]]
    idx = sk.dof_indices(upper)
    rng = np.random.default_rng(seed)
    P = np.tile(sk.defaults, (n, 1))
    P[:, idx] = sk.lower[idx] + (sk.upper[idx] - sk.lower[idx]) * rng.random((n, len(idx)))
    spine = sk.dof_indices([d for d in upper if d.startswith("vertebra")])
    P[:, spine] *= 0.5
    return sk.site_positions(P, ["left_hand", "right_hand"])


def make_ours_whole_body(fig, start="analytic"):
    sk = fig.skeleton
    feet0 = sk.site_positions(sk.defaults, ["left_sole", "right_sole"])
    h0 = sk.site_positions(sk.defaults, ["left_hand", "right_hand"]) + [0.2, 0, 0.2]
    reach.reach(fig, {"left_hand": h0[0], "right_hand": h0[1]}, start=start)  # warm caches

    def solve(h):
        # reach.reach's tasks; the hands stop at 1 mm as mink's loop does, the feet pins keep
        # their 0.01 mm tolerance
        tasks, dofs = reach.reach_tasks(fig, {"left_hand": h[0], "right_hand": h[1]})
        for t in tasks:
            if t.name in ("left_hand", "right_hand"):
                t.tolerance = 1e-3
        return ik.solve(sk, tasks, dofs=dofs, start=start).pose

    def error(h, pose):
        got = sk.site_positions(pose, ["left_hand", "right_hand"])
        feet = sk.site_positions(pose, ["left_sole", "right_sole"])
        return (float(np.max(np.linalg.norm(got - h, axis=1))),
                float(np.max(np.linalg.norm(feet - feet0, axis=1))))

    return solve, error


def make_mink_whole_body(fig, max_iters=100):
    """mink on the figure's MJCF (dynamics.model): both hands to targets, both feet held by
    high-cost frame tasks (position and orientation), a light posture task."""
    import mink
    import mujoco

    from dynamics.model import build_model

    sk = fig.skeleton
    fm = build_model(fig, floor=False, self_collision=False)
    model = fm.model
    q0 = fm.to_qpos(sk.defaults)
    cfg = mink.Configuration(model)
    cfg.update(q0.copy())
    feet = []
    for s in ("left_sole", "right_sole"):
        t = mink.FrameTask(s, "site", position_cost=100.0, orientation_cost=100.0, lm_damping=1e-3)
        t.set_target_from_configuration(cfg)
        feet.append(t)
    hands = [mink.FrameTask(s, "site", position_cost=1.0, orientation_cost=0.0, lm_damping=1e-3)
             for s in ("left_hand", "right_hand")]
    posture = mink.PostureTask(model, cost=1e-3)
    posture.set_target(q0)
    limits = [mink.ConfigurationLimit(model)]
    sids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, s) for s in ("left_hand", "right_hand")]
    fids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, s) for s in ("left_sole", "right_sole")]
    feet0 = cfg.data.site_xpos[fids].copy()

    def solve(h):
        cfg.update(q0.copy())
        for t, target in zip(hands, h):
            t.set_target(mink.SE3.from_translation(target))
        for _ in range(max_iters):
            v = mink.solve_ik(cfg, feet + hands + [posture], 1.0, "daqp", damping=1e-6, limits=limits)
            cfg.integrate_inplace(v, 1.0)
            if np.max(np.linalg.norm(cfg.data.site_xpos[sids] - h, axis=1)) < 1e-3:
                break
        return cfg.data.site_xpos[sids].copy(), cfg.data.site_xpos[fids].copy()

    def error(h, out):
        x, f = out
        return (float(np.max(np.linalg.norm(x - h, axis=1))),
                float(np.max(np.linalg.norm(f - feet0, axis=1))))

    return solve, error, model.nv


#: process CPU seconds per solve, by solver name (filled by ``interleaved`` beside the wall
#: times it returns): on a machine shared with other jobs the CPU time leaves out the waits for
#: a core, which hit whichever solver happens to run then
CPU: dict = {}


def interleaved(solvers, items):
    """Time several solvers target by target, alternating, so load changes on a shared machine
    hit them alike. ``solvers``: name -> (solve, error). Returns name -> (wall times (n,),
    errors); the CPU times go to :data:`CPU`."""
    out = {k: ([], [], []) for k in solvers}
    for it in items:
        for name, (solve, error) in solvers.items():
            c0 = time.process_time()
            t0 = time.perf_counter()
            res = solve(it)
            t1 = time.perf_counter()
            out[name][2].append(time.process_time() - c0)
            out[name][0].append(t1 - t0)
            out[name][1].append(error(it, res))
    for k, (_, _, c) in out.items():
        CPU[k] = np.array(c)
    return {k: (np.array(a), np.array(b)) for k, (a, b, _) in out.items()}


def loops_single_vs_batched(fig, targets):
    """Issue 21's measurement: the single-target loop (``iterate.attempt`` -> ``single``) against
    the batched loop (``iterate.attempt_batched``) run on one target, on the same reach problems
    (the arm-only ``reach`` tasks) from the same analytic starts. Returns CPU ms medians, the
    ratio and both success rates."""
    from kinematics.ik import iterate, problem, seed
    from kinematics.ik.priority import OPERATORS

    sk = fig.skeleton
    cases = []
    for t in targets:
        tasks, dofs = reach.reach_tasks(fig, {"right_hand": t}, keep_feet=False, spine=False, tolerance=1e-3)
        tasks, pose0, _F, model = problem.prepare(sk, tasks, None, dofs, ())
        q0 = np.clip(model.q_from_pose(pose0), model.lower, model.upper)
        qa, _ = seed.analytic_start(sk, tasks, model, q0[0])
        cases.append((iterate.Problem(model, tasks, 1, None), qa[None].copy()))
    times = {"single": [], "batched": []}
    ok = {"single": [], "batched": []}
    fns = {"single": iterate.attempt, "batched": iterate.attempt_batched}
    rows = np.arange(1)
    for prob, q in cases:
        for name, fn in fns.items():
            prob._lean = None  # the single loop's per-solve plan is rebuilt as in a solve
            c0 = time.process_time()
            _, info = fn(prob, OPERATORS["dls"], "dls", q, rows, 60, 1e-3, 0.5)
            times[name].append(time.process_time() - c0)
            ok[name].append(bool(info["reached"][0]))
    # the bare solve's problems (one Position task, one level): the lean positions loop
    # (single.attempt_positions, what iterate.attempt takes) against the general single-target
    # loop (single.attempt_one) on the same problems and starts
    from kinematics.ik import single

    arm = [d for d in sk.dofs if d.split(".")[0] in fig.chains["right_arm"]]
    times.update(positions=[], general=[])
    ok.update(positions=[], general=[])
    for t in targets:
        tasks, pose0, _F, model = problem.prepare(sk, ik.Position(t, site="right_hand", tolerance=1e-3),
                                                  None, arm, ())
        q0 = np.clip(model.q_from_pose(pose0), model.lower, model.upper)
        qa, _ = seed.analytic_start(sk, tasks, model, q0[0])
        prob = iterate.Problem(model, tasks, 1, None)
        for name in ("positions", "general"):
            prob._lean = None
            c0 = time.process_time()
            if name == "positions":
                _, info = single.attempt_positions(prob, qa[None].copy(), 60, 1e-3, 0.5)
            else:
                _, info = single.attempt_one(prob, qa[None].copy(), rows, 60, 1e-3, 0.5)
            times[name].append(time.process_time() - c0)
            ok[name].append(bool(info["reached"][0]))
    ms = {k: 1e3 * float(np.median(v)) for k, v in times.items()}
    return {"positions_loop_cpu_median_ms": round(ms["positions"], 4),
            "general_single_loop_on_positions_cpu_median_ms": round(ms["general"], 4),
            "general_loop_over_positions_loop": round(ms["general"] / ms["positions"], 2),
            "positions_loop_success_rate": float(np.mean(ok["positions"])),
            "general_single_loop_success_rate": float(np.mean(ok["general"])),
            "single_loop_cpu_median_ms": round(ms["single"], 4),
            "batched_loop_one_target_cpu_median_ms": round(ms["batched"], 4),
            "batched_loop_over_single_loop": round(ms["batched"] / ms["single"], 2),
            "single_loop_success_rate": float(np.mean(ok["single"])),
            "batched_loop_success_rate": float(np.mean(ok["batched"]))}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--whole", type=int, default=100)
    ap.add_argument("--batch", type=int, default=1000)
    ap.add_argument("--figure-mink", type=int, default=30,
                    help="targets for mink on the whole-figure MJCF with non-arm DOFs frozen (0: skip)")
    args = ap.parse_args()
    import mujoco

    fig = human.build()
    sk = fig.skeleton
    arm, idx, targets = arm_problem(fig, args.n)

    solvers = {"ours": make_ours(fig, arm), "ikpy": make_ikpy(fig, idx),
               "mink": make_mink(mujoco.MjModel.from_xml_string(arm_mjcf(fig, idx))),
               "ours_pose_start": make_ours(fig, arm, start="pose"), "reach": make_ours_reach(fig)}
    load0 = os.getloadavg()[0]
    arm_res = interleaved(solvers, targets)
    arm_cpu = dict(CPU)
    loops = loops_single_vs_batched(fig, targets)
    out = {}
    if args.figure_mink:
        from dynamics.model import build_model

        fm = build_model(fig, floor=False, self_collision=False)
        jid = [mujoco.mj_name2id(fm.model, mujoco.mjtObj.mjOBJ_JOINT, d) for d in arm]
        arm_dofs = {int(fm.model.jnt_dofadr[j]) for j in jid}
        frozen = [i for i in range(fm.model.nv) if i not in arm_dofs]
        fres = interleaved({"mink_figure": make_mink(fm.model, q0=fm.to_qpos(sk.defaults), frozen=frozen)},
                           targets[: args.figure_mink])
        t_fm, e_fm = fres["mink_figure"]
        out["mink_figure_mjcf_median_ms"] = round(1e3 * float(np.median(t_fm)), 4)
        out["mink_figure_mjcf_success_rate"] = float(np.mean(e_fm < 1e-3))

    hands = whole_body_targets(fig, args.whole)
    ms, me, nv = make_mink_whole_body(fig)
    rw_solve, rw_err = make_ours_reach(fig, ("left_hand", "right_hand"), arm_only=False)
    wb = interleaved({"ours": make_ours_whole_body(fig), "mink": (ms, me),
                      "ours_pose_start": make_ours_whole_body(fig, start="pose"),
                      "reach": (rw_solve, lambda h, pose: (rw_err(h, pose), 0.0))}, hands)
    wb_cpu = dict(CPU)
    t_wb, e_wb = wb["ours"]
    t_mwb, e_mwb = wb["mink"]
    t_wbp, e_wbp = wb["ours_pose_start"]

    # a workspace map (README): 720 right-hand targets on a 0.25 m grid, feet planted, one
    # batched whole-body solve
    t0 = time.perf_counter()
    wm = reach.workspace_map(fig, "right_hand", spacing=0.25)
    t_wm = time.perf_counter() - t0

    bt = np.repeat(targets, int(np.ceil(args.batch / len(targets))), axis=0)[: args.batch]
    ik.solve(sk, ik.Position(bt[:10], site="right_hand"), dofs=arm)
    t0 = time.perf_counter()
    rb = ik.solve(sk, ik.Position(bt, site="right_hand"), dofs=arm)
    t_batch = time.perf_counter() - t0
    e_b = np.linalg.norm(sk.site_positions(rb.pose, ["right_hand"])[:, 0] - bt, axis=1)

    (t_o, e_o), (t_i, e_i), (t_m, e_m) = arm_res["ours"], arm_res["ikpy"], arm_res["mink"]
    t_op, e_op = arm_res["ours_pose_start"]
    t_r, e_r = arm_res["reach"]
    t_rw, e_rw = wb["reach"]
    m_ours, m_ikpy, m_mink = (1e3 * float(np.median(t)) for t in (t_o, t_i, t_m))
    # "at mink's success rate": our time per solve over the targets mink reaches, too
    both = e_m < 1e-3
    nd = len(reach.reach_dofs(fig, ["left_hand", "right_hand"]))
    res = {
        "bench": "ik",
        "arm_dofs": len(arm),
        "targets": len(targets),
        "ours_median_ms": round(m_ours, 4),
        "ours_mean_ms": round(1e3 * float(np.mean(t_o)), 4),
        "ours_success_rate": float(np.mean(e_o < 1e-3)),
        "ikpy_median_ms": round(m_ikpy, 4),
        "ikpy_success_rate": float(np.mean(e_i < 1e-3)),
        "mink_median_ms": round(m_mink, 4),
        "mink_mean_ms": round(1e3 * float(np.mean(t_m)), 4),
        "mink_success_rate": float(np.mean(e_m < 1e-3)),
        "speedup_ratio_vs_ikpy": round(m_ikpy / m_ours, 2),
        "speedup_ratio_vs_mink": round(m_mink / m_ours, 2),
        "speedup_ratio_vs_mink_on_targets_mink_reaches": round(
            float(np.median(t_m[both]) / np.median(t_o[both])), 2) if both.any() else None,
        "ours_pose_start_median_ms": round(1e3 * float(np.median(t_op)), 4),
        "ours_pose_start_success_rate": float(np.mean(e_op < 1e-3)),
        "pose_start_speedup_ratio_vs_mink": round(float(m_mink / (1e3 * np.median(t_op))), 2),
        "reach_arm_median_ms": round(1e3 * float(np.median(t_r)), 4),
        "reach_arm_success_rate": float(np.mean(e_r < 1e-3)),
        "reach_arm_ratio_vs_mink": round(float(np.median(t_m) / np.median(t_r)), 2),
        "reach_arm_overhead_vs_solve": round(float(np.median(t_r) / np.median(t_o)), 3),
        # the same on process CPU time (per-solve medians, same interleaved run)
        "ours_cpu_median_ms": round(1e3 * float(np.median(arm_cpu["ours"])), 4),
        "mink_cpu_median_ms": round(1e3 * float(np.median(arm_cpu["mink"])), 4),
        "reach_arm_cpu_median_ms": round(1e3 * float(np.median(arm_cpu["reach"])), 4),
        "speedup_ratio_vs_mink_cpu": round(float(np.median(arm_cpu["mink"]) / np.median(arm_cpu["ours"])), 2),
        "reach_arm_ratio_vs_mink_cpu": round(float(np.median(arm_cpu["mink"]) / np.median(arm_cpu["reach"])), 2),
        **out,
        **loops,
        "whole_body_dofs": nd,
        "whole_body_targets": len(hands),
        "whole_body_median_ms": round(1e3 * float(np.median(t_wb)), 4),
        "whole_body_mean_ms": round(1e3 * float(np.mean(t_wb)), 4),
        "whole_body_success_rate": float(np.mean(e_wb[:, 0] < 1e-3)),
        "whole_body_max_feet_drift_mm": round(1e3 * float(np.max(e_wb[:, 1])), 5),
        "mink_whole_body_nv": int(nv),
        "mink_whole_body_median_ms": round(1e3 * float(np.median(t_mwb)), 4),
        "mink_whole_body_success_rate": float(np.mean(e_mwb[:, 0] < 1e-3)),
        "mink_whole_body_max_feet_drift_mm": round(1e3 * float(np.max(e_mwb[:, 1])), 5),
        "whole_body_speedup_ratio_vs_mink": round(float(np.median(t_mwb) / np.median(t_wb)), 2),
        "reach_whole_body_median_ms": round(1e3 * float(np.median(t_rw)), 4),
        "reach_whole_body_success_rate": float(np.mean(e_rw[:, 0] < 1e-3)),
        "reach_whole_body_ratio_vs_mink": round(float(np.median(t_mwb) / np.median(t_rw)), 2),
        "reach_whole_body_ratio_vs_mink_cpu": round(float(np.median(wb_cpu["mink"]) / np.median(wb_cpu["reach"])), 2),
        "whole_body_speedup_ratio_vs_mink_cpu": round(float(np.median(wb_cpu["mink"]) / np.median(wb_cpu["ours"])), 2),
        "whole_body_pose_start_median_ms": round(1e3 * float(np.median(t_wbp)), 4),
        "whole_body_pose_start_success_rate": float(np.mean(e_wbp[:, 0] < 1e-3)),
        "whole_body_pose_start_max_feet_drift_mm": round(1e3 * float(np.max(e_wbp[:, 1])), 5),
        "whole_body_pose_start_speedup_ratio_vs_mink": round(float(np.median(t_mwb) / np.median(t_wbp)), 2),
        "batched_targets": len(bt),
        "batched_ms_per_target": round(1e3 * t_batch / len(bt), 4),
        "batched_success_rate": float(np.mean(e_b < 1e-3)),
        "workspace_map_targets": int(wm.points.shape[0]),
        "workspace_map_s": round(t_wm, 3),
        "workspace_map_reachable_fraction": round(float(wm.fraction), 4),
        "load_average_1min_start": round(load0, 2),
        "load_average_1min_end": round(os.getloadavg()[0], 2),
    }
    print(f"right arm ({len(arm)} DOFs), {len(targets)} targets: ours {m_ours:.3f} ms "
          f"({res['ours_success_rate']:.1%}), ikpy {m_ikpy:.3f} ms ({res['ikpy_success_rate']:.1%}), "
          f"mink {m_mink:.3f} ms ({res['mink_success_rate']:.1%})")
    print(f"whole body ({nd} DOFs, feet pinned): ours {res['whole_body_median_ms']:.3f} ms median, "
          f"{res['whole_body_success_rate']:.1%} reached, feet drift <= {res['whole_body_max_feet_drift_mm']} mm; "
          f"mink {res['mink_whole_body_median_ms']:.3f} ms, {res['mink_whole_body_success_rate']:.1%}, "
          f"feet drift <= {res['mink_whole_body_max_feet_drift_mm']} mm")
    print(f"public reach(): arm-only {res['reach_arm_median_ms']:.3f} ms ({res['reach_arm_success_rate']:.1%}), "
          f"{res['reach_arm_ratio_vs_mink']}x mink, {res['reach_arm_overhead_vs_solve']}x the bare solve; "
          f"whole body {res['reach_whole_body_median_ms']:.3f} ms, {res['reach_whole_body_ratio_vs_mink']}x mink")
    print(f"from the given pose (start='pose'): arm {res['ours_pose_start_median_ms']:.3f} ms, "
          f"whole body {res['whole_body_pose_start_median_ms']:.3f} ms")
    print(f"batched: {len(bt)} targets in one call, {res['batched_ms_per_target']:.4f} ms per target")
    print(f"workspace map: {res['workspace_map_targets']} targets (whole body, feet planted) in "
          f"{res['workspace_map_s']:.2f} s, {res['workspace_map_reachable_fraction']:.1%} reachable")
    print(json.dumps(res))


if __name__ == "__main__":
    main()
