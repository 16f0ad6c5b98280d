"""The surface figure: one continuous skin around the segment volumes, and its skinning.

Build (:func:`build_skin`)
    The skin is the zero level set of the union of the segment volumes
    (:func:`figures.geometry.segment_sdf`), sampled on a regular grid and meshed by marching
    cubes (scikit-image), then Taubin-smoothed (trimesh; smoothing without shrinking). Segments
    that meet at a joint are blended smoothly (a polynomial smooth minimum) only *near that
    joint*: a global smooth union would web the arms to the torso. Chained ellipsoids (the spine,
    foot and toes) are joined by a loft of their cross-sections, so the torso is one smooth column
    rather than a stack of discs. The skin is meshed with the arms spread
    (:data:`DEFAULT_BUILD_POSE`), so hanging hands do not fuse with the thighs, and carried back to
    the rest pose by dual-quaternion skinning. The grid pitch is chosen from a coarse pass so the
    skin has about ``target_vertices`` vertices. Builds are cached in memory, keyed by the
    figure's rest geometry and the build options.

Weights
    Each vertex is weighted to the joints whose segment volumes it is near (inverse distance to
    each volume's surface), diffused over the mesh (so weights follow the surface), cut to the
    four largest and normalised to sum to one.

Deformation (:meth:`Skin.deform`)
    ``world_transforms (F, J, 4, 4) -> vertices (F, V, 3)`` for all frames at once.
    ``method="lbs"``: linear blend skinning, computed as one dense matrix product
    ``(3F, 4K) @ (4K, V)`` over the K influencing joints (any affine transforms);
    ``method="dqs"``: dual-quaternion skinning (Kavan et al. 2007; rigid transforms only), which
    keeps the section of twisted joints where LBS collapses it (the "candy wrapper"). Both are
    written as displacements from the rest skin, and joints whose transform equals the bind
    transform get an exact identity, so the rest pose gives the rest skin bit for bit.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import trimesh
from skimage.measure import marching_cubes

from kinematics import validate
from kinematics.errors import ShapeError, unknown_name
from kinematics.kernels import skinning_module, split_range
from kinematics.rotations import quat_from_matrix, quat_multiply
from kinematics.validate import check_shape

from .geometry import rest_transforms, segment_arrays, segment_sdf

__all__ = ["Skin", "SKIN_METHODS", "DEFAULT_BUILD_POSE", "build_skin", "clear_skin_cache", "smooth_min"]

#: Valid ``method`` values of :meth:`Skin.deform`.
SKIN_METHODS = ("lbs", "dqs")
MAX_INFLUENCES = 4
_DQS_BLOCK = 4  # frames per dual-quaternion block
_WEIGHT_FLOOR = 0.01  # influences below 1 % are dropped (continuously)


# ------------------------------------------------------------------------------------------
# the skin object
# ------------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Skin:
    """A skinned surface: rest vertices, triangles, four weighted joints per vertex.

    Attributes
    ----------
    vertices : ndarray, shape (V, 3)
        Rest-pose skin, world frame, metres (read-only).
    faces : ndarray, shape (T, 3)
        Triangles (outward winding); one closed, connected surface.
    joints : ndarray, shape (V, 4), int
        Influencing joint indices (into ``joint_names``), largest weight first.
    weights : ndarray, shape (V, 4)
        Their weights: >= 0, each row sums to 1 (unused slots have weight 0).
    bind : ndarray, shape (J, 4, 4)
        Joint world transforms at the rest pose the skin was built in.
    joint_names : tuple of str
        The skeleton's joint names.
    skeleton : object, optional
        The skeleton (for :meth:`deform_poses`).
    """

    vertices: np.ndarray
    faces: np.ndarray
    joints: np.ndarray
    weights: np.ndarray
    bind: np.ndarray
    joint_names: tuple
    skeleton: object = None

    def __post_init__(self):
        v = self.vertices
        n = len(v)
        if self.joints.shape != (n, MAX_INFLUENCES) or self.weights.shape != (n, MAX_INFLUENCES):
            raise ShapeError(f"skin: joints {self.joints.shape} / weights {self.weights.shape} "
                             f"must both be ({n}, {MAX_INFLUENCES})")
        # Precomputed once: the influencing joints and the dense (V, K) weight matrix.
        used = np.unique(self.joints[self.weights > 0])
        dense = np.zeros((n, len(used)))
        col = np.minimum(np.searchsorted(used, self.joints), len(used) - 1)  # weight-0 slots add 0
        np.add.at(dense, (np.repeat(np.arange(n), MAX_INFLUENCES), col.ravel()), self.weights.ravel())
        homog = np.concatenate([v, np.ones((n, 1))], axis=1)
        # LBS as one matrix product: A[v, 4k + d] = w[v, k] * p~[v, d].
        lbs = (dense[:, :, None] * homog[:, None, :]).reshape(n, 4 * len(used))
        object.__setattr__(self, "_used", used)
        object.__setattr__(self, "_dense", dense)
        object.__setattr__(self, "_lbs_t", np.ascontiguousarray(lbs.T))
        # DQS groups vertices by their dominant joint (its quaternion fixes the sign of the
        # others); build_skin stores vertices sorted by it, so each group is one slice.
        dom = np.searchsorted(used, self.joints[:, 0])
        order = np.argsort(dom, kind="stable")
        bounds = np.searchsorted(dom[order], np.arange(len(used) + 1))
        object.__setattr__(self, "_dq_order", None if np.array_equal(order, np.arange(n)) else order)
        object.__setattr__(self, "_dq_groups", [(k, int(bounds[k]), int(bounds[k + 1]))
                                                for k in range(len(used)) if bounds[k + 1] > bounds[k]])
        dense_t = np.ascontiguousarray(dense[order].T)
        object.__setattr__(self, "_dq_dense_t", dense_t)
        # (dominant joint a, other joint k, slice of group a) wherever group a has weight on k:
        # the only places a sign flip between a's and k's quaternions changes the blend.
        object.__setattr__(self, "_dq_pairs", [(a, kk, lo, hi) for a, lo, hi in self._dq_groups
                                               for kk in range(len(used))
                                               if kk != a and np.any(dense_t[kk, lo:hi] > 0)])
        object.__setattr__(self, "_dq_rest", np.ascontiguousarray(v[order].T))
        # the compiled kernels' tables: influences as columns of the used joints, C order
        object.__setattr__(self, "_k_joints", np.ascontiguousarray(col, dtype=np.int64))
        object.__setattr__(self, "_k_weights", np.ascontiguousarray(self.weights, dtype=np.float64))
        object.__setattr__(self, "_k_rest", np.ascontiguousarray(v, dtype=np.float64))
        for arr in (self.vertices, self.faces, self.joints, self.weights, self.bind):
            arr.flags.writeable = False

    # -- views ------------------------------------------------------------------------------

    @property
    def n_vertices(self) -> int:
        """Number of skin vertices V."""
        return len(self.vertices)

    @property
    def rest_mesh(self) -> trimesh.Trimesh:
        """The rest skin as a new trimesh (world frame, metres)."""
        return trimesh.Trimesh(np.array(self.vertices), np.array(self.faces), process=False)

    def dense_weights(self) -> np.ndarray:
        """Weights as a dense (V, J) matrix over all skeleton joints (rows sum to 1)."""
        out = np.zeros((self.n_vertices, len(self.joint_names)))
        out[:, self._used] = self._dense
        return out

    def posed_mesh(self, transforms, method: str = "lbs") -> trimesh.Trimesh:
        """The skin deformed by one pose's joint world transforms (J, 4, 4), as a trimesh."""
        t = check_shape(transforms, (4, 4), "transforms")
        if t.ndim != 3:
            raise ShapeError(f"transforms: shape {t.shape} is not (J, 4, 4)")
        return trimesh.Trimesh(self.deform(t, method), np.array(self.faces), process=False)

    # -- deformation ----------------------------------------------------------------------

    def deform_poses(self, poses, method: str = "lbs") -> np.ndarray:
        """Deform by poses (F, D) or (D,) in ``skeleton.dofs`` order: ``deform(skeleton.fk(poses))``."""
        if self.skeleton is None:
            raise ShapeError("skin: built without a skeleton; call deform(world_transforms) instead")
        return self.deform(self.skeleton.fk(np.asarray(poses, dtype=float)), method)

    def deform(self, world_transforms, method: str = "lbs", chunk: int | None = None) -> np.ndarray:
        """Skin vertices for many frames at once.

        Parameters
        ----------
        world_transforms : array_like, shape (F, J, 4, 4) or (J, 4, 4)
            Joint world transforms (``skeleton.fk(poses)``), rigid, metres.
        method : {"lbs", "dqs"}
            Linear blend or dual-quaternion skinning.
        chunk : int, optional
            Frames per block of the numpy twin (:meth:`_deform_numpy`); the compiled kernels
            need no blocks.

        Returns
        -------
        ndarray, shape (F, V, 3) or (V, 3)
            World vertex positions, metres, C-contiguous. The bind transforms give
            :attr:`vertices` exactly.

        Notes
        -----
        One compiled kernel per method (:mod:`kinematics.kernels`, compiled once per machine),
        over blocks of vertices, every frame per block, a vertex's four influences; it releases
        the GIL, and a large call is split by vertex ranges between the cores
        (:func:`kinematics.kernels.split_range`; the same numbers as one thread, bit for bit).
        """
        rel, single = self._check_world(world_transforms, method)
        validate.check_budget(24.0 * len(rel) * self.n_vertices,  # the (F, V, 3) float64 result
                              f"Skin.deform: {len(rel)} frames x {self.n_vertices} vertices")
        K = skinning_module()
        out = np.empty((len(rel), self.n_vertices, 3))
        if method == "lbs":
            table = rel[:, :, :3, :].copy()  # M - I: the kernel blends displacements
            table[:, :, [0, 1, 2], [0, 1, 2]] -= 1.0
            kernel = K.lbs
        else:
            kernel, table = K.dqs, self._dual_quaternions(rel)
        rest, joints, weights = self._k_rest, self._k_joints, self._k_weights
        split_range(lambda a, b: kernel(rest, joints, weights, table, out, a, b), self.n_vertices,
                    work=float(len(rel)) * self.n_vertices)
        return out[0] if single else out

    def _check_world(self, world_transforms, method):
        """(F, K, 4, 4) skinning matrices of the used joints, and whether one pose was given."""
        if method not in SKIN_METHODS:
            raise unknown_name("skinning method", method, SKIN_METHODS, where="Skin.deform(method=...)")
        t = check_shape(world_transforms, (4, 4), "world_transforms")
        single = t.ndim == 3
        if single:
            t = t[None]
        if t.ndim != 4 or t.shape[1] != len(self.joint_names):
            raise ShapeError(f"world_transforms: shape {np.shape(world_transforms)} is not "
                             f"(F, {len(self.joint_names)}, 4, 4) or ({len(self.joint_names)}, 4, 4)")
        return self._relative(t[:, self._used]), single  # exact identity at the bind pose

    def _dual_quaternions(self, rel: np.ndarray) -> np.ndarray:
        """(F, K, 8) unit dual quaternions (real wxyz, dual wxyz) of skinning matrices (F, K, 4, 4)."""
        q = quat_from_matrix(rel[..., :3, :3])  # canonical (w >= 0)
        identity = np.all(rel == np.eye(4), axis=(-2, -1))
        q[identity] = (1.0, 0.0, 0.0, 0.0)
        qe = 0.5 * quat_multiply(np.concatenate([np.zeros(q.shape[:-1] + (1,)), rel[..., :3, 3]], axis=-1), q)  # dual part 0.5 (0, t) (x) q
        return np.ascontiguousarray(np.concatenate([q, qe], axis=-1))

    def _deform_numpy(self, world_transforms, method: str = "lbs", chunk: int | None = None) -> np.ndarray:
        """The numpy twin of :meth:`deform` (the tests' oracle): one dense product per block of
        frames (LBS), or a dense dual-quaternion blend with the antipodal fix per group (DQS)."""
        rel, single = self._check_world(world_transforms, method)
        f = len(rel)
        validate.check_budget(24.0 * f * self.n_vertices, f"Skin.deform: {f} frames x {self.n_vertices} vertices")
        out = np.empty((f, self.n_vertices, 3))
        step = max(1, int(chunk if chunk is not None else (64 if method == "lbs" else 16)))
        for a in range(0, f, step):  # blocks of frames, each fully vectorised
            b = min(f, a + step)
            if method == "lbs":
                self._lbs_block(rel[a:b], out[a:b])
            else:
                self._dqs_block(rel[a:b], out[a:b])
        return out[0] if single else out

    def _relative(self, world: np.ndarray) -> np.ndarray:
        """Skinning matrices ``world @ bind^-1``; exactly I where world == bind."""
        bind = self.bind[self._used]
        inv = np.zeros_like(bind)
        rt = np.swapaxes(bind[:, :3, :3], -1, -2)
        inv[:, :3, :3] = rt
        inv[:, :3, 3] = -np.einsum("kij,kj->ki", rt, bind[:, :3, 3])
        inv[:, 3, 3] = 1.0
        rel = world @ inv
        same = np.all(world == bind, axis=(-2, -1))
        rel[same] = np.eye(4)
        return rel

    def _lbs_block(self, rel: np.ndarray, out: np.ndarray) -> None:
        f, k = rel.shape[:2]
        # Displacement matrices D = M - I (3 x 4 each), stacked to (3F, 4K): row 3f+c, column
        # 4k+d holds D_fk[c, d]. One product with the (4K, V) weighted rest points gives every
        # frame's displacement; the (F, 3, V) result keeps the final transpose cache-local.
        d = rel[:, :, :3, :].copy()
        d[:, :, [0, 1, 2], [0, 1, 2]] -= 1.0
        dcat = d.transpose(0, 2, 1, 3).reshape(3 * f, 4 * k)
        disp = dcat @ self._lbs_t  # (3F, V)
        np.add(self.vertices[None], disp.reshape(f, 3, -1).transpose(0, 2, 1), out=out)

    def _dqs_block(self, rel: np.ndarray, out: np.ndarray) -> None:
        f, k = rel.shape[:2]
        dq = self._dual_quaternions(rel)  # (F, K, 8)
        q = dq[..., :4]
        # One product blends every vertex's dual quaternions with all signs as they are ...
        blend = (dq.transpose(0, 2, 1).reshape(8 * f, k) @ self._dq_dense_t).reshape(f, 8, -1)
        # ... then antipodality: where joint k's quaternion lies in the other hemisphere from
        # the dominant joint a's, the vertices of group a took +w dq_k instead of -w dq_k.
        for a, kk, lo, hi in self._dq_pairs:
            flip = np.einsum("fi,fi->f", q[:, a], q[:, kk]) < 0.0
            if np.any(flip):
                fix = (2.0 * dq[flip, kk])[:, :, None] * self._dq_dense_t[kk, lo:hi]
                blend[flip, :, lo:hi] -= fix
        step = _DQS_BLOCK  # small blocks keep the component arrays in cache
        for f0 in range(0, f, step):
            f1 = min(f, f0 + step)
            self._dqs_apply(blend[f0:f1], out[f0:f1])

    def _dqs_apply(self, blend: np.ndarray, out: np.ndarray) -> None:
        """Move the rest points by blended, unnormalised dual quaternions (F, 8, V).

        With the blend ``(b, e)`` (real part ``b = (bw, bv)``, dual part ``e = (ew, ev)``) and
        ``q = b / |b|``, the rotation ``R p - p = 2 w (v x p) + 2 v x (v x p)`` and the translation
        ``2 (w ev - ew v + v x ev)`` share the factor ``2 / |b|^2``; with ``u = bv x p + ev`` the
        displacement is ``2 / |b|^2 (bw u + bv x u - ew bv)``. No square root, no normalised copies.
        """
        bw, bx, by, bz, ew, ex, ey, ez = (blend[:, i] for i in range(8))
        px, py, pz = self._dq_rest
        ux = by * pz - bz * py + ex
        uy = bz * px - bx * pz + ey
        uz = bx * py - by * px + ez
        scale = 2.0 / (bw * bw + bx * bx + by * by + bz * bz)
        res = (px + scale * (bw * ux + by * uz - bz * uy - ew * bx),
               py + scale * (bw * uy + bz * ux - bx * uz - ew * by),
               pz + scale * (bw * uz + bx * uy - by * ux - ew * bz))
        order = self._dq_order
        for c in range(3):
            if order is None:
                out[:, :, c] = res[c]
            else:
                out[:, order, c] = res[c]


