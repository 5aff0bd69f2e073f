"""SIGTERM handled as Ctrl-C: the engine stopped cleanly, checkpoints kept, the command's own exit status.

A batch system or ``kill`` sends SIGTERM; Python's default is to die at once, leaving a running
engine and a half-moved run directory. :func:`terminate_as_interrupt` turns it into
:class:`Terminated`, a ``KeyboardInterrupt``, so every clean-up written for Ctrl-C (the engine
stopped, the scratch moved to ``failed/``, the lock released) runs for it too.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

__all__ = ["Terminated", "terminate_as_interrupt", "exit_status"]


class Terminated(KeyboardInterrupt):
    """The process received SIGTERM."""


def _raise_terminated(signum, frame):
    raise Terminated()


@contextmanager
def terminate_as_interrupt():
    """Within the block (main thread only), SIGTERM raises :class:`Terminated`."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def exit_status(exc: BaseException) -> int:
    """128 + the signal's number: 143 for SIGTERM, 130 for SIGINT (Ctrl-C)."""
    return 143 if isinstance(exc, Terminated) else 130
