"""Wave speed of a prepared random packing: time of flight, space-time FFT and per-mode fits.

The signal is excited − reference (see :mod:`granwave.scenes.random_wave`):
the axial velocity difference Δv of every particle (over the time-of-flight
window) and of slab means along z (over the whole record). Receivers:
particles with more than five contacts (the thesis' choice) that are not
rattlers. Distances are measured along z from the kicked bin's centre (or
from its boundary) in each direction, +e3 above and −e3 below, through the
periodic box, at L/6 … 5L/12 (the thesis' heights 0.5–2/6 and 4–5.5/6).

The column is dispersive, so each speed names its picker and the band it
follows (``f_dominant``, the spectral peak of the received pulse):

- ``source-centre``, ``source-boundary`` (±e3): d / t per receiver, mean ± std,
  peak picker (first kinetic-energy peak) — the thesis' method;
- ``fit`` (±e3): least squares of t against d, peak picker; ``fit-onset``: the
  same with the onset picker (10 % of the receiver's energy peak), the fast
  leading edge; ``fit-xcorr``: each receiver's delay behind the coherent
  signal of the slab nearest L/6, by cross-correlation;
- ``coherent fit-onset``, ``coherent fit-peak``, ``coherent fit-xcorr`` (±e3):
  the slab means (the coherent wave) picked by onset, first peak, or
  cross-correlation with the nearest slab;
- ``fourier`` (±e3): periodic space-time FFT of the slab means, ridge,
  ω/k = v + a k² fitted for k ≤ 2π/(8 d̄);
- ``fourier-modes``: each mode k_m = 2π m/L_z projected out and fitted in
  time (:mod:`granwave.signal.modes`), its phase velocity ω_m/k_m, and the
  k → 0 limit of those with k ≤ 2π/(8 d̄) and at least two periods in the
  record. The record is sized for that: ``periods`` periods of k₁ at the
  loaded probe's speed when the packing has been probed.
"""

from __future__ import annotations

import json
import math
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..defaults import WAVE_KICK
from .. import _checks
from .._atomic import atomic_write_json
from ..errors import InputError, ReadError
from ..io.chunks import read_ave_chunk
from ..lattice import sphere_volume
from ..results import Speed
from ..io.dump import read_dump
from ..io.local import read_contact_frames, read_frame, read_local_entries
from ..lammps.runners import BinaryRunner
from ..theory.effective_medium import walton_moduli
from ..scenes.random_wave import RUNS, RandomWaveSpec
from ..signal.arrival import PICKERS, first_peak_samples, linear_fit_speed, onset_samples, pulse_band, xcorr_delays
from ..signal.fourier import Ridge, low_k_speed, pick_ridge, space_time_spectrum
from ..signal.modes import MIN_PERIODS, fit_mode, mode_amplitudes
from ..signal.network import force_chain_mask, network_stats
from .packing import check_restart_engine, load_spec

__all__ = ["RandomWaveResult", "WavePlan", "plan_wave", "analyse_wave_runs", "wave_packing", "RESOLUTION_DIGITS"]

RESOLUTION_DIGITS = 1e3
"""The kicked bin must move by at least this many times the position round-off (measured:
1e-8 m/s, ~3e3 ×, gives the same speeds as 1e-4 m/s; 3.16e-11 m/s, ~10 ×, does not)."""


