"""Run a scene and get its measured result, in one call.

>>> import pathlib, tempfile
>>> from granwave import LatticeSystem, LatticeWave, run
>>> result = run(LatticeWave(LatticeSystem("sc", (3, 3, 40))), out=pathlib.Path(tempfile.mkdtemp()) / "wave")
>>> wave = result.speeds["wave"]
>>> print(f"v_P = {wave.value:.2f} m/s, {wave.rel_error:+.1e} from the theory's {wave.reference:.2f} m/s")
v_P = 218.44 m/s, -3.1e-04 from the theory's 218.51 m/s

``run`` builds the scene's deck, runs it (in-process by default; any runner of
:mod:`granwave.lammps.runners`), and returns the scene's own analysis of the run: a
:class:`granwave.results.SceneResult` whose ``speeds`` map each method to a
:class:`granwave.results.Speed` (value, error, reference, rel_error, wall time).
"""

from __future__ import annotations

import time
from pathlib import Path

from .errors import InputError

__all__ = ["run"]


def run(scene, runner=None, out: str | Path | None = None, label: str | None = None):
    """Run ``scene`` (a :class:`~granwave.scenes.LatticeWave` or :class:`~granwave.scenes.LatticeHooke`)
    with ``runner`` (default in-process, no progress bar) in ``out`` (default
    ``runs/<scene>_<lattice>_<time>``) and return its :class:`~granwave.results.SceneResult`."""
    from .lammps.runners import LibraryRunner

    if not hasattr(scene, "analyse") or not hasattr(scene, "deck"):
        raise InputError(f"scene must be a lattice scene with a deck and an analysis (LatticeWave, LatticeHooke), got {scene!r}")
    name = label or scene.system.lattice
    kind = type(scene).__name__.replace("Lattice", "").lower()
    out = Path(out) if out is not None else Path("runs") / f"{kind}_{name}_{time.strftime('%Y%m%d-%H%M%S')}"
    runner = runner or LibraryRunner(progress=False)
    record = runner.run(scene.deck(f"{kind}_{name}", dialect=runner.engine.dialect), out)
    return scene.analyse(record, label)
