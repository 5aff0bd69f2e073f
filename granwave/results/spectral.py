"""The spectral ratio's result, one type for a lattice column and a packing column."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

__all__ = ["SpectralResult"]


@dataclass(frozen=True)
class SpectralResult(Mapping):
    """c(f), α(f), Q(f) and the cut-off between receiver pairs of one wave run.

    ``sample``: "lattice" (layer pairs, held against the exact branch) or "packing" (slab pairs);
    ``data``: the JSON the analysis wrote (:func:`granwave.measure.lattice_spectral.lattice_spectral`,
    :func:`granwave.measure.packing_spectral.packing_spectral`); the result reads as that mapping
    (``sp["phase_velocity"]["c"]``) and through the typed views below. Arrays are (nf,) over the
    reported frequencies: ``f`` [Hz], ``c``, ``c_err`` [m/s], ``alpha``, ``alpha_err`` [1/m], ``Q``;
    ``band`` (f_lo, f_hi) [Hz]; ``cutoff_frequency`` [Hz]; ``note`` why nothing was reported, or "".

    >>> sp = SpectralResult("packing", {"phase_velocity": {"f": [6e4, 7e4], "c": [576.0, 560.0]}, "band": [6e4, 7e4]})
    >>> sp.c.tolist(), sp["band"], sp.note
    ([576.0, 560.0], [60000.0, 70000.0], '')
    """

    sample: str
    data: dict = field(repr=False)

    def __post_init__(self) -> None:
        if self.sample not in ("lattice", "packing"):
            raise ValueError(f"sample must be 'lattice' or 'packing', got {self.sample!r}")

    def __getitem__(self, key):
        return self.data[key]

    def __iter__(self):
        return iter(self.data)

    def __len__(self) -> int:
        return len(self.data)

    def _array(self, group: str, key: str) -> np.ndarray:
        return np.asarray(self.data.get(group, {}).get(key, []), dtype=float)

    @property
    def f(self) -> np.ndarray:
        return self._array("phase_velocity", "f")

    @property
    def c(self) -> np.ndarray:
        return self._array("phase_velocity", "c")

    @property
    def c_err(self) -> np.ndarray:
        return self._array("phase_velocity", "c_err")

    @property
    def alpha(self) -> np.ndarray:
        return self._array("attenuation", "alpha")

    @property
    def alpha_err(self) -> np.ndarray:
        return self._array("attenuation", "alpha_err")

    @property
    def Q(self) -> np.ndarray:
        return self._array("attenuation", "Q")

    @property
    def band(self) -> tuple[float, float]:
        lo, hi = self.data.get("band", [float("nan")] * 2)
        return (float("nan") if lo is None else lo, float("nan") if hi is None else hi)

    @property
    def cutoff_frequency(self) -> float:
        return float(self.data.get("cutoff_frequency", float("nan")))

    @property
    def note(self) -> str:
        return self.data.get("note", "")

    def to_json(self) -> dict:
        return {"sample": self.sample, **self.data}

    @classmethod
    def from_json(cls, d: dict) -> "SpectralResult":
        d = dict(d)
        kind = d.pop("sample", None) or ("lattice" if "f_max_theory" in d else "packing")
        return cls(kind, d)
