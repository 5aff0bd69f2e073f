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

import shutil
import subprocess
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .._log import warn
from ..contact import GranularLaw, HertzMindlin
from ..errors import EngineError, InputError, ReadError, RunError
from ..io.data import read_sphere_data
from ..io.avetime import ave_time_until, read_ave_time
from ..io.local import contact_frames_until, read_contact_frames
from ..lammps.deck import deck_path
from ..lammps.engines import _venv_tool
from ..lammps.render import renderer
from ..lammps.runners import INTERRUPTED, BinaryRunner, LibraryRunner, file_digest
from ..results import PackingResult
from ..io.jsonfile import read_result_json
from ..scenes.base import default_out
from ..scenes.packing import Deposited, FromPositions, Fresh, PackingSpec, Reloaded, Resumed, Start, for_engine
from ..io.packing_lines import RESULT_FILE, STAGE_FILE, read_final_stage, read_stage_lines, read_stage_marks, stage_mark_line
from ..signal.fabric import fabric_of
from ..signal.network import network_stats
from .run import MeasurementBase, run, single_record

__all__ = ["Preparation", "prepare_packing", "packing_fabric", "reload_packing", "cycle_packing", "check_preload", "finished_packing",
           "read_packing", "load_spec", "load_spec_file", "final_stage_dilation", "yield_message", "check_resume_spec",
           "write_spec", "spec_text", "YIELD_DILATION", "check_reached",
           "THESIS_TABLE_5_5"]

PSI_TARGET_TOL = 2e-3
"""How far below its ``psi_target`` a packing may end (the anneal stops at the target; friction on moves ψ
by ~1e-4) before the target counts as not reached."""

RATTLER_WARNING = 0.2
"""Rattler fraction above which a packing is reported as rattler-dominated."""

YIELD_DILATION = 1e-3
"""How far ψ may fall over an anisotropic final stage before the packing counts as yielded. Loading a
jammed packing elastically to σ_zz/σ_xx = K compresses it (ψ rose by 0.8e-4 at K = 1.25 and 1.2e-4 at
K = 1.5 on every 2000-bead seed, validation/lab); a dense packing dilates only by flowing plastically
(Reynolds dilatancy). The 500-bead packings that flowed at K = 2 ended near ψ 0.6193 whatever their
start (−2.0e-3 from 0.6214; −0.2e-3 from 0.6195, a start already that loose): hence also the network test
of :func:`yield_message`."""

THESIS_TABLE_5_5 = {"volume_fraction": (0.622, 0.624), "Z": (5.26, 5.38), "rattler_fraction": (0.05, 0.06)}
"""Thesis Table 5.5 ranges over its three samples (TRUBAL; ψ, Z, rattler fraction)."""


MONITOR = ("psi", "pressure", "kinetic", "Z")
"""The values of the preparation's ``monitor.txt`` (``fix ave/time`` of v_psi c_pv v_kin v_Z), after the step."""


def _monitor(path: Path) -> dict[str, np.ndarray]:
    return read_ave_time(path, MONITOR)


def read_packing(run_dir: str | Path, spec: PackingSpec, wall_s: float = float("nan")) -> PackingResult:
    """The state and history of the finished preparation in ``run_dir`` (its final stage line, the
    monitor file, the contact dumps). Whether it relaxed is the deck's own rest criterion, as the final
    stage line states it."""
    d = Path(run_dir)
    line = read_final_stage(d / RESULT_FILE)
    if line.rest is None or not all(np.isfinite(line.stress)):
        raise ReadError(f"{d / RESULT_FILE}: its final stage line lacks the rest flag or a stress component (a line of an "
                        "older deck): prepare the packing again")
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
        warn(f"{final.rattler_fraction:.0%} of the particles are rattlers (fewer than 4 contacts): the sample is "
             "rattler-dominated and its moduli rest on a thin load-bearing network")
    return PackingResult(spec.n, line.p, line.psi, final.Z, final.Z_mech, final.rattler_fraction, line.ke, line.box,
                         line.step, line.rest, wall_s, spec.seed, hist, d, packing_fabric(d, frames[-1][1]), stress=line.stress,
                         targets=spec.stress_targets, stress_ratio=spec.stress_ratio, tolerance=spec.pressure_tol,
                         spec=_spec_dict(spec))


