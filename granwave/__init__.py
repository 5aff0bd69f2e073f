"""granwave: elastic waves in granular materials.

Analytical lattice theory (``granwave.theory``) beside DEM simulations run
with LAMMPS and its GRANULAR package (``granwave.scenes``, ``granwave.lammps``).
SI units throughout.

Importing granwave preloads the MPI library of the PyPI LAMMPS wheel, so that
``lammps.lammps()`` works afterwards with no environment variable; the rest
of the package loads on first use (a cheap import for MPI worker processes).
"""

from importlib import import_module

from ._version import __version__
from .lammps.engine import preload_mpi, start_lammps

preload_mpi()

_LAZY = {
    "ContactState": "contact",
    "HertzMindlin": "contact",
    "Hooke": "contact",
    "LinearSpring": "contact",
    "confine": "contact",
    "EngineError": "errors",
    "GranwaveError": "errors",
    "InputError": "errors",
    "ReadError": "errors",
    "RunError": "errors",
    "LATTICES": "lattice",
    "Lattice": "lattice",
    "sample_positions": "lattice",
    "LatticeSystem": "scenes.lattice",
    "LatticeWave": "scenes.lattice_wave",
    "LatticeHooke": "scenes.lattice_hooke",
    "run": "api",
    "Speed": "results",
    "SceneResult": "results",
}

__all__ = ["__version__", "start_lammps", "preload_mpi", *_LAZY]


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'granwave' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
