"""The stages of a scene file as a batch job (issue 13): the decks that ``granwave run`` of the same
scene would run, into the same run directories, so that ``granwave analyse`` can take the usual
path and adopt them (:mod:`granwave.lammps.jobs`).

One scene, one job: a lattice scene or a packing preparation is one deck; a wave on a packing two
(reference and excited), a probe its five or thirteen cases. A packing, its probe and its wave are
separate jobs, each submitted after the one it reads (``sbatch --dependency=afterok:JOBID``):
a probe and a wave are sized by the packing they read.
"""

from __future__ import annotations

from pathlib import Path

from .. import defaults
from ..errors import InputError
from ..lammps.jobs import Stage

__all__ = ["job_stages", "JOB_SCENES"]

JOB_SCENES = ("lattice-wave", "lattice-hooke", "pack", "probe", "wave")


def job_stages(sf, out: Path, engine) -> list[Stage]:
    """The stages of the parsed scene file ``sf`` with its runs under ``out`` (``granwave run``'s
    run directory), rendered for ``engine``."""
    from ..scenefile import single_deck

    out = Path(out)
    if sf.scene in ("lattice-wave", "lattice-hooke", "pack"):
        if sf.scene == "pack":
            from .._atomic import atomic_write_json
            from ..scenes.packing import for_engine
            from .packing import _spec_dict

            spec = for_engine(sf.objects["scene"], engine)
            out.mkdir(parents=True, exist_ok=True)
            atomic_write_json(out / "spec.json", _spec_dict(spec))
            return [Stage(out, spec.deck("pack", dialect=engine.dialect))]
        return [Stage(out, single_deck(sf, engine.dialect))]
    st = sf.objects.get("settings", {})
    if sf.scene == "probe":
        from .probe import probe_decks

        _, decks, restart = probe_decks(Path(st["pack_dir"]), st.get("strain", defaults.PROBE_STRAIN), engine)
        return [Stage(out / d.name, d, restart) for d in decks.values()]
    if sf.scene == "wave":
        from ..scenes.random_wave import RUNS
        from .packing import check_restart_engine, load_spec
        from .wave import plan_wave

        pack_dir = Path(st["pack_dir"])
        plan = plan_wave(pack_dir, st.get("velocity", defaults.WAVE_KICK), wavelet_frequency=st.get("wavelet_frequency"),
                         polarization=st.get("polarization", "P"))
        check_restart_engine(load_spec(pack_dir)[1], engine, pack_dir)
        restart = {"packing.restart": (pack_dir / "packing.restart").read_bytes()}
        return [Stage(out / run, plan.spec.deck(run, engine.dialect), restart) for run in RUNS]
    raise InputError(f"scene {sf.scene!r} has no batch job: --job applies to {', '.join(JOB_SCENES)} (a study runs "
                     "many scenes; write one job per scene)")