@dataclass(frozen=True)
class RandomWaveResult:
    """``speeds``: method → :class:`granwave.results.Speed` (value ± error [m/s] with its
    ``error_kind``, ``n``, ``how`` the picker: peak, onset, xcorr, ridge or mode-fit; ``signal``:
    receivers (per particle) or coherent (slab means); ``band`` [Hz] the band the pick follows;
    ``reference`` the long-wave speed that sized the record, see ``record``; methods prefixed
    ``force-chains`` use the force-chain receivers); ``rho_bulk`` [kg/m³]; ``velocity`` of the
    kick [m/s]; ``wall_s``; ``per_height``: direction → rows {d_lo, d_hi [m], n, t_mean, t_std [s],
    v_mean, v_std [m/s]} (the thesis' Tables A.4–A.9, peak picker); ``modes``: per-mode rows {m,
    k [rad/m], f [Hz], omega, omega_err [rad/s], c, c_err [m/s], decay [1/s], periods, trusted,
    used}; ``record``: how the record was sized (speed estimate and its source, steps, duration);
    ``spectral``: with ``spectral=True``, c(f), α(f), Q(f), the cut-off and the coherent fraction
    (:func:`granwave.measure.packing_spectral.packing_spectral`)."""

    speeds: dict[str, Speed]
    rho_bulk: float
    velocity: float
    wall_s: float
    per_height: dict
    modes: list
    record: dict
    spectral: dict | None = None

    @property
    def M(self) -> dict[str, float]:
        """method → ρ_bulk v² [Pa]."""
        return {k: s.modulus(self.rho_bulk) for k, s in self.speeds.items()}

    def rows(self) -> list[dict]:
        """One JSON-ready dict per speed (:meth:`granwave.results.Speed.to_dict`) with ``M`` [Pa]."""
        return [s.row(self.rho_bulk) for s in self.speeds.values()]

    def summary(self) -> dict:
        return {"rows": self.rows(), "rho_bulk": self.rho_bulk, "velocity": self.velocity, "wall_s": self.wall_s,
                "modes": self.modes, "record": self.record, **(self.spectral or {})}


def _per_height(d: np.ndarray, ta: np.ndarray, lo: float, hi: float, nbins: int = 5) -> list[dict]:
    edges = np.linspace(lo, hi, nbins + 1)
    rows = []
    for a, b in zip(edges[:-1], edges[1:]):
        m = (d >= a) & (d < b)
        v = d[m] / ta[m]
        rows.append({"d_lo": float(a), "d_hi": float(b), "n": int(m.sum()),
                     "t_mean": float(np.mean(ta[m])) if m.any() else float("nan"),
                     "t_std": float(np.std(ta[m])) if m.any() else float("nan"),
                     "v_mean": float(np.mean(v)) if m.any() else float("nan"),
                     "v_std": float(np.std(v)) if m.any() else float("nan")})
        if 0 < m.sum() < 3:
            warnings.warn(f"only {int(m.sum())} receivers between {a:.4g} and {b:.4g} m: that height's mean rests on too little data",
                          stacklevel=3)
    return rows


def _speed_estimate(pack_dir: Path, rho: float, walton: dict, speed: float | None, speed_from: str = "given",
                    polarization: str = "P") -> tuple[float, str]:
    """The long-wave speed [m/s] that sizes the record, and where it came from: ``speed`` if
    given, else the loaded probe's √(C33/ρ_bulk) (P) or √(C55/ρ_bulk) (S: along z, polarized along
    x) from a probe of this packing (DIR/probe*/probe.json), else Walton's smooth estimate (below
    the measured speeds of 2 bar glass packings; the mode fits then count each mode's periods with
    their own measured frequency)."""
    if speed is not None:
        return _checks.positive("speed", speed, "m/s"), speed_from
    found = sorted(Path(pack_dir).glob("probe*/probe.json"))
    for f in found:
        r = json.loads(f.read_text(encoding="utf-8")).get("result", {})
        if r.get("M33", 0) > 0 and "C_voigt" in r:  # a probe that loaded the tangential springs
            C = r["C_voigt"][2][2] if polarization == "P" else r["C_voigt"][4][4]
            return math.sqrt(C / rho), f"probe ({f.parent.name})"
    return math.sqrt(walton["M_smooth" if polarization == "P" else "G_smooth"] / rho), "walton-smooth"


@dataclass(frozen=True)
class WavePlan:
    """A planned packing wave: ``spec`` (the two decks); ``speed_estimate`` [m/s] that sized the
    record and ``speed_from``; ``tof_steps`` of per-particle output and ``steps`` in all;
    ``rho_bulk`` [kg/m³]; ``walton`` moduli [Pa]; ``periods`` of k₁ asked for; ``onset_level``."""

    spec: RandomWaveSpec
    speed_estimate: float
    speed_from: str
    tof_steps: int
    steps: int
    rho_bulk: float
    walton: dict
    periods: float
    onset_level: float


