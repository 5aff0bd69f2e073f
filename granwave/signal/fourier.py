"""Space-time Fourier analysis: (position, time) → (k, ω), ridge, low-k speed.

Axes (thesis ch. 4.6): for ``nx`` receivers spaced ``dx`` [m] and ``nt``
samples spaced ``dt`` [s], the bins are Δk = 2π/(nx' dx) [rad/m] and
Δω = 2π/(nt' dt) [rad/s] — angular quantities, 2π included — where nx', nt'
are the transformed lengths after extension and zero padding.

Boundary handling along x:

- ``"periodic"``: the field is periodic in x (a fully periodic packing);
  plain FFT, k = 2π j / (nx dx).
- ``"fixed-free"``: receivers 0..N-1 of a column whose receiver 0 is held
  and whose top is free (the lattice wave scene). Its modes are
  sin(k x) with k = (2m-1)π/((2N-1)dx) exactly; extending the record oddly
  about x = 0 and evenly about x = (N-½)dx makes them exact harmonics of
  the period 2(2N-1)dx, so each mode falls on one k bin without leakage.

Along t a Hann window (a long record holds standing waves, not a transient)
and zero padding (``pad`` × the next power of two) let the ridge pick refine
each peak by a parabola through the log-amplitudes of its neighbours.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .arrival import parabolic_offset

__all__ = ["Spectrum", "space_time_spectrum", "Ridge", "pick_ridge", "LowKFit", "low_k_speed"]

BOUNDARIES = ("periodic", "fixed-free")


@dataclass(frozen=True)
class Spectrum:
    """|F(k, ω)| on k ≥ 0, ω ≥ 0: ``k`` (nk,) rad/m, ``omega`` (nw,) rad/s,
    ``amplitude`` (nw, nk) (units of the field × samples), and the bin
    widths ``dk``, ``domega``; ``duration`` [s] of the record (before padding)."""

    k: np.ndarray
    omega: np.ndarray
    amplitude: np.ndarray
    dk: float
    domega: float
    boundary: str
    duration: float = float("nan")


def space_time_spectrum(
    field: np.ndarray, dt: float, dx: float, boundary: str = "periodic", pad: int = 4, window: bool = True
) -> Spectrum:
    """2D FFT of ``field`` (nt, nx) sampled every ``dt`` [s] at receivers every ``dx`` [m]."""
    f = np.asarray(field, dtype=float)
    if f.ndim != 2 or min(f.shape) < 4:
        raise InputError(f"field must have shape (nt, nx) with nt, nx >= 4, got {f.shape}")
    if not (dt > 0 and dx > 0):
        raise InputError(f"dt and dx must be > 0, got {dt!r}, {dx!r}")
    if boundary not in BOUNDARIES:
        raise InputError(f"unknown boundary {boundary!r}; valid choices: {', '.join(BOUNDARIES)}")
    if boundary == "fixed-free":
        half = np.concatenate([f, f[:, :0:-1]], axis=1)  # even about x = (N - 1/2) dx: length 2N - 1
        f = np.concatenate([half, -half], axis=1)  # odd about x = 0 (half is symmetric): period 2(2N - 1)
    nt, nx = f.shape
    if window:
        f = f * np.hanning(nt)[:, None]
    nt_pad = int(pad) * (1 << math.ceil(math.log2(nt)))
    # numpy.fft: the pocketfft scipy.fft wraps, without the 0.35 s of scipy.special that importing scipy.fft costs
    F = np.abs(np.fft.fft(np.fft.rfft(f, n=nt_pad, axis=0), axis=1))  # (nw, nx): ω >= 0 by rfft, all k
    nk = nx // 2 + 1
    # e^{i(kx - ωt)} convention: a wave moving to +x has k > 0 and ω > 0, i.e. rfft's ω > 0 pairs with
    # the negative spatial frequencies of numpy's e^{-ikx} kernel; fold so that k >= 0
    amp = F[:, (-np.arange(nk)) % nx]
    if boundary == "fixed-free":  # standing waves: both travelling directions carry the mode
        amp = amp + F[:, :nk]
    dk = 2.0 * math.pi / (nx * dx)
    dw = 2.0 * math.pi / (nt_pad * dt)
    return Spectrum(np.arange(nk) * dk, np.arange(F.shape[0]) * dw, amp, dk, dw, boundary, nt * dt)


@dataclass(frozen=True)
class Ridge:
    """Picked spectral peaks: ``k`` (n,) rad/m, ``omega`` (n,) rad/s, ``amplitude`` (n,)."""

    k: np.ndarray
    omega: np.ndarray
    amplitude: np.ndarray


def pick_ridge(spec: Spectrum, min_rel_amplitude: float = 1e-3, omega_min_bins: int = 2,
               min_phase_velocity: float = 0.0, min_periods: float = 0.0) -> Ridge:
    """The ω of largest amplitude in every k column (k > 0) that carries at least
    ``min_rel_amplitude`` of the strongest column's peak, refined by a parabola
    through the log-amplitudes; ω bins below ``omega_min_bins`` are ignored
    (the window's leakage of a static offset), and so is ω < ``min_phase_velocity`` × k
    [m/s] (slow drift in a weak column). A pick whose mode the record holds for fewer
    than ``min_periods`` periods (ω · duration / 2π) is dropped: its windowed spectrum is
    too flat for its peak to mean anything."""
    A = spec.amplitude
    if not 0 < min_rel_amplitude < 1:
        raise InputError(f"min_rel_amplitude must lie in (0, 1), got {min_rel_amplitude!r}")
    if min_periods > 0 and not math.isfinite(spec.duration):
        raise InputError("min_periods needs the record's duration in the spectrum")
    sub = A[omega_min_bins:, 1:]
    col_max = sub.max(axis=0)
    keep = col_max >= min_rel_amplitude * col_max.max()
    ks, ws, amps = [], [], []
    w_axis = spec.omega[omega_min_bins:]
    for j in np.flatnonzero(keep):
        col = np.where(w_axis >= min_phase_velocity * spec.k[j + 1], sub[:, j], 0.0)
        i = int(np.argmax(col))
        if col[i] <= 0:
            continue
        shift = 0.0
        if 0 < i < len(col) - 1 and np.all(col[i - 1 : i + 2] > 0):
            shift = parabolic_offset(*np.log(col[i - 1 : i + 2]))
        w = (i + omega_min_bins + shift) * spec.domega
        if w * spec.duration / (2.0 * math.pi) < min_periods:
            continue
        ks.append(spec.k[j + 1])
        ws.append(w)
        amps.append(col[i])
    return Ridge(np.array(ks), np.array(ws), np.array(amps))


@dataclass(frozen=True)
class LowKFit:
    """``v`` ± ``v_err`` [m/s]: the k → 0 limit of the phase velocity ω/k fitted as
    v + a k² + b k⁴ on ``n`` ridge points with k ≤ ``k_max`` [rad/m]; ``coefficients``
    (v, a, b, ...) of the unscaled k, SI (the p-th in m/s · (m/rad)^2p); ``condition``: the
    condition number of the scaled, weighted design matrix."""

    v: float
    v_err: float
    n: int
    k_max: float
    coefficients: tuple[float, ...]
    condition: float = float("nan")


MAX_CONDITION = 1e8
"""A low-k fit whose scaled design matrix is worse conditioned than this is refused: its
constant would be decided by round-off (with raw k, r = 0.45 mm grains gave ~1e14)."""


def low_k_speed(ridge: Ridge, k_max: float, order: int = 2) -> LowKFit:
    """Long-wave speed from the ridge: weighted least squares of ω/k against (k/k_s)²ᵖ
    (``order`` terms beyond the constant), k_s the largest k used, weights k (a fixed ω
    error gives a phase-velocity error ∝ 1/k). Scaling k by k_s keeps the design matrix's
    columns O(1) whatever the grain size; a fit still ill-conditioned (too few distinct k
    for the order) is refused with an :class:`InputError` rather than returned."""
    if not (isinstance(order, int) and order >= 0):
        raise InputError(f"order must be an integer >= 0, got {order!r}")
    if not k_max > 0:
        raise InputError(f"k_max must be > 0 rad/m, got {k_max!r}")
    sel = (ridge.k > 0) & (ridge.k <= k_max) & (ridge.omega > 0)
    k, w = ridge.k[sel], ridge.omega[sel]
    n_par = order + 1
    if len(k) < n_par + 2:
        raise InputError(
            f"the ridge has {len(k)} points below k_max = {k_max:.4g} rad/m; a low-k fit of order {order} needs at "
            f"least {n_par + 2}: record longer or use more receivers"
        )
    c = w / k
    ks = float(k.max())
    x = (k / ks) ** 2
    A = np.column_stack([x**p for p in range(n_par)])
    W = k / ks
    Aw = A * W[:, None]
    cond = float(np.linalg.cond(Aw))
    if not cond < MAX_CONDITION:
        raise InputError(
            f"the low-k fit of order {order} on {len(k)} ridge points is ill-conditioned (condition number {cond:.3g} "
            f">= {MAX_CONDITION:g}): lower the order or give the ridge more distinct k (a longer sample)"
        )
    coef, *_ = np.linalg.lstsq(Aw, c * W, rcond=None)
    res = (c - A @ coef) * W
    dof = max(len(k) - n_par, 1)
    cov = float(res @ res) / dof * np.linalg.inv(Aw.T @ Aw)
    si = tuple(float(coef[p]) / ks ** (2 * p) for p in range(n_par))
    return LowKFit(float(coef[0]), float(math.sqrt(max(cov[0, 0], 0.0))), len(k), float(k_max), si, cond)
