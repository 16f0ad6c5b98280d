"""The shipped MakeHuman assets (``data/makehuman/makehuman.npz``) in the engine's units and axes.

The unit change, at this one boundary: MakeHuman's decimetres, Y up, figure facing +Z (its +X is
the figure's left) become metres, Z up, facing +X, +Y to the left::

    engine (x, y, z) = 0.1 * (mh_z, mh_x, mh_y)

(a cyclic permutation, so a proper rotation: no mirror). :func:`to_engine` is that map.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from kinematics.data import data_path
from kinematics.errors import DataFileError

__all__ = ["Assets", "load", "to_engine", "DECIMETRE", "ARCHIVE"]

DECIMETRE = 0.1  # metres per MakeHuman unit
ARCHIVE = ("makehuman", "makehuman.npz")


def to_engine(points) -> np.ndarray:
    """MakeHuman points (..., 3) in decimetres, Y up, facing +Z -> metres, Z up, facing +X."""
    p = np.asarray(points, dtype=np.float64)
    return DECIMETRE * p[..., [2, 0, 1]]


@dataclass(frozen=True, eq=False)
class Assets:
    """The MakeHuman base mesh, skeleton, weights and targets (engine units and axes).

    Attributes
    ----------
    vertices : ndarray (N, 3)
        Kept base-mesh vertices, metres; the first ``n_body`` are the body surface.
    n_body : int
    quads : ndarray (Q, 4), int
        The body's faces (all quads), outward winding.
    eyes : dict of str to ndarray of int
        ``"left"`` / ``"right"`` -> the eye-helper vertices (their mean is the eyeball centre).
    bones : tuple of str
        MakeHuman bone names; ``bone_parent[k]`` is the parent's index (-1 for the root).
    bone_head, bone_tail : tuple of str
        Each bone's head / tail joint name.
    joints : dict of str to ndarray of int
        MakeHuman joint name -> vertices whose mean is its position (recomputed after a morph).
    weight_bone, weight_vertex, weight_value : ndarray
        Sparse skin weights (bone index, body vertex, weight), as in the ``.mhw`` (not normalised).
    targets : dict of str to (ndarray (K,), ndarray (K, 3))
        Target name -> (vertex indices, offsets in metres, engine axes): the universal and height
        targets under their file names, the gender/age ones (averaged over the three races) as
        ``macro-<female|male>-<child|young|old>``.
    """

    vertices: np.ndarray
    n_body: int
    quads: np.ndarray
    eyes: dict
    bones: tuple
    bone_parent: np.ndarray
    bone_head: tuple
    bone_tail: tuple
    joints: dict
    weight_bone: np.ndarray
    weight_vertex: np.ndarray
    weight_value: np.ndarray
    targets: dict

    def joint_positions(self, vertices: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """MakeHuman joint name -> position (3,), the mean of its vertices (default: the base mesh)."""
        v = self.vertices if vertices is None else vertices
        return {j: v[idx].mean(axis=0) for j, idx in self.joints.items()}

    def triangles(self) -> np.ndarray:
        """The body quads split into triangles (2Q, 3) along their 0-2 diagonal."""
        q = self.quads
        return np.stack([q[:, [0, 1, 2]], q[:, [0, 2, 3]]], axis=1).reshape(-1, 3)


def _ragged(flat: np.ndarray, offsets: np.ndarray) -> list[np.ndarray]:
    return [flat[offsets[k]:offsets[k + 1]].astype(np.int64) for k in range(len(offsets) - 1)]


@lru_cache(maxsize=2)
def load(path: str | None = None) -> Assets:
    """Read the archive (default: ``data/makehuman/makehuman.npz``), cached.

    Raises
    ------
    DataFileError
        The archive is missing or lacks a field (rebuild it with
        ``python -m figures.makehuman.build_data``).
    """
    p = Path(path) if path is not None else data_path(*ARCHIVE)
    try:
        z = np.load(p, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise DataFileError(f"{p}: cannot read the MakeHuman archive ({exc}); build it with "
                            "python -m figures.makehuman.build_data SOURCE") from None
    try:
        jn = [str(s) for s in z["skel_joint_names"]]
        jv = _ragged(z["skel_joint_vertices"], z["skel_joint_offsets"])
        tn = [str(s) for s in z["target_names"]]
        tv = _ragged(z["target_vertices"], z["target_offsets"])
        toff = z["target_offsets"]
        td = z["target_delta_mdm"].T.astype(np.float64) * 1e-3  # exact thousandths of a decimetre
        targets = {n: (tv[k], to_engine(td[toff[k]:toff[k + 1]])) for k, n in enumerate(tn)}
        # gender/age: the three races' sum of thousandths, so the race average is sum / 3000 dm
        nr = len(z["macro_races"])
        every = np.arange(len(z["vertices"]))
        for name, s in zip(z["macro_names"], z["macro_race_sum_mdm"]):
            targets[f"macro-{name}"] = (every, to_engine(s.T.astype(np.float64) / (1000.0 * nr)))
        jh = z["bone_head"]
        jt = z["bone_tail"]
        return Assets(
            vertices=to_engine(z["vertices"]), n_body=int(z["n_body"]), quads=z["faces"].astype(np.int64),
            eyes={"left": z["helper_l_eye"].astype(np.int64), "right": z["helper_r_eye"].astype(np.int64)},
            bones=tuple(str(b) for b in z["bone_names"]), bone_parent=z["bone_parent"].astype(np.int64),
            bone_head=tuple(jn[i] for i in jh), bone_tail=tuple(jn[i] for i in jt),
            joints=dict(zip(jn, jv)), weight_bone=z["weight_bone"].astype(np.int64),
            weight_vertex=z["weight_vertex"].astype(np.int64),
            weight_value=z["weight_value"].astype(np.float64), targets=targets)
    except KeyError as exc:
        raise DataFileError(f"{p}: no field {exc.args[0]!r}; rebuild with python -m "
                            "figures.makehuman.build_data SOURCE") from None
