"""Highest lattice frequency over the whole Brillouin zone, for time-step limits.

The velocity-Verlet integrator is stable for ω_max Δt < 2. For a Bravais
lattice the contact phases are φ_c = 2π f·(A⁻¹ l_c) for a wave vector with
fractional reciprocal coordinates f ∈ [0, 1)^d, where the columns of A are
primitive vectors chosen among the branch vectors. Sampling f on an even
grid includes the zone-boundary points where the maximum lies.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from ..contact import ContactState
from ..lattice import Lattice
from .dispersion import dynamical_matrix

__all__ = ["primitive_vectors", "omega_max_bz", "eigenvalue_range_bz"]


def primitive_vectors(lattice: Lattice) -> np.ndarray:
    """(d, d) matrix whose columns are d branch vectors spanning one particle's cell."""
    lb = lattice.branch_vectors
    V = lattice.cell_volume
    for combo in itertools.combinations(range(len(lb)), lattice.dim):
        A = lb[list(combo)].T
        if math.isclose(abs(np.linalg.det(A)), V, rel_tol=1e-9):
            return A
    raise RuntimeError(f"no primitive cell among the {lattice.name} branch vectors")  # pragma: no cover


def eigenvalue_range_bz(lattice: Lattice, contact: ContactState, n: int = 16) -> tuple[float, float]:
    """(min, max) of ω² over an n^d grid of the Brillouin zone (n even), s⁻².
    A negative minimum is a mechanically unstable mode of the loaded lattice."""
    A = primitive_vectors(lattice)
    B = 2.0 * math.pi * np.linalg.inv(A).T  # reciprocal vectors as columns
    f = np.arange(n) / n
    grid = np.stack(np.meshgrid(*([f] * lattice.dim), indexing="ij"), -1).reshape(-1, lattice.dim)
    lam = np.linalg.eigvalsh(dynamical_matrix(lattice, contact, grid @ B.T))
    return float(lam.min()), float(lam.max())


def omega_max_bz(lattice: Lattice, contact: ContactState, n: int = 16) -> float:
    """max ω over an n^d grid of the Brillouin zone (n even), rad/s."""
    return float(math.sqrt(max(eigenvalue_range_bz(lattice, contact, n)[1], 0.0)))
