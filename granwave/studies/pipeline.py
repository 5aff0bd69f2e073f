"""The per-sample steps the packing studies share: the runner of a study, and a packing's probe and
waves, timed per stage (pressure, size and calibration studies)."""

from __future__ import annotations

import time
from pathlib import Path

from ..defaults import WAVE_KICK
from ..lammps.runners import BinaryRunner, MpiRunner
from ..measure.sample import probe_packing
from ..measure.sample import wave_packing

__all__ = ["study_runner", "probe_and_waves"]


def study_runner(ranks: int):
    """The runner of a study's preparations and waves: ``ranks`` MPI ranks, or one binary process."""
    return MpiRunner(ranks) if ranks > 1 else BinaryRunner()


def probe_and_waves(pack_dir: Path, out: Path, runner, polarizations=("P", "S"), velocity: float = WAVE_KICK,
                    walls: dict | None = None):
    """The probe of the packing in ``pack_dir`` (C33 and C55: 5 one-rank cases side by side) into
    ``out``/probe, then its wave of each polarization into ``out``/wave (P) and ``out``/wave_S, each
    record sized by the probe's speed of that polarization. Returns (probe, {polarization: wave});
    ``walls`` (if given) gets each stage's wall time [s] under "probe" and "wave P", "wave S"."""
    walls = {} if walls is None else walls
    t0 = time.perf_counter()
    probe = probe_packing(pack_dir, out / "probe", runner=BinaryRunner(progress=False), columns=("z", "xz"))
    walls["probe"] = walls.get("probe", 0.0) + time.perf_counter() - t0
    ref = {"P": probe.speeds["probe"].value, "S": probe.speeds["probe-shear"].value}
    waves = {}
    for pol in polarizations:
        t0 = time.perf_counter()
        waves[pol] = wave_packing(pack_dir, out / ("wave" if pol == "P" else f"wave_{pol}"), velocity, runner, plot=False,
                                  speed=ref[pol], speed_from="probe", polarization=pol)
        walls[f"wave {pol}"] = walls.get(f"wave {pol}", 0.0) + time.perf_counter() - t0
    return probe, waves
