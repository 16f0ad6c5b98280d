"""Analytic two-bone IK for arms and legs (law of cosines, pole vector or swivel angle).

The hinge (elbow / knee) angle is solved exactly from the root-to-effector distance for the
actual bone geometry (any offsets, any hinge axis): ``|u + R_h(θ) w|² = d²`` reduces to
``B cos θ + C sin θ = K``. The root (shoulder / thigh) rotation then maps the effector onto the
target and puts the middle joint in the plane through the root, the target and the pole (or at
the swivel angle about the root-target axis, Tolani, Goswami & Badler 2000), and is decomposed
onto the root's three rotation DOFs as Davenport angles (scipy). Near full extension the distance
can be softened (the exponential "soft IK" ease) so the limb never snaps straight.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import SolverError, check_finite, unknown_name
from .model import matrix_from_wxyz
from .result import IKResult

__all__ = ["two_bone", "solve_two_bone", "soften"]


def soften(d, reach, softness):
    """Softened distance: identity below ``reach - softness``, then an exponential ease that
    approaches ``reach`` without ever reaching it (metres; ``softness = 0`` disables)."""
    if softness <= 0:
        return d
    start = reach - softness
    if d <= start:
        return d
    return start + softness * (1.0 - np.exp(-(d - start) / softness))


def _rot(axis, angle):
    """Rotation matrix (3, 3) about a unit ``axis`` by ``angle`` radians (scalar Rodrigues)."""
    x, y, z = (float(v) for v in axis)
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    return np.array([[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
                     [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
                     [z * x * C - y * s, z * y * C + x * s, c + z * z * C]])


def _joint(skeleton, name):
    names = list(skeleton.joint_names)
    if isinstance(name, (int, np.integer)):
        return int(name)
    if name not in names:
        raise unknown_name("joint", name, names, where="two_bone")
    return names.index(name)


def _frames_before(skeleton, pose, j, W):
    """World rotation / origin of joint j's frame before each of its DOFs (lists), and after."""
    p = int(skeleton.parents[j])
    Rp = W[p, :3, :3] if p >= 0 else np.eye(3)
    tp = W[p, :3, 3] if p >= 0 else np.zeros(3)
    jt = skeleton.joints[j]
    R = Rp @ matrix_from_wxyz(jt.rest_rotation)
    t = Rp @ np.asarray(jt.offset, dtype=float) + tp
    dofs = np.nonzero(np.asarray(skeleton.dof_joint) == j)[0]
    out = []
    for d in dofs:
        out.append((int(d), R.copy(), t.copy()))
        a = np.asarray(skeleton.dof_axis[d], dtype=float)
        if skeleton.dof_is_translation[d]:
            t = t + R @ a * pose[d]
        else:
            R = R @ _rot(a, pose[d])
    return out, R, t


def _davenport(L, axes, current, lower, upper):
    """Angles (3,) with ``L = Rot(a1,q1) Rot(a2,q2) Rot(a3,q3)``: the in-limit solution nearest
    ``current`` (or the least violating one)."""
    axes = np.asarray(axes, dtype=float)
    if abs(axes[0] @ axes[1]) > 1e-9 or abs(axes[1] @ axes[2]) > 1e-9:
        raise SolverError("two_bone: the root joint's DOF axes must be consecutively orthogonal "
                          f"(got {axes.tolist()}) to be decomposed exactly")
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        q = Rotation.from_matrix(L).as_davenport(axes, "intrinsic")
    lam = np.arccos(np.clip(axes[0] @ axes[2], -1, 1))
    cands = [q]
    for c2 in (np.pi - q[1], -q[1], 2 * lam - q[1], np.pi - 2 * lam - q[1]):
        cands.append(np.array([q[0] + np.pi, c2, q[2] + np.pi]))
    finite = bool(np.all(np.isfinite(lower)) and np.all(np.isfinite(upper)))
    shifts = (np.array(list(np.ndindex(3, 3, 3))) - 1) * 2 * np.pi if finite else np.zeros((1, 3))
    good = []
    for c in cands:
        c = (c + np.pi) % (2 * np.pi) - np.pi
        M = _rot(axes[0], c[0]) @ _rot(axes[1], c[1]) @ _rot(axes[2], c[2])
        if np.abs(M - L).max() < 1e-9:
            good.append(c + shifts)  # +-2pi variants may fit the limits better
    good = np.concatenate(good) if good else np.array([q])
    if not finite:
        # open limits: the solution nearest the current angles, modulo 2pi
        good = good + 2 * np.pi * np.round((current - good) / (2 * np.pi))
    viol = np.sum(np.maximum(lower - good, 0) + np.maximum(good - upper, 0), axis=1)
    dist = np.sum(np.abs(good - current), axis=1)
    best = np.lexsort((dist, np.round(viol, 12)))[0]
    return good[best], viol[best] > 1e-12


