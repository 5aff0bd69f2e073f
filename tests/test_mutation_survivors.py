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


# --------------------------------------------------------------------------------------------------
# signal/arrival.py


def test_parabolic_offset_vertex_and_bounds():
    """Through y(−1), y(0), y(1) of y = c − (x − x0)² the vertex is x0 exactly (|x0| < ½ when y(0) is the
    largest); collinear or flat samples give 0; an offset beyond half a sample (the middle sample is not the
    maximum) is clipped to ±½, as documented."""
    from granwave.signal.arrival import parabolic_offset

    for x0 in (-0.49, -0.2, 0.0, 0.13, 0.4):
        y = [5.0 - (x - x0) ** 2 for x in (-1.0, 0.0, 1.0)]
        assert parabolic_offset(*y) == pytest.approx(x0, abs=1e-14)
    assert parabolic_offset(1.0, 1.0, 1.0) == 0.0 and parabolic_offset(1.0, 2.0, 3.0) == 0.0
    assert parabolic_offset(3.0, 2.0, 0.0) == -0.5 and parabolic_offset(0.0, 2.0, 3.0) == 0.5


def test_trace_checks():
    from granwave.signal.arrival import first_peak_samples, onset_samples

    with pytest.raises(InputError, match="1D"):
        onset_samples(np.ones((4, 2)), 0.5)
    with pytest.raises(InputError, match="1D"):
        first_peak_samples(np.array([0.0, 1.0]), 0.5)  # the peak picker needs three samples
    for bad in (0.0, 1.5, -0.1):
        with pytest.raises(InputError, match="rel_height"):
            onset_samples(np.array([0.0, 1.0, 0.0]), bad)
    assert onset_samples(np.array([0.0, 0.5, 1.0]), 1.0) == 2.0  # the maximum itself is a valid level


def test_kinetic_energy_of_vector_velocities():
    """½ m |v|² per sample, for (nt, nr, 3) and (nt, nr, 2) components and for one component."""
    from granwave.signal.arrival import kinetic_energy

    v = np.arange(24, dtype=float).reshape(2, 4, 3) * 1e-3
    np.testing.assert_allclose(kinetic_energy(v, 2e-6), 0.5 * 2e-6 * (v[..., 0] ** 2 + v[..., 1] ** 2 + v[..., 2] ** 2),
                               rtol=1e-15)
    np.testing.assert_allclose(kinetic_energy(v[..., :2], 3.0), 1.5 * (v[..., 0] ** 2 + v[..., 1] ** 2), rtol=1e-15)
    np.testing.assert_allclose(kinetic_energy(v[..., 0], 3.0), 1.5 * v[..., 0] ** 2, rtol=1e-15)


def test_onset_level_is_relative_to_the_trace_maximum():
    """A kinetic-energy-like trace of scale 2.5e-9 J: the onset at ρ of the maximum is t0 + ρ T (the level is
    ρ × max, not ρ alone); the default ρ is 0.1."""
    from granwave.signal.arrival import onset_samples

    T, dt, t0, amp = 1.0, 1.0 / 7.0, 1.0 + 0.37 / 7.0, 2.5e-9
    y = amp * np.clip((np.arange(40) * dt - t0) / T, 0.0, 1.0)
    for rel in (0.2, 0.5, 0.8):
        assert onset_samples(y, rel) * dt == pytest.approx(t0 + rel * T, abs=1e-12)
    y = amp * np.clip((np.arange(200) * dt / 7.0 - t0) / T, 0.0, 1.0)  # Δt = T/49: the 10 % level is on the rise
    assert onset_samples(y) * dt / 7.0 == pytest.approx(t0 + 0.1 * T, abs=1e-12)


def test_first_peak_picks_the_first_lobe_above_one_percent():
    """Documented: the first local maximum at or after the first sample reaching rel_height (default 1 %)
    of the largest value, refined by the parabola through it and its neighbours; a maximum at sample 0 counts
    (the kicked source: x[0] >= x[1]); three samples suffice."""
    from granwave.signal.arrival import first_peak_samples

    x = np.zeros(60)
    x[10:15] = [0.005, 0.012, 0.015, 0.012, 0.005]  # a 1.5 % precursor lobe, its vertex at 12
    x[30:35] = [0.3, 0.8, 1.0, 0.8, 0.3]
    assert first_peak_samples(x) == pytest.approx(12.0, abs=1e-12)
    assert first_peak_samples(x, 0.02) == pytest.approx(32.0, abs=1e-12)
    assert first_peak_samples(np.array([0.0, 1.0, 0.0])) == 1.0
    assert first_peak_samples(np.array([1.0, 0.6, 0.3, 0.1])) == 0.0
    # sample 0 above the level but below sample 1: not a maximum, the first one is at 1 (vertex by the parabola)
    y = np.array([0.5, 0.6, 0.4, 1.0, 0.0])
    assert first_peak_samples(y) == pytest.approx(1.0 + 0.5 * (0.5 - 0.4) / (0.5 - 1.2 + 0.4), abs=1e-12)