MIN_WINDOW_DIAMETERS = 2.5
"""Fewest mean bead diameters the receiving window (L/6 to 5L/12 from the bin, a quarter of the column)
must span: five per-height bins of half a diameter each, so that every bin holds its own receivers."""


def check_column_length(lz: float, d_mean: float, n: int | None = None) -> None:
    """Refuse a column ``lz`` [m] too short for the receivers' per-height bins (``d_mean`` [m] the
    mean bead diameter), naming the minimum length and, given the beads ``n``, the size that reaches it."""
    lz_min = 4.0 * MIN_WINDOW_DIAMETERS * d_mean
    if lz < lz_min:
        more = f" (about {math.ceil(n * lz_min / lz)} beads at this cross-section)" if n else ""
        raise InputError(
            f"the column is {lz * 1e3:.3g} mm long: its receiving window (L/6 to 5L/12 from the bin) spans "
            f"{lz / 4 / d_mean:.2g} mean diameters, fewer than {MIN_WINDOW_DIAMETERS:g}; the wave needs a column of at least "
            f"{lz_min * 1e3:.3g} mm (10 mean diameters): raise the aspect along z{more}")


def receiver_window(lz: float, v_est: float, wavelet_frequency: float | None) -> tuple[float, float, float]:
    """(lo, hi [m], t_cut [s]): receivers between ``lo`` = L/6 and ``hi`` = 5L/12 from the bin
    centre (column length ``lz`` [m]), and signals used until ``t_cut``, before the pulse sent the
    other way round the period reaches the farthest receiver (at L − 5L/12, its leading edge at up
    to 1.25 × the long-wave speed ``v_est`` [m/s]), after the wavelet's 3/f0 of drive."""
    t_extra = 3.0 / wavelet_frequency if wavelet_frequency else 0.0
    hi = 5.0 * lz / 12.0
    return lz / 6.0, hi, t_extra + (lz - hi) / (1.25 * v_est)


