"""The Hertz–Mindlin FCC lattice under a diagonal stress: contact families, stiffness, wave speeds.

Frame and sign convention. The lattice is granwave's FCC (:mod:`granwave.lattice`): turned by 45°
about z, so each (001) layer is a square net along x and y and the layers are normal to z. A diagonal
stress in this frame keeps the repeat cell orthorhombic: the in-layer period along x is ``A``, along y
``B``, the layer spacing ``C`` (A = B = l, C = l/√2 at isotropic load). ``stress`` = (σ_xx, σ_yy, σ_zz)
is **compressive positive** [Pa], as the project's confining pressure is (the Cauchy stress of
:mod:`granwave.theory.static`, tension positive, is its negative).

Contact families (per particle; the 12 contacts of the FCC):

- ``x``: the 2 in-layer contacts along ±x, branch (±A, 0, 0);
- ``y``: the 2 in-layer contacts along ±y, branch (0, ±B, 0);
- ``inclined``: the 8 contacts to the layers above and below, branch (±A/2, ±B/2, ±C).

In the conventional cubic axes (x ± y here) the ``x`` and ``y`` families together are the cubic
xy-plane family, and ``inclined`` is the cubic xz and yz families, which a stress diagonal in this
frame loads alike. With σ_xx = σ_yy the ``x`` and ``y`` families carry the same force.

Stress balance. The virial (the stress of :mod:`granwave.theory.static` in the reference state),
compressive positive, with V = A B C the volume per particle and l the contact length, is

    σ = (1 / 2V) Σ_c (f_c / l_c) b_c ⊗ b_c,

    σ_xx V = f_x A + f_v A² / l_v,   σ_yy V = f_y B + f_v B² / l_v,   σ_zz V = 4 f_v C² / l_v,

with l_v² = A²/4 + B²/4 + C² and A = 2r − δ_x, B = 2r − δ_y, l_v = 2r − δ_v. The three overlaps are
solved (``scipy.optimize.root``) so that the Hertz forces f = (4/3) E* √R* δ^{3/2} give the stress.
For small loads (A = B = 2r, C = √2 r, l_v = 2r, V = 4√2 r³):
f_v = σ_zz V / 4r and f_x = (2σ_xx − σ_zz) V / 4r: with σ_xx = σ_yy = s, σ_zz = K s the in-plane
families go to zero force at K = 2 (exactly: K < 4C²/A² at the limit state, a little below 2).

Stiffness and waves, generalising the isotropic theory contact by contact:

- ``C``: the virtual-displacement stiffness tensor of :mod:`granwave.theory.stiffness`,
  C_ijkl = (1/2V) Σ_c l_c² [(k_n − k_t) n n n n + (k_t/4)(δ n n + ...)]_c;
- ``P``: its initial-stress term P_ijkl = −(1/2V) Σ_c l_c f_c (δ_ik − n_i n_k) n_j n_l;
- wave speeds along d from the Christoffel matrix (C + P)_ijkl d_j d_l / ρ_bulk, as
  :func:`granwave.theory.stiffness.wave_speeds` computes them for one contact state (at
  σ_xx = σ_yy = σ_zz the numbers are those of the isotropic theory to round-off);
- ``C_static``: what a strain probe measures, :func:`granwave.theory.static.contacts_static_moduli`
  (C plus the static preload terms of order f/l);
- a per-contact dynamical matrix (translations and rotations) for the long-wave cross-check and the
  highest frequency over the Brillouin zone (the time step).

Units SI throughout; Voigt order 11, 22, 33, 23, 13, 12.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from functools import cached_property

import numpy as np

from .. import _checks
from ..contact import ContactState, HertzMindlin
from ..errors import InputError
from ..lattice import sphere_volume
from .dispersion import _cross_matrices
from .static import contacts_static_moduli
from .stiffness import christoffel, voigt

__all__ = ["ContactFamily", "AnisotropicFCC", "anisotropic_fcc", "FAMILIES", "stress_limit"]

FAMILIES = ("x", "y", "inclined")
"""Contact family names, in the order of :attr:`AnisotropicFCC.families`."""

_COUNT = {"x": 2, "y": 2, "inclined": 8}
_MAX_OVERLAP = 0.05
"""Largest overlap accepted, as a fraction of the radius (Hertz is a small-strain law)."""


@dataclass(frozen=True)
class ContactFamily:
    """One family of equivalent contacts: ``name`` (``x``, ``y``, ``inclined``), ``count`` contacts
    per particle, ``length`` l = 2r − δ [m] and ``state`` (k_n, k_t [N/m], normal ``force`` [N],
    ``overlap`` δ [m]) of each."""

    name: str
    count: int
    length: float
    state: ContactState

    def to_dict(self) -> dict:
        return {"name": self.name, "count": self.count, "length": self.length, "force": self.state.force,
                "overlap": self.state.overlap, "k_n": self.state.k_n, "k_t": self.state.k_t}


def _signed_force(law: HertzMindlin, overlap: float, radius: float) -> float:
    """Hertz force with its sign carried through δ < 0 (a tension the law cannot carry): for the solve only."""
    return math.copysign(law.force(abs(overlap), radius), overlap)


def _geometry(d: np.ndarray, r: float) -> tuple[float, float, float, float]:
    """(A, B, C, l_v) [m] of overlaps d = (δ_x, δ_y, δ_v) [m]."""
    A, B, lv = 2.0 * r - d[0], 2.0 * r - d[1], 2.0 * r - d[2]
    c2 = lv * lv - 0.25 * (A * A + B * B)
    if c2 <= 0.0:
        raise InputError(f"the overlaps {d.tolist()} m leave no layer spacing: the stress is far too large for the contact")
    return A, B, math.sqrt(c2), lv


def _virial(d: np.ndarray, law: HertzMindlin, r: float) -> np.ndarray:
    """(σ_xx, σ_yy, σ_zz) [Pa], compressive positive, of overlaps ``d`` (3,) [m] (family formula)."""
    A, B, C, lv = _geometry(d, r)
    fx, fy, fv = (_signed_force(law, x, r) for x in d)
    V = A * B * C
    return np.array([fx * A + fv * A * A / lv, fy * B + fv * B * B / lv, 4.0 * fv * C * C / lv]) / V


def _overlap(law: HertzMindlin, force: float, radius: float) -> float:
    """Signed inverse of :func:`_signed_force`: δ [m] for a force [N] (negative: tension)."""
    return math.copysign(law.overlap_for_force(abs(force), radius), force)


def _solve_overlaps(stress: np.ndarray, law: HertzMindlin, r: float) -> np.ndarray:
    """Overlaps (δ_x, δ_y, δ_v) [m] whose Hertz forces carry ``stress`` (3,) [Pa] (signed: δ ≤ 0 is tension).
    The unknowns are the three family forces: the virial is nearly linear in them (the geometry moves by
    δ/r ~ 1e-4), where in the overlaps the Hertz law's δ^{3/2} has no slope at zero force."""
    from scipy.optimize import root  # noqa: PLC0415 (scipy.optimize costs 0.2 s to import)

    V0 = 4.0 * math.sqrt(2.0) * r**3
    fv0 = stress[2] * V0 / (4.0 * r)
    f0 = np.array([(stress[0] * V0 / (2.0 * r) - fv0), (stress[1] * V0 / (2.0 * r) - fv0), fv0])
    fscale = float(np.max(np.abs(f0)))
    if _overlap(law, fscale, r) > 0.5 * r:
        raise InputError(f"stress {stress.tolist()} Pa would need overlaps near half the radius with the hertz contact; "
                         "lower the stress or stiffen the contact")
    smax = float(np.max(stress))

    def overlaps(x: np.ndarray) -> np.ndarray:
        return np.array([_overlap(law, fscale * xi, r) for xi in x])

    def residual(x: np.ndarray) -> np.ndarray:
        return (_virial(overlaps(x), law, r) - stress) / smax

    sol = root(residual, f0 / fscale, method="hybr", tol=1e-15)
    x = sol.x
    # polish with Newton steps (hybr may stop near 1e-13 relative); the Jacobian is close to the linear one
    for _ in range(3):
        res = residual(x)
        J = np.column_stack([(residual(x + h) - res) / 1e-6 for h in np.eye(3) * 1e-6])
        x = x - np.linalg.solve(J, res)
    if not np.all(np.isfinite(x)) or np.max(np.abs(residual(x))) > 1e-12:
        raise InputError(f"no lattice state carries the stress {stress.tolist()} Pa (the solve did not converge: {sol.message})")
    return overlaps(x)


