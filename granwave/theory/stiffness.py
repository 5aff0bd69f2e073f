"""Effective stiffness tensor by the principle of virtual displacement.

For a one-particle (Bravais) cell of volume V whose Z contacts have branch
vectors l n, normal stiffness k_n and tangential stiffness k_t, an affine
strain ε stores the energy density u = ½ C_ijkl ε_ij ε_kl with

    C_ijkl = (l² / 2V) Σ_c [ (k_n - k_t) n_i n_j n_k n_l
                             + (k_t / 4)(δ_ik n_j n_l + δ_il n_j n_k + δ_jk n_i n_l + δ_jl n_i n_k) ]

(the ½ shares each contact between its two particles; frictionless:
the thesis' eq. 3.7). Particles rotate with the continuum, which is exact
for these centrosymmetric lattices with isotropic fabric.

A compressive contact force f₀ in the reference state adds, for waves, the
initial-stress term P_ijkl = -(l f₀ / 2V) Σ_c (δ_ik - n_i n_k) n_j n_l
(from the turning of a loaded centre line). Wave speeds along a unit
direction d follow from the Christoffel matrix
Γ_ik = (C_ijkl + P_ijkl) d_j d_l / ρ_bulk, the k → 0 limit of the lattice's
dynamical matrix (checked against it in the tests).

Units: C in Pa (2D: N/m per metre of thickness, i.e. Pa), speeds in m/s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _checks
from ..contact import ContactState
from ..errors import InputError
from ..lattice import Lattice

__all__ = [
    "polarized_speed",
    "stiffness_tensor",
    "prestress_tensor",
    "voigt",
    "modulus_along",
    "christoffel",
    "WaveSpeeds",
    "wave_speeds",
    "rotate_tensor",
]

_VOIGT = {2: ((0, 0), (1, 1), (0, 1)), 3: ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))}


def stiffness_tensor(lattice: Lattice, contact: ContactState) -> np.ndarray:
    """Affine stiffness tensor C_ijkl, shape (d, d, d, d), Pa."""
    n = lattice.normals
    d = lattice.dim
    eye = np.eye(d)
    nnnn = np.einsum("ci,cj,ck,cl->ijkl", n, n, n, n)
    nn = np.einsum("ci,cj->ij", n, n)  # fabric sum Σ n_i n_j
    sym = (
        np.einsum("ik,jl->ijkl", eye, nn)
        + np.einsum("il,jk->ijkl", eye, nn)
        + np.einsum("jk,il->ijkl", eye, nn)
        + np.einsum("jl,ik->ijkl", eye, nn)
    )
    pref = lattice.spacing**2 / (2.0 * lattice.cell_volume)
    return pref * ((contact.k_n - contact.k_t) * nnnn + 0.25 * contact.k_t * sym)


def prestress_tensor(lattice: Lattice, contact: ContactState) -> np.ndarray:
    """Initial-stress term P_ijkl of the Christoffel matrix, shape (d,)*4, Pa.

    Zero for unloaded springs. Not a stiffness of the material: it only
    enters wave speeds (it is the P of Γ_ik = (C_ijkl + P_ijkl) d_j d_l / ρ).
    """
    n = lattice.normals
    d = lattice.dim
    if contact.force == 0.0:
        return np.zeros((d,) * 4)
    eye = np.eye(d)
    t = np.einsum("ik,cj,cl->ijkl", eye, n, n) - np.einsum("ci,ck,cj,cl->ijkl", n, n, n, n)
    return -lattice.spacing * contact.force / (2.0 * lattice.cell_volume) * t


def voigt(C: np.ndarray) -> np.ndarray:
    """Voigt matrix of a (d,d,d,d) tensor: (3, 3) in 2D (11, 22, 12), (6, 6) in 3D
    (11, 22, 33, 23, 13, 12); tensor components, no factors of 2."""
    d = C.shape[0]
    idx = _VOIGT[d]
    return np.array([[C[a + b] for b in idx] for a in idx])


def rotate_tensor(C: np.ndarray, R: np.ndarray) -> np.ndarray:
    """C'_ijkl = R_ia R_jb R_kc R_ld C_abcd for a rotation matrix R (d, d)."""
    return np.einsum("ia,jb,kc,ld,abcd->ijkl", R, R, R, R, C)