def packing_fabric(run_dir: str | Path, pairs: np.ndarray, periodic: tuple[bool, bool, bool] = (True, True, True)):
    """The contact-normal fabric (:class:`~granwave.signal.fabric.Fabric`) of the contacts ``pairs`` (nc, 2)
    among the beads of ``run_dir``'s ``packing.data`` (its box, nearest images along the ``periodic`` axes);
    None without that file or without a contact."""
    f = Path(run_dir) / "packing.data"
    if not f.exists() or len(pairs) == 0:
        return None
    data = read_sphere_data(f)
    return fabric_of(data.position, data.box[:, 1] - data.box[:, 0], pairs, data.ids, periodic)


def final_stage_dilation(run_dir: str | Path) -> tuple[float, float, int] | None:
    """(ψ at the final stage's first monitor row, ψ at the last row, the steps between) of the preparation
    in ``run_dir`` (its ``stages.txt`` and ``monitor.txt``; a resumed stage 5 counted from where it first
    began); None where either is missing or stage 5 never began."""
    d = Path(run_dir)
    starts = [step for stage, step in read_stage_marks(d / STAGE_FILE) if stage == 5]
    if not starts or not (d / "monitor.txt").exists():
        return None
    start = starts[0]  # the first mark: a stage 5 resumed after an interruption marks its restart again
    h = _monitor(d / "monitor.txt")
    after = h["step"] >= start
    if not after.any():
        return None
    i0, i1 = int(np.argmax(after)), len(h["step"]) - 1
    return float(h["psi"][i0]), float(h["psi"][i1]), int(h["step"][i1] - h["step"][i0])


def yield_message(run_dir: str | Path, spec: PackingSpec, rattler_fraction: float) -> str | None:
    """Why the anisotropic packing in ``run_dir`` yielded, or None (isotropic, or held elastically). It
    flowed before it held σ_zz/σ_xx when its final stage dilated it by more than :data:`YIELD_DILATION`
    or left it without a load-bearing network (``rattler_fraction`` [-] above :data:`RATTLER_WARNING`:
    every packing that flowed at K = 2 in validation/lab kept no bead with 4 contacts among the others,
    every 2000-bead one that held K <= 1.5 kept 91-95 %)."""
    if not spec.anisotropic:
        return None
    got = final_stage_dilation(run_dir)
    why = []
    if got is not None and got[1] - got[0] < -YIELD_DILATION:
        why.append(f"the final stage dilated it from psi {got[0]:.4f} to {got[1]:.4f} over {got[2]} steps")
    if rattler_fraction > RATTLER_WARNING:
        why.append(f"{rattler_fraction:.1%} of its beads are rattlers (fewer than 4 contacts among the others)"
                   + (f" after {got[2]} steps of the final stage" if got is not None and not why else ""))
    if not why:
        return None
    return (f"the packing yielded at stress_ratio {spec.stress_ratio:g} ({spec.stress_hold} stress held, friction "
            f"{spec.friction:g}): {' and '.join(why)}; it flowed, or began to, before it held the stress (an elastic load "
            "compresses it and keeps its network), so its moduli would be those of a sheared, re-jammed packing, not of the "
            "prepared one under that stress: choose a smaller stress_ratio")


