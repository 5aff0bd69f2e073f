"""Vibrations of a packing's contact network: the dynamical matrix, the density of states g(ω), and
the dynamical structure factors S_L(k, ω), S_T(k, ω) at the box's wave vectors, hence ω(k), the
peak width Γ(k), c(k) = ω/k and Q⁻¹ = Γ/ω of the harmonic network.

The equations of motion linearised about rest are M q̈ = −K q (:mod:`granwave.theory.network`), M
the masses (3 per sphere) and moments of inertia I = (2/5) m R² (3 per sphere). Mass-weighted,
e = M^½ q, the dynamical matrix is D = M^-½ K_s M^-½ [s⁻²] with K_s = (K + Kᵀ)/2: K's antisymmetric
part (the loaded tangential springs' terms, ‖K − Kᵀ‖/‖K‖ ~ 5e-3 at 2 bar) moves no eigenvalue at first
order (eᵀ A e = 0 for real e), so the modes of D are those of the engine's linear dynamics to second
order in it. Eigenvalues ω² ≥ 0; rattlers (spheres without contacts) and the rigid translations are
zero modes, counted as such.

Structure factors. For a wave vector k of the periodic box (k = 2π m / L along an axis) and a
polarisation ê (ê ∥ k: longitudinal, ê ⊥ k: transverse), the mass-weighted plane wave
p_s = √(m_s / Σm) ê e^{i k·x_s} on each sphere's translations (zero on its rotations) is a unit
vector; its spectral measure over the normal modes e_l,

    S(k, ω) = Σ_l |⟨p | e_l⟩|² δ(ω − ω_l),   Σ_l |⟨p | e_l⟩|² = 1,

is the fraction of a plane wave's kinetic energy carried at each frequency: one δ at the lattice's
ω(k) for a crystal, a peak of width Γ for a disordered packing. It is exact from the full
eigen-decomposition (:func:`dense_modes`, for up to :data:`DENSE_LIMIT` degrees of freedom) or from
m Lanczos steps started at p (Gauss quadrature of the measure, exact in its first 2m moments,
:func:`lanczos_measure`); the two agree on the low-frequency peak (tested).

ω(k) and Γ(k). A plane wave of velocity set up at t = 0 keeps, at time t, the projection
C(t) = Σ_l w_l cos(ω_l t) on itself. Fitting A e^{−γt} cos(ωt + φ) to C(t) over a record (the same fit
:mod:`granwave.signal.modes` applies to a DEM wave's modes) gives ω(k) and the decay γ(k); the
Lorentzian's full width is Γ = 2γ and Q⁻¹ = Γ/ω. The phase velocity is c(k) = ω/k.

g(ω): the histogram of the eigenfrequencies (dense), or a kernel-polynomial estimate (Chebyshev
moments of D with a Jackson kernel, stochastic trace over random vectors) above DENSE_LIMIT;
normalised to ∫ g dω = 1 over all 6N degrees of freedom, with the translational part (the
weight of the modes on the spheres' translations) beside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import _checks
from ..errors import InputError
from .network import ContactNetwork, stiffness_matrix

__all__ = ["DENSE_LIMIT", "dynamical_matrix", "plane_wave", "box_wave_vectors", "dense_modes", "lanczos_measure",
           "lanczos_measures", "structure_factors",
           "Measure", "structure_factor", "ModePeak", "mode_peak", "fit_peak", "peak_times", "density_of_states", "DensityOfStates",
           "autocorrelation", "kick_response", "cosine_coefficients", "ChebyshevSpectrum",
           "chebyshev_spectrum"]

DENSE_LIMIT = 6000
"""Largest number of degrees of freedom (1000 spheres) diagonalised in full by default."""


def dynamical_matrix(net: ContactNetwork):
    """(D (6N, 6N) scipy.sparse CSR [s⁻²], asymmetry ‖K − Kᵀ‖_F/‖K‖_F): the mass-weighted symmetric part
    of the stiffness matrix, DOFs as in :mod:`granwave.theory.network`."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as sla

    K = stiffness_matrix(net)
    asym = float(sla.norm(K - K.T) / sla.norm(K)) if K.nnz else 0.0
    Ks = 0.5 * (K + K.T)
    w = 1.0 / np.sqrt(_masses(net))
    W = sp.diags(w)
    return (W @ Ks @ W).tocsr(), asym


