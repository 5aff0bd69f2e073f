"""Batch jobs: the decks of a scene written for a scheduler, run there with ``srun lmp``, and
adopted back by granwave's own analysis (issue 13).

The layout is a runner's: each stage is a deck in ``<run_dir>/.running`` with its input files
(:func:`granwave.lammps.runners.stage_deck`), exactly where a runner would run it. The batch script
runs every stage in order there — ``srun lmp`` under Slurm, the engine's ``mpirun -np N`` without
it (the local fallback) — and then ``granwave analyse DIR``, which takes the scene's usual path
with an :class:`AdoptRunner`: each deck the path builds is checked against the staged one (same
text, so nothing changed in between) and its finished run is adopted (outputs moved, record
written) instead of run again. The analysis, the files and the numbers are then those of
``granwave run``.
"""

from __future__ import annotations

import re
import shlex
import sys
from dataclasses import dataclass
from pathlib import Path

from .._version import __version__
from ..errors import InputError
from .deck import Deck
from .engines import Engine, default_binary, mpi_launcher, probe_binary
from .runners import _RunnerBase, stage_deck

__all__ = ["AdoptRunner", "Stage", "SlurmOptions", "slurm_script", "write_job", "SCHEDULERS"]

SCHEDULERS = ("slurm",)
_TIME = re.compile(r"^(?:(\d+)-)?(\d{1,3}):([0-5]\d):([0-5]\d)$")
_WALL = re.compile(r"Total wall time: (\d+):(\d\d):(\d\d)")
_PROCS = re.compile(r"Loop time of [0-9.eE+-]+ on (\d+) procs")


@dataclass(frozen=True)
class Stage:
    """One deck of a job: run in ``run_dir``/.running with ``inputs`` (file name → content) beside it."""

    run_dir: Path
    deck: Deck
    inputs: dict | None = None