def plot_preparation(result: PackingResult, path: Path) -> None:
    """ψ, p, Z, Z_mech and rattler fraction over the preparation against time, its stages marked
    (thesis Fig. 5.2; :func:`granwave.measure.plots.plot_preparation`)."""
    from .plots import plot_preparation as plot
    from .plots import read_stages

    d = Path(path).parent
    spec = spec_from_dict(result.spec) if result.spec else None
    target = sum(result.targets) / 3.0 if np.all(np.isfinite(result.targets)) else None
    plot(result, path, spec.timestep if spec else None, target, read_stages(d))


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
    stopped = _stopped_at(scratch)
    starts = {stage: step for stage, step in read_stage_marks(scratch / STAGE_FILE) if step < stopped}
    cands = [(int(p.name.split(".")[1]), p) for p in scratch.glob("ckpt.*") if p.name.split(".")[1].isdigit()]
    if (scratch / "stage5.restart").exists() and 5 in starts:
        cands.append((starts[5], scratch / "stage5.restart"))
    cands = [(st, p) for st, p in cands if 0 < st < stopped and starts]
    if not cands:
        raise InputError(
            f"the preparation in {out_dir} stopped before its first checkpoint: start it again without --resume"
        )
    # a kill can land while LAMMPS writes a checkpoint: take the newest one that reads back whole
    why = {p: _restart_readable(p, lmp) for _, p in sorted(cands, reverse=True)}
    readable = [(st, p) for st, p in sorted(cands, reverse=True) if why[p] is None]
    if not readable:
        newest = sorted(cands, reverse=True)[0][1]
        raise RunError(f"none of the {len(cands)} checkpoints in {scratch} was read back by {lmp or 'the wheel'} (the newest, "
                       f"{newest.name}: {why[newest]}); they are kept there. Resume with the engine that wrote them (--lmp); "
                       "if that is the engine here, they are damaged: a preparation into a new directory (--out) starts again")
    step, path = readable[0]
    stage = max(k for k, v in starts.items() if v <= step)
    if path.name == "stage5.restart":
        stage = 5
    inputs = {path.name: path.read_bytes()}
    inputs["monitor.txt"] = ave_time_until(scratch / "monitor.txt", step, 1 + len(MONITOR))
    inputs["contacts.dump"] = contact_frames_until(scratch / "contacts.dump", step)
    inputs[RESULT_FILE] = "".join(ln + "\n" for ln, st in read_stage_lines(scratch / RESULT_FILE)
                                  if st is not None and st.step <= step).encode()
    inputs[STAGE_FILE] = "".join(stage_mark_line(k, v) for k, v in sorted(starts.items()) if v <= step).encode()
    return (path.name, stage, step - starts[stage]), inputs


def _stopped_at(scratch: Path) -> float:
    """The step an in-process run was stopped at (its ``interrupted.txt``): an engine told to stop skips
    its later runs but still executes the deck's other commands, so marks, lines and restart files it
    wrote from that step on describe no state it reached; no limit for a killed process."""
    p = scratch / INTERRUPTED
    parts = p.read_text(encoding="utf-8").split() if p.exists() else []
    return int(parts[1]) if len(parts) == 2 and parts[1].isdigit() else float("inf")


def _restart_readable(path: Path, lmp: str | None = None) -> str | None:
    """Why the engine binary ``lmp`` (default the wheel's) cannot read the restart file ``path``, or None
    where it reads it without error (in a fresh process: an in-process read would spoil later in-process
    restart reads, see LibraryRunner). The path goes into the check's deck through
    :func:`~granwave.lammps.deck.deck_path` (a folder named with a space or a non-ASCII character is no
    reason to call a checkpoint unreadable)."""
    lmp = lmp or _venv_tool("lmp")
    if lmp is None:
        return None  # cannot check here; the resumed run itself reports an unreadable file
    with tempfile.TemporaryDirectory() as tmp:
        deck = Path(tmp) / "check.in"
        deck.write_text(f"read_restart {deck_path(path.resolve(), tmp, 'check.restart')}\n", encoding="ascii")
        p = subprocess.run([lmp, "-in", str(deck), "-log", "none", "-nocite"], cwd=tmp, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, timeout=120)
    if p.returncode == 0:
        return None
    said = [ln.strip() for ln in p.stdout.decode("utf-8", "replace").splitlines() if ln.startswith("ERROR")]
    return said[-1] if said else f"exit status {p.returncode}"


