"""USD (``.usda``, ``.usdc``, ``.usdz``) of a :class:`~.sampling.Shot` with UsdSkel.

Needs the optional extra ``usd`` (``pip install 'kinetoscope[usd]'``, i.e. usd-core), imported
only when a USD file is written.

Layout::

    /Root                      Xform (default prim); stage Z-up, 1 metre per unit, fps = the take's
      /Figure                  SkelRoot
        /Skel                  Skeleton: joints, bindTransforms, restTransforms; SkelBindingAPI
                               (skel:animationSource -> Anim)
        /Anim                  SkelAnimation: translations, rotations, scales (all authored, per
                               frame), blendShapes + blendShapeWeights (the face)
        /Skin                  Mesh, SkelBindingAPI: jointIndices / jointWeights (4 per vertex)
        /Face                  Mesh, SkelBindingAPI: rigidly bound to the head (constant joint
                               index), one BlendShape child per action unit / blendshape
      /Props/<name>            Mesh
      /Camera                  Camera (vertical aperture from the scene's field of view)

USD keeps Kinetoscope's Z-up frame (the stage says ``upAxis = "Z"``); USD matrices are
row-vector (``p' = p M``), so every transform is written transposed. Only the first take is
written (UsdSkel binds one animation to a skeleton).
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np

from kinematics.errors import MissingExtraError, OutputError
from kinematics.rotations import quat_continuous, quat_from_matrix

from .sampling import Shot, local_transforms

__all__ = ["MissingExtraError", "require_usd", "write_usd", "validate_usd"]


# (kinematics.errors holds it: the sweeps' Dask extra raises the same class)


def require_usd():
    """Import usd-core's ``pxr`` modules, or raise :class:`MissingExtraError` naming the extra."""
    try:
        from pxr import Gf, Sdf, Usd, UsdGeom, UsdSkel, UsdUtils, Vt
    except ImportError:
        raise MissingExtraError("USD export needs the optional extra 'usd' (usd-core): "
                                "pip install 'kinetoscope[usd]'") from None
    return Gf, Sdf, Usd, UsdGeom, UsdSkel, UsdUtils, Vt


def _joint_paths(sk) -> list[str]:
    paths: list[str] = []
    for j, name in enumerate(sk.joint_names):
        p = int(sk.parents[j])
        paths.append(name if p < 0 else f"{paths[p]}/{name}")
    return paths


def _matrices(Gf, Vt, m: np.ndarray):
    return Vt.Matrix4dArray([Gf.Matrix4d(*np.asarray(x, float).T.ravel().tolist()) for x in m])


def _mesh(UsdGeom, Vt, stage, path: str, vertices, faces, color):
    mesh = UsdGeom.Mesh.Define(stage, path)
    v = np.asarray(vertices, float)
    f = np.asarray(faces, np.int64)
    mesh.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(v.astype(np.float32)))
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.full(len(f), 3, np.int32)))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(f.reshape(-1).astype(np.int32)))
    mesh.CreateExtentAttr(Vt.Vec3fArray.FromNumpy(np.stack([v.min(0), v.max(0)]).astype(np.float32)))
    mesh.CreateSubdivisionSchemeAttr("none")
    col = np.asarray(color, float)
    if col.ndim == 1:
        mesh.CreateDisplayColorPrimvar(UsdGeom.Tokens.constant).Set(
            Vt.Vec3fArray.FromNumpy(col[None, :3].astype(np.float32)))
    else:
        mesh.CreateDisplayColorPrimvar(UsdGeom.Tokens.vertex).Set(
            Vt.Vec3fArray.FromNumpy(col[:, :3].astype(np.float32)))
    return mesh


