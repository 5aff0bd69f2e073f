"""Analytical lattice theory against closed forms derived by hand, symmetry,
cross-method consistency and the thesis' Tables 4.4, 4.5, 4.6 and 4.7."""

import math

import numpy as np
import pytest
from conftest import thesis_state

from granwave import HertzMindlin, Hooke, InputError, Lattice, LinearSpring, confine
from granwave.theory import (
    dispersion,
    k_range,
    modulus_along,
    rotate_tensor,
    stiffness_tensor,
    voigt,
    wave_speeds,
)
from granwave.thesis import TABLE_4_4, TABLE_4_5, TABLE_4_7

K, R, RHO = 1e5, 1e-3, 2000.0

# closed forms of M = C_dddd along the last axis for k_n = k, frictionless (derived in
# validation/theory/README.md): square k, hexagonal 9k/(4√3), sc k/(2r), bcc √3k/(6r), fcc k/(√2 r)
M_CLOSED = {
    "square": K,
    "hexagonal": 9 * K / (4 * math.sqrt(3)),
    "sc": K / (2 * R),
    "bcc": math.sqrt(3) * K / (6 * R),
    "fcc": K / (math.sqrt(2) * R),
}


def test_compressional_modulus_closed_form(lattice_name):
    lat, st = thesis_state(lattice_name)
    C = stiffness_tensor(lat, st)
    ez = np.eye(lat.dim)[-1]
    assert modulus_along(C, ez) == pytest.approx(M_CLOSED[lattice_name], rel=1e-13)
    ws = wave_speeds(lat, st)
    assert ws.M == pytest.approx(M_CLOSED[lattice_name], rel=1e-13)
    assert ws.v_P == pytest.approx(math.sqrt(M_CLOSED[lattice_name] / lat.rho_bulk), rel=1e-13)


@pytest.mark.parametrize("name", ["square", "sc"])
def test_chain_dispersion(name):
    """Square and SC along an axis are 1D chains: ω = 2√(k/m)|sin(ka/2)|, and the
    transverse branches are identically zero without tangential stiffness."""
    lat, st = thesis_state(name)
    d = dispersion(lat, st, n_layers=200)
    a = lat.layer_spacing
    expected = 2 * np.sqrt(K / lat.mass) * np.abs(np.sin(d.k * a / 2))
    assert d.polarization[0] == "P"
    np.testing.assert_allclose(d.omega[d.branch("P")[0]], expected, rtol=1e-12)
    assert np.all(d.omega[d.branch("S")] == 0.0)
    assert np.all(d.v_S == 0.0)
    # group velocity: a cos(ka/2) √(k/m)
    vg = a * np.sqrt(K / lat.mass) * np.cos(d.k * a / 2)
    np.testing.assert_allclose(d.group_velocity[0], vg, rtol=1e-9, atol=1e-9 * vg.max())


@pytest.mark.parametrize("name", ["square", "sc"])
def test_omega_max_equals_2pi_over_collision_time(name):
    lat, st = thesis_state(name)
    t_c = math.pi * math.sqrt(lat.mass / K)
    d = dispersion(lat, st)
    assert d.k[-1] == pytest.approx(math.pi / lat.layer_spacing)
    assert d.omega_max_P == pytest.approx(2 * math.pi / t_c, rel=1e-13)


def test_hexagonal_isotropy():
    """The hexagonal lattice is elastically isotropic: the same C in every rotated
    frame, the same speeds in every direction, and C11 = 3 C12 = 3 C66 (Cauchy)."""
    for law, load in ((LinearSpring(K), {}), (LinearSpring(K, 3e4), {}), (HertzMindlin(), {"pressure": 1e3})):
        lat, st = confine(Lattice("hexagonal", R, RHO), law, **load)
        C = stiffness_tensor(lat, st)
        ref = wave_speeds(lat, st)
        for ang in np.linspace(0, math.pi, 7):
            c, s = math.cos(ang), math.sin(ang)
            Rm = np.array([[c, -s], [s, c]])
            np.testing.assert_allclose(rotate_tensor(C, Rm), C, rtol=0, atol=1e-12 * C.max())
            ws = wave_speeds(lat, st, [c, s])
            assert ws.v_P == pytest.approx(ref.v_P, rel=1e-12)
            assert ws.v_S[0] == pytest.approx(ref.v_S[0], rel=1e-12)
    lat, st = thesis_state("hexagonal")
    V = voigt(stiffness_tensor(lat, st))
    assert V[0, 0] == pytest.approx(3 * V[0, 1], rel=1e-13)
    assert V[0, 1] == pytest.approx(V[2, 2], rel=1e-13)