@dataclass(frozen=True, eq=False)
class Preparation(MeasurementBase):
    """A packing's preparation as a scene (:func:`granwave.run` of a
    :class:`~granwave.scenes.packing.PackingSpec` runs this): one deck in the packing directory, its
    analysis the :class:`~granwave.results.PackingResult` written to ``packing.json`` beside
    ``spec.json``, the restart and the data file. ``start``: where it starts, one of the five
    (:class:`~granwave.scenes.packing.Fresh`, :class:`~granwave.scenes.packing.Resumed` from an
    interruption's checkpoint, :class:`~granwave.scenes.packing.Reloaded` from another packing at a
    new pressure, :class:`~granwave.scenes.packing.FromPositions` of a stacked column,
    :class:`~granwave.scenes.packing.Deposited` of a deposit's bulk); ``plot``:
    write ``preparation.png``."""

    spec: PackingSpec
    plot: bool = True
    start: Start = Fresh()

    def __post_init__(self) -> None:
        if not isinstance(self.start, (Fresh, Resumed, Reloaded, FromPositions, Deposited)):
            raise InputError(f"start must be Fresh, Resumed, Reloaded, FromPositions or Deposited (granwave.scenes.packing), got "
                             f"{type(self.start).__name__}")

    def default_runner(self):
        return fresh_process(LibraryRunner(progress=False))  # its restart's history fix must be HH0 (see fresh_process)

    def for_engine(self, engine) -> "Preparation":
        renderer(engine.dialect).refuse_granular(self.spec.material)  # refused before the directory is written
        return replace(self, spec=for_engine(self.spec, engine))  # the fallbacks this engine needs, in spec.json

    def default_out(self) -> Path:
        return default_out("pack", str(self.spec.seed))

    def finished(self, out: Path) -> PackingResult | None:
        """A finished packing of this spec in ``out`` (another spec there is refused); a resumed or
        reloaded preparation is never finished before it runs."""
        start = self.start
        if isinstance(start, FromPositions):  # a column or a deposit: finished only if made from the same source
            done = finished_packing(out, self.spec, start.kind)
            held = load_spec(out)[1].get("provenance") if done is not None else None
            if done is not None and (held or {}).get("source_sha256") != (start.provenance or {}).get("source_sha256"):
                raise InputError(f"{out} holds a {(held or {}).get('kind', 'column')} made from another source "
                                 f"({(held or {}).get('source')}): choose a new directory")
            return done
        return finished_packing(out, self.spec, start.kind) if isinstance(start, Fresh) else None

    def begin(self, out: Path) -> None:
        """A new preparation writes its spec.json; a directory prepared with another spec is refused."""
        out = Path(out)
        if isinstance(self.start, Resumed):
            return
        saved = out / "spec.json"
        if saved.exists():  # no finished packing is there (that was checked first): its spec unread, say how to start over
            differs = _spec_difference(load_spec_file(saved, f"{out} holds no finished packing: remove it and run the same "
                                                             "command again, or choose a new directory (--out)"), self.spec)
            if differs:
                raise InputError(f"{out} holds a preparation of another packing ({differs}): choose a new directory (--out)")
        out.mkdir(parents=True, exist_ok=True)
        write_spec(saved, self.spec)

    def decks(self, dialect: str = "lammps") -> dict:
        start = self.start
        return {"": self.spec.deck(start.kind, resume=start.resume, dialect=dialect, start_data=start.data)}

    def inputs(self) -> dict | None:
        """The files the deck reads (the start's ``files``), and beside them a copy of the spec it was made
        from (:data:`SPEC_COPY`): an interrupted run keeps it in its scratch folder, and a resume compares it
        with the directory's spec.json (:func:`check_resume_spec`)."""
        return {**(self.start.files or {}), SPEC_COPY: spec_text(self.spec).encode()}

    def analyse(self, records, out=None) -> PackingResult:
        """Read the finished run back, write packing.json (and the plot); a packing that did not relax
        is a :class:`RunError` (its packing.json is kept: it says how far it got)."""
        record = single_record(records)
        out = Path(out or record.run_dir)
        if not isinstance(self.start, (Fresh, FromPositions)) and (out / "failed").exists():
            shutil.rmtree(out / "failed")
        result = read_packing(out, self.spec, record.wall_s)

        extra = {"spec": _spec_dict(self.spec), "run": record.to_dict(),
                 "files": {f: file_digest(out / f) for f in PACKING_FILES if (out / f).exists()}}
        if self.start.source:
            extra["loaded_from"] = self.start.source
        if isinstance(self.start, FromPositions) and self.start.provenance:
            extra["provenance"] = self.start.provenance
        result.save(extra)
        if self.plot:
            plot_preparation(result, out / "preparation.png")
        yielded = yield_message(out, self.spec, result.rattler_fraction) if self.start.kind == "pack" else None
        if yielded:  # a preparation only: a reload's unloading dilates elastically, a column's tile was checked
            warn(yielded)
        check_reached(result, self.spec, self.start.kind, out)
        return result


