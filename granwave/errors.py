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
    """Base class of all granwave errors.

    >>> issubclass(InputError, GranwaveError) and issubclass(RunError, GranwaveError)
    True
    """


class InputError(GranwaveError, ValueError):
    """Invalid user input, detected before any computation or run.

    >>> from granwave import Lattice
    >>> Lattice("cubic")
    Traceback (most recent call last):
    ...
    granwave.errors.InputError: unknown lattice 'cubic'; valid choices: ...
    """


class EngineError(GranwaveError, RuntimeError):
    """The DEM engine (LAMMPS) or a capability it needs is unavailable.

    >>> isinstance(EngineError("no lmp on PATH"), RuntimeError)
    True
    """


class RunError(GranwaveError, RuntimeError):
    """A simulation failed or became unstable.

    >>> str(RunError("the kinetic energy exceeded 2 x the injected energy: reduce the time step"))[:30]
    'the kinetic energy exceeded 2 '
    """


class ReadError(GranwaveError, OSError):
    """An output file is missing or malformed.

    >>> isinstance(ReadError("wave.json is not valid JSON"), OSError)
    True
    """