def _masses(net: ContactNetwork) -> np.ndarray:
    """(6N,) m, m, m, I, I, I per sphere [kg, kg m²]."""
    return np.column_stack([np.repeat(net.masses[:, None], 3, axis=1), np.repeat(net.inertia[:, None], 3, axis=1)]).ravel()


def box_wave_vectors(net: ContactNetwork, axis: int = 2, m_max: int | None = None) -> np.ndarray:
    """(nm,) wave numbers k = 2π m / L_axis [rad/m], m = 1 .. m_max (default: to π over the mean sphere
    spacing, the shortest wave the packing carries)."""
    L = float(net.box[axis])
    if m_max is None:
        spacing = (net.volume / net.n) ** (1.0 / 3.0)
        m_max = max(1, int(L / (2.0 * spacing)))
    _checks.positive_int("m_max", m_max, 1)
    return 2.0 * math.pi * np.arange(1, m_max + 1) / L


def plane_wave(net: ContactNetwork, k: np.ndarray, polarization: np.ndarray) -> np.ndarray:
    """(6N,) complex unit vector p: √(m_s/Σm) ê e^{i k·x_s} on the translations, 0 on the rotations, for the
    wave vector ``k`` (3,) [rad/m] and the unit ``polarization`` ê (3,)."""
    k = np.asarray(k, dtype=float)
    e = _checks.unit_vector("polarization", polarization, 3)
    amp = np.sqrt(net.masses / net.masses.sum()) * np.exp(1j * (net.positions @ k))
    p = np.zeros((net.n, 6), dtype=complex)
    p[:, :3] = amp[:, None] * e[None, :]
    return p.ravel()


@dataclass(frozen=True)
class Measure:
    """A discrete spectral measure: ``omega`` (n,) [rad/s] ascending (negative: an unstable mode, −√|ω²|)
    and ``weight`` (n,) summing to the squared norm of its start vector (1 for a plane wave)."""

    omega: np.ndarray
    weight: np.ndarray


def _signed_sqrt(lam: np.ndarray) -> np.ndarray:
    return np.sign(lam) * np.sqrt(np.abs(lam))


def dense_modes(D) -> tuple[np.ndarray, np.ndarray]:
    """(ω² (n,) [s⁻²] ascending, eigenvectors (n, n) as columns) of the dense D (n ≤ DENSE_LIMIT by default)."""
    A = D.toarray() if hasattr(D, "toarray") else np.asarray(D)
    return np.linalg.eigh(A)


def lanczos_measure(D, start: np.ndarray, steps: int = 300) -> Measure:
    """The spectral measure of the real vector ``start`` under the symmetric ``D`` from ``steps`` Lanczos
    steps with full reorthogonalisation: Ritz frequencies and their weights (Gauss quadrature: exact for
    the first 2·steps moments; low and high ends converge first)."""
    return lanczos_measures(D, np.asarray(start, dtype=float)[:, None], steps)[0]


def lanczos_measures(D, starts: np.ndarray, steps: int = 300) -> list[Measure]:
    """:func:`lanczos_measure` of each column of ``starts`` (n, nv), run side by side (one sparse product
    with all nv vectors per step)."""
    import scipy.linalg as sl

    V = np.asarray(starts, dtype=float)
    n, nv = V.shape
    norm0 = np.linalg.norm(V, axis=0)
    live = norm0 > 0
    m = int(min(steps, n))
    Q = np.zeros((nv, m, n))
    alpha, beta = np.zeros((nv, m)), np.zeros((nv, m))
    length = np.full(nv, m)
    q = np.where(live, V / np.where(live, norm0, 1.0), 0.0).T  # (nv, n)
    done = ~live
    for j in range(m):
        Q[:, j] = q
        w = np.asarray(D @ q.T).T
        alpha[:, j] = np.einsum("bn,bn->b", q, w)
        w -= alpha[:, j, None] * q
        if j:
            w -= beta[:, j - 1, None] * Q[:, j - 1]
        for _ in range(2):  # full reorthogonalisation (twice is enough), as batched matrix products
            Qj = Q[:, : j + 1]
            w -= np.matmul(np.matmul(Qj, w[:, :, None]).transpose(0, 2, 1), Qj)[:, 0]
        beta[:, j] = np.linalg.norm(w, axis=1)
        stop = ~done & ((beta[:, j] <= 1e-13 * np.maximum(np.abs(alpha[:, j]), 1e-300)) | (j == m - 1))
        length[stop] = j + 1
        done |= stop
        if done.all():
            break
        q = np.where(done[:, None], 0.0, w / np.where(beta[:, j] > 0, beta[:, j], 1.0)[:, None])
    out = []
    for b in range(nv):
        if not live[b]:
            out.append(Measure(np.zeros(0), np.zeros(0)))
            continue
        mb = int(length[b])
        theta, U = sl.eigh_tridiagonal(alpha[b, :mb], beta[b, : mb - 1])
        out.append(Measure(_signed_sqrt(theta), norm0[b] ** 2 * U[0] ** 2))
    return out


