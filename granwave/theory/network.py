"""The contact network of a packing at rest: its stiffness (Hessian) matrix and its elastic moduli.

A packing of spheres in a periodic box is held, at rest, by its contacts. Linearising the contact
law about that state gives the packing's stiffness matrix K, and from it the two analytical methods
that a lattice has in closed form: the moduli by virtual displacement (affine, and relaxed by
condensing out the non-affine displacements) and, with the masses, the dynamical matrix
(:mod:`granwave.theory.network_modes`). This is the thesis' method 1 and 2 carried to a disordered
packing (Makse et al. 2004; Agnolin & Roux 2007; Zaccone's non-affine elasticity).

The contact law is LAMMPS' ``gran/hertz/history`` as it integrates it (its source, ``compute()``):
for a contact between spheres i and j with branch vector d = x_i − x_j (from j to i, the periodic
image the engine sees), r = |d|, n = d/r, overlap δ = R_i + R_j − r, R* = R_i R_j/(R_i + R_j),
contact radius a = √(R* δ), and its tangential spring ξ (the stored shear history, in the tangent
plane),

    force on i:  F_i = F_n n + f_t,   F_n = K_n δ a (Hertz),   f_t = −k_t ξ,   k_t = K_t a,
    torque on i: τ_i = −R_i n × f_t,  on j: τ_j = −R_j n × f_t,   F_j = −F_i,

with the coefficients K_n = (4/3) E*, K_t = 8 G* of the pair style (so k_n = dF_n/dδ = 2 E* a and
k_t = 8 G* a, :class:`granwave.contact.HertzMindlin`). The spring grows by the relative tangential
displacement of the contact points, Δξ = (I − nn) Δd + n × (R_i Δθ_i + R_j Δθ_j), and is turned
with the normal each step (its component along the new normal removed: to first order
−n (ξ · Δn)). Linearising every factor, for increments (Δd, w = R_i Δθ_i + R_j Δθ_j):

    ΔF_i = A Δd − k_t N w,
    A = −k_n nn + (F_n/r − k_t)(I − nn) − f_t ⊗ n / (2δ) − n ⊗ f_t / r,
    Δ(n × f_t) = Q_d Δd + Q_w w,
    Q_d = −[f_t×](I − nn)/r − k_t N − (n × f_t) ⊗ n / (2δ),   Q_w = −k_t N N,

(N v = n × v). The terms are, in order: the Hertz normal stiffness, the pre-stress of a loaded
centre line that turns (−F_n/r), the tangential stiffness, the loaded tangential spring whose
stiffness k_t ∝ √δ changes with the overlap (f_t/2δ, up to ~10 % of k_t at a contact), and the
turning of that spring with the normal. The last two make K non-symmetric. With f_t = 0 and one
contact state per family these are exactly the lattice theory's per-contact matrices
(:mod:`granwave.theory.dispersion`). ``lever_arm="contact"`` puts the torque's arm at the contact
point, R − δ/2 (LIGGGHTS, and the lattice theory's a = l/2), instead of the sphere's radius R
(LAMMPS).

Degrees of freedom and units. q holds, per sphere k = 0..N−1, six entries in the order
(u_x, u_y, u_z, θ_x, θ_y, θ_z) at rows 6k..6k+5: displacements [m] and rotations [rad].
The generalised force f holds the force [N] and torque [N m] in the same order, and
Δf = −K q: K is (6N, 6N), scipy.sparse CSR, with blocks in N/m (force per displacement), N/rad,
N (torque per displacement) and N m/rad.

Stress and strain. Stresses follow the strain probe (:mod:`granwave.signal.probe`): the virial of
the pair forces as LAMMPS tallies it, p_ab = (1/V) Σ_c d_a F_b (compressive positive, not
symmetrised: p_xy takes d_x F_y), Voigt σ = −(p_xx, p_yy, p_zz, p_yz, p_xz, p_xy), tension
positive; strains in Voigt order 11 22 33 23 13 12 with engineering shears, the shear (i, j) being
the displacement u_i = γ x_j (:data:`granwave.theory.static.VOIGT_PAIRS`). A strain moves every
branch vector affinely, Δd = H d (periodic images move with the box), turns every sphere with the
continuum, Δθ = ½ ∇ × (H x) (the probe's ramp does the same), and changes the volume by
V tr H. C_affine is the stress response of that affine state, C_relaxed that after the spheres
have come to rest again (K q = b, one sparse solve per strain), and their difference the
non-affine correction. :func:`born_tensor` is the virtual-displacement tensor of the lattice
theory (:func:`granwave.theory.stiffness.stiffness_tensor`) summed over the network's contacts.

Rattlers. A sphere with fewer than two contacts carries no load at rest and can follow any
strain without changing its contact's force; it is removed (iteratively) from the relaxed solve,
its contacts kept in the affine response. The three rigid translations of the periodic packing
and any other zero mode (the twist of a sphere held by two opposite contacts) are regularised by
a shift 1e-12 of the largest diagonal entry, far below the smallest elastic eigenvalue; the
solve's residual is checked.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .. import _checks
from ..errors import InputError
from .static import VOIGT_PAIRS

__all__ = ["LEVER_ARMS", "ContactNetwork", "NetworkModuli", "cross_matrices", "stiffness_matrix", "strain_coupling",
           "stress_response", "solve_relaxed", "network_moduli", "COULOMB", "born_tensor", "load_bearing", "spin_of_strain",
           "network_from_spheres"]

LEVER_ARMS = ("radius", "contact")
"""Where a contact's tangential force acts on a sphere: at its radius R (LAMMPS ``gran/hertz/history``)
or at the contact point R − δ/2 (LIGGGHTS; the lattice theory's a = l/2)."""

_REGULARISE = 1e-12
"""Diagonal shift of the relaxed solve, relative to K's largest diagonal entry (removes the rigid
translations and isolated zero modes; the smallest elastic eigenvalue of a 2000-bead packing is ~1e-2
of k_n)."""


def cross_matrices(v: np.ndarray) -> np.ndarray:
    """(m, 3, 3) matrices X with X w = v × w, from vectors ``v`` (m, 3)."""
    v = np.asarray(v, dtype=float)
    z = np.zeros(len(v))
    x, y, w = v.T
    return np.stack([np.stack([z, -w, y], -1), np.stack([w, z, -x], -1), np.stack([-y, x, z], -1)], 1)


@dataclass(frozen=True, eq=False)
class ContactNetwork:
    """The spheres and contacts of a packing at rest, as the engine holds them (SI).

    Spheres (N of them): ``radii`` (N,) [m], ``masses`` (N,) [kg], ``positions`` (N, 3) [m] (for the
    plane waves of the dynamical structure factor; the contacts carry their own branch vectors),
    ``ids`` (N,) the engine's atom IDs. Box: ``box`` (3,) [m], orthogonal and periodic.
    Contacts (nc of them): ``i``, ``j`` (nc,) sphere indices 0..N−1; ``branch`` (nc, 3) [m] the
    vector from j's centre to i's, d = x_i − x_j across the periodic image in touch; ``tangential``
    (nc, 3) [m] the tangential spring ξ (shear history) in the tangent plane, f_t(on i) = −k_t ξ.
    Law: ``kn``, ``kt`` [Pa] the ``gran/hertz/history`` coefficients K_n = (4/3) E*, K_t = 8 G*;
    ``friction`` μ. ``lever_arm``: one of :data:`LEVER_ARMS`. ``inertia_factor`` I/(m R²) (2/5 for
    solid spheres). ``sliding`` (nc,) bool: contacts that slide at their Coulomb limit under the increment
    (default none: every contact sticks; :func:`network_moduli`'s ``coulomb``).
    """

    radii: np.ndarray
    masses: np.ndarray
    positions: np.ndarray
    box: np.ndarray
    i: np.ndarray
    j: np.ndarray
    branch: np.ndarray
    tangential: np.ndarray
    kn: float
    kt: float
    friction: float
    ids: np.ndarray | None = None
    lever_arm: str = "radius"
    inertia_factor: float = 0.4
    meta: dict = field(default_factory=dict, repr=False)
    sliding: np.ndarray | None = None

    def __post_init__(self) -> None:
        f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
        for name in ("radii", "masses", "positions", "box", "branch", "tangential"):
            object.__setattr__(self, name, f(getattr(self, name)))
        for name in ("i", "j"):
            object.__setattr__(self, name, np.ascontiguousarray(getattr(self, name), dtype=np.int64))
        n, nc = len(self.radii), len(self.i)
        shapes = {"masses": (n,), "positions": (n, 3), "box": (3,), "j": (nc,), "branch": (nc, 3), "tangential": (nc, 3)}
        for name, shape in shapes.items():
            if getattr(self, name).shape != shape:
                raise InputError(f"{name} must have shape {shape} for {n} spheres and {nc} contacts, got "
                                 f"{getattr(self, name).shape}")
        sl = np.zeros(nc, dtype=bool) if self.sliding is None else np.asarray(self.sliding, dtype=bool)
        if sl.shape != (nc,):
            raise InputError(f"sliding must have shape ({nc},), got {sl.shape}")
        object.__setattr__(self, "sliding", sl)
        if self.ids is None:
            object.__setattr__(self, "ids", np.arange(1, n + 1))
        else:
            object.__setattr__(self, "ids", np.asarray(self.ids, dtype=np.int64))
        _checks.choice("lever_arm", self.lever_arm, LEVER_ARMS)
        _checks.positive("kn", self.kn, "Pa")
        _checks.non_negative("kt", self.kt, "Pa")
        _checks.non_negative("friction", self.friction)
        _checks.positive("inertia_factor", self.inertia_factor)
        if n == 0:
            raise InputError("a contact network needs at least one sphere")
        if np.any(~np.isfinite(self.radii)) or np.any(self.radii <= 0) or np.any(self.masses <= 0):
            raise InputError("every sphere needs a finite radius > 0 m and a mass > 0 kg")
        if np.any(self.box <= 0):
            raise InputError(f"box lengths must be > 0 m, got {self.box.tolist()}")
        if nc and (self.i.min() < 0 or self.j.min() < 0 or max(self.i.max(), self.j.max()) >= n or np.any(self.i == self.j)):
            raise InputError("contacts must join two different spheres with indices 0..N-1")
        if nc and np.any(self.overlap <= 0):
            k = int(np.argmin(self.overlap))
            raise InputError(f"contact {k} (spheres {self.ids[self.i[k]]}, {self.ids[self.j[k]]}) does not overlap "
                             f"(delta = {self.overlap[k]:.4g} m): only touching pairs are contacts")
        if nc and np.any(np.abs(np.sum(self.tangential * self.normal, axis=1)) > 1e-6 * np.linalg.norm(self.tangential, axis=1)
                         + 1e-30):
            raise InputError("every tangential spring must lie in its contact's tangent plane (xi . n = 0)")

    # ------------------------------------------------------------------ sizes and sums
    @property
    def n(self) -> int:
        """Number of spheres N."""
        return len(self.radii)

    @property
    def n_contacts(self) -> int:
        return len(self.i)

    @property
    def volume(self) -> float:
        """Box volume V [m³]."""
        return float(np.prod(self.box))

    @property
    def inertia(self) -> np.ndarray:
        """(N,) moments of inertia I = f m R² [kg m²]."""
        return self.inertia_factor * self.masses * self.radii**2

    @property
    def rho_bulk(self) -> float:
        """Σ m / V [kg/m³]."""
        return float(self.masses.sum() / self.volume)

    @cached_property
    def contacts_per_sphere(self) -> np.ndarray:
        """(N,) number of contacts of each sphere."""
        return np.bincount(self.i, minlength=self.n) + np.bincount(self.j, minlength=self.n)

    # ------------------------------------------------------------------ per-contact geometry and law
    @cached_property
    def distance(self) -> np.ndarray:
        """(nc,) r = |d| [m]."""
        return np.linalg.norm(self.branch, axis=1)

    @cached_property
    def normal(self) -> np.ndarray:
        """(nc, 3) unit normal n = d/r, pointing from j to i."""
        return self.branch / self.distance[:, None]

    @cached_property
    def overlap(self) -> np.ndarray:
        """(nc,) δ = R_i + R_j − r [m]."""
        return self.radii[self.i] + self.radii[self.j] - np.linalg.norm(self.branch, axis=1)

    @cached_property
    def contact_radius(self) -> np.ndarray:
        """(nc,) a = √(R* δ) [m]."""
        ri, rj = self.radii[self.i], self.radii[self.j]
        return np.sqrt(self.overlap * ri * rj / (ri + rj))

    @property
    def normal_force(self) -> np.ndarray:
        """(nc,) F_n = K_n δ a [N], compressive."""
        return self.kn * self.overlap * self.contact_radius

    @property
    def k_n(self) -> np.ndarray:
        """(nc,) normal tangent stiffness dF_n/dδ = (3/2) K_n a = 2 E* a [N/m]."""
        return 1.5 * self.kn * self.contact_radius

    @property
    def k_t(self) -> np.ndarray:
        """(nc,) tangential stiffness K_t a = 8 G* a [N/m]."""
        return self.kt * self.contact_radius

    @property
    def tangential_force(self) -> np.ndarray:
        """(nc, 3) f_t = −k_t ξ [N] on sphere i."""
        return -self.k_t[:, None] * self.tangential

    @property
    def mobilisation(self) -> np.ndarray:
        """(nc,) |f_t| / (μ F_n): 1 at the Coulomb limit (a sliding contact); NaN without friction."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.linalg.norm(self.tangential_force, axis=1) / (self.friction * self.normal_force)

    @property
    def arms(self) -> tuple[np.ndarray, np.ndarray]:
        """((nc,), (nc,)) the lever arms [m] of the tangential force on i and on j."""
        ri, rj = self.radii[self.i], self.radii[self.j]
        if self.lever_arm == "contact":
            return ri - 0.5 * self.overlap, rj - 0.5 * self.overlap
        return ri, rj

    def virial(self) -> np.ndarray:
        """(3, 3) p_ab = (1/V) Σ_c d_a F_b [Pa], compressive positive, as LAMMPS tallies the pair virial."""
        F = self.normal_force[:, None] * self.normal + self.tangential_force
        return np.einsum("ca,cb->ab", self.branch, F) / self.volume

    def with_lever_arm(self, lever_arm: str) -> "ContactNetwork":
        """The same network with the tangential force's arm at ``lever_arm`` (:data:`LEVER_ARMS`)."""
        from dataclasses import replace

        return replace(self, lever_arm=lever_arm)

    def subset(self, keep: np.ndarray) -> "ContactNetwork":
        """The network of the spheres ``keep`` (N,) bool and the contacts between them."""
        from dataclasses import replace

        keep = np.asarray(keep, dtype=bool)
        new = np.cumsum(keep) - 1
        c = keep[self.i] & keep[self.j]
        return replace(self, radii=self.radii[keep], masses=self.masses[keep], positions=self.positions[keep],
                       ids=self.ids[keep], i=new[self.i[c]], j=new[self.j[c]], branch=self.branch[c],
                       tangential=self.tangential[c], sliding=self.sliding[c])

    def with_sliding(self, sliding: np.ndarray) -> "ContactNetwork":
        """The same network with the contacts ``sliding`` (nc,) bool sliding at their Coulomb limit."""
        from dataclasses import replace

        return replace(self, sliding=np.asarray(sliding, dtype=bool))

    @property
    def at_limit(self) -> np.ndarray:
        """(nc,) bool: contacts at their Coulomb limit, |f_t| ≥ (1 − 1e-9) μ F_n (none without friction)."""
        if self.friction <= 0:
            return np.zeros(self.n_contacts, dtype=bool)
        return self.mobilisation >= 1.0 - 1e-9


# ---------------------------------------------------------------------- the contact's linearisation
def _tangential_law(net: ContactNetwork) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(c_δ (nc, 3), S_ξ (nc, 3, 3), X_d (nc, 3, 3)): the tangential force's increment
    Δf_t = c_δ Δδ + S_ξ Δξ with Δξ = X_d Δd + N w (the spring's growth, turned with the normal).
    A sticking contact: c_δ = f_t/2δ (k_t ∝ √δ), S_ξ = −k_t I. A sliding one (``net.sliding``, loading at
    |f_t| = μ F_n): its force follows the limit, f_t = −μ F_n ξ̂, so c_δ = μ k_n f̂_t and S_ξ = −k_t (I − f̂_t f̂_t)
    (the spring turns freely across the slip direction and not at all along it)."""
    n = net.normal
    r = net.distance
    kt = net.k_t
    ft = net.tangential_force
    xi = net.tangential
    eye = np.eye(3)
    c_delta = ft / (2.0 * net.overlap)[:, None]
    S = -kt[:, None, None] * np.broadcast_to(eye, (net.n_contacts, 3, 3)).copy()
    sl = net.sliding
    if np.any(sl):
        mag = np.linalg.norm(ft[sl], axis=1)
        fhat = ft[sl] / np.where(mag > 0, mag, 1.0)[:, None]
        c_delta[sl] = net.friction * net.k_n[sl][:, None] * fhat
        S[sl] = -kt[sl][:, None, None] * (eye[None] - np.einsum("ca,cb->cab", fhat, fhat))
    P = eye[None] - np.einsum("ca,cb->cab", n, n)
    Xd = P - np.einsum("ca,cb->cab", n, xi) / r[:, None, None]
    return c_delta, S, Xd


def _contact_blocks(net: ContactNetwork) -> dict[str, np.ndarray]:
    """Per-contact 3 × 3 blocks (nc, 3, 3) of the linearised law (the module docstring's A, Q_d, Q_w,
    the force's rotation block G_w and the extra torque term X of a contact-point arm), with
    :func:`_tangential_law`'s tangential increment (sticking: −k_t N for G_w)."""
    n = net.normal
    r = net.distance
    kn, Fn = net.k_n, net.normal_force
    ft = net.tangential_force
    eye = np.eye(3)
    nn = np.einsum("ca,cb->cab", n, n)
    P = eye[None] - nn
    N = cross_matrices(n)
    T = cross_matrices(ft)
    c_delta, S, Xd = _tangential_law(net)
    dft_dd = -np.einsum("ca,cb->cab", c_delta, n) + S @ Xd  # ∂f_t/∂d (Δδ = −n · Δd)
    Gw = S @ N  # ∂f_t/∂w
    A = -kn[:, None, None] * nn + (Fn / r)[:, None, None] * P + dft_dd
    Qd = -(T @ P) / r[:, None, None] + N @ dft_dd
    Qw = N @ Gw
    X = np.zeros_like(A)
    if net.lever_arm == "contact":  # the arm R − δ/2 shortens as the overlap grows: Δa = (n · Δd)/2
        X = -0.5 * np.einsum("ca,cb->cab", np.cross(n, ft), n)
    return {"A": A, "Qd": Qd, "Qw": Qw, "Gw": Gw, "X": X, "dft_dd": dft_dd}


def _contact_jacobian(net: ContactNetwork) -> np.ndarray:
    """(nc, 12, 12): ∂(F_i, τ_i, F_j, τ_j)/∂(u_i, θ_i, u_j, θ_j) of every contact."""
    b = _contact_blocks(net)
    A, Qd, Qw, Gw, X = b["A"], b["Qd"], b["Qw"], b["Gw"], b["X"]
    ai, aj = (x[:, None, None] for x in net.arms)
    J = np.zeros((net.n_contacts, 12, 12))
    # force on i: ΔF_i = A (Δu_i − Δu_j) + G_w (a_i Δθ_i + a_j Δθ_j)
    J[:, 0:3, 0:3], J[:, 0:3, 3:6], J[:, 0:3, 6:9], J[:, 0:3, 9:12] = A, ai * Gw, -A, aj * Gw
    J[:, 6:9] = -J[:, 0:3]
    # torques: τ_k = −a_k (n × f_t), Δτ_k = −a_k (Q_d Δd + Q_w w) + X Δd
    for row, a in ((3, ai), (9, aj)):
        Td = -a * Qd + X
        J[:, row:row + 3, 0:3], J[:, row:row + 3, 6:9] = Td, -Td
        J[:, row:row + 3, 3:6], J[:, row:row + 3, 9:12] = -a * ai * Qw, -a * aj * Qw
    return J


def _dof_index(net: ContactNetwork) -> np.ndarray:
    """(nc, 12) global DOF index of each contact's (u_i, θ_i, u_j, θ_j)."""
    base = np.arange(6)
    return np.concatenate([6 * net.i[:, None] + base, 6 * net.j[:, None] + base], axis=1)


def stiffness_matrix(net: ContactNetwork):
    """K (6N, 6N) scipy.sparse CSR with Δf = −K q (module docstring: DOF order and units). Not
    symmetric where contacts carry tangential load (the f_t/2δ and spring-turning terms)."""
    import scipy.sparse as sp

    J = _contact_jacobian(net)
    idx = _dof_index(net)
    rows = np.broadcast_to(idx[:, :, None], J.shape).ravel()
    cols = np.broadcast_to(idx[:, None, :], J.shape).ravel()
    size = 6 * net.n
    return sp.csr_matrix((-J.ravel(), (rows, cols)), shape=(size, size))


def spin_of_strain(H: np.ndarray) -> np.ndarray:
    """(3,) the continuum's rotation ½ ∇ × (H x) [rad] of a displacement gradient H (3, 3)."""
    return 0.5 * np.array([H[2, 1] - H[1, 2], H[0, 2] - H[2, 0], H[1, 0] - H[0, 1]])


def _unit_gradients() -> np.ndarray:
    """(6, 3, 3): H of a unit Voigt strain (tension positive, engineering shears u_i = γ x_j)."""
    H = np.zeros((6, 3, 3))
    for v, (a, b) in enumerate(VOIGT_PAIRS):
        H[v, a, b] = 1.0
    return H


def _affine_increments(net: ContactNetwork) -> tuple[np.ndarray, np.ndarray]:
    """(Δd (6, nc, 3), w (6, nc, 3)): each contact's branch increment and w = a_i Δθ_i + a_j Δθ_j of
    a unit Voigt strain applied affinely, the spheres turned with the continuum."""
    H = _unit_gradients()
    dd = np.einsum("vab,cb->vca", H, net.branch)
    ai, aj = net.arms
    spin = np.array([spin_of_strain(h) for h in H])  # (6, 3)
    w = spin[:, None, :] * (ai + aj)[None, :, None]
    return dd, w


def strain_coupling(net: ContactNetwork) -> np.ndarray:
    """b (6N, 6): the generalised force [N, N m] per unit Voigt strain of the affine state (with the
    continuum's spin); the relaxed non-affine displacements solve K q = b."""
    blk = _contact_blocks(net)
    dd, w = _affine_increments(net)
    ai, aj = net.arms
    dF = np.einsum("cab,vcb->vca", blk["A"], dd) + np.einsum("cab,vcb->vca", blk["Gw"], w)
    nxd = np.einsum("cab,vcb->vca", blk["Qd"], dd) + np.einsum("cab,vcb->vca", blk["Qw"], w)
    Xd = np.einsum("cab,vcb->vca", blk["X"], dd)
    dtau_i = -ai[None, :, None] * nxd + Xd
    dtau_j = -aj[None, :, None] * nxd + Xd
    b = np.zeros((6, net.n, 6))
    for v in range(6):
        np.add.at(b[v], net.i, np.concatenate([dF[v], dtau_i[v]], axis=1))
        np.add.at(b[v], net.j, np.concatenate([-dF[v], dtau_j[v]], axis=1))
    return b.reshape(6, 6 * net.n).T


def _voigt_of_pv(M: np.ndarray) -> np.ndarray:
    """(..., 6) −(p_xx, p_yy, p_zz, p_yz, p_xz, p_xy) from (..., 3, 3) p_ab."""
    return -np.stack([M[..., a, b] for a, b in VOIGT_PAIRS], axis=-1)


def stress_response(net: ContactNetwork):
    """(C_affine (6, 6) [Pa], S (6, 6N) scipy.sparse [Pa per DOF unit]): the Voigt stress per unit
    Voigt strain of the affine state, and its derivative with respect to the non-affine DOFs q, so
    that the stress increment of (strain e, q) is C_affine e + S q (LAMMPS' virial, with the volume
    change; module docstring)."""
    import scipy.sparse as sp

    blk = _contact_blocks(net)
    V = net.volume
    d = net.branch
    F = net.normal_force[:, None] * net.normal + net.tangential_force
    p = np.einsum("ca,cb->ab", d, F) / V
    dd, w = _affine_increments(net)
    dF = np.einsum("cab,vcb->vca", blk["A"], dd) + np.einsum("cab,vcb->vca", blk["Gw"], w)
    dpV = np.einsum("vca,cb->vab", dd, F) + np.einsum("ca,vcb->vab", d, dF)
    trH = np.trace(_unit_gradients(), axis1=1, axis2=2)
    dp = dpV / V - p[None] * trH[:, None, None]
    C_affine = _voigt_of_pv(dp).T  # column v: the stress of unit strain v
    # ∂(pV)_ab/∂u_i,g = δ_ag F_b + d_a A_bg (u_j: the negative); ∂/∂θ_k,g = d_a a_k (G_w)_bg
    ai, aj = net.arms
    eye = np.eye(3)
    du = np.einsum("ag,cb->cabg", eye, F) + np.einsum("ca,cbg->cabg", d, blk["A"])
    dth_i = np.einsum("ca,cbg->cabg", d, ai[:, None, None] * blk["Gw"])
    dth_j = np.einsum("ca,cbg->cabg", d, aj[:, None, None] * blk["Gw"])
    parts = [(du, 0, net.i), (dth_i, 3, net.i), (-du, 0, net.j), (dth_j, 3, net.j)]
    rows, cols, vals = [], [], []
    for arr, off, who in parts:
        s = -np.stack([arr[:, a, b, :] for a, b in VOIGT_PAIRS], axis=1) / V  # (nc, 6, 3)
        rows.append(np.broadcast_to(np.arange(6)[None, :, None], s.shape).ravel())
        cols.append(np.broadcast_to((6 * who[:, None] + off + np.arange(3)[None, :])[:, None, :], s.shape).ravel())
        vals.append(s.ravel())
    S = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(6, 6 * net.n))
    return C_affine, S


def born_tensor(net: ContactNetwork) -> np.ndarray:
    """C_ijkl (3, 3, 3, 3) [Pa] by virtual displacement (the lattice theory's
    :func:`~granwave.theory.stiffness.stiffness_tensor`): (1/V) Σ_c r² [(k_n − k_t) nnnn + (k_t/4)(δ_ik n_j n_l
    + δ_il n_j n_k + δ_jk n_i n_l + δ_jl n_i n_k)], no pre-stress terms."""
    n, r2 = net.normal, net.distance**2
    kn, kt = net.k_n, net.k_t
    eye = np.eye(3)
    nnnn = np.einsum("c,ci,cj,ck,cl->ijkl", r2 * (kn - kt), n, n, n, n)
    nn = np.einsum("c,ci,cj->ij", 0.25 * r2 * kt, n, n)
    sym = (np.einsum("ik,jl->ijkl", eye, nn) + np.einsum("il,jk->ijkl", eye, nn)
           + np.einsum("jk,il->ijkl", eye, nn) + np.einsum("jl,ik->ijkl", eye, nn))
    return (nnnn + sym) / net.volume


def load_bearing(net: ContactNetwork, min_contacts: int = 2) -> np.ndarray:
    """(N,) bool: the spheres left after removing, iteratively, those with fewer than ``min_contacts``
    contacts among the remaining ones (the relaxed solve's rattlers)."""
    alive = np.ones(net.n, dtype=bool)
    while True:
        live = alive[net.i] & alive[net.j]
        deg = np.bincount(net.i[live], minlength=net.n) + np.bincount(net.j[live], minlength=net.n)
        drop = alive & (deg < min_contacts)
        if not drop.any():
            return alive
        alive &= ~drop


_REFINE_STEPS = 12
"""Iterative refinement steps at most: each gains a factor of about the shift times K's condition number, which
grows with the box's length in bead diameters (a 4000-bead box 45 mm long needs more than two)."""


def solve_relaxed(K, b: np.ndarray, tol: float = 1e-8) -> tuple[np.ndarray, float]:
    """(q, residual): the non-affine displacements K q = b (b (n, m)) and max ‖K q − b‖ / max ‖b‖ over the
    columns. One sparse LU of K shifted by :data:`_REGULARISE` of its largest diagonal entry, ordered on
    the pattern of K + Kᵀ with diagonal pivots (K is nearly symmetric and positive on the load-bearing
    spheres: a fill of ~6e6 for 2000 beads instead of ~2e7), iterative refinement against the unshifted K
    while it gains; partial pivoting where that residual is above ``tol``."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as sla

    shift = _REGULARISE * float(np.max(np.abs(K.diagonal())))
    A = (K + shift * sp.identity(K.shape[0], format="csr")).tocsc()
    scale = max(float(np.max(np.linalg.norm(b, axis=0))), 1e-300)
    res = float("inf")
    for opts in (dict(permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options=dict(SymmetricMode=True)), {}):
        try:
            lu = sla.splu(A, **opts)
        except RuntimeError:  # an exactly singular pivot: the next ordering pivots
            continue
        q = lu.solve(b)
        res = float("inf")
        for step in range(_REFINE_STEPS):  # iterative refinement against the unshifted K: two steps, more while
            q_next = q + lu.solve(b - K @ q)  # the residual is above tol and falls
            if step == 0:
                q = q_next
                continue
            res_next = float(np.max(np.linalg.norm(K @ q_next - b, axis=0)) / scale)
            if not res_next < res:
                break
            q, res = q_next, res_next
            if res <= tol:
                break
        if res <= tol:
            break
    if not np.isfinite(res) or res > tol:
        raise InputError(f"the relaxed solve of the contact network did not converge (residual {res:.3g}): the packing "
                         "has floppy parts that the strain loads (a mechanism); it is not at a stable rest")
    return q, res


@dataclass(frozen=True)
class NetworkModuli:
    """The network's moduli (6, 6) [Pa] in the strain probe's convention (:mod:`granwave.signal.probe`):
    ``C_affine`` (affine strain, spheres turned with the continuum), ``C_relaxed`` (at rest again),
    ``correction`` = C_affine − C_relaxed (the non-affine relaxation); ``C_born`` the virtual-displacement
    tensor (Voigt) without pre-stress terms; ``pressure`` (3, 3) [Pa] the virial p_ab; ``n_relaxed``
    spheres in the relaxed solve, ``n_rattlers`` = N − n_relaxed; ``residual`` the solves' largest
    residual ‖K q − b‖ relative to the largest ‖b‖; ``asymmetry`` ‖K − Kᵀ‖_F / ‖K‖_F; ``mobilised`` the fraction
    of contacts at the Coulomb limit (|f_t| ≥ (1 − 1e-9) μ F_n); ``wall_s`` {stage: seconds}."""

    C_affine: np.ndarray
    C_relaxed: np.ndarray
    correction: np.ndarray
    C_born: np.ndarray
    pressure: np.ndarray
    n_relaxed: int
    n_rattlers: int
    residual: float
    asymmetry: float
    mobilised: float
    wall_s: dict


COULOMB = ("stick", "slide")
"""How :func:`network_moduli` treats the contacts at (or near) their Coulomb limit: ``stick`` (elastic: they keep
their tangential stiffness, the packing's linear response) or ``slide`` (those with |f_t| ≥ ``slide_above`` μ F_n
slide, whatever the strain's sign: their force follows the limit). A strain probe of finite ε slides those it
loads to the limit and sticks those it unloads: between the two."""

_SLIDING_TOL = 1e-5
"""The relaxed solve's residual allowed where contacts slide: a packing near yield, whose sliding contacts leave
it close to a mechanism (measured at K = 1.5, 11 % of the contacts sliding: 8e-7)."""


def network_moduli(net: ContactNetwork, min_contacts: int = 2, coulomb: str = "stick",
                   slide_above: float = 1.0 - 1e-9) -> NetworkModuli:
    """Affine and relaxed moduli of ``net`` (one sparse LU, six solves; see the module docstring), its contacts
    at the Coulomb limit treated as ``coulomb`` says (:data:`COULOMB`; ``slide_above``: the mobilisation
    |f_t|/(μ F_n) from which a contact slides)."""
    import time

    import scipy.sparse.linalg as sla

    from .stiffness import voigt

    _checks.choice("coulomb", coulomb, COULOMB)
    t0 = time.perf_counter()
    if net.n_contacts == 0:
        raise InputError("the packing holds no contacts: it has no stiffness")
    C_affine = stress_response(net)[0]
    keep = load_bearing(net, min_contacts)
    sub = net.subset(keep)
    if sub.n_contacts == 0:
        raise InputError(f"no sphere keeps {min_contacts} contacts: the packing carries no load")
    t1 = time.perf_counter()
    # the relaxed state from the load-bearing spheres alone: a removed sphere follows the strain until its
    # contacts' force increments vanish, and those contacts carry (almost) no force at rest
    if coulomb == "slide" and sub.friction > 0:
        sub = sub.with_sliding(sub.mobilisation >= slide_above)
    C_sub, S = stress_response(sub)
    K = stiffness_matrix(sub)
    b = strain_coupling(sub)
    t2 = time.perf_counter()
    q, res = solve_relaxed(K, b, _SLIDING_TOL if np.any(sub.sliding) else 1e-8)
    t3 = time.perf_counter()
    C_relaxed = C_sub + np.asarray(S @ q)
    asym = float(sla.norm(K - K.T) / sla.norm(K))
    at_limit = float(np.mean(net.at_limit)) if net.friction > 0 else 0.0
    return NetworkModuli(C_affine, C_relaxed, C_affine - C_relaxed, voigt(born_tensor(net)), net.virial(), int(keep.sum()),
                         int(net.n - keep.sum()), res, asym, at_limit,
                         {"geometry": t1 - t0, "assembly": t2 - t1, "solve": t3 - t2, "total": time.perf_counter() - t0})


def network_from_spheres(positions: np.ndarray, radii: np.ndarray, masses: np.ndarray, box, kn: float, kt: float,
                         friction: float = 0.0, lever_arm: str = "radius", ids: np.ndarray | None = None) -> ContactNetwork:
    """The network of spheres at ``positions`` (N, 3) [m] in the periodic orthogonal ``box`` (3,) [m] (lower
    corner at the origin), every overlapping pair a contact with an unloaded tangential spring (a packing
    written as a data file, before any tangential history: a lattice, or a packing's positions alone)."""
    from scipy.spatial import cKDTree

    x = np.asarray(positions, dtype=float)
    R = np.asarray(radii, dtype=float)
    L = np.asarray(box, dtype=float)
    if x.ndim != 2 or x.shape[1] != 3 or R.shape != (len(x),):
        raise InputError(f"positions must be (N, 3) and radii (N,), got {x.shape} and {R.shape}")
    if np.any(4.0 * R.max() >= L):
        raise InputError(f"the box {L.tolist()} m is not longer than two sphere diameters ({4.0 * R.max():.4g} m): a pair "
                         "would touch through two images at once")
    wrapped = np.mod(x, L)
    tree = cKDTree(wrapped, boxsize=L)
    pairs = tree.query_pairs(2.0 * R.max(), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    d = wrapped[i] - wrapped[j]
    d -= L * np.round(d / L)
    touch = np.linalg.norm(d, axis=1) < R[i] + R[j]
    i, j, d = i[touch], j[touch], d[touch]
    return ContactNetwork(R, np.asarray(masses, dtype=float), x, L, i, j, d, np.zeros_like(d), kn, kt, friction, ids,
                          lever_arm)
