"""Tests written against mutants that survived the mutation run (validation/mutation/README.md): each
holds the code to an answer of its own (a closed form written out here, or a second route to the same
number), so that the bug the mutant stands for fails here. Validation tests unless a docstring says
"regression guard". Engine-free.
"""

import math

import numpy as np
import pytest

from granwave import Hooke, HertzMindlin, InputError, Lattice, LinearSpring, confine
from granwave.theory.static import displacement_gradient, static_moduli

# --------------------------------------------------------------------------------------------------
# theory/static.py: the tangential springs and the particles' rotation, by the energy route
#
# W(F, θ) = ½ Σ_c [φ(|F b_c|) + ½ k_t |δ_c|²],  φ(l') = −f0 (l' − l) + ½ k_n (l' − l)²,
# δ_c = (I − n'n') (H b_c − 2 r θ × n_c)  (the tangential stretch of a contact when every sphere turns by θ),
# θ* minimises W at fixed F (W is quadratic in θ: its gradient and Hessian by complex steps are exact), and the
# Cauchy stress is σ = (1/(V det F)) ∂W/∂F(F, θ*) Fᵀ (the envelope theorem: ∂W/∂θ = 0 at θ*). To first order in
# the strain this is the stress granwave's static response must give; the moduli are central differences.


def _energy_moduli(lat, st, e=1e-6):
    b = lat.branch_vectors
    l0 = np.linalg.norm(b, axis=1)
    n0 = b / l0[:, None]
    r, V = lat.radius, lat.cell_volume

    def W(F, theta):
        H = F - np.eye(3)
        bp = b @ F.T
        lp = np.sqrt(np.sum(bp * bp, axis=1))
        n = bp / lp[:, None]
        rel = b @ H.T - 2 * r * np.cross(np.broadcast_to(theta, n0.shape), n0)
        dt = rel - n * np.sum(n * rel, axis=1)[:, None]
        x = lp - l0
        return 0.5 * np.sum(-st.force * x + 0.5 * st.k_n * x * x + 0.5 * st.k_t * np.sum(dt * dt, axis=1))

    h = 1e-30

    def grad_theta(F, theta):
        return np.array([W(F.astype(complex), theta + 1j * h * np.eye(3)[k]).imag / h for k in range(3)])

    def stress(F):
        theta = np.zeros(3)
        if st.k_t > 0:
            g0 = grad_theta(F, np.zeros(3))
            A = np.column_stack([grad_theta(F, np.eye(3)[k]) - g0 for k in range(3)])
            theta = np.linalg.lstsq(A, -g0, rcond=None)[0]
        dW = np.empty((3, 3))
        for i in range(3):
            for j in range(3):
                E = np.zeros((3, 3), dtype=complex)
                E[i, j] = 1j * h
                dW[i, j] = W(F + E, theta.astype(complex)).imag / h
        return dW @ F.T / (V * np.linalg.det(F))

    voigt = ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))
    C = np.empty((6, 6))
    for j, (p, q) in enumerate(voigt):
        Fp, Fm = np.eye(3), np.eye(3)
        Fp[p, q] += e
        Fm[p, q] -= e
        d = (stress(Fp) - stress(Fm)) / (2 * e)
        C[:, j] = [d[a, c] for a, c in voigt]
    return C


TANGENTIAL = {
    "sc-spring": lambda: confine(Lattice("sc", 1e-3, 2000.0), LinearSpring(1e5, 4e4)),
    "sc-soft-spring": lambda: confine(Lattice("sc", 1e-3, 2000.0), LinearSpring(1.0, 0.4)),  # k in N/m of order 1
    "bcc-hooke-confined": lambda: confine(Lattice("bcc", 1e-3, 2000.0), Hooke(1e5, 3e4), pressure=5e5),
    "fcc-hertz-2bar": lambda: confine(Lattice("fcc", 1e-3, 2500.0), HertzMindlin(59e9, 0.2), pressure=2e5),
}


@pytest.mark.parametrize("case", list(TANGENTIAL))
def test_static_moduli_with_tangential_springs_are_the_energy_route(case):
    lat, st = TANGENTIAL[case]()
    C = static_moduli(lat, st, 1e-6)
    ref = _energy_moduli(lat, st, 1e-6)
    np.testing.assert_allclose(C, ref, rtol=0, atol=1e-8 * np.abs(ref).max())


