"""Reader of the LAMMPS data file a packing's preparation writes (``write_data``, ``Atoms # sphere``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ReadError

__all__ = ["SphereData", "read_sphere_data"]


@dataclass(frozen=True)
class SphereData:
    """``ids`` (n,); ``diameter`` (n,) [m]; ``position`` (n, 3) [m]; ``box`` (3, 2) lo, hi [m]."""

    ids: np.ndarray
    diameter: np.ndarray
    position: np.ndarray
    box: np.ndarray

    @property
    def volume_fraction(self) -> float:
        """Σ π d³ / 6 over the box volume."""
        return float(np.sum(np.pi / 6.0 * self.diameter**3) / np.prod(self.box[:, 1] - self.box[:, 0]))


def read_sphere_data(path: str | Path) -> SphereData:
    """The spheres of a ``write_data`` file of ``atom_style sphere`` (id type diameter density x y z ...)."""
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
        box = {}
        for ln in lines[:30]:
            parts = ln.split()
            if len(parts) == 4 and parts[2] in ("xlo", "ylo", "zlo"):
                box[parts[2][0]] = (float(parts[0]), float(parts[1]))
        start = next(i for i, ln in enumerate(lines) if ln.startswith("Atoms")) + 2
        rows = []
        for ln in lines[start:]:
            if not ln.strip():
                break
            rows.append([float(x) for x in ln.split()[:7]])
        a = np.array(rows)
        order = np.argsort(a[:, 0])
        return SphereData(a[order, 0].astype(np.int64), a[order, 2], a[order, 4:7], np.array([box[k] for k in "xyz"]))
    except (OSError, StopIteration, KeyError, ValueError, IndexError) as exc:
        raise ReadError(f"{path} is not a data file of spheres granwave can read ({type(exc).__name__}: {exc})") from None