def stress_limit(stress, law: HertzMindlin | None = None, radius: float = 1e-3) -> float:
    """The largest σ_zz [Pa] at the given σ_xx, σ_yy (``stress`` (3,), compressive positive [Pa];
    its σ_zz is not used) for which both in-layer families still carry a compressive force: the state
    in which the weaker in-layer family just touches (zero force, zero overlap), solved for the other
    two overlaps, then σ_zz of the family formula. About 2 min(σ_xx, σ_yy) (the small-load limit K = 2)."""
    from scipy.optimize import root  # noqa: PLC0415

    law = HertzMindlin() if law is None else law
    s = np.asarray(stress, dtype=float)
    r = radius
    weak = 0 if s[0] <= s[1] else 1  # the in-layer family that opens first
    other = 1 - weak
    V0 = 4.0 * math.sqrt(2.0) * r**3
    fv0 = s[weak] * V0 / (2.0 * r)
    f0 = np.array([s[other] * V0 / (2.0 * r) - fv0, fv0])
    fscale = float(np.max(np.abs(f0)))

    def overlaps(x: np.ndarray) -> np.ndarray:
        d = np.zeros(3)
        d[other], d[2] = (_overlap(law, fscale * xi, r) for xi in x)
        return d

    def residual(x: np.ndarray) -> np.ndarray:
        v = _virial(overlaps(x), law, r)
        return (v[[weak, other]] - s[[weak, other]]) / max(s[0], s[1])

    sol = root(residual, f0 / fscale, method="hybr", tol=1e-15)
    return float(_virial(overlaps(sol.x), law, r)[2])


