"""Strain probe of a prepared packing: the stiffness matrix, M11, M22, M33 and G with v = √(M/ρ_bulk).

The 13 cases are independent LAMMPS processes; they run concurrently, as
many at a time as this process may use cores (each case one rank, or
``cores // ranks`` MPI jobs). A case whose run directory already holds a
finished run at the same strain is read back instead of run again, so an
interrupted probe continues where it stopped: finished cases keep their
``record.json``, the interrupted one lies in its ``failed/`` folder, and
``probe.json`` is written only once every case is in.
"""

from __future__ import annotations

import json
import math
import re
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..defaults import PROBE_STRAIN
from ..results import Speed
from .._atomic import atomic_write_json
from ..errors import InputError, ReadError, RunError
from ..lammps.runners import BinaryRunner, available_cores
from ..scenes.probe import ProbeSpec
from ..scenes.strain import result_line
from ..signal.probe import VOIGT_CASES, stiffness_column, stiffness_from_cases
from .packing import check_restart_engine, load_spec

__all__ = ["ProbeResult", "probe_packing", "probe_decks", "run_cases", "parse_results", "available_cores"]

_LINE = re.compile(result_line())


@dataclass(frozen=True)
class ProbeResult:
    """Moduli [Pa] and speeds [m/s] from a strain probe.

    ``C_voigt`` (6, 6): relaxed stiffness matrix (Voigt 11 22 33 23 13 12, engineering
    shears); ``C_affine`` (6, 6): the same right after the affine ramp, before relaxation;
    ``M`` (3,) = C11, C22, C33; ``G`` (3,) for the xy, xz, yz planes (C66, C55, C44);
    ``v_P`` = √(mean M / ρ_bulk); ``v_S`` = √(mean G / ρ_bulk); ``anisotropy`` =
    std(M)/mean(M) (0 for an isotropic sample); ``rho_bulk`` [kg/m³];
    ``strain``; ``steps`` per case; ``wall_s``; ``concurrency`` cases run at a time.
    """

    C_voigt: np.ndarray
    C_affine: np.ndarray
    M: tuple[float, float, float]
    G: tuple[float, float, float]
    v_P: float
    v_S: float
    anisotropy: float
    rho_bulk: float
    strain: float
    steps: dict
    wall_s: float
    concurrency: int

    @property
    def speeds(self) -> dict[str, Speed]:
        """The probe's quasi-static speeds along z [m/s] as :class:`granwave.results.Speed`: ``probe``
        √(C33/ρ), ``probe-mean`` √(mean M/ρ), ``probe-affine`` √(C33 affine/ρ) (an upper bound: no
        relaxation), ``probe-shear`` √(C55/ρ) (S along z polarized along x, the S wave's kick)."""
        rho, C, A = self.rho_bulk, self.C_voigt, self.C_affine
        how = f"strain probe, central differences at {self.strain:g}"
        return {
            "probe": Speed("probe", math.sqrt(C[2, 2] / rho), wall_s=self.wall_s, how=how + ", relaxed C33"),
            "probe-mean": Speed("probe-mean", math.sqrt(np.mean(self.M) / rho), wall_s=self.wall_s, how=how + ", mean of C11 C22 C33"),
            "probe-affine": Speed("probe-affine", math.sqrt(A[2, 2] / rho), wall_s=self.wall_s, how=how + ", affine C33"),
            "probe-shear": Speed("probe-shear", math.sqrt(C[4, 4] / rho), polarization="S", wall_s=self.wall_s,
                                 how=how + ", relaxed C55"),
        }

    def summary(self) -> dict:
        return {
            "rows": [v.row(self.rho_bulk) for v in self.speeds.values()],
            "M11": self.M[0], "M22": self.M[1], "M33": self.M[2], "G": float(np.mean(self.G)),
            "G_planes": list(self.G), "v_P": self.v_P, "v_S": self.v_S, "anisotropy": self.anisotropy,
            "C_voigt": self.C_voigt.tolist(), "C_affine": self.C_affine.tolist(),
            "rho_bulk": self.rho_bulk, "strain": self.strain, "wall_s": self.wall_s, "concurrency": self.concurrency,
        }


def _stiffness(pressures: dict, strain: float, columns: tuple[str, ...]) -> np.ndarray:
    """C (6, 6) [Pa] with the measured ``columns`` and NaN in the others."""
    if tuple(columns) == VOIGT_CASES:
        return stiffness_from_cases(pressures, strain)
    C = np.full((6, 6), np.nan)
    for c in columns:
        C[:, VOIGT_CASES.index(c)] = stiffness_column(pressures, c, strain)
    return C


def parse_results(path: Path) -> dict[str, dict]:
    """``{case: {stage: {"step", "ke", "p" (6,) xx yy zz xy xz yz [Pa]}}}`` from a result file."""
    rows: dict[str, dict] = {}
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        m = _LINE.match(line.strip())
        if m:
            g = m.groups()
            rows.setdefault(g[0], {})[g[1]] = {"step": int(g[2]), "ke": float(g[3]), "p": [float(x) for x in g[4:]]}
    return rows


def _finished(run_dir: Path, strain: float) -> tuple[dict, dict] | None:
    """(parsed results, run record) of a finished case at ``strain`` in ``run_dir``, else None."""
    rec = run_dir / "record.json"
    if not rec.exists():
        return None
    record = json.loads(rec.read_text(encoding="utf-8"))
    meta = record.get("meta", {})
    if meta.get("strain") != strain:
        raise InputError(f"{run_dir} holds a probe case at strain {meta.get('strain')!r}, not {strain!r}: "
                         "choose another --out directory")
    return parse_results(run_dir / "probe_result.txt"), record["run"]


