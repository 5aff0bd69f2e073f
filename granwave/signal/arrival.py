"""Time of flight: arrival picking and speed estimates (thesis ch. 4.5).

Two stages, as in seismology (ObsPy's trigger module): a characteristic
function per receiver — the kinetic energy ½mv², or the displacement along
the axis — then the pick: the onset (first sample above ``rel_height`` of
that receiver's largest value) and the first local maximum from there,
refined to sub-sample precision by a parabola through the peak and its
neighbours. The kicked source layer starts at its maximum: its pick is t = 0.

Pickers (every speed names the one it used, since in a dispersive medium
they measure different bands):

- ``peak``: :func:`first_peak_samples`, the first local maximum after the
  onset — follows the pulse's dominant band;
- ``onset``: :func:`onset_samples`, the first crossing of ``rel_height`` of
  the maximum, interpolated linearly — follows the fast leading edge;
- ``xcorr``: :func:`xcorr_delays`, the lag of the cross-correlation maximum
  against a reference trace — the delay of the whole waveform.

:func:`dominant_frequency` gives the band [Hz] a pulse's energy lives in
(its energy-weighted mean frequency): the band a pick belongs to.

Speed estimators (all return m/s):

- :func:`two_point_speed`: distance / time difference of two receivers —
  the thesis' method (1) (source layer to top layer) and (2) (two interior
  layers);
- :func:`linear_fit_speed`: least squares of arrival time against position;
- :func:`front_fit_speed`: least squares of t = x/v + b x^{1/3} + c. In a
  dispersive lattice (ω ≈ v k − β k³) a pulse's front spreads as (β t)^{1/3}
  (an Airy front), so its first peak lags x/v by a term ∝ x^{1/3}; the plain
  two-point and linear estimates carry that lag as a bias of order
  x^{-2/3}, this model removes it.

Conventions: arrays (nt, nr) with time along axis 0; times in s, positions
in m. Functions named ``*_samples`` work in sample units.
"""

from __future__ import annotations

from dataclasses import dataclass

import math

import numpy as np

from ..errors import InputError

__all__ = [
    "kinetic_energy",
    "local_maxima",
    "first_peak_samples",
    "onset_samples",
    "xcorr_delays",
    "dominant_frequency",
    "pulse_band",
    "PICKERS",
    "arrival_times",
    "two_point_speed",
    "SpeedFit",
    "linear_fit_speed",
    "front_fit_speed",
]


def parabolic_offset(y0: float, y1: float, y2: float) -> float:
    """Offset in (-½, ½) samples of the vertex of the parabola through three equally spaced values
    around a maximum y1 (0 where they are collinear): the sub-sample refinement of every pick."""
    den = y0 - 2.0 * y1 + y2
    return float(np.clip(0.5 * (y0 - y2) / den, -0.5, 0.5)) if den != 0.0 else 0.0


def _trace(trace: np.ndarray, rel_height: float, min_len: int) -> tuple[np.ndarray, float]:
    """The trace as a float array and its maximum, after the checks both pickers share."""
    x = np.asarray(trace, dtype=float)
    if x.ndim != 1 or len(x) < min_len:
        raise InputError(f"trace must be 1D with at least {min_len} samples, got shape {x.shape}")
    if not 0.0 < rel_height <= 1.0:
        raise InputError(f"rel_height must lie in (0, 1], got {rel_height!r}")
    return x, float(np.max(x))


def kinetic_energy(velocity: np.ndarray, mass: float) -> np.ndarray:
    """½ m v² of each sample, J; ``velocity`` any shape, m/s (one component, or
    the last axis holding the components when it has length 2 or 3 and
    ``velocity.ndim == 3``)."""
    v = np.asarray(velocity, dtype=float)
    if v.ndim == 3:
        return 0.5 * mass * np.sum(v**2, axis=-1)
    return 0.5 * mass * v**2


def local_maxima(x: np.ndarray) -> np.ndarray:
    """Indices of the local maxima of the 1D ``x``, as ``scipy.signal.find_peaks(x)[0]`` gives them
    (strictly higher than both neighbours; a flat top counts once, at its middle sample, rounded
    down; the end samples never), in numpy alone: ``scipy.signal`` costs 0.8 s to import, longer
    than a lattice wave's whole analysis (validation/engine/startup.md). Tested against scipy."""
    dx = np.diff(np.asarray(x, dtype=float))
    nz = np.flatnonzero(dx != 0.0)  # positions where x changes
    rise = dx[nz] > 0.0
    j = np.flatnonzero(rise[:-1] & ~rise[1:])  # a rise, then (after any flat run) a fall
    return (nz[j] + 1 + nz[j + 1]) // 2