def structure_factor(D, net: ContactNetwork, k: float, axis: int = 2, polarization: int | None = None,
                     modes: tuple[np.ndarray, np.ndarray] | None = None, steps: int = 300) -> Measure:
    """S(k, ω) as a :class:`Measure` for k [rad/m] along ``axis`` (0, 1, 2) with the displacement along
    ``polarization`` (an axis; default ``axis``: longitudinal). ``modes`` (ω², vectors) of
    :func:`dense_modes` give it exactly; otherwise from two Lanczos runs (the real and imaginary parts
    of the plane wave; D is real)."""
    kv = np.zeros(3)
    kv[axis] = k
    pol = np.eye(3)[axis if polarization is None else polarization]
    p = plane_wave(net, kv, pol)
    if modes is not None:
        lam, vec = modes
        w = np.abs(vec.T @ p.conj()) ** 2
        return Measure(_signed_sqrt(lam), w)
    parts = [lanczos_measure(D, part, steps) for part in (p.real, p.imag)]
    om = np.concatenate([x.omega for x in parts])
    w = np.concatenate([x.weight for x in parts])
    order = np.argsort(om)
    return Measure(om[order], w[order])


def structure_factors(D, net: ContactNetwork, ks: np.ndarray, axis: int = 2, polarization: int | None = None,
                      modes: tuple[np.ndarray, np.ndarray] | None = None, steps: int = 300) -> list[Measure]:
    """:func:`structure_factor` at each wave number of ``ks`` (nk,) [rad/m], the Lanczos runs side by side."""
    if modes is not None:
        return [structure_factor(D, net, float(k), axis, polarization, modes) for k in ks]
    pol = np.eye(3)[axis if polarization is None else polarization]
    starts = []
    for k in ks:
        kv = np.zeros(3)
        kv[axis] = k
        p = plane_wave(net, kv, pol)
        starts += [p.real, p.imag]
    meas = lanczos_measures(D, np.column_stack(starts), steps)
    out = []
    for a, b in zip(meas[0::2], meas[1::2]):
        om = np.concatenate([a.omega, b.omega])
        w = np.concatenate([a.weight, b.weight])
        order = np.argsort(om)
        out.append(Measure(om[order], w[order]))
    return out


def autocorrelation(measure: Measure, time: np.ndarray) -> np.ndarray:
    """C(t) = Σ_l w_l cos(ω_l t) (nt,): the projection on itself, at ``time`` (nt,) [s], of a plane wave of
    velocity set up at t = 0."""
    t = np.asarray(time, dtype=float)
    om = measure.omega
    grow = om < 0  # an unstable mode grows: cosh(|ω| t)
    return np.cos(np.outer(t, om[~grow])) @ measure.weight[~grow] + np.cosh(np.outer(t, -om[grow])) @ measure.weight[grow]


@dataclass(frozen=True)
class ModePeak:
    """One wave vector's peak: ``k`` [rad/m], ``omega`` [rad/s] and ``decay`` γ [1/s] of the damped cosine
    fitted to C(t) over ``duration`` [s]; ``width`` Γ = 2γ [rad/s] (the Lorentzian's full width),
    ``inverse_q`` Γ/ω, ``c`` = ω/k [m/s]; ``peak_weight`` the fraction of S(k, ω) within ω ± Γ (the coherent
    part of the plane wave's energy: exact from a discrete measure, lower from the kernel-polynomial density, whose
    kernel spreads a narrow peak)."""

    k: float
    omega: float
    decay: float
    duration: float
    peak_weight: float

    @property
    def width(self) -> float:
        return 2.0 * self.decay

    @property
    def inverse_q(self) -> float:
        return self.width / self.omega

    @property
    def c(self) -> float:
        return self.omega / self.k

    def to_dict(self) -> dict:
        return {"k": self.k, "omega": self.omega, "f": self.omega / (2 * math.pi), "c": self.c, "decay": self.decay,
                "width": self.width, "inverse_q": self.inverse_q, "duration": self.duration, "peak_weight": self.peak_weight}


