"""Forward kinematics of the human: ours (batched, frame-last) against scipy and MuJoCo.

The same 10,000 random in-limit poses of ``figures.human.build()`` (26 joints, 59 DOFs):

* ours: ``Skeleton.fk(poses)`` -> (F, J, 4, 4) world transforms, one call for all frames;
* scipy: an independent composition of ``scipy.spatial.transform.Rotation`` along the tree, in a
  Python loop over joints (each step vectorised over all frames), and, on a subset, in a Python
  loop over poses (one pose at a time, as a per-frame animation loop would);
* MuJoCo: ``mj_kinematics`` in a Python loop over poses on the MJCF of the same figure
  (``dynamics.model.build_model``), ``qpos`` precomputed outside the timing; timed bare (set qpos +
  mj_kinematics), as a tighter loop (the ``qpos`` view and the function bound to locals once), and
  with the world positions and rotations copied out per pose (the work our call returns).

The machine is shared, so the two sides are timed in the same process, interleaved: every repeat
times ours and each MuJoCo loop back to back (alternating which goes first), and the ratio of each
repeat is taken between neighbours in time. ``speedup_ratio_vs_mujoco`` is the MEDIAN of the
per-repeat ratios (MuJoCo time over ours, wall clock); the JSON also has the ratio of the best
times, the interquartile range of the per-repeat ratios, and the same on CPU time
(``time.process_time``, which leaves out the time the process waits for a core while other
processes run; both sides are single-threaded: ``fk_threads`` is 1, and ``ours_cores_used``, CPU
over wall time, shows it). A thread pool over the frame blocks was measured and dropped (see the
``kinematics.fk`` docstring). ``sweep`` gives the per-pose time at 1, 10, 100 and 1,000 poses per
call against the tight MuJoCo loop: our per-call overhead makes small batches slower per pose
than MuJoCo (see :func:`batch_sweep`). The last line is one JSON object.
Run: ``python bench/fk.py``.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from figures import human  # noqa: E402

N_POSES = 10_000
N_PER_POSE = 200  # poses for the slow scipy per-pose loop
REPEATS = 21  # interleaved repeats of ours against the MuJoCo loops
SWEEP = (1, 10, 100, 1_000)  # poses per call for the batch-size sweep
SWEEP_POSES = 2_000  # poses per timed sweep sample (calls of SWEEP[i] poses each; 500 for one pose)
SWEEP_REPEATS = 7


def best(fn, repeats=REPEATS) -> float:
    """Best wall time of ``fn()`` over ``repeats`` runs (seconds)."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def timed(fn) -> tuple[float, float]:
    """(wall, cpu) seconds of one call of ``fn()``."""
    w, c = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - w, time.process_time() - c


def interleaved(fns: dict, repeats: int) -> dict:
    """Time every function once per repeat, back to back, rotating the order between repeats.

    Returns ``{name: (wall (repeats,), cpu (repeats,))}`` in seconds.
    """
    names = list(fns)
    out = {k: ([], []) for k in names}
    for r in range(repeats):
        k0 = r % len(names)
        for k in names[k0:] + names[:k0]:
            w, c = timed(fns[k])
            out[k][0].append(w)
            out[k][1].append(c)
    return {k: (np.array(w), np.array(c)) for k, (w, c) in out.items()}


def ratio_stats(prefix: str, theirs: np.ndarray, ours: np.ndarray) -> dict:
    """Median / quartiles of the per-repeat ratios ``theirs / ours`` and the ratio of the best times."""
    r = theirs / ours
    q1, med, q3 = np.percentile(r, [25, 50, 75])
    return {prefix: float(med), prefix + "_q1": float(q1), prefix + "_q3": float(q3),
            prefix + "_min": float(r.min()), prefix + "_best_of": float(theirs.min() / ours.min())}


def random_poses(skel, n, seed=0):
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(skel.lower), skel.lower, -0.5) + skel.defaults * ~np.isfinite(skel.lower)
    hi = np.where(np.isfinite(skel.upper), skel.upper, 0.5) + skel.defaults * ~np.isfinite(skel.upper)
    return rng.uniform(lo, hi, size=(n, skel.n_dofs))


