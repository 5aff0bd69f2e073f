"""Contact laws and their tangent stiffnesses (SI units throughout).

Three laws, one object each; the same objects later write the LAMMPS
coefficients, so theory and simulation share one set of numbers:

- :class:`LinearSpring`: the thesis' mass-spring model. A fixed spring
  between neighbours that carries tension as well as compression; no
  confinement (its stiffness is the same at any load).
- :class:`Hooke`: a one-sided linear contact (force k_n δ for overlap δ > 0,
  nothing in tension); it must be held closed by a confining pre-compression.
- :class:`HertzMindlin`: Hertz normal force F = (4/3) E* √R* δ^{3/2} with
  Mindlin's tangential stiffness at zero tangential load,
  k_n = 2 E* a, k_t = 8 G* a, a = √(R* δ) (contact radius), where
  1/E* = Σ (1-ν²)/E, 1/G* = Σ (2-ν)/G, 1/R* = 1/r_i + 1/r_j. For identical
  spheres k_n = 2Ga/(1-ν) and k_t = 4Ga/(2-ν) (Duffy & Mindlin 1957).
  2D lattices use the same sphere law, as LAMMPS does for 2D granular runs.

A law evaluated at a load gives a :class:`ContactState`: the tangent
stiffnesses and the preload. :func:`confine` finds the state and the
compressed lattice spacing for an isotropic confining pressure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from . import _checks
from .errors import InputError
from .lattice import Lattice

__all__ = ["ContactState", "LinearSpring", "Hooke", "HertzMindlin", "ContactLaw", "confine"]


@dataclass(frozen=True)
class ContactState:
    """Linearised state of one contact.

    ``k_n``, ``k_t``: normal and tangential tangent stiffness [N/m];
    ``force``: compressive normal force carried in the reference state [N]
    (0 for an unloaded spring); ``overlap``: δ = 2r - l [m] (0 for springs).

    >>> LinearSpring(1e5).state()
    ContactState(k_n=100000.0, k_t=0.0, force=0.0, overlap=0.0)
    """

    k_n: float
    k_t: float = 0.0
    force: float = 0.0
    overlap: float = 0.0

    def __post_init__(self) -> None:
        _checks.positive("k_n", self.k_n, "N/m")
        _checks.non_negative("k_t", self.k_t, "N/m")
        _checks.non_negative("force", self.force, "N")
        _checks.non_negative("overlap", self.overlap, "m")

    @property
    def frictional(self) -> bool:
        """True when tangential stiffness (hence rotational DOFs) matters."""
        return self.k_t > 0.0


@dataclass(frozen=True)
class LinearSpring:
    """Tension-capable linear spring, k_n [N/m], optional tangential k_t [N/m].

    >>> LinearSpring(1e5, 3e4).tension, LinearSpring(1e5, 3e4).state().k_t
    (True, 30000.0)
    """

    k_n: float = 1e5
    k_t: float = 0.0

    tension: ClassVar[bool] = True
    name: ClassVar[str] = "spring"

    def __post_init__(self) -> None:
        _checks.positive("k_n", self.k_n, "N/m")
        _checks.non_negative("k_t", self.k_t, "N/m")

    def state(self) -> ContactState:
        """The (load-independent) contact state."""
        return ContactState(self.k_n, self.k_t)


@dataclass(frozen=True)
class Hooke:
    """One-sided linear contact: normal force k_n δ [N/m × m], tangential k_t [N/m].

    >>> Hooke(1e5).tension, Hooke(1e5).name
    (False, 'hooke')
    """

    k_n: float = 1e5
    k_t: float = 0.0

    tension: ClassVar[bool] = False
    name: ClassVar[str] = "hooke"

    def __post_init__(self) -> None:
        _checks.positive("k_n", self.k_n, "N/m")
        _checks.non_negative("k_t", self.k_t, "N/m")

    def force(self, overlap: float, radius: float) -> float:
        """Normal force at overlap δ [m], N (``radius`` unused; same signature as Hertz)."""
        return self.k_n * overlap

    def overlap_for_force(self, force: float, radius: float) -> float:
        """Overlap δ [m] that carries the normal force ``force`` [N]."""
        return force / self.k_n

    def state_at_overlap(self, overlap: float, radius: float) -> ContactState:
        """Tangent state at overlap δ [m]."""
        d = _checks.positive("overlap", overlap, "m")
        return ContactState(self.k_n, self.k_t, self.force(d, radius), d)


@dataclass(frozen=True)
class HertzMindlin:
    """Hertz–Mindlin contact between identical spheres.

    ``youngs_modulus`` E [Pa], ``poisson_ratio`` ν in (-1, 0.5). Defaults: glass.

    >>> glass = HertzMindlin(59e9, 0.2)
    >>> round(glass.shear_modulus / 1e9, 3)                       # G = E / 2(1 + ν) [GPa]
    24.583
    """

    youngs_modulus: float = 59e9
    poisson_ratio: float = 0.2

    tension: ClassVar[bool] = False
    name: ClassVar[str] = "hertz"

    def __post_init__(self) -> None:
        _checks.positive("youngs_modulus", self.youngs_modulus, "Pa")
        _checks.in_open_interval("poisson_ratio", self.poisson_ratio, -1.0, 0.5)

    @property
    def shear_modulus(self) -> float:
        """G = E / (2(1+ν)), Pa."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def effective_modulus(self) -> float:
        """E* = E / (2(1-ν²)) for two identical spheres, Pa."""
        return self.youngs_modulus / (2.0 * (1.0 - self.poisson_ratio**2))

    @property
    def effective_shear_modulus(self) -> float:
        """G* = G / (2(2-ν)) for two identical spheres, Pa."""
        return self.shear_modulus / (2.0 * (2.0 - self.poisson_ratio))

    @staticmethod
    def effective_radius(radius: float) -> float:
        """R* = r/2 for two identical spheres, m."""
        return 0.5 * radius

    def force(self, overlap: float, radius: float) -> float:
        """Normal force (4/3) E* √R* δ^{3/2}, N."""
        return 4.0 / 3.0 * self.effective_modulus * math.sqrt(self.effective_radius(radius)) * overlap**1.5

    def overlap_for_force(self, force: float, radius: float) -> float:
        """Overlap δ [m] that carries the normal force ``force`` [N]."""
        c = 4.0 / 3.0 * self.effective_modulus * math.sqrt(self.effective_radius(radius))
        return (force / c) ** (2.0 / 3.0)

    def state_at_overlap(self, overlap: float, radius: float) -> ContactState:
        """Tangent stiffnesses k_n = 2E*a, k_t = 8G*a at overlap δ [m], a = √(R*δ)."""
        d = _checks.positive("overlap", overlap, "m")
        _checks.positive("radius", radius, "m")
        a = math.sqrt(self.effective_radius(radius) * d)
        return ContactState(
            2.0 * self.effective_modulus * a,
            8.0 * self.effective_shear_modulus * a,
            self.force(d, radius),
            d,
        )

    def gran_coefficients(self) -> tuple[float, float]:
        """(Kn, Kt) of LAMMPS ``gran/hertz/history``: Kn = (4/3)E*, Kt = 8G*, so that the
        engine's k_n = 2E*a and k_t = 8G*a match :meth:`state_at_overlap`, Pa."""
        return 4.0 / 3.0 * self.effective_modulus, 8.0 * self.effective_shear_modulus

    def rayleigh_time(self, radius: float, density: float) -> float:
        """Rayleigh time step T_R = π r √(ρ/G) / (0.1631 ν + 0.8766), s."""
        nu = self.poisson_ratio
        return math.pi * radius * math.sqrt(density / self.shear_modulus) / (0.1631 * nu + 0.8766)


