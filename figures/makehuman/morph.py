"""People from the MakeHuman targets: sex, age, muscle, weight and stature.

MakeHuman's macro modifiers weight each macro target by the product of the macro values its
file name names (``getTargetWeights`` multiplies the factors):

* sex ``s`` in [0, 1] (0 female, 1 male): female ``1 - s``, male ``s``;
* age, MakeHuman's piecewise-linear map (1 year = 0, 10 = 0.1875, 25 = 0.5, 90 = 1 on its slider):
  between 10 and 25 years child ``1 - c`` and young ``c = (years - 10) / 15``; between 25 and 90
  young ``1 - a`` and old ``a = (years - 25) / 65``;
* race: MakeHuman's default mix, 1/3 each of african, asian and caucasian (shipped as the
  race-averaged targets, so the three weights are already in them);
* muscle ``m`` and weight ``w`` in [0, 1] (0.5 average): below 0.5 the ``min`` target gets
  ``1 - 2m`` and ``average`` ``2m``; above, ``average`` gets ``2 - 2m`` and ``max`` ``2m - 1``.

Two families of targets are blended:

* the gender/age shapes ``macro-<sex>-<age>`` (MakeHuman's ``<race>-<sex>-<age>.target``),
  weight sex x age: these make the man and the woman, the child and the old person;
* the universal shapes ``universal-<sex>-<age>-<m>muscle-<w>weight``, weight sex x age x muscle x
  weight, bilinear between min / average / max; the average/average corners are empty (the
  gender/age shape is that person).

The height targets (min / max height; only MakeHuman's young average-muscle average-weight ones
are shipped) stand in for the adult corners: weight sex x (young + old) x ``|h|`` for the height
modifier ``h`` in [-1, 1], so they fade out towards the child, whose height targets are not
shipped. The stature asked for is met in two steps: ``h`` is chosen so the morphed body's stature
comes as close as the height targets allow (tall people get MakeHuman's longer-legged
proportions), then the body is scaled uniformly to the exact stature.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kinematics.errors import LimitError, unknown_name

from .data import Assets

__all__ = ["SEXES", "BUILD_MACROS", "AGE_CHILD", "AGE_YOUNG", "AGE_OLD", "Macros", "macros",
           "age_weights", "target_weights", "morph", "stature"]

SEXES = ("female", "male")
#: build -> (muscle, weight) macro values (SAMMIE's slim / average / muscled / heavy)
BUILD_MACROS = {"slim": (0.5, 0.0), "average": (0.5, 0.5), "muscled": (1.0, 0.5), "heavy": (0.5, 1.0)}
#: years of MakeHuman's "child", "young" and "old" targets (its age slider at 0.1875, 0.5, 1)
AGE_CHILD, AGE_YOUNG, AGE_OLD = 10.0, 25.0, 90.0


@dataclass(frozen=True)
class Macros:
    """Macro values of a person: sex 0..1 (male 1), age in years, muscle and weight 0..1."""

    sex: float
    age: float
    muscle: float
    weight: float


def _sex_value(sex) -> float:
    if isinstance(sex, str):
        if sex not in SEXES:
            raise unknown_name("sex", sex, SEXES, where="human.build(sex=...)")
        return float(SEXES.index(sex))
    try:
        s = float(sex)
    except (TypeError, ValueError):
        raise unknown_name("sex", sex, SEXES, where="human.build(sex=...)") from None
    if not np.isfinite(s) or not 0.0 <= s <= 1.0:
        raise LimitError(f"human.build(sex=...): {sex!r} outside [0, 1] (0 female, 1 male) or use "
                         f"{' / '.join(SEXES)}")
    return s


def macros(sex="male", age: float = AGE_YOUNG, build: str = "average") -> Macros:
    """Macro values for a sex (``"female"``, ``"male"`` or 0..1), an age (years) and a build.

    Raises
    ------
    UnknownNameError
        An unknown sex or build (the valid ones listed).
    LimitError
        An age outside 10-90 years (the ages the shipped targets span: MakeHuman's baby
        targets are not shipped).
    """
    if build not in BUILD_MACROS:
        raise unknown_name("build", build, list(BUILD_MACROS), where="human.build(build=...)")
    a = float(age)
    if not np.isfinite(a) or not AGE_CHILD <= a <= AGE_OLD:
        raise LimitError(f"human.build(age=...): {age!r} years outside [{AGE_CHILD:g}, {AGE_OLD:g}] "
                         "(the ages of the shipped MakeHuman targets: child 10, young 25, old 90)")
    m, w = BUILD_MACROS[build]
    return Macros(_sex_value(sex), a, m, w)


def _three(v: float) -> dict[str, float]:
    if v < 0.5:
        return {"min": 1.0 - 2.0 * v, "average": 2.0 * v, "max": 0.0}
    return {"min": 0.0, "average": 2.0 - 2.0 * v, "max": 2.0 * v - 1.0}


def age_weights(years: float) -> dict[str, float]:
    """MakeHuman's age weights ``{"child", "young", "old"}`` for an age in years (10-90)."""
    if years < AGE_YOUNG:
        c = (years - AGE_CHILD) / (AGE_YOUNG - AGE_CHILD)
        return {"child": 1.0 - c, "young": c, "old": 0.0}
    a = (years - AGE_YOUNG) / (AGE_OLD - AGE_YOUNG)
    return {"child": 0.0, "young": 1.0 - a, "old": a}