def test_static_moduli_of_sc_springs_closed_form():
    """Unloaded SC with springs k_n, k_t (l = 2r, V = l³): C11 = C22 = C33 = k_n/l, C44 = C55 = C66 = k_t/(2l)
    (a simple shear γ turns every sphere by γ/2 and stretches the axial and the transverse contacts by γl/2
    each), every other entry 0; Voigt order 11, 22, 33, 23, 13, 12."""
    kn, kt, l = 1e5, 4e4, 2e-3
    lat, st = confine(Lattice("sc", 1e-3, 2000.0), LinearSpring(kn, kt))
    expected = np.diag([kn / l] * 3 + [kt / (2 * l)] * 3)
    np.testing.assert_allclose(static_moduli(lat, st), expected, rtol=0, atol=1e-7 * kn / l)


def test_displacement_gradient_of_each_voigt_component():
    """Voigt order 11, 22, 33, 23, 13, 12: stretches on the diagonal, a shear (i, j) as u_i = γ x_j; the
    index is 0-5 only."""
    expected = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
    for k, (i, j) in enumerate(expected):
        H = np.zeros((3, 3))
        H[i, j] = 1e-3
        np.testing.assert_array_equal(displacement_gradient(k, 1e-3), H)
    for bad in (6, -1):
        with pytest.raises(InputError, match="Voigt index"):
            displacement_gradient(bad, 1e-3)


# --------------------------------------------------------------------------------------------------
# theory/stability.py: the highest frequency over the Brillouin zone, closed forms
#
# Central springs k (thesis lattices, l = 2r): D(q) = (k/m) Σ_c (1 − cos q·b_c) n nᵀ. The maximum lies on
# the zone boundary where the most contacts are in antiphase: square and sc at q = (π/l) x̂, ω² = 4k/m;
# hexagonal at the M point q = (2π/(√3 l)) ŷ, where the four inclined contacts are in antiphase,
# ω² = (k/m) · 2 · 2 · Σ_4 n_y² = 6k/m; bcc at H, q = (2π/a) x̂ (a = 2l/√3), all eight in antiphase,
# ω² = (k/m) · 2 · Σ_8 nnᵀ = 16k/(3m); fcc at X, eight contacts in antiphase, ω² = (k/m) · 2 · Σ_8 n_x² = 8k/m.


@pytest.mark.parametrize("name, w2_over_k_m", [("square", 4.0), ("sc", 4.0), ("hexagonal", 6.0), ("bcc", 16.0 / 3.0),
                                               ("fcc", 8.0)])
def test_omega_max_over_the_zone_closed_form(name, w2_over_k_m):
    from granwave.theory.stability import eigenvalue_range_bz, omega_max_bz

    k, r, rho = 1e5, 1e-3, 2000.0
    lat, st = confine(Lattice(name, r, rho), LinearSpring(k))
    m = rho * (math.pi * r**2 if lat.dim == 2 else 4.0 / 3.0 * math.pi * r**3)
    assert omega_max_bz(lat, st) == pytest.approx(math.sqrt(w2_over_k_m * k / m), rel=1e-12)
    lo, hi = eigenvalue_range_bz(lat, st)
    assert hi == pytest.approx(w2_over_k_m * k / m, rel=1e-12) and abs(lo) < 1e-9 * hi  # the acoustic modes at q = 0


def test_unstable_preloaded_sc_lowest_mode_closed_form():
    """Frictionless one-sided SC under p: each contact adds −f0/l of transverse stiffness, f0 = p l² and
    k δ = f0, l = 2r − δ. The lowest mode over the zone is polarised along y at q = (π/l)(1, 0, 1): the x and z
    contacts in antiphase, ω² = −8 f0 / (l m); the highest 4k/m (q = (π/l) x̂, polarised along x)."""
    from granwave.theory.stability import eigenvalue_range_bz

    k, r, rho, p = 1e5, 1e-3, 2000.0, 2e5
    # k δ = p (2r − δ)²: the root below 2r
    a, b, c = p, -(4 * r * p + k), 4 * r * r * p
    delta = (-b - math.sqrt(b * b - 4 * a * c)) / (2 * a)
    l, f0 = 2 * r - delta, k * delta
    m = rho * 4.0 / 3.0 * math.pi * r**3
    lat, st = confine(Lattice("sc", r, rho), Hooke(k), pressure=p)
    assert lat.spacing == pytest.approx(l, rel=1e-12) and st.force == pytest.approx(f0, rel=1e-9)
    lo, hi = eigenvalue_range_bz(lat, st)
    assert lo == pytest.approx(-8 * f0 / (l * m), rel=1e-9)
    assert hi == pytest.approx(4 * k / m, rel=1e-12)


