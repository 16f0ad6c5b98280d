"""Readers of MakeHuman's files and the archive build script (figures.makehuman.readers / build_data)."""

import json
from pathlib import Path

import numpy as np
import pytest

from figures.makehuman import build_data, data
from figures.makehuman.readers import (
    read_mhskel,
    read_mhw,
    read_modifiers,
    read_obj,
    read_target,
)
from kinematics.errors import DataFileError

HERE = Path(__file__).resolve().parent.parent / "data" / "makehuman"
MUSCLED = HERE / "universal-male-young-maxmuscle-averageweight.target"


def test_real_obj_groups_and_joint_cubes():
    mesh = read_obj(HERE / "base.obj")
    assert len(mesh.vertices) == 19158
    body = mesh.group_vertices("body")
    assert len(body) == 13380 and mesh.groups["body"].shape == (13378, 4)
    cubes = mesh.joint_centres()
    assert len(cubes) == 125
    # a joint cube's centre is the mean of its 8 corners; the pelvis sits on the midline
    assert abs(cubes["pelvis"][0]) < 1e-9
    assert {"helper-l-eye", "helper-r-eye", "helper-upper-teeth", "helper-tongue"} <= set(mesh.groups)


def test_obj_errors_name_file_and_line(tmp_path):
    p = tmp_path / "m.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 x\n")
    with pytest.raises(DataFileError, match=r"m\.obj:3: vertex"):
        read_obj(p)
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\ng body\nf 1 2 9\n")
    with pytest.raises(DataFileError, match=r"m\.obj:5: face corner 9 outside the file's 3 vertices"):
        read_obj(p)
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\ng helper-tights\nf 1 2 3\n")
    with pytest.raises(DataFileError, match=r"m\.obj: no 'body' group.*helper-tights"):
        read_obj(p)
    p.write_text("v 0 0 0\nf 1 1 1\n")
    with pytest.raises(DataFileError, match=r"m\.obj:2: face before any 'g' group"):
        read_obj(p)


def test_target_reader_and_errors(tmp_path):
    idx, d = read_target(MUSCLED, 19158)
    assert len(idx) > 1000 and d.shape == (len(idx), 3)
    # the file's first data line, read by hand
    first = next(line for line in MUSCLED.read_text().splitlines() if line and not line.startswith("#"))
    i, *xyz = first.split()
    assert idx[0] == int(i) and np.allclose(d[0], [float(x) for x in xyz])
    p = tmp_path / "bad.target"
    p.write_text("# header\n10 0.1 0.2 0.3\n11 0.1 zz 0.3\n")
    with pytest.raises(DataFileError, match=r"bad\.target:3: '11 0\.1 zz 0\.3' is not 'vertex dx dy dz'"):
        read_target(p)
    p.write_text("10 0.1 0.2 0.3\n10 0 0 0\n")
    with pytest.raises(DataFileError, match=r"bad\.target:2: vertex 10 repeated \(first on line 1\)"):
        read_target(p)
    p.write_text("99 0 0 0\n")
    with pytest.raises(DataFileError, match=r"bad\.target:1: vertex 99 out of range \(valid: 0\.\.9\)"):
        read_target(p, 10)


def test_json_readers_errors(tmp_path):
    p = tmp_path / "s.mhskel"
    p.write_text('{\n "bones": {\n  "a": {"head": "h", "tail": "t"\n }\n}')
    with pytest.raises(DataFileError, match=r"s\.mhskel:\d+: not valid JSON"):
        read_mhskel(p)
    p.write_text(json.dumps({"bones": {"a": {"head": "h", "tail": "t", "parent": "zz"}},
                             "joints": {"h": [0], "t": [1]}}, indent=1))
    with pytest.raises(DataFileError, match=r"bone 'a': unknown parent 'zz'"):
        read_mhskel(p)
    w = tmp_path / "w.mhw"
    w.write_text(json.dumps({"weights": {"a": [[0, 0.5], [1, -0.2]]}}, indent=1))
    with pytest.raises(DataFileError, match=r"w\.mhw:\d+: bone 'a': weight -0\.2 is not a finite number >= 0"):
        read_mhw(w)
    m = tmp_path / "mods.json"
    m.write_text('[{"group": "x"}]')
    with pytest.raises(DataFileError, match=r"mods\.json: entry 0"):
        read_modifiers(m)


