"""Frequency-resolved speed, attenuation and cut-off of a lattice wave run, against the exact
dispersion (issue 11): the lattice is where the spectral ratio meets a known answer.

The kick of the source layer is broadband (a step in velocity: flat up to the top of the branch).
Receiver pairs: layers N/5 + s and 2N/5 + s for four shifts s (the same distance d apart), each
signal the layer's velocity along the wave's component, windowed before the wave reflected at the
free top can reach the farther layer (its front travels at most 1.1 × the long-wave speed), with a
cosine taper over the window's last tenth. From each pair: H(f), c(f), α(f)
(:mod:`granwave.signal.spectral`). Reported: their mean, and as error the standard error over the
pairs; the band is where the far receiver holds ≥ 1 % of its peak power, the window holds at
least three periods, and the pairs agree (relative spread ≤ :data:`MAX_SPREAD`) — frequencies
whose energy has not reached the far layer within the window (near the band top the group
velocity falls to zero) disagree between pairs and drop out. The cut-off: the highest frequency at
which the mid-column layer's whole-record spectrum still holds 1 % of its peak power, against the
top of the theory's branch ω_max/2π.
"""

from __future__ import annotations

import math

import numpy as np

from ..signal.spectral import attenuation, end_taper, cutoff_frequency, energy_band, phase_velocity, quality_factor, spectrum, transfer_function

__all__ = ["lattice_spectral", "MAX_SPREAD", "CUTOFF_FRACTION"]

MAX_SPREAD = 5e-3
"""Largest relative spread of c(f) between the receiver pairs inside the reported band."""
CUTOFF_FRACTION = 1e-2
"""Power fraction of the spectral peak that defines the cut-off frequency (and the energy band)."""
SHIFTS = (0.0, 0.05, 0.10, 0.15)
T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776}
"""Student's t at 97.5 % for 1-4 degrees of freedom (the two-sided 95 % interval of a mean)."""
"""Shifts of the receiver pairs, as fractions of the column's layers."""


def _branch(system, polarization: str):
    """(ω (nk,) [rad/s], k (nk,) [rad/m]) of the theory's acoustic branch of this polarization along
    the layer axis, on a fine grid to the zone edge π/h."""
    from ..theory.dispersion import dispersion

    h = system.layout.h
    k = np.linspace(1e-4, 1.0, 4000) * math.pi / h
    disp = dispersion(system.geometry, system.state, k=k)
    if polarization == "P":
        b = disp.branch("P")[0]
    else:  # the acoustic S branch whose long-wave slope is the wave's reference speed (the x-polarized one)
        from ..theory.dispersion import long_wave_speed_along

        v = long_wave_speed_along(system.geometry, system.state, np.eye(system.dim)[0])
        cand = disp.branch("S")
        b = cand[int(np.argmin([abs(disp.omega[i, 0] / k[0] - v) for i in cand]))]
    return disp.omega[b], k


def lattice_spectral(wave, analysis) -> dict:
    """The spectral analysis of a finished lattice wave run: ``wave`` its
    :class:`granwave.scenes.LatticeWave`, ``analysis`` its :class:`WaveAnalysis` (the run's
    ``SceneResult.details``). Returns JSON-ready ``phase_velocity`` {f [Hz], c, c_err, c_theory
    [m/s], heights [m]}, ``attenuation`` {f, alpha, alpha_err [1/m], Q}, ``cutoff_frequency`` [Hz]
    with ``f_max_theory`` and its relative error, and ``band`` [Hz, Hz] with the largest relative
    error of c against the exact ω/k inside it."""
    s = wave.system
    t, v, x = analysis.time, analysis.v, analysis.x
    dt = float(t[1] - t[0])
    N, h = s.n_layers, s.layout.h
    v_ref = wave.reference_speed
    n_fft = 1 << int(math.ceil(math.log2(4 * len(t))))
    cs, als, heights = [], [], []
    for sh in SHIFTS:
        ia, ib = N // 5 + int(sh * N), 2 * N // 5 + int(sh * N)
        tw = min(float(t[-1]), (2.0 * (N - 1) * h - x[ib]) / (1.1 * v_ref))
        win = t <= tw
        nt = int(win.sum())
        taper = end_taper(nt)
        a, b = v[win, ia] * taper, v[win, ib] * taper
        f, H, _ = transfer_function(a, b, dt, n_fft)
        band = energy_band(f, spectrum(b, dt, n_fft)[1], CUTOFF_FRACTION) & (f >= 3.0 / tw)
        d = float(x[ib] - x[ia])
        cs.append(phase_velocity(f, H, d, band))
        als.append(attenuation(H, d, band))
        heights.append([float(x[ia]), float(x[ib])])
    C, Al = np.array(cs), np.array(als)
    n = len(SHIFTS)
    with np.errstate(invalid="ignore"):
        c = np.mean(C, axis=0)
        spread = np.std(C, axis=0, ddof=1)
        alpha = np.mean(Al, axis=0)
        alpha_err = np.std(Al, axis=0, ddof=1) / math.sqrt(n)
    ok = np.all(np.isfinite(C), axis=0) & (spread <= MAX_SPREAD * np.abs(c))
    # the reported band: the longest contiguous run of trusted frequencies
    idx = np.flatnonzero(ok)
    runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1) if len(idx) else [idx]
    keep = max(runs, key=len)
    sel = np.zeros_like(ok)
    sel[keep] = True
    om, kk = _branch(s, wave.polarization)
    fs = f[sel]
    c_th = 2.0 * math.pi * fs / np.interp(2.0 * math.pi * fs, om, kk)
    f_max = float(np.max(om)) / (2.0 * math.pi)
    ff, S = spectrum(v[:, N // 2], dt, n_fft)
    fc = cutoff_frequency(ff, S, CUTOFF_FRACTION)
    err = c[sel] / c_th - 1.0
    return {
        "polarization": wave.polarization,
        "phase_velocity": {"f": fs.tolist(), "c": c[sel].tolist(), "c_err": (spread[sel] / math.sqrt(n)).tolist(),
                           "c_theory": c_th.tolist(), "heights": heights},
        "attenuation": {"f": fs.tolist(), "alpha": alpha[sel].tolist(), "alpha_err": alpha_err[sel].tolist(),
                        "Q": quality_factor(fs, alpha[sel], c[sel]).tolist(), "heights": heights},
        "cutoff_frequency": fc, "f_max_theory": f_max, "cutoff_rel_error": fc / f_max - 1.0,
        "cutoff_height": float(x[N // 2]),
        "band": [float(fs.min()), float(fs.max())] if len(fs) else [float("nan")] * 2,
        "band_fraction_of_f_max": [float(fs.min()) / f_max, float(fs.max()) / f_max] if len(fs) else [float("nan")] * 2,
        "max_rel_error": float(np.max(np.abs(err))) if len(err) else float("nan"),
        # an undamped lattice: α must be zero within its noise, i.e. inside the pairs' 95 % interval (Student's t,
        # n - 1 degrees of freedom) at about 95 % of the frequencies
        "alpha_within_noise": float(np.mean(np.abs(alpha[sel]) <= T95[n - 1] * alpha_err[sel])) if len(fs) else float("nan"),
        "alpha_median_over_err": float(np.median(np.abs(alpha[sel]) / alpha_err[sel])) if len(fs) else float("nan"),
    }
