"""Preparing a random packing and reading back what it became.

:func:`prepare_packing` runs a :class:`~granwave.scenes.packing.PackingSpec`,
then reads the monitor file, the contact dumps and the final state into a
:class:`PackingResult` (ψ, p, Z, Z_mech, rattlers, wall time, and their
history over the preparation), writes ``packing.json`` (the spec, the
result, the runner's record) atomically, and plots the history (the thesis'
Fig. 5.2) to ``preparation.png``. The restart and data files it leaves are
what later steps reload. An interrupted preparation resumes from its latest
checkpoint (``prepare_packing(..., resume=True)``, ``granwave pack --resume DIR``).
"""

from __future__ import annotations

import json
import re
import time
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .._atomic import atomic_write_json
from ..io.local import read_contact_frames
from ..errors import EngineError, InputError, ReadError, RunError
from ..lammps.runners import BinaryRunner, LibraryRunner
from ..contact import HertzMindlin
from ..scenes.packing import PackingSpec, for_engine
from ..signal.network import network_stats

__all__ = ["PackingResult", "prepare_packing", "read_packing", "read_contact_frames", "load_spec", "load_spec_file", "THESIS_TABLE_5_5"]

RATTLER_WARNING = 0.2
"""Rattler fraction above which a packing is reported as rattler-dominated."""

THESIS_TABLE_5_5 = {"volume_fraction": (0.622, 0.624), "Z": (5.26, 5.38), "rattler_fraction": (0.05, 0.06)}
"""Thesis Table 5.5 ranges over its three samples (TRUBAL; ψ, Z, rattler fraction)."""


@dataclass(frozen=True)
class PackingResult:
    """Final state of a prepared packing (SI) and its preparation history.

    ``history`` maps step (nf,), psi, pressure [Pa], kinetic [J], Z (contact/atom),
    and, from the contact dumps, Z_mech and rattler_fraction, each (nf,).
    """

    n: int
    pressure: float
    volume_fraction: float
    Z: float
    Z_mech: float
    rattler_fraction: float
    kinetic: float
    box: tuple[float, float, float]
    steps: int
    relaxed: bool
    wall_s: float
    seed: int
    history: dict

    def summary(self) -> dict:
        """The JSON keys of ``granwave pack --json``."""
        return {
            "n": self.n,
            "pressure": self.pressure,
            "volume_fraction": self.volume_fraction,
            "Z": self.Z,
            "Z_mech": self.Z_mech,
            "rattler_fraction": self.rattler_fraction,
            "wall_s": self.wall_s,
            "kinetic": self.kinetic,
            "box": list(self.box),
            "steps": self.steps,
            "relaxed": self.relaxed,
            "seed": self.seed,
        }


def _monitor(path: Path) -> dict[str, np.ndarray]:
    a = np.loadtxt(path, comments="#", ndmin=2)
    return {"step": a[:, 0].astype(np.int64), "psi": a[:, 1], "pressure": a[:, 2], "kinetic": a[:, 3], "Z": a[:, 4]}


def read_packing(run_dir: str | Path, spec: PackingSpec, wall_s: float = float("nan")) -> PackingResult:
    """Analyse a finished preparation run directory."""
    d = Path(run_dir)
    text = (d / "pack_result.txt").read_text(encoding="utf-8") if (d / "pack_result.txt").exists() else ""
    m = re.search(r"stage5 step (\d+) p (\S+) ke (\S+) psi (\S+) Z (\S+) lx (\S+) ly (\S+) lz (\S+)", text)
    if not m:
        raise ReadError(f"{d} holds no finished preparation (pack_result.txt has no final stage line)")
    step, p, ke, psi = int(m.group(1)), float(m.group(2)), float(m.group(3)), float(m.group(4))
    box = (float(m.group(6)), float(m.group(7)), float(m.group(8)))
    hist = _monitor(d / "monitor.txt")
    frames = read_contact_frames(d / "contacts.dump")
    zm, rf = [], []
    by_step = {s: pairs for s, pairs in frames}
    for s in hist["step"]:
        pairs = by_step.get(int(s))
        if pairs is None:
            zm.append(np.nan)
            rf.append(np.nan)
            continue
        st = network_stats(spec.n, pairs)
        zm.append(st.Z_mech)
        rf.append(st.rattler_fraction)
    hist["Z_mech"] = np.array(zm)
    hist["rattler_fraction"] = np.array(rf)
    final = network_stats(spec.n, frames[-1][1])
    if final.rattler_fraction > RATTLER_WARNING:
        warnings.warn(
            f"{final.rattler_fraction:.0%} of the particles are rattlers (fewer than 4 contacts): the sample is "
            "rattler-dominated and its moduli rest on a thin load-bearing network",
            stacklevel=2,
        )
    relaxed = abs(p - spec.pressure) <= spec.pressure_tol * spec.pressure and ke <= spec.ke_threshold
    return PackingResult(spec.n, p, psi, final.Z, final.Z_mech, final.rattler_fraction, ke, box, step, relaxed, wall_s,
                         spec.seed, hist)