def check_reached(result: PackingResult, spec: PackingSpec, stage: str, out: Path) -> None:
    """A :class:`RunError` where the packing in ``out`` missed what ``spec`` asked: its ψ target (a
    preparation), its stress ratio or its pressure at rest. Run on a fresh analysis and on a reused
    packing alike, so that a packing that missed its target is never taken for one that reached it."""
    t = spec.psi_target
    if t is not None and stage == "pack" and result.volume_fraction < t - PSI_TARGET_TOL:
        raise RunError(f"psi_target {t!r} was not reached: the frictionless anneal came to rest at psi = "
                       f"{result.volume_fraction:.5f} (final, friction on), the densest state this protocol gives for "
                       f"{spec.n} beads and seed {spec.seed}; choose psi_target <= {result.volume_fraction:.4f}")
    if not result.relaxed and spec.anisotropic:
        got = f"{result.measured_ratio:.4g}"
        raise RunError(
            f"the packing did not come to rest at stress_ratio {spec.stress_ratio!r} within {spec.max_steps} "
            f"steps: it reached sigma_zz/sigma_xx = {got} and still moves (E_kin = {result.kinetic:.3g} J, limit "
            f"{spec.ke_threshold:.3g}); a K beyond what the frictional packing holds makes it flow (yield): use a "
            f"stress ratio closer to 1, or raise max_steps if it was still converging")
    if not result.relaxed:
        where = f" at {spec.pressure:g} Pa" if stage == "reload" else ""
        raise RunError(
            f"the packing did not relax{where} within {spec.max_steps} steps per stage: p = {result.pressure:.6g} Pa "
            f"(target {spec.pressure:g}), E_kin = {result.kinetic:.3g} J (limit {spec.ke_threshold:.3g}); raise max_steps"
        )


def _spec_difference(a: PackingSpec, b: PackingSpec) -> str:
    """The fields in which two specs differ, as ``name a → b`` (empty when equal)."""
    da, db = _spec_dict(a), _spec_dict(b)
    return ", ".join(f"{k} {da[k]!r} -> {db[k]!r}" for k in da if da[k] != db.get(k))


def finished_packing(out: Path, spec: PackingSpec, stage: str = "pack") -> PackingResult | None:
    """The finished packing of ``spec`` in ``out``, or None where there is none yet; one that missed
    its target (:func:`check_reached`) is the same :class:`RunError` as when it was prepared."""
    if not (Path(out) / "packing.json").exists():
        return None
    held, rec = load_spec(out)
    differs = _spec_difference(held, spec)
    if differs:
        raise InputError(f"{out} holds a finished packing of another spec ({differs}): choose a new directory (--out)")
    result = PackingResult.from_json(rec, Path(out))
    check_reached(result, spec, stage, Path(out))
    return result


def fresh_process(runner=None):
    """The runner a packing's restart is written by (``runner``, default in-process). LAMMPS names a
    granular pair style's history fix NEIGH_HISTORY_HH<n>, n counting the pair styles the process has
    made: a restart written by a later in-process run stores HH1, HH2, ..., which the probe's and the
    wave's fresh processes (HH0) do not read back, and the packing's contact history would be lost
    (:func:`granwave.lammps.runners._lost_history` refuses such a run). So once this process has run
    in-process a deck that made any pair style (:attr:`LibraryRunner.pair_decks`: a spring lattice's
    ``pair_style zero`` counts too), an in-process runner is replaced by the binary one (a fresh
    process, the same progress setting)."""
    runner = runner or LibraryRunner()
    if isinstance(runner, LibraryRunner) and LibraryRunner.pair_decks > 0:
        return BinaryRunner(progress=runner.progress)
    return runner


