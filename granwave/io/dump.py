"""Per-particle time series from ``dump custom`` files, read with MDAnalysis.

MDAnalysis holds positions as float32 (about 1e-9 m resolution at 1e-2 m),
useless for elastic-wave displacements; granwave dumps velocities and
displacements (``compute displace/atom``) as extra float64 columns, which
MDAnalysis reads into ``ts.data``. Times are steps × dt in seconds; the
Å/ps convention of MDAnalysis is never used.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import ReadError
from ._columns import column

__all__ = ["ParticleSeries", "read_dump"]


@dataclass(frozen=True)
class ParticleSeries:
    """``ids`` (n,) atom IDs ascending; ``steps`` (nf,); ``time`` (nf,) s;
    ``data`` column name → (nf, n) float64 (SI)."""

    ids: np.ndarray
    steps: np.ndarray
    time: np.ndarray
    data: dict[str, np.ndarray]

    __getitem__ = column


def read_dump(path: str | os.PathLike, columns: list[str], dt: float) -> ParticleSeries:
    """Read the float64 ``columns`` of a LAMMPS ``dump custom`` file."""
    import MDAnalysis as mda

    if not os.path.exists(path):
        raise ReadError(f"dump file {path} does not exist")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "Set all atom types to 1" and unit notes
            u = mda.Universe(str(path), format="LAMMPSDUMP", additional_columns=list(columns), dt=1.0)
    except Exception as exc:  # MDAnalysis raises several types for malformed files
        raise ReadError(f"cannot read dump {path}: {exc}") from exc
    ids = np.asarray(u.atoms.ids)
    order = np.argsort(ids)
    nf, n = len(u.trajectory), len(ids)
    data = {c: np.empty((nf, n)) for c in columns}
    steps = np.empty(nf, dtype=np.int64)
    for i, ts in enumerate(u.trajectory):
        steps[i] = int(ts.data["step"])
        for c in columns:
            if c not in ts.data:
                raise ReadError(f"dump {path} has no column {c!r}")
            data[c][i] = np.asarray(ts.data[c], dtype=np.float64)[order]
    return ParticleSeries(ids[order], steps, steps * float(dt), data)