def plan_wave(pack_dir: str | Path, velocity: float = WAVE_KICK, duration_factor: float = 1.3,
              wavelet_frequency: float | None = None, check_resolution: bool = True, speed: float | None = None,
              periods: float = 4.0, speed_from: str = "given", onset_level: float = 0.1, polarization: str = "P") -> WavePlan:
    """Plan the linear-response wave of the packing in ``pack_dir`` (every input checked here,
    before any run): with
    ``wavelet_frequency`` [Hz] the bin is driven by a Ricker wavelet whose peak force gives
    the bin particles a velocity of the order of ``velocity``. The record holds ``periods``
    periods of the column's lowest mode at the long-wave speed of :func:`_speed_estimate`
    (``speed`` [m/s] overrides it; ``speed_from`` says where it came from). ``onset_level``: the
    onset picker's threshold, a fraction of each trace's energy peak. ``polarization``: "P" (the kick
    along z) or "S" (along x, a shear wave; the speeds are then v_S and the reference the probe's
    √(C55/ρ)). A kick too small for the position round-off is refused
    unless ``check_resolution`` is False (for demonstrations)."""
    pack_dir = Path(pack_dir)
    ps, rec = load_spec(pack_dir)
    if not (pack_dir / "packing.restart").exists():
        raise InputError(f"{pack_dir} holds no packing.restart: prepare a packing there first (granwave pack --out DIR)")
    _checks.positive("periods", periods)
    _checks.in_open_interval("onset_level", onset_level, 0.0, 1.0)
    _checks.choice("polarization", polarization, ("P", "S"))
    if periods < MIN_PERIODS:
        raise InputError(f"periods = {periods!r}: the lowest mode needs at least {MIN_PERIODS:g} periods in the record")
    res = rec["result"]
    lz = res["box"][2]
    check_column_length(lz, 2.0 * ps.mean_radius, ps.n)
    rho = res["volume_fraction"] * ps.density
    w = walton_moduli(res["Z_mech"], res["volume_fraction"], res["pressure"], ps.material.shear_modulus, ps.material.poisson_ratio)
    v_est, v_from = _speed_estimate(pack_dir, rho, w, speed, speed_from, polarization)
    dt = ps.timestep
    # the displacement scale of the kicked bin, v0 t_c / 2, against the round-off of absolute positions
    t_c = math.pi * math.sqrt(ps.mass_mean / ps.hertz_at(ps.contact_force(), ps.mean_radius)[1])
    resolution = 2.2e-16 * max(res["box"]) * RESOLUTION_DIGITS
    if check_resolution and velocity * t_c / 2.0 < resolution:
        raise InputError(
            f"velocity {velocity!r} m/s moves the kicked particles by about {velocity * t_c / 2:.3g} m, below "
            f"{resolution:.3g} m ({RESOLUTION_DIGITS:g} x the round-off of positions in this box): the wave would drown in "
            f"round-off (the thesis' 3.16e-11 m/s does, measured: validation/random/linear_regime.md); use at least "
            f"{2.0 * resolution / t_c:.3g} m/s — the response is linear up to 1e-4 m/s"
        )
    if wavelet_frequency is not None:
        _checks.positive("wavelet_frequency", wavelet_frequency, "Hz")
        d_mean = 2.0 * ps.mean_radius
        f_chain = v_est / (math.pi * d_mean)
        if wavelet_frequency >= f_chain:
            raise InputError(
                f"wavelet_frequency {wavelet_frequency:g} Hz is above the packing's cut-off: even a chain of beads "
                f"{d_mean * 1e3:.3g} mm apart at the long-wave speed {v_est:.4g} m/s carries nothing above v/(pi d) = "
                f"{f_chain:.4g} Hz, and a random packing filters lower; use a centre frequency below {f_chain / 2.21:.4g} Hz "
                "(the Ricker's band reaches 2.21 f0 at 1 % of its peak power)")
        f_min = 2.0 * v_est / lz
        if wavelet_frequency < f_min:
            raise InputError(
                f"wavelet_frequency {wavelet_frequency:g} Hz: its wavelength {v_est / wavelet_frequency * 1e3:.3g} mm exceeds half "
                f"the column ({lz * 1e3:.3g} mm), so the pulse overlaps its own periodic images; use at least {f_min:.3g} Hz "
                "or a longer sample"
            )
    t_extra = 3.0 / wavelet_frequency if wavelet_frequency else 0.0
    # time of flight: the first arrival at 5L/12 from the bin, with margin, at 0.8 of the long-wave speed
    tof_steps = math.ceil((duration_factor * 0.5 * lz / (0.8 * v_est) + t_extra) / dt)
    # modes: `periods` periods of k1 = 2π/L_z at 0.9 of the long-wave speed (the packing is dispersive:
    # its k1 phase velocity is within a few % of the long-wave limit)
    steps = max(tof_steps, math.ceil((periods * lz / (0.9 * v_est) + t_extra) / dt))
    stride = 5
    d_mean = 2.0 * ps.mean_radius
    nb = max(16, int(round(lz / (0.5 * d_mean))))
    amp = None
    if wavelet_frequency:
        amp = 2.0 * math.pi * wavelet_frequency * ps.mass_mean * velocity
    spec = RandomWaveSpec("packing.restart", velocity, 0.5 * lz, ps.r_max, steps, stride, dt, 0.2 * ps.r_min,
                          *ps.material.gran_coefficients(), ps.friction, wavelet_frequency, amp, tof_steps, nb, polarization)
    return WavePlan(spec, v_est, v_from, tof_steps, steps, rho, w, periods, onset_level)