def _author(shot: Shot, layer_path: Path) -> None:
    Gf, _Sdf, Usd, UsdGeom, UsdSkel, _UsdUtils, Vt = require_usd()
    stage = Usd.Stage.CreateNew(str(layer_path))
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    root = UsdGeom.Xform.Define(stage, "/Root")
    stage.SetDefaultPrim(root.GetPrim())
    take = shot.takes[0]
    times = np.asarray(take.times, float) - float(take.times[0])
    fps = 1.0 / float(np.median(np.diff(times))) if len(times) > 1 else 24.0
    stage.SetTimeCodesPerSecond(fps)
    stage.SetFramesPerSecond(fps)
    stage.SetStartTimeCode(0.0)
    stage.SetEndTimeCode(float(len(times) - 1))
    codes = np.arange(len(times), dtype=float)

    sk = shot.skeleton
    if sk is not None:
        UsdSkel.Root.Define(stage, "/Root/Figure")
        skel = UsdSkel.Skeleton.Define(stage, "/Root/Figure/Skel")
        UsdSkel.BindingAPI.Apply(skel.GetPrim())
        joints = Vt.TokenArray(_joint_paths(sk))
        skel.CreateJointsAttr(joints)
        skel.CreateJointNamesAttr(Vt.TokenArray(list(sk.joint_names)))
        bind = np.asarray(shot.skin.bind, float) if shot.skin is not None else sk.fk(sk.defaults)
        skel.CreateBindTransformsAttr(_matrices(Gf, Vt, bind))
        skel.CreateRestTransformsAttr(_matrices(Gf, Vt, local_transforms(sk, sk.defaults)[0]))
        anim = UsdSkel.Animation.Define(stage, "/Root/Figure/Anim")
        anim.CreateJointsAttr(joints)
        loc = local_transforms(sk, take.poses)
        q = quat_continuous(quat_from_matrix(loc[..., :3, :3]), axis=0)   # (F, J, 4) w-first
        tr_attr = anim.CreateTranslationsAttr()
        rot_attr = anim.CreateRotationsAttr()
        sc_attr = anim.CreateScalesAttr()
        ones = Vt.Vec3hArray([Gf.Vec3h(1, 1, 1)] * sk.n_joints)
        for f, code in enumerate(codes):
            tr_attr.Set(Vt.Vec3fArray.FromNumpy(loc[f, :, :3, 3].astype(np.float32)), code)
            rot_attr.Set(Vt.QuatfArray([Gf.Quatf(*map(float, x)) for x in q[f]]), code)
            sc_attr.Set(ones, code)
        UsdSkel.BindingAPI(skel.GetPrim()).CreateAnimationSourceRel().SetTargets([anim.GetPath()])
        if shot.skin is not None:
            skin = shot.skin
            mesh = _mesh(UsdGeom, Vt, stage, "/Root/Figure/Skin", skin.vertices, skin.faces,
                         shot.figure_color)
            binding = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
            binding.CreateSkeletonRel().SetTargets([skel.GetPath()])
            w = np.asarray(skin.weights, float)
            binding.CreateJointIndicesPrimvar(False, 4).Set(
                Vt.IntArray.FromNumpy(np.where(w > 0, skin.joints, 0).reshape(-1).astype(np.int32)))
            binding.CreateJointWeightsPrimvar(False, 4).Set(
                Vt.FloatArray.FromNumpy((w / w.sum(1, keepdims=True)).reshape(-1).astype(np.float32)))
            binding.CreateGeomBindTransformAttr(Gf.Matrix4d(1.0))
        if shot.face is not None:
            _face(stage, shot, sk, skel, anim, bind, codes, take, Gf, UsdGeom, UsdSkel, Vt)
    elif shot.face is not None:
        face = shot.face
        _mesh(UsdGeom, Vt, stage, "/Root/Face", face.neutral, face.faces, face.colors)
    for prop in shot.props:
        UsdGeom.Scope.Define(stage, "/Root/Props")
        mesh = _mesh(UsdGeom, Vt, stage, f"/Root/Props/{_prim_name(prop.name)}", prop.vertices,
                     prop.faces, prop.color)
        motion = getattr(prop, "motion", None)
        if motion is not None and len(motion) == len(codes):  # a carried prop moves with the hand
            op = mesh.AddTransformOp()
            for f, code in enumerate(codes):
                op.Set(Gf.Matrix4d(*np.asarray(motion[f], float).T.ravel().tolist()), code)
    if shot.lens is not None:
        _camera(stage, shot, take, codes, Gf, UsdGeom)
    stage.GetRootLayer().Save()


