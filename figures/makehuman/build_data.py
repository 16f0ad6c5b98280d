"""Build ``data/makehuman/makehuman.npz`` from MakeHuman's CC0 text files.

Run from the repository root::

    python -m figures.makehuman.build_data SOURCE_DIR [--wheel makehuman-1.3.2-py3-none-any.whl]
                                                  [--out data/makehuman]

``SOURCE_DIR`` holds ``base.obj``, ``default.mhskel``, ``default_weights.mhw``,
``targets/*.target``, ``modifiers/modeling_modifiers.json`` and ``LICENSE.ASSETS.md`` (MakeHuman's
``makehuman/data`` files). The gender and age shapes (MakeHuman's ``macrodetails`` targets,
``{african,asian,caucasian}-{female,male}-{baby,child,young,old}``) and the child's universal
targets are not among those text files: they come from the compiled ``targets.npz`` of
MakeHuman's PyPI wheel (:mod:`figures.makehuman.wheel`; ``--wheel PATH``, or without it the
script runs ``pip download --no-deps makehuman==1.3.2``). Every text target that is also in the
wheel must equal it exactly (the same base mesh). The archive keeps only what the figure needs, in MakeHuman's own units
and axes (decimetres, Y up, facing +Z; :mod:`figures.makehuman.data` converts):

* the vertices of the ``body`` group, the ``joint-*`` cubes, the eye helpers and every vertex a
  skeleton joint names (float32: the OBJ's four decimals are kept to 5e-6 dm);
* the body's quads (uint16), the skeleton (bones, parents, head/tail joints as vertex lists);
* the skin weights of the body vertices (uint8 bone, uint16 vertex, float32 weight);
* the universal (sex x age x muscle x weight) and height targets, restricted to the kept vertices,
  as int16 thousandths of a decimetre: the files carry three decimals, so this is exact (stored
  axis by axis, (3, K): the deflate then sees like numbers together);
* the gender/age targets averaged over MakeHuman's three default races (1/3 each, its default
  ethnic mix) for female/male x child/young/old, dense over the kept vertices: the *sum* of the
  three races' int16 thousandths (so the average, sum / 3, is exact in float64), (6, 3, N).
  Babies are left out (their universal targets would double the archive).

It also writes ``LICENSE.md`` (CC0 1.0, MakeHuman's asset licence, verbatim) and ``NOTICE``.
"""

from __future__ import annotations

import argparse
import io
import re
import shutil
import sys
from pathlib import Path

import numpy as np

from kinematics.errors import DataFileError
from kinematics.files import atomic_path

from .readers import (
    BODY_GROUP,
    read_mhskel,
    read_mhw,
    read_modifiers,
    read_obj,
    read_target,
)
from .wheel import WheelTargets, open_wheel

__all__ = ["build", "main", "TARGET_PATTERN", "RACES", "MACRO_SEXES", "MACRO_AGES", "WHEEL_UNIVERSAL"]

#: The targets the figure blends (the macro targets the shipped folder carries).
TARGET_PATTERN = re.compile(r"^(universal-(female|male)-(young|old)-(min|average|max)muscle-"
                            r"(min|average|max)weight|height-(female|male)-young-averagemuscle-"
                            r"averageweight-(min|max)height)\.target$")
#: MakeHuman's ethnic macro variables; its default human is 1/3 of each.
RACES = ("african", "asian", "caucasian")
MACRO_SEXES = ("female", "male")
MACRO_AGES = ("child", "young", "old")
#: The universal targets taken from the wheel (the text folder has only young and old).
WHEEL_UNIVERSAL = tuple(f"universal-{s}-child-{m}muscle-{w}weight" for s in MACRO_SEXES
                        for m in ("min", "average", "max") for w in ("min", "average", "max"))
_EYES = ("helper-l-eye", "helper-r-eye")
_MACRO_GROUPS = {"macrodetails": ("Gender", "Age"), "macrodetails-universal": ("Muscle", "Weight"),
                 "macrodetails-height": ("Height",)}

NOTICE = """\
MakeHuman assets (data/makehuman/makehuman.npz)
===============================================

makehuman.npz is built by figures/makehuman/build_data.py from these files of the MakeHuman
project (makehumancommunity/makehuman, makehuman/data/, base mesh "hm08"):

  base.obj, default.mhskel, default_weights.mhw, modifiers/modeling_modifiers.json,
  targets/universal-*.target, targets/height-*.target

and, from the compiled targets (makehuman/data/targets.npz) of the PyPI wheel makehuman 1.3.2
(makehuman-1.3.2-py3-none-any.whl), the targets

  macrodetails/{african,asian,caucasian}-{female,male}-{child,young,old} (averaged over the
  three races), macrodetails/universal-{female,male}-child-*

whose licence record in that archive (targets/targets.license) reads: license CC0, author
MakeHuman Team, copyright (c) www.makehumancommunity.org 2001-2020. The wheel itself carries no
LICENSE file; MakeHuman's LICENSE.md, section C ("The license for the bundled assets"), puts
"Targets and modifiers" under CC0 1.0 Universal.

These assets were explicitly released as CC0 1.0 Universal in September 2020 (see LICENSE.md in
this folder, MakeHuman's LICENSE.ASSETS.md, verbatim). Copyright holders at the point of release:
Data Collection AB (www.datacollection.se), Joel Palmius, Jonas Hauquier; targets originally
(C) 2014 Manuel Bastioni. For more information: www.makehumancommunity.org.

Only data is used. The MakeHuman program code (AGPL) is not part of Kinetoscope: the readers in
figures/makehuman/ were written from the file formats.
"""