def scipy_batched(skel, poses):
    """World rotations and positions by composing scipy Rotations joint by joint (all frames at once)."""
    n = len(poses)
    R, p = [None] * skel.n_joints, [None] * skel.n_joints
    axes = [[np.array(d.axis) for d in j.dofs] for j in skel.joints]
    offsets = [np.array(j.offset) for j in skel.joints]
    for j, jt in enumerate(skel.joints):
        par = skel.parents[j]
        if par < 0:
            Rj, pj = Rotation.identity(n), np.tile(offsets[j], (n, 1))
        else:
            Rj, pj = R[par], p[par] + R[par].apply(offsets[j])
        for d, ax in zip(jt.dofs, axes[j]):
            q = poses[:, skel.dof_index(f"{jt.name}.{d.name}")][:, None]
            if d.kind == "translation":
                pj = pj + Rj.apply(ax * q)
            else:
                Rj = Rj * Rotation.from_rotvec(ax * q)
        R[j], p[j] = Rj, pj
    return R, p


def scipy_per_pose(skel, poses):
    """The same composition one pose at a time (a per-frame loop)."""
    axes = [[np.array(d.axis) for d in j.dofs] for j in skel.joints]
    offsets = [np.array(j.offset) for j in skel.joints]
    kinds = [[d.kind == "translation" for d in j.dofs] for j in skel.joints]
    dof_ix = [[skel.dof_index(f"{j.name}.{d.name}") for d in j.dofs] for j in skel.joints]
    out = np.empty((len(poses), skel.n_joints, 3))
    for f, q in enumerate(poses):
        R, p = [None] * skel.n_joints, [None] * skel.n_joints
        for j in range(skel.n_joints):
            par = skel.parents[j]
            if par < 0:
                Rj, pj = Rotation.identity(), offsets[j].copy()
            else:
                Rj, pj = R[par], p[par] + R[par].apply(offsets[j])
            for ax, tr, k in zip(axes[j], kinds[j], dof_ix[j]):
                if tr:
                    pj = pj + Rj.apply(ax * q[k])
                else:
                    Rj = Rj * Rotation.from_rotvec(ax * q[k])
            R[j], p[j] = Rj, pj
        out[f] = p
    return out


def minimal_mjcf(skel):
    """A bare MJCF of the same tree (fallback when ``dynamics.model`` is unavailable).

    One body per joint at its offset, one hinge (or slide) per DOF in DOF order, the root's six
    DOFs as a free joint; tiny masses, no geoms. Returns (xml, to_qpos) where ``to_qpos`` maps our
    (F, D) poses to (F, nq).
    """
    root = skel.joints[0]
    kids = {j.name: [] for j in skel.joints}
    for j in skel.joints[1:]:
        kids[j.parent].append(j)

    def body(j, indent):
        pad = " " * indent
        out = [f'{pad}<body name="{j.name}" pos="{" ".join(map(repr, map(float, j.offset)))}">',
               f'{pad}  <inertial pos="0 0 0" mass="0.1" diaginertia="1e-3 1e-3 1e-3"/>']
        if j is root:
            out.append(f'{pad}  <freejoint name="root"/>')
        else:
            for d in j.dofs:
                kind = "hinge" if d.kind == "rotation" else "slide"
                out.append(f'{pad}  <joint name="{j.name}.{d.name}" type="{kind}" '
                           f'axis="{" ".join(map(repr, map(float, d.axis)))}"/>')
        for k in kids[j.name]:
            out += body(k, indent + 2)
        out.append(f"{pad}</body>")
        return out

    xml = "\n".join(['<mujoco model="fk_bench">', "  <worldbody>"] + body(root, 4) + ["  </worldbody>", "</mujoco>"])
    root_dofs = [skel.dof_index(f"{root.name}.{d.name}") for d in root.dofs]
    rest = [i for i in range(skel.n_dofs) if i not in root_dofs]

    def to_qpos(poses):
        poses = np.atleast_2d(poses)
        t = poses[:, root_dofs[:3]]
        rots = [Rotation.from_rotvec(np.array(root.dofs[k].axis)[None] * poses[:, root_dofs[k]][:, None])
                for k in range(3, 6)]
        quat = (rots[0] * rots[1] * rots[2]).as_quat(scalar_first=True)
        return np.hstack([t + np.array(root.offset), quat, poses[:, rest]])

    return xml, to_qpos


