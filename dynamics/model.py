"""The figure as a MuJoCo model: :class:`FigureModel` and :func:`build_model`, the public entry.

It ties together three modules with one job each: :mod:`dynamics.pose_map` (the ``qpos`` /
``qvel`` layout and the pose <-> ``qpos`` maps), :mod:`dynamics.mjcf` (the MJCF text: bodies,
geoms, inertials, soles, contacts, actuators) and :mod:`dynamics.servo` (servo gains from
effective inertia, and their stability bound).

Building is two compiles. The first has every contact and unit gains: it measures each actuated
DOF's effective inertia at the default pose and the body pairs whose geoms already touch at the
default pose or in ``exclude_poses`` (default for a figure: its ``relaxed_stand`` library pose,
where the forearms rest on the thighs). Those pairs, plus parent / child and sibling bodies, get
no contact: overlapping volumes at the shoulders or spine, or a forearm resting 3 mm into a
thigh, would otherwise push the figure apart with large contact forces. The second compile has
the final servo gains and passive damping.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path

import mujoco
import numpy as np

from kinematics.errors import KinetoscopeError, LimitError, ShapeError, SkeletonError

from .mjcf import (
    adjacent_pairs,
    collect_segments,
    mjcf_text,
    sole_joints,
    touching_pairs,
)
from .pose_map import PoseMap
from .servo import (
    Gains,
    StabilityReport,
    check_gain_arrays,
    check_servos,
    effective_inertia,
    override_gains,
    servo_gains,
    stability_bound,
)

__all__ = ["FigureModel", "build_model", "Gains", "StabilityReport", "stability_bound"]


class FigureModel:
    """A figure (or bare skeleton) compiled to MuJoCo, with index maps both ways.

    Build it with :func:`build_model`. Attributes: ``model`` (``mujoco.MjModel``), ``data``
    (``mujoco.MjData``), ``skeleton``, ``figure`` (or None), ``dofs`` (our DOF names, ``(D,)``),
    ``actuated_dofs`` (the DOFs with a servo, ``(A,)``), ``gains`` (:class:`Gains`),
    ``body_ids`` (joint name -> MuJoCo body id), ``site_ids`` (site name -> id),
    ``free_root`` (bool), ``pose_map`` (:class:`~dynamics.pose_map.PoseMap`: the ``qpos`` /
    ``qvel`` addresses).
    """

    def __init__(self, skeleton, figure=None, *, timestep: float = 0.002, servo_frequency: float = 6.0,
                 servo_damping_ratio: float = 1.0, passive_damping_ratio: float = 2.0,
                 armature: float = 1e-2, gains: Mapping[str, tuple[float, float]] | None = None,
                 floor: bool = True, self_collision: bool = True, friction: float = 1.0,
                 free_root: bool | None = None, gravity=(0.0, 0.0, -9.81), exclude_poses=None,
                 soles: bool = True):
        if not np.isfinite(timestep) or timestep <= 0:
            raise LimitError(f"timestep: {timestep!r} s is not a positive finite number of seconds")
        for name, v in (("servo_frequency", servo_frequency), ("servo_damping_ratio", servo_damping_ratio),
                        ("passive_damping_ratio", passive_damping_ratio), ("armature", armature)):
            if not np.isfinite(v) or v < 0 or (name == "servo_frequency" and v == 0):
                raise LimitError(f"{name}: {v!r} must be a finite number >= 0"
                                 + (" and > 0" if name == "servo_frequency" else ""))
        self.skeleton = skeleton
        self.figure = figure
        self.timestep = float(timestep)
        self.servo_frequency = float(servo_frequency)
        self.servo_damping_ratio = float(servo_damping_ratio)
        self.passive_damping_ratio = float(passive_damping_ratio)
        self._armature = float(armature)
        self.floor = bool(floor)
        self.self_collision = bool(self_collision)
        self.friction = float(friction)
        self.gravity = check_finite_vec(gravity, "gravity")
        self.dofs = tuple(skeleton.dofs)
        self.pose_map = pm = PoseMap(skeleton, free_root)
        self.root_name = pm.root_name
        self.free_root = pm.free_root
        self.actuated_dofs = pm.actuated_dofs
        # the qpos / qvel addresses live in one place, fm.pose_map (public; no private aliases)
        self._segments = collect_segments(skeleton, figure)
        self.soles = bool(soles)
        self._sole_joints = sole_joints(figure, self.soles)
        # Phase 1: compile with all contacts and unit gains to measure inertia and rest contacts.
        self._excludes: list[tuple[str, str]] = adjacent_pairs(skeleton)
        self._gain_values = None
        model0 = mujoco.MjModel.from_xml_string(self._mjcf())
        data0 = mujoco.MjData(model0)
        self._index(model0)
        for pose in self._exclusion_poses(exclude_poses):
            data0.qpos[:] = self.to_qpos(pose)
            mujoco.mj_forward(model0, data0)
            self._excludes += touching_pairs(model0, data0, self._excludes)
        data0.qpos[:] = self.to_qpos(self._defaults())
        mujoco.mj_forward(model0, data0)
        inertia = effective_inertia(model0, data0, pm.act_dofadr)
        kp, kv, damping = servo_gains(inertia, self.servo_frequency, self.servo_damping_ratio,
                                      self.passive_damping_ratio)
        override_gains(kp, kv, gains, self.actuated_dofs)
        self._gain_values = (kp, kv, damping)
        self.gains = Gains(inertia=inertia, kp=kp.copy(), kv=kv.copy(), damping=damping,
                           armature=np.full(len(kp), self._armature))
        # Phase 2: the final model.
        self.model = mujoco.MjModel.from_xml_string(self._mjcf())
        self.data = mujoco.MjData(self.model)
        self._index(self.model)
        self.reset()

    # ------------------------------------------------------------------ construction helpers
    def _defaults(self) -> np.ndarray:
        return np.asarray(self.skeleton.defaults, dtype=float)

    def _exclusion_poses(self, exclude_poses) -> list[np.ndarray]:
        """The default pose, plus ``exclude_poses`` or (for a figure) its relaxed stand."""
        out = [self._defaults()]
        if exclude_poses is None:
            if self.figure is not None and hasattr(self.figure, "pose"):
                try:
                    out.append(np.asarray(self.figure.pose("relaxed_stand"), dtype=float))
                except KinetoscopeError:  # no pose library: the default pose alone
                    pass
        else:
            for k, p in enumerate(exclude_poses):
                p = np.asarray(p, dtype=float)
                if p.shape != (len(self.dofs),) or not np.all(np.isfinite(p)):
                    raise ShapeError(f"exclude_poses[{k}]: shape {p.shape} is not a finite ({len(self.dofs)},) pose")
                out.append(p)
        return out

    def _mjcf(self) -> str:
        return mjcf_text(self.skeleton, self.pose_map, qpos0=self.to_qpos(self._defaults()),
                         segments=self._segments, soles=self._sole_joints, excludes=self._excludes,
                         gains=self._gain_values, armature=self._armature, timestep=self.timestep,
                         gravity=self.gravity, friction=self.friction, self_collision=self.self_collision,
                         floor=self.floor)

    def _index(self, model):
        # the layout computed before compiling must be MuJoCo's (a cheap self-check)
        pm = self.pose_map
        for i in pm.hinge:
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, self.dofs[i])
            if model.jnt_qposadr[jid] != pm.qadr[i] or model.jnt_dofadr[jid] != pm.vadr[i]:
                raise SkeletonError(f"internal: qpos layout mismatch at DOF {self.dofs[i]!r}")
        if model.nq != pm.nq or model.nv != pm.nv:
            raise SkeletonError(f"internal: nq/nv {model.nq}/{model.nv} != {pm.nq}/{pm.nv}")
        self.body_ids = {j.name: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, j.name)
                         for j in self.skeleton.joints}
        self.site_ids = {n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, n) for n in self.skeleton.sites}
        self.contact_bodies = tuple(j.name for j in self.skeleton.joints if self._segments.get(j.name)) \
            if self.floor else ()

    # ------------------------------------------------------------------------------ public API
    @property
    def nq(self) -> int:
        """Length of ``qpos``."""
        return self.pose_map.nq

    @property
    def nv(self) -> int:
        """Length of ``qvel``."""
        return self.pose_map.nv

    @property
    def root_dofs(self) -> tuple:
        """Our DOF names carried by the free joint (empty without a free root)."""
        return tuple(self.dofs[i] for i in self.pose_map.root_dofs) if self.free_root else ()

    def reset(self, pose=None) -> None:
        """Reset ``data`` to ``pose`` (``(D,)``, default: the skeleton's defaults) at rest, time 0."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = self.to_qpos(self._defaults() if pose is None else pose)
        mujoco.mj_forward(self.model, self.data)

    def to_qpos(self, poses) -> np.ndarray:
        """Our poses to MuJoCo ``qpos`` (:meth:`dynamics.pose_map.PoseMap.to_qpos`).

        Parameters
        ----------
        poses : array_like, shape (F, D) or (D,)
            Poses over :attr:`dofs` (radians / metres).

        Returns
        -------
        ndarray, shape (F, nq) or (nq,)
            ``qpos``; with a free root, ``qpos[0:3]`` is the pelvis position and ``qpos[3:7]`` its
            quaternion, w first.
        """
        return self.pose_map.to_qpos(poses)

    def from_qpos(self, qpos, unwrap: bool = True) -> np.ndarray:
        """MuJoCo ``qpos`` back to our poses (:meth:`dynamics.pose_map.PoseMap.from_qpos`).

        Parameters
        ----------
        qpos : array_like, shape (F, nq) or (nq,)
        unwrap : bool
            Unwrap the root's Euler angles along frames (no 2 pi jumps in a time series).

        Returns
        -------
        ndarray, shape (F, D) or (D,)
            Poses; the root's angles come from the free joint's quaternion (a different but
            equivalent triple at the Euler singularity, pitch = +-90 degrees).
        """
        return self.pose_map.from_qpos(qpos, unwrap)

    def qvel_from_qpos(self, qpos, dt: float) -> np.ndarray:
        """Backward-difference velocities on the manifold (:meth:`dynamics.pose_map.PoseMap.qvel_from_qpos`).

        Parameters
        ----------
        qpos : ndarray, shape (F, nq)
        dt : float
            Seconds between frames.

        Returns
        -------
        ndarray, shape (F, nv)
            ``v_0`` repeats ``v_1`` (a one-frame clip has zero velocity).
        """
        return self.pose_map.qvel_from_qpos(qpos, dt)

    def check_gains(self, timestep: float | None = None, kp=None, kv=None, *, fix: bool = False,
                    safety: float = 0.5) -> StabilityReport:
        """Check every servo against the explicit-stiffness bound; raise or lower ``kp``.

        The bound and the rule are :func:`dynamics.servo.check_servos`'s.

        Parameters
        ----------
        timestep : float, optional
            Seconds; default the model's.
        kp, kv : array_like, shape (A,), optional
            Gains to check; default the model's current actuator gains.
        fix : bool
            Lower a violating ``kp`` to ``I (safety * bound)^2 / 4`` (well inside the bound) and
            write it into the model, instead of raising.
        safety : float
            Fraction of the bound allowed (0.5: half the theoretical limit).

        Returns
        -------
        StabilityReport

        Raises
        ------
        SimulationError
            If a joint violates the bound and ``fix`` is False; the message names the joint, its
            ``sqrt(kp/I)`` and the bound.
        """
        h = self.model.opt.timestep if timestep is None else timestep
        gp, bp = self.model.actuator_gainprm, self.model.actuator_biasprm
        kv = -bp[:, 2] if kv is None else kv
        report = check_servos(self.actuated_dofs, self.gains.inertia + 0.0,  # armature is already inside M
                              self.model.dof_damping[self.pose_map.act_dofadr], gp[:, 0] if kp is None else kp, kv, h,
                              fix=fix, safety=safety)
        if report.fixed:
            self.set_gains(report.kp, kv)
        return report

    def set_gains(self, kp, kv) -> None:
        """Write servo gains into the compiled model (``(A,)`` arrays, N m/rad and N m s/rad)."""
        kp, kv = check_gain_arrays(kp, kv, self.actuated_dofs)
        self.model.actuator_gainprm[:, 0] = kp
        self.model.actuator_biasprm[:, 1] = -kp
        self.model.actuator_biasprm[:, 2] = -kv
        self._gain_values = (kp.copy(), kv.copy(), self._gain_values[2])
        self.gains = dataclasses.replace(self.gains, kp=kp.copy(), kv=kv.copy())

    def xml(self, path: str | Path | None = None) -> str:
        """The model as MJCF text; written to ``path`` (atomically) when given."""
        text = self._mjcf()
        if path is not None:
            p = Path(path)
            tmp = p.with_name(p.name + ".tmp")
            tmp.write_text(text, encoding="utf-8")
            tmp.replace(p)
        return text

    def joint_positions(self, qpos) -> np.ndarray:
        """World positions of every skeleton joint by ``mj_kinematics``.

        Parameters
        ----------
        qpos : array_like, shape (F, nq) or (nq,)

        Returns
        -------
        ndarray, shape (F, J, 3) or (J, 3)
            In skeleton joint order (MuJoCo body frame origins = our joint centres).
        """
        q = np.asarray(qpos, dtype=float)
        single = q.ndim == 1
        q = np.atleast_2d(q)
        ids = np.array([self.body_ids[j.name] for j in self.skeleton.joints])
        out = np.empty((len(q), len(ids), 3))
        d = mujoco.MjData(self.model)
        for f in range(len(q)):  # MuJoCo's kinematics is one pose at a time
            d.qpos[:] = q[f]
            mujoco.mj_kinematics(self.model, d)
            out[f] = d.xpos[ids]
        return out[0] if single else out


def check_finite_vec(v, field: str) -> np.ndarray:
    """``v`` as a finite float 3-vector, or :class:`ShapeError` naming ``field``."""
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ShapeError(f"{field}: {v!r} is not a finite 3-vector")
    return a


def build_model(figure, **options) -> FigureModel:
    """Compile a figure (``figures.human.build()``) or a bare ``Skeleton`` to MuJoCo.

    Parameters
    ----------
    figure : Figure or Skeleton
        A figure (with segments: geoms, masses, inertias) or a skeleton alone (then every body
        gets a small placeholder mass and no geoms).
    **options
        Passed to :class:`FigureModel`: ``timestep`` (s, 0.002), ``servo_frequency`` (Hz, 6),
        ``servo_damping_ratio`` (1), ``passive_damping_ratio`` (2), ``armature`` (kg m^2, 0.01),
        ``gains`` ({dof: (kp, kv)} overrides), ``floor`` (True), ``self_collision`` (True),
        ``friction`` (1), ``free_root`` (auto), ``gravity`` (m/s^2), ``exclude_poses`` (poses
        whose touching body pairs get no contact; default the figure's ``relaxed_stand``),
        ``soles`` (True: a flat collision box under each foot ellipsoid, see
        :func:`dynamics.ground.sole_boxes`).

    Returns
    -------
    FigureModel
        ``.model``, ``.data``, ``.to_qpos(poses)``, ``.from_qpos(qpos)``, ``.xml(path)``.
    """
    from .bounds import check_options
    check_options(options)
    if hasattr(figure, "skeleton") and hasattr(figure, "segments"):
        return FigureModel(figure.skeleton, figure, **options)
    if hasattr(figure, "dofs") and hasattr(figure, "joints"):
        return FigureModel(figure, None, **options)
    raise SkeletonError(f"build_model: expected a Figure or a Skeleton, got {type(figure).__name__}")
