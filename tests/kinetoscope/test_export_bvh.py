"""``kinetoscope export SCENE -o OUT.bvh``: the human's motion as BVH that reads back to the
same joint positions (the reader is an independent parse of the text the writer produced)."""

import json
from pathlib import Path

import numpy as np

from kinematics import bvh
from kinetoscope.cli import main
from kinetoscope.export.command import BVH_METRES_PER_UNIT
from kinetoscope.scene import load_scene

SCENE = Path(__file__).resolve().parents[2] / "data" / "scenes" / "compare.yaml"


def test_bvh_export_reads_back_to_the_same_joint_positions(tmp_path, capsys):
    out = tmp_path / "shot.bvh"
    assert main(["export", str(SCENE), "-o", str(out), "--fps", "12", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["format"] == "bvh" and payload["output"] == str(out)
    motion = bvh.read(out, scale=BVH_METRES_PER_UNIT)
    scene = load_scene(SCENE)
    anim = scene.animations(fps=12)[0]  # the keyframed motion (the physics pane is not exported)
    sk = scene.figure.skeleton
    assert motion.n_frames == payload["frames"] == anim.n_frames
    ours = anim.world[:, : len(sk.joints), :3, 3]  # the animation's joints are the skeleton's first
    theirs = motion.skeleton.fk(motion.poses)[..., :3, 3]
    names = [j.name for j in motion.skeleton.joints]
    cols = [names.index(j.name) for j in sk.joints]
    assert np.abs(theirs[:, cols] - ours).max() < 1e-6


def test_bvh_export_refuses_what_it_cannot_write(tmp_path, capsys):
    assert main(["export", str(SCENE), "-o", str(tmp_path / "x.fbx")]) == 2
    assert "export extension" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
