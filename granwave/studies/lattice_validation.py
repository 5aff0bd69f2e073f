"""The lattice validation study (thesis Table 4.12, done right).

For every lattice, all five methods against the analytical long-wavelength
v_P of the same lattice (``LatticeSystem.theory``, the Christoffel speed of
the virtual-displacement stiffness tensor):

=====================  =============================================================
method                 what
=====================  =============================================================
virtual-displacement   √(C_dddd / ρ_bulk) from the stiffness tensor (no simulation)
dispersion             small-k slope of the dynamical matrix's P branch
hooke                  LAMMPS Hooke scene: M = F l / (A Δl), v = √(M/ρ_bulk)
wave                   LAMMPS wave scene: displacement first-peak arrivals, front fit
                       t = d/v + b d^{1/3} + c over the interior layers
wave-ke-1, wave-ke-2   the thesis' kinetic-energy picks: source → top layer (1),
                       layers N/4 → 3N/4 (2) — reported beside, same run
fourier                the same run's velocity field, fixed-free space-time FFT,
                       ridge, ω/k = v + a k² + b k⁴ fitted for k ≤ π/(2h)
=====================  =============================================================

Wall times: the theory rows time their computation; the DEM rows time the
run (deck, LAMMPS, record) plus their own analysis; wave, wave-ke-* and
fourier share one run, whose time each of them carries.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.chunks import read_ave_chunk
from ..lattice import LATTICES
from ..lammps.runners import LibraryRunner
from ..scenes.lattice import LatticeSystem
from ..scenes.lattice_hooke import LatticeHooke
from ..scenes.lattice_wave import LatticeWave
from ..signal.arrival import arrival_times, front_fit_speed, kinetic_energy, two_point_speed
from ..signal.fourier import low_k_speed, pick_ridge, space_time_spectrum
from ..signal.hooke import hooke_modulus
from ..theory.dispersion import dispersion
from ..theory.stiffness import modulus_along, stiffness_tensor

__all__ = ["MethodResult", "SIZES", "validate_lattices", "validate_lattice", "format_table", "WaveAnalysis", "analyse_wave"]

SIZES = {"small": {2: (3, 40), 3: (3, 3, 40)}, "thesis": {2: (3, 200), 3: (4, 4, 200)}}
METHODS = ("virtual-displacement", "dispersion", "hooke", "wave", "wave-ke-1", "wave-ke-2", "fourier")


@dataclass(frozen=True)
class MethodResult:
    """One row: ``v_P`` [m/s] (± ``v_err``, NaN if the method has none), ``M`` = ρ v² [Pa],
    ``rel_error`` = v_P / v_ref − 1 against the analytical ``v_ref``, ``wall_s`` [s]."""

    lattice: str
    method: str
    v_P: float
    M: float
    rel_error: float
    wall_s: float
    v_err: float
    v_ref: float

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class WaveAnalysis:
    """Everything the wave-based methods read from one run: arrays for the plots too.
    ``x`` (nl,) layer positions [m]; ``time`` (nt,) [s]; ``u``, ``v`` (nt, nl) axis
    displacement [m] and velocity [m/s]; ``t_u``, ``t_ke`` (nl,) arrival picks [s]."""

    x: np.ndarray
    time: np.ndarray
    u: np.ndarray
    v: np.ndarray
    t_u: np.ndarray
    t_ke: np.ndarray
    speeds: dict
    ridge: object
    spectrum: object


def analyse_wave(system: LatticeSystem, layers_file, dt: float) -> tuple[WaveAnalysis, dict[str, float]]:
    """Wave and Fourier speeds from a wave run's layer file; returns (analysis,
    per-method analysis time [s])."""
    d = system.dim
    L = read_ave_chunk(layers_file, dt)
    ax = "xyz"[d - 1]
    u, v, t = L[f"c_disp[{d}]"], L[f"v{ax}"], L.time
    nl = system.n_layers
    x = np.arange(nl) * system.layout.h
    timing: dict[str, float] = {}
    t0 = time.perf_counter()
    t_u = arrival_times(u, t)
    interior = slice(2, nl - 3)  # beyond the source, short of the free top's doubling
    front = front_fit_speed(x[interior], t_u[interior], x_source=x[1])
    timing["wave"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    t_ke = arrival_times(kinetic_energy(v, system.geometry.mass), t)
    ke1 = two_point_speed(x[1], t_ke[1], x[-1], t_ke[-1])
    a, b = nl // 4, (3 * nl) // 4
    ke2 = two_point_speed(x[a], t_ke[a], x[b], t_ke[b])
    timing["wave-ke"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    spec = space_time_spectrum(v, t[1] - t[0], system.layout.h, "fixed-free")
    ridge = pick_ridge(spec)
    fourier = low_k_speed(ridge, 0.5 * math.pi / system.layout.h)
    timing["fourier"] = time.perf_counter() - t0
    speeds = {
        "wave": (front.v, front.v_err),
        "wave-ke-1": (ke1, float("nan")),
        "wave-ke-2": (ke2, float("nan")),
        "fourier": (fourier.v, fourier.v_err),
    }
    return WaveAnalysis(x, t, u, v, t_u, t_ke, speeds, ridge, spec), timing


def _row(lattice, method, v, v_err, ref, rho, wall) -> MethodResult:
    return MethodResult(lattice, method, float(v), float(rho * v * v), float(v / ref - 1.0), float(wall), float(v_err), float(ref))


def validate_lattice(system: LatticeSystem, workdir: Path, runner=None, plots_dir: Path | None = None) -> list[MethodResult]:
    """All methods for one lattice sample; runs go under ``workdir``."""
    runner = runner or LibraryRunner(progress=True)
    name = system.lattice
    th = system.theory
    ref, rho = th.v_P, th.rho_bulk
    rows = []
    t0 = time.perf_counter()
    C = stiffness_tensor(system.geometry, system.state)
    M_vd = modulus_along(C, np.eye(system.dim)[-1])
    rows.append(_row(name, "virtual-displacement", math.sqrt(M_vd / rho), float("nan"), ref, rho, time.perf_counter() - t0))
    t0 = time.perf_counter()
    disp = dispersion(system.geometry, system.state, n_layers=system.n_layers)
    rows.append(_row(name, "dispersion", disp.v_P, float("nan"), ref, rho, time.perf_counter() - t0))

    hooke = LatticeHooke(system)
    deck = hooke.deck(f"hooke_{name}")
    t0 = time.perf_counter()
    rec = runner.run(deck, workdir / f"hooke_{name}")
    h = hooke_modulus(rec.outputs["result"], deck.meta)
    if not h.relaxed:
        raise InputError(f"the {name} Hooke run did not come to rest within {deck.meta['steps_limit']} steps")
    rows.append(_row(name, "hooke", h.v_P(rho), float("nan"), ref, rho, time.perf_counter() - t0))

    wave = LatticeWave(system, probes=False)
    wdeck = wave.deck(f"wave_{name}")
    t0 = time.perf_counter()
    wrec = runner.run(wdeck, workdir / f"wave_{name}")
    run_wall = time.perf_counter() - t0
    wa, timing = analyse_wave(system, wrec.outputs["layers"], wdeck.timestep)
    for method in ("wave", "wave-ke-1", "wave-ke-2", "fourier"):
        v, err = wa.speeds[method]
        extra = timing["wave-ke"] if method.startswith("wave-ke") else timing[method]
        rows.append(_row(name, method, v, err, ref, rho, run_wall + extra))
    if plots_dir is not None:
        from .lattice_plots import plot_wave_analysis

        plot_wave_analysis(system, wa, disp, Path(plots_dir))
    return rows


def validate_lattices(
    size: str = "small", workdir: str | Path = "runs/validate", runner=None, plots_dir: str | Path | None = None,
    lattices: tuple[str, ...] | None = None,
) -> list[MethodResult]:
    """Run the study for ``lattices`` (default all) at ``size`` ('small' or 'thesis')."""
    if size not in SIZES:
        raise InputError(f"unknown size {size!r}; valid choices: {', '.join(SIZES)}")
    names = tuple(LATTICES) if lattices is None else lattices
    for n in names:
        if n not in LATTICES:
            raise InputError(f"unknown lattice {n!r}; valid choices: {', '.join(LATTICES)}")
    workdir = Path(workdir)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    rows: list[MethodResult] = []
    for n in names:
        system = LatticeSystem(n, SIZES[size][LATTICES[n].dim])
        rows += validate_lattice(system, workdir / f"{size}_{stamp}", runner, None if plots_dir is None else Path(plots_dir))
    return rows


def format_table(rows: list[MethodResult]) -> str:
    """The study's table: lattice, method, v_P, M, relative error, wall time."""
    head = f"{'lattice':>10} {'method':>21} {'v_P [m/s]':>14} {'M [Pa]':>13} {'rel_error':>11} {'wall_s':>8}"
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r.lattice:>10} {r.method:>21} {r.v_P:14.7g} {r.M:13.6g} {r.rel_error:+11.2e} {r.wall_s:8.3f}")
    return "\n".join(lines)