def run_cases(decks: dict, out_dir: Path, runner, inputs: dict | None = None, strain: float | None = None,
              workers: int | None = None) -> tuple[dict, dict, int]:
    """Run the case decks ``{case: Deck}`` concurrently into ``out_dir/<deck name>``; cases already
    finished there at ``strain`` are read back. Returns (parsed results, run records, workers)."""
    ranks = getattr(runner, "ranks", 1)
    workers = workers or max(1, min(len(decks), available_cores() // max(ranks, 1)))
    rows: dict[str, dict] = {}
    records: dict[str, dict] = {}
    todo = {}
    for case, deck in decks.items():
        done = _finished(out_dir / deck.name, strain) if strain is not None else None
        if done and case in done[0]:
            rows.update(done[0])
            records[case] = done[1]
        else:
            todo[case] = deck
    if len(todo) < len(decks):
        print(f"probe: reusing {len(decks) - len(todo)} finished cases in {out_dir}", file=sys.stderr)

    def one(item):
        case, deck = item
        return case, runner.run(deck, out_dir / deck.name, inputs=inputs)

    with ThreadPoolExecutor(max_workers=workers) as pool:
        for case, rec in pool.map(one, todo.items()):
            rows.update(parse_results(rec.outputs["result"]))
            records[case] = rec.to_dict()
    return rows, records, workers


def probe_decks(pack_dir: Path, strain: float, engine, columns: tuple[str, ...] = VOIGT_CASES) -> tuple[ProbeSpec, dict, dict]:
    """(the probe's spec, its case decks {case: Deck} for ``engine``'s dialect, their input files) for
    the packing in ``pack_dir``: the reference and a ± ``strain`` case per Voigt column in ``columns``.
    Checked here: the columns, the packing's restart and the engine that may read it."""
    for c in columns:
        if c not in VOIGT_CASES:
            raise InputError(f"columns: unknown Voigt column {c!r}; valid: {', '.join(VOIGT_CASES)}")
    pack_dir = Path(pack_dir)
    ps, rec = load_spec(pack_dir)
    if not (pack_dir / "packing.restart").exists():
        raise InputError(f"{pack_dir} holds no packing.restart: prepare a packing there first (granwave pack --out DIR)")
    min_steps = max(2000, math.ceil(20 * ps.sound_time / ps.timestep))
    # rotations damped on the same time scale as translations: I/γ_rot = m/γ
    rot = ps.viscous_gamma * 0.4 * ps.mean_radius**2
    probe = ProbeSpec("packing.restart", strain, ps.ke_threshold, ps.viscous_gamma, ps.timestep, skin=0.2 * ps.r_min,
                      rot_damping=rot, min_steps=min_steps, damping_time=ps.mass_mean / ps.viscous_gamma)
    check_restart_engine(rec, engine, pack_dir)
    cases = ("ref",) + tuple(f"{c}{sign}" for c in columns for sign in "+-")
    return probe, {c: probe.deck(c, engine.dialect) for c in cases}, {"packing.restart": (pack_dir / "packing.restart").read_bytes()}


def probe_packing(pack_dir: str | Path, out_dir: str | Path, strain: float = PROBE_STRAIN, runner=None,
                  workers: int | None = None, columns: tuple[str, ...] = VOIGT_CASES) -> ProbeResult:
    """Probe the packing prepared in ``pack_dir``; the runs go into ``out_dir``. ``columns``: the
    Voigt columns to measure (default all six, 13 cases); a study that needs only C33 and C55 (v_P and
    v_S along z) runs ("z", "xz"), 5 cases, and the other columns are NaN."""
    pack_dir, out_dir = Path(pack_dir), Path(out_dir)
    runner = runner or BinaryRunner()  # fresh processes: see LibraryRunner and read_restart
    probe, decks, restart = probe_decks(pack_dir, strain, runner.engine, columns)
    rec = load_spec(pack_dir)[1]
    spec, res = rec["spec"], rec["result"]
    cases = tuple(decks)
    t0 = time.perf_counter()
    rows, records, workers = run_cases(decks, out_dir, runner, restart, strain, workers)
    wall = time.perf_counter() - t0
    missing = [c for c in cases if "relaxed" not in rows.get(c, {})]
    if missing:
        raise ReadError(f"probe cases {missing} wrote no result")
    for c, r in rows.items():
        last = r["relaxed"]
        if last["step"] >= probe.max_steps and last["ke"] > probe.ke_tol:
            raise RunError(f"probe case {c} did not relax within {probe.max_steps} steps (E_kin {last['ke']:.3g} J)")
    C, Ca = (_stiffness({c: np.array(r[stage]["p"]) for c, r in rows.items() if c != "ref"}, strain, columns)
             for stage in ("relaxed", "affine"))
    M = (float(C[0, 0]), float(C[1, 1]), float(C[2, 2]))
    G = (float(C[5, 5]), float(C[4, 4]), float(C[3, 3]))
    rho = res["volume_fraction"] * spec["density"]
    out = ProbeResult(C, Ca, M, G, math.sqrt(np.mean(M) / rho), math.sqrt(max(np.mean(G), 0.0) / rho),
                      float(np.std(M) / np.mean(M)), rho, strain, {c: r["relaxed"]["step"] for c, r in rows.items()}, wall,
                      workers)
    atomic_write_json(out_dir / "probe.json", {"result": out.summary(), "cases": rows, "runs": records})
    return out