# ------------------------------------------------------------------------------------------
# building the skin
# ------------------------------------------------------------------------------------------

def smooth_min(a, b, k) -> np.ndarray:
    """Polynomial smooth minimum of two distance fields, blend width ``k`` (>= 0, may vary).

    ``min(a, b) - max(k - |a - b|, 0)^2 / (4 k)``; equals ``min(a, b)`` where ``k = 0`` or the
    fields differ by more than ``k``; continuous in ``k``.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    k = np.asarray(k, dtype=float)
    h = np.maximum(k - np.abs(a - b), 0.0)
    return np.minimum(a, b) - np.where(k > 0, h * h / (4.0 * np.where(k > 0, k, 1.0)), 0.0)


_CACHE: dict[tuple, Skin] = {}
_CACHE_SIZE = 8  # skins kept in memory (a 20,000-vertex skin holds about 40 MB)


def clear_skin_cache() -> None:
    """Forget every cached skin build."""
    _CACHE.clear()


def _figure_key(figure, bind: np.ndarray) -> str:
    """A digest of everything the skin depends on: rest transforms and segment geometry."""
    h = hashlib.sha1(np.ascontiguousarray(bind).tobytes())
    for name, seg in figure.segments.items():
        start, end, radius, radii, shape = segment_arrays(seg)
        h.update(f"{name}|{seg.joint}|{shape}|{radius!r}".encode())
        h.update(np.concatenate([start, end, radii]).tobytes())
    return h.hexdigest()


#: Joint angles (radians, added to the rest pose) of the pose the skin is meshed in: the arms
#: spread 20 degrees so that they are not fused to the hips (names missing from a skeleton are
#: skipped). The finished skin is carried back to the rest pose by dual-quaternion skinning.
DEFAULT_BUILD_POSE = {"left_shoulder.pivot": float(np.radians(20.0)),
                      "right_shoulder.pivot": float(np.radians(20.0))}


def build_skin(figure, target_vertices: int = 12000, blend: float = 0.6, smoothing: int = 8,
               build_pose: Mapping[str, float] | None = None, cache: bool = True) -> Skin:
    """Build the figure's skin at its rest pose, with skinning weights.

    Parameters
    ----------
    figure : Figure
        The figure (``figures.human.build(...)``); its segment volumes and rest pose.
    target_vertices : int, optional
        Approximate vertex count (within about 10 %); 1,000 to 200,000.
    blend : float, optional
        Width of the smooth blend where segments meet at a joint, as a fraction of the smaller
        segment's radius (0 gives the plain union).
    smoothing : int, optional
        Taubin smoothing iterations after marching cubes.
    build_pose : mapping of str to float, optional
        DOF offsets from the rest pose (radians) to mesh the skin in; default
        :data:`DEFAULT_BUILD_POSE` (arms spread). ``{}`` meshes it at the rest pose itself.
    cache : bool, optional
        Reuse an earlier build with the same figure geometry and options (in memory).

    Returns
    -------
    Skin
        Rest vertices (V, 3), faces, four weighted joints per vertex, bind transforms.

    Raises
    ------
    ShapeError
        For a target outside 1,000..200,000 or a negative blend.
    """
    target = int(target_vertices)
    if not 1000 <= target <= 200_000:
        raise ShapeError(f"target_vertices: {target_vertices!r} must be between 1000 and 200000")
    if not np.isfinite(blend) or blend < 0:
        raise ShapeError(f"blend: {blend!r} must be a finite number >= 0")
    bind = rest_transforms(figure)
    skel = figure.skeleton
    gpose = np.array(skel.defaults, dtype=float)
    if build_pose is None:  # the default spreads the arms of skeletons that have them
        offsets = {k: v for k, v in DEFAULT_BUILD_POSE.items() if k in skel.dofs}
    else:  # a pose the caller gave must name real DOFs
        offsets = {k: build_pose[k] for k in build_pose}
    for name, value in sorted(offsets.items()):
        gpose[skel.dof_index(name)] += float(value)
    key = (_figure_key(figure, bind), target, float(blend), int(smoothing), gpose.tobytes())
    if cache and key in _CACHE:
        cached = _CACHE[key]
        if cached.skeleton is not skel:
            # Same geometry, another figure object: share the read-only arrays, bind this
            # figure's skeleton, and keep that one so repeated calls return the same skin.
            cached = Skin(cached.vertices, cached.faces, cached.joints, cached.weights,
                          cached.bind, cached.joint_names, skel)
            _CACHE[key] = cached
        return cached
    meshed_at = np.asarray(skel.fk(gpose), dtype=float)
    vols = _world_volumes(figure, meshed_at)
    # Pitch: a coarse pass counts vertices, then V ~ area / pitch^2 sets the final pitch.
    height = float(np.ptp(np.concatenate([v.lo for v in vols] + [v.hi for v in vols])[:, 2]))
    coarse = max(height / 70.0, 1e-3)
    n_coarse = len(_marching(vols, figure, coarse, blend)[0])
    pitch = coarse * np.sqrt(n_coarse / target)
    verts, faces = _marching(vols, figure, pitch, blend)
    mesh = trimesh.Trimesh(verts, faces, process=True)
    mesh = _largest_component(mesh)
    if smoothing > 0:
        trimesh.smoothing.filter_taubin(mesh, lamb=0.5, nu=0.53, iterations=int(smoothing))
    if mesh.volume < 0:
        mesh.invert()
    joints, weights = _weights(mesh, vols, len(bind))
    # Store vertices grouped by dominant joint (dual-quaternion blending works per group).
    perm = np.argsort(joints[:, 0], kind="stable")
    new_index = np.empty_like(perm)
    new_index[perm] = np.arange(len(perm))
    verts = np.array(mesh.vertices, dtype=float)[perm]
    faces = new_index[np.asarray(mesh.faces)]
    joints, weights = joints[perm], weights[perm]
    if not np.array_equal(meshed_at, bind):
        # Carry the skin from the pose it was meshed in back to the rest pose.
        carrier = Skin(verts, faces.copy(), joints.copy(), weights.copy(), meshed_at,
                       tuple(skel.joint_names))
        verts = carrier.deform(bind, method="dqs")
    skin = Skin(verts, faces, joints, weights, bind, tuple(skel.joint_names), skel)
    if cache:
        while len(_CACHE) >= _CACHE_SIZE:  # bounded: drop the oldest build
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = skin
    return skin


@dataclass
class _Volume:
    """One segment volume posed at rest: its SDF is evaluated in the joint frame."""

    name: str
    joint: int
    rot: np.ndarray      # (3, 3) joint world rotation
    origin: np.ndarray   # (3,) joint world origin
    start: np.ndarray
    end: np.ndarray
    radius: float
    radii: np.ndarray
    shape: str
    lo: np.ndarray       # (1, 3) world bounding box
    hi: np.ndarray

    def sdf(self, points_world: np.ndarray) -> np.ndarray:
        local = (points_world - self.origin) @ self.rot
        return segment_sdf(local, self.start, self.end, self.radius, self.radii, self.shape)

    @property
    def size(self) -> float:
        """Thickness: the radius, or an ellipsoid's smallest semi-axis."""
        return float(self.radius if self.shape != "ellipsoid" else np.min(self.radii))

    @property
    def extent(self) -> float:
        """Breadth: the radius, or an ellipsoid's largest semi-axis."""
        return float(self.radius if self.shape != "ellipsoid" else np.max(self.radii))


