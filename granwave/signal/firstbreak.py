"""The laboratory's measurement: first-break pickers on a transmitted trace, and the tip-to-tip speed.

A laboratory ultrasonic test sends a pulse into one end of the sample and records the transmitted
signal at a receiving platen at the far end; the speed is the tip-to-tip length (platen face to
platen face) over the first-break time. Two stages, as in :mod:`granwave.signal.arrival` and ObsPy's
trigger module: a characteristic function of the trace, then the pick. Core functions take samples
and return fractional sample indices; :func:`first_break_time` takes a time step in seconds.

Pickers (:data:`FIRST_BREAK_PICKERS`; every speed names its picker):

- ``threshold-P%`` (:func:`threshold_break_samples`): where the trace (with the first peak's
  polarity) last rises through P % of the *first peak's* amplitude before that peak, interpolated
  linearly. The first peak is the extremum of the first half-cycle that exceeds ``detect`` × the
  trace's largest absolute value (:func:`first_peak`; the parabolic refinement of
  :mod:`granwave.signal.arrival`).
  Laboratories use 1–20 %.
- ``sta-lta`` (:func:`classic_sta_lta`, :func:`sta_lta_break_samples`): the classic short-term over
  long-term average of the squared trace, as ObsPy's ``classic_sta_lta`` defines it (both windows
  trailing, the ratio zero until the long window is full); the pick is the first sample where it
  reaches ``on``.
- ``aic`` (:func:`aic`, :func:`aic_break_samples`): Maeda's (1985) Akaike criterion
  AIC(k) = k log var(x[:k]) + (N − k − 1) log var(x[k:]) on the trace up to its first peak; the
  pick is its minimum (the split into a "noise" and a "signal" segment that explains the trace best).

Energy-ratio pickers need a noise floor: on a noiseless record (a linear-response DEM trace, or a
synthetic one) the variance before the arrival is zero and its logarithm is −∞. Every function here
takes ``floor``: a noise level relative to the trace's largest absolute value, whose square is
added to each variance and to the long-term average (the record's dynamic range; 1e-3 is 60 dB, a
good laboratory digitiser). Noisy records may pass ``floor=0``.
"""

from __future__ import annotations

import math
import re

import numpy as np

from ..errors import InputError
from .arrival import parabolic_offset

__all__ = [
    "FIRST_BREAK_PICKERS",
    "LAB_PICKERS",
    "first_peak",
    "threshold_break_samples",
    "classic_sta_lta",
    "sta_lta_break_samples",
    "aic",
    "aic_break_samples",
    "first_break_samples",
    "first_break_time",
    "tip_to_tip_speed",
    "parse_picker",
]

FIRST_BREAK_PICKERS = ("threshold", "sta-lta", "aic")
"""The picker families; a threshold picker is named with its level, e.g. ``threshold-10%``."""

LAB_PICKERS = ("threshold-1%", "threshold-5%", "threshold-10%", "threshold-20%", "sta-lta", "aic")
"""The laboratory's pickers a study reports by default (threshold levels 1–20 %, STA/LTA, AIC)."""

DEFAULT_DETECT = 0.05
"""The first peak is looked for once |trace| exceeds this fraction of its largest absolute value. It must
lie above the noise (5 % of the peak is 5σ for noise at 1 %), and below the first lobe: behind a fixed
end a lattice's velocity front is Airy-derivative shaped and its later lobes are larger."""

DEFAULT_FLOOR = 1e-3
"""Noise floor relative to the trace's largest absolute value (60 dB of dynamic range)."""