def prepare_packing(spec: PackingSpec, out_dir: str | Path, runner=None, plot: bool = True, resume: bool = False) -> PackingResult:
    """Run the preparation into ``out_dir`` and analyse it; raises RunError if it did not relax.
    A directory that already holds this packing, finished, returns it without running. It runs in
    process unless this process has run a deck with a pair style in-process before (:func:`fresh_process`).

    ``resume=True`` continues a preparation that was interrupted (killed, Ctrl-C) in stage 4
    or 5 from its latest checkpoint; it needs a fresh-process runner (binary or mpi)."""
    out_dir = Path(out_dir)
    runner = fresh_process(runner)
    scene = Preparation(spec, plot)
    if resume:
        check_resume_spec(out_dir, spec)
        point, inputs = _resume_inputs(out_dir, getattr(runner, "lmp", None))
        return run(replace(scene, start=Resumed(*point, files=inputs)), runner, out_dir)
    return run(scene, runner, out_dir)


def reload_packing(prev_dir: str | Path, pressure: float, out_dir: str | Path, runner=None, plot: bool = False) -> PackingResult:
    """The packing of ``prev_dir`` brought to a new confining ``pressure`` [Pa] (what a triaxial cell
    does step by step): its restart, friction on, the servo at the new target, relaxed by the same
    criteria as a preparation (its stage 5). Writes spec.json and packing.json like
    :func:`prepare_packing`; the restart is read by the engine that wrote it."""
    prev_dir, out_dir = Path(prev_dir), Path(out_dir)
    prev, rec = load_spec(prev_dir)
    runner = runner or BinaryRunner()  # a restart needs a fresh process
    check_restart_engine(rec, runner.engine, prev_dir)
    spec = for_engine(replace(prev, pressure=pressure), runner.engine)
    done = finished_packing(out_dir, spec, "reload")  # a reload's resume point is its source, not an interruption
    if done is not None:
        return done
    scene = Preparation(spec, plot, Reloaded(str(prev_dir), {"packing.restart": (prev_dir / "packing.restart").read_bytes()}))
    return run(scene, runner, out_dir)


PRELOAD_MAX_RATIO = 100.0
"""The largest preload a stress history takes, in units of the packing's pressure (2 bar → 20 MPa; the
preload must also keep contacts within small-strain Hertz, :class:`PackingSpec`'s own check)."""


def check_preload(spec: PackingSpec, preload: float) -> PackingSpec:
    """The spec at the ``preload`` [Pa] of a stress history of a packing of ``spec``, after checking that
    it is above the packing's pressure and within what the protocol reaches; refused otherwise, naming
    the parameter, the value and the allowed range."""
    p = spec.pressure
    if not (isinstance(preload, (int, float)) and not isinstance(preload, bool) and p < preload <= PRELOAD_MAX_RATIO * p):
        raise InputError(f"preload {preload!r} Pa: a stress history loads above the packing's pressure and unloads to it; "
                         f"choose a preload above {p:g} Pa and at most {PRELOAD_MAX_RATIO:g} x it ({PRELOAD_MAX_RATIO * p:g} Pa)")
    if spec.friction == 0:
        warn("preload on a frictionless packing: the cycle is elastic unless the packing rearranges, so it "
             "should return the same moduli (the known answer), not a history")
    try:
        return replace(spec, pressure=float(preload))
    except InputError as exc:
        raise InputError(f"preload {preload!r} Pa is beyond what the packing can take: {exc}") from None