def wave_packing(pack_dir: str | Path, out_dir: str | Path, velocity: float = WAVE_KICK, runner=None,
                 duration_factor: float = 1.3, wavelet_frequency: float | None = None,
                 check_resolution: bool = True, plot: bool = True, speed: float | None = None,
                 periods: float = 4.0, speed_from: str = "given", onset_level: float = 0.1,
                 polarization: str = "P", spectral: bool = False) -> RandomWaveResult:
    """Plan (:func:`plan_wave`, where every argument is documented and checked), run the reference
    and excited decks in fresh processes, and analyse them (:func:`analyse_wave_runs`)."""
    pack_dir, out_dir = Path(pack_dir), Path(out_dir)
    plan = plan_wave(pack_dir, velocity, duration_factor, wavelet_frequency, check_resolution, speed, periods,
                     speed_from, onset_level, polarization)
    spec = plan.spec
    if spectral:
        from .packing_spectral import spectral_warnings

        lz = load_spec(pack_dir)[1]["result"]["box"][2]
        for note in spectral_warnings(lz, plan.speed_estimate, wavelet_frequency):
            warnings.warn(note, stacklevel=2)
    runner = runner or BinaryRunner()  # fresh processes: see LibraryRunner and read_restart
    restart = {"packing.restart": (pack_dir / "packing.restart").read_bytes()}
    t0 = time.perf_counter()
    check_restart_engine(load_spec(pack_dir)[1], runner.engine, Path(pack_dir))
    recs = {run: runner.run(spec.deck(run, runner.engine.dialect), out_dir / run, inputs=restart) for run in RUNS}
    wall = time.perf_counter() - t0
    return analyse_wave_runs(pack_dir, plan, recs, out_dir, wall, plot, spectral)