def _world_volumes(figure, bind: np.ndarray) -> list[_Volume]:
    skel = figure.skeleton
    out = []
    for name, seg in figure.segments.items():
        start, end, radius, radii, shape = segment_arrays(seg)
        if seg.joint not in skel.joint_names:
            raise unknown_name("joint", seg.joint, skel.joint_names, where=f"segment {name!r}")
        j = int(skel.joint_index(seg.joint))
        rot, origin = bind[j, :3, :3], bind[j, :3, 3]
        # Bounding box from the local extent (capsule: axis +- r; ellipsoid: centre +- radii).
        if shape == "ellipsoid":
            c = 0.5 * (start + end)
            lo_l, hi_l = c - radii, c + radii
        else:
            lo_l, hi_l = np.minimum(start, end) - radius, np.maximum(start, end) + radius
        corners = np.where(np.array(np.meshgrid(*[[0, 1]] * 3)).reshape(3, -1).T > 0, hi_l, lo_l)
        world = corners @ rot.T + origin
        out.append(_Volume(name, j, rot, origin, start, end, radius, radii, shape,
                           world.min(axis=0, keepdims=True), world.max(axis=0, keepdims=True)))
    if not out:
        raise ShapeError("figure.segments: empty; the skin needs at least one segment volume")
    return out


