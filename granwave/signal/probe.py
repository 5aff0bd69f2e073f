"""Stiffness from strain-probe stresses: pure arrays, no LAMMPS.

Input: for each case of :data:`granwave.scenes.strain.STRAIN_CASES` the
pressure tensor (6,) as LAMMPS prints it — compressive positive, order
xx yy zz xy xz yz, Pa — after a strain of size ``strain``: normal cases
``x+`` compress by ε, shear cases ``yz+`` tilt by +γ (engineering).

Output: the stiffness matrix C (6, 6) [Pa] in Voigt order 11 22 33 23 13 12
with tension-positive stress and strain and engineering shears, column j
the central difference [σ(+e_j) − σ(−e_j)] / 2e_j — the same convention as
:func:`granwave.theory.static.static_moduli`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = ["VOIGT_CASES", "stiffness_column", "stiffness_from_cases", "voigt_stress"]

VOIGT_CASES = ("x", "y", "z", "yz", "xz", "xy")
"""The probe case of each Voigt column."""

_FROM_LAMMPS = (0, 1, 2, 5, 4, 3)  # Voigt position -> index in LAMMPS' xx yy zz xy xz yz


def voigt_stress(pressure: np.ndarray) -> np.ndarray:
    """Tension-positive Voigt stress (..., 6) from LAMMPS pressure components (..., 6)."""
    p = np.asarray(pressure, dtype=float)
    if p.shape[-1] != 6:
        raise InputError(f"a pressure tensor has 6 components (xx yy zz xy xz yz), got shape {p.shape}")
    return -p[..., list(_FROM_LAMMPS)]


def stiffness_column(pressures: dict[str, np.ndarray], case: str, strain: float) -> np.ndarray:
    """Voigt column (6,) [Pa] of the strain ``case`` (``x`` ... ``yz``, :data:`VOIGT_CASES`) from the
    pressures of its ``+`` and ``-`` runs: [σ(+) − σ(−)] / 2e."""
    if not strain > 0:
        raise InputError(f"strain must be > 0, got {strain!r}")
    missing = [f"{case}{s}" for s in "+-" if f"{case}{s}" not in pressures]
    if missing:
        raise InputError(f"the stiffness needs both strain cases of {case!r}; missing {', '.join(missing)}")
    ds = voigt_stress(pressures[f"{case}+"]) - voigt_stress(pressures[f"{case}-"])
    # normal '+' cases compress (tension-positive strain -e); shear '+' cases are +gamma
    e = -strain if VOIGT_CASES.index(case) < 3 else strain
    return ds / (2.0 * e)


def stiffness_from_cases(pressures: dict[str, np.ndarray], strain: float) -> np.ndarray:
    """C (6, 6) [Pa] from ``pressures[case]`` (6,) of the twelve cases ``x+`` ... ``yz-``."""
    missing = [f"{c}{s}" for c in VOIGT_CASES for s in "+-" if f"{c}{s}" not in pressures]
    if missing:
        raise InputError(f"the stiffness matrix needs every strain case; missing {', '.join(missing)}")
    return np.column_stack([stiffness_column(pressures, c, strain) for c in VOIGT_CASES])
