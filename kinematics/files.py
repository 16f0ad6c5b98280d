"""Atomic output files: write to a temporary name in the destination folder, rename when complete.

An interrupted render, plot or export therefore never leaves a half-written file behind under the
requested name. It lives in the lowest layer so that every package writes files the same way.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .errors import OutputError

__all__ = ["atomic_path", "make_folder", "check_writable"]

#: OS errors that mean "not a place an output can go" (bad input), as opposed to a full disk or
#: an I/O failure, which stay OSError.
_PLACE_ERRNOS = {errno.ENOENT, errno.ENOTDIR, errno.EEXIST, errno.EISDIR, errno.EACCES,
                 errno.EPERM, errno.EROFS}


def _file_in_the_way(path: Path) -> Path | None:
    """The nearest existing ancestor of ``path`` when it is a file (where a folder must be)."""
    for parent in path.parents:
        if parent.exists():
            return None if parent.is_dir() else parent
    return None


def _why(path: Path, exc: OSError) -> str:
    """Why ``path`` cannot be written: a file where a folder should be, or the OS's reason."""
    blocker = _file_in_the_way(path)
    if blocker is not None:
        return f"{str(blocker)!r} is a file, not a folder"
    name = str(exc.filename or "")
    # add the path the OS names, unless it is the destination itself or our temporary file
    where = f" ({name})" if name and name != str(path) and ".tmp" not in Path(name).name else ""
    return f"{exc.strerror or exc}{where}"


def check_writable(path: str | os.PathLike) -> Path:
    """Raise :class:`~kinematics.errors.OutputError` early if ``path`` cannot be an output.

    Nothing is created: the nearest existing ancestor must be a folder, and ``path`` itself, if
    it exists, must not be a folder (a rename would fail after all the work is done).
    """
    dest = Path(path)
    if dest.is_dir():
        raise OutputError(f"cannot write {str(dest)!r}: it is a folder; give a file name")
    blocker = _file_in_the_way(dest)
    if blocker is not None:
        raise OutputError(f"cannot write {str(dest)!r}: {str(blocker)!r} is a file, not a folder")
    return dest


def make_folder(path: str | os.PathLike) -> Path:
    """Create the folder ``path`` (and its parents); :class:`~kinematics.errors.OutputError`
    naming it and why if that is impossible (a file in the way, no permission, read-only)."""
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        if exc.errno not in _PLACE_ERRNOS:
            raise
        if folder.exists() and not folder.is_dir():
            raise OutputError(f"cannot write into {str(folder)!r}: it is a file, not a folder") from None
        raise OutputError(f"cannot create the folder {str(folder)!r}: {_why(folder, exc)}") from None
    return folder


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` when the block succeeds.

    The temporary name keeps the destination's suffix (``.png``, ``.mp4``...) so that writers
    which choose a format from the extension still do. On an exception the temporary file is
    removed and ``path`` is left untouched.

    Parameters
    ----------
    path : str or PathLike
        The final destination. Its folder is created if missing.

    Raises
    ------
    OutputError
        If the destination is a folder, or its folder cannot be created or written to (the
        message names the path and why). Other OS failures (a full disk...) stay ``OSError``.
    """
    dest = Path(path)
    if dest.is_dir():
        raise OutputError(f"cannot write {str(dest)!r}: it is a folder; give a file name")
    make_folder(dest.parent)
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{dest.stem}.", suffix=f".tmp{dest.suffix}",
                                        dir=dest.parent)
    except OSError as exc:
        if exc.errno not in _PLACE_ERRNOS:
            raise
        raise OutputError(f"cannot write {str(dest)!r}: {_why(dest, exc)}") from None
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.replace(tmp, dest)
    finally:
        if tmp.exists():
            tmp.unlink()