# --------------------------------------------------------------------------------------------------
# theory/dispersion.py: what a branch is (the eigenvalues, connected, with energy fractions for characters)


def _cases():
    out = {}
    for name in ("hexagonal", "sc", "bcc", "fcc"):
        for kt in (0.0, 1e3, 4e4):
            out[f"{name}-kt{kt:g}"] = (name, LinearSpring(1e5, kt))
    return out


CASES = _cases()
DIRECTIONS = {2: [None, (0.6, 0.8)], 3: [None, (1.0, 1.0, 0.0), (0.2, 0.3, 0.932737905308882)]}


def _unit(d):
    return None if d is None else np.asarray(d, float) / np.linalg.norm(d)


@pytest.mark.parametrize("case", list(CASES))
def test_branches_are_the_eigenvalues_and_characters_energy_fractions(case):
    """At every k the branches are a permutation of the signed √eigenvalues of the dynamical matrix (band
    connection reorders, never duplicates or drops a mode: on coarse grids the overlaps of two modes can pick
    the same successor, which then needs the optimal assignment), and each mode's character is a set of
    energy fractions: P, S, R ≥ 0 and P + S + R = 1 (the mass-weighted eigenvectors are unit vectors)."""
    from granwave.theory.dispersion import dispersion, dynamical_matrix

    name, law = CASES[case]
    lat, st = confine(Lattice(name, 1e-3, 2000.0), law)
    for d in DIRECTIONS[lat.dim]:
        u = _unit(d) if d is not None else np.eye(lat.dim)[-1]
        top = math.pi / float(np.max(np.abs(lat.branch_vectors @ u)))
        for nk in (8, 30):
            k = np.linspace(top / nk, top, nk)
            disp = dispersion(lat, st, direction=u, k=k)
            lam = np.linalg.eigvalsh(dynamical_matrix(lat, st, k[:, None] * u[None, :]))
            scale = np.abs(lam).max()
            lam = np.where(np.abs(lam) <= 1e-9 * scale, 0.0, lam)
            expected = np.sort(np.sign(lam) * np.sqrt(np.abs(lam)), axis=1).T
            np.testing.assert_allclose(np.sort(disp.omega, axis=0), expected, rtol=1e-9, atol=1e-6 * math.sqrt(scale))
            ch = disp.character
            assert ch.min() > -1e-12
            np.testing.assert_allclose(ch.sum(axis=-1), 1.0, atol=1e-12)


def test_coupled_shear_rotation_characters_closed_form():
    """SC with tangential springs along z: u_x couples to θ_y through the mass-weighted 2 × 2 block
    [[A, B], [B*, C]] (closed forms in tests/test_mutants.py); the eigenvector of eigenvalue λ is ∝ (B, λ − A),
    so the mode's S fraction is |B|² / (|B|² + (λ − A)²) and its R fraction the rest."""
    from granwave.theory.dispersion import dispersion

    lat, st = confine(Lattice("sc", 1e-3, 2000.0), LinearSpring(1e5, 4e4))
    m = 2000.0 * 4.0 / 3.0 * math.pi * 1e-9
    inertia = 0.4 * m * 1e-6
    l, a, kt = 2e-3, 1e-3, 4e4
    q = np.linspace(0.1, 0.9, 9) * math.pi / l
    c, s = np.cos(q * l), np.sin(q * l)
    A = 2 * (1 - c) * kt / m
    C = a**2 * kt * (6 + 2 * c) / inertia
    B2 = (2 * a * kt * s) ** 2 / (m * inertia)
    disp = dispersion(lat, st, k=q)
    for sign in (-1.0, 1.0):
        lam = (A + C) / 2 + sign * np.sqrt(((A - C) / 2) ** 2 + B2)
        s_frac = B2 / (B2 + (lam - A) ** 2)
        for j in range(len(q)):
            rows = np.flatnonzero(np.isclose(disp.omega[:, j], math.sqrt(lam[j]), rtol=1e-9))
            assert len(rows) == 2  # u_x–θ_y and u_y–θ_x alike
            for b in rows:
                np.testing.assert_allclose(disp.character[b, j], [0.0, s_frac[j], 1.0 - s_frac[j]], atol=1e-9)


