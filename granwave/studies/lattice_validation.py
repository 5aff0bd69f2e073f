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
probe                  LAMMPS strain probe of the fully periodic lattice (the random
                       packing's probe, :mod:`granwave.scenes.lattice_probe`):
                       v = √(C33/ρ_bulk) (3D lattices)
probe-shear            the same probe's C44 (yz shear), an S row: v = √(C44/ρ_bulk)
                       against √(C44/ρ_bulk) of the exact static response
                       (:func:`granwave.theory.static.static_moduli`); lattices
                       without shear stiffness (frictionless sc) have no such row
wave                   LAMMPS wave scene: displacement first-peak arrivals, front fit
                       t = d/v + b d^{1/3} + c over the interior layers
wave-ke-1, wave-ke-2   the thesis' kinetic-energy picks: source → top layer (1),
                       layers N/4 → 3N/4 (2) — reported beside, same run
fourier                the same run's velocity field, fixed-free space-time FFT,
                       ridge, ω/k = v + a k² + b k⁴ fitted for k ≤ π/(2h)
=====================  =============================================================

Samples: the five thesis lattices (linear springs, r = 1 mm, ρ = 2000 kg/m³,
k = 1e5 N/m) and the confined Hertz–Mindlin FCC glass lattice of the random
packing's grains (r = 0.45 mm, ρ = 2500 kg/m³, E = 59 GPa, ν = 0.2, 2 bar),
with friction μ = 0.3 (``fcc-hertz``, k_t = 8G*a) and frictionless
(``fcc-hertz-frictionless``, k_t = 0).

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

from ..contact import HertzMindlin
from ..errors import InputError
from ..io.chunks import read_ave_chunk
from ..lattice import LATTICES
from ..lammps.runners import LibraryRunner
from ..scenes.lattice import LatticeSystem
from ..scenes.lattice_hooke import LatticeHooke
from ..scenes.lattice_probe import LatticeProbe
from ..scenes.lattice_wave import LatticeWave
from ..signal.arrival import arrival_times, front_fit_speed, kinetic_energy, two_point_speed
from ..signal.fourier import low_k_speed, pick_ridge, space_time_spectrum
from ..signal.hooke import hooke_modulus
from ..theory.dispersion import dispersion
from ..theory.static import static_moduli
from ..theory.stiffness import modulus_along, stiffness_tensor

__all__ = ["MethodResult", "SIZES", "SAMPLES", "sample_system", "validate_lattices", "validate_lattice", "format_table",
           "WaveAnalysis", "analyse_wave"]

SIZES = {"small": {2: (3, 40), 3: (3, 3, 40)}, "thesis": {2: (3, 200), 3: (4, 4, 200)}}
METHODS = ("virtual-displacement", "dispersion", "hooke", "probe", "probe-shear", "wave", "wave-ke-1", "wave-ke-2", "fourier")
HERTZ_GLASS = {"radius": 4.5e-4, "density": 2500.0, "contact": HertzMindlin(59e9, 0.2), "pressure": 2e5}
"""The random packing's grains as an FCC lattice: r = 0.45 mm glass, E = 59 GPa, ν = 0.2, at 2 bar."""
SAMPLES = tuple(LATTICES) + ("fcc-hertz", "fcc-hertz-frictionless")
"""Validation samples: the five spring lattices (thesis parameters) and the Hertz–Mindlin FCC glass
lattice with friction 0.3 and frictionless."""
HERTZ_VELOCITY = 1e-3
"""Kick of the Hertz lattice's wave [m/s]: a wave strain ~1e-6, 0.5 % of the static contact strain."""
PROBE_CASES = ("z+", "z-", "yz+", "yz-")


def sample_system(name: str, shape: tuple[int, ...]) -> LatticeSystem:
    """The :class:`LatticeSystem` of validation sample ``name`` (one of :data:`SAMPLES`)."""
    if name == "fcc-hertz":
        return LatticeSystem("fcc", shape, friction=0.3, **HERTZ_GLASS)
    if name == "fcc-hertz-frictionless":
        return LatticeSystem("fcc", shape, friction=0.0, **HERTZ_GLASS)
    if name not in LATTICES:
        raise InputError(f"unknown validation sample {name!r}; valid choices: {', '.join(SAMPLES)}")
    return LatticeSystem(name, shape)


@dataclass(frozen=True)
class MethodResult:
    """One row: the measured speed ``v`` [m/s] (± ``v_err``, NaN if the method has none) of
    ``polarization`` "P" or "S", ``M`` = ρ v² [Pa] (C44 for an S row), ``rel_error`` =
    v / v_ref − 1 against the analytical ``v_ref``, ``wall_s`` [s]."""

    lattice: str
    method: str
    v: float
    M: float
    rel_error: float
    wall_s: float
    v_err: float
    v_ref: float
    polarization: str = "P"

    def to_dict(self) -> dict:
        """The row as JSON-ready data; P rows also carry the speed as ``v_P``."""
        d = asdict(self)
        if self.polarization == "P":
            d["v_P"] = self.v
        return d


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


def _row(lattice, method, v, v_err, ref, rho, wall, polarization="P") -> MethodResult:
    return MethodResult(lattice, method, float(v), float(rho * v * v), float(v / ref - 1.0), float(wall), float(v_err),
                        float(ref), polarization)


def probe_rows(system: LatticeSystem, label: str, workdir: Path, runner) -> list[MethodResult]:
    """The strain probe's C33 (a P row against the theory's v_P) and C44 (an S row against the
    exact static response) of the periodic ``system``; none for 2D lattices."""
    from .probe import run_cases

    if system.dim != 3:
        return []
    th = system.theory
    rho = th.rho_bulk
    probe = LatticeProbe(system)
    t0 = time.perf_counter()
    rows, _, _ = run_cases({c: probe.deck(c, f"probe_{label}_{c.replace('+', 'p').replace('-', 'm')}") for c in PROBE_CASES},
                           workdir, runner, workers=1)
    P = {c: np.array(r["relaxed"]["p"]) for c, r in rows.items()}
    e = probe.strain
    C33 = (P["z+"][2] - P["z-"][2]) / (2 * e)  # '+' compresses: the pressure rises
    C44 = -(P["yz+"][5] - P["yz-"][5]) / (2 * e)  # pressure is minus the tension-positive stress
    wall = time.perf_counter() - t0
    out = [_row(label, "probe", math.sqrt(C33 / rho), float("nan"), th.v_P, rho, wall)]
    C44_ref = static_moduli(system.geometry, system.state)[3, 3]
    if C44_ref > 1e-9 * th.M:
        out.append(_row(label, "probe-shear", math.sqrt(max(C44, 0.0) / rho), float("nan"), math.sqrt(C44_ref / rho), rho, wall, "S"))
    return out


def validate_lattice(system: LatticeSystem, workdir: Path, runner=None, plots_dir: Path | None = None,
                     label: str | None = None) -> list[MethodResult]:
    """All methods for one lattice sample; runs go under ``workdir``; ``label`` names the rows
    (default the lattice's name)."""
    runner = runner or LibraryRunner(progress=True)
    name = label or system.lattice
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
    rows += probe_rows(system, name, workdir, runner)

    velocity = HERTZ_VELOCITY if isinstance(system.contact, HertzMindlin) else None
    wave = LatticeWave(system, probes=False, **({"velocity": velocity} if velocity else {}))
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

        plot_wave_analysis(system, wa, disp, Path(plots_dir), name)
    return rows


def validate_lattices(
    size: str = "small", workdir: str | Path = "runs/validate", runner=None, plots_dir: str | Path | None = None,
    lattices: tuple[str, ...] | None = None,
) -> list[MethodResult]:
    """Run the study for the samples ``lattices`` (default all of :data:`SAMPLES`) at ``size``
    ('small' or 'thesis')."""
    if size not in SIZES:
        raise InputError(f"unknown size {size!r}; valid choices: {', '.join(SIZES)}")
    names = SAMPLES if lattices is None else lattices
    for n in names:
        if n not in SAMPLES:
            raise InputError(f"unknown lattice {n!r}; valid choices: {', '.join(SAMPLES)}")
    workdir = Path(workdir)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    rows: list[MethodResult] = []
    for n in names:
        dim = LATTICES[n.split("-")[0]].dim
        system = sample_system(n, SIZES[size][dim])
        rows += validate_lattice(system, workdir / f"{size}_{stamp}", runner, None if plots_dir is None else Path(plots_dir), n)
    return rows


def format_table(rows: list[MethodResult]) -> str:
    """The study's table: sample, method, polarization, v, its reference, M, relative error, wall time."""
    head = (f"{'lattice':>22} {'method':>21} {'pol':>3} {'v [m/s]':>14} {'v_ref [m/s]':>14} {'M [Pa]':>13} "
            f"{'rel_error':>11} {'wall_s':>8}")
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r.lattice:>22} {r.method:>21} {r.polarization:>3} {r.v:14.7g} {r.v_ref:14.7g} {r.M:13.6g} "
                     f"{r.rel_error:+11.2e} {r.wall_s:8.3f}")
    return "\n".join(lines)