def _tiny_source(root: Path) -> Path:
    """A two-triangle 'body', two joint cubes, two eye helpers, a skeleton, weights, targets."""
    src = root / "src"
    (src / "targets").mkdir(parents=True)
    (src / "modifiers").mkdir()
    lines = ["v 0 0 0", "v 1 0 0", "v 1 1 0", "v 0 1 0"]
    cube = [f"v {x} {y} {z}" for x in (0, .2) for y in (0, .2) for z in (0, .2)]
    lines += cube + [c.replace("v ", "v 1") for c in cube]  # joints a (4..11), b (12..19)
    lines += ["v 5 5 5", "v 5 6 5", "v 5 5 6", "v 6 5 5", "v 6 6 5", "v 6 5 6", "v 7 7 7"]
    obj = "\n".join(lines) + "\ng body\nf 1 2 3 4\ng joint-a\nf 5 6 7 8\ng joint-b\nf 13 14 15 16\n" \
        "g helper-l-eye\nf 21 22 23\ng helper-r-eye\nf 24 25 26\ng helper-hair\nf 27 27 27\n"
    (src / "base.obj").write_text(obj)
    skel = {"bones": {"root": {"head": "a", "tail": "b", "parent": None}},
            "joints": {"a": list(range(4, 12)), "b": list(range(12, 20))}}
    (src / "default.mhskel").write_text(json.dumps(skel))
    (src / "default_weights.mhw").write_text(json.dumps({"weights": {"root": [[0, 1], [1, 1], [2, 1], [3, 0.5]]}}))
    (src / "targets" / "universal-male-young-maxmuscle-averageweight.target").write_text(
        "# c\n0 .001 -.002 .003\n26 1 1 1\n")
    (src / "targets" / "other.target").write_text("0 1 1 1\n")  # not a macro target: left out
    mods = [{"group": "macrodetails", "modifiers": [{"macrovar": "Gender"}, {"macrovar": "Age"}]},
            {"group": "macrodetails-universal", "modifiers": [{"macrovar": "Muscle"}, {"macrovar": "Weight"}]},
            {"group": "macrodetails-height", "modifiers": [{"macrovar": "Height"}]}]
    (src / "modifiers" / "modeling_modifiers.json").write_text(json.dumps(mods))
    (src / "LICENSE.ASSETS.md").write_text("CC0 1.0 Universal\n")
    return src


def _licence_record(pairs) -> bytes:
    """MakeHuman's licence record layout: an object array (S1 chars, uint32 lengths)."""
    import io
    strings = [x.encode() for kv in pairs for x in kv]
    rec = np.empty(2, dtype=object)
    rec[0] = np.frombuffer(b"".join(strings), dtype="S1")
    rec[1] = np.array([len(x) for x in strings], dtype=np.uint32)
    buf = io.BytesIO()
    np.save(buf, rec, allow_pickle=True)
    return buf.getvalue()


def _tiny_wheel(root, licence="CC0", muscled=((0, 1, -2, 3), (26, 1000, 1000, 1000))):
    """A wheel whose targets.npz has the compiled layout: uint16 .index, int16 .vector (K, 3)."""
    import io
    import zipfile
    arrays = {}

    def put(key, idx, vec):
        arrays[f"targets/macrodetails/{key}.index"] = np.asarray(idx, dtype=np.uint16)
        arrays[f"targets/macrodetails/{key}.vector"] = np.asarray(vec, dtype=np.int16).reshape(-1, 3)

    for r, race in enumerate(build_data.RACES):
        for s, sex in enumerate(build_data.MACRO_SEXES):
            for a, age in enumerate(build_data.MACRO_AGES):
                # vertex 1 moves by (race + 1) * 10 + sex * 100 + age thousandths along x; the
                # dropped hair vertex 26 too
                put(f"{race}-{sex}-{age}", [1, 26], [[(r + 1) * 10 + s * 100 + a, 0, 0], [5, 5, 5]])
    for name in build_data.WHEEL_UNIVERSAL:
        put(name, [2] if "minmuscle-minweight" in name else [], [[7, 8, 9]] if "minmuscle-minweight" in name else [])
    put("universal-male-young-maxmuscle-averageweight", [m[0] for m in muscled], [m[1:] for m in muscled])
    npz = io.BytesIO()
    with zipfile.ZipFile(npz, "w") as z:
        for k, v in arrays.items():
            b = io.BytesIO()
            np.save(b, v, allow_pickle=False)
            z.writestr(k + ".npy", b.getvalue())
        z.writestr("targets/targets.license.npy", _licence_record([("author", "MakeHuman Team"),
                                                                    ("license", licence)]))
    path = root / "makehuman-1.3.2-py3-none-any.whl"
    with zipfile.ZipFile(path, "w") as whl:
        whl.writestr("makehuman/data/targets.npz", npz.getvalue())
    return path


