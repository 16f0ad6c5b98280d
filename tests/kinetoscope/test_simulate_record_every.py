"""``kinetoscope simulate --record-every N``: a long run keeps one state in N steps (issue 22)."""

from __future__ import annotations

import json

import pytest

from kinetoscope import cli


def test_record_every_keeps_the_frames_and_refuses_zero(tmp_path, capsys):
    scene = tmp_path / "s.yaml"  # 25 fps at the 2 ms timestep: a frame every 20 steps
    scene.write_text("fps: 25\nduration: 0.6\nface: {enabled: false}\nsize: 96x80\n"
                     "keys:\n  left_shoulder.flexion: [[0, 0], [0.6, 40]]\n")
    assert cli.main(["simulate", str(scene), "--mode", "passive", "--json"]) == 0
    full = json.loads(capsys.readouterr().out)
    assert cli.main(["simulate", str(scene), "--mode", "passive", "--json", "--record-every", "20"]) == 0
    kept = json.loads(capsys.readouterr().out)
    # the frames fall on kept steps: the simulated motion at the frames is the same
    assert kept["rms_joint_error_deg"] == pytest.approx(full["rms_joint_error_deg"], rel=1e-9, abs=1e-12)
    assert kept["fell"] == full["fell"]
    # the per-step extremes see only the kept steps
    assert kept["max_floor_penetration_m"] <= full["max_floor_penetration_m"] + 1e-12
    assert cli.main(["simulate", str(scene), "--mode", "passive", "--record-every", "0"]) == 2
    err = capsys.readouterr().err
    assert "--record-every: '0' must be at least 1" in err and len(err.strip().splitlines()) == 1