@dataclass
class _Loft:
    """The skin between two chained ellipsoid segments (spine, foot -> toes).

    Stacked ellipsoids leave a waist at every junction (a "Michelin man"); the skin instead
    follows a loft from one ellipsoid's centre to the next, its elliptic cross-section
    interpolated linearly between their equators, so the column is smooth.
    """

    rot: np.ndarray      # (3, 3) frame of the first ellipsoid (section axes)
    c0: np.ndarray       # (3,) world centres
    c1: np.ndarray
    r0: np.ndarray       # (3,) semi-axes of the two ellipsoids
    r1: np.ndarray
    lo: np.ndarray
    hi: np.ndarray

    def sdf(self, points_world: np.ndarray) -> np.ndarray:
        axis_w = self.c1 - self.c0
        length = float(np.linalg.norm(axis_w))
        ax = self.rot.T @ axis_w / length
        long = int(np.argmax(np.abs(ax)))
        i, j = [k for k in range(3) if k != long]
        q = (points_world - self.c0) @ self.rot
        t_raw = q @ ax / length
        t = np.clip(t_raw, 0.0, 1.0)
        off = q - (t * length)[..., None] * ax
        rx = (1 - t) * self.r0[i] + t * self.r1[i]
        ry = (1 - t) * self.r0[j] + t * self.r1[j]
        u, v = off[..., i], off[..., j]
        k0 = np.hypot(u / rx, v / ry)
        k1 = np.hypot(u / (rx * rx), v / (ry * ry))
        d_xy = np.where(k1 > 0, k0 * (k0 - 1.0) / np.where(k1 > 0, k1, 1.0), -np.minimum(rx, ry))
        d_ax = np.maximum(-t_raw, t_raw - 1.0) * length
        outside = np.hypot(np.maximum(d_xy, 0.0), np.maximum(d_ax, 0.0))
        return outside + np.minimum(np.maximum(d_xy, d_ax), 0.0)