def plot_preparation(result: PackingResult, path: Path) -> None:
    """ψ, p, Z, Z_mech and rattler fraction over the preparation (thesis Fig. 5.2)."""
    from ..plotting import plt, save_figure

    h = result.history
    fig, axes = plt.subplots(4, 1, figsize=(6.4, 8.0), sharex=True)
    axes[0].plot(h["step"], h["psi"], lw=1)
    axes[0].set_ylabel("volume fraction ψ")
    axes[1].semilogy(h["step"], np.maximum(h["pressure"], 1.0), lw=1)
    axes[1].axhline(result.pressure, color="grey", ls=":", lw=0.8)
    axes[1].set_ylabel("pressure p [Pa]")
    axes[2].plot(h["step"], h["Z"], lw=1, label="Z (all contacts)")
    axes[2].plot(h["step"], h["Z_mech"], lw=1, label="Z_mech (no rattlers)")
    axes[2].set_ylabel("coordination")
    axes[2].legend(fontsize=7)
    axes[3].plot(h["step"], h["rattler_fraction"], lw=1)
    axes[3].set_ylabel("rattler fraction")
    axes[3].set_xlabel("time step")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_title(f"preparation of {result.n} particles to {result.pressure:.4g} Pa (seed {result.seed})")
    save_figure(fig, path)


def interrupted_scratch(out_dir: str | Path) -> Path:
    """The scratch folder of the interrupted preparation in ``out_dir``; an :class:`InputError`
    when there is none (checked before any engine is looked for)."""
    out_dir = Path(out_dir)
    scratch = next((d for d in (out_dir / ".running", out_dir / "failed") if (d / "stages.txt").exists()), None)
    if scratch is None:
        raise InputError(f"{out_dir} holds no interrupted preparation to resume (no .running/ or failed/ with stages.txt)")
    return scratch


def _resume_inputs(out_dir: Path, lmp: str | None = None) -> tuple[tuple[str, int], dict[str, bytes]]:
    """(restart file, stage, steps done in that stage) to resume from, and the interrupted
    run's outputs cut at that step."""
    scratch = interrupted_scratch(out_dir)
    marks = [ln.split() for ln in (scratch / "stages.txt").read_text().splitlines() if ln.startswith("stage ")]
    starts = {int(m[1]): int(m[2]) for m in marks}
    cands = [(int(p.name.split(".")[1]), p) for p in scratch.glob("ckpt.*") if p.name.split(".")[1].isdigit()]
    if (scratch / "stage5.restart").exists() and 5 in starts:
        cands.append((starts[5], scratch / "stage5.restart"))
    cands = [(st, p) for st, p in cands if st > 0 and starts]
    if not cands:
        raise InputError(
            f"the preparation in {out_dir} stopped before its first checkpoint: start it again without --resume"
        )
    # a kill can land while LAMMPS writes a checkpoint: take the newest one that reads back whole
    readable = [(st, p) for st, p in sorted(cands, reverse=True) if _restart_readable(p, lmp)]
    if not readable:
        raise InputError(f"none of the checkpoints in {scratch} can be read back: start the preparation again")
    step, path = readable[0]
    stage = max(k for k, v in starts.items() if v <= step)
    if path.name == "stage5.restart":
        stage = 5
    inputs = {path.name: path.read_bytes()}
    mon = (scratch / "monitor.txt").read_text().splitlines(keepends=True)
    inputs["monitor.txt"] = "".join(ln for ln in mon if ln.startswith("#") or int(ln.split()[0]) <= step).encode()
    frames = [(st, pairs) for st, pairs in read_contact_frames(scratch / "contacts.dump") if st <= step]
    inputs["contacts.dump"] = (scratch / "contacts.dump").read_bytes()[: _dump_prefix_length(scratch / "contacts.dump", frames[-1][0])]
    res = (scratch / "pack_result.txt").read_text() if (scratch / "pack_result.txt").exists() else ""
    inputs["pack_result.txt"] = "".join(ln + "\n" for ln in res.splitlines() if int(ln.split()[2]) <= step).encode()
    inputs["stages.txt"] = "".join(f"stage {k} {v}\n" for k, v in sorted(starts.items()) if v <= step).encode()
    return (path.name, stage, step - starts[stage]), inputs