def _face(stage, shot, sk, skel, anim, bind, codes, take, Gf, UsdGeom, UsdSkel, Vt) -> None:
    face = shot.face
    mesh = _mesh(UsdGeom, Vt, stage, "/Root/Figure/Face", face.neutral, face.faces, face.colors)
    binding = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
    binding.CreateSkeletonRel().SetTargets([skel.GetPath()])
    # rigid: every vertex follows the head joint (constant interpolation, one influence)
    binding.CreateJointIndicesPrimvar(True, 1).Set(Vt.IntArray([sk.joint_index(face.joint)]))
    binding.CreateJointWeightsPrimvar(True, 1).Set(Vt.FloatArray([1.0]))
    geom_bind = bind[sk.joint_index(face.joint)] @ face.mount
    binding.CreateGeomBindTransformAttr(Gf.Matrix4d(*geom_bind.T.ravel().tolist()))
    names = [_prim_name(n) for n in face.names]
    targets = []
    for name, delta in zip(names, face.targets):
        shape = UsdSkel.BlendShape.Define(stage, f"/Root/Figure/Face/{name}")
        shape.CreateOffsetsAttr(Vt.Vec3fArray.FromNumpy(delta.astype(np.float32)))
        targets.append(shape.GetPath())
    binding.CreateBlendShapesAttr(Vt.TokenArray(names))
    binding.CreateBlendShapeTargetsRel().SetTargets(targets)
    if take.face_weights is not None:
        anim.CreateBlendShapesAttr(Vt.TokenArray(names))
        attr = anim.CreateBlendShapeWeightsAttr()
        for f, code in enumerate(codes):
            attr.Set(Vt.FloatArray.FromNumpy(np.asarray(take.face_weights[f], np.float32)), code)


def _camera(stage, shot, take, codes, Gf, UsdGeom) -> None:
    from .gltf import camera_matrices
    lens = shot.lens
    cam = UsdGeom.Camera.Define(stage, "/Root/Camera")
    vertical = 24.0  # mm; focal length from the vertical field of view
    cam.CreateVerticalApertureAttr(vertical)
    cam.CreateHorizontalApertureAttr(vertical * lens.aspect)
    cam.CreateFocalLengthAttr(vertical / (2.0 * np.tan(lens.yfov / 2.0)))
    cam.CreateClippingRangeAttr(Gf.Vec2f(0.05, 200.0))
    op = cam.AddTransformOp()
    pos = take.camera_position if take.camera_position is not None else lens.position[None]
    foc = take.camera_focal if take.camera_focal is not None else lens.focal[None]
    m = camera_matrices(np.asarray(pos, float), np.asarray(foc, float), lens.up)  # USD cameras look down -Z too
    if np.ptp(m, axis=0).max() <= 1e-9:
        op.Set(Gf.Matrix4d(*m[0].T.ravel().tolist()))
    else:
        for f, code in enumerate(codes):
            op.Set(Gf.Matrix4d(*m[f].T.ravel().tolist()), code)


def _prim_name(name: str) -> str:
    out = "".join(c if (c.isalnum() or c == "_") else "_" for c in str(name)) or "item"
    return out if not out[0].isdigit() else f"_{out}"


def write_usd(shot: Shot, path) -> Path:
    """Write ``shot`` as ``.usda`` / ``.usdc`` / ``.usdz`` (by extension), atomically."""
    _, _, _, _, _, UsdUtils, _ = require_usd()
    from kinematics.files import atomic_path

    from .gltf import publish_mode
    path = Path(path)
    ext = path.suffix.lower()
    if ext not in (".usda", ".usdc", ".usdz"):
        raise OutputError(f"cannot write {str(path)!r} as USD: valid extensions .usda, .usdc, .usdz")
    with atomic_path(path) as tmp:
        if ext == ".usdz":
            work = Path(tempfile.mkdtemp(prefix=".kinetoscope-usd-", dir=path.parent))
            try:
                layer = work / f"{_prim_name(path.stem)}.usdc"
                _author(shot, layer)
                tmp.unlink()
                if not UsdUtils.CreateNewUsdzPackage(str(layer), str(tmp)):
                    raise OutputError(f"{str(path)!r}: usd-core could not package the USDZ")
            finally:
                shutil.rmtree(work, ignore_errors=True)
        else:
            tmp.unlink()  # Usd.Stage.CreateNew wants a new file
            _author(shot, tmp)
        errors = validate_usd(tmp, structure_only=True)
        if errors:
            raise OutputError(f"{str(path)!r}: the written stage does not open cleanly: {errors[0]}")
        publish_mode(tmp)
    return path


def validate_usd(path, structure_only: bool = False) -> list[str]:
    """usd-core's validation (the validators ``usdchecker`` runs) on a file: the error messages.

    With ``structure_only`` only checks that the stage opens and has its default prim.
    """
    _, _, Usd, _, _, _, _ = require_usd()
    stage = Usd.Stage.Open(str(path))
    if stage is None or not stage.GetDefaultPrim():
        return [f"{str(path)!r}: no stage or no default prim"]
    if structure_only:
        return []
    from pxr import UsdValidation
    reg = UsdValidation.ValidationRegistry()
    validators = reg.GetOrLoadAllValidators()
    ctx = UsdValidation.ValidationContext(validators)
    return [f"{e.GetName()}: {e.GetMessage()}" for e in ctx.Validate(stage)]