def _lofts(vols: list[_Volume], figure) -> list[_Loft]:
    """Lofts between parent / child ellipsoid segments whose axes chain end to start."""
    parents = np.asarray(figure.skeleton.parents)
    out = []
    for b in vols:
        if b.shape != "ellipsoid" or parents[b.joint] < 0:
            continue
        for a in vols:
            if a.shape != "ellipsoid" or a.joint != parents[b.joint]:
                continue
            a_end = a.rot @ a.end + a.origin
            b_start = b.rot @ b.start + b.origin
            if np.linalg.norm(a_end - b_start) > max(a.size, b.size):
                continue
            c0 = a.rot @ (0.5 * (a.start + a.end)) + a.origin
            c1 = b.rot @ (0.5 * (b.start + b.end)) + b.origin
            if np.linalg.norm(c1 - c0) == 0:
                continue
            reach = max(a.extent, b.extent)
            lo = np.minimum(c0, c1)[None] - reach
            hi = np.maximum(c0, c1)[None] + reach
            out.append(_Loft(a.rot, c0, c1, a.radii, b.radii, lo, hi))
    return out


def _blend_pairs(vols: list[_Volume], figure) -> list[tuple[int, int, np.ndarray, float, float]]:
    """Segment pairs to blend smoothly: same joint, parent or grandparent joint.

    Each pair is blended only within a ball around the lower segment's joint centre, so limbs
    that merely pass near other parts (hanging arms beside the hips) are not webbed to them.
    Returns (a, b, centre (3,), ball radius, smallest radius of the two).
    """
    parents = np.asarray(figure.skeleton.parents)
    pairs = []
    for ib, b in enumerate(vols):
        up = [b.joint]
        p = parents[b.joint]
        for _ in range(2):
            if p < 0:
                break
            up.append(int(p))
            p = parents[p]
        for ia, a in enumerate(vols):
            if ia == ib or a.joint not in up or (a.joint == b.joint and ia > ib):
                continue
            size = min(a.size, b.size)
            pairs.append((ia, ib, b.origin, 2.5 * b.extent, size))
    return pairs