def peak_times(k: float, speed: float, duration: float | None = None, periods: float = 8.0) -> np.ndarray:
    """The record a peak is fitted over: ``duration`` [s] (default ``periods`` periods of ω = ``speed`` · k),
    64 samples per period of that estimate, at least 256."""
    _checks.positive("k", k, "rad/m")
    _checks.positive("speed", speed, "m/s")
    w0 = speed * k
    T = duration if duration is not None else periods * 2.0 * math.pi / w0
    _checks.positive("duration", T, "s")
    nt = max(256, int(math.ceil(64 * T * w0 / (2.0 * math.pi))))
    return np.linspace(0.0, T, nt, endpoint=False)


def fit_peak(k: float, speed: float, time: np.ndarray, correlation: np.ndarray, weight_within=None) -> ModePeak:
    """The damped cosine A e^{−γt} cos(ωt + φ) fitted to ``correlation`` C(t) at ``time`` (the fit of
    :mod:`granwave.signal.modes`, started at ω = ``speed`` · k); ``weight_within(lo, hi)`` the fraction of S
    between two frequencies [rad/s] (NaN without it)."""
    from ..signal.modes import fit_mode

    fit = fit_mode(time, correlation, omega_guess=speed * k)
    pw = float(weight_within(fit.omega - 2.0 * fit.decay, fit.omega + 2.0 * fit.decay)) if weight_within else float("nan")
    return ModePeak(float(k), fit.omega, fit.decay, float(time[-1] + time[1] - time[0]), pw)


def mode_peak(measure: Measure, k: float, speed: float, duration: float | None = None, periods: float = 8.0) -> ModePeak:
    """The peak of the discrete S(k, ω) ``measure`` near ω ≈ ``speed`` · k (a long-wave estimate [m/s]): the
    damped cosine fitted to C(t) over :func:`peak_times` (a DEM wave's record, to compare with its mode fits)."""
    t = peak_times(k, speed, duration, periods)
    om, w = measure.omega, measure.weight
    total = max(float(np.sum(w)), 1e-300)
    return fit_peak(k, speed, t, autocorrelation(measure, t),
                    lambda lo, hi: np.sum(w[(om >= lo) & (om <= hi)]) / total)


@dataclass(frozen=True)
class DensityOfStates:
    """``omega`` (nb,) bin centres [rad/s]; ``g`` (nb,) [s/rad], ∫ g dω = 1 over the 6N DOFs;
    ``g_translational`` (nb,) its translational part (∫ = 1/2 for equal weight, the translations' share);
    ``omega_max`` [rad/s] the top of the spectrum; ``cutoff`` [rad/s] the frequency below which 99 % of the
    translational weight lies; ``zero_modes`` the number of modes with ω below 1e-6 ω_max (rigid
    translations, rattlers); ``method`` "dense" or "kpm"."""

    omega: np.ndarray
    g: np.ndarray
    g_translational: np.ndarray
    omega_max: float
    cutoff: float
    zero_modes: int
    method: str

    def to_dict(self) -> dict:
        return {"omega": self.omega.tolist(), "g": self.g.tolist(), "g_translational": self.g_translational.tolist(),
                "omega_max": self.omega_max, "cutoff": self.cutoff, "zero_modes": self.zero_modes, "method": self.method,
                "units": "omega rad/s, g s/rad (integral 1 over all 6N degrees of freedom)"}