def _cubic_frame(name):
    """Rotation from granwave's frame to the conventional cubic axes."""
    if name != "fcc":
        return np.eye(3)
    c = 1 / math.sqrt(2)
    return np.array([[c, c, 0], [-c, c, 0], [0, 0, 1]])


@pytest.mark.parametrize("name", ["sc", "bcc", "fcc"])
@pytest.mark.parametrize("kt", [0.0, 4e4])
def test_cubic_symmetry(name, kt):
    """In its cubic axes C has the cubic form: C11 = C22 = C33, C12 = C13 = C23,
    C44 = C55 = C66, all other Voigt entries zero; and it is invariant under the
    4-fold rotation about each axis."""
    lat, st = confine(Lattice(name, R, RHO), LinearSpring(K, kt))
    C = rotate_tensor(stiffness_tensor(lat, st), _cubic_frame(name))
    V = voigt(C)
    tol = 1e-12 * np.abs(V).max()
    assert np.allclose(np.diag(V)[:3], V[0, 0], atol=tol)
    assert np.allclose(np.diag(V)[3:], V[3, 3], atol=tol)
    assert np.allclose([V[0, 1], V[0, 2], V[1, 2]], V[0, 1], atol=tol)
    mask = np.zeros((6, 6), bool)
    mask[:3, :3] = True
    mask[3:, 3:] = np.eye(3, dtype=bool)
    assert np.all(np.abs(V[~mask]) <= tol)
    quarter = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    for Rm in (quarter, quarter[[2, 0, 1]][:, [2, 0, 1]]):
        np.testing.assert_allclose(rotate_tensor(C, Rm), C, atol=tol)


def test_cauchy_relations_for_central_forces(lattice_name):
    """Frictionless (central-force) contacts: C_ijkl fully symmetric, C12 = C66 (2D),
    C12 = C44 (3D, cubic axes); a tangential stiffness breaks it."""
    lat, st = thesis_state(lattice_name)
    C = stiffness_tensor(lat, st)
    for perm in ("ikjl", "iljk", "kjil"):
        np.testing.assert_allclose(np.einsum(f"ijkl->{perm}", C), C, atol=1e-12 * C.max())
    lat2, st2 = confine(Lattice(lattice_name, R, RHO), LinearSpring(K, 3e4))
    C2 = stiffness_tensor(lat2, st2)
    assert not np.allclose(np.einsum("ijkl->ikjl", C2), C2, atol=1e-6 * C2.max())


def test_zero_shear_speed_of_frictionless_square_and_sc():
    for name in ("square", "sc"):
        lat, st = thesis_state(name)
        ws = wave_speeds(lat, st)
        assert np.all(ws.v_S == 0.0)
        assert ws.G == 0.0


@pytest.mark.parametrize(
    "name,expected", [("sc", ["P", "S", "S"]), ("bcc", ["P", "S", "S"]), ("fcc", ["P", "S", "S"])]
)
def test_degeneracies_along_001(name, expected):
    """Along [001]: the two S branches of SC, BCC and FCC coincide (4-fold axis);
    BCC's P branch coincides with them too (Σ n nᵀ ∝ I over its 8 contacts)."""
    lat, st = thesis_state(name)
    d = dispersion(lat, st)
    assert list(d.polarization) == expected
    s = d.branch("S")
    np.testing.assert_allclose(d.omega[s[0]], d.omega[s[1]], rtol=1e-10, atol=1e-9)
    if name == "bcc":
        np.testing.assert_allclose(d.omega[0], d.omega[s[0]], rtol=1e-10)
        # ω² = (8k/3m)(1 - cos kh)
        h = lat.layer_spacing
        np.testing.assert_allclose(d.omega[0], np.sqrt(8 * K / (3 * lat.mass) * (1 - np.cos(d.k * h))), rtol=1e-12)
    # pure polarisations even where degenerate
    assert np.all(d.character[0, :, 0] > 1 - 1e-9)
    assert np.all(d.character[s, :, 1] > 1 - 1e-9)