def test_xcorr_delays_checks_shapes():
    from granwave.signal.arrival import xcorr_delays

    with pytest.raises(InputError, match="signals must be"):
        xcorr_delays(np.zeros((10, 3)), np.zeros(9))
    with pytest.raises(InputError, match="signals must be"):
        xcorr_delays(np.zeros(10), np.zeros(10))


def _burst(t, t0, width, f):
    return np.exp(-0.5 * ((t - t0) / width) ** 2) * np.cos(2 * np.pi * f * (t - t0))


def test_pulse_band_uses_the_documented_window():
    """pulse_band = dominant_frequency of the trace under the documented window: 1 within 3 Δ of the peak,
    cos²(π/2 (r − 3)) for 3 ≤ r < 4 (r = |i − peak| / Δ), 0 beyond, Δ = peak − onset. The trace carries bursts
    of other frequencies inside the flat part (−2 Δ), in the taper (+3.5 Δ) and outside (+5 Δ, −6 Δ), so that
    every part of the window changes the answer; the window written here is the reference."""
    from granwave.signal.arrival import dominant_frequency, pulse_band

    dt, n = 1e-7, 4000
    t = np.arange(n) * dt
    peak, delta = 1500.0, 60.0
    tp = peak * dt
    s = (np.exp(-0.5 * ((t - tp) / 40e-7) ** 2) + 0.3 * _burst(t, tp - 2 * delta * dt, 8e-7, 2e5)
         + 0.3 * _burst(t, tp + 3.5 * delta * dt, 8e-7, 4e5) + 0.5 * _burst(t, tp + 5 * delta * dt, 8e-7, 8e5)
         + 0.5 * _burst(t, tp - 6 * delta * dt, 8e-7, 6e5))
    r = np.abs(np.arange(n) - peak) / delta
    w = np.where(r <= 3.0, 1.0, np.where(r < 4.0, np.cos(0.5 * np.pi * (r - 3.0)) ** 2, 0.0))
    expected = dominant_frequency(s * w, dt)
    got = pulse_band(np.column_stack([s, s]), np.array([peak - delta, peak - delta]), np.array([peak, peak]), dt)
    np.testing.assert_allclose(got, expected, rtol=1e-12)
    # picks that are missing or less than half a sample apart give no band
    out = pulse_band(np.column_stack([s, s, s]), np.array([np.nan, peak - 0.3, peak - 0.5]), np.array([peak, peak, peak]), dt)
    assert np.isnan(out[0]) and np.isnan(out[1]) and np.isfinite(out[2])
    with pytest.raises(InputError, match="one onset and peak per column"):
        pulse_band(np.column_stack([s, s]), np.array([1.0]), np.array([2.0]), dt)
    with pytest.raises(InputError, match="one onset and peak per column"):
        pulse_band(s, np.array([1.0]), np.array([2.0]), dt)


def test_dominant_frequency_is_scale_free_and_checks_its_input():
    """The energy-weighted mean frequency does not depend on the amplitude (a 1e-9 pulse as a unit one, the
    Gaussian's closed form 1/(2π^{3/2} σ)); at least 4 samples, 1D or 2D; dt > 0."""
    from granwave.signal.arrival import dominant_frequency

    dt, sigma = 5e-8, 4e-6
    t = np.arange(8000) * dt
    g = np.exp(-0.5 * ((t - 2e-4) / sigma) ** 2)
    f = dominant_frequency(g, dt)
    assert f == pytest.approx(1 / (2 * math.pi**1.5 * sigma), rel=2e-3)
    assert dominant_frequency(1e-9 * g, dt) == pytest.approx(f, rel=1e-12)
    assert math.isnan(dominant_frequency(np.zeros(16), dt))
    assert np.isfinite(dominant_frequency(np.array([0.0, 1.0, 0.5, 0.0]), dt))
    for bad in (np.zeros(3), np.zeros((4, 2, 2))):
        with pytest.raises(InputError, match="signal must be"):
            dominant_frequency(bad, dt)
    with pytest.raises(InputError, match="dt"):
        dominant_frequency(g, 0.0)


