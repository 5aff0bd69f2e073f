"""Wave speed of a prepared random packing: time of flight and space-time FFT.

The signal is excited − reference (see :mod:`granwave.scenes.random_wave`):
the axial velocity difference Δv of every particle. Receivers: particles
with more than five contacts (the thesis' choice) that are not rattlers.
Distances are measured along z from the kicked bin's centre (or from its
boundary) in each direction, +e3 above and −e3 below, through the periodic
box. Speeds:

- ``source``: d / t for each receiver at distances L/6 … 5L/12 from the bin
  (the thesis' heights 0.5–2/6 and 4–5.5/6 of the sample), mean ± std — the
  thesis' method, from the bin centre and from its boundary;
- ``fit``: least squares of t against d over the same receivers, ± standard error;
- ``fourier``: Δv binned along z into slabs of half a mean diameter, periodic
  space-time FFT, ridge, ω/k = v + a k² fitted for k ≤ k_fit.

Arrival: onset-then-first-peak of ½ m Δv² (:func:`granwave.signal.arrival.first_peak_samples`).
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._atomic import atomic_write_json
from ..errors import InputError, ReadError
from ..io.dump import read_dump
from ..lammps.runners import BinaryRunner
from ..scenes.packing import walton_moduli
from ..scenes.random_wave import RUNS, RandomWaveSpec
from ..signal.arrival import first_peak_samples, linear_fit_speed
from ..signal.fourier import low_k_speed, pick_ridge, space_time_spectrum
from ..signal.network import network_stats
from .packing import load_spec, read_contact_frames

__all__ = ["RandomWaveResult", "wave_packing", "RESOLUTION_DIGITS"]

RESOLUTION_DIGITS = 1e3
"""The kicked bin must move by at least this many times the position round-off (measured:
1e-8 m/s, ~3e3 ×, gives the same speeds as 1e-4 m/s; 3.16e-11 m/s, ~10 ×, does not)."""


@dataclass(frozen=True)
class RandomWaveResult:
    """``speeds``: method → {"v_P", "spread" (std or standard error), "n"} in m/s
    (methods prefixed ``force-chains`` use the force-chain receivers);
    ``M``: method → ρ_bulk v² [Pa]; ``rho_bulk``; ``velocity`` of the kick; ``wall_s``;
    ``per_height``: direction → rows {d_lo, d_hi [m], n, t_mean, t_std [s], v_mean, v_std [m/s]}
    (the thesis' Tables A.4–A.9)."""

    speeds: dict
    M: dict
    rho_bulk: float
    velocity: float
    wall_s: float
    per_height: dict

    def summary(self) -> dict:
        return {"v_P": {k: v["v_P"] for k, v in self.speeds.items()}, "spread": {k: v["spread"] for k, v in self.speeds.items()},
                "n": {k: v["n"] for k, v in self.speeds.items()}, "M": self.M, "rho_bulk": self.rho_bulk,
                "velocity": self.velocity, "wall_s": self.wall_s}


def _initial(path: Path) -> tuple[dict[str, np.ndarray], float]:
    """Columns of a one-frame custom dump, sorted by id, and the box's lower z bound [m]."""
    lines = Path(path).read_text().splitlines()
    k = next(k for k, ln in enumerate(lines) if ln.startswith("ITEM: BOX BOUNDS"))
    z_lo = float(lines[k + 3].split()[0])
    i = next(k for k, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS"))
    cols = lines[i].split()[2:]
    a = np.loadtxt(lines[i + 1 :], ndmin=2)
    order = np.argsort(a[:, 0])
    return {c: a[order, j] for j, c in enumerate(cols)}, z_lo


def _force_chain_mask(forces_dump: Path, n: int) -> np.ndarray:
    """(n,) bool: particles whose mean contact force exceeds the mean over particles with contacts."""
    lines = Path(forces_dump).read_text().splitlines()
    i = next(k for k, ln in enumerate(lines) if ln.startswith("ITEM: ENTRIES"))
    a = np.loadtxt(lines[i + 1 :], ndmin=2)
    ids = a[:, :2].astype(np.int64) - 1
    f = np.abs(a[:, 2])
    total = np.bincount(ids[:, 0], weights=f, minlength=n) + np.bincount(ids[:, 1], weights=f, minlength=n)
    count = np.bincount(ids[:, 0], minlength=n) + np.bincount(ids[:, 1], minlength=n)
    mean = np.divide(total, count, out=np.zeros(n), where=count > 0)
    return mean > mean[count > 0].mean()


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


def wave_packing(pack_dir: str | Path, out_dir: str | Path, velocity: float = 1e-6, runner=None,
                 duration_factor: float = 1.3, wavelet_frequency: float | None = None,
                 check_resolution: bool = True, plot: bool = True) -> RandomWaveResult:
    """Run and analyse the linear-response wave of the packing in ``pack_dir``; with
    ``wavelet_frequency`` [Hz] the bin is driven by a Ricker wavelet whose peak force gives
    the bin particles a velocity of the order of ``velocity``. A kick too small for the
    position round-off is refused unless ``check_resolution`` is False (for demonstrations)."""
    pack_dir, out_dir = Path(pack_dir), Path(out_dir)
    ps, rec = load_spec(pack_dir)
    res = rec["result"]
    lx, ly, lz = res["box"]
    rho = res["volume_fraction"] * ps.density
    w = walton_moduli(res["Z_mech"], res["volume_fraction"], res["pressure"], ps.material.shear_modulus, ps.material.poisson_ratio)
    v_slow = 0.6 * math.sqrt(w["M_rough"] / rho)  # Walton overpredicts: 0.6 of it bounds the real speed from below
    dt = ps.timestep
    # the displacement scale of the kicked bin, v0 t_c / 2, against the round-off of absolute positions
    t_c = math.pi * math.sqrt(ps.density * 4.0 / 3.0 * math.pi * ps.mean_cube / ps._hertz_at(ps.contact_force(), ps.mean_radius)[1])
    resolution = 2.2e-16 * max(res["box"]) * RESOLUTION_DIGITS
    if check_resolution and velocity * t_c / 2.0 < resolution:
        raise InputError(
            f"velocity {velocity!r} m/s moves the kicked particles by about {velocity * t_c / 2:.3g} m, below "
            f"{resolution:.3g} m ({RESOLUTION_DIGITS:g} x the round-off of positions in this box): the wave would drown in "
            f"round-off (the thesis' 3.16e-11 m/s does, measured: validation/random/linear_regime.md); use at least "
            f"{2.0 * resolution / t_c:.3g} m/s — the response is linear up to 1e-4 m/s"
        )
    t_extra = 3.0 / wavelet_frequency if wavelet_frequency else 0.0
    steps = math.ceil((duration_factor * 0.5 * lz / v_slow + t_extra) / dt)
    stride = 5
    d_mean = 2.0 * ps.mean_radius
    amp = None
    if wavelet_frequency:
        m_mean = ps.density * 4.0 / 3.0 * math.pi * ps.mean_cube
        amp = 2.0 * math.pi * wavelet_frequency * m_mean * velocity
    spec = RandomWaveSpec("packing.restart", velocity, 0.5 * lz, ps.r_max, steps, stride, dt, 0.2 * ps.r_min,
                          *ps.material.gran_coefficients(), ps.friction,
                          wavelet_frequency, amp)
    runner = runner or BinaryRunner()  # fresh processes: see LibraryRunner and read_restart
    restart = {"packing.restart": (pack_dir / "packing.restart").read_bytes()}
    t0 = time.perf_counter()
    recs = {run: runner.run(spec.deck(run), out_dir / run, inputs=restart) for run in RUNS}
    wall = time.perf_counter() - t0
    ref = read_dump(recs["reference"].outputs["velocity"], ["vz"], dt)
    exc = read_dump(recs["excited"].outputs["velocity"], ["vz"], dt)
    if not np.array_equal(ref.ids, exc.ids) or ref.steps.shape != exc.steps.shape:
        raise ReadError("the reference and excited runs do not hold the same particles and frames")
    record_initial = recs["reference"].outputs["initial"]
    dv = exc["vz"] - ref["vz"]  # (nf, n)
    t = exc.time
    init, box_lo = _initial(record_initial)
    z0, cn, rad = init["z"], init["c_cn"], init["radius"]
    pairs = read_contact_frames(pack_dir / "contacts.dump")[-1][1]
    rattler = network_stats(ps.n, pairs).rattler
    mass = ps.density * 4.0 / 3.0 * math.pi * rad**3
    ke = 0.5 * mass[None, :] * dv**2
    zc = spec.bin_center
    up = np.mod(z0 - (box_lo + zc), lz)  # distance above the bin centre through the period
    down = np.mod((box_lo + zc) - z0, lz)
    fc = _force_chain_mask(recs["reference"].outputs["forces"], ps.n) & ~rattler
    sets = {"": (cn > 5) & ~rattler, "force-chains ": fc}
    lo_d, hi_d = lz / 6.0, 5.0 * lz / 12.0
    # time origin of the source's first kinetic-energy peak: the kick at t = 0; the Ricker force centred at
    # t0 = 1.5/f drives a velocity ∝ (t - t0) exp(-(π f (t - t0))²), whose first peak is at t0 - 1/(√2 π f)
    t_start = (1.5 - 1.0 / (math.sqrt(2.0) * math.pi)) / wavelet_frequency if wavelet_frequency else 0.0
    speeds: dict[str, dict] = {}
    per_height: dict[str, list] = {}
    picks: dict[str, tuple] = {}
    for set_name, receivers in sets.items():
        for name, dist in (("+e3", up), ("-e3", down)):
            sel = receivers & (dist >= lo_d) & (dist <= hi_d)
            idx = np.flatnonzero(sel)
            if len(idx) < 3:
                raise ReadError(f"only {len(idx)} {set_name or 'contact '}receivers in the {name} window: the sample is "
                                "too small or rattler-dominated")
            ta = np.array([first_peak_samples(ke[:, i], 0.1) for i in idx]) * (t[1] - t[0]) - t_start
            ok = np.isfinite(ta) & (ta > 0)
            d, ta = dist[idx][ok], ta[ok]
            for ref_name, dd in (("centre", d), ("boundary", d - spec.bin_half)):
                v = dd / ta
                speeds[f"{set_name}source-{ref_name} {name}"] = {"v_P": float(np.mean(v)), "spread": float(np.std(v)), "n": int(len(v))}
            fit = linear_fit_speed(d, ta)
            speeds[f"{set_name}fit {name}"] = {"v_P": float(fit.v), "spread": float(fit.v_err), "n": int(fit.n)}
            if not set_name:
                per_height[name] = _per_height(d, ta, lo_d, hi_d)
                picks[name] = (d, ta, fit)
    # space-time FFT of the slab-averaged velocity difference
    nb = max(16, int(round(lz / (0.5 * d_mean))))
    slab = np.minimum((np.mod(z0 - box_lo, lz) / lz * nb).astype(int), nb - 1)
    counts = np.bincount(slab, minlength=nb)
    if np.any(counts == 0):
        raise ReadError(f"some of the {nb} slabs hold no particle; the sample is too thin for the FFT")
    field = np.stack([np.bincount(slab, weights=dv[f], minlength=nb) / counts for f in range(dv.shape[0])])
    k_fit = 2.0 * math.pi / (8.0 * d_mean)
    for name, fld in (("+e3", field), ("-e3", field[:, ::-1])):
        spec_ = space_time_spectrum(fld, t[1] - t[0], lz / nb, "periodic")
        ridge = pick_ridge(spec_, min_rel_amplitude=0.05)
        try:
            f = low_k_speed(ridge, k_fit, order=1)
            speeds[f"fourier {name}"] = {"v_P": f.v, "spread": f.v_err, "n": f.n}
        except InputError as exc_:
            note = f"fourier {name}: too few ridge points for a low-k fit ({exc_}); the sample is too short along z"
            warnings.warn(note, stacklevel=2)
            speeds[f"fourier {name}"] = {"v_P": float("nan"), "spread": float("nan"), "n": 0, "note": note}
    M = {k: rho * v["v_P"] ** 2 for k, v in speeds.items()}
    out = RandomWaveResult(speeds, M, rho, velocity, wall, per_height)
    if plot:
        _plot_arrivals(picks, per_height, out_dir / "arrivals.png", wavelet_frequency)
    atomic_write_json(out_dir / "wave.json", {**out.summary(), "per_height": per_height, "walton": w, "steps": steps,
                                              "runs": {k: r.to_dict() for k, r in recs.items()}})
    return out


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