def analyse_wave_runs(pack_dir: str | Path, plan: WavePlan, recs: dict, out_dir: str | Path, wall: float = float("nan"),
                      plot: bool = True, spectral: bool = False) -> RandomWaveResult:
    """The speeds of a finished pair of wave runs (``recs``: run name → RunRecord of
    :data:`granwave.scenes.random_wave.RUNS`) planned by :func:`plan_wave`; reads through io/,
    computes with signal/, writes ``wave.json`` (and ``arrivals.png``) into ``out_dir``."""
    pack_dir, out_dir = Path(pack_dir), Path(out_dir)
    ps, rec = load_spec(pack_dir)
    lz = rec["result"]["box"][2]
    spec, v_est, v_from, rho, w = plan.spec, plan.speed_estimate, plan.speed_from, plan.rho_bulk, plan.walton
    steps, tof_steps, nb, periods, onset_level = plan.steps, plan.tof_steps, spec.slabs, plan.periods, plan.onset_level
    velocity, wavelet_frequency, dt = spec.velocity, spec.wavelet_frequency, spec.timestep
    t_extra = 3.0 / wavelet_frequency if wavelet_frequency else 0.0
    d_mean = 2.0 * ps.mean_radius
    vc = f"v{spec.component}"  # the kicked component: vz (P) or vx (S)
    ref = read_dump(recs["reference"].outputs["velocity"], [vc], dt)
    exc = read_dump(recs["excited"].outputs["velocity"], [vc], dt)
    if not np.array_equal(ref.ids, exc.ids) or ref.steps.shape != exc.steps.shape:
        raise ReadError("the reference and excited runs do not hold the same particles and frames")
    dv = exc[vc] - ref[vc]  # (nf, n)
    t = exc.time
    ts = t[1] - t[0]
    s_ref = read_ave_chunk(recs["reference"].outputs["slabs"], dt)
    s_exc = read_ave_chunk(recs["excited"].outputs["slabs"], dt)
    if not np.array_equal(s_ref.count, s_exc.count):
        raise ReadError("the reference and excited runs do not average the same particles per slab")
    if np.any(s_ref.count[0] == 0):
        raise ReadError(f"some of the {nb} slabs hold no particle; the sample is too thin for the FFT")
    field = s_exc[vc] - s_ref[vc]  # (nf_long, nb), slab means
    t_long = s_exc.time
    init, bounds = read_frame(recs["reference"].outputs["initial"])
    box_lo = bounds[2, 0]
    z0, cn, rad = init["z"], init["c_cn"], init["radius"]
    pairs = read_contact_frames(pack_dir / "contacts.dump")[-1][1]
    rattler = network_stats(ps.n, pairs).rattler
    mass = ps.density * sphere_volume(rad)
    ke = 0.5 * mass[None, :] * dv**2
    zc = spec.bin_center
    up = np.mod(z0 - (box_lo + zc), lz)  # distance above the bin centre through the period
    down = np.mod((box_lo + zc) - z0, lz)
    contacts = read_local_entries(recs["reference"].outputs["forces"])
    fc = force_chain_mask(contacts[:, :2].astype(np.int64), contacts[:, 2], ps.n) & ~rattler
    sets = {"": (cn > 5) & ~rattler, "force-chains ": fc}
    lo_d, hi_d, t_cut = receiver_window(lz, v_est, wavelet_frequency)
    # time origin of the source's first kinetic-energy peak: the kick at t = 0; the Ricker force centred at
    # t0 = 1.5/f drives a velocity ∝ (t - t0) exp(-(π f (t - t0))²), whose first peak is at t0 - 1/(√2 π f)
    t_start = (1.5 - 1.0 / (math.sqrt(2.0) * math.pi)) / wavelet_frequency if wavelet_frequency else 0.0
    speeds: dict[str, Speed] = {}

    def put(key: str, v: float, err: float, n: int, picker: str, signal: str, f_dom: float, **kw) -> None:
        speeds[key] = Speed(key, v, err, v_est, spec.polarization, wall, picker, f_dom, signal=signal, n=n, **kw)

    per_height: dict[str, list] = {}
    picks: dict[str, tuple] = {}
    z_slab = (np.arange(nb) + 0.5) * lz / nb
    slab_dist = {"+e3": np.mod(z_slab - zc, lz), "-e3": np.mod(zc - z_slab, lz)}  # slab centres from the bin
    if not np.array_equal(exc.steps, s_exc.steps[: len(exc.steps)]):
        raise ReadError("the per-particle and slab outputs are not on the same steps")
    for set_name, receivers in sets.items():
        for name, dist in (("+e3", up), ("-e3", down)):
            sel = receivers & (dist >= lo_d) & (dist <= hi_d)
            idx = np.flatnonzero(sel)
            if len(idx) < 3:
                raise ReadError(f"only {len(idx)} {set_name or 'contact '}receivers in the {name} window: the sample is "
                                "too small or rattler-dominated")
            i_pk = np.array([first_peak_samples(ke[:, i], 0.1) for i in idx])
            i_on = np.array([onset_samples(ke[:, i], onset_level) for i in idx])
            f_dom = float(np.nanmedian(pulse_band(dv[:, idx], i_on, i_pk, ts)))
            for picker, samples in (("peak", i_pk), ("onset", i_on)):
                if set_name and picker == "onset":
                    continue
                ta = samples * ts - t_start
                ok = np.isfinite(ta) & (ta > 0)
                d, ta = dist[idx][ok], ta[ok]
                fit = linear_fit_speed(d, ta)
                if picker == "peak":
                    for ref_name, dd in (("centre", d), ("boundary", d - spec.bin_half)):
                        v = dd / ta
                        put(f"{set_name}source-{ref_name} {name}", np.mean(v), np.std(v), len(v), "peak",
                                                                               "receivers", f_dom, error_kind="std")
                    put(f"{set_name}fit {name}", fit.v, fit.v_err, fit.n, "peak", "receivers", f_dom)
                    if not set_name:
                        per_height[name] = _per_height(d, ta, lo_d, hi_d)
                        picks[name] = (d, ta, fit)
                else:
                    put(f"fit-onset {name}", fit.v, fit.v_err, fit.n, "onset", "receivers", f_dom)
            if set_name or (wavelet_frequency and v_est / wavelet_frequency > hi_d - lo_d):
                continue
            # cross-correlation of each receiver with the coherent signal of the slab nearest to L/6
            sd = slab_dist[name]
            ref_slab = int(np.argmin(np.where(sd >= lo_d, sd, np.inf)))
            win = (t <= t_cut)[:, None]
            lag = xcorr_delays(dv[:, idx] * win, field[: len(t), ref_slab] * win[:, 0]) * ts
            fit = linear_fit_speed(dist[idx], lag)
            put(f"fit-xcorr {name}", fit.v, fit.v_err, fit.n, "xcorr", "receivers", f_dom)
    # the coherent signal: slab means of Δv along the same windows
    for name, dist in slab_dist.items():
        idx = np.flatnonzero((dist >= lo_d) & (dist <= hi_d))
        idx = idx[np.argsort(dist[idx])]
        d = dist[idx]
        sig = field[:, idx] * (t_long <= t_cut)[:, None]
        energy = sig**2
        i_pk = np.array([first_peak_samples(energy[:, j], 0.1) for j in range(len(idx))])
        i_on = np.array([onset_samples(energy[:, j], onset_level) for j in range(len(idx))])
        f_dom = float(np.nanmedian(pulse_band(sig, i_on, i_pk, ts)))
        for picker in PICKERS:
            if picker == "xcorr" and wavelet_frequency and v_est / wavelet_frequency > hi_d - lo_d:
                note = (f"coherent fit-xcorr {name}: the wavelet ({v_est / wavelet_frequency * 1e3:.3g} mm) is longer than the "
                        f"receiving window ({(hi_d - lo_d) * 1e3:.3g} mm): no waveform delay; raise the wavelet's frequency "
                        f"above {v_est / (hi_d - lo_d):.3g} Hz")
                warnings.warn(note, stacklevel=2)
                put(f"coherent fit-xcorr {name}", float("nan"), float("nan"), 0, picker, "coherent", f_dom, note=note)
                continue
            if picker == "xcorr":
                ta = xcorr_delays(sig, sig[:, 0]) * ts
            else:
                ta = (i_pk if picker == "peak" else i_on) * ts - t_start
            fit = linear_fit_speed(d, ta)
            put(f"coherent fit-{picker} {name}", fit.v, fit.v_err, fit.n, picker, "coherent", f_dom)
    # space-time FFT of the slab-averaged velocity difference over the whole record
    k_fit = 2.0 * math.pi / (8.0 * d_mean)
    for name, fld in (("+e3", field), ("-e3", field[:, ::-1])):
        spec_ = space_time_spectrum(fld, t_long[1] - t_long[0], lz / nb, "periodic")
        # no acoustic mode below k_fit is slower than half the long-wave speed; modes with fewer than two
        # periods in the record are dropped
        ridge = pick_ridge(spec_, min_rel_amplitude=0.05, min_phase_velocity=0.5 * v_est, min_periods=MIN_PERIODS)
        band = ridge.omega[(ridge.k <= k_fit)] / (2 * math.pi)
        try:
            f = low_k_speed(ridge, k_fit, order=1)
            put(f"fourier {name}", f.v, f.v_err, f.n, "ridge", "coherent", float(np.mean(band)),
                                               band_limits=(band.min(), band.max()))
        except InputError as exc_:
            note = (f"fourier {name}: no low-k fit ({exc_}); raise the sample's length along z (aspect) so that more "
                    f"wave numbers fall below k = {k_fit:.4g} rad/m, or the record's length (periods, now {periods:g})")
            warnings.warn(note, stacklevel=2)
            put(f"fourier {name}", float("nan"), float("nan"), 0, "ridge", "coherent", float("nan"), note=note)
    modes, mode_fit = _mode_speeds(field, t_long, z_slab, zc, lz, v_est, k_fit, t_extra)
    if mode_fit is not None:
        used = [m for m in modes if m["used"]]
        put("fourier-modes", mode_fit.v, mode_fit.v_err, mode_fit.n, "mode-fit", "coherent",
                                         float(np.mean([m["f"] for m in used])),
                                         band_limits=(min(m["f"] for m in used), max(m["f"] for m in used)))
    else:
        note = ("fourier-modes: fewer than 4 low-k modes with >= 2 periods in the record; raise periods (now "
                f"{periods:g}) or the sample's length along z")
        warnings.warn(note, stacklevel=2)
        put("fourier-modes", float("nan"), float("nan"), 0, "mode-fit", "coherent", float("nan"), note=note)
    record = {"speed_estimate": v_est, "speed_estimate_from": v_from, "steps": steps, "tof_steps": tof_steps,
              "duration_s": steps * dt, "lowest_mode_period_s": lz / v_est, "slabs": nb}
    sp = None
    if spectral:
        from .packing_spectral import packing_spectral

        slab_of = np.minimum((np.mod(z0 - box_lo, lz) * nb / lz).astype(int), nb - 1)  # as the deck assigns them
        sp = packing_spectral(dv, t, slab_of, slab_dist, lo_d, hi_d, t_cut, v_est)
    out = RandomWaveResult(speeds, rho, velocity, wall, per_height, modes, record, sp)
    if plot:
        _plot_arrivals(picks, per_height, out_dir / "arrivals.png", wavelet_frequency)
    atomic_write_json(out_dir / "wave.json", {**out.summary(), "per_height": per_height, "walton": w,
                                              "runs": {k: r.to_dict() for k, r in recs.items()}})
    return out