ContactLaw = LinearSpring | Hooke | HertzMindlin

DEFAULT_HERTZ_PRESSURE = 2e5
"""Confining pressure [Pa] of a Hertz–Mindlin lattice when none is given (the thesis' 2 bar)."""

CONTACT_LAWS = {"spring": LinearSpring, "hooke": Hooke, "hertz": HertzMindlin}


def _refuse_load(what: str) -> None:
    raise InputError(
        f"{what}: the linear spring contact (tension-capable mass-spring lattice) takes no "
        "confining load; choose the 'hooke' or 'hertz' contact to confine the lattice"
    )


def confine(
    lattice: Lattice,
    law: ContactLaw,
    *,
    pressure: float | None = None,
    force: float | None = None,
    overlap: float | None = None,
) -> tuple[Lattice, ContactState]:
    """Compress ``lattice`` isotropically and linearise ``law`` about that state.

    Exactly one load is given: an isotropic ``pressure`` p [Pa], a normal
    contact ``force`` [N] or an ``overlap`` δ [m]. A :class:`LinearSpring`
    takes none and is returned as it is. The compressed spacing is
    l = 2r - δ; the pressure is solved self-consistently with the compressed
    cell, p = Z l F(δ) / (2 d V(l)).

    Returns the compressed lattice and the contact state.

    >>> from granwave import Lattice
    >>> fcc, state = confine(Lattice("fcc", radius=1e-3, density=2500.0), HertzMindlin(59e9, 0.2), pressure=2e5)
    >>> f"{state.force:.4f} N, overlap {state.overlap * 1e9:.1f} nm"
    '0.2827 N, overlap 456.6 nm'
    """
    given = {k: v for k, v in (("pressure", pressure), ("force", force), ("overlap", overlap)) if v is not None}
    if isinstance(law, LinearSpring):
        if given:
            _refuse_load(next(iter(given)))
        return lattice.with_spacing(2.0 * lattice.radius), law.state()
    if len(given) != 1:
        raise InputError(
            f"the {law.name} contact must be held closed by exactly one load "
            f"(pressure [Pa], force [N] or overlap [m]); got {sorted(given) or 'none'}"
        )
    r = lattice.radius
    if overlap is not None:
        d = _checks.positive("overlap", overlap, "m")
    elif force is not None:
        d = law.overlap_for_force(_checks.positive("force", force, "N"), r)
    else:
        p = _checks.positive("pressure", pressure, "Pa")

        def residual(delta: float) -> float:
            return lattice.with_spacing(2.0 * r - delta).pressure_from_force(law.force(delta, r)) - p

        from scipy.optimize import brentq  # noqa: PLC0415 (scipy.optimize costs 0.2 s to import)

        d0 = law.overlap_for_force(lattice.force_from_pressure(p), r)
        hi = min(4.0 * d0, 0.5 * r)
        if residual(hi) < 0.0:
            raise InputError(
                f"pressure {p:g} Pa would need an overlap above half the radius ({0.5 * r:g} m) "
                f"with the {law.name} contact; lower the pressure or stiffen the contact"
            )
        d = brentq(residual, 0.0, hi, xtol=1e-16 * r, rtol=1e-14)
    if d >= r:
        raise InputError(f"overlap {d:g} m is not smaller than the radius {r:g} m")
    return lattice.with_spacing(2.0 * r - d), law.state_at_overlap(d, r)
