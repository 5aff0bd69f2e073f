"""One writer per directory: an advisory lock held for the life of a command.

Two commands writing into one run directory destroy each other's files (measured: two ``pack --out
D`` at once failed with "Cannot open restart file"). :func:`directory_lock` takes an exclusive
``flock`` on ``DIR/.granwave.lock`` and writes the holder's PID into it; a second command is refused
at once, naming that PID. The kernel releases the lock when its process dies, however it dies, so
a stale lock is simply taken over. Re-entrant within one process (a study locks its directory and
then each of its runs).
"""

from __future__ import annotations

import fcntl
import os
import threading
from contextlib import contextmanager
from pathlib import Path

from .errors import InputError

__all__ = ["directory_lock", "locked", "LOCK_FILE"]

LOCK_FILE = ".granwave.lock"

_held: dict[Path, list] = {}  # directory → [fd, depth]
_guard = threading.Lock()


def _holder(fd: int) -> str:
    try:
        return os.pread(fd, 64, 0).decode(errors="replace").strip() or "unknown"
    except OSError:
        return "unknown"


@contextmanager
def directory_lock(path: str | os.PathLike):
    """Hold ``path``'s lock (the directory is created) for the ``with`` block; an :class:`InputError`
    naming the other process when another command holds it."""
    d = Path(path).resolve()
    with _guard:
        if d in _held:
            _held[d][1] += 1
            fd = None
        else:
            d.mkdir(parents=True, exist_ok=True)
            fd = os.open(d / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o666)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                pid = _holder(fd)
                os.close(fd)
                raise InputError(f"{d} is in use by another granwave command (PID {pid}): wait for it to finish, or write "
                                 "into another directory (--out)") from None
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
            _held[d] = [fd, 1]
    try:
        yield d
    finally:
        with _guard:
            _held[d][1] -= 1
            if _held[d][1] == 0:
                fd = _held.pop(d)[0]
                os.ftruncate(fd, 0)
                fcntl.flock(fd, fcntl.LOCK_UN)
                os.close(fd)


def locked(argument: str):
    """Decorate a function that writes into the directory given as its parameter ``argument``: it
    runs holding that directory's lock (a study, for the life of all its samples)."""
    import functools
    import inspect

    def decorate(func):
        signature = inspect.signature(func)

        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            with directory_lock(signature.bind(*args, **kwargs).arguments[argument]):
                return func(*args, **kwargs)

        return wrapper

    return decorate
