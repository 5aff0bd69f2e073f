"""The committed reference decks in ``lammps_inputs/``: the thesis' lattice scenes
(wave and Hooke, every lattice, thesis size and parameters) and the confined
Hertz–Mindlin FCC glass lattice. ``granwave decks`` rewrites them;
``granwave decks --check`` (and a test) fails when they are stale."""

from __future__ import annotations

import os
from pathlib import Path

from .._atomic import atomic_write_text
from ..contact import HertzMindlin
from ..lattice import LATTICES
from ..scenes.lattice import LatticeSystem
from ..scenes.lattice_hooke import LatticeHooke
from ..scenes.lattice_wave import LatticeWave

__all__ = ["reference_scenes", "write_reference_decks", "stale_reference_decks"]


def reference_scenes() -> dict[str, LatticeWave | LatticeHooke]:
    """Deck name → scene."""
    scenes: dict[str, LatticeWave | LatticeHooke] = {}
    for name in LATTICES:
        system = LatticeSystem(name)
        scenes[f"wave_{name}"] = LatticeWave(system, probes=True)  # a reference deck keeps the probe dump
        scenes[f"hooke_{name}"] = LatticeHooke(system)
    glass = LatticeSystem("fcc", radius=1e-3, density=2500.0, contact=HertzMindlin(59e9, 0.2), pressure=2e5, friction=0.3)
    scenes["wave_fcc_hertz"] = LatticeWave(glass, velocity=1e-3, probes=True)  # 0.4 % of the static contact strain
    scenes["hooke_fcc_hertz"] = LatticeHooke(glass)
    return scenes


def _texts() -> dict[str, str]:
    return {f"{k}.in": s.deck(k).text for k, s in reference_scenes().items()}


def write_reference_decks(directory: str | os.PathLike) -> list[Path]:
    """Write every reference deck into ``directory``; returns the paths."""
    out = []
    for fname, text in _texts().items():
        out.append(atomic_write_text(Path(directory) / fname, text))
    return out


def stale_reference_decks(directory: str | os.PathLike) -> list[str]:
    """Names of the decks in ``directory`` that are missing or differ from a fresh build."""
    d = Path(directory)
    stale = []
    for fname, text in _texts().items():
        p = d / fname
        if not p.exists() or p.read_text(encoding="utf-8") != text:
            stale.append(fname)
    return stale