def cycle_packing(prev_dir: str | Path, preload: float, out_dir: str | Path, runner=None, plot: bool = False) -> PackingResult:
    """Stress history: the packing of ``prev_dir`` loaded to ``preload`` [Pa] and unloaded to its own
    pressure, friction on throughout (two reloads, :func:`reload_packing`: ``out_dir/preload`` holds the
    loaded state, ``out_dir`` the unloaded one). The known answer: a frictionless packing that does not
    rearrange returns the same moduli."""
    prev_dir, out_dir = Path(prev_dir), Path(out_dir)
    prev, _ = load_spec(prev_dir)
    check_preload(prev, preload)
    loaded = out_dir / "preload"
    reload_packing(prev_dir, preload, loaded, runner, plot)
    return reload_packing(loaded, prev.pressure, out_dir, runner, plot)


def spec_from_dict(spec: dict) -> PackingSpec:
    """A PackingSpec from its JSON form (``packing.json`` or ``spec.json``), each field checked against its
    type (:func:`granwave.io.codec.decode`); the material's ``law`` tag names the Hertz-Mindlin law."""
    from ..io.codec import decode

    spec = dict(spec)
    mat = dict(spec.pop("material"))
    law = mat.get("law", "hertz-mindlin")
    if law == "granular":  # the pair granular law: its own fields; the rest of the spec decoded as any other
        granular = GranularLaw.from_dict(mat)
        plain = {"youngs_modulus": granular.youngs_modulus, "poisson_ratio": granular.poisson_ratio}
        return replace(decode(PackingSpec, {**spec, "material": plain}), material=granular)
    if mat.pop("law", "hertz-mindlin") != "hertz-mindlin":
        raise ValueError(f"material: law {law!r}; granwave's packings are of Hertz-Mindlin grains ('hertz-mindlin', or "
                         "'granular' for pair granular)")
    return decode(PackingSpec, {**spec, "material": mat})


SPEC_FILE = "spec.json"
"""A preparation's spec in its directory, written before its deck runs."""
SPEC_COPY = "spec.json"
"""The copy of the spec staged beside the deck in the run's scratch folder (``.running/``, ``failed/``)."""


def spec_text(spec: PackingSpec) -> str:
    """The spec file's text (:func:`granwave.io.jsonfile.write_json`'s envelope: version, layout, digest)."""
    from ..io.jsonfile import envelope, json_text

    return json_text(envelope({"kind": "packing-spec", **_spec_dict(spec)}))


def write_spec(path: Path, spec: PackingSpec) -> Path:
    """Write ``spec`` to ``path`` atomically, with its digest."""
    from ..io.jsonfile import write_json

    return write_json(path, {"kind": "packing-spec", **_spec_dict(spec)})


def load_spec_file(path: Path, advice: str = "prepare the packing again") -> PackingSpec:
    """The PackingSpec stored at ``path`` (a preparation's ``spec.json``, or its copy beside an
    interrupted deck), verified: a missing, truncated, digest-less or edited file is an
    :class:`InputError` naming it and ending with ``advice``."""
    from ..io.jsonfile import ENVELOPE, read_json

    if not Path(path).exists():
        raise InputError(f"{path} is missing: that directory holds no granwave preparation")
    d = read_json(path, "spec", InputError, advice=advice)
    try:
        return spec_from_dict({k: v for k, v in d.items() if k not in (*ENVELOPE, "kind")})
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"{path} holds no packing spec granwave can read ({type(exc).__name__}: {exc})") from None


def check_resume_spec(out_dir: Path, spec: PackingSpec) -> None:
    """Refuse to resume the interrupted preparation in ``out_dir`` with ``spec`` (its spec.json) where
    that differs from the spec the interrupted deck was made from (the copy in its scratch folder),
    naming each field; the checkpoints stay where they are."""
    scratch = interrupted_scratch(out_dir)
    copy = scratch / SPEC_COPY
    if not copy.exists():
        raise InputError(f"{scratch} holds no copy of the spec its deck was made from (a run of a granwave before layout 2), "
                         f"so {out_dir / SPEC_FILE} cannot be checked against it: resume it with the granwave that "
                         "started it; its checkpoints are kept")
    da, db = _spec_dict(load_spec_file(copy)), _spec_dict(spec)
    differs = "; ".join(f"{k} {db.get(k)!r} in spec.json, {v!r} in the deck's" for k, v in da.items() if v != db.get(k))
    if differs:
        raise InputError(f"{out_dir / SPEC_FILE} differs from the spec the interrupted deck in {scratch} was made from "
                         f"({differs}): a resume continues that deck, so it "
                         "takes no other spec; restore spec.json (the checkpoints are kept), or prepare the new spec "
                         "in a new directory (--out)")