def _check_stress(stress) -> np.ndarray:
    try:
        s = np.asarray(stress, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"stress must be three numbers (sigma_xx, sigma_yy, sigma_zz) [Pa], got {stress!r}") from None
    if s.shape != (3,):
        raise InputError(f"stress must be three numbers (sigma_xx, sigma_yy, sigma_zz) [Pa], got {stress!r}")
    for name, v in zip(("sigma_xx", "sigma_yy", "sigma_zz"), s.tolist()):
        if not math.isfinite(v) or v <= 0.0:
            raise InputError(f"stress {name} = {v!r} Pa: every diagonal stress must be finite and > 0 (compressive "
                             "positive; the one-sided contacts carry no tension)")
    return s


def anisotropic_fcc(stress, law: HertzMindlin | None = None, radius: float = 1e-3, density: float = 2500.0,
                    tangential: bool = True) -> "AnisotropicFCC":
    """The Hertz–Mindlin FCC lattice of identical spheres under the diagonal ``stress``
    (σ_xx, σ_yy, σ_zz) [Pa], compressive positive, in granwave's frame (layers normal to z).

    ``law`` (default glass, E 59 GPa, ν 0.2), ``radius`` r [m], ``density`` ρ [kg/m³];
    ``tangential=False`` drops k_t (a frictionless lattice). Refused (:class:`InputError`, with the
    limit): a non-positive or non-finite stress, and a stress that leaves an in-layer family without
    a compressive force (σ_zz at or above about 2 min(σ_xx, σ_yy)).

    >>> lat = anisotropic_fcc((2e5, 2e5, 3e5))                         # K = 1.5 at 2 bar sideways
    >>> [f"{f.name} {f.state.force:.4f} N" for f in lat.families]
    ['x 0.1411 N', 'y 0.1411 N', 'inclined 0.4242 N']
    >>> round(lat.v_P(), 2), round(anisotropic_fcc((2e5, 2e5, 2e5)).v_P(), 2)     # v_P along z [m/s]
    (875.38, 818.33)
    """
    law = HertzMindlin() if law is None else law
    if not isinstance(law, HertzMindlin):
        raise InputError(f"the anisotropic lattice theory is for the hertz contact (Hertz-Mindlin), got {law!r}")
    s = _check_stress(stress)
    r = _checks.positive("radius", radius, "m")
    rho = _checks.positive("density", density, "kg/m^3")
    if s[2] > 1.5 * min(s[0], s[1]):
        lim = stress_limit(s, law, r)
        if s[2] >= lim:
            name = "x" if s[0] <= s[1] else "y"
            kmax = lim / min(s[0], s[1])
            raise InputError(
                f"stress sigma_zz = {s[2]:.6g} Pa with sigma_xx = {s[0]:.6g} Pa, sigma_yy = {s[1]:.6g} Pa leaves the in-layer "
                f"{name} contacts without compression (the contacts carry no tension); sigma_zz must stay below {lim:.8g} Pa "
                f"for these sideways stresses, i.e. K = sigma_zz/min(sigma_xx, sigma_yy) < {kmax:.6f} "
                "(2 in the small-load limit)")
    d = _solve_overlaps(s, law, r)
    if min(d[0], d[1]) <= 0.0:  # pragma: no cover (the limit above refuses these first)
        raise InputError(f"stress {s.tolist()} Pa leaves an in-layer contact family without compression")
    if np.max(d) > _MAX_OVERLAP * r:
        raise InputError(f"stress {s.tolist()} Pa needs an overlap of {np.max(d):.4g} m, above {_MAX_OVERLAP:g} of the radius "
                         f"({_MAX_OVERLAP * r:.4g} m): beyond the small-strain Hertz law; lower the stress")
    A, B, C, lv = (float(x) for x in _geometry(d, r))
    fams = []
    for name, delta, length in zip(FAMILIES, d, (A, B, lv)):
        st = law.state_at_overlap(float(delta), r)
        if not tangential:
            st = ContactState(st.k_n, 0.0, st.force, st.overlap)
        fams.append(ContactFamily(name, _COUNT[name], float(length), st))
    return AnisotropicFCC(tuple(float(x) for x in s), float(r), float(rho), law.youngs_modulus, law.poisson_ratio, (A, B, C),
                          tuple(fams))