def two_bone(skeleton, pose, root, mid, target, site=None, joint=None, point=None, pole=None,
             swivel=None, softness=0.0, hinge=None):
    """Place an effector on ``target`` with root (3-DOF ball) and mid (hinge) joints, exactly.

    Parameters
    ----------
    skeleton : Skeleton
    pose : array_like, shape (D,)
        Start pose; only the root's DOFs and the mid joint's hinge DOF change.
    root, mid : str
        Root joint (e.g. ``right_shoulder``, three rotation DOFs with consecutively orthogonal
        axes) and middle joint (``right_elbow``) carrying the hinge.
    target : array_like, shape (3,)
        World target of the effector, metres.
    site, joint, point : optional
        The effector: a site, or a point on a joint downstream of ``mid``; default the origin of
        ``mid``'s first child joint (the wrist / ankle centre).
    pole : array_like, shape (3,), optional
        World point the middle joint bends toward (the elbow lies in the plane root-target-pole).
    swivel : float, optional
        Instead of a pole: angle (radians) of the middle joint about the root-target axis, 0 with
        the middle joint lowest (toward world -Z). Neither given: keep the current bending plane.
    softness : float
        Metres before full extension where the soft-IK ease starts (0: exact).
    hinge : str, optional
        The mid joint's hinge DOF name (default its ``flexion`` DOF, else its first rotation DOF).

    Returns
    -------
    pose : ndarray, shape (D,)
    info : dict
        ``reachable`` (bool: the distance is attainable), ``limited`` (bool: a limit clipped the
        answer), ``hinge_angle`` (rad), ``distance`` (attained root-effector distance, m).
    """
    pose = check_finite(pose, "pose").copy()
    if pose.shape != (len(skeleton.dofs),):
        raise SolverError(f"two_bone: pose shape {pose.shape} is not ({len(skeleton.dofs)},)")
    target = check_finite(target, "target")
    r, m = _joint(skeleton, root), _joint(skeleton, mid)
    dof_joint = np.asarray(skeleton.dof_joint)
    root_dofs = [d for d in np.nonzero(dof_joint == r)[0] if not skeleton.dof_is_translation[d]]
    if len(root_dofs) != 3:
        raise SolverError(f"two_bone: root joint {skeleton.joint_names[r]!r} needs 3 rotation DOFs, "
                          f"has {len(root_dofs)}")
    mid_dofs = np.nonzero(dof_joint == m)[0]
    if hinge is None:
        names = [skeleton.dofs[d].split(".", 1)[1] for d in mid_dofs]
        h = int(mid_dofs[names.index("flexion")]) if "flexion" in names else int(mid_dofs[0])
    else:
        full = f"{skeleton.joint_names[m]}.{hinge}"
        if full not in skeleton.dofs:
            raise unknown_name("DOF", full, [skeleton.dofs[d] for d in mid_dofs], where="two_bone.hinge")
        h = list(skeleton.dofs).index(full)
    # effector: a point on a joint below mid
    if site is not None:
        if site not in skeleton.sites:
            raise unknown_name("site", site, list(skeleton.sites), where="two_bone")
        s = skeleton.sites[site]
        ej, ep = _joint(skeleton, s.joint), np.asarray(s.offset, dtype=float)
    elif joint is not None:
        ej, ep = _joint(skeleton, joint), np.zeros(3) if point is None else check_finite(point, "point")
    else:
        kids = [i for i, p in enumerate(skeleton.parents) if p == m]
        if not kids:
            raise SolverError(f"two_bone: {skeleton.joint_names[m]!r} has no child; give site= or joint=")
        ej, ep = kids[0], np.zeros(3)

    W = np.asarray(skeleton.fk(pose), dtype=float)
    before_r, _, _ = _frames_before(skeleton, pose, r, W)
    R0, S = before_r[0][1], before_r[0][2]
    Wr = W[r, :3, :3]
    before_m, _, _ = _frames_before(skeleton, pose, m, W)
    hb = [b for b in before_m if b[0] == h][0]
    HR, Hp = hb[1], hb[2]
    a = np.asarray(skeleton.dof_axis[h], dtype=float)
    E = W[ej, :3, :3] @ ep + W[ej, :3, 3]
    w0 = _rot(a, -pose[h]) @ (HR.T @ (E - Hp))
    u = Wr.T @ (Hp - S)
    R_rH = Wr.T @ HR
    ut = R_rH.T @ u
    wpar = a * (a @ w0)
    A = ut @ wpar
    B = ut @ (w0 - wpar)
    C = ut @ np.cross(a, w0)
    dist_t = float(np.linalg.norm(target - S))
    n_u, n_w = float(u @ u), float(w0 @ w0)
    # reach range over the hinge angle: d² = |u|² + |w|² + 2 (A + ρ cos(θ - φ))
    rho = float(np.hypot(B, C))
    d_max = np.sqrt(max(n_u + n_w + 2 * (A + rho), 0.0))
    d_min = np.sqrt(max(n_u + n_w + 2 * (A - rho), 0.0))
    d = soften(dist_t, d_max, float(softness))
    reachable = d_min - 1e-12 <= dist_t <= d_max + 1e-12
    d = float(np.clip(d, d_min, d_max))
    K = (d * d - n_u - n_w) / 2.0 - A
    phi = np.arctan2(C, B)
    c = np.clip(K / rho, -1.0, 1.0) if rho > 1e-15 else 1.0
    delta = np.arccos(c)
    lo, hi = skeleton.lower[h], skeleton.upper[h]
    cands = []
    for th in (phi + delta, phi - delta):
        for k in (-1, 0, 1):
            cands.append(th + 2 * np.pi * k)
    cands = np.array(cands)
    viol = np.maximum(lo - cands, 0) + np.maximum(cands - hi, 0)
    order = np.lexsort((np.abs(cands - pose[h]), np.round(viol, 12)))
    theta = float(cands[order[0]])
    limited = bool(viol[order[0]] > 1e-12)
    theta = float(np.clip(theta, lo, hi))
    pose[h] = theta

    # root rotation: effector onto the target direction, middle joint toward the pole
    e_vec = u + R_rH @ (_rot(a, theta) @ w0)
    L_cur = R0.T @ Wr
    t_dir = target - S
    t_loc = R0.T @ t_dir
    if np.linalg.norm(t_loc) < 1e-12:
        raise SolverError("two_bone: target coincides with the root joint centre")
    t_hat = t_loc / np.linalg.norm(t_loc)
    if pole is not None:
        p_loc = R0.T @ (check_finite(pole, "pole") - S)
    elif swivel is not None:
        down = R0.T @ np.array([0.0, 0.0, -1.0])
        ref = down - (down @ t_hat) * t_hat
        if np.linalg.norm(ref) < 1e-9:
            ref = R0.T @ np.array([1.0, 0.0, 0.0])
            ref = ref - (ref @ t_hat) * t_hat
        ref /= np.linalg.norm(ref)
        p_loc = np.cos(swivel) * ref + np.sin(swivel) * np.cross(t_hat, ref)
    else:
        p_loc = L_cur @ u  # keep the current bending plane: the current mid position
    p_perp = p_loc - (p_loc @ t_hat) * t_hat
    e_hat = e_vec / np.linalg.norm(e_vec)
    n_vec = u - (u @ e_hat) * e_hat
    if np.linalg.norm(p_perp) < 1e-12 or np.linalg.norm(n_vec) < 1e-12:
        # straight limb or pole on the axis: only the direction matters; minimal rotation
        cur = L_cur @ e_hat
        p_perp = np.cross(t_hat, np.cross(cur, t_hat))
        if np.linalg.norm(p_perp) < 1e-12:
            p_perp = np.cross(t_hat, [1.0, 0.0, 0.0])
            if np.linalg.norm(p_perp) < 1e-9:
                p_perp = np.cross(t_hat, [0.0, 1.0, 0.0])
        if np.linalg.norm(n_vec) < 1e-12:
            n_vec = np.cross(e_hat, [1.0, 0.0, 0.0])
            if np.linalg.norm(n_vec) < 1e-9:
                n_vec = np.cross(e_hat, [0.0, 1.0, 0.0])
    p_hat = p_perp / np.linalg.norm(p_perp)
    n_hat = n_vec / np.linalg.norm(n_vec)
    Fd = np.stack([t_hat, p_hat, np.cross(t_hat, p_hat)], 1)
    Fe = np.stack([e_hat, n_hat, np.cross(e_hat, n_hat)], 1)
    L = Fd @ Fe.T
    axes = [np.asarray(skeleton.dof_axis[d], dtype=float) for d in root_dofs]
    q, lim = _davenport(L, axes, pose[root_dofs], skeleton.lower[root_dofs], skeleton.upper[root_dofs])
    limited |= bool(lim)
    pose[root_dofs] = np.clip(q, skeleton.lower[root_dofs], skeleton.upper[root_dofs])
    return pose, {"reachable": bool(reachable), "limited": limited, "hinge_angle": theta, "distance": d}


