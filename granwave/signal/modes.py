"""Per-mode frequencies of a column, fitted in time: the FFT's low-k end without a window.

A space-time FFT finds each wave number's frequency as a windowed spectral
peak; a mode with fewer than about two periods in the record has a flat
windowed spectrum, and its "peak" is the first allowed frequency bin (in a
2000-bead packing that biased the long-wave speed by ~15 %). Here each mode
is projected out of the field and its time series is fitted directly:

1. :func:`mode_amplitudes`: a_m(t) = (2/N) Σ_x f(x, t) φ_m(x) for the
   spatial shapes φ_m = cos(k_m (x − x₀)) (a periodic column kicked
   symmetrically about x₀) or sin(k_m (x − x₀)) (a fixed-free column held
   at x₀);
2. :func:`fit_mode`: least squares of a_m(t) = A e^{−γt} cos(ωt + φ), started
   from the peak of a zero-padded spectrum; ω ± its standard error [rad/s],
   the decay rate γ [1/s] and the number of periods the record holds;
3. the phase velocities c_m = ω_m / k_m then go to
   :func:`granwave.signal.fourier.low_k_speed` for their k → 0 limit.

Shapes: ``field`` (nt, nx), ``x`` (nx,) [m], ``k`` (nm,) [rad/m], ``time``
(nt,) [s], uniform.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import curve_fit

from ..errors import InputError

__all__ = ["BASES", "mode_amplitudes", "ModeFit", "fit_mode", "MIN_PERIODS"]

BASES = ("cos", "sin")
MIN_PERIODS = 2.0
"""A mode's frequency is only trusted when the record holds at least this many of its periods."""


def mode_amplitudes(field: np.ndarray, x: np.ndarray, k: np.ndarray, basis: str = "cos", x0: float = 0.0) -> np.ndarray:
    """a (nt, nm): the projection of ``field`` (nt, nx) on the shapes φ_m(x) of ``basis``
    ('cos' or 'sin' about ``x0`` [m]) for each wave number ``k`` [rad/m]; units of the field."""
    f = np.asarray(field, dtype=float)
    x = np.asarray(x, dtype=float)
    k = np.atleast_1d(np.asarray(k, dtype=float))
    if f.ndim != 2 or f.shape[1] != x.shape[0]:
        raise InputError(f"field must have shape (nt, nx) with nx = len(x) = {x.shape[0]}, got {f.shape}")
    if basis not in BASES:
        raise InputError(f"unknown basis {basis!r}; valid choices: {', '.join(BASES)}")
    arg = np.outer(x - x0, k)
    phi = np.cos(arg) if basis == "cos" else np.sin(arg)
    return (2.0 / x.shape[0]) * f @ phi


@dataclass(frozen=True)
class ModeFit:
    """One mode's fit: ``omega`` ± ``omega_err`` [rad/s], ``decay`` γ [1/s], ``amplitude``
    (units of the signal), ``phase`` [rad], ``periods`` held by the record, ``rms_residual``
    relative to the amplitude; ``trusted``: at least :data:`MIN_PERIODS` periods."""

    omega: float
    omega_err: float
    decay: float
    amplitude: float
    phase: float
    periods: float
    rms_residual: float

    @property
    def frequency(self) -> float:
        """f = ω/2π [Hz]."""
        return self.omega / (2.0 * math.pi)

    @property
    def trusted(self) -> bool:
        return self.periods >= MIN_PERIODS


def _damped(t, A, w, g, p):
    return A * np.exp(-g * t) * np.cos(w * t + p)


def _polish(t: np.ndarray, y: np.ndarray, p: np.ndarray, steps: int = 12) -> np.ndarray:
    """Gauss–Newton steps from the Levenberg–Marquardt solution ``p`` of A e^{−γt} cos(ωt + φ) to the
    least-squares minimum itself. LM stops when the sum of squares no longer falls by 1.5e-8 of itself,
    which leaves ω where round-off moves it (1e-8 of ω between two BLAS thread counts, measured: issue
    23); the steps solve the normal equations to round-off (then 1e-12). A step that raises the sum
    of squares is not taken."""
    p = np.asarray(p, dtype=float)
    best = float(np.sum((y - _damped(t, *p)) ** 2))
    for _ in range(steps):
        A, w, g, ph = p
        e, c, s = np.exp(-g * t), np.cos(w * t + ph), np.sin(w * t + ph)
        J = np.column_stack([e * c, -A * e * t * s, -A * t * e * c, -A * e * s])
        step = np.linalg.lstsq(J, y - A * e * c, rcond=None)[0]
        q = p + step
        ss = float(np.sum((y - _damped(t, *q)) ** 2))
        if not (np.all(np.isfinite(q)) and ss <= best * (1.0 + 1e-12)):
            break
        p, best = q, ss
        if abs(step[1]) <= 1e-15 * abs(p[1]):
            break
    return p


def fit_mode(time: np.ndarray, signal: np.ndarray, omega_guess: float | None = None) -> ModeFit:
    """Fit ``signal`` (nt,) at uniform ``time`` (nt,) [s] as A e^{−γt} cos(ωt + φ). The start
    value of ω is ``omega_guess`` [rad/s] or the peak of the signal's zero-padded spectrum."""
    t = np.asarray(time, dtype=float)
    y = np.asarray(signal, dtype=float)
    if t.ndim != 1 or y.shape != t.shape or len(t) < 8:
        raise InputError(f"time and signal must be 1D of the same length >= 8, got {t.shape} and {y.shape}")
    dt = t[1] - t[0]
    if not (dt > 0 and np.allclose(np.diff(t), dt, rtol=1e-9)):
        raise InputError("time must be uniformly sampled and increasing")
    t = t - t[0]
    scale = float(np.max(np.abs(y)))
    if not scale > 0:
        raise InputError("the mode's signal is zero: nothing to fit")
    if omega_guess is None:
        n = 16 * (1 << math.ceil(math.log2(len(y))))
        spec = np.abs(np.fft.rfft(y - y.mean(), n=n))
        w = 2.0 * math.pi * np.fft.rfftfreq(n, dt)
        omega_guess = float(w[1 + int(np.argmax(spec[1:]))])
    if not omega_guess > 0:
        raise InputError(f"omega_guess must be > 0 rad/s, got {omega_guess!r}")
    # start at unit amplitude (the signal is scaled to a maximum of 1) with the phase of the first two samples,
    # cos φ0 = y0 and −ω sin φ0 = y'0: a start amplitude taken from y[0] alone is ~0 for a record that starts
    # near a zero crossing, from where the fit cannot find ω (a sine: 0.8 % off, measured)
    y0, dy0 = y[0] / scale, (y[1] - y[0]) / (scale * dt * omega_guess)
    phi0 = math.atan2(-dy0, y0)
    try:
        popt, pcov = curve_fit(_damped, t, y / scale, p0=[1.0, omega_guess, 0.0, phi0], maxfev=20000)
    except RuntimeError as exc:
        raise InputError(f"the damped-cosine fit did not converge ({exc}); the mode holds no clean oscillation") from None
    popt = _polish(t, y / scale, popt)
    A, w, g, p = popt
    if A < 0:
        A, p = -A, p + math.pi
    w = abs(w)
    res = y / scale - _damped(t, *popt)
    err = float(np.sqrt(pcov[1, 1])) if np.all(np.isfinite(pcov)) else float("inf")
    T = t[-1] + dt
    return ModeFit(float(w), err, float(g), float(A * scale), float(math.remainder(p, 2 * math.pi)), float(w * T / (2 * math.pi)),
                   float(np.sqrt(np.mean(res**2)) / max(abs(A), 1e-300)))
