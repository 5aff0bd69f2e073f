"""One analytical summary per lattice: geometry, moduli, speeds, checks.

:func:`lattice_report` ties the lattice, the contact law (linearised at its
confining load) and both theories together; the command line and
``validation/theory`` print it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..contact import ContactLaw, ContactState, confine
from ..lattice import Lattice
from ..thesis import THESIS_LATTICE_PARAMETERS
from .dispersion import Dispersion, dispersion
from .stiffness import modulus_along, stiffness_tensor, voigt, wave_speeds

__all__ = ["TheoryReport", "lattice_report", "state_report", "THESIS_PARAMETERS"]

THESIS_PARAMETERS = {k: THESIS_LATTICE_PARAMETERS[k] for k in ("radius", "density", "k_n")}
"""Thesis Table 4.3: r = 1 mm, ρ = 2000 kg/m³, k = 1e5 N/m, frictionless."""


@dataclass(frozen=True)
class TheoryReport:
    """Analytical reference values of one lattice (all SI).

    Geometry: ``radius`` [m], ``spacing`` l [m], ``Z``, ``volume_fraction``,
    ``rho_bulk`` [kg/m³], ``mass`` [kg]. Contact: ``k_n``, ``k_t`` [N/m],
    ``contact_force`` [N], ``overlap`` [m], ``pressure`` [Pa]. Along the unit
    ``direction``: ``M_affine = C_dddd`` [Pa] (virtual displacement, the
    thesis' M), wave moduli ``M = ρ v_P²`` and ``G = ρ v_S²`` [Pa] and speeds
    ``v_P``, ``v_S`` (slowest shear), ``v_S_all`` [m/s] from the Christoffel
    matrix; ``v_P_dispersion`` [m/s], the dispersion's small-k slope.
    ``C_voigt`` (3×3 or 6×6) [Pa]. Frequencies: ``omega_max`` [rad/s] of the
    P branch up to ``k_max``; ``t_c = π√(m/k_n)`` [s] and, for the chain-like
    lattices along their axis, ``omega_max_chain = 2π/t_c``. ``k_min``,
    ``k_max`` [rad/m] for ``n_layers`` layers (on the layer axis only).
    """

    lattice: str
    title: str
    dim: int
    contact: str
    radius: float
    density: float
    spacing: float
    Z: int
    volume_fraction: float
    rho_bulk: float
    mass: float
    k_n: float
    k_t: float
    contact_force: float
    overlap: float
    pressure: float
    direction: tuple[float, ...]
    M_affine: float
    M: float
    G: float
    v_P: float
    v_S: float
    v_S_all: tuple[float, ...]
    v_P_dispersion: float
    C_voigt: tuple[tuple[float, ...], ...]
    omega_max: float
    t_c: float
    omega_max_chain: float | None
    n_layers: int
    k_min: float | None
    k_max: float | None

    def to_dict(self) -> dict:
        """Plain JSON-ready dictionary."""
        return asdict(self)


def lattice_report(
    lattice: Lattice,
    law: ContactLaw,
    *,
    pressure: float | None = None,
    force: float | None = None,
    overlap: float | None = None,
    direction=None,
    n_layers: int = 200,
) -> tuple[TheoryReport, Dispersion]:
    """Analytical report and dispersion of ``lattice`` with contact ``law``.

    The load (``pressure`` [Pa], ``force`` [N] or ``overlap`` [m]) is only
    for the one-sided laws; see :func:`granwave.contact.confine`.
    """
    lat, state = confine(lattice, law, pressure=pressure, force=force, overlap=overlap)
    return state_report(lat, state, law.name, direction=direction, n_layers=n_layers)


def state_report(
    lat: Lattice, state: ContactState, contact: str, *, direction=None, n_layers: int = 200
) -> tuple[TheoryReport, Dispersion]:
    """Report for a lattice at its working spacing with contacts linearised in ``state``."""
    C = stiffness_tensor(lat, state)
    ws = wave_speeds(lat, state, direction)
    disp = dispersion(lat, state, ws.direction, n_layers=n_layers)
    t_c = math.pi * math.sqrt(lat.mass / state.k_n)
    on_axis = bool(np.isclose(abs(ws.direction[-1]), 1.0))
    chain = 2.0 * math.pi / t_c if (lat.kind.chain_like and on_axis) else None
    report = TheoryReport(
        lattice=lat.name,
        title=lat.kind.title,
        dim=lat.dim,
        contact=contact,
        radius=lat.radius,
        density=lat.density,
        spacing=lat.spacing,
        Z=lat.coordination,
        volume_fraction=lat.volume_fraction,
        rho_bulk=lat.rho_bulk,
        mass=lat.mass,
        k_n=state.k_n,
        k_t=state.k_t,
        contact_force=state.force,
        overlap=state.overlap,
        pressure=lat.pressure_from_force(state.force),
        direction=tuple(float(x) for x in ws.direction),
        M_affine=modulus_along(C, ws.direction),
        M=ws.M,
        G=ws.G,
        v_P=ws.v_P,
        v_S=float(ws.v_S[0]),
        v_S_all=tuple(float(v) for v in ws.v_S),
        v_P_dispersion=disp.v_P,
        C_voigt=tuple(tuple(float(x) for x in row) for row in voigt(C)),
        omega_max=disp.omega_max_P,
        t_c=t_c,
        omega_max_chain=chain,
        n_layers=n_layers,
        k_min=disp.k_min,
        k_max=disp.k_max,
    )
    return report, disp