def _marching(vols: list[_Volume], figure, pitch: float, blend: float):
    """Sample the blended union on a grid of ``pitch`` and mesh it; vertices in world metres."""
    margin = 3.0 * pitch
    lo = np.min([v.lo[0] for v in vols], axis=0) - 2 * margin
    hi = np.max([v.hi[0] for v in vols], axis=0) + 2 * margin
    shape = np.ceil((hi - lo) / pitch).astype(int) + 1
    axes = [lo[i] + pitch * np.arange(shape[i]) for i in range(3)]
    # The field is min(true distance, margin): outside each padded box the true value is >= margin.
    field = np.full(tuple(shape), margin)

    def box(lo_w, hi_w):
        i0 = np.clip(np.floor((lo_w - lo) / pitch).astype(int), 0, shape - 1)
        i1 = np.clip(np.ceil((hi_w - lo) / pitch).astype(int) + 1, 0, shape)
        sl = tuple(slice(int(a), int(b)) for a, b in zip(i0, i1))
        grid = np.stack(np.meshgrid(*[ax[s] for ax, s in zip(axes, sl)], indexing="ij"), axis=-1)
        return sl, grid

    for v in list(vols) + _lofts(vols, figure):
        sl, grid = box(v.lo[0] - margin, v.hi[0] + margin)
        field[sl] = np.minimum(field[sl], v.sdf(grid))
    if blend > 0:
        for ia, ib, centre, reach, size in _blend_pairs(vols, figure):
            k0 = blend * size
            sl, grid = box(centre - reach, centre + reach)
            r = np.linalg.norm(grid - centre, axis=-1) / reach
            k = k0 * np.clip(1.0 - r, 0.0, 1.0) ** 2  # blend fades to nothing at the ball's edge
            field[sl] = np.minimum(field[sl], smooth_min(vols[ia].sdf(grid), vols[ib].sdf(grid), k))
    verts, faces, _, _ = marching_cubes(field, level=0.0, spacing=(pitch, pitch, pitch))
    return verts + lo, faces


