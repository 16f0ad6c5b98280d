"""Packaging facts a user relies on: one version string, typed packages, a licence."""

import re
import tomllib
from importlib.metadata import version
from pathlib import Path

import kinetoscope

ROOT = Path(__file__).resolve().parents[1]


def test_one_version_string():
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert kinetoscope.__version__ == version("kinetoscope") == declared
    # no other file spells a version number of its own
    for path in ROOT.glob("*/__init__.py"):
        assert not re.search(r"__version__\s*=\s*['\"]\d", path.read_text()), path


def test_every_package_is_typed_and_the_licence_ships():
    for pkg in ("kinematics", "figures", "face", "dynamics", "kinetoscope"):
        assert (ROOT / pkg / "py.typed").is_file(), pkg
    assert "MIT License" in (ROOT / "LICENSE").read_text()


def test_no_file_refers_to_a_design_md_that_is_not_there():
    """The architecture page is docs/design.md; a bare ``DESIGN.md`` names a file the repository
    does not have (issue 21). bench/RESULTS.md keeps its dated notes as they were written."""
    assert not (ROOT / "DESIGN.md").exists()
    paths = [ROOT / "README.md", ROOT / "pyproject.toml"]
    for top in ("kinematics", "figures", "face", "dynamics", "kinetoscope", "tests", "docs", "bench", "data"):
        paths += [p for ext in ("py", "md", "yaml", "rst") for p in (ROOT / top).rglob(f"*.{ext}")]
    stale = []
    for path in paths:
        rel = path.relative_to(ROOT).as_posix()
        if rel in ("bench/RESULTS.md", "tests/test_packaging.py"):
            continue
        text = path.read_text(encoding="utf-8", errors="replace")
        stale += [f"{rel}:{text.count(chr(10), 0, m.start()) + 1}" for m in re.finditer(r"(?<![\w/])DESIGN\.md", text)]
    assert not stale, stale
