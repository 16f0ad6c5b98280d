"""``render SCENE -o still.png`` writes one still, not a folder of every frame."""

from pathlib import Path

import imageio.v3 as iio
import numpy as np

from kinetoscope.cli import main

SCENE = Path(__file__).resolve().parents[2] / "data" / "scenes" / "compare.yaml"


def _render(tmp_path, name, *args):
    out = tmp_path / name
    assert main(["render", str(SCENE), "-o", str(out), "--size", "160x120", *args]) == 0
    return out


def test_a_png_is_one_still_at_the_time_asked(tmp_path):
    plain = _render(tmp_path, "plain.png")
    assert plain.is_file() and not (tmp_path / "plain").exists()
    at0 = iio.imread(_render(tmp_path, "t0.png", "--time", "0"))
    first = iio.imread(_render(tmp_path, "f0.png", "--frames", "0:1"))
    assert np.array_equal(at0, first)  # --time 0 is frame 0
    later = iio.imread(_render(tmp_path, "t2.png", "--time", "1.2"))
    assert not np.array_equal(at0, later)  # the knee bend has moved on
    # no --time: the scene's mid-shot (compare.yaml has no 'still')
    mid = iio.imread(plain)
    assert not np.array_equal(mid, at0)


def test_the_scene_still_time_is_used_and_checked(tmp_path, capsys):
    text = SCENE.read_text(encoding="utf-8")
    scene = tmp_path / "s.yaml"
    scene.write_text(text + "\nstill: 1.2\n", encoding="utf-8")
    out = tmp_path / "s.png"
    assert main(["render", str(scene), "-o", str(out), "--size", "160x120"]) == 0
    assert np.array_equal(iio.imread(out), iio.imread(_render(tmp_path, "t.png", "--time", "1.2")))
    scene.write_text(text + "\nstill: -1\n", encoding="utf-8")
    assert main(["validate", str(scene)]) == 2
    assert "still" in capsys.readouterr().err


def test_a_range_of_frames_is_a_folder(tmp_path):
    out = _render(tmp_path, "r.png", "--frames", "0:3")
    assert not out.exists()
    assert sorted(p.name for p in (tmp_path / "r").iterdir()) == [
        "frame_00000.png", "frame_00001.png", "frame_00002.png"]


def test_a_time_past_the_end_is_refused(tmp_path, capsys):
    assert main(["render", str(SCENE), "-o", str(tmp_path / "x.png"), "--time", "99"]) == 2
    assert "--time 99" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_curves_json_names_the_plot_and_the_channels(tmp_path, capsys):
    import json
    out = tmp_path / "c.png"
    assert main(["curves", str(SCENE), "-o", str(out), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["output"] == str(out) and out.is_file()
    assert payload["channels"] and all("." in c for c in payload["channels"])