@dataclass(frozen=True)
class SlurmOptions:
    """``nodes`` and ``ntasks_per_node`` (MPI ranks per node), the wall-clock limit ``time``
    ([D-]HH:MM:SS), optional ``partition`` and ``account``; checked here, named in every error."""

    nodes: int
    ntasks_per_node: int
    time: str
    partition: str | None = None
    account: str | None = None

    def __post_init__(self) -> None:
        for name in ("nodes", "ntasks_per_node"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise InputError(f"--{name.replace('_', '-')} must be an integer >= 1, got {v!r}")
        if not isinstance(self.time, str) or not _TIME.match(self.time):
            raise InputError(f"--time must be HH:MM:SS or D-HH:MM:SS (Slurm's wall-clock limit), got {self.time!r}")
        for name in ("partition", "account"):
            v = getattr(self, name)
            if v is not None and not re.fullmatch(r"[A-Za-z0-9_.-]+", v):
                raise InputError(f"--{name} {v!r}: letters, digits, '_', '.' and '-' only")

    @property
    def ntasks(self) -> int:
        return self.nodes * self.ntasks_per_node


def slurm_script(stages: list[Stage], job_dir: Path, opts: SlurmOptions, name: str, lmp: str, local_mpirun: list[str],
                 local_env: dict, python: str = sys.executable) -> str:
    """The batch script's text: ``#SBATCH`` options, every stage in order (``srun`` under Slurm,
    ``local_mpirun -np ${GRANWAVE_NP:-2}`` otherwise), then ``granwave analyse``. Paths are
    relative to the job directory; the engine (``GRANWAVE_LMP``), granwave (``GRANWAVE``) and the
    local ranks (``GRANWAVE_NP``) can be overridden from the environment."""
    job_dir = Path(job_dir).resolve()
    q = shlex.quote
    lines = [
        "#!/bin/bash",
        f"#SBATCH --job-name={name}",
        f"#SBATCH --nodes={opts.nodes}",
        f"#SBATCH --ntasks-per-node={opts.ntasks_per_node}",
        f"#SBATCH --time={opts.time}",
        *([f"#SBATCH --partition={opts.partition}"] if opts.partition else []),
        *([f"#SBATCH --account={opts.account}"] if opts.account else []),
        "#SBATCH --output=granwave-%j.out",
        f"# written by granwave {__version__}: {len(stages)} LAMMPS stage{'s' if len(stages) != 1 else ''}, then the granwave "
        "analysis of their results.",
        "# Submit from this directory (sbatch job.sh). Without Slurm (bash job.sh) the same stages run through",
        "# the engine's mpirun with ${GRANWAVE_NP:-2} ranks. Override the engine with GRANWAVE_LMP, granwave with GRANWAVE.",
        "set -euo pipefail",
        'JOB_DIR="${SLURM_SUBMIT_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)}"',
        'cd "$JOB_DIR"',
        f'LMP="${{GRANWAVE_LMP:-{lmp}}}"',
        f'read -r -a GW <<< "${{GRANWAVE:-{q(python)} -m granwave}}"',
        'if [ -n "${SLURM_JOB_ID:-}" ]; then',
        "  LAUNCH=(srun)  # the allocation's nodes x tasks",
        "else",
        *[f"  export {k}={q(v)}" for k, v in sorted(local_env.items())],
        f'  LAUNCH=({" ".join(q(x) for x in local_mpirun)} -np "${{GRANWAVE_NP:-2}}")',
        "fi",
        "stage() {  # stage RUN_DIR DECK: one deck in its working directory; a finished stage is not run again",
        '  if [ -f "$1/record.json" ] || { [ -f "$1/.running/log.lammps" ] && grep -q "^Total wall time" "$1/.running/log.lammps"; }; then',
        '    echo "granwave job: $1 already ran"; return 0',
        "  fi",
        '  echo "granwave job: $1"',
        '  ( cd "$1/.running" && "${LAUNCH[@]}" "$LMP" -in "$2" -log log.lammps -screen none -nocite )',
        "}",
    ]
    for st in stages:
        rel = Path(st.run_dir).resolve().relative_to(job_dir)
        lines.append(f"stage {q(str(rel))} {q(st.deck.name + '.in')}")
    lines.append('"${GW[@]}" analyse "$JOB_DIR"')
    return "\n".join(lines) + "\n"


def write_job(stages: list[Stage], job_dir: str | Path, opts: SlurmOptions, name: str, engine: Engine,
              meta: dict) -> Path:
    """Stage every deck under ``job_dir`` (which must be new or empty), write ``job.json`` (``meta``:
    what ``granwave analyse`` needs, plus the engine and the stages) and ``job.sh``; return the script."""
    from .._atomic import atomic_write_json, atomic_write_text

    job_dir = Path(job_dir).resolve()
    if job_dir.exists() and any(job_dir.iterdir()):
        raise InputError(f"-o {job_dir}: the job directory must be new or empty")
    for st in stages:
        if not Path(st.run_dir).resolve().is_relative_to(job_dir):
            raise InputError(f"stage {st.run_dir} lies outside the job directory {job_dir}")
    job_dir.mkdir(parents=True, exist_ok=True)
    for st in stages:
        stage_deck(st.deck, Path(st.run_dir) / ".running", st.inputs)
    local, env = mpi_launcher(engine)
    text = slurm_script(stages, job_dir, opts, name, engine.path, local, env)
    atomic_write_json(job_dir / "job.json", {
        **meta, "granwave": __version__, "scheduler": "slurm", "lmp": engine.path, "dialect": engine.dialect,
        "slurm": {"nodes": opts.nodes, "ntasks_per_node": opts.ntasks_per_node, "time": opts.time,
                  "partition": opts.partition, "account": opts.account},
        "stages": [{"run_dir": str(Path(st.run_dir).resolve().relative_to(job_dir)), "deck": st.deck.name + ".in"} for st in stages],
    })
    script = job_dir / "job.sh"
    atomic_write_text(script, text)
    script.chmod(0o755)
    return script


class AdoptRunner(_RunnerBase):
    """A runner that runs nothing: it adopts the finished run a batch job left in
    ``<run_dir>/.running`` for a deck identical to the one it is given (the scene's own path
    rebuilds every deck), with the job's wall time and ranks from the log."""

    name = "job"

    def __init__(self, lmp: str | None = None):
        super().__init__(progress=False)
        self.lmp = lmp if lmp is not None and Path(lmp).exists() else default_binary()
        self._engine = probe_binary(self.lmp)

    @property
    def engine(self) -> Engine:
        return self._engine

    def _stage(self, deck, work, inputs):
        path = Path(work) / f"{deck.name}.in"
        if not path.exists():
            raise InputError(f"{work.parent}: the job holds no staged deck {path.name}; write the job with `granwave deck "
                           "SCENE.toml -o DIR --job slurm` and run it first")
        if path.read_text(encoding="utf-8") != deck.text:
            raise InputError(f"{path}: the staged deck differs from the one granwave builds for this scene now (the scene, "
                           "the packing or granwave changed since the job was written); write the job again")
        log = Path(work) / "log.lammps"
        if not log.exists() or "Total wall time" not in log.read_text(encoding="utf-8", errors="replace"):
            raise InputError(f"{work.parent}: this stage has not finished (no complete log.lammps in {work}); run the job "
                           "(sbatch job.sh, or bash job.sh here) before `granwave analyse`")
        return path

    def _execute(self, deck, work, deck_path, log_path) -> None:
        return None

    def _wall(self, log: str, measured: float) -> float:
        """The log's total wall time (whole seconds), or its loop time where that is longer."""
        from .runners import _loop_time

        times = [float(3600 * int(h) + 60 * int(mi) + int(s)) for h, mi, s in _WALL.findall(log)[-1:]]
        times += [t for t in (_loop_time(log),) if t is not None]
        return max(times) if times else float("nan")

    def _ranks(self, log: str) -> int:
        m = _PROCS.findall(log)
        return int(m[-1]) if m else 1
