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
