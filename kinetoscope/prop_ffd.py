"""A scene prop deformed over time by a keyed free-form deformation lattice.

The scene field ``props[i].ffd`` puts a Sederberg-Parry lattice (:class:`kinematics.ffd.Lattice`,
degrees ``[l, m, n]``) over the prop's bounding box (grown by 1 % so that every vertex is
inside) and keys its control points over time: each key moves some lattice points by offsets in
metres from their rest places (the others stay at rest). The prop is then drawn as a deforming
mesh, all frames evaluated at once.
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import KinetoscopeError
from kinematics.ffd import Lattice, LatticeKeys

from .animation import DeformTrack, Prop

__all__ = ["PropFFD", "build_prop_ffd"]


class PropFFD:
    """A prop's keyed lattice, checked; :meth:`track` evaluates it at the scene's times."""

    def __init__(self, prop: Prop, keys: LatticeKeys):
        self.prop = prop
        self.keys = keys

    def track(self, times) -> DeformTrack:
        """The prop as a :class:`DeformTrack`, points shape (F, V, 3)."""
        pts = self.keys.deform(self.prop.vertices, np.asarray(times, dtype=np.float64))
        return DeformTrack(self.prop.name, self.prop.faces, pts, self.prop.color)


def build_prop_ffd(prop: Prop, spec: dict, fps: int, loc, path: tuple) -> PropFFD | None:
    """The :class:`PropFFD` of a validated ``props[i].ffd`` entry, or None without keys.

    Raises
    ------
    SceneError
        Bad degrees, a lattice point out of range, key times not increasing (the message names
        the file, line and field).
    """
    keys = spec["keys"]
    if not keys:
        return None
    deg = spec["degrees"]
    if not (isinstance(deg, list) and len(deg) == 3 and all(isinstance(d, int) and not isinstance(d, bool)
                                                            and 1 <= d <= 8 for d in deg)):
        raise loc.error(path + ("degrees",), f"{deg!r} is not [l, m, n] of whole numbers 1..8")
    lo, hi = prop.vertices.min(axis=0), prop.vertices.max(axis=0)
    pad = 0.01 * np.maximum(hi - lo, 1e-3)
    lattice = Lattice.box(lo - pad, hi + pad, tuple(deg))
    times, controls = [], []
    for k, key in enumerate(keys):
        kp = path + ("keys", k)
        if key["frame"] is not None and key["time"] is not None:
            raise loc.error(kp, "give either `time` or `frame`, not both")
        t = key["frame"] / fps if key["frame"] is not None else key["time"]
        if t is None:
            raise loc.error(kp + ("time",), "is required (or give `frame`)")
        if times and t <= times[-1]:
            raise loc.error(kp + ("time",), f"{t:g} s is not after the previous key ({times[-1]:g} s); "
                            "lattice keys must be in increasing time")
        c = lattice.control.copy()
        for m, move in enumerate(key["move"]):
            mp = kp + ("move", m, "point")
            ijk = move["point"]
            if not (isinstance(ijk, list) and len(ijk) == 3
                    and all(isinstance(v, int) and not isinstance(v, bool) for v in ijk)
                    and all(0 <= v <= d for v, d in zip(ijk, deg))):
                raise loc.error(mp, f"{ijk!r} is not a lattice point [i, j, k] with 0 <= i <= {deg[0]}, "
                                f"0 <= j <= {deg[1]}, 0 <= k <= {deg[2]}")
            c[tuple(ijk)] += np.asarray(move["offset"], dtype=np.float64)
        times.append(float(t))
        controls.append(c)
    if len(times) == 1:  # one key holds its shape for the whole scene
        times.append(times[0] + 1.0)
        controls.append(controls[0])
    try:
        anim = LatticeKeys(lattice, times, np.stack(controls), interpolation=spec["interpolation"])
    except KinetoscopeError as exc:
        raise loc.error(path + ("interpolation",), str(exc)) from None
    return PropFFD(prop, anim)
