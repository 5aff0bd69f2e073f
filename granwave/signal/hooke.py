"""Hooke's law for the lattice compression scene (thesis eq. 3.19 / 4.5):
M = F l / (A Δl), F the extra top force [N], l the bottom-to-top centre
distance [m], A the cross-section [m²] (thesis eq. 4.6: the sideways period,
(l_e1 + 2r)(l_e2 + 2r) for the cubic lattices), Δl its shortening [m]."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import InputError

__all__ = ["HookeResult", "hooke_modulus"]


@dataclass(frozen=True)
class HookeResult:
    """``M`` [Pa]; ``force`` [N], ``length`` l [m], ``area`` A [m²], ``dl`` Δl [m];
    ``steps`` to rest, ``kinetic`` final kinetic energy [J], ``relaxed``."""

    M: float
    force: float
    length: float
    area: float
    dl: float
    steps: int
    kinetic: float
    relaxed: bool

    def v_P(self, rho_bulk: float) -> float:
        """√(M / ρ_bulk), m/s."""
        return math.sqrt(self.M / rho_bulk)


def hooke_modulus(force: float, length: float, area: float, dl: float, steps: int = 0, kinetic: float = 0.0,
                  relaxed: bool = True) -> HookeResult:
    """M = F l / (A Δl) [Pa] from the force [N], length [m], cross-section [m²] and shortening [m]."""
    if not (dl != 0.0 and math.isfinite(dl)):
        raise InputError(f"dl must be a non-zero finite shortening [m], got {dl!r}")
    if not (area > 0 and length > 0):
        raise InputError(f"length and area must be > 0, got {length!r} m and {area!r} m^2")
    return HookeResult(force * length / (area * dl), force, length, area, dl, steps, kinetic, relaxed)
