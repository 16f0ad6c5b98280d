"""The face rig warped onto a MakeHuman head: landmarks found alike on both meshes and a smooth
thin-plate-spline warp through them.

The rig and MakeHuman's morphed heads differ in more than size: the man's face stands about 2 cm
further forward of his eyes than the rig's, his lips sit higher, his forehead bulges where the
rig's slopes back. A per-axis scale and shift (what :class:`kinetoscope.makehuman_face.FaceOnBody`
fits on the eyes, nose, chin, crown and the back of the head) leaves the rig's skin up to 20 mm
behind MakeHuman's, so the ties of MakeHuman's face to the rig's triangles fade and a smile
loses half its motion. The warp here carries the rig's rest skin onto MakeHuman's face before the
ties are made (it is used for the correspondence only: the displacements stay the rig's).

Landmarks (all in the head joint's bind frame, metres; X forward, Z up, +Y left):

* the eyeball centres, the eye corners (canthi: the rig's named lid corners; on MakeHuman the
  ends of the lid rim, the skin vertices nearest the eyeball) and the mouth corners (the rig's
  named ones; on MakeHuman the pole where the lip quads converge, its densest knot of vertices);
* on the outer midline profile of each mesh, found by the same rules: nose tip (most forward
  point between the mouth and the eyes), the lip seam (the deepest point at the mouth corners'
  height), the upper and lower lips' fronts, the subnasale (deepest between upper lip and nose
  tip), and the profile's depth at heights in proportion to the eyes-to-mouth height (the chin,
  the nose bridge, the forehead);
* points hit by rays from in front, at the same place relative to those landmarks on both
  meshes (cheeks, temples, the jaw beside the chin), so the cheeks come forward with the lips;
* anchors: rig skin vertices well behind the face, left where the per-axis fit puts them, so
  the warp bends the face and not the skull.
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import KinetoscopeError

__all__ = ["outer_midline", "profile_landmarks", "front_hits", "makehuman_face_landmarks",
           "rig_face_landmarks", "face_warp", "SIDE_POINTS"]

#: ray-cast landmarks: name -> (y as a multiple of the eye's distance from the midline, height
#: as a multiple of the eyes-to-mouth height above the lip seam: 1 is the eyes' height, 0 the
#: mouth's)
SIDE_POINTS = {"cheek": (1.0, 0.55), "cheek_low": (1.45, 0.0), "jaw": (0.75, -0.45),
               "temple": (1.25, 1.35), "brow": (0.8, 1.3), "cheekbone": (1.35, 0.72)}
_MID = 0.0008  # m: |y| of a midline vertex
#: heights (as in SIDE_POINTS) where the midline profile's depth is a landmark: the chin, the
#: nose bridge and the forehead
_DEPTHS = {"chin_0": -0.3, "chin_1": -0.45, "chin_2": -0.6, "bridge": 1.1, "forehead_0": 1.35,
           "forehead_1": 1.6}


def outer_midline(v: np.ndarray, cand: np.ndarray) -> np.ndarray:
    """Indices of the midline vertices (within 0.8 mm of y = 0) among ``cand`` on the face's outer
    profile: none of the other midline vertices within 2 mm of its height stands more than 3 mm
    in front of it (the lips' inner folds and the mouth's inside are behind the lips).

    Parameters
    ----------
    v : ndarray (N, 3)
        Vertices, head frame (m).
    cand : ndarray (N,) of bool
        The vertices to search (the head, the rig's skin).
    """
    idx = np.flatnonzero(cand & (np.abs(v[:, 1]) < _MID) & (v[:, 0] > 0.0))
    x, z = v[idx, 0], v[idx, 2]
    near = np.abs(z[:, None] - z[None, :]) < 0.002
    ahead = np.where(near, x[None, :], -np.inf).max(axis=1)
    return idx[x >= ahead - 0.003]


def _arg(v, idx, lo, hi, sign):
    """The vertex of ``idx`` with height in [lo, hi] most forward (sign +1) or deepest (-1)."""
    sel = idx[(v[idx, 2] >= lo) & (v[idx, 2] <= hi)]
    if not len(sel):
        raise KinetoscopeError(f"face warp: no vertex on the face's midline profile between heights "
                               f"{lo:.3f} and {hi:.3f} m (head frame); the mesh is not a face facing +X")
    return v[sel[np.argmax(sign * v[sel, 0])]]


def profile_landmarks(v: np.ndarray, outer: np.ndarray, eye_z: float, mouth_z: float) -> dict:
    """Midline landmarks (name -> (3,), head frame) of one face by the rules of the module's
    docstring. ``outer`` are the profile's vertex indices (:func:`outer_midline`), ``eye_z`` the
    eyes' height, ``mouth_z`` the mouth corners' height (m)."""
    out = {"nose_tip": _arg(v, outer, mouth_z + 0.01, eye_z - 0.01, 1)}
    out["lip_seam"] = _arg(v, outer, mouth_z - 0.005, mouth_z + 0.005, -1)
    seam = out["lip_seam"][2]
    out["upper_lip_front"] = _arg(v, outer, seam + 0.001, seam + 0.012, 1)
    out["lower_lip_front"] = _arg(v, outer, seam - 0.014, seam - 0.001, 1)
    out["subnasale"] = _arg(v, outer, out["upper_lip_front"][2] + 0.002, out["nose_tip"][2] - 0.002, -1)
    prof = outer[np.argsort(v[outer, 2])]
    unit = eye_z - seam
    # the menton: the chin's lower corner, furthest along forward-and-down below the lips
    low = outer[(v[outer, 2] < seam - 0.4 * unit) & (v[outer, 2] > seam - 0.9 * unit)]
    out["menton"] = v[low[np.argmax(v[low, 0] - v[low, 2])]]
    for name, h in _DEPTHS.items():
        z = seam + h * unit
        out[name] = np.array([np.interp(z, v[prof, 2], v[prof, 0]), 0.0, z])
    return out


def front_hits(mesh, yz: np.ndarray) -> np.ndarray:
    """Where rays from in front (along -X) at heights and sides ``yz`` (K, 2) first meet a
    trimesh ``mesh`` (K, 3); NaN rows for a miss."""
    k = len(yz)
    origin = np.column_stack([np.full(k, 1.0), yz])
    hit, ray, _ = mesh.ray.intersects_location(origin, np.tile([-1.0, 0.0, 0.0], (k, 1)),
                                               multiple_hits=False)
    out = np.full((k, 3), np.nan)
    out[ray] = hit
    return out


def _side_points(mesh, lm: dict) -> dict:
    names, yz = [], []
    seam = lm["lip_seam"][2]
    unit = 0.5 * (lm["eye_left"][2] + lm["eye_right"][2]) - seam
    for name, (fy, h) in SIDE_POINTS.items():
        z = seam + h * unit
        for s, sign in (("left", 1.0), ("right", -1.0)):
            names.append(f"{name}_{s}")
            yz.append([sign * fy * abs(lm[f"eye_{s}"][1]), z])
    hits = front_hits(mesh, np.array(yz))
    return {n: h for n, h in zip(names, hits)}


def makehuman_face_landmarks(bv: np.ndarray, head: np.ndarray, faces: np.ndarray, eyes: dict,
                             eye_radius: float) -> dict:
    """The landmarks of a MakeHuman head (name -> (3,), head frame, m).

    Parameters
    ----------
    bv : ndarray (V, 3)
        The body's vertices in the head joint's bind frame (m).
    head : ndarray (V,) of bool
        The head's vertices (weighted mostly to the head).
    faces : ndarray (T, 3)
        The body's triangles.
    eyes : dict
        ``"left"`` / ``"right"`` -> eyeball centre (3,), head frame.
    eye_radius : float
        The eyeball's radius (MakeHuman's eye helper), m.
    """
    import trimesh
    from scipy.spatial import cKDTree

    lm = {f"eye_{s}": np.asarray(eyes[s], float) for s in ("left", "right")}
    eye_z = 0.5 * (lm["eye_left"][2] + lm["eye_right"][2])
    hv = np.flatnonzero(head)
    tree = cKDTree(bv[hv])
    for s, sign in (("left", 1.0), ("right", -1.0)):
        c = lm[f"eye_{s}"]
        # the lid rim: the skin closest to the eyeball, in front of its centre
        d = np.linalg.norm(bv[hv] - c, axis=1)
        rim = hv[(d < eye_radius) & (bv[hv, 0] > c[0])]
        ay = np.abs(bv[rim, 1])
        lm[f"eye_inner_{s}"] = bv[rim[np.argmin(ay)]]
        lm[f"eye_outer_{s}"] = bv[rim[np.argmax(ay)]]
        # the mouth corner: the pole where the lips' quads converge (its densest vertices)
        ey = abs(c[1])
        reg = hv[(sign * bv[hv, 1] > 0.3 * ey) & (sign * bv[hv, 1] < 1.5 * ey)
                 & (bv[hv, 2] < eye_z - 0.045) & (bv[hv, 2] > eye_z - 0.10) & (bv[hv, 0] > c[0] - 0.03)]
        count = np.array([len(n) for n in tree.query_ball_point(bv[reg], 0.002)])
        pole = bv[reg[np.argmax(count)]]
        knot = hv[tree.query_ball_point(pole, 0.002)]
        lm[f"mouth_corner_{s}"] = bv[knot].mean(axis=0)
    mouth_z = 0.5 * (lm["mouth_corner_left"][2] + lm["mouth_corner_right"][2])
    lm.update(profile_landmarks(bv, outer_midline(bv, head), eye_z, mouth_z))
    mesh = trimesh.Trimesh(bv, faces[np.all(head[faces], axis=1)], process=False)
    lm.update(_side_points(mesh, lm))
    return lm


def rig_face_landmarks(v: np.ndarray, skin: np.ndarray, faces: np.ndarray, model) -> dict:
    """The same landmarks on the face rig (name -> (3,)), its vertices ``v`` (N, 3) already
    carried into the head frame; ``skin`` (N,) masks the rig's skin, ``faces`` its triangles."""
    import trimesh

    mesh = model.mesh
    named = mesh.landmarks
    lm = {}
    for s in ("left", "right"):
        lm[f"eye_{s}"] = v[mesh.part_mask(f"eyeball_{s}")].mean(axis=0)
        for n in (f"eye_inner_{s}", f"eye_outer_{s}", f"mouth_corner_{s}"):
            lm[n] = v[named[n]]
    eye_z = 0.5 * (lm["eye_left"][2] + lm["eye_right"][2])
    mouth_z = 0.5 * (lm["mouth_corner_left"][2] + lm["mouth_corner_right"][2])
    lm.update(profile_landmarks(v, outer_midline(v, skin), eye_z, mouth_z))
    skin_mesh = trimesh.Trimesh(v, faces[np.all(skin[faces], axis=1)], process=False)
    lm.update(_side_points(skin_mesh, lm))
    return lm


def face_warp(src: dict, dst: dict, anchors: np.ndarray):
    """The thin-plate-spline warp (a callable (K, 3) -> (K, 3)) that takes each landmark of
    ``src`` to the same-named one of ``dst`` and leaves the ``anchors`` (A, 3) where they are
    (scipy's RBFInterpolator, exact at its centres, affine far from them). Landmarks missing on
    either side (a ray that met nothing) are left out."""
    from scipy.interpolate import RBFInterpolator

    names = [n for n in src if n in dst and np.all(np.isfinite(src[n])) and np.all(np.isfinite(dst[n]))]
    a = np.concatenate([np.array([src[n] for n in names]), anchors])
    b = np.concatenate([np.array([dst[n] for n in names]), anchors])
    rbf = RBFInterpolator(a, b - a, kernel="thin_plate_spline", degree=1)
    return lambda p: np.asarray(p, float) + rbf(np.asarray(p, float))