def first_peak_samples(trace: np.ndarray, rel_height: float = 0.01) -> float:
    """Fractional sample index of the first local maximum of ``trace`` (1D) at or
    after its onset, the first sample reaching ``rel_height`` × max(trace);
    NaN when the trace never rises above zero or has no maximum after onset.
    A maximum at sample 0 counts (the kicked source).

    Onset-then-peak picks the *first* lobe of the front even where later lobes
    are larger (behind a fixed wall the velocity front is Airy-derivative
    shaped, and its lobes grow); the lattice's precursor ahead of the front
    rises monotonically, so any threshold above round-off works."""
    x, top = _trace(trace, rel_height, 3)
    if not top > 0.0:
        return float("nan")
    onset = int(np.argmax(x >= rel_height * top))
    if onset == 0 and x[0] >= x[1]:
        return 0.0
    peaks = local_maxima(x)
    peaks = peaks[peaks >= onset]
    if len(peaks) == 0:  # still rising at the last sample: the front had not passed yet
        return float("nan")
    i = int(peaks[0])
    return i + parabolic_offset(x[i - 1], x[i], x[i + 1])


PICKERS = ("onset", "peak", "xcorr")


def onset_samples(trace: np.ndarray, rel_height: float = 0.1) -> float:
    """Fractional sample index where ``trace`` (1D, non-negative characteristic function)
    first reaches ``rel_height`` × its maximum, by linear interpolation between the samples
    around the crossing; 0 when it starts there, NaN for a trace that never rises above zero."""
    x, top = _trace(trace, rel_height, 2)
    if not top > 0.0:
        return float("nan")
    level = rel_height * top
    i = int(np.argmax(x >= level))
    if i == 0:
        return 0.0
    return (i - 1) + (level - x[i - 1]) / (x[i] - x[i - 1])