def test_build_data_on_a_tiny_source(tmp_path):
    src = _tiny_source(tmp_path)
    out = build_data.build(src, tmp_path / "out", _tiny_wheel(tmp_path))
    assert (tmp_path / "out" / "NOTICE").read_text().count("CC0") >= 1
    assert (tmp_path / "out" / "LICENSE.md").read_text() == "CC0 1.0 Universal\n"
    z = np.load(out)
    assert int(z["n_body"]) == 4 and z["faces"].dtype == np.uint16
    # kept: body, both cubes, both eye helpers; the hair helper's vertex 26 is dropped
    assert len(z["vertices"]) == 4 + 16 + 6
    names = list(z["target_names"])
    assert names == ["universal-male-young-maxmuscle-averageweight", *build_data.WHEEL_UNIVERSAL]
    # int16 thousandths of a decimetre: exact for three decimals, the dropped vertex left out;
    # stored axis by axis (3, K); the children's non-empty universal targets from the wheel follow
    assert z["target_delta_mdm"].T.tolist() == [[1, -2, 3], [7, 8, 9], [7, 8, 9]]
    assets = data.load(str(out))
    idx, d = assets.targets["universal-male-young-maxmuscle-averageweight"]
    assert idx.tolist() == [0]
    # the unit change: (dx, dy, dz) dm -> (dz, dx, dy) * 0.1 m
    assert np.allclose(d[0], [0.0003, 0.0001, -0.0002], atol=1e-15)
    assert np.allclose(assets.joint_positions()["b"], data.to_engine([10.1, 0.1, 0.1]))
    # the gender/age shapes: the mean of the three races, exactly, dense over the kept vertices
    for s, sex in enumerate(build_data.MACRO_SEXES):
        for a, age in enumerate(build_data.MACRO_AGES):
            idx, d = assets.targets[f"macro-{sex}-{age}"]
            assert len(idx) == 26
            mean_mdm = np.mean([(r + 1) * 10 + s * 100 + a for r in range(3)])
            expect = np.zeros((26, 3))
            expect[1] = data.to_engine([mean_mdm * 1e-3, 0, 0])
            assert np.array_equal(d, expect)
    assert "CC0" in (tmp_path / "out" / "NOTICE").read_text()


def test_build_data_refuses_a_wheel_that_is_not_cc0_or_another_mesh(tmp_path):
    src = _tiny_source(tmp_path)
    (tmp_path / "a").mkdir()
    with pytest.raises(DataFileError, match=r"licence is 'AGPL3', not CC0"):
        build_data.build(src, tmp_path / "out", _tiny_wheel(tmp_path / "a", licence="AGPL3"))
    (tmp_path / "b").mkdir()
    with pytest.raises(DataFileError, match=r"universal-male-young-maxmuscle-averageweight.target: differs "
                                            r"from the wheel's"):
        build_data.build(src, tmp_path / "out", _tiny_wheel(tmp_path / "b", muscled=((0, 1, -2, 4),)))
    with pytest.raises(DataFileError, match=r"cannot read the wheel"):
        build_data.build(src, tmp_path / "out", tmp_path / "none.whl")
    assert not (tmp_path / "out" / "makehuman.npz").exists()


def test_build_data_cli_reports_bad_input(tmp_path, capsys):
    src = _tiny_source(tmp_path)
    (src / "targets" / "universal-male-young-maxmuscle-averageweight.target").write_text("0 .0001 0 0\n")
    assert build_data.main([str(src), "--out", str(tmp_path / "o"), "--wheel", str(_tiny_wheel(tmp_path))]) == 2
    assert "more than three decimals" in capsys.readouterr().err
    assert not (tmp_path / "o" / "makehuman.npz").exists()


def test_shipped_archive_matches_the_text_files():
    assets = data.load()
    mesh = read_obj(HERE / "base.obj")
    nb = assets.n_body
    assert nb == 13380
    # float32 storage keeps the OBJ's four decimals (|v| < 10 dm) to better than 1e-6 m
    assert np.abs(assets.vertices[:nb] - data.to_engine(mesh.vertices[:nb])).max() < 1e-6
    assert np.array_equal(assets.quads, mesh.groups["body"])
    idx, d = read_target(MUSCLED)
    sidx, sd = assets.targets[MUSCLED.stem]
    body = idx < nb
    assert np.array_equal(sidx[sidx < nb], idx[body])
    assert np.abs(sd[sidx < nb] - data.to_engine(d[body])).max() < 1e-12
    assert Path(data.data_path("makehuman", "NOTICE")).exists()
    assert Path(data.data_path("makehuman", "makehuman.npz")).stat().st_size < 1.5 * 2 ** 20
    notice = Path(data.data_path("makehuman", "NOTICE")).read_text()
    assert "makehuman-1.3.2-py3-none-any.whl" in notice and "license CC0" in notice
