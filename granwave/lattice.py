"""Geometry of the regular lattices: contact normals, cells, finite samples.

Every lattice is set in the frame granwave simulates it in: the layers are
normal to the *last* axis (y in 2D, z in 3D), which is the default
propagation axis, and the sideways axes are periodic in a finite sample.

=============  ===  ==  ================  ====================  ==============
name           dim  Z   layer spacing h   volume per particle   ψ
=============  ===  ==  ================  ====================  ==============
square         2    4   l                 l²                    π/4
hexagonal      2    6   (√3/2) l          (√3/2) l²             π/(2√3)
sc             3    6   l                 l³                    π/6
bcc            3    8   l/√3              (4/(3√3)) l³          √3π/8
fcc            3    12  l/√2              l³/√2                 π/(3√2)
=============  ===  ==  ================  ====================  ==============

``l`` is the centre-to-centre distance of touching neighbours (2r unless the
contacts are compressed). 2D particles are disks of unit thickness (1 m):
areas, masses and moduli are per metre of thickness, so M and G come out in
Pa and ρ_bulk in kg/m³. BCC uses its cubic axes; FCC is turned by 45° about
the z axis, so that each (001) layer is a square net of spacing l aligned with
x and y (the conventional cubic axes are then x ± y).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _checks

__all__ = ["LATTICES", "Lattice", "LatticeKind", "lattice_kind", "sample_positions", "Sample", "sphere_volume"]


def sphere_volume(radius):
    """(4/3) π r³ [m³] (r a float or an array)."""
    return 4.0 / 3.0 * math.pi * radius**3


@dataclass(frozen=True)
class LatticeKind:
    """A lattice type, independent of particle size.

    ``normals`` are the Z unit contact normals (tuples, so the object is
    hashable); ``cell_factor`` and ``layer_factor`` give the volume per
    particle ``cell_factor * l**dim`` and the layer spacing along the last
    axis ``layer_factor * l``.
    """

    name: str
    title: str
    dim: int
    normals: tuple[tuple[float, ...], ...]
    cell_factor: float
    layer_factor: float
    chain_like: bool  # only the two axial contacts couple a longitudinal wave along the last axis

    @property
    def coordination(self) -> int:
        """Coordination number Z."""
        return len(self.normals)

    def normals_array(self) -> np.ndarray:
        """Contact normals, shape (Z, dim), unit vectors."""
        return np.array(self.normals, dtype=float)


def _square() -> LatticeKind:
    n = ((1, 0), (0, 1), (-1, 0), (0, -1))
    return LatticeKind("square", "2D square", 2, n, 1.0, 1.0, True)


def _hexagonal() -> LatticeKind:
    s = math.sqrt(3.0) / 2.0
    n = ((1.0, 0.0), (0.5, s), (-0.5, s), (-1.0, 0.0), (-0.5, -s), (0.5, -s))
    return LatticeKind("hexagonal", "2D hexagonal", 2, n, s, s, False)


def _sc() -> LatticeKind:
    n = tuple(
        tuple(float(s) * (i == j) for j in range(3)) for i in range(3) for s in (1, -1)
    )
    return LatticeKind("sc", "3D simple cubic", 3, n, 1.0, 1.0, True)


def _bcc() -> LatticeKind:
    c = 1.0 / math.sqrt(3.0)
    n = tuple((sx * c, sy * c, sz * c) for sx in (1, -1) for sy in (1, -1) for sz in (1, -1))
    return LatticeKind("bcc", "3D body-centred cubic", 3, n, 4.0 / (3.0 * math.sqrt(3.0)), c, False)


def _fcc() -> LatticeKind:
    c = 1.0 / math.sqrt(2.0)
    inplane = ((1.0, 0.0, 0.0), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, -1.0, 0.0))
    out = tuple((sx * 0.5, sy * 0.5, sz * c) for sx in (1, -1) for sy in (1, -1) for sz in (1, -1))
    return LatticeKind("fcc", "3D face-centred cubic", 3, inplane + out, c, c, False)


LATTICES: dict[str, LatticeKind] = {k.name: k for k in (_square(), _hexagonal(), _sc(), _bcc(), _fcc())}
"""All lattice kinds by name."""


def lattice_kind(name: str) -> LatticeKind:
    """The lattice kind called ``name``; an :class:`InputError` lists the valid names."""
    return LATTICES[_checks.choice("lattice", name, LATTICES)]


@dataclass(frozen=True)
class Lattice:
    """A lattice of identical particles.

    Parameters (SI): ``name`` (one of :data:`LATTICES`), ``radius`` r [m],
    ``density`` ρ of the particle material [kg/m³], ``spacing`` l, the
    centre distance of neighbours [m] (default 2r; smaller when contacts are
    compressed, larger only for springs that need no overlap).

    >>> sc = Lattice("sc", radius=1e-3, density=2000.0)
    >>> sc.coordination, round(sc.volume_fraction, 4), round(sc.rho_bulk, 1)     # Z, ψ = π/6, ψ ρ [kg/m³]
    (6, 0.5236, 1047.2)
    """

    name: str = "sc"
    radius: float = 1e-3
    density: float = 2000.0
    spacing: float | None = None

    def __post_init__(self) -> None:
        lattice_kind(self.name)
        object.__setattr__(self, "radius", _checks.positive("radius", self.radius, "m"))
        object.__setattr__(self, "density", _checks.positive("density", self.density, "kg/m^3"))
        if self.spacing is None:
            object.__setattr__(self, "spacing", 2.0 * self.radius)
        else:
            object.__setattr__(self, "spacing", _checks.positive("spacing", self.spacing, "m"))

    # --- kind -------------------------------------------------------------
    @property
    def kind(self) -> LatticeKind:
        return LATTICES[self.name]

    @property
    def dim(self) -> int:
        return self.kind.dim

    @property
    def coordination(self) -> int:
        """Coordination number Z."""
        return self.kind.coordination

    @property
    def normals(self) -> np.ndarray:
        """Unit contact normals, shape (Z, dim)."""
        return self.kind.normals_array()

    @property
    def branch_vectors(self) -> np.ndarray:
        """Branch vectors l_b = l n to all Z neighbours, shape (Z, dim), m."""
        return self.spacing * self.normals

    # --- geometry ---------------------------------------------------------
    @property
    def cell_volume(self) -> float:
        """Volume of the one-particle cell, m³ (2D: area × 1 m)."""
        return self.kind.cell_factor * self.spacing**self.dim

    @property
    def layer_spacing(self) -> float:
        """Distance between layers along the last axis, m."""
        return self.kind.layer_factor * self.spacing

    @property
    def particle_volume(self) -> float:
        """Particle volume, m³ (2D: disk area × 1 m)."""
        r = self.radius
        return math.pi * r**2 if self.dim == 2 else sphere_volume(r)

    @property
    def mass(self) -> float:
        """Particle mass, kg (2D: per metre of thickness)."""
        return self.density * self.particle_volume

    @property
    def inertia(self) -> float:
        """Moment of inertia about a centre axis, kg m² (disk ½mr², sphere ⅖mr²)."""
        f = 0.5 if self.dim == 2 else 0.4
        return f * self.mass * self.radius**2

    @property
    def volume_fraction(self) -> float:
        """Solid volume fraction ψ (may exceed the touching value when compressed)."""
        return self.particle_volume / self.cell_volume

    @property
    def rho_bulk(self) -> float:
        """Bulk density ψ ρ, kg/m³."""
        return self.mass / self.cell_volume

    def with_spacing(self, spacing: float) -> "Lattice":
        """The same lattice with another centre distance l."""
        return Lattice(self.name, self.radius, self.density, spacing)

    def pressure_from_force(self, force: float) -> float:
        """Isotropic pressure, Pa, when every contact carries the compressive
        normal force ``force`` [N]: p = Z l f / (2 d V)."""
        return self.coordination * self.spacing * force / (2.0 * self.dim * self.cell_volume)

    def force_from_pressure(self, pressure: float) -> float:
        """Inverse of :meth:`pressure_from_force` at this spacing, N."""
        return 2.0 * self.dim * self.cell_volume * pressure / (self.coordination * self.spacing)


@dataclass(frozen=True)
class Sample:
    """A finite lattice sample.

    ``positions`` (N, dim) m, particle centres, ordered layer by layer along
    the last axis; ``layer`` (N,) the layer index 0..n_layers-1 of each
    particle; ``box`` (dim,) m, box lengths (the sideways ones are the exact
    periods of the lattice; the last one is the extent of the sample plus
    one spacing, i.e. its period if it were periodic there too).
    """

    positions: np.ndarray
    layer: np.ndarray
    box: np.ndarray
    shape: tuple[int, ...]

    @property
    def n_particles(self) -> int:
        return int(self.positions.shape[0])

    @property
    def n_layers(self) -> int:
        return self.shape[-1]


def sample_positions(lattice: Lattice, shape: tuple[int, ...]) -> Sample:
    """Particle centres of an n1 × n2 (× n3) sample, layers along the last axis.

    ``shape`` gives the particles per sideways row (n1, n2 in 3D) and the
    number of layers (last entry). The hexagonal lattice's odd layers are
    shifted by l/2 along x, BCC's by (a/2, a/2) and FCC's by (l/2, l/2).

    >>> s = sample_positions(Lattice("sc"), (3, 3, 4))
    >>> s.positions.shape, s.n_layers                            # (n, 3) [m]
    ((36, 3), 4)
    """
    dim = lattice.dim
    if not isinstance(shape, (tuple, list)) or len(shape) != dim:
        raise _checks.InputError(
            f"shape must have {dim} entries (particles per sideways row and layers) "
            f"for the {lattice.name} lattice, got {shape!r}"
        )
    shape = tuple(_checks.positive_int(f"shape[{i}]", s, 1) for i, s in enumerate(shape))
    if shape[-1] < 2:
        raise _checks.InputError(f"shape[-1] (number of layers) must be >= 2, got {shape[-1]}")
    l = lattice.spacing
    h = lattice.layer_spacing
    name = lattice.name
    # in-layer period (pitch) and odd-layer shift, in units of l
    if name == "bcc":
        pitch, shift = 2.0 / math.sqrt(3.0), 1.0 / math.sqrt(3.0)
    elif name in ("hexagonal", "fcc"):
        pitch, shift = 1.0, 0.5
    else:
        pitch, shift = 1.0, 0.0
    side = shape[:-1]
    grids = np.meshgrid(*[np.arange(n) for n in side], indexing="ij")
    inlayer = np.stack([g.ravel() for g in grids], axis=1).astype(float) * pitch * l  # (n_side, dim-1)
    pos, lay = [], []
    for j in range(shape[-1]):
        p = inlayer + (shift * l if j % 2 else 0.0)
        pos.append(np.column_stack([p, np.full(len(p), j * h)]))
        lay.append(np.full(len(p), j, dtype=np.int64))
    box = np.array([n * pitch * l for n in side] + [shape[-1] * h])
    return Sample(np.vstack(pos), np.concatenate(lay), box, shape)