def target_weights(m: Macros, height: float = 0.0) -> dict[str, float]:
    """Target name -> weight (> 0) for macro values and a height modifier ``height`` in [-1, 1]."""
    sex = {"female": 1.0 - m.sex, "male": m.sex}
    age = {k: w for k, w in age_weights(m.age).items() if w > 0}
    mus, wt = _three(m.muscle), _three(m.weight)
    out = {}
    for s, ws in sex.items():
        for g, wa in age.items():
            if ws * wa > 0:
                out[f"macro-{s}-{g}"] = ws * wa
            for mk, wm in mus.items():
                for wk, ww in wt.items():
                    w = ws * wa * wm * ww
                    if w > 0:
                        out[f"universal-{s}-{g}-{mk}muscle-{wk}weight"] = w
        adult = age.get("young", 0.0) + age.get("old", 0.0)
        if height and ws * adult > 0:
            end = "maxheight" if height > 0 else "minheight"
            out[f"height-{s}-young-averagemuscle-averageweight-{end}"] = ws * adult * abs(height)
    return out


def _apply(assets: Assets, weights: dict[str, float]) -> np.ndarray:
    v = assets.vertices.copy()
    for name, w in weights.items():
        if name not in assets.targets:
            continue  # the empty average/average corners
        idx, d = assets.targets[name]
        v[idx] += w * d
    return v


def stature(assets: Assets, vertices: np.ndarray) -> float:
    """Crown-to-sole height (m) of the body vertices."""
    z = vertices[:assets.n_body, 2]
    return float(z.max() - z.min())


def morph(assets: Assets, m: Macros, height: float | None = None) -> tuple[np.ndarray, float, float]:
    """The morphed vertices (N, 3), metres, scaled to stature ``height``.

    Returns
    -------
    vertices : ndarray (N, 3)
        All kept vertices (body, joint cubes, eye helpers), before placing on the floor.
    modifier : float
        The height modifier used (-1..1).
    scale : float
        The uniform scale applied after the targets.
    """
    base = _apply(assets, target_weights(m))
    if height is None:
        return base, 0.0, 1.0
    # the height targets' effect is linear in h on each side of 0: invert it piecewise
    s0 = stature(assets, base)
    hmod = 0.0
    for end in (1.0, -1.0):
        s1 = stature(assets, _apply(assets, target_weights(m, end)))
        if (height - s0) * (s1 - s0) > 0:
            hmod = float(np.clip((height - s0) / (s1 - s0), 0.0, 1.0)) * end
            break
    v = _apply(assets, target_weights(m, hmod)) if hmod else base
    scale = float(height) / stature(assets, v)
    return v * scale, hmod, scale
