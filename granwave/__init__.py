"""granwave: elastic waves in granular materials.

Analytical lattice theory (``granwave.theory``) beside DEM simulations run
with LAMMPS and its GRANULAR package (``granwave.lammps``). SI units
throughout.
"""

from ._version import __version__
from .contact import ContactState, HertzMindlin, Hooke, LinearSpring, confine
from .errors import EngineError, GranwaveError, InputError, ReadError, RunError
from .lattice import LATTICES, Lattice, sample_positions
from .lammps.engine import preload_mpi, start_lammps

preload_mpi()  # so that lammps.lammps() works after "import granwave", with no LD_LIBRARY_PATH

__all__ = [
    "__version__",
    "ContactState",
    "HertzMindlin",
    "Hooke",
    "LinearSpring",
    "confine",
    "EngineError",
    "GranwaveError",
    "InputError",
    "ReadError",
    "RunError",
    "LATTICES",
    "Lattice",
    "sample_positions",
    "start_lammps",
]
