"""Benchmark: GLB export of the built-in demo, seconds and bytes.

Ours: :func:`kinetoscope.export.gltf.build_gltf` + :func:`~kinetoscope.export.gltf.glb_bytes` of
the sampled demo (the skinned body with its 26-joint skeleton, 156 frames of animation, the face
with 28 dense FACS morph targets and their weights, table, cup, floor, camera), written to a
file. The scene's evaluation (IK, the face rig, the skin build) is timed apart
(``sample_s``): it is the engine's work, not the exporter's.

Peer: trimesh's GLB export (``trimesh.Scene.export(file_type="glb")``) of the same static meshes
at the rest pose (skin, face, props): the same geometry, without the skeleton, skin weights,
morph targets and animation that only ours writes. Same run, best of 5 each.

Run ``python bench/export.py``; the last stdout line is one JSON object.
"""

from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

from figures.export import to_gltf_frame
from kinetoscope.export.gltf import build_gltf, glb_bytes
from kinetoscope.export.sampling import shot_from_scene
from kinetoscope.scene import load_scene

REPEATS = 5
DEMO = Path(__file__).resolve().parents[1] / "data" / "scenes" / "demo.yaml"


def best_of(fn, repeats=REPEATS):
    best, out = np.inf, None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main() -> None:
    t = time.perf_counter()
    shot = shot_from_scene(load_scene(DEMO), None, "facs")
    sample_s = time.perf_counter() - t
    folder = Path(tempfile.mkdtemp(prefix="kinetoscope-bench-export-"))

    def ours() -> int:
        doc, binary = build_gltf(shot, "linear")
        data = glb_bytes(doc, binary)
        (folder / "ours.glb").write_bytes(data)
        return len(data)

    meshes = [trimesh.Trimesh(to_gltf_frame(shot.skin.vertices), shot.skin.faces, process=False),
              trimesh.Trimesh(to_gltf_frame(shot.face.neutral), shot.face.faces, process=False)]
    meshes += [trimesh.Trimesh(to_gltf_frame(p.vertices), p.faces, process=False) for p in shot.props]

    def peer() -> int:
        data = trimesh.Scene(meshes).export(file_type="glb")
        (folder / "peer.glb").write_bytes(data)
        return len(data)

    ours_s, ours_bytes = best_of(ours)
    peer_s, peer_bytes = best_of(peer)
    for f in folder.iterdir():
        f.unlink()
    folder.rmdir()
    take = shot.takes[0]
    print(f"demo: {take.n_frames} frames, {shot.skeleton.n_joints} joints, {shot.skin.n_vertices} skin "
          f"vertices, {len(shot.face.names)} face targets x {len(shot.face.neutral)} vertices")
    print(f"sample (scene evaluation, not timed below): {sample_s:.2f} s")
    print(f"ours  (skinned, animated, morph targets): {ours_s:.3f} s, {ours_bytes} bytes")
    print(f"peer  (trimesh, static rest meshes only): {peer_s:.3f} s, {peer_bytes} bytes")
    print(json.dumps({"benchmark": "export", "frames": take.n_frames, "glb_export_s": round(ours_s, 4),
                      "glb_bytes": ours_bytes, "sample_s": round(sample_s, 2),
                      "peer_trimesh_static_glb_s": round(peer_s, 4), "peer_glb_bytes": peer_bytes,
                      "time_ratio_vs_trimesh_static": round(ours_s / peer_s, 3)}))


if __name__ == "__main__":
    main()
