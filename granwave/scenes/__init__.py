"""Scenes: frozen descriptions of what to simulate, and the decks they need."""

from .lattice import LatticeSystem
from .lattice_hooke import LatticeHooke
from .lattice_wave import LatticeWave

__all__ = ["LatticeHooke", "LatticeSystem", "LatticeWave"]