def xcorr_delays(signals: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Delay of each column of ``signals`` (nt, nr) behind ``reference`` (nt,), in fractional
    samples (nr,): the lag of the cross-correlation maximum, refined by a parabola. Positive
    when the column arrives later."""
    from scipy.signal import correlate, correlation_lags

    s = np.asarray(signals, dtype=float)
    r = np.asarray(reference, dtype=float)
    if s.ndim != 2 or r.shape != (s.shape[0],):
        raise InputError(f"signals must be (nt, nr) and reference (nt,), got {s.shape} and {r.shape}")
    nt = s.shape[0]
    lags = correlation_lags(nt, nt, mode="full")
    out = np.empty(s.shape[1])
    for j in range(s.shape[1]):
        c = correlate(s[:, j], r, mode="full", method="fft")
        i = int(np.argmax(c))
        out[j] = lags[i] + (parabolic_offset(c[i - 1], c[i], c[i + 1]) if 0 < i < len(c) - 1 else 0.0)
    return out


def dominant_frequency(signal: np.ndarray, dt: float, pad: int = 4) -> np.ndarray:
    """The band a pulse's energy lives in [Hz]: the energy-weighted mean frequency
    ∫ f |S(f)|² df / ∫ |S(f)|² df of each column of ``signal`` ((nt,) or (nt, nr)), sampled every
    ``dt`` [s] (zero-padded FFT, trapezoidal sums over [0, Nyquist]). Not the spectral peak: the
    velocity pulse a kick sends out is unipolar, and its spectrum peaks at 0 Hz. Closed forms: a
    Gaussian pulse of width σ has its energy at 1/(2π^{3/2} σ); a Ricker wavelet of peak frequency
    f₀ at 8 f₀ / (3 √(2π)) ≈ 1.064 f₀."""
    y = np.asarray(signal, dtype=float)
    if y.ndim not in (1, 2) or y.shape[0] < 4:
        raise InputError(f"signal must be (nt,) or (nt, nr) with nt >= 4, got shape {y.shape}")
    if not dt > 0:
        raise InputError(f"dt must be > 0 s, got {dt!r}")
    n = int(pad) * (1 << math.ceil(math.log2(y.shape[0])))
    E = np.abs(np.fft.rfft(y, n=n, axis=0)) ** 2
    f = np.fft.rfftfreq(n, dt)
    wgt = np.ones_like(f)
    wgt[[0, -1]] = 0.5  # trapezoidal integration over [0, Nyquist]
    if y.ndim == 2:
        f, wgt = f[:, None], wgt[:, None]
    total = (wgt * E).sum(axis=0)
    return np.divide((wgt * f * E).sum(axis=0), total, out=np.full(np.shape(total), np.nan), where=total > 0)


def pulse_band(signals: np.ndarray, onset: np.ndarray, peak: np.ndarray, dt: float) -> np.ndarray:
    """The band [Hz] of each received pulse: :func:`dominant_frequency` of column j of
    ``signals`` (nt, nr) under a window flat within 3 Δ of its ``peak[j]`` and tapered (cos²) to
    zero at 4 Δ, Δ = peak − onset (fractional samples, from :func:`first_peak_samples` and
    :func:`onset_samples` of the column's energy at 10 %), so that neither the quiet lead-in nor
    the coda sets the band. For a Gaussian pulse (Δ = 1.52 σ) the window holds ±4.5 σ flat and
    leaves the band unbiased (a plain Hann window of half-width 2 Δ raised it by 27 %). NaN where a
    pick is missing."""
    s = np.asarray(signals, dtype=float)
    onset, peak = np.asarray(onset, dtype=float), np.asarray(peak, dtype=float)
    if s.ndim != 2 or onset.shape != (s.shape[1],) or peak.shape != onset.shape:
        raise InputError(f"signals must be (nt, nr) with one onset and peak per column, got {s.shape}, {onset.shape}, {peak.shape}")
    out = np.full(s.shape[1], np.nan)
    idx = np.arange(s.shape[0], dtype=float)
    for j in range(s.shape[1]):
        delta = peak[j] - onset[j]
        if not (np.isfinite(delta) and delta >= 0.5):
            continue
        r = np.abs(idx - peak[j]) / delta  # distance from the peak in units of Δ
        w = np.where(r <= 3.0, 1.0, np.where(r < 4.0, np.cos(0.5 * np.pi * (r - 3.0)) ** 2, 0.0))
        out[j] = dominant_frequency(s[:, j] * w, dt)
    return out


def arrival_times(signal: np.ndarray, time: np.ndarray, rel_height: float = 0.01) -> np.ndarray:
    """Arrival time of each receiver [s], shape (nr,), from ``signal`` (nt, nr)
    sampled at uniform ``time`` (nt,) [s]. Use a non-negative characteristic
    function (kinetic energy, or the displacement along the wave's direction)."""
    s = np.asarray(signal, dtype=float)
    t = np.asarray(time, dtype=float)
    if s.ndim != 2 or s.shape[0] != t.shape[0]:
        raise InputError(f"signal must have shape (nt, nr) with nt = len(time) = {t.shape[0]}, got {s.shape}")
    dt = np.diff(t)
    if len(dt) == 0 or not np.allclose(dt, dt[0], rtol=1e-9):
        raise InputError("time must be uniformly sampled")
    idx = np.array([first_peak_samples(s[:, j], rel_height) for j in range(s.shape[1])])
    return t[0] + idx * dt[0]


def two_point_speed(x_a: float, t_a: float, x_b: float, t_b: float) -> float:
    """(x_b - x_a) / (t_b - t_a), m/s."""
    if not t_b != t_a:
        raise InputError(f"arrival times must differ, got {t_a!r} and {t_b!r}")
    return (x_b - x_a) / (t_b - t_a)


@dataclass(frozen=True)
class SpeedFit:
    """A fitted speed: ``v`` ± ``v_err`` [m/s] (standard error), from ``n``
    receivers, ``residual_rms`` [s] of the time fit, and the model's name."""

    v: float
    v_err: float
    n: int
    residual_rms: float
    model: str


def _valid(x, t):
    x = np.asarray(x, dtype=float)
    t = np.asarray(t, dtype=float)
    ok = np.isfinite(x) & np.isfinite(t)
    return x[ok], t[ok]


def linear_fit_speed(x: np.ndarray, t: np.ndarray) -> SpeedFit:
    """Least squares t = x/v + c over the receivers; v = 1/slope."""
    x, t = _valid(x, t)
    if len(x) < 3:
        raise InputError(f"a linear fit needs at least 3 receivers with arrivals, got {len(x)}")
    slope, slope_err, res = _least_squares(np.column_stack([x, np.ones_like(x)]), t)
    return SpeedFit(1.0 / slope, abs(slope_err / slope**2), len(x), float(np.sqrt(np.mean(res**2))), "t = x/v + c")


def _least_squares(A: np.ndarray, t: np.ndarray) -> tuple[float, float, np.ndarray]:
    """Least squares t ≈ A c: the first coefficient, its standard error (residual variance over
    n − p degrees of freedom) and the residuals."""
    coef, *_ = np.linalg.lstsq(A, t, rcond=None)
    res = t - A @ coef
    dof = max(len(t) - A.shape[1], 1)
    cov = float(res @ res) / dof * np.linalg.inv(A.T @ A)
    return float(coef[0]), float(np.sqrt(cov[0, 0])), res


def front_fit_speed(x: np.ndarray, t: np.ndarray, x_source: float = 0.0) -> SpeedFit:
    """Least squares t = d/v + b d^{1/3} + c with d = x - x_source > 0."""
    x, t = _valid(x, t)
    d = x - x_source
    keep = d > 0
    d, t = d[keep], t[keep]
    if len(d) < 4:
        raise InputError(f"a front fit needs at least 4 receivers beyond the source, got {len(d)}")
    slope, slope_err, res = _least_squares(np.column_stack([d, np.cbrt(d), np.ones_like(d)]), t)
    return SpeedFit(1.0 / slope, abs(slope_err / slope**2), len(d), float(np.sqrt(np.mean(res**2))), "t = d/v + b d^(1/3) + c")
