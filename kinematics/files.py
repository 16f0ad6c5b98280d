"""Atomic output files: write to a temporary name in the destination folder, rename when complete.

An interrupted render, plot or export therefore never leaves a half-written file behind under the
requested name. Before the rename the temporary file is *checked* for the formats whose writers
can fail without raising (ffmpeg on a full disk exits cleanly with an MP4 that has no index): an
incomplete file raises :class:`IncompleteOutputError`, the temporary is removed and the old output
stays as it was. A new output gets the usual permissions (``0666`` less the umask), not the
``0600`` of a temporary file. It lives in the lowest layer so that every package writes files the
same way.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .errors import OutputError

__all__ = ["atomic_path", "make_folder", "check_writable", "verify_output", "IncompleteOutputError"]

#: OS errors that mean "not a place an output can go" (bad input), as opposed to a full disk or
#: an I/O failure, which stay OSError.
_PLACE_ERRNOS = {errno.ENOENT, errno.ENOTDIR, errno.EEXIST, errno.EISDIR, errno.EACCES,
                 errno.EPERM, errno.EROFS}


class IncompleteOutputError(OSError):
    """A writer finished without an error but left an incomplete file (a full disk, a killed
    encoder). Not bad input: the CLI reports it as an internal error (exit status 1)."""


def _mp4_problem(f, n: int) -> str | None:
    # ISO base media: a chain of boxes (32-bit size, 4-byte type; size 1 = 64-bit size follows,
    # size 0 = to the end) that must cover the file exactly and hold the index ('moov') and the
    # media data ('mdat'). Only the box headers are read, so a long video costs a few seeks.
    seen, pos = set(), 0
    while pos < n:
        f.seek(pos)
        head = f.read(16)
        if len(head) < 8:
            return f"{n - pos} stray bytes at the end"
        size, kind = int.from_bytes(head[:4], "big"), head[4:8]
        if size == 1:
            if len(head) < 16:
                return "a truncated box header"
            size = int.from_bytes(head[8:16], "big")
        elif size == 0:
            size = n - pos
        if size < 8 or pos + size > n:
            return f"the {kind.decode('latin-1')!r} box runs past the end of the file"
        seen.add(kind)
        pos += size
    missing = [k.decode() for k in (b"ftyp", b"moov", b"mdat") if k not in seen]
    return f"no {', '.join(repr(m) for m in missing)} box (the index or the data)" if missing else None


def _ends(f, n: int, k: int) -> bytes:
    f.seek(max(0, n - k))
    return f.read(k)


def _png_problem(f, n: int) -> str | None:
    if f.read(8) != b"\x89PNG\r\n\x1a\n":
        return "no PNG signature"
    tail = _ends(f, n, 12)
    return None if tail[:4] == b"\x00\x00\x00\x00" and tail[4:8] == b"IEND" else \
        "no IEND chunk at the end (truncated)"


def _gif_problem(f, n: int) -> str | None:
    if f.read(6) not in (b"GIF87a", b"GIF89a"):
        return "no GIF header"
    return None if _ends(f, n, 1) == b"\x3b" else "no GIF trailer at the end (truncated)"


def _json_problem(f, n: int) -> str | None:
    import json
    try:
        json.loads(f.read().decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as exc:
        return f"not complete JSON ({exc})"
    return None


def _glb_problem(f, n: int) -> str | None:
    head = f.read(12)
    if head[:4] != b"glTF" or len(head) < 12:
        return "no GLB header"
    declared = int.from_bytes(head[8:12], "little")
    return None if declared == n else \
        f"the header declares {declared} bytes but the file has {n} (truncated)"


#: Checks of a finished file by suffix: each reads the open file of n bytes and returns what is
#: wrong, or None.
_CHECKS = {".mp4": _mp4_problem, ".m4v": _mp4_problem, ".mov": _mp4_problem,
           ".png": _png_problem, ".gif": _gif_problem, ".json": _json_problem,
           ".glb": _glb_problem}


def verify_output(path: str | os.PathLike, suffix: str | None = None) -> None:
    """Raise :class:`IncompleteOutputError` if a written file of a known kind is incomplete.

    Parameters
    ----------
    path : str or PathLike
        The file to check.
    suffix : str, optional
        The format, as a file suffix (default: ``path``'s own). Files of other kinds than
        ``.mp4 .m4v .mov .png .gif .json .glb`` are only checked to exist and be non-empty when
        a check is asked for.
    """
    path = Path(path)
    kind = (suffix or path.suffix).lower()
    n = path.stat().st_size
    problem = "the file is empty" if n == 0 else None
    if problem is None and kind in _CHECKS:
        with open(path, "rb") as f:
            problem = _CHECKS[kind](f, n)
    if problem:
        raise IncompleteOutputError(f"the {kind.lstrip('.') or 'output'} writer left an incomplete "
                                    f"file ({problem}); the disk may be full")


def _default_mode() -> int:
    # the permissions open() would give a new file: 0666 less the process umask (read by setting
    # and restoring it; no thread of ours creates files meanwhile)
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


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
def atomic_path(path: str | os.PathLike, *, verify: bool = True) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` when the block succeeds.

    The temporary name keeps the destination's suffix (``.png``, ``.mp4``...) so that writers
    which choose a format from the extension still do. When the block ends, the file is checked
    (:func:`verify_output`) and given the usual permissions of a new file, then renamed. On an
    exception, or if the check fails, the temporary file is removed and ``path`` is left
    untouched.

    Parameters
    ----------
    path : str or PathLike
        The final destination. Its folder is created if missing.
    verify : bool, optional
        Check the finished file by its suffix before the rename (default True).

    Raises
    ------
    OutputError
        If the destination is a folder, or its folder cannot be created or written to (the
        message names the path and why). Other OS failures (a full disk...) stay ``OSError``.
    IncompleteOutputError
        If the writer returned but the file is incomplete (``verify``).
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
        if verify:
            try:
                verify_output(tmp, dest.suffix)
            except IncompleteOutputError as exc:
                raise IncompleteOutputError(f"{exc}; {str(dest)!r} was left as it was") from None
        os.chmod(tmp, _default_mode())
        os.replace(tmp, dest)
    finally:
        if tmp.exists():
            tmp.unlink()