def _mode_speeds(field, t, z, zc, lz, v_est, k_fit, t_free):
    """Per-mode phase velocities of the periodic column: the slab field projected on
    cos(k_m (z − z_bin)), k_m = 2π m / L_z, each fitted in time from ``t_free`` (the end of a
    wavelet's drive); the long-wave limit from the trusted modes with k ≤ ``k_fit``.
    Returns (rows, LowKFit or None)."""
    n_modes = max(8, math.ceil(1.5 * k_fit * lz / (2.0 * math.pi)))  # to 1.5 k_fit: the fit's range and beyond
    k = 2.0 * math.pi * np.arange(1, n_modes + 1) / lz
    free = t >= t_free
    a = mode_amplitudes(field[free], z, k, "cos", zc)
    rows = []
    for m in range(n_modes):
        try:
            fit = fit_mode(t[free], a[:, m], omega_guess=v_est * k[m])
        except InputError:
            continue
        rows.append({"m": m + 1, "k": float(k[m]), "f": fit.frequency, "omega": fit.omega, "omega_err": fit.omega_err,
                     "c": fit.omega / k[m], "c_err": fit.omega_err / k[m], "decay": fit.decay, "periods": fit.periods,
                     "trusted": fit.trusted, "used": bool(fit.trusted and k[m] <= k_fit * (1 + 1e-12))})
    used = [r for r in rows if r["used"]]
    if len(used) < 4:
        return rows, None
    kk = np.array([r["k"] for r in used])
    ww = np.array([r["omega"] for r in used])
    return rows, low_k_speed(Ridge(kk, ww, np.ones_like(kk)), k_fit * (1 + 1e-12), order=1)


