"""The exact response of a lattice column to its source, built from the dispersion relation.

The lattice wave scene (:class:`granwave.scenes.LatticeWave`) fixes layer 0 along the axis and kicks
layer 1 (or drives it with a force). For a plane wave every particle of a layer moves alike, and
where each layer is coupled to its nearest layers only (sc, bcc and fcc along a cube axis; square
and hexagonal along their layer axis) the column is a chain: its modes are sin(q n), q = k h, with
the frequencies ω(q) of the lattice's branch along the axis. The fixed end is an odd mirror at
n = 0, a free top at n = N − 1 an even mirror at N − ½ (method of images), so the velocity of layer
n after a kick v₀ of layer 1 at t = 0 is

    v_n(t) / v₀ = Σ_images ± G_{n − m}(t),   G_j(t) = (1/π) ∫₀^π cos(q j) cos(ω(q) t) dq

(G: the velocity of an infinite chain after a unit kick of one site). For ω = ω_max sin(q/2), the
nearest-neighbour chain, G_j(t) = J_{2j}(ω_max t) (a Bessel function): the check of this module.
A force F(t) on layer 1 gives the convolution v_n = ∫ F(τ)/m G(t − τ) dτ.

This is the independent prediction the laboratory's first-break pickers are held against on a
lattice: its first break, picked by the same picker as the engine's trace, moves with distance as
the exact dispersion says (an Airy front: ahead of d/v by ∝ d^{1/3}).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError

__all__ = ["chain_green", "column_velocity", "branch_on_q"]


def branch_on_q(omega: np.ndarray, k: np.ndarray, h: float, nq: int = 4097) -> tuple[np.ndarray, np.ndarray]:
    """(q (nq,), ω (nq,)): the acoustic branch ``omega`` [rad/s] given on ``k`` [rad/m] (to the zone
    edge π/h), resampled on a uniform grid q = k h in [0, π] (linear interpolation, ω(0) = 0)."""
    k = np.asarray(k, dtype=float)
    omega = np.asarray(omega, dtype=float)
    if k.shape != omega.shape or k.ndim != 1 or len(k) < 8:
        raise InputError(f"omega and k must be 1D of the same length >= 8, got {omega.shape} and {k.shape}")
    q = np.linspace(0.0, math.pi, nq)
    qk = np.concatenate([[0.0], k * h])
    wk = np.concatenate([[0.0], omega])
    if qk[-1] < math.pi * (1 - 1e-3):
        raise InputError(f"the branch must reach the zone edge k = π/h = {math.pi / h:.6g} rad/m, it stops at {k[-1]:.6g}")
    return q, np.interp(q, qk, wk)


def chain_green(q: np.ndarray, omega: np.ndarray, j: np.ndarray, t: np.ndarray) -> np.ndarray:
    """G_j(t) = (1/π) ∫₀^π cos(q j) cos(ω(q) t) dq on a uniform ``q`` grid (trapezoidal), for every
    site offset ``j`` (nj,) and time ``t`` (nt,) [s]: shape (nt, nj)."""
    q = np.asarray(q, dtype=float)
    w = np.full(len(q), q[1] - q[0])
    w[[0, -1]] *= 0.5
    cj = np.cos(np.outer(q, np.asarray(j, dtype=float)))  # (nq, nj)
    ct = np.cos(np.outer(np.asarray(t, dtype=float), omega))  # (nt, nq)
    return (ct * w) @ cj / math.pi


def _images(n: np.ndarray, n_layers: int | None, reach: int) -> list[tuple[float, np.ndarray]]:
    """(sign, offsets n − m) of the kicked site 1 and its images: odd about 0, even about N − ½."""
    src = [(1.0, 1.0), (-1.0, -1.0)]
    if n_layers is None:
        return [(s, n - m) for s, m in src]
    period = 2.0 * (2 * n_layers - 1)  # the pattern of mirrors repeats every 2 (2N − 1) sites
    out = []
    base = []
    for s, m in src:
        base.append((s, m))
        base.append((s, 2.0 * n_layers - 1.0 - m))  # the even mirror of m about N − 1/2
    for r in range(-reach, reach + 1):
        for s, m in base:
            out.append((s, n - (m + r * period)))
    return out


def column_velocity(q: np.ndarray, omega: np.ndarray, layers, t, n_layers: int | None = None,
                    force: np.ndarray | None = None, mass: float | None = None) -> np.ndarray:
    """Velocity of ``layers`` (nl,) at times ``t`` (nt,) [s], shape (nt, nl): per unit kick of layer 1
    at t = 0 (``force`` None), or [m/s] for a force ``force`` (nt,) [N per particle] on layer 1
    sampled at the same uniform ``t`` starting at 0, with particle ``mass`` [kg]. ``n_layers`` None:
    a semi-infinite column; else a free top at layer N − 1 (every image within the record)."""
    n = np.asarray(layers, dtype=float)
    t = np.asarray(t, dtype=float)
    if n.ndim != 1 or t.ndim != 1 or len(t) < 2:
        raise InputError(f"layers and t must be 1D (t with >= 2 samples), got {n.shape} and {t.shape}")
    reach = 0
    if n_layers is not None:
        c_max = float(np.max(np.abs(np.gradient(omega, q))))  # fastest group velocity, sites per second
        reach = int(math.ceil(c_max * t[-1] / (2.0 * (2 * n_layers - 1)))) + 1
    q = np.asarray(q, dtype=float)
    w = np.full(len(q), q[1] - q[0])
    w[[0, -1]] *= 0.5
    modes = sum(s * np.cos(np.outer(q, j)) for s, j in _images(n, n_layers, reach))  # (nq, nl), the images summed
    v = (np.cos(np.outer(t, omega)) * w) @ modes / math.pi
    if force is None:
        return v
    f = np.asarray(force, dtype=float)
    if f.shape != t.shape or not (mass and mass > 0):
        raise InputError("force must be sampled on t, and mass must be > 0 kg")
    dt = t[1] - t[0]
    out = np.empty_like(v)
    for i in range(v.shape[1]):
        out[:, i] = np.convolve(f / mass, v[:, i])[: len(t)] * dt
    return out