def modulus_along(C: np.ndarray, direction: np.ndarray) -> float:
    """Compressional modulus along unit ``direction``: C_ijkl d_i d_j d_k d_l, Pa."""
    d = np.asarray(direction, dtype=float)
    return float(np.einsum("ijkl,i,j,k,l->", C, d, d, d, d))


def christoffel(C: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Christoffel stiffness Γ_ik ρ = C_ijkl d_j d_l, shape (d, d), Pa."""
    d = np.asarray(direction, dtype=float)
    return np.einsum("ijkl,j,l->ik", C, d, d)


@dataclass(frozen=True)
class WaveSpeeds:
    """Long-wavelength plane waves along ``direction`` (unit, (d,)).

    ``v_P`` [m/s] the quasi-longitudinal speed, ``v_S`` (d-1,) [m/s] the
    quasi-transverse speeds in ascending order, ``M = ρ v_P²`` and
    ``G = ρ min(v_S)²`` [Pa], ``polarization`` (d, d): column 0 the P
    displacement direction, then the S ones. A negative speed marks an
    unstable mode (negative eigenvalue; speed = -√|λ|).
    """

    direction: np.ndarray
    v_P: float
    v_S: np.ndarray
    M: float
    G: float
    polarization: np.ndarray


def _signed_sqrt(x: np.ndarray) -> np.ndarray:
    return np.sign(x) * np.sqrt(np.abs(x))


def wave_speeds(
    lattice: Lattice, contact: ContactState, direction: np.ndarray | None = None
) -> WaveSpeeds:
    """Christoffel speeds along ``direction`` (default: the last axis), with prestress."""
    d = lattice.dim
    if direction is None:
        direction = np.eye(d)[-1]
    u = _checks.unit_vector("direction", direction, d)
    B = stiffness_tensor(lattice, contact) + prestress_tensor(lattice, contact)
    gamma = christoffel(B, u)
    gamma = 0.5 * (gamma + gamma.T)
    lam, vec = np.linalg.eigh(gamma)
    ip = int(np.argmax(np.abs(vec.T @ u)))
    s_idx = [i for i in range(d) if i != ip]
    rho = lattice.rho_bulk
    v = _signed_sqrt(lam / rho)
    v_s = np.sort(v[s_idx])
    pol = np.column_stack([vec[:, ip]] + [vec[:, i] for i in sorted(s_idx, key=lambda i: v[i])])
    return WaveSpeeds(u, float(v[ip]), v_s, float(lam[ip]), float(np.min(lam[s_idx])), pol)


def polarized_speed(lattice: Lattice, contact: ContactState, polarization: np.ndarray,
                    direction: np.ndarray | None = None) -> float:
    """Speed [m/s] of the long plane wave along ``direction`` (default the last axis) whose
    displacement is ``polarization`` (unit, (d,)), from the Christoffel matrix of the stiffness
    tensor with the preload's prestress: √(p·Γ·p / ρ). :class:`InputError` when ``polarization``
    is not a normal mode there (a kick along it would excite two waves); a negative value marks an
    unstable mode."""
    d = lattice.dim
    if direction is None:
        direction = np.eye(d)[-1]
    u = _checks.unit_vector("direction", direction, d)
    pol = _checks.unit_vector("polarization", polarization, d)
    B = stiffness_tensor(lattice, contact) + prestress_tensor(lattice, contact)
    gamma = christoffel(B, u)
    gamma = 0.5 * (gamma + gamma.T)
    lam = float(pol @ gamma @ pol)
    residual = gamma @ pol - lam * pol
    if np.linalg.norm(residual) > 1e-9 * max(np.linalg.norm(gamma), 1e-300):
        raise InputError(f"a wave along {u.tolist()} polarized along {pol.tolist()} is not a normal mode of the {lattice.name} "
                         "lattice: a kick along it would excite two waves")
    return float(_signed_sqrt(np.array(lam / lattice.rho_bulk)))
