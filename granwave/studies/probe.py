"""Strain probe of a prepared packing: M11, M22, M33 and G with v = √(M/ρ_bulk)."""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._atomic import atomic_write_json
from ..errors import ReadError, RunError
from ..lammps.runners import BinaryRunner
from ..scenes.probe import AXES, CASES, SHEARS, ProbeSpec
from .packing import load_spec

__all__ = ["ProbeResult", "probe_packing"]

_LINE = re.compile(r"^(\S+) step (\d+) ke (\S+) sxx (\S+) syy (\S+) szz (\S+) sxy (\S+) sxz (\S+) syz (\S+)$")


@dataclass(frozen=True)
class ProbeResult:
    """Moduli [Pa] and speeds [m/s] from a strain probe.

    ``M`` (3,) = M11, M22, M33; ``G`` (3,) for the xy, xz, yz planes; ``v_P`` =
    √(mean M / ρ_bulk); ``v_S`` = √(mean G / ρ_bulk); ``isotropy`` = std(M)/mean(M);
    ``rho_bulk`` [kg/m³]; ``strain``; ``steps`` per case; ``wall_s``.
    """

    M: tuple[float, float, float]
    G: tuple[float, float, float]
    v_P: float
    v_S: float
    isotropy: float
    rho_bulk: float
    strain: float
    steps: dict
    wall_s: float

    def summary(self) -> dict:
        return {
            "M11": self.M[0], "M22": self.M[1], "M33": self.M[2], "G": float(np.mean(self.G)),
            "G_planes": list(self.G), "v_P": self.v_P, "v_S": self.v_S, "isotropy": self.isotropy,
            "rho_bulk": self.rho_bulk, "strain": self.strain, "wall_s": self.wall_s,
        }


def _parse(path: Path) -> dict[str, dict]:
    rows = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        m = _LINE.match(line.strip())
        if m:
            v = [float(x) for x in m.groups()[2:]]
            rows[m.group(1)] = {"step": int(m.group(2)), "ke": v[0], "s": dict(zip(("xx", "yy", "zz", "xy", "xz", "yz"), v[1:]))}
    return rows


def probe_packing(pack_dir: str | Path, out_dir: str | Path, strain: float = 1e-5, runner=None) -> ProbeResult:
    """Probe the packing prepared in ``pack_dir``; the run goes into ``out_dir``."""
    pack_dir, out_dir = Path(pack_dir), Path(out_dir)
    ps, rec = load_spec(pack_dir)
    spec, res = rec["spec"], rec["result"]
    min_steps = max(2000, math.ceil(20 * ps.sound_time / ps.timestep))
    probe = ProbeSpec("packing.restart", strain, ps.ke_threshold, ps.viscous_gamma, ps.timestep, skin=0.2 * ps.r_min,
                      min_steps=min_steps)
    runner = runner or BinaryRunner()  # fresh processes: see LibraryRunner and read_restart
    restart = {"packing.restart": (pack_dir / "packing.restart").read_bytes()}
    t0 = time.perf_counter()
    rows, records = {}, {}
    for case in CASES:
        deck = probe.deck(case)
        rec = runner.run(deck, out_dir / deck.name, inputs=restart)
        rows.update(_parse(rec.outputs["result"]))
        records[case] = rec.to_dict()
    wall = time.perf_counter() - t0
    missing = [c for c in CASES if c not in rows]
    if missing:
        raise ReadError(f"probe cases {missing} wrote no result")
    for c, r in rows.items():
        if r["step"] >= probe.max_steps and r["ke"] > probe.ke_tol:
            raise RunError(f"probe case {c} did not relax within {probe.max_steps} steps (E_kin {r['ke']:.3g} J)")
    e = strain
    M = tuple((rows[f"{a}+"]["s"][a * 2] - rows[f"{a}-"]["s"][a * 2]) / (2 * e) for a in AXES)
    G = tuple(-(rows[f"{p}+"]["s"][p] - rows[f"{p}-"]["s"][p]) / (2 * e) for p in SHEARS)
    rho = res["volume_fraction"] * spec["density"]
    out = ProbeResult(M, G, math.sqrt(np.mean(M) / rho), math.sqrt(max(np.mean(G), 0.0) / rho),
                      float(np.std(M) / np.mean(M)), rho, e, {c: r["step"] for c, r in rows.items()}, wall)
    atomic_write_json(out_dir / "probe.json", {"result": out.summary(), "cases": rows, "runs": records})
    return out