@pytest.mark.parametrize(
    "law,load",
    [
        (LinearSpring(K), {}),
        (LinearSpring(K, 3e4), {}),
        (Hooke(K, 2e4), {"overlap": 1e-5}),
        (HertzMindlin(59e9, 0.2), {"pressure": 2e5}),
    ],
    ids=["frictionless", "tangential", "hooke-prestressed", "hertz-mindlin"],
)
@pytest.mark.parametrize("direction", ["axis", "diagonal", "generic"])
def test_dispersion_slope_equals_christoffel(lattice_name, law, load, direction):
    """Two independent routes to the long-wave speeds agree: the small-k slopes of
    the dynamical matrix (with rotational DOFs and preload) and the Christoffel
    matrix of the virtual-displacement stiffness tensor."""
    lat, st = confine(Lattice(lattice_name, R, RHO), law, **load)
    dvec = {"axis": None, "diagonal": np.ones(lat.dim), "generic": np.arange(1.0, lat.dim + 1)}[direction]
    ws = wave_speeds(lat, st, dvec)
    d = dispersion(lat, st, dvec)
    assert d.v_P == pytest.approx(ws.v_P, rel=1e-7)
    np.testing.assert_allclose(d.v_S, ws.v_S, rtol=1e-7, atol=1e-7 * ws.v_P)
    n_branches = lat.dim + (0 if st.k_t == 0 else (1 if lat.dim == 2 else 3))
    assert d.omega.shape == (n_branches, len(d.k))


def test_group_velocity_matches_finite_difference():
    lat, st = confine(Lattice("fcc", R, RHO), LinearSpring(K, 3e4))
    d = dispersion(lat, st, [1.0, 2.0, 3.0])
    k = d.k
    dk = 1e-6 * k.max()
    hi = dispersion(lat, st, [1.0, 2.0, 3.0], k=k + dk)
    lo = dispersion(lat, st, [1.0, 2.0, 3.0], k=k - dk)
    fd = (hi.omega - lo.omega) / (2 * dk)
    inner = slice(5, -5)  # away from ends and possible branch crossings
    ok = np.abs(hi.omega - lo.omega)[:, inner] > 0
    np.testing.assert_allclose(d.group_velocity[:, inner][ok], fd[:, inner][ok], rtol=1e-4, atol=1e-3)


def test_prestress_softens_transverse_modes():
    """A compressed one-sided contact adds -f₀/l transverse stiffness: a frictionless
    square lattice under compression has an unstable (negative) shear branch."""
    lat, st = confine(Lattice("square", R, RHO), Hooke(K), overlap=1e-5)
    ws = wave_speeds(lat, st)
    d = dispersion(lat, st)
    f0_over_l = st.force / lat.spacing
    # v_S² = -(f0/l) l² · 2 / (2 m) ⇒ v_S = -√(f0 l / m) (sign marks instability)
    assert ws.v_S[0] == pytest.approx(-math.sqrt(f0_over_l * lat.spacing**2 / lat.mass), rel=1e-12)
    assert np.all(d.omega[d.branch("S")] < 0)
    assert np.all(np.isnan(d.group_velocity[d.branch("S")]))


def test_duffy_mindlin_fcc():
    """FCC of Hertz–Mindlin spheres: C11 = (k_n + k_t)/(√2 R) in cubic axes
    (Duffy & Mindlin 1957), at the compressed spacing."""
    lat, st = confine(Lattice("fcc", 1e-3, 2500.0), HertzMindlin(59e9, 0.2), pressure=2e5)
    C = rotate_tensor(stiffness_tensor(lat, st), _cubic_frame("fcc"))
    Rc = lat.spacing / 2
    assert voigt(C)[0, 0] == pytest.approx((st.k_n + st.k_t) / (math.sqrt(2) * Rc), rel=1e-12)