def test_band_connection_through_near_crossings():
    """BCC with weak tangential springs along z, 200 wave numbers: the branches as connected must be smooth
    curves whose slope is their group velocity (Hellmann–Feynman, from the eigenvectors): central differences
    of ω(k) along each connected branch match it to 2 % of the largest group velocity (measured 0.7 %; a
    branch that jumps to another mode at a near crossing is off by its whole slope difference)."""
    from granwave.theory.dispersion import dispersion

    lat, st = confine(Lattice("bcc", 1e-3, 2000.0), LinearSpring(1e5, 1e3))
    top = math.pi / lat.layer_spacing
    k = np.linspace(top / 200, top, 200)
    d = dispersion(lat, st, k=k)
    fd = np.gradient(d.omega, k, axis=1)
    err = np.abs(fd - d.group_velocity)[:, 1:-1]
    assert err.max() < 0.02 * np.abs(d.group_velocity).max()


def test_bcc_central_springs_have_a_zero_branch_along_110():
    """Central-force BCC has C11 = C12: the wave along [110] polarised along [1-10] has no stiffness at any k
    (its contacts are either in phase or perpendicular to the polarisation): a branch exactly 0 (not reported
    unstable from round-off of order 1e-16 of the largest eigenvalue), and v_S = 0."""
    from granwave.theory.dispersion import dispersion

    lat, st = confine(Lattice("bcc", 1e-3, 2000.0), LinearSpring(1e5))
    d = dispersion(lat, st, direction=np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0))
    zero = [b for b in range(3) if np.all(d.omega[b] == 0.0)]
    assert len(zero) == 1 and d.polarization[zero[0]] == "S"
    assert np.all(d.omega >= 0.0) and d.v_S[0] == 0.0


def test_k_grid_is_k_min_to_k_max_in_steps_of_half_k_min():
    """k_min = 2π/((N−1)h), k_max = π/h = (N−1)/2 k_min: the grid k_min (1 + j/2), j = 0 .. N−3, N − 2 points,
    ending at k_max, for every column of 4 to 300 layers (for some N, e.g. 10, numpy's arange already reaches
    k_max to round-off: no duplicate then)."""
    from granwave.theory.dispersion import k_grid

    lat = Lattice("bcc", 1e-3, 2000.0)
    h = lat.layer_spacing
    for n_layers in range(4, 301):
        kmin = 2 * math.pi / ((n_layers - 1) * h)
        k = k_grid(lat, n_layers)
        np.testing.assert_allclose(k, kmin * (1 + 0.5 * np.arange(n_layers - 2)), rtol=1e-12, err_msg=str(n_layers))
        assert k[-1] == pytest.approx(math.pi / h, rel=1e-14)


def test_dispersion_defaults_are_the_thesis_column():
    """Without k: the grid of a 200-layer column along the layer axis (thesis Table 4.6), also in the report."""
    from granwave.theory.dispersion import dispersion
    from granwave.theory.report import lattice_report

    lat = Lattice("fcc", 1e-3, 2000.0)
    h = lat.layer_spacing
    d = dispersion(*confine(lat, LinearSpring(1e5)))
    assert d.k[0] == pytest.approx(2 * math.pi / (199 * h), rel=1e-12) and d.k[-1] == pytest.approx(math.pi / h, rel=1e-12)
    assert len(d.k) == 198 and d.k_min == pytest.approx(d.k[0], rel=1e-12) and d.k_max == pytest.approx(d.k[-1], rel=1e-12)
    rep, disp = lattice_report(lat, LinearSpring(1e5))
    assert rep.n_layers == 200 and rep.k_min == pytest.approx(2 * math.pi / (199 * h), rel=1e-12) and len(disp.k) == 198


