"""The LAMMPS side of granwave: engine start-up and capability probe."""

from .engine import EngineInfo, engine_info, import_lammps, preload_mpi, require_styles, start_lammps

__all__ = ["EngineInfo", "engine_info", "import_lammps", "preload_mpi", "require_styles", "start_lammps"]