def test_arrival_times_default_level_is_one_percent():
    from granwave.signal.arrival import arrival_times

    x = np.zeros(60)
    x[10:15] = [0.005, 0.012, 0.015, 0.012, 0.005]
    x[30:35] = [0.3, 0.8, 1.0, 0.8, 0.3]
    t = 2.0 + 0.5 * np.arange(60)
    assert arrival_times(x[:, None], t)[0] == pytest.approx(2.0 + 0.5 * 12.0, abs=1e-12)
    assert arrival_times(x[:, None], t, 0.02)[0] == pytest.approx(2.0 + 0.5 * 32.0, abs=1e-12)


def test_arrival_times_checks_and_origin():
    from granwave.signal.arrival import arrival_times

    with pytest.raises(InputError, match="uniformly sampled"):
        arrival_times(np.ones((1, 2)), np.array([0.0]))
    with pytest.raises(InputError, match="uniformly sampled"):
        arrival_times(np.ones((4, 2)), np.array([0.0, 1.0, 2.5, 3.0]))
    x = np.array([[0.0], [1.0], [0.0]])
    assert arrival_times(x, np.array([7.0, 7.5, 8.0]))[0] == 7.5


def test_speed_fit_errors_against_scipy():
    """The standard errors the fits report, against scipy's own estimators on the same data: the linear fit's
    slope error (scipy.stats.linregress), the three-term front fit's covariance (scipy.optimize.curve_fit,
    s² (JᵀJ)⁻¹ with s² the residual variance over n − p), propagated to v = 1/slope as σ_v = σ_s / s²; and
    the residuals' rms. The smallest receiver counts the fits accept (3 and 4) work."""
    from scipy.optimize import curve_fit
    from scipy.stats import linregress

    from granwave.signal.arrival import front_fit_speed, linear_fit_speed

    x = np.linspace(1e-3, 2e-2, 12)
    noise = 1e-7 * np.sin(7.3 * np.arange(12))  # deterministic "noise"
    t = x / 600.0 + 3e-6 + noise
    fit = linear_fit_speed(x, t)
    ref = linregress(x, t)
    assert fit.v == pytest.approx(1 / ref.slope, rel=1e-10)
    assert fit.v_err == pytest.approx(ref.stderr / ref.slope**2, rel=1e-8)
    res = t - (ref.slope * x + ref.intercept)
    assert fit.residual_rms == pytest.approx(math.sqrt(np.mean(res**2)), rel=1e-8) and fit.n == 12
    # the front model t = d/v + b d^(1/3) + c
    d = x - 5e-4
    t2 = d / 550.0 + 2e-5 * np.cbrt(d) + 1e-6 + noise
    front = front_fit_speed(x, t2, x_source=5e-4)
    popt, pcov = curve_fit(lambda dd, a, b, c: a * dd + b * np.cbrt(dd) + c, d, t2, p0=[1 / 550.0, 2e-5, 1e-6])
    assert front.v == pytest.approx(1 / popt[0], rel=1e-7)
    assert front.v_err == pytest.approx(math.sqrt(pcov[0, 0]) / popt[0] ** 2, rel=1e-5)
    r2 = t2 - (popt[0] * d + popt[1] * np.cbrt(d) + popt[2])
    assert front.residual_rms == pytest.approx(math.sqrt(np.mean(r2**2)), rel=1e-5) and front.n == 12
    assert math.isfinite(linear_fit_speed(x[:3], t[:3]).v) and math.isfinite(front_fit_speed(x[:4], t2[:4], 5e-4).v)
    with pytest.raises(InputError, match="at least 3"):
        linear_fit_speed(x[:2], t[:2])
    with pytest.raises(InputError, match="at least 4"):
        front_fit_speed(x[:3], t2[:3], 5e-4)


def test_xcorr_delays_refine_fractional_lags():
    """Gaussian pulses delayed by fractional samples: the cross-correlation peak (a Gaussian of width σ√2,
    refined by a parabola through its top three lags) gives each delay to 0.02 samples."""
    from granwave.signal.arrival import xcorr_delays

    n, sigma = 400, 8.0
    i = np.arange(n)
    delays = np.array([0.0, 10.3, 20.75, -7.4, 33.5])
    sig = np.exp(-0.5 * ((i[:, None] - 150.0 - delays[None, :]) / sigma) ** 2)
    got = xcorr_delays(sig, sig[:, 0])
    np.testing.assert_allclose(got, delays, atol=0.02)


# --------------------------------------------------------------------------------------------------
# signal/fourier.py