def _str_array(names) -> np.ndarray:
    return np.asarray(list(names), dtype=np.str_)


def _ragged(lists) -> tuple[np.ndarray, np.ndarray]:
    offsets = np.zeros(len(lists) + 1, dtype=np.int32)
    offsets[1:] = np.cumsum([len(x) for x in lists])
    flat = np.concatenate([np.asarray(x, dtype=np.int64) for x in lists]) if lists else np.zeros(0, int)
    return flat, offsets


def _wheel_key(stem: str) -> str:
    """The wheel's key of a macro target file name (``height-*`` live in ``macrodetails/height``)."""
    if stem.startswith("height-"):
        return f"targets/macrodetails/height/{stem[len('height-'):]}"
    return f"targets/macrodetails/{stem}"


def build(source, out, wheel=None) -> Path:
    """Read the MakeHuman files in ``source`` and write the archive, licence and notice to ``out``.

    ``wheel`` is MakeHuman's wheel (a path or a :class:`~.wheel.WheelTargets`) for the gender
    and age targets; None downloads it with pip.

    Returns
    -------
    Path
        The written ``makehuman.npz``.

    Raises
    ------
    DataFileError
        A missing or malformed source file (file and line named by the readers).
    """
    src = Path(source)
    dst = Path(out)
    mesh = read_obj(src / "base.obj")
    n = len(mesh.vertices)
    skel = read_mhskel(src / "default.mhskel", n)
    weights = read_mhw(src / "default_weights.mhw", n)
    mods = read_modifiers(src / "modifiers" / "modeling_modifiers.json")
    macros = []
    for group, want in _MACRO_GROUPS.items():
        have = [m.get("macrovar") for m in mods.get(group, [])]
        missing = [w for w in want if w not in have]
        if missing:
            raise DataFileError(f"modeling_modifiers.json: group {group!r} lacks macro variable(s) "
                                f"{', '.join(missing)}")
        macros += list(want)

    body = mesh.group_vertices(BODY_GROUP)
    if not np.array_equal(body, np.arange(len(body))):
        raise DataFileError("base.obj: the body group's vertices are not the file's first vertices "
                            f"(0..{len(body) - 1}); this reader expects the hm08 layout")
    nb = len(body)
    extra = [mesh.group_vertices(g) for g in mesh.groups if g.startswith("joint-")]
    extra += [mesh.group_vertices(g) for g in _EYES if g in mesh.groups]
    extra += list(skel.joints.values())
    keep = np.unique(np.concatenate([body] + extra))
    remap = np.full(n, -1, dtype=np.int64)
    remap[keep] = np.arange(len(keep))
    if len(keep) > 65535:
        raise DataFileError(f"base.obj: {len(keep)} kept vertices do not fit uint16")

    arrays: dict[str, np.ndarray] = {}
    arrays["vertices"] = mesh.vertices[keep].astype(np.float32)
    arrays["n_body"] = np.asarray(nb, dtype=np.int32)
    arrays["faces"] = remap[mesh.groups[BODY_GROUP]].astype(np.uint16)
    for g in _EYES:
        if g not in mesh.groups:
            raise DataFileError(f"base.obj: no {g!r} group (the eye helpers give the eye centres)")
        arrays[g.replace("-", "_")] = remap[mesh.group_vertices(g)].astype(np.uint16)

    bone_names = list(skel.bones)
    jnames = list(skel.joints)
    jidx = {j: k for k, j in enumerate(jnames)}
    arrays["bone_names"] = _str_array(bone_names)
    arrays["bone_parent"] = np.asarray([bone_names.index(p) if p is not None else -1
                                        for p, _, _ in skel.bones.values()], dtype=np.int16)
    arrays["bone_head"] = np.asarray([jidx[h] for _, h, _ in skel.bones.values()], dtype=np.int16)
    arrays["bone_tail"] = np.asarray([jidx[t] for _, _, t in skel.bones.values()], dtype=np.int16)
    flat, offs = _ragged([remap[skel.joints[j]] for j in jnames])
    arrays["skel_joint_names"] = _str_array(jnames)
    arrays["skel_joint_vertices"] = flat.astype(np.uint16)
    arrays["skel_joint_offsets"] = offs

    wb, wv, ww = [], [], []
    for bone, (idx, wt) in weights.items():
        if bone not in skel.bones:
            raise DataFileError(f"default_weights.mhw: bone {bone!r} is not in default.mhskel")
        m = (idx < nb) & (wt > 0)
        wb.append(np.full(int(m.sum()), bone_names.index(bone)))
        wv.append(idx[m])
        ww.append(wt[m])
    arrays["weight_bone"] = np.concatenate(wb).astype(np.uint8)
    arrays["weight_vertex"] = np.concatenate(wv).astype(np.uint16)
    arrays["weight_value"] = np.concatenate(ww).astype(np.float32)

    tnames, tv, td = [], [], []
    files = sorted(p for p in (src / "targets").glob("*.target") if TARGET_PATTERN.match(p.name))
    if not files:
        raise DataFileError(f"{src / 'targets'}: no universal-*/height-* targets")
    whl = wheel if isinstance(wheel, WheelTargets) else open_wheel(wheel)
    have = set(whl.names())
    for p in files:
        idx, d = read_target(p, n)
        milli = np.round(d * 1000.0)
        if np.any(np.abs(d * 1000.0 - milli) > 1e-6) or np.any(np.abs(milli) > 32767):
            raise DataFileError(f"{p.name}: offsets need more than three decimals or exceed "
                                "+-32.767 dm; the int16 store would not be exact")
        key = _wheel_key(p.stem)
        if key in have:  # the same base mesh: the text file and the compiled target agree
            widx, wvec = whl.target(key, n)
            o, wo = np.argsort(idx), np.argsort(widx)
            if not (np.array_equal(idx[o], widx[wo]) and np.array_equal(milli[o], wvec[wo])):
                raise DataFileError(f"{p.name}: differs from the wheel's {key}; the wheel is for "
                                    "another base mesh")
        m = remap[idx] >= 0
        tnames.append(p.stem)
        tv.append(remap[idx[m]])
        td.append(milli[m].astype(np.int16))
    for name in WHEEL_UNIVERSAL:
        idx, vec = whl.target(_wheel_key(name), n)
        m = remap[idx] >= 0
        tnames.append(name)
        tv.append(remap[idx[m]])
        td.append(vec[m])
    flat, offs = _ragged(tv)
    arrays["target_names"] = _str_array(tnames)
    arrays["target_vertices"] = flat.astype(np.uint16)
    arrays["target_offsets"] = offs
    arrays["target_delta_mdm"] = np.ascontiguousarray(
        (np.concatenate(td) if td else np.zeros((0, 3))).astype(np.int16).T)  # (3, K)
    msum = np.zeros((len(MACRO_SEXES) * len(MACRO_AGES), 3, len(keep)), dtype=np.int64)
    mnames = []
    for k, (sx, age) in enumerate((sx, age) for sx in MACRO_SEXES for age in MACRO_AGES):
        mnames.append(f"{sx}-{age}")
        for race in RACES:
            idx, vec = whl.target(f"targets/macrodetails/{race}-{sx}-{age}", n)
            m = remap[idx] >= 0
            msum[k][:, remap[idx[m]]] += vec[m].T
    if np.abs(msum).max(initial=0) > 32767:
        raise DataFileError(f"{whl.where}: a race sum of the macro targets exceeds int16")
    arrays["macro_names"] = _str_array(mnames)
    arrays["macro_race_sum_mdm"] = msum.astype(np.int16)
    arrays["macro_races"] = _str_array(RACES)
    arrays["macros"] = _str_array(macros)
    arrays["licence"] = np.asarray("CC0-1.0")

    dst.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    path = dst / "makehuman.npz"
    with atomic_path(path) as tmp:
        Path(tmp).write_bytes(buf.getvalue())
        tmp.chmod(0o644)  # mkstemp makes 0600; shipped data is world-readable
    lic = src / "LICENSE.ASSETS.md"
    if lic.exists():
        with atomic_path(dst / "LICENSE.md") as tmp:
            shutil.copyfile(lic, tmp)
            tmp.chmod(0o644)
    with atomic_path(dst / "NOTICE") as tmp:
        Path(tmp).write_text(NOTICE, encoding="utf-8")
        tmp.chmod(0o644)
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m figures.makehuman.build_data", description=__doc__.split("\n")[0])
    ap.add_argument("source", help="folder with base.obj, default.mhskel, default_weights.mhw, targets/, modifiers/")
    ap.add_argument("--out", default="data/makehuman", help="output folder (default data/makehuman)")
    ap.add_argument("--wheel", default=None, help="makehuman-1.3.2-py3-none-any.whl (default: pip download it)")
    args = ap.parse_args(argv)
    try:
        path = build(args.source, args.out, args.wheel)
    except DataFileError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {path} ({path.stat().st_size / 1024:.0f} KiB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
