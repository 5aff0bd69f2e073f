"""``granwave show DIR``: the result of any finished run directory, as the command that wrote it
printed it; and the printers every command shares (one per result type).

>>> from granwave.cli import main
>>> import tempfile
>>> main(["show", tempfile.mkdtemp()])                       # not a run directory: exit 2   # doctest: +SKIP
2
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .. import __version__
from ._common import emit, write_json

HELP = {"show": "print the result of a finished run directory (lattice run, packing, probe, wave, study)"}


def add_show(p: argparse.ArgumentParser) -> None:
    """The directory and ``--json``."""
    p.add_argument("run_dir", metavar="DIR", help="a directory written by simulate, pack, probe, wave, run or study")
    p.add_argument("--json", action="store_true", help="print the result as JSON")


def run_show(args: argparse.Namespace) -> int:
    """Read DIR back (:func:`granwave.load`; a directory that holds no finished result is refused,
    exit 2) and print it."""
    from ..api import load

    print_result(load(args.run_dir), args.json)
    return 0


def print_result(result: Any, as_json: bool, **extra: Any) -> None:
    """Print ``result`` (any :mod:`granwave.results` type) as its command does: a table with units,
    or (``as_json``) its JSON; ``extra`` keys are added to a packing's or probe's summary."""
    from ..results import PackingResult, ProbeResult, SceneResult, StudyResult, WaveResult

    printer = {SceneResult: _lattice, PackingResult: _packing, ProbeResult: _probe, WaveResult: _wave,
               StudyResult: _study}[type(result)]
    printer(result, as_json, **extra)


def _lattice(result: Any, as_json: bool) -> None:
    from ..results import format_speeds

    rows, sp, record = result.rows(), result.spectral, result.record
    if as_json:
        write_json({"rows": rows, **sp.to_json()} if sp else rows, True)
        return
    pols = {s.polarization for s in result.speeds.values()}
    print(f"granwave {__version__}: {result.scene.removeprefix('lattice-')} scene, {result.sample}; rel_error against the "
          f"analytical long-wave {'v_P' if pols == {'P'} else 'v_S of the kick polarization' if pols == {'S'} else 'speeds'}")
    print(format_speeds(rows))
    if sp:
        _lattice_spectral(sp)
    if "ranks" in record:
        ranks = record["ranks"]
        print(f"run directory {result.path} ({record['runner']}, {ranks} rank{'s' if ranks > 1 else ''}, {record['steps']} steps, "
              f"LAMMPS loop {record['loop_s'] or float('nan'):.3g} s)")
    else:
        print(f"run directory {result.path}")


def _lattice_spectral(sp: Any) -> None:
    """One line: c(f) against the exact ω/k, the cut-off against its reference, the attenuation's noise."""
    lo, hi = sp["band_fraction_of_f_max"]
    print(f"spectral ratio between layer pairs: c(f) within {sp['max_rel_error']:.2e} of the exact omega/k over "
          f"{sp['band'][0] / 1e3:.4g}-{sp['band'][1] / 1e3:.4g} kHz ({lo:.2f}-{hi:.2f} f_max); cut-off "
          f"{sp['cutoff_frequency'] / 1e3:.4g} kHz vs the {sp['cutoff_reference_kind']} {sp['cutoff_reference'] / 1e3:.4g} kHz "
          f"({sp['cutoff_rel_error']:+.2%}); attenuation within its noise at {sp['alpha_within_noise']:.0%} of the band")


def _packing(result: Any, as_json: bool, **extra: Any) -> None:
    from ..measure.packing import THESIS_TABLE_5_5

    emit({**result.summary(), "run_dir": str(result.path), **extra, "thesis_table_5_5": THESIS_TABLE_5_5}, as_json)


def _probe(result: Any, as_json: bool) -> None:
    from ..results import format_packing_speeds

    summary = {**result.summary(), "run_dir": str(result.path)}
    if as_json:
        emit(summary, True)
        return
    print(format_packing_speeds(summary.pop("rows")))
    emit(summary, False)


def _wave(result: Any, as_json: bool) -> None:
    from ..results import format_packing_speeds

    if as_json:
        write_json({**result.summary(), "run_dir": str(result.path)}, True)
        return
    rec = result.record
    print(f"long-wave reference: {rec['speed_estimate']:.5g} m/s from {rec['speed_estimate_from']}; "
          f"record {rec['duration_s'] * 1e6:.4g} us = {rec['duration_s'] / rec['lowest_mode_period_s']:.3g} periods of k1")
    print(format_packing_speeds(result.rows()))
    for m in result.modes:
        print(f"mode {m['m']}: f = {m['f'] / 1e3:.4g} kHz, c = {m['c']:.5g} +- {m['c_err']:.2g} m/s, "
              f"{m['periods']:.3g} periods{'' if m['used'] else ' (not in the low-k fit)'}")
    sp = result.spectral
    if sp and sp.get("note"):
        print(f"spectral ratio: {sp['note']}")
    elif sp:
        pv = sp["phase_velocity"]
        print(f"spectral ratio between slabs: c(f) over {sp['band'][0] / 1e3:.4g}-{sp['band'][1] / 1e3:.4g} kHz, "
              f"{min(pv['c']):.4g}-{max(pv['c']):.4g} m/s; cut-off {sp['cutoff_frequency'] / 1e3:.4g} kHz at "
              f"{sp['cutoff_height'] * 1e3:.3g} mm from the bin")
    print(f"run directory {result.path}")


def _study(result: Any, as_json: bool) -> None:
    md = Path(result.path) / "summary.md" if result.path else None
    if as_json:
        write_json({k: v for k, v in result.to_json().items() if k != "samples"}, True)
    elif md is not None and md.exists():
        print(md.read_text(encoding="utf-8"))
    else:
        emit({k: v for k, v in result.summary.items() if k not in ("samples", "rows", "points")}, False)
        for r in result.rows():
            print("  " + "  ".join(f"{k} {v:.5g}" if isinstance(v, float) else f"{k} {v}" for k, v in r.items()
                                  if not isinstance(v, (dict, list))))
