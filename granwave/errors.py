"""The granwave exception hierarchy.

Every error a user can trigger is a :class:`GranwaveError`; the command line
prints its message (no traceback) and exits non-zero.

- :class:`InputError` (also a ``ValueError``): a parameter is out of range,
  of the wrong type or unknown. The message names the parameter, the value
  and what is allowed.
- :class:`EngineError`: LAMMPS, or a package/style it needs, is missing.
- :class:`RunError`: a run failed or went unstable.
- :class:`ReadError`: an output file could not be read.
"""

from __future__ import annotations


class GranwaveError(Exception):
    """Base class of all granwave errors."""


class InputError(GranwaveError, ValueError):
    """Invalid user input, detected before any computation or run."""


class EngineError(GranwaveError, RuntimeError):
    """The DEM engine (LAMMPS) or a capability it needs is unavailable."""


class RunError(GranwaveError, RuntimeError):
    """A simulation failed or became unstable."""


class ReadError(GranwaveError, OSError):
    """An output file is missing or malformed."""