@dataclass(frozen=True)
class AnisotropicFCC:
    """A prestressed orthorhombic Hertz FCC lattice (build it with :func:`anisotropic_fcc`).

    ``stress`` (σ_xx, σ_yy, σ_zz) [Pa], compressive positive; ``radius`` [m], ``density`` [kg/m³],
    ``youngs_modulus`` [Pa], ``poisson_ratio``; ``cell`` (A, B, C) [m]: the in-layer periods along x
    and y and the layer spacing; ``families`` the three :class:`ContactFamily` (x, y, inclined).
    Arrays: :attr:`branch_vectors` (12, 3) [m] and the per-contact :attr:`k_n`, :attr:`k_t` [N/m],
    :attr:`forces` [N] (12,) in the same order.
    """

    stress: tuple[float, float, float]
    radius: float
    density: float
    youngs_modulus: float
    poisson_ratio: float
    cell: tuple[float, float, float]
    families: tuple[ContactFamily, ...]

    # ---------------------------------------------------------------- geometry
    @property
    def family(self) -> dict[str, ContactFamily]:
        """The families by name."""
        return {f.name: f for f in self.families}

    @cached_property
    def branch_vectors(self) -> np.ndarray:
        """(12, 3) [m]: ±x (2), ±y (2), then the 8 inclined (±A/2, ±B/2, ±C)."""
        A, B, C = self.cell
        b = [(A, 0, 0), (-A, 0, 0), (0, B, 0), (0, -B, 0)]
        b += [(sx * 0.5 * A, sy * 0.5 * B, sz * C) for sx in (1, -1) for sy in (1, -1) for sz in (1, -1)]
        return np.array(b, dtype=float)

    def _per_contact(self, attr: str) -> np.ndarray:
        f = self.family
        return np.array([getattr(f[n].state, attr) for n in ("x", "x", "y", "y")] + [getattr(f["inclined"].state, attr)] * 8)

    @property
    def k_n(self) -> np.ndarray:
        """(12,) normal tangent stiffness per contact [N/m]."""
        return self._per_contact("k_n")

    @property
    def k_t(self) -> np.ndarray:
        """(12,) tangential stiffness per contact [N/m]."""
        return self._per_contact("k_t")

    @property
    def forces(self) -> np.ndarray:
        """(12,) compressive normal force per contact [N]."""
        return self._per_contact("force")

    @property
    def volume(self) -> float:
        """Volume per particle A B C [m³]."""
        A, B, C = self.cell
        return A * B * C

    @property
    def mass(self) -> float:
        """Particle mass [kg]."""
        return self.density * sphere_volume(self.radius)

    @property
    def inertia(self) -> float:
        """Moment of inertia of a sphere, (2/5) m r² [kg m²]."""
        return 0.4 * self.mass * self.radius**2

    @property
    def rho_bulk(self) -> float:
        """Bulk density m / V [kg/m³]."""
        return self.mass / self.volume

    @property
    def volume_fraction(self) -> float:
        return sphere_volume(self.radius) / self.volume

    @property
    def layer_spacing(self) -> float:
        """C [m]."""
        return self.cell[2]

    # ---------------------------------------------------------------- stress and stiffness
    def virial_stress(self) -> np.ndarray:
        """(3, 3) stress [Pa], compressive positive, summed over all 12 contacts from their forces:
        (1/2V) Σ_c f_c l_c n_c ⊗ n_c (independent of the family formula the solve used)."""
        b = self.branch_vectors
        l = np.linalg.norm(b, axis=1)
        n = b / l[:, None]
        return np.einsum("c,c,ci,cj->ij", self.forces, l, n, n) / (2.0 * self.volume)

    @cached_property
    def stiffness_tensor(self) -> np.ndarray:
        """Virtual-displacement stiffness C_ijkl (3, 3, 3, 3) [Pa], contact by contact."""
        b = self.branch_vectors
        l = np.linalg.norm(b, axis=1)
        n = b / l[:, None]
        eye = np.eye(3)
        kn, kt = self.k_n, self.k_t
        w = l * l / (2.0 * self.volume)
        nnnn = np.einsum("c,ci,cj,ck,cl->ijkl", w * (kn - kt), n, n, n, n)
        nn = np.einsum("c,ci,cj->ij", w * 0.25 * kt, n, n)
        sym = (np.einsum("ik,jl->ijkl", eye, nn) + np.einsum("il,jk->ijkl", eye, nn)
               + np.einsum("jk,il->ijkl", eye, nn) + np.einsum("jl,ik->ijkl", eye, nn))
        return nnnn + sym

    @cached_property
    def prestress_tensor(self) -> np.ndarray:
        """Initial-stress term P_ijkl (3, 3, 3, 3) [Pa] of the wave equation, contact by contact."""
        b = self.branch_vectors
        l = np.linalg.norm(b, axis=1)
        n = b / l[:, None]
        w = -l * self.forces / (2.0 * self.volume)
        t = (np.einsum("ik,c,cj,cl->ijkl", np.eye(3), w, n, n) - np.einsum("c,ci,ck,cj,cl->ijkl", w, n, n, n, n))
        return t

    @property
    def C_voigt(self) -> np.ndarray:
        """(6, 6) [Pa]: Voigt matrix of :attr:`stiffness_tensor` (what ``granwave theory`` prints as C)."""
        return voigt(self.stiffness_tensor)

    @cached_property
    def C_static(self) -> np.ndarray:
        """(6, 6) [Pa]: the strain probe's stiffness (tension-positive stress per strain, engineering
        shears) of :func:`granwave.theory.static.contacts_static_moduli`: C plus the static preload terms."""
        C = contacts_static_moduli(self.branch_vectors, self.k_n, self.k_t, self.forces, self.radius, self.volume)
        return np.where(np.abs(C) < 1e-11 * np.max(np.abs(C)), 0.0, C)  # the differences' round-off where C is 0

    # ---------------------------------------------------------------- waves
    def christoffel_speeds(self, direction=(0.0, 0.0, 1.0)) -> tuple[float, tuple[float, float]]:
        """(v_P, (v_S slow, v_S fast)) [m/s] along unit ``direction`` from the Christoffel matrix of C + P."""
        u = _checks.unit_vector("direction", direction, 3)
        g = christoffel(self.stiffness_tensor + self.prestress_tensor, u)
        g = 0.5 * (g + g.T)
        lam, vec = np.linalg.eigh(g)
        ip = int(np.argmax(np.abs(vec.T @ u)))
        v = np.sign(lam) * np.sqrt(np.abs(lam) / self.rho_bulk)
        vs = sorted(float(v[i]) for i in range(3) if i != ip)
        return float(v[ip]), (vs[0], vs[1])

    def v_P(self, axis: str = "z") -> float:
        """Long-wave P speed along ``axis`` (x, y or z) [m/s]: the Christoffel matrix of C + P (the
        isotropic theory's form; rotations do not enter an axial P wave, :meth:`long_wave_speeds` agrees)."""
        return self.christoffel_speeds(_axis(axis))[0]

    def v_S(self, axis: str = "z") -> tuple[float, float]:
        """Long-wave S speeds along ``axis`` [m/s], (slow, fast), rotations relaxed
        (:meth:`long_wave_speeds`; the affine Christoffel value of :meth:`christoffel_speeds` is faster
        where the families' k_t differ: +0.32 % along z at K = 1.5)."""
        return self.long_wave_speeds(axis)[1]

    def polarized_speed(self, axis: str, polarization: str) -> float:
        """Long-wave speed [m/s] of the wave along ``axis`` displacing along ``polarization`` (the axes
        of the orthorhombic lattice are its normal modes), rotations relaxed."""
        u, p = _axis(axis), _axis(polarization)
        lam = float(p @ self.relaxed_christoffel(u) @ p)
        return math.copysign(math.sqrt(abs(lam) / self.rho_bulk), lam)

    def dynamical_matrix(self, kvecs: np.ndarray) -> np.ndarray:
        """Mass-weighted dynamical matrix (nk, 6, 6) [s⁻²] (u_x, u_y, u_z, θ_x, θ_y, θ_z), contact by
        contact, as :func:`granwave.theory.dispersion.dynamical_matrix` builds it for one state."""
        kv = np.atleast_2d(np.asarray(kvecs, dtype=float))
        b = self.branch_vectors
        l = np.linalg.norm(b, axis=1)
        n = b / l[:, None]
        a = (0.5 * l)[:, None, None]
        kn, kt, f = self.k_n[:, None, None], self.k_t[:, None, None], self.forces[:, None, None]
        nn = np.einsum("ci,cj->cij", n, n)
        H = kn * nn + (kt - f / l[:, None, None]) * (np.eye(3) - nn)
        N = _cross_matrices(n)
        A0 = np.zeros((12, 6, 6))
        A1 = np.zeros((12, 6, 6))
        A0[:, :3, :3], A1[:, :3, :3] = H, -H
        A0[:, :3, 3:] = A1[:, :3, 3:] = -a * kt * N
        A0[:, 3:, :3], A1[:, 3:, :3] = a * kt * N, -a * kt * N
        A0[:, 3:, 3:] = A1[:, 3:, 3:] = -(a**2) * kt * (N @ N)
        rot = bool(np.any(self.k_t > 0))
        sel = np.arange(6) if rot else np.arange(3)
        A0, A1 = A0[:, sel][:, :, sel], A1[:, sel][:, :, sel]
        xi = np.exp(1j * kv @ b.T)
        K = A0.sum(0)[None] + np.einsum("kc,cij->kij", xi, A1)
        m = np.array([self.mass] * 3 + ([self.inertia] * 3 if rot else []))
        wgt = 1.0 / np.sqrt(m)
        return K * wgt[None, :, None] * wgt[None, None, :]

    def relaxed_christoffel(self, direction=(0.0, 0.0, 1.0)) -> np.ndarray:
        """Christoffel stiffness (3, 3) [Pa] along unit ``direction`` with the particle rotations relaxed:
        the k → 0 limit of the dynamical matrix, K_uu − K_uθ K_θθ⁻¹ K_θu over k² V (exact, no finite k).
        Equal to (C + P) d d when the rotations follow the continuum (every axial P wave here, and all
        waves of the isotropic lattice); below it for shear waves whose shear turns the particles
        against contacts of unequal k_t."""
        u = _checks.unit_vector("direction", direction, 3)
        b = self.branch_vectors
        l = np.linalg.norm(b, axis=1)
        n = b / l[:, None]
        s = b @ u  # k·b / k
        kn, kt, f = self.k_n, self.k_t, self.forces
        nn = np.einsum("ci,cj->cij", n, n)
        H = kn[:, None, None] * nn + (kt - f / l)[:, None, None] * (np.eye(3) - nn)
        Kuu = 0.5 * np.einsum("c,cij->ij", s * s, H)
        if not np.any(kt > 0):
            return Kuu / self.volume
        N = _cross_matrices(n)
        a = 0.5 * l
        # K_uθ = -a Σ (1 + ξ) k_t N → -i k G with G = a Σ s k_t N (the Σ 2 k_t N of k = 0 cancels by
        # inversion); K_θu = +a Σ (1 - ξ) k_t N → -i k G; K_θθ(0) = -2 a² Σ k_t N N (positive definite).
        # Schur complement over k²: K_uu/k² - (-iG) K_θθ⁻¹ (-iG) = K_uu/k² + G K_θθ⁻¹ G (G antisymmetric: softer)
        G = np.einsum("c,cij->ij", a * s * kt, N)
        Ktt = -2.0 * np.einsum("c,cij->ij", a * a * kt, N @ N)
        return (Kuu + G @ np.linalg.solve(Ktt, G)) / self.volume

    def long_wave_speeds(self, axis="z") -> tuple[float, tuple[float, float]]:
        """(v_P, (v_S slow, fast)) [m/s] along ``axis`` (x, y, z or a unit vector) from
        :meth:`relaxed_christoffel`: the exact long-wave speeds, rotations relaxed."""
        u = _axis(axis)
        g = self.relaxed_christoffel(u)
        lam, vec = np.linalg.eigh(0.5 * (g + g.T))
        ip = int(np.argmax(np.abs(vec.T @ u)))
        v = np.sign(lam) * np.sqrt(np.abs(lam) / self.rho_bulk)
        vs = sorted(float(v[i]) for i in range(3) if i != ip)
        return float(v[ip]), (vs[0], vs[1])

    def dispersion_speeds(self, axis="z") -> tuple[float, tuple[float, float]]:
        """(v_P, (v_S slow, fast)) [m/s] as ω/k of the acoustic branches of :meth:`dynamical_matrix`
        at k = 10⁻⁴ π/|b·d|max along ``axis``: the finite-k cross-check of :meth:`long_wave_speeds`."""
        u = _axis(axis)
        k = 1e-4 * math.pi / float(np.max(np.abs(self.branch_vectors @ u)))
        lam, vec = np.linalg.eigh(self.dynamical_matrix(k * u[None, :])[0])
        ac = np.argsort(np.abs(lam))[:3]
        ip = ac[int(np.argmax([abs(u @ vec[:3, i]) ** 2 for i in ac]))]
        v = {i: math.copysign(math.sqrt(abs(lam[i])), lam[i]) / k for i in ac}
        vs = sorted(v[i] for i in ac if i != ip)
        return float(v[ip]), (float(vs[0]), float(vs[1]))

    def omega_max_bz(self, n: int = 16) -> float:
        """Highest angular frequency [rad/s] over an n³ grid of the Brillouin zone (for the time step)."""
        A, B, C = self.cell
        P = np.array([[A, 0, 0], [0, B, 0], [0.5 * A, 0.5 * B, C]]).T  # primitive vectors as columns
        Bm = 2.0 * math.pi * np.linalg.inv(P).T
        f = np.arange(n) / n
        grid = np.stack(np.meshgrid(f, f, f, indexing="ij"), -1).reshape(-1, 3)
        lam = np.linalg.eigvalsh(self.dynamical_matrix(grid @ Bm.T))
        if lam.min() < -1e-9 * lam.max():
            raise InputError(f"the lattice under stress {list(self.stress)} Pa is mechanically unstable (omega^2 = {lam.min():.4g} s^-2)")
        return float(math.sqrt(lam.max()))

    # ---------------------------------------------------------------- summary
    def summary(self) -> dict:
        """JSON-ready numbers (SI): stress, cell, families, C and C_static (Voigt), speeds along z and x."""
        vpz, vsz_affine = self.christoffel_speeds((0, 0, 1))
        vpx, vsx_affine = self.christoffel_speeds((1, 0, 0))
        vsz, vsx = self.v_S("z"), self.v_S("x")
        C = self.C_voigt
        return {
            "stress": list(self.stress),
            "stress_convention": "compressive positive, Pa (sigma_xx, sigma_yy, sigma_zz)",
            "K": self.stress[2] / self.stress[0],
            "radius": self.radius, "density": self.density,
            "youngs_modulus": self.youngs_modulus, "poisson_ratio": self.poisson_ratio,
            "cell": list(self.cell), "cell_names": ["A (x period)", "B (y period)", "C (layer spacing)"],
            "volume_fraction": self.volume_fraction, "rho_bulk": self.rho_bulk,
            "families": [f.to_dict() for f in self.families],
            "virial_stress": np.diag(self.virial_stress()).tolist(),
            "C_voigt": C.tolist(),
            "C_static_voigt": self.C_static.tolist(),
            "v_P_z": vpz, "v_S_z": list(vsz), "v_P_x": vpx, "v_S_x": list(vsx),
            "v_S_z_affine": list(vsz_affine), "v_S_x_affine": list(vsx_affine),
            "anisotropy_v_P": vpz / vpx - 1.0,
            "anisotropy_C33_C11": C[2, 2] / C[0, 0] - 1.0,
        }

    def to_dict(self) -> dict:
        return asdict(self)


def _axis(a) -> np.ndarray:
    if isinstance(a, str):
        if a not in ("x", "y", "z"):
            raise InputError(f"unknown axis {a!r}; valid choices: x, y, z")
        return np.eye(3)["xyz".index(a)]
    return _checks.unit_vector("direction", a, 3)
