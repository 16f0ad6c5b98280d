"""Find and read the shipped data folder (``data/`` at the repository root).

A checkout (and an editable install) keeps ``data/`` beside the packages; an installed wheel
carries it under ``<prefix>/share/kinetoscope/data`` (see ``pyproject.toml``). The environment
variable ``KINETOSCOPE_DATA`` overrides both.
"""

from __future__ import annotations

import os
import site
import sys
import sysconfig
from functools import lru_cache
from pathlib import Path

import yaml

from .errors import DataFileError

__all__ = ["data_dir", "data_path", "load_yaml", "candidate_data_dirs", "find_data_dir"]

_MARKER = "joints.yaml"  # a file every complete data folder holds


def candidate_data_dirs() -> list[Path]:
    """Folders that may hold the data, in the order they are tried.

    Returns
    -------
    list of Path
        ``$KINETOSCOPE_DATA`` (if set), the checkout's ``data/``, then the wheel layouts
        (``<prefix>/share/kinetoscope/data`` for the running prefix, the base prefix and the
        user base).
    """
    out: list[Path] = []
    env = os.environ.get("KINETOSCOPE_DATA")
    if env:
        out.append(Path(env))
    out.append(Path(__file__).resolve().parent.parent / "data")
    prefixes = [sysconfig.get_path("data"), sys.prefix, sys.base_prefix, getattr(site, "USER_BASE", None)]
    for prefix in prefixes:
        if prefix:
            p = Path(prefix) / "share" / "kinetoscope" / "data"
            if p not in out:
                out.append(p)
    return out


def find_data_dir(candidates: list[Path]) -> Path:
    """Return the first candidate folder that holds a complete data folder.

    Raises
    ------
    DataFileError
        If none does; the message lists every folder tried.
    """
    for c in candidates:
        if (Path(c) / _MARKER).is_file():
            return Path(c)
    tried = ", ".join(str(c) for c in candidates)
    raise DataFileError(f"Kinetoscope's data folder was not found (looked for {_MARKER} in: {tried}); "
                        "set KINETOSCOPE_DATA to the folder")


@lru_cache(maxsize=1)
def data_dir() -> Path:
    """The data folder in use (cached)."""
    return find_data_dir(candidate_data_dirs())


def data_path(*parts: str) -> Path:
    """Path of a shipped data file, e.g. ``data_path("scenes", "demo.yaml")``.

    Raises
    ------
    DataFileError
        If the file does not exist.
    """
    p = data_dir().joinpath(*parts)
    if not p.exists():
        raise DataFileError(f"shipped data file {'/'.join(parts)!r} not found in {data_dir()}")
    return p


def load_yaml(path) -> object:
    """Read a YAML file, turning syntax errors into :class:`DataFileError` naming file and line.

    Parameters
    ----------
    path : str or Path
        The file. A relative path that does not exist is looked up in the data folder.
    """
    p = Path(path)
    if not p.is_absolute() and not p.exists():
        p = data_path(*p.parts)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise DataFileError(f"{p}: cannot read ({exc.strerror})") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f":{mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise DataFileError(f"{p}{line}: invalid YAML ({problem})") from None