def batch_sweep(skel, poses, mj_loop) -> dict:
    """Per-pose time of ours at a few batch sizes against the tight MuJoCo loop.

    MuJoCo's per-pose cost does not depend on how many poses a caller has; ours does (each call
    pays a fixed numpy call overhead). Each repeat times ``SWEEP_POSES`` poses as calls of F poses
    (500 single-pose calls for F = 1) and then the MuJoCo loop over all 10,000 poses, back to back.
    Returns ``{F: {"ours_us_per_pose", "mujoco_us_per_pose", "ratio"}}`` (ratio: MuJoCo / ours,
    median of per-repeat ratios; above 1 ours is faster).
    """
    out = {}
    for F in SWEEP:
        n_poses = 500 if F == 1 else SWEEP_POSES
        chunks = [poses[i:i + F] for i in range(0, n_poses, F)]
        if F == 1:
            chunks = [c[0] for c in chunks]  # the single-pose call: a (D,) vector

        def ours(chunks=chunks):
            for c in chunks:
                skel.fk(c)

        ours()
        r_ours, r_mj = [], []
        for _ in range(SWEEP_REPEATS):
            t = time.perf_counter()
            ours()
            r_ours.append((time.perf_counter() - t) / n_poses)
            t = time.perf_counter()
            mj_loop()
            r_mj.append((time.perf_counter() - t) / N_POSES)
        r_ours, r_mj = np.array(r_ours), np.array(r_mj)
        out[str(F)] = {"ours_us_per_pose": float(np.median(r_ours)) * 1e6,
                       "mujoco_us_per_pose": float(np.median(r_mj)) * 1e6,
                       "ratio": float(np.median(r_mj / r_ours))}
    return out