def test_dispersion_at_one_wave_number_and_refusals():
    from granwave.theory.dispersion import dispersion

    lat, st = confine(Lattice("sc", 1e-3, 2000.0), LinearSpring(1e5))
    d = dispersion(lat, st, k=np.array([500.0]))
    m = 2000.0 * 4.0 / 3.0 * math.pi * 1e-9
    assert d.omega.shape == (3, 1) and d.omega[0, 0] == pytest.approx(2 * math.sqrt(1e5 / m) * math.sin(500.0 * 1e-3), rel=1e-12)
    for bad in (np.array([]), np.array([0.0, 1.0]), np.array([np.nan]), np.array([[1.0]])):
        with pytest.raises(InputError, match="wave numbers"):
            dispersion(lat, st, k=bad)


def test_long_wave_speeds_are_omega_over_k_at_the_documented_k():
    """The documented slope: ω/k at k0 = 1e-4 π/h. SC chain: ω = 2 √(k/m) sin(k0 l / 2); the eigenvalue
    2 (1 − cos k0 l) k/m carries the round-off of 1 − cos at k0 l = 3e-4 (≤ 2e-9 relative in ω): held to 3e-9.
    (The slope at 2 k0 would be 1.2e-8 slower.)"""
    from granwave.theory.dispersion import long_wave_speeds

    lat, st = confine(Lattice("sc", 1e-3, 2000.0), LinearSpring(1e5))
    m, l = 2000.0 * 4.0 / 3.0 * math.pi * 1e-9, 2e-3
    k0 = 1e-4 * math.pi / l
    v_p, v_s = long_wave_speeds(lat, st)
    assert v_p == pytest.approx(2 * math.sqrt(1e5 / m) * math.sin(k0 * l / 2) / k0, rel=3e-9)
    assert list(v_s) == [0.0, 0.0]


def test_group_velocity_at_zero_and_at_very_low_frequency():
    """Documented: the group velocity is 0 where ω = 0 (the shear branches of central-force SC) and dω/dk
    elsewhere, also where ω is below 1 rad/s: a 1 mm SC chain at k = 1e-3 .. 3e-3 rad/m (ω < 0.7 rad/s) moves
    at l √(k/m) cos(kl/2) (the eigenvalue's 1 − cos(kl) carries a relative round-off of 1e-4 there)."""
    from granwave.theory.dispersion import dispersion

    lat, st = confine(Lattice("sc", 1e-3, 2000.0), LinearSpring(1e5))
    m, l = 2000.0 * 4.0 / 3.0 * math.pi * 1e-9, 2e-3
    d = dispersion(lat, st, k=np.array([1e-3, 2e-3, 3e-3]))
    assert 0.0 < d.omega[0].max() < 1.0
    np.testing.assert_allclose(d.group_velocity[0], l * math.sqrt(1e5 / m) * np.cos(d.k * l / 2), rtol=1e-3)
    d = dispersion(lat, st)
    assert np.all(d.omega[d.branch("S")] == 0.0) and np.all(d.group_velocity[d.branch("S")] == 0.0)


def test_polarized_long_wave_speed_two_routes_and_closed_form():
    """The dynamical-matrix route (long_wave_speed_along) against the Christoffel route (polarized_speed) for
    every shear wave along the layer axis that exists, and the closed form of central-force FCC along z:
    v_S = √(G / ρ_bulk), G = k/(√2 l), ρ_bulk = √2 m / l³; to 5e-8, the dispersion of the slope taken at
    k0 = 1e-4 π/h (O((k0 h)²) = 1e-7 times the branch's curvature)."""
    from granwave.theory.dispersion import long_wave_speed_along
    from granwave.theory.stiffness import polarized_speed

    cases = [confine(Lattice("fcc", 1e-3, 2000.0), LinearSpring(1e5)),
             confine(Lattice("bcc", 1e-3, 2000.0), LinearSpring(1e5, 3e4)),
             confine(Lattice("hexagonal", 1e-3, 2000.0), LinearSpring(1e5)),
             confine(Lattice("fcc", 1e-3, 2500.0), HertzMindlin(59e9, 0.2), pressure=2e5)]
    for lat, st in cases:
        for pol in np.eye(lat.dim)[:-1]:
            v = long_wave_speed_along(lat, st, pol)
            assert v == pytest.approx(polarized_speed(lat, st, pol), rel=5e-8)
        # the P polarization is found too
        assert long_wave_speed_along(lat, st, np.eye(lat.dim)[-1]) == pytest.approx(
            polarized_speed(lat, st, np.eye(lat.dim)[-1]), rel=5e-8)
    m, l, k = 2000.0 * 4.0 / 3.0 * math.pi * 1e-9, 2e-3, 1e5
    lat, st = cases[0]
    v_s = math.sqrt(k / (math.sqrt(2) * l) / (math.sqrt(2) * m / l**3))
    assert long_wave_speed_along(lat, st, [1.0, 0.0, 0.0]) == pytest.approx(v_s, rel=5e-8)