def _as_trace(trace, min_len: int = 4) -> np.ndarray:
    x = np.asarray(trace, dtype=float)
    if x.ndim != 1 or len(x) < min_len:
        raise InputError(f"trace must be 1D with at least {min_len} samples, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise InputError("trace holds NaN or infinite samples")
    return x


def _check_floor(floor: float) -> float:
    if not (isinstance(floor, (int, float)) and 0.0 <= floor < 1.0):
        raise InputError(f"floor must lie in [0, 1) (a noise level relative to the trace's peak), got {floor!r}")
    return float(floor)


def first_peak(trace, detect: float = DEFAULT_DETECT) -> tuple[float, float, int]:
    """(fractional sample index, amplitude, polarity ±1) of the trace's first peak: the extremum of its
    first half-cycle, i.e. the largest s·trace from where |trace| first exceeds ``detect`` × max|trace|
    (s the sign of the trace there) to its next zero crossing, refined by a parabola. A noise wiggle on
    the rising edge is not a peak. NaN index and amplitude for a zero trace or a lobe cut by the end."""
    x = _as_trace(trace, 3)
    if not 0.0 < detect <= 1.0:
        raise InputError(f"detect must lie in (0, 1], got {detect!r}")
    top = float(np.max(np.abs(x)))
    if not top > 0.0:
        return float("nan"), float("nan"), 1
    i0 = int(np.argmax(np.abs(x) >= detect * top))
    s = 1 if x[i0] > 0 else -1
    y = s * x
    after = np.flatnonzero(y[i0:] <= 0.0)
    end = i0 + int(after[0]) if len(after) else len(y)
    j = i0 + int(np.argmax(y[i0:end]))
    if j == 0:
        return 0.0, float(y[0]), s
    if j == len(y) - 1:
        return float("nan"), float("nan"), s
    y0, y1, y2 = y[j - 1], y[j], y[j + 1]
    d = parabolic_offset(y0, y1, y2)
    return j + d, float(y1 + 0.25 * d * (y2 - y0)), s  # the parabola's vertex value


def threshold_break_samples(trace, fraction: float, detect: float = DEFAULT_DETECT) -> float:
    """Fractional sample index where s·trace last rises through ``fraction`` × A₁ before the first
    peak (A₁ its amplitude, s its polarity; :func:`first_peak`), linearly interpolated; 0 when the
    trace starts above it, NaN when there is no first peak."""
    if not 0.0 < fraction < 1.0:
        raise InputError(f"threshold fraction must lie in (0, 1) (e.g. 0.1 for 10 % of the first peak), got {fraction!r}")
    x = _as_trace(trace, 3)
    i_pk, amp, s = first_peak(x, detect=detect)
    if not np.isfinite(i_pk):
        return float("nan")
    y = s * x[: int(math.floor(i_pk)) + 1]
    level = fraction * amp
    below = np.flatnonzero(y < level)
    if len(below) == 0:
        return 0.0
    i = int(below[-1])  # y[i] < level <= y[i + 1]
    if i + 1 >= len(y):
        return float(i)
    return i + (level - y[i]) / (y[i + 1] - y[i])


def classic_sta_lta(trace, nsta: int, nlta: int, floor: float = DEFAULT_FLOOR) -> np.ndarray:
    """The classic STA/LTA characteristic function (ObsPy's ``classic_sta_lta``): the mean of x² over
    the trailing ``nsta`` samples over its mean over the trailing ``nlta`` samples (nlta > nsta),
    zero for the first nlta − 1 samples; the long-term mean is raised by (floor · max|x|)²."""
    x = _as_trace(trace)
    if not (isinstance(nsta, (int, np.integer)) and isinstance(nlta, (int, np.integer)) and 1 <= nsta < nlta <= len(x)):
        raise InputError(f"need integers 1 <= nsta < nlta <= len(trace) = {len(x)}, got nsta = {nsta!r}, nlta = {nlta!r}")
    fl = _check_floor(floor)
    c = np.cumsum(x * x)
    sta = c.copy()
    sta[nsta:] = c[nsta:] - c[:-nsta]
    sta /= nsta
    lta = c.copy()
    lta[nlta:] = c[nlta:] - c[:-nlta]
    lta /= nlta
    lta += (fl * float(np.max(np.abs(x)))) ** 2
    lta = np.maximum(lta, np.finfo(float).tiny)
    out = sta / lta
    out[: nlta - 1] = 0.0
    return out


def sta_lta_break_samples(trace, nsta: int, nlta: int, on: float = 4.0, floor: float = DEFAULT_FLOOR) -> float:
    """First sample index where :func:`classic_sta_lta` reaches ``on``, interpolated linearly between
    samples; NaN when it never does. It triggers after the arrival by up to ~nsta samples (the short
    window must fill): use nsta of a fraction of the pulse's rise time."""
    if not on > 1.0:
        raise InputError(f"on must be > 1 (an energy ratio), got {on!r}")
    r = classic_sta_lta(trace, nsta, nlta, floor)
    hit = np.flatnonzero(r >= on)
    if len(hit) == 0:
        return float("nan")
    i = int(hit[0])
    if i == 0 or r[i - 1] >= on:
        return float(i)
    return (i - 1) + (on - r[i - 1]) / (r[i] - r[i - 1])


def aic(trace, floor: float = DEFAULT_FLOOR) -> np.ndarray:
    """Maeda's AIC(k) = k log var(x[:k]) + (N − k − 1) log var(x[k:]) for k = 1 … N − 2 (the ends NaN),
    each variance raised by (floor · max|x|)²; O(N) by cumulative sums."""
    x = _as_trace(trace)
    fl = (_check_floor(floor) * float(np.max(np.abs(x)))) ** 2
    n = len(x)
    c1, c2 = np.cumsum(x), np.cumsum(x * x)
    k = np.arange(1, n - 1)
    s1a, s2a = c1[k - 1], c2[k - 1]  # sums over x[:k]
    s1b, s2b = c1[-1] - s1a, c2[-1] - s2a  # over x[k:]
    nb = n - k
    va = np.maximum(s2a / k - (s1a / k) ** 2, 0.0) + fl
    vb = np.maximum(s2b / nb - (s1b / nb) ** 2, 0.0) + fl
    tiny = np.finfo(float).tiny
    out = np.full(n, np.nan)
    out[1:-1] = k * np.log(np.maximum(va, tiny)) + (n - k - 1) * np.log(np.maximum(vb, tiny))
    return out


def aic_break_samples(trace, floor: float = DEFAULT_FLOOR, detect: float = DEFAULT_DETECT) -> float:
    """The sample index of the minimum of :func:`aic` on the trace up to its first peak
    (:func:`first_peak`): the window a picker sets around the arrival; NaN without a first peak."""
    x = _as_trace(trace)
    i_pk, _, _ = first_peak(x, detect)
    if not np.isfinite(i_pk):
        return float("nan")
    w = x[: int(math.ceil(i_pk)) + 1]
    if len(w) < 4:
        return 0.0
    a = aic(w, floor)
    return float(np.nanargmin(a))


_THRESHOLD = re.compile(r"^threshold-(\d+(?:\.\d+)?)%$")


def parse_picker(name: str) -> tuple[str, float | None]:
    """("threshold", fraction) for ``threshold-P%`` (0 < P < 100), ("sta-lta", None), ("aic", None);
    anything else is refused with the choices."""
    if name in ("sta-lta", "aic"):
        return name, None
    m = _THRESHOLD.match(str(name))
    if m and 0.0 < float(m.group(1)) < 100.0:
        return "threshold", float(m.group(1)) / 100.0
    raise InputError(f"picker {name!r}: choose threshold-P% (0 < P < 100, e.g. threshold-10%), sta-lta or aic")


def first_break_samples(trace, picker: str, nsta: int | None = None, nlta: int | None = None, on: float = 4.0,
                        floor: float = DEFAULT_FLOOR) -> float:
    """The first break of ``trace`` by the named ``picker`` (:func:`parse_picker`), in fractional
    samples. STA/LTA windows default to one and to ten times the first peak's rise time
    (from 5 % to 90 % of the first peak), at least 1 and 4 samples; the trace is preceded by nlta zero
    samples, a recorder's pre-trigger window (its noise is ``floor``), so that an arrival within the
    first nlta samples can trigger (not with ``floor`` 0: a noisy record brings its own)."""
    kind, frac = parse_picker(picker)
    if kind == "threshold":
        return threshold_break_samples(trace, frac)
    if kind == "aic":
        return aic_break_samples(trace, floor)
    x = _as_trace(trace)
    i_pk = first_peak(x)[0]
    if not np.isfinite(i_pk):
        return float("nan")
    if nsta is None or nlta is None:
        rise = max(threshold_break_samples(x, 0.9) - threshold_break_samples(x, 0.05), 1.0)
        nsta = nsta or max(1, int(round(rise)))
        nlta = nlta or max(nsta + 1, 4, int(round(10 * nsta)))
    pad = np.zeros(nlta if floor > 0 else 0)  # the recorder's pre-trigger window: the floor is its noise
    return sta_lta_break_samples(np.concatenate([pad, x]), nsta, nlta, on, floor) - len(pad)


def first_break_time(trace, dt: float, picker: str, t0: float = 0.0, **kw) -> float:
    """:func:`first_break_samples` in seconds: ``t0`` + index × ``dt`` (``dt`` [s], the sampling step)."""
    if not dt > 0:
        raise InputError(f"dt must be > 0 s, got {dt!r}")
    return t0 + first_break_samples(trace, picker, **kw) * dt


def tip_to_tip_speed(length: float, t_receiver: float, t_source: float = 0.0) -> float:
    """The laboratory's speed [m/s]: the tip-to-tip ``length`` [m] (source platen face to receiving
    platen face) over the first-break delay ``t_receiver`` − ``t_source`` [s] (the source's own first
    break by the same picker, 0 for an impulsive source at t = 0)."""
    if not length > 0:
        raise InputError(f"length must be > 0 m, got {length!r}")
    dt = t_receiver - t_source
    if not (math.isfinite(dt) and dt > 0):
        raise InputError(f"the first break must come after the source's: t_receiver - t_source = {dt!r} s")
    return length / dt