def load_spec(pack_dir: Path) -> tuple[PackingSpec, dict]:
    """The PackingSpec and result record of a prepared packing."""
    rec_path = Path(pack_dir) / "packing.json"
    if not rec_path.exists():
        from ..io.runs import describe_directory

        what = describe_directory(pack_dir)
        if what is not None:
            raise InputError(what + ("" if not Path(pack_dir).exists() else
                                     " (a packing directory holds packing.json, written by `granwave pack`)"))
        done = (Path(pack_dir) / "record.json").exists() and (Path(pack_dir) / "spec.json").exists()
        raise InputError(f"{pack_dir} holds no prepared packing (packing.json is missing); " + (
            f"its preparation ran but was not analysed: finish it with `granwave pack --resume {pack_dir}`" if done
            else "run `granwave pack` first"))
    rec = read_result_json(rec_path, InputError)
    try:
        return spec_from_dict(rec["spec"]), rec
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(f"{rec_path} holds no packing spec granwave can read ({type(exc).__name__}: {exc}); prepare the "
                         "packing again") from None


PACKING_FILES = ("packing.restart", "packing.data", "contacts.dump")
"""The files a packing's record describes, each with its SHA-256 in packing.json's ``files``."""


def check_packing_files(pack_dir: Path, rec: dict, names: tuple[str, ...] = PACKING_FILES) -> None:
    """Refuse a packing whose files are not the ones its packing.json describes (a file replaced,
    edited or cut short), naming the file; a record written before files were recorded is not checked."""
    for name in names:
        want = rec.get("files", {}).get(name)
        p = Path(pack_dir) / name
        if want is None:
            continue
        if not p.exists():
            raise InputError(f"{p} is missing: the packing in {pack_dir} is incomplete; prepare it again")
        if file_digest(p) != want:
            raise InputError(f"{p} is not the file {pack_dir}/packing.json describes (its SHA-256 differs): it was replaced "
                             "or changed after the preparation; restore it or prepare the packing again")


def check_packing_state(pack_dir: Path, spec: PackingSpec, result: PackingResult) -> None:
    """Recompute what packing.json states of the packing from its own files and refuse a mismatch,
    naming the quantity: ψ from the data file (Σ πd³/6 over the box), Z from the last contact frame,
    p from the preparation's final line."""
    d = Path(pack_dir)
    checks = []
    if (d / "packing.data").exists():
        checks.append(("volume_fraction", result.volume_fraction, read_sphere_data(d / "packing.data").volume_fraction, 1e-9))
    if (d / "contacts.dump").exists():
        checks.append(("Z", result.Z, network_stats(spec.n, read_contact_frames(d / "contacts.dump")[-1][1]).Z, 1e-12))
    if (d / RESULT_FILE).exists():
        line = read_final_stage(d / RESULT_FILE)
        checks.append(("pressure", result.pressure, line.p, 1e-12))
        checks += [(f"stress {k}", a, b, 1e-12) for k, a, b in zip(("xx", "yy", "zz", "yz", "xz", "xy"), result.stress,
                                                                     line.stress) if np.isfinite(a)]
    for name, stated, found, tol in checks:
        if not abs(stated - found) <= tol * max(abs(found), 1e-300):
            raise InputError(f"{d / 'packing.json'} states {name} = {stated!r}, but the packing's own files give {found!r}: "
                             "the record was edited or belongs to another packing; prepare the packing again")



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
    """The JSON form of a spec (:func:`granwave.io.codec.encode`, the material tagged with its law)."""
    from ..io.codec import encode

    d = encode(spec)
    m = spec.material
    d["material"] = m.to_dict() if isinstance(m, GranularLaw) else {"law": "hertz-mindlin", **d["material"]}
    return d