def density_of_states(D, bins: int = 200, modes: tuple[np.ndarray, np.ndarray] | None = None, moments: int = 400,
                      vectors: int = 16, seed: int = 1) -> DensityOfStates:
    """g(ω) of ``D``: from ``modes`` (:func:`dense_modes`) as a histogram, else by the kernel polynomial
    method with ``moments`` Chebyshev moments and ``vectors`` random ±1 vectors (seeded)."""
    import scipy.sparse.linalg as sla

    n = D.shape[0]
    if modes is not None:
        lam, vec = modes
        om = _signed_sqrt(lam)
        top = float(om.max())
        trans = np.sum(vec.reshape(n // 6, 6, n)[:, :3, :] ** 2, axis=(0, 1))  # (n,) translational share
        edges = np.linspace(0.0, top * (1 + 1e-9), bins + 1)
        g, _ = np.histogram(np.clip(om, 0.0, None), bins=edges)
        gt, _ = np.histogram(np.clip(om, 0.0, None), bins=edges, weights=trans)
        dw = edges[1] - edges[0]
        order = np.argsort(om)
        cum = np.cumsum(trans[order]) / trans.sum()
        cutoff = float(om[order][np.searchsorted(cum, 0.99)])
        zero = int(np.sum(np.abs(om) < 1e-6 * top))
        return DensityOfStates(0.5 * (edges[1:] + edges[:-1]), g / (n * dw), gt / (n * dw), top, cutoff, zero, "dense")
    lam_max = float(sla.eigsh(D, k=1, which="LA", return_eigenvectors=False, tol=1e-6)[0])
    # the spectrum on [-0.01, 1.01] λ_max mapped to [-1, 1]
    lo, hi = -0.01 * lam_max, 1.01 * lam_max
    a, b = 0.5 * (hi - lo), 0.5 * (hi + lo)
    rng = np.random.default_rng(seed)
    mu = np.zeros(moments)
    mu_t = np.zeros(moments)
    tmask = np.zeros(n)
    tmask.reshape(n // 6, 6)[:, :3] = 1.0
    for _ in range(vectors):
        v = rng.choice((-1.0, 1.0), size=n)
        t0, t1 = v, (D @ v - b * v) / a
        for m in range(moments):
            tm = t0 if m == 0 else t1
            mu[m] += v @ tm
            mu_t[m] += (tmask * v) @ tm
            if m >= 1:
                t0, t1 = t1, 2.0 * (D @ t1 - b * t1) / a - t0
    mu /= vectors * n
    mu_t /= vectors * n
    M = np.arange(moments)
    jackson = ((moments - M + 1) * np.cos(np.pi * M / (moments + 1))
               + np.sin(np.pi * M / (moments + 1)) / np.tan(np.pi / (moments + 1))) / (moments + 1)
    omega_max = math.sqrt(lam_max)
    edges = np.linspace(0.0, omega_max * 1.0000001, bins + 1)
    om = 0.5 * (edges[1:] + edges[:-1])
    x = (om**2 - b) / a

    def density(mom):
        c = jackson * mom
        c[1:] *= 2.0
        rho = np.polynomial.chebyshev.chebval(x, c) / (np.pi * np.sqrt(1.0 - x**2))  # per unit x
        return np.clip(rho, 0.0, None) * 2.0 * om / a  # per unit ω: dλ = 2ω dω, dx = dλ / a

    g, gt = density(mu), density(mu_t)
    dw = edges[1] - edges[0]
    cum = np.cumsum(gt) * dw
    cutoff = float(om[min(np.searchsorted(cum, 0.99 * cum[-1]), len(om) - 1)])
    return DensityOfStates(om, g, gt, omega_max, cutoff, -1, "kpm")


def _spectrum_bounds(D) -> tuple[float, float]:
    """(lo, hi) [s⁻²] enclosing D's spectrum: its largest eigenvalue (Lanczos) and a lower end −1e-6 of it
    (zero modes and round-off; a mode below it would be a real instability)."""
    import scipy.sparse.linalg as sla

    lam_max = float(sla.eigsh(D, k=1, which="LA", return_eigenvectors=False, tol=1e-8)[0])
    return -1e-6 * lam_max, 1.001 * lam_max


def cosine_coefficients(time: np.ndarray, lo: float, hi: float, tol: float = 1e-12,
                        timestep: float | None = None) -> np.ndarray:
    """(nt, n_terms) Chebyshev coefficients c_n(t) of λ ↦ cos(t√λ) on [lo, hi] [s⁻²] (cosh(t√−λ) below 0), so
    that cos(t√D) = Σ_n c_n(t) T_n((D − b)/a), a = (hi − lo)/2, b = (hi + lo)/2; as many terms as the largest
    t needs, the tail below ``tol``. With ``timestep`` Δt [s]: the engine's velocity-Verlet map instead,
    cos(n θ(λ)) at n = t/Δt, cos θ = 1 − λΔt²/2 (its dispersion error, (ωΔt)²/24 in frequency, included)."""
    from scipy.fft import dct

    t = np.asarray(time, dtype=float)
    a, b = 0.5 * (hi - lo), 0.5 * (hi + lo)
    tmax = float(np.max(np.abs(t))) if t.size else 0.0
    n_terms = int(1.1 * tmax * math.sqrt(hi)) + 64
    for _ in range(4):
        nq = 2 * n_terms
        x = a * np.cos(np.pi * (np.arange(nq) + 0.5) / nq) + b
        root = np.sqrt(np.abs(x))
        if timestep is not None:  # the Verlet map's phase per step, θ(λ), and the step count of each time
            # cos θ = 1 − λΔt²/2 as sin(θ/2) = Δt√λ/2 (sinh below λ = 0): arccos(1 − ε) loses the digits
            # of a small ε, a phase noise that the step count multiplies into a 1e-12 floor of the series
            half = 0.5 * timestep * root
            if np.any(half[x >= 0] > 1.0):
                raise InputError(f"the time step {timestep:g} s is beyond the network's stability limit 2/omega_max")
            root = 2.0 * np.where(x >= 0, np.arcsin(np.minimum(half, 1.0)), np.arcsinh(half)) / timestep
        pos = x >= 0
        c = np.empty((len(t), n_terms))
        for lo_t in range(0, len(t), 256):  # (times, nodes) in chunks: memory ~ 256 nq
            tt = t[lo_t:lo_t + 256] if timestep is None else np.round(t[lo_t:lo_t + 256] / timestep) * timestep
            f = np.empty((len(tt), nq))
            f[:, pos] = np.cos(np.outer(tt, root[pos]))
            f[:, ~pos] = np.cosh(np.outer(tt, root[~pos]))
            c[lo_t:lo_t + 256] = (dct(f, type=2, axis=1) / nq)[:, :n_terms]  # c_n = (2/nq) Σ f cos(...)
        c[:, 0] *= 0.5
        tail = float(np.max(np.abs(c[:, -16:]))) if n_terms > 16 and len(t) else 0.0
        if tail <= tol:
            return c
        n_terms = int(1.5 * n_terms)
    raise InputError(f"the Chebyshev series of cos(t sqrt(D)) did not converge to {tol:g} (tail {tail:.3g}) up to "
                     f"t = {tmax:.4g} s: the network has an unstable mode or the record is far too long")


@dataclass(frozen=True)
class ChebyshevSpectrum:
    """Spectral measures of several start vectors by their Chebyshev moments: ``mu`` (nv, nm) the moments
    ⟨p|T_n((D − b)/a)|p⟩ (the real and imaginary parts of a plane wave summed), ``lo``, ``hi`` [s⁻²] the
    interval mapped onto [−1, 1]. Exact for every functional that is a polynomial of degree < nm in D:
    :meth:`autocorrelation` C(t) to the time the moments reach; :meth:`density` is the kernel-polynomial
    (Jackson) estimate of S(ω), a resolution of ~π (hi − lo)/(2 nm ω)."""

    mu: np.ndarray
    lo: float
    hi: float

    def autocorrelation(self, time: np.ndarray, timestep: float | None = None) -> np.ndarray:
        """(nv, nt) C(t) = ⟨p| cos(√D t) |p⟩."""
        c = cosine_coefficients(time, self.lo, self.hi, timestep=timestep)
        if c.shape[1] > self.mu.shape[1]:
            raise InputError(f"the record needs {c.shape[1]} Chebyshev moments, {self.mu.shape[1]} were computed")
        return self.mu[:, : c.shape[1]] @ c.T

    def density(self, omega: np.ndarray) -> np.ndarray:
        """(nv, nω) S(ω) [s/rad] at ``omega`` (nω,) [rad/s] > 0 (Jackson kernel), ∫ S dω = ⟨p|p⟩."""
        nm = self.mu.shape[1]
        M = np.arange(nm)
        g = ((nm - M + 1) * np.cos(np.pi * M / (nm + 1)) + np.sin(np.pi * M / (nm + 1)) / np.tan(np.pi / (nm + 1))) / (nm + 1)
        a, b = 0.5 * (self.hi - self.lo), 0.5 * (self.hi + self.lo)
        om = np.asarray(omega, dtype=float)
        x = np.clip((om**2 - b) / a, -1 + 1e-15, 1 - 1e-15)
        c = self.mu * g[None, :]
        c[:, 1:] *= 2.0
        T = np.cos(np.outer(np.arange(nm), np.arccos(x)))  # (nm, nω)
        rho = (c @ T) / (np.pi * np.sqrt(1.0 - x**2))[None, :]
        return np.clip(rho, 0.0, None) * (2.0 * om / a)[None, :]


def chebyshev_spectrum(D, starts: np.ndarray, moments: int, bounds: tuple[float, float] | None = None) -> ChebyshevSpectrum:
    """The Chebyshev moments of each column of ``starts`` (n, nv) (complex: its real and imaginary parts, D
    being real), ``moments`` of them from ``moments/2`` sparse products (μ_2n = 2⟨T_n|T_n⟩ − μ_0,
    μ_2n+1 = 2⟨T_n+1|T_n⟩ − μ_1)."""
    lo, hi = bounds if bounds is not None else _spectrum_bounds(D)
    a, b = 0.5 * (hi - lo), 0.5 * (hi + lo)
    P = np.asarray(starts)
    V = np.concatenate([P.real, P.imag], axis=1) if np.iscomplexobj(P) else P
    nv = P.shape[1]
    half = (moments + 1) // 2
    t0 = V.copy()
    t1 = (D @ t0 - b * t0) / a
    mu0 = np.einsum("nv,nv->v", V, t0)
    mu1 = np.einsum("nv,nv->v", V, t1)
    mu = np.zeros((V.shape[1], 2 * half + 1))
    mu[:, 0], mu[:, 1] = mu0, mu1
    for n in range(1, half + 1):
        mu[:, 2 * n] = 2.0 * np.einsum("nv,nv->v", t1, t1) - mu0
        mu[:, 2 * n - 1] = 2.0 * np.einsum("nv,nv->v", t1, t0) - mu1
        t0, t1 = t1, 2.0 * (D @ t1 - b * t1) / a - t0
    mu = mu[:, :moments]
    if np.iscomplexobj(P):
        mu = mu[:nv] + mu[nv:]
    return ChebyshevSpectrum(mu, lo, hi)


def kick_response(D, net: ContactNetwork, velocity: np.ndarray, time: np.ndarray, observe, tol: float = 1e-12,
                  timestep: float | None = None) -> np.ndarray:
    """The network's exact linear response to an initial velocity: ``velocity`` (N, 3) [m/s] on the spheres'
    translations at t = 0 (rotations at rest, no displacement), observed at ``time`` (nt,) [s] through
    ``observe`` (a matrix (no, 3N) acting on the spheres' velocities, flattened (N, 3)); returns (nt, no).
    The undamped motion is v(t) = M^-½ cos(√D t) M^½ v(0), evaluated by a Chebyshev expansion of
    cos(t√λ) on D's spectrum (as many terms as the largest t needs, the tail below ``tol``): one sparse
    product per term, whatever the number of times. With ``timestep`` Δt [s] it is instead what the
    engine's velocity-Verlet integration of the same linear system gives at the steps n = t/Δt: exactly
    v_n = cos(n θ(λ)) v_0 per mode, cos θ = 1 − λΔt²/2 (its dispersion error, (ωΔt)²/24 in frequency,
    is then in the answer too)."""
    t = np.asarray(time, dtype=float)
    v0 = np.asarray(velocity, dtype=float)
    if v0.shape != (net.n, 3):
        raise InputError(f"velocity must have shape ({net.n}, 3), got {v0.shape}")
    m6 = _masses(net)
    s = np.zeros((net.n, 6))
    s[:, :3] = v0
    s = s.ravel() * np.sqrt(m6)
    lo, hi = _spectrum_bounds(D)
    a, b = 0.5 * (hi - lo), 0.5 * (hi + lo)
    c = cosine_coefficients(t, lo, hi, tol, timestep)
    n_terms = c.shape[1]
    obs = observe if hasattr(observe, "shape") else np.asarray(observe)
    trans = np.zeros((net.n, 6), dtype=bool)
    trans[:, :3] = True
    trans = trans.ravel()
    w = 1.0 / np.sqrt(m6[trans])

    def seen(vec):
        return obs @ (vec[trans] * w)

    Ds = D
    t0, t1 = s, (Ds @ s - b * s) / a
    out = np.outer(c[:, 0], seen(t0)) + np.outer(c[:, 1], seen(t1))
    for n in range(2, n_terms):
        t0, t1 = t1, 2.0 * (Ds @ t1 - b * t1) / a - t0
        out += np.outer(c[:, n], seen(t1))
    return out