def _plot_arrivals(picks: dict, per_height: dict, path: Path, wavelet_frequency) -> None:
    """Arrival time against travel distance for both directions, with per-height mean ± std and
    the linear fit (the thesis' Figs. 5.7 and 5.9)."""
    from ..plotting import plt, save_figure

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, (name, (d, ta, fit)) in zip(axes, picks.items()):
        ax.plot(d * 1e3, ta * 1e6, ".", ms=2, color="grey", alpha=0.6, label="receivers (> 5 contacts, no rattlers)")
        rows = [r for r in per_height[name] if r["n"]]
        mid = np.array([0.5 * (r["d_lo"] + r["d_hi"]) for r in rows])
        ax.errorbar(mid * 1e3, [r["t_mean"] * 1e6 for r in rows], yerr=[r["t_std"] * 1e6 for r in rows], fmt="s",
                    color="tab:blue", capsize=3, label="per-height mean ± std")
        xx = np.linspace(d.min(), d.max(), 2)
        c = np.mean(ta - d / fit.v)
        ax.plot(xx * 1e3, (xx / fit.v + c) * 1e6, "r-", lw=1, label=f"fit: v = {fit.v:.4g} ± {fit.v_err:.2g} m/s")
        ax.set_xlabel("distance from the bin centre [mm]")
        ax.set_title(f"{name} ({'Ricker %.3g kHz' % (wavelet_frequency / 1e3) if wavelet_frequency else 'velocity kick'})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("first kinetic-energy peak [µs]")
    save_figure(fig, path)
