"""Hooke's law for the lattice compression scene (thesis eq. 3.19 / 4.5):
M = F l / (A Δl), F the extra top force [N], l the bottom-to-top centre
distance [m], A the cross-section [m²] (thesis eq. 4.6: the sideways period,
(l_e1 + 2r)(l_e2 + 2r) for the cubic lattices), Δl its shortening [m]."""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass

from ..errors import ReadError

__all__ = ["HookeResult", "hooke_modulus"]


@dataclass(frozen=True)
class HookeResult:
    """``M`` [Pa]; ``force`` [N], ``length`` l [m], ``area`` A [m²], ``dl`` Δl [m];
    ``steps`` to rest, ``kinetic`` final kinetic energy [J], ``relaxed``."""

    M: float
    force: float
    length: float
    area: float
    dl: float
    steps: int
    kinetic: float
    relaxed: bool

    def v_P(self, rho_bulk: float) -> float:
        """√(M / ρ_bulk), m/s."""
        return math.sqrt(self.M / rho_bulk)


def hooke_modulus(result_file: str | os.PathLike, meta: dict) -> HookeResult:
    """M from a Hooke scene's result file and its deck facts (``force``,
    ``length``, ``area``, ``rest_threshold``, ``steps_limit``)."""
    try:
        text = open(result_file, encoding="utf-8").read()
    except OSError as exc:
        raise ReadError(f"cannot read Hooke result {result_file}: {exc}") from exc
    m = re.search(r"step (\d+) ke (\S+) dl (\S+) force (\S+)", text)
    if not m:
        raise ReadError(f"{result_file} is not a Hooke result line")
    steps, ke, dl = int(m.group(1)), float(m.group(2)), float(m.group(3))
    F, l, A = float(meta["force"]), float(meta["length"]), float(meta["area"])
    relaxed = steps < int(meta["steps_limit"])
    if dl == 0.0 or not math.isfinite(dl):
        raise ReadError(f"{result_file}: the top layer did not move (dl = {dl}); no modulus")
    return HookeResult(F * l / (A * dl), F, l, A, dl, steps, ke, relaxed)