@pytest.mark.parametrize("lattice_name", list(TABLE_4_4))
def test_thesis_table_4_4_ingredients(lattice_name):
    s4, lb, V, M = TABLE_4_4[lattice_name]
    lat, st = thesis_state(lattice_name)
    n3 = lat.normals[:, -1]
    assert np.sum(n3**4) == pytest.approx(s4, rel=1e-13)
    assert lat.spacing == pytest.approx(lb * R)
    if lattice_name == "bcc":
        # thesis: V = 4√3 r³; the volume per particle consistent with its own ψ = √3π/8 is 32/(3√3) r³
        assert lat.cell_volume == pytest.approx(32 / (3 * math.sqrt(3)) * R**3, rel=1e-13)
        assert V * R**3 / lat.cell_volume == pytest.approx(9 / 8, rel=1e-13)
    else:
        assert lat.cell_volume == pytest.approx(V * R**lat.dim, rel=1e-13)


@pytest.mark.parametrize("lattice_name", list(TABLE_4_5))
def test_thesis_tables_4_5_and_4_7(lattice_name):
    """Virtual displacement (4.5) and dispersion (4.7) as printed, to their rounding.
    BCC in Table 4.5 is the thesis' inconsistent entry: it used V = 4√3 r³. With the
    volume per particle of its own Table 4.2 both methods give M = √3k/(6r) = 28.87 MPa,
    which is Table 4.7's value; the printed 25.66 MPa is exactly 8/9 of it."""
    lat, st = thesis_state(lattice_name)
    ws = wave_speeds(lat, st)
    d = dispersion(lat, st)
    v7, M7 = TABLE_4_7[lattice_name]
    assert d.v_P == pytest.approx(v7, rel=4e-4)  # thesis took a finite-k slope
    assert ws.M == pytest.approx(M7, rel=1e-3)
    v5, M5 = TABLE_4_5[lattice_name]
    if lattice_name == "bcc":
        assert ws.M == pytest.approx(28.8675e6, rel=1e-5)
        assert M5 == pytest.approx(ws.M * 8 / 9, rel=5e-4)
        assert v5 == pytest.approx(ws.v_P * math.sqrt(8 / 9), rel=5e-4)
    else:
        assert ws.v_P == pytest.approx(v5, abs=0.006)
        assert ws.M == pytest.approx(M5, rel=5e-4)


def test_thesis_table_4_6_k_range(lattice_name):
    lat = Lattice(lattice_name, R)
    N = 200
    kmin, kmax = k_range(lat, N)
    expected_kmin = {
        "square": math.pi / ((N - 1) * R),
        "hexagonal": 2 * math.pi / ((N - 1) * math.sqrt(3) * R),
        "sc": math.pi / ((N - 1) * R),
        "bcc": math.sqrt(3) * math.pi / ((N - 1) * R),
        "fcc": math.sqrt(2) * math.pi / ((N - 1) * R),
    }[lattice_name]
    expected_kmax = {
        "square": math.pi / (2 * R),
        "hexagonal": math.pi / (math.sqrt(3) * R),
        "sc": math.pi / (2 * R),
        "bcc": math.sqrt(3) * math.pi / (2 * R),
        "fcc": math.sqrt(2) * math.pi / (2 * R),
    }[lattice_name]
    assert kmin == pytest.approx(expected_kmin, rel=1e-13)
    assert kmax == pytest.approx(expected_kmax, rel=1e-13)
    d = dispersion(*thesis_state(lattice_name), n_layers=N)
    assert d.k[0] == pytest.approx(kmin) and d.k[-1] == pytest.approx(kmax)
    np.testing.assert_allclose(np.diff(d.k)[:-1], kmin / 2, rtol=1e-9)


def test_bad_direction():
    lat, st = thesis_state("sc")
    with pytest.raises(InputError, match="non-zero"):
        wave_speeds(lat, st, [0, 0, 0])
    with pytest.raises(InputError, match="3 components"):
        dispersion(lat, st, [0, 1])
    with pytest.raises(InputError, match="k must"):
        dispersion(lat, st, k=np.array([-1.0, 2.0]))