def test_branch_labels_come_from_the_long_wave_end():
    """Hexagonal disks with k_t = k_n along x, sampled at 0.01 and 1 × the zone top: at the long-wave end the
    two acoustic branches are the translations (P, S) and the optical one the rotation, which starts at
    ω² = 2 a² k_t Z / I = 24 k_t / m (disks: I = m r²/2, a = r, Z = 6); at the zone top the shear and rotation
    characters have swapped, and the labels must not follow them."""
    from granwave.theory.dispersion import dispersion

    lat, st = confine(Lattice("hexagonal", 1e-3, 2000.0), LinearSpring(1e5, 1e5))
    m = 2000.0 * math.pi * 1e-6
    top = math.pi / 2e-3
    d = dispersion(lat, st, direction=[1.0, 0.0], k=np.array([0.01, 1.0]) * top)
    assert d.polarization == ("P", "S", "R")
    assert d.omega[2, 0] == pytest.approx(math.sqrt(24 * 1e5 / m), rel=1e-3)
    assert d.omega[0, 0] / d.k[0] == pytest.approx(d.v_P, rel=1e-3) and d.omega[1, 0] / d.k[0] == pytest.approx(d.v_S[0], rel=1e-3)


def test_branches_are_listed_by_their_long_wave_frequency():
    """Regression guard of a convention (Dispersion's rows: P, then S, then R, each group by its frequency at
    the first k): SC with weak tangential springs along [111], where two rotational branches cross before the
    second wave number."""
    from granwave.theory.dispersion import dispersion

    lat, st = confine(Lattice("sc", 1e-3, 2000.0), LinearSpring(1e5, 1e3))
    u = np.ones(3) / math.sqrt(3)
    top = math.pi / float(np.max(np.abs(lat.branch_vectors @ u)))
    d = dispersion(lat, st, direction=u, k=np.array([0.01, 0.5]) * top)
    assert d.polarization == ("P", "S", "S", "R", "R", "R")
    for g in "PSR":
        w0 = d.omega[d.branch(g), 0]
        assert np.all(np.diff(w0) >= 0), g
    w1 = d.omega[d.branch("R"), 1]
    assert np.any(np.diff(w1) < 0)  # they do cross: the order is the long-wave one, not the second k's


# --------------------------------------------------------------------------------------------------
# theory/stiffness.py: polarized speeds off the cubic axes


def test_polarized_speeds_of_sc_along_110_closed_form():
    """SC with springs k_n, k_t (C11 = k_n/l, C12 = 0, C44 = C66 = k_t/(2l), ρ_bulk = m/l³) along
    d = (1, 1, 0)/√2: Γ11 = Γ22 = (C11 + C66)/2, Γ12 = (C12 + C66)/2, Γ33 = C44, so the normal modes are
    L (1, 1, 0)/√2: l √((k_n + k_t)/(2m)); T (1, −1, 0)/√2: l √(k_n/(2m)); T z: l √(k_t/(2m)). A polarisation
    that is not a normal mode (x) is refused."""
    from granwave.theory.stiffness import polarized_speed

    kn, kt, l = 1e5, 4e4, 2e-3
    m = 2000.0 * 4.0 / 3.0 * math.pi * 1e-9
    lat, st = confine(Lattice("sc", 1e-3, 2000.0), LinearSpring(kn, kt))
    d = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    for pol, v in (((1, 1, 0), l * math.sqrt((kn + kt) / (2 * m))), ((1, -1, 0), l * math.sqrt(kn / (2 * m))),
                   ((0, 0, 1), l * math.sqrt(kt / (2 * m)))):
        p = np.array(pol, float) / np.linalg.norm(pol)
        assert polarized_speed(lat, st, p, d) == pytest.approx(v, rel=1e-12)
    with pytest.raises(InputError, match="not a normal mode"):
        polarized_speed(lat, st, np.array([1.0, 0.0, 0.0]), d)