def solve_two_bone(skeleton, tasks, pose=None, dofs=None, max_iterations=None, root=None, mid=None,
                   pole=None, swivel=None, softness=0.0, tolerance=None):
    """:func:`kinematics.ik.solve` with ``method="two_bone"``: one Position task.

    The middle joint defaults to the parent of the effector's joint and the root to its parent
    (a hand site on the wrist: elbow and shoulder).
    """
    from .tasks import Position, Task

    if isinstance(tasks, Task):
        tasks = [tasks]
    tasks = list(tasks)
    if len(tasks) != 1 or not isinstance(tasks[0], Position):
        raise SolverError("two_bone: exactly one Position task is supported "
                          f"(got {[type(t).__name__ for t in tasks]})")
    if dofs is not None:
        raise SolverError("two_bone: dofs= does not apply (the root's and the hinge's DOFs move)")
    t = tasks[0]
    pose0 = np.asarray(skeleton.defaults if pose is None else pose, dtype=float)
    t.bind(skeleton, np.atleast_2d(pose0))
    if t.batch != 1:
        raise SolverError("two_bone: batched targets are not supported; loop or use method='dls'")
    ej = t.joint
    m = _joint(skeleton, mid) if mid is not None else int(skeleton.parents[ej])
    r = _joint(skeleton, root) if root is not None else int(skeleton.parents[m])
    if m < 0 or r < 0:
        raise SolverError("two_bone: the effector needs a parent and a grandparent joint")
    out, info = two_bone(skeleton, pose0, r, m, t.target, joint=ej, point=t.point, pole=pole,
                         swivel=swivel, softness=softness)
    W = np.asarray(skeleton.fk(out))
    x = W[ej, :3, :3] @ t.point + W[ej, :3, 3]
    res = float(np.linalg.norm(t.target - x))
    tol = t.tolerance if tolerance is None else float(tolerance)
    reached = res <= tol
    why = "" if reached else ("limits" if info["limited"] else "unreachable")
    return IKResult(pose=out, residuals={t.name: res}, iterations=1, reached=reached, why=why,
                    method="two_bone", limits="clamped (analytic)",
                    dofs=tuple(skeleton.dofs[d] for d in skeleton.dof_indices_of_joints([r, m])))
