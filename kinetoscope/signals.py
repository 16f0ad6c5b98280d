"""SIGINT, SIGTERM and SIGHUP stop a command the same way: temporaries removed, one line, 128 + n.

Python turns only SIGINT into an exception (:class:`KeyboardInterrupt`); SIGTERM and SIGHUP kill
the process outright, leaving a render's hidden ``.name.tmp.mp4`` beside the output. While a
command runs, :func:`handling` makes all three raise :class:`Interrupted` (a KeyboardInterrupt),
so every ``finally`` and ``with`` block unwinds: :func:`kinematics.files.atomic_path` removes its
temporary and the existing output is left as it was.

An exception raised while C++ code calls back into Python (a VTK observer, an imageio plugin) can
be swallowed by that library, and the command would go on. The signal is therefore also
remembered: long loops call :func:`check` once per frame, which raises it again, and the CLI's
last line of defence reports any error that escapes while a signal is pending as the interruption
it is.

When the signal lands where Python cannot raise (an at-fork hook as a render starts its encoder
process, a finaliser), Python reports the exception as "Exception ignored in ..." with a traceback
on stderr. Within :func:`handling` such an unraisable :class:`Interrupted` is dropped silently
(``sys.unraisablehook``): it is remembered, and :func:`check` or the CLI raises it again where it
can unwind, so the user sees one line, not a traceback.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading

__all__ = ["Interrupted", "HANDLED", "handling", "check", "pending", "exit_status", "describe"]

#: The signals handled like SIGINT (those this platform has).
HANDLED = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name))

_pending: int | None = None


class Interrupted(KeyboardInterrupt):
    """The command was stopped by signal :attr:`signum`."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = int(signum)


def _handler(signum, frame):
    global _pending
    _pending = int(signum)
    raise Interrupted(signum)


def _drop_unraisable_interrupt(previous_hook):
    """An unraisable-exception hook that drops :class:`Interrupted` (remembered in ``_pending``)
    and hands everything else to ``previous_hook``."""

    def hook(unraisable):
        if isinstance(unraisable.exc_value, Interrupted):
            return
        previous_hook(unraisable)

    return hook


def pending() -> int | None:
    """The signal received since :func:`handling` began (None if none)."""
    return _pending


def check() -> None:
    """Raise :class:`Interrupted` if a signal arrived (call once per frame in long loops)."""
    if _pending is not None:
        raise Interrupted(_pending)


def exit_status(signum: int) -> int:
    """The shell's status for a command stopped by ``signum``: 128 + n (130, 143, 129)."""
    return 128 + int(signum)


def describe(signum: int) -> str:
    """``"SIGTERM"`` for 15, and so on."""
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


@contextlib.contextmanager
def handling():
    """Within the block, SIGINT / SIGTERM / SIGHUP raise :class:`Interrupted`; the previous
    handlers come back afterwards. Outside the main thread (where Python allows no handlers)
    the block runs unchanged."""
    global _pending
    _pending = None
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {}
    previous_hook = sys.unraisablehook
    sys.unraisablehook = _drop_unraisable_interrupt(previous_hook)
    for s in HANDLED:
        try:
            previous[s] = signal.signal(s, _handler)
        except (ValueError, OSError):  # not settable here
            pass
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
        sys.unraisablehook = previous_hook
