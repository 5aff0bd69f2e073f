"""Starting LAMMPS in-process, and asking it what it can do.

The PyPI ``lammps`` wheel links ``libmpi.so.12`` from the ``mpich`` wheel,
which is not on the loader path; setting ``LD_LIBRARY_PATH`` from inside
Python is too late. :func:`preload_mpi` loads that library with
``RTLD_GLOBAL`` before ``lammps`` is imported, so no user ever sets an
environment variable. It is called when ``granwave`` is imported.
"""

from __future__ import annotations

import ctypes
import importlib.metadata
import sys
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from ..errors import EngineError

__all__ = [
    "preload_mpi",
    "import_lammps",
    "start_lammps",
    "EngineInfo",
    "engine_info",
    "require_styles",
    "STYLES_OF_INTEREST",
]

STYLES_OF_INTEREST: dict[str, tuple[str, ...]] = {
    "pair": ("granular", "gran/hooke", "gran/hooke/history", "gran/hertz/history", "zero"),
    "bond": ("harmonic",),
    "fix": ("nve", "nve/sphere", "deform", "deform/pressure", "press/berendsen", "viscous",
            "ave/chunk", "store/state", "external"),
    "compute": ("contact/atom", "pair/local", "displace/atom", "chunk/atom", "stress/atom"),
}
"""The styles granwave's scenes use, reported by ``granwave info``."""

PACKAGES_OF_INTEREST = ("GRANULAR", "MOLECULE", "EXTRA-FIX", "EXTRA-COMPUTE", "BPM", "OPENMP")


def _mpich_library() -> Path | None:
    """Path of the mpich wheel's libmpi.so.12, or None."""
    try:
        files = importlib.metadata.files("mpich") or []
    except importlib.metadata.PackageNotFoundError:
        files = []
    for f in files:
        if f.name == "libmpi.so.12":
            p = Path(f.locate())
            if p.exists():
                return p.resolve()
    p = Path(sys.prefix) / "lib" / "libmpi.so.12"
    return p if p.exists() else None


@lru_cache(maxsize=1)
def preload_mpi() -> str | None:
    """Load the mpich wheel's libmpi globally (idempotent); return its path or None.

    >>> preload_mpi() == preload_mpi()                  # once loaded, the same library
    True
    """
    path = _mpich_library()
    if path is None:
        return None
    try:
        ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
    except OSError:
        return None
    return str(path)


def import_lammps():
    """The ``lammps`` Python module, after the MPI preload; :class:`EngineError` if absent."""
    preload_mpi()
    try:
        import lammps  # noqa: PLC0415
    except ImportError as exc:
        raise EngineError(
            "the LAMMPS Python module is not installed; install granwave's dependencies "
            "(pip install 'lammps[mpi]') or Debian's python3-lammps"
        ) from exc
    return lammps


def start_lammps(args: list[str] | None = None, comm=None):
    """A new ``lammps.lammps`` instance, quiet by default (``-log none -screen none``).

    Raises :class:`EngineError` when the library cannot be loaded, naming why.

    >>> lmp = start_lammps()
    >>> lmp.has_package("GRANULAR")
    True
    >>> lmp.close()
    """
    lammps = import_lammps()
    cmdargs = ["-log", "none", "-screen", "none", "-nocite"] if args is None else list(args)
    try:
        return lammps.lammps(cmdargs=cmdargs, comm=comm) if comm is not None else lammps.lammps(cmdargs=cmdargs)
    except OSError as exc:
        raise EngineError(
            f"the LAMMPS shared library could not be loaded ({exc}); with the PyPI wheel "
            "install the MPI extra: pip install 'lammps[mpi]'"
        ) from exc


@dataclass(frozen=True)
class EngineInfo:
    """What the in-process LAMMPS is and offers."""

    version: int
    mpi_library: str | None
    mpi_support: bool
    exceptions: bool
    packages: tuple[str, ...]
    styles: dict[str, dict[str, bool]] = field(default_factory=dict)

    def has(self, category: str, style: str) -> bool:
        return self.styles.get(category, {}).get(style, False)


@lru_cache(maxsize=1)
def engine_info() -> EngineInfo:
    """Probe the in-process LAMMPS once (cached)."""
    lmp = start_lammps()
    try:
        styles = {
            cat: {s: bool(lmp.has_style(cat, s)) for s in names}
            for cat, names in STYLES_OF_INTEREST.items()
        }
        info = EngineInfo(
            version=int(lmp.version()),
            mpi_library=preload_mpi(),
            mpi_support=bool(lmp.has_mpi_support),
            exceptions=bool(lmp.has_exceptions),
            packages=tuple(lmp.installed_packages),
            styles=styles,
        )
    finally:
        lmp.close()
    return info


@lru_cache(maxsize=None)
def _has_style(category: str, style: str) -> bool:
    """Whether the in-process LAMMPS has ``style`` (probed once per process)."""
    known = engine_info().styles.get(category, {})
    if style in known:
        return known[style]
    lmp = start_lammps()
    try:
        return bool(lmp.has_style(category, style))
    finally:
        lmp.close()


def require_styles(needed: dict[str, list[str]] | dict[str, tuple[str, ...]]) -> None:
    """Raise :class:`EngineError` naming every style in ``needed`` LAMMPS lacks,
    and the GRANULAR package if it is missing."""
    info = engine_info()
    if "GRANULAR" not in info.packages:
        raise EngineError(
            f"this LAMMPS (version {info.version}) lacks the GRANULAR package; "
            "install the PyPI wheel lammps[mpi], which includes it"
        )
    missing = [f"{cat} style {s}" for cat, names in needed.items() for s in names if not _has_style(cat, s)]
    if missing:
        raise EngineError(f"this LAMMPS (version {info.version}) lacks: {', '.join(missing)}")
