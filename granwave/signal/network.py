"""Contact-network statistics: coordination number, rattlers, mechanical Z.

Definition used here (after the usual convention for frictional packings):
a *rattler* is a particle with fewer than d + 1 = 4 contacts (3D), which
cannot be in stable mechanical equilibrium; removing one can drop its
neighbours below the limit, so removal is iterated until nothing changes.
Z is 2 N_c / N over all particles and contacts; the mechanical Z_mech is
2 N_c' / N' over the remaining (non-rattler) particles and their contacts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["NetworkStats", "network_stats", "force_chain_mask"]


@dataclass(frozen=True)
class NetworkStats:
    """``Z`` all contacts, ``Z_mech`` without rattlers, ``rattler_fraction``,
    ``n_contacts``, ``rattler`` (N,) bool mask indexed by atom ID − 1."""

    Z: float
    Z_mech: float
    rattler_fraction: float
    n_contacts: int
    rattler: np.ndarray


def network_stats(n_atoms: int, pairs: np.ndarray, min_contacts: int = 4) -> NetworkStats:
    """Statistics of the contacts ``pairs`` (nc, 2) of atom IDs 1..n_atoms (each
    contact once; duplicates from both sides are removed)."""
    p = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if n_atoms < 1:
        raise InputError(f"n_atoms must be >= 1, got {n_atoms}")
    if p.size and (p.min() < 1 or p.max() > n_atoms):
        raise InputError("contact pairs must hold atom IDs between 1 and n_atoms")
    p = np.unique(np.sort(p, axis=1), axis=0)
    p = p[p[:, 0] != p[:, 1]]
    a, b = p[:, 0] - 1, p[:, 1] - 1
    alive = np.ones(n_atoms, dtype=bool)
    while True:
        live = alive[a] & alive[b]
        deg = np.bincount(a[live], minlength=n_atoms) + np.bincount(b[live], minlength=n_atoms)
        drop = alive & (deg < min_contacts)
        if not drop.any():
            break
        alive &= ~drop
    live = alive[a] & alive[b]
    n_alive = int(alive.sum())
    z_mech = 2.0 * int(live.sum()) / n_alive if n_alive else 0.0
    return NetworkStats(2.0 * len(p) / n_atoms, z_mech, 1.0 - n_alive / n_atoms, int(len(p)), ~alive)


def force_chain_mask(pairs: np.ndarray, forces: np.ndarray, n: int) -> np.ndarray:
    """(n,) bool, indexed by atom ID − 1: particles whose mean contact force exceeds the mean over
    the particles that have contacts. ``pairs`` (nc, 2) atom IDs, ``forces`` (nc,) [N]."""
    pairs = np.asarray(pairs, dtype=np.int64) - 1
    f = np.abs(np.asarray(forces, dtype=float))
    if pairs.ndim != 2 or pairs.shape[1] != 2 or f.shape != (pairs.shape[0],):
        raise InputError(f"pairs must be (nc, 2) and forces (nc,), got {pairs.shape} and {f.shape}")
    total = np.bincount(pairs[:, 0], weights=f, minlength=n) + np.bincount(pairs[:, 1], weights=f, minlength=n)
    count = np.bincount(pairs[:, 0], minlength=n) + np.bincount(pairs[:, 1], minlength=n)
    mean = np.divide(total, count, out=np.zeros(n), where=count > 0)
    return mean > mean[count > 0].mean()
