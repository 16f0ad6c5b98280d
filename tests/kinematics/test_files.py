import pytest

from kinematics.files import atomic_path


def test_atomic_path_renames_when_complete(tmp_path):
    dest = tmp_path / "sub" / "out.png"
    with atomic_path(dest) as tmp:
        assert tmp.parent == dest.parent and tmp.suffix == ".png"  # writers pick formats by suffix
        assert not dest.exists()
        tmp.write_bytes(b"done")
    assert dest.read_bytes() == b"done"
    assert [p.name for p in dest.parent.iterdir()] == ["out.png"]


def test_atomic_path_leaves_nothing_on_error(tmp_path):
    dest = tmp_path / "out.mp4"
    dest.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        with atomic_path(dest) as tmp:
            tmp.write_bytes(b"half")
            raise RuntimeError("interrupted")
    assert dest.read_bytes() == b"old"  # the previous file is untouched
    assert [p.name for p in tmp_path.iterdir()] == ["out.mp4"]
