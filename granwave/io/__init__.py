"""Readers of what LAMMPS writes: per-layer chunk averages, per-particle dumps, records."""

from .chunks import LayerSeries, read_ave_chunk
from .dump import ParticleSeries, read_dump
from .records import read_record

__all__ = ["LayerSeries", "read_ave_chunk", "ParticleSeries", "read_dump", "read_record"]