def test_spectrum_axes_closed_form():
    """Periodic: k = 2π j/(nx dx), j = 0 .. nx/2; ω = 2π i/(nt' dt), nt' = 4 × the next power of two of nt,
    i = 0 .. nt'/2. Fixed-free: the record is extended to 2(2N − 1) receivers, so k = j π/((2N − 1) dx),
    j = 0 .. 2N − 1. A right-moving wave appears at k > 0, a left-moving one not at all (periodic); the
    fixed-free spectrum carries both (a column's standing modes are the sum of the two)."""
    from granwave.signal.fourier import space_time_spectrum

    nx, dx, nt, dt = 16, 1e-3, 300, 1e-6
    x, t = np.arange(nx) * dx, np.arange(nt) * dt
    k0, w0 = 2 * math.pi * 3 / (nx * dx), 2 * math.pi * 2048 * 10 / (2048 * dt * 40)
    right = np.cos(k0 * x[None, :] - w0 * t[:, None])
    spec = space_time_spectrum(right, dt, dx, "periodic")
    ntp = 4 * 512
    np.testing.assert_allclose(spec.k, 2 * math.pi * np.arange(nx // 2 + 1) / (nx * dx), rtol=1e-14)
    np.testing.assert_allclose(spec.omega, 2 * math.pi * np.arange(ntp // 2 + 1) / (ntp * dt), rtol=1e-14)
    assert spec.amplitude.shape == (ntp // 2 + 1, nx // 2 + 1) and spec.duration == pytest.approx(nt * dt)
    left = space_time_spectrum(np.cos(k0 * x[None, :] + w0 * t[:, None]), dt, dx, "periodic")
    assert left.amplitude[:, 3].max() < 1e-5 * spec.amplitude[:, 3].max()  # the Hann window's leakage only
    N = 10
    ff = space_time_spectrum(np.cos(k0 * x[None, :N] - w0 * t[:, None]), dt, dx, "fixed-free")
    np.testing.assert_allclose(ff.k, math.pi * np.arange(2 * N) / ((2 * N - 1) * dx), rtol=1e-14)
    ff_left = space_time_spectrum(np.cos(k0 * x[None, :N] + w0 * t[:, None]), dt, dx, "fixed-free")
    assert ff_left.amplitude.max() > 0.1 * ff.amplitude.max()


def test_spectrum_checks_its_input():
    from granwave.signal.fourier import space_time_spectrum

    for bad in (np.zeros((3, 8)), np.zeros((8, 3)), np.zeros(16), np.zeros((4, 4, 4))):
        with pytest.raises(InputError, match="field must have shape"):
            space_time_spectrum(bad, 1e-6, 1e-3)
    assert space_time_spectrum(np.zeros((4, 4)), 1e-6, 1e-3).amplitude.shape[1] == 3
    for dt, dx in ((0.0, 1e-3), (1e-6, 0.0), (-1.0, -1.0)):
        with pytest.raises(InputError, match="dt and dx"):
            space_time_spectrum(np.zeros((8, 8)), dt, dx)


def _synthetic_spectrum(peaks, nw=64, nk=12, dk=100.0, dw=50.0, width=1.5, floor=None, duration=1.0):
    """A Spectrum whose column j (k = j dk) holds Gaussians in ω, ``peaks[j] = [(bin, amplitude), ...]``: log A
    is a parabola around each, so the ridge's refinement is exact. Amplitudes below 1 throughout."""
    from granwave.signal.fourier import Spectrum

    w_bins = np.arange(nw, dtype=float)
    A = np.full((nw, nk), 1e-12) if floor is None else floor.copy()
    for j, lst in peaks.items():
        for b, a in lst:
            A[:, j] += a * np.exp(-0.5 * ((w_bins - b) / width) ** 2)
    return Spectrum(np.arange(nk) * dk, w_bins * dw, A, dk, dw, "periodic", duration)


def test_pick_ridge_refines_each_column_exactly():
    """Each kept column's pick is the vertex of its peak (exact for a Gaussian in log space), also one bin
    above the ignored ones and one bin below the top; a peak on the lowest counted bin or on the top bin is
    taken as it is (no neighbours to refine with); static bins 0-1 are ignored by default; columns weaker
    than 1e-3 of the strongest are left out by default (1.5e-3 kept, 5e-4 left out)."""
    from granwave.signal.fourier import pick_ridge

    nw = 64
    floor = np.full((nw, 12), 1e-12)
    floor[:2, :] = 0.9  # a static offset in the two lowest ω bins of every column
    peaks = {1: [(10.4, 0.5)], 2: [(3.3, 0.4)], 3: [(2.0, 0.3)], 4: [(nw - 1.7, 0.2)], 5: [(nw - 1.0, 0.2)],
             6: [(20.0, 0.5 * 1.5e-3)], 7: [(25.0, 0.5 * 5e-4)], 8: [(30.25, 0.45)]}
    spec = _synthetic_spectrum(peaks, nw=nw, floor=floor)
    r = pick_ridge(spec)
    np.testing.assert_allclose(r.k, [100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 800.0])
    np.testing.assert_allclose(r.omega / 50.0, [10.4, 3.3, 2.0, nw - 1.7, nw - 1.0, 20.0, 30.25], atol=1e-9)
    np.testing.assert_allclose(r.amplitude[[2, 6]], [spec.amplitude[2, 3], spec.amplitude[30, 8]], rtol=1e-12)
    for bad in (0.0, 1.0, 1.5):
        with pytest.raises(InputError, match="min_rel_amplitude"):
            pick_ridge(spec, min_rel_amplitude=bad)


def test_pick_ridge_phase_velocity_floor_and_periods():
    """min_phase_velocity masks ω < v k in each column (k = j dk for column j): a strong slow peak between
    v k_(j−1) and v k_j is skipped for the true one just above v k_j; the default (0) keeps the slow one.
    min_periods drops a pick whose ω duration / 2π is below it (default 0: none), and needs the record's
    duration."""
    from granwave.signal.fourier import Spectrum, pick_ridge

    dk, dw, v = 100.0, 50.0, 1.0  # v k_j is bin 2j
    peaks = {j: [(2 * j - 0.8, 0.6), (2 * j + 2.3, 0.3)] for j in range(2, 10)}
    spec = _synthetic_spectrum(peaks, nw=64, nk=12, dk=dk, dw=dw, width=0.25)
    j = np.arange(2, 10)
    slow = pick_ridge(spec)
    np.testing.assert_allclose(slow.k, j * dk)
    np.testing.assert_allclose(slow.omega / dw, 2 * j - 0.8, rtol=1e-4)
    fast = pick_ridge(spec, min_phase_velocity=v)
    np.testing.assert_allclose(fast.omega / dw, 2 * j + 2.3, rtol=1e-4)
    # periods: ω T / 2π with T = 2π / 500 s: a pick at ω holds ω / 500 periods
    spec_t = Spectrum(spec.k, spec.omega, spec.amplitude, dk, dw, "periodic", 2 * math.pi / 500.0)
    kept = pick_ridge(spec_t, min_periods=1.0)
    np.testing.assert_allclose(kept.k, slow.k[slow.omega / 500.0 >= 1.0])
    assert 0 < len(kept.k) < len(slow.k)
    nan_duration = Spectrum(spec.k, spec.omega, spec.amplitude, dk, dw, "periodic")
    with pytest.raises(InputError, match="duration"):
        pick_ridge(nan_duration, min_periods=1.0)
    assert len(pick_ridge(nan_duration).k) == len(slow.k)


def test_low_k_speed_defaults_and_checks():
    """ω/k = v + a k² + b k⁴ exactly: the default order 2 returns v, a, b (SI) with a zero error, on five points
    (the fewest order 2 accepts), also at k below 1 rad/m; order 0 fits the constant alone; orders that are not
    integers ≥ 0 and k_max ≤ 0 are refused."""
    from granwave.signal.fourier import Ridge, low_k_speed

    v = 600.0
    for k, a, b in ((np.linspace(100.0, 900.0, 5), -1e-4, 1e-10), (np.linspace(0.1, 0.9, 5), -1e-4 * 1e6, 1e-10 * 1e12)):
        w = k * (v + a * k**2 + b * k**4)
        fit = low_k_speed(Ridge(k, w, np.ones_like(k)), k_max=float(k.max()))
        assert fit.n == 5 and fit.v == pytest.approx(v, rel=1e-10) and fit.v_err < 1e-6 * v
        np.testing.assert_allclose(fit.coefficients, [v, a, b], rtol=1e-6)
    k = np.linspace(100.0, 900.0, 6)
    fit0 = low_k_speed(Ridge(k, 600.0 * k, np.ones_like(k)), 1e3, order=0)
    assert fit0.v == pytest.approx(600.0, rel=1e-12) and len(fit0.coefficients) == 1
    for order in (-1, 1.5):
        with pytest.raises(InputError, match="order"):
            low_k_speed(Ridge(k, 600.0 * k, np.ones_like(k)), 1e3, order=order)
    for kmax in (0.0, -1.0):
        with pytest.raises(InputError, match="k_max"):
            low_k_speed(Ridge(k, 600.0 * k, np.ones_like(k)), kmax)