def _restart_readable(path: Path, lmp: str | None = None) -> bool:
    """Whether the engine binary ``lmp`` (default the wheel's) reads the restart file ``path``
    without error (in a fresh process: an in-process read would spoil later in-process restart
    reads, see LibraryRunner)."""
    import subprocess
    import tempfile

    from ..lammps.engines import _venv_tool

    lmp = lmp or _venv_tool("lmp")
    if lmp is None:
        return True  # cannot check here; the resumed run itself reports an unreadable file
    with tempfile.TemporaryDirectory() as tmp:
        deck = Path(tmp) / "check.in"
        deck.write_text(f"read_restart {path.resolve()}\n")
        p = subprocess.run([lmp, "-in", str(deck), "-log", "none", "-screen", "none", "-nocite"], cwd=tmp,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
    return p.returncode == 0


def _dump_prefix_length(path: Path, last_step: int) -> int:
    """Bytes of a local dump up to and including the frame of ``last_step``."""
    data = path.read_bytes()
    marker = b"ITEM: TIMESTEP\n"
    pos, end = 0, len(data)
    while True:
        i = data.find(marker, pos)
        if i < 0:
            return end
        step = int(data[i + len(marker): data.index(b"\n", i + len(marker))])
        if step > last_step:
            return i
        pos = i + len(marker)


def prepare_packing(spec: PackingSpec, out_dir: str | Path, runner=None, plot: bool = True, resume: bool = False) -> PackingResult:
    """Run the preparation into ``out_dir`` and analyse it; raises RunError if it did not relax.

    ``resume=True`` continues a preparation that was interrupted (killed, Ctrl-C) in stage 4
    or 5 from its latest checkpoint; it needs a fresh-process runner (binary or mpi)."""
    out_dir = Path(out_dir)
    runner = runner or LibraryRunner()
    engine = runner.engine
    spec = for_engine(spec, engine)  # the fallbacks this engine needs, recorded in spec.json
    if resume:
        point, inputs = _resume_inputs(out_dir, getattr(runner, "lmp", None))
        deck = spec.deck("pack", resume=point, dialect=engine.dialect)
    else:
        if (out_dir / "record.json").exists():
            raise InputError(f"{out_dir} already holds a finished packing; choose a new directory")
        out_dir.mkdir(parents=True, exist_ok=True)
        atomic_write_json(out_dir / "spec.json", _spec_dict(spec))
        deck, inputs = spec.deck("pack", dialect=engine.dialect), None
    t0 = time.perf_counter()
    record = runner.run(deck, out_dir, inputs=inputs)
    wall = time.perf_counter() - t0
    if resume and (out_dir / "failed").exists():
        import shutil

        shutil.rmtree(out_dir / "failed")
    result = read_packing(out_dir, spec, wall)
    atomic_write_json(Path(out_dir) / "packing.json", {
        "spec": _spec_dict(spec),
        "result": result.summary(),
        "history": {k: [None if not np.isfinite(x) else float(x) for x in v] for k, v in result.history.items()},
        "run": record.to_dict(),
    })
    if plot:
        plot_preparation(result, Path(out_dir) / "preparation.png")
    if not result.relaxed:
        raise RunError(
            f"the packing did not relax within {spec.max_steps} steps per stage: p = {result.pressure:.6g} Pa "
            f"(target {spec.pressure:g}), E_kin = {result.kinetic:.3g} J (limit {spec.ke_threshold:.3g}); raise max_steps"
        )
    return result


def reload_packing(prev_dir: str | Path, pressure: float, out_dir: str | Path, runner=None, plot: bool = False) -> PackingResult:
    """The packing of ``prev_dir`` brought to a new confining ``pressure`` [Pa] (what a triaxial cell
    does step by step): its restart, friction on, the servo at the new target, relaxed by the same
    criteria as a preparation (its stage 5). Writes spec.json and packing.json like
    :func:`prepare_packing`; the restart is read by the engine that wrote it."""
    from dataclasses import replace

    prev_dir, out_dir = Path(prev_dir), Path(out_dir)
    prev, rec = load_spec(prev_dir)
    runner = runner or BinaryRunner()  # a restart needs a fresh process
    check_restart_engine(rec, runner.engine, prev_dir)
    spec = for_engine(replace(prev, pressure=pressure), runner.engine)
    if (out_dir / "record.json").exists():
        raise InputError(f"{out_dir} already holds a finished packing; choose a new directory")
    out_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_json(out_dir / "spec.json", _spec_dict(spec))
    deck = spec.deck("reload", resume=("packing.restart", 5), dialect=runner.engine.dialect)
    t0 = time.perf_counter()
    record = runner.run(deck, out_dir, inputs={"packing.restart": (prev_dir / "packing.restart").read_bytes()})
    result = read_packing(out_dir, spec, time.perf_counter() - t0)
    atomic_write_json(out_dir / "packing.json", {
        "spec": _spec_dict(spec), "result": result.summary(), "loaded_from": str(prev_dir),
        "history": {k: [None if not np.isfinite(x) else float(x) for x in v] for k, v in result.history.items()},
        "run": record.to_dict(),
    })
    if plot:
        plot_preparation(result, out_dir / "preparation.png")
    if not result.relaxed:
        raise RunError(f"the packing did not relax at {pressure:g} Pa within {spec.max_steps} steps: p = {result.pressure:.6g} Pa, "
                       f"E_kin = {result.kinetic:.3g} J (limit {spec.ke_threshold:.3g}); raise max_steps")
    return result


def spec_from_dict(spec: dict) -> PackingSpec:
    """A PackingSpec from its JSON form (``packing.json`` or ``spec.json``)."""
    spec = dict(spec)
    mat = spec.pop("material")
    mat = {k: v for k, v in mat.items() if k != "law"}
    return PackingSpec(**{**spec, "material": HertzMindlin(**mat), "radii": tuple(spec["radii"]),
                          "fractions": tuple(spec["fractions"]), "aspect": tuple(spec["aspect"])})


def load_spec_file(path: Path) -> PackingSpec:
    """The PackingSpec stored at ``path`` (a preparation's ``spec.json``)."""
    if not Path(path).exists():
        raise InputError(f"{path} is missing: that directory holds no granwave preparation")
    return spec_from_dict(json.loads(Path(path).read_text()))


def load_spec(pack_dir: Path) -> tuple[PackingSpec, dict]:
    """The PackingSpec and result record of a prepared packing."""
    rec_path = Path(pack_dir) / "packing.json"
    if not rec_path.exists():
        raise InputError(f"{pack_dir} holds no prepared packing (packing.json is missing); run `granwave pack` first")
    rec = json.loads(rec_path.read_text())
    return spec_from_dict(rec["spec"]), rec


def check_restart_engine(rec: dict, engine, pack_dir: Path) -> None:
    """Refuse to read the packing's restart file with another engine than the one that wrote it
    (``rec``: its packing.json): restart files are binary and version-bound (LAMMPS 2021 refuses
    the wheel's; the wheel reads 2021's in a compatibility mode that moved the probe moduli by
    ~1 %). A packing written before engines were recorded is taken as the wheel's."""
    wrote = rec.get("run", {}).get("engine") or {"dialect": "lammps", "version": rec.get("run", {}).get("lammps_version")}
    same = wrote.get("dialect") == engine.dialect and (wrote.get("date") is None or wrote.get("date") == engine.date)
    if not same:
        raise EngineError(f"the packing in {pack_dir} was written by LAMMPS {rec.get('run', {}).get('lammps_version') or wrote.get('version')} ({wrote.get('dialect')} dialect, "
                          f"{wrote.get('path') or 'in-process'}); its restart file is binary and version-bound, so {engine.label} "
                          "may not read it: run this with the engine that prepared it (--lmp), or prepare the packing again "
                          "with this engine (granwave pack --insertion granwave gives the same initial state on every engine)")


def _spec_dict(spec: PackingSpec) -> dict:
    d = asdict(spec)
    d["material"] = {"law": "hertz-mindlin", **asdict(spec.material)}
    return d