def _largest_component(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    parts = mesh.split(only_watertight=False)
    if len(parts) <= 1:
        return mesh
    return max(parts, key=lambda m: len(m.vertices))


def _weights(mesh: trimesh.Trimesh, vols: list[_Volume], n_joints: int, power: float = 2.0,
             iterations: int = 20):
    """Four normalised joint weights per vertex from distances to the segment volumes."""
    verts = np.asarray(mesh.vertices)
    n = len(verts)
    dist = np.full((n, n_joints), np.inf)
    for v in vols:
        d = np.maximum(v.sdf(verts), 0.0)
        dist[:, v.joint] = np.minimum(dist[:, v.joint], d)
    # Softening length: a quarter of the smallest limb radius.
    eps = 0.25 * min(v.size for v in vols)
    w = np.where(np.isfinite(dist), 1.0 / (dist + eps) ** power, 0.0)
    w /= w.sum(axis=1, keepdims=True)
    # Smooth over the mesh: average with the one-ring neighbours a few times.
    edges = mesh.edges_unique
    adj = sp.coo_matrix((np.ones(2 * len(edges)), (edges.ravel(), edges[:, ::-1].ravel())),
                        shape=(n, n)).tocsr()
    deg = np.asarray(adj.sum(axis=1)).ravel()
    avg = sp.diags(1.0 / np.maximum(deg, 1)) @ adj
    for _ in range(iterations):
        w = 0.5 * w + 0.5 * (avg @ w)
    # Keep the four largest. Subtracting the fifth largest (and a 1 % floor) before
    # renormalising keeps the weights continuous where the ranking of the tail changes.
    order = np.argsort(-w, axis=1, kind="stable")
    top = order[:, :MAX_INFLUENCES]
    tw = np.take_along_axis(w, top, axis=1)
    fifth = np.take_along_axis(w, order[:, MAX_INFLUENCES:MAX_INFLUENCES + 1], axis=1)
    tw = np.maximum(tw - np.maximum(fifth, _WEIGHT_FLOOR), 0.0)
    tw /= tw.sum(axis=1, keepdims=True)
    top = np.where(tw > 0, top, top[:, :1])  # unused slots point at the dominant joint
    return top.astype(np.int64), tw