def main() -> dict:
    fig = human.build(height=1.75, mass=70.0)
    skel = fig.skeleton
    poses = random_poses(skel, N_POSES)
    for _ in range(3):  # warm up (and let the allocator settle on reusing the output buffer)
        T = skel.fk(poses)

    t_scipy = best(lambda: scipy_batched(skel, poses), repeats=3)
    R, p = scipy_batched(skel, poses)
    err_scipy = max(float(np.abs(T[:, j, :3, 3] - p[j]).max()) for j in range(skel.n_joints))
    t_scipy_pp = best(lambda: scipy_per_pose(skel, poses[:N_PER_POSE]), repeats=2)

    result = {
        "bench": "fk",
        "poses": N_POSES,
        "joints": skel.n_joints,
        "dofs": skel.n_dofs,
        "repeats": REPEATS,
        "load_average_1min_start": os.getloadavg()[0],
        "scipy_batched_us_per_pose": t_scipy / N_POSES * 1e6,
        "scipy_per_pose_loop_us_per_pose": t_scipy_pp / N_PER_POSE * 1e6,
        "max_abs_error_vs_scipy_m": err_scipy,
    }
    # the engine evaluates its frame blocks one after another in the calling thread
    result["fk_threads"] = 1
    fns = {"ours": lambda: skel.fk(poses)}
    try:
        import mujoco

        try:  # the project's MJCF of the figure (dynamics developer)
            from dynamics.model import build_model

            fm = build_model(fig, floor=False, self_collision=False)
            model, qpos = fm.model, fm.to_qpos(poses)
            ids = np.array([fm.body_ids[j.name] for j in skel.joints])
            result["mjcf"] = "dynamics.model.build_model"
        except Exception as exc:  # noqa: BLE001 - fall back to a bare MJCF of the same tree
            xml, to_qpos = minimal_mjcf(skel)
            model, qpos = mujoco.MjModel.from_xml_string(xml), to_qpos(poses)
            ids = np.array([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, j.name) for j in skel.joints])
            result["mjcf"] = f"minimal (dynamics.model unavailable: {type(exc).__name__})"
        data = mujoco.MjData(model)

        def mj_loop():
            for f in range(N_POSES):
                data.qpos[:] = qpos[f]
                mujoco.mj_kinematics(model, data)

        def mj_loop_tight():
            qp, kin = data.qpos, mujoco.mj_kinematics
            for q in qpos:
                qp[:] = q
                kin(model, data)

        xpos = np.empty((N_POSES, len(ids), 3))
        xmat = np.empty((N_POSES, len(ids), 9))

        def mj_loop_copy():
            for f in range(N_POSES):
                data.qpos[:] = qpos[f]
                mujoco.mj_kinematics(model, data)
                xpos[f] = data.xpos[ids]
                xmat[f] = data.xmat[ids]

        mj_loop_copy()
        err_mj = float(np.abs(xpos - T[..., :3, 3]).max())
        err_mj_rot = float(np.abs(xmat.reshape(N_POSES, -1, 3, 3) - T[..., :3, :3]).max())
        fns.update(mujoco=mj_loop, mujoco_tight=mj_loop_tight, mujoco_copy=mj_loop_copy)
        result.update({
            "mujoco_version": mujoco.__version__,
            "mujoco_nq": int(model.nq),
            "max_abs_error_vs_mujoco_m": err_mj,
            "max_abs_rotation_error_vs_mujoco": err_mj_rot,
        })
    except ImportError as exc:  # pragma: no cover - mujoco is a runtime dependency
        result["mujoco_error"] = str(exc)
    for fn in fns.values():  # one untimed call each, right before the timed repeats
        fn()
    times = interleaved(fns, REPEATS)
    ours_w, ours_c = times["ours"]
    us = 1e6 / N_POSES
    result["ours_us_per_pose"] = float(np.median(ours_w)) * us
    result["ours_best_us_per_pose"] = float(ours_w.min()) * us
    result["ours_cpu_us_per_pose"] = float(np.median(ours_c)) * us
    result["ours_cores_used"] = float(np.median(ours_c / ours_w))
    if "mujoco" in times:
        for name, key in (("mujoco", "mujoco_loop"), ("mujoco_tight", "mujoco_tight_loop"),
                          ("mujoco_copy", "mujoco_loop_copy")):
            w, c = times[name]
            result[key + "_us_per_pose"] = float(np.median(w)) * us
            result[key + "_best_us_per_pose"] = float(w.min()) * us
            result[key + "_cpu_us_per_pose"] = float(np.median(c)) * us
        result.update(ratio_stats("speedup_ratio_vs_mujoco", times["mujoco"][0], ours_w))
        result.update(ratio_stats("speedup_ratio_vs_mujoco_cpu", times["mujoco"][1], ours_c))
        result.update(ratio_stats("speedup_ratio_vs_mujoco_tight", times["mujoco_tight"][0], ours_w))
        result["speedup_ratio_vs_mujoco_with_copy"] = float(np.median(times["mujoco_copy"][0] / ours_w))
    if "mujoco" in times:
        result["sweep"] = batch_sweep(skel, poses, fns["mujoco_tight"])
    result["speedup_ratio_vs_scipy"] = t_scipy / ours_w.min()
    result["speedup_ratio_vs_scipy_per_pose_loop"] = (t_scipy_pp / N_PER_POSE) / (ours_w.min() / N_POSES)
    result["load_average_1min_end"] = os.getloadavg()[0]
    result["python"] = platform.python_version()
    result["numpy"] = np.__version__
    return result


if __name__ == "__main__":
    res = main()
    for k, v in res.items():
        if k == "sweep":
            for F, row in v.items():
                print(f"{'sweep ' + F + ' poses/call':40s} ours {row['ours_us_per_pose']:.3g} us/pose, "
                      f"MuJoCo {row['mujoco_us_per_pose']:.3g}, ratio {row['ratio']:.3g}")
            continue
        print(f"{k:40s} {v:.4g}" if isinstance(v, float) else f"{k:40s} {v}")
    print(json.dumps(res))
