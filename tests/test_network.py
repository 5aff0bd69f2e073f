"""The contact network of a packing: its stiffness matrix against hand-derived entries and against the
engine's force law (transcribed, and LAMMPS itself), the FCC lattice written as a packing against the
lattice theory (moduli, P and S branches), and the relaxed moduli against the DEM strain probe."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from granwave import HertzMindlin, InputError
from granwave.theory.anisotropic import anisotropic_fcc
from granwave.theory.network import (ContactNetwork, born_tensor, load_bearing, network_from_spheres, network_moduli,
                                     stiffness_matrix, strain_coupling)
from granwave.theory.network_modes import dense_modes, dynamical_matrix, lanczos_measure, plane_wave, structure_factor
from granwave.theory.static import contacts_static_moduli
from granwave.theory.stiffness import voigt

GLASS = HertzMindlin(59e9, 0.2)
KN, KT = GLASS.gran_coefficients()
RHO = 2500.0


def _mass(r):
    return RHO * 4.0 / 3.0 * math.pi * r**3


# ---------------------------------------------------------------------- the engine's law, transcribed
def _lammps_forces(net: ContactNetwork, du: np.ndarray, dth: np.ndarray) -> np.ndarray:
    """(N, 6) forces and torques after one step of gran/hertz/history (its compute(), transcribed line by
    line from the LAMMPS source, no damping) in which every sphere moved by du (N, 3) and turned by
    dth (N, 3), starting from the network's stored springs: the reference the Jacobian is held against."""
    out = np.zeros((net.n, 6))
    for c in range(net.n_contacts):
        i, j = net.i[c], net.j[c]
        ri, rj = net.radii[i], net.radii[j]
        d = net.branch[c] + du[i] - du[j]  # del = x_i - x_j after the step
        rsq = d @ d
        r = math.sqrt(rsq)
        vr = du[i] - du[j]  # v dt
        vt = vr - d * (vr @ d) / rsq
        wr = (ri * dth[i] + rj * dth[j]) / r
        vtr = vt - np.array([d[2] * wr[1] - d[1] * wr[2], d[0] * wr[2] - d[2] * wr[0], d[1] * wr[0] - d[0] * wr[1]])
        shear = net.tangential[c] + vtr
        shear = shear - (shear @ d) / rsq * d  # rotate shear displacements
        poly = math.sqrt((ri + rj - r) * ri * rj / (ri + rj))
        ccel = KN * (ri + rj - r) / r * poly
        fs = -poly * KT * shear
        f = d * ccel + fs
        tor = np.cross(d, fs) / r
        out[i, :3] += f
        out[j, :3] -= f
        out[i, 3:] -= ri * tor
        out[j, 3:] -= rj * tor
    return out


def _fd_stiffness(net: ContactNetwork, h: float = 1e-12) -> np.ndarray:
    """K (6N, 6N) by central differences of :func:`_lammps_forces` (dense)."""
    n = net.n
    K = np.zeros((6 * n, 6 * n))
    for col in range(6 * n):
        s, k = divmod(col, 6)
        du, dth = np.zeros((n, 3)), np.zeros((n, 3))
        if k < 3:
            du[s, k] = h
        else:
            dth[s, k - 3] = h / net.radii[s]
        step = h if k < 3 else h / net.radii[s]
        K[:, col] = -(_lammps_forces(net, du, dth) - _lammps_forces(net, -du, -dth)).ravel() / (2.0 * step)
    return K


def _chain(xi_y: float = 0.0) -> ContactNetwork:
    """Two spheres of 0.5 mm along x touching twice (directly and across the period); the first contact's
    tangential spring xi_y [m] along y."""
    R, delta = 0.5e-3, 4e-7
    l = 2 * R - delta
    box = (2 * l, 5e-3, 5e-3)
    x = np.array([[0.0, 2e-3, 2e-3], [l, 2e-3, 2e-3]])
    d = np.array([[l, 0.0, 0.0], [l, 0.0, 0.0]])  # 1 - 0 directly; 0 - 1 across the period
    xi = np.array([[0.0, xi_y, 0.0], [0.0, 0.0, 0.0]])
    return ContactNetwork(np.full(2, R), np.full(2, _mass(R)), x, box, np.array([1, 0]), np.array([0, 1]), d, xi, KN, KT, 0.3)


def test_two_sphere_chain_against_hand_derived_entries():
    """Every term of the linearised law in a closed form: the normal stiffness 2 k_n, the pre-stress
    k_t − F/r sideways, the loaded spring's f_t/2δ (its stiffness grows with the overlap) and the
    spring's turning with the normal (f_t/r), which make K non-symmetric; rotations: the
    tangential springs' a k_t couplings cancel for opposite contacts, the rolling stiffness a² k_t adds."""
    s = 2e-8
    net = _chain(s)
    K = stiffness_matrix(net).toarray()
    R, delta = 0.5e-3, 4e-7
    r = 2 * R - delta
    a = math.sqrt(0.5 * R * delta)  # contact radius, R* = R/2
    kn, kt, F = 1.5 * KN * a, KT * a, KN * delta * a  # 2 E* a, 8 G* a, Hertz force
    ft = -kt * s  # the loaded contact's tangential force on sphere 1, along y
    u1 = 6  # sphere 1's DOFs 6..11
    assert K[u1 + 0, u1 + 0] == pytest.approx(2 * kn, rel=1e-12)
    assert K[u1 + 1, u1 + 1] == pytest.approx(2 * (kt - F / r), rel=1e-12)
    assert K[u1 + 2, u1 + 2] == pytest.approx(2 * (kt - F / r), rel=1e-12)
    assert K[u1 + 1, u1 + 0] == pytest.approx(ft / (2 * delta), rel=1e-12)  # ∂(−F_y)/∂x: the overlap's k_t(δ)
    assert K[u1 + 0, u1 + 1] == pytest.approx(ft / r, rel=1e-12)  # ∂(−F_x)/∂y: the spring turns with n
    assert K[u1 + 0, 0 + 0] == pytest.approx(-2 * kn, rel=1e-12)
    assert K[u1 + 2, u1 + 4] == pytest.approx(0.0, abs=1e-9 * kt * R)  # +a k_t and −a k_t of the two contacts
    assert K[u1 + 4, u1 + 4] == pytest.approx(2 * R * R * kt, rel=1e-12)  # θ_y: rolling against both
    assert K[u1 + 4, 0 + 4] == pytest.approx(2 * R * R * kt, rel=1e-12)  # the neighbour turning the same way
    assert K[u1 + 3, u1 + 3] == pytest.approx(0.0, abs=1e-9 * kt * R * R)  # twist about the chain: free
    # unloaded springs: K symmetric, and the rigid translations are zero modes
    K0 = stiffness_matrix(_chain(0.0)).toarray()
    np.testing.assert_allclose(K0, K0.T, atol=1e-9 * kn)
    for e in np.eye(3):
        np.testing.assert_allclose(K @ np.tile(np.r_[e, 0, 0, 0], 2), 0.0, atol=1e-9 * kn)


def _three_spheres() -> ContactNetwork:
    """Three unequal spheres, each touching the other two (a triangle in the box), tangential springs loaded."""
    R = np.array([0.5e-3, 0.45e-3, 0.4e-3])
    d01, d02, d12 = R[0] + R[1] - 5e-7, R[0] + R[2] - 4e-7, R[1] + R[2] - 3e-7  # overlaps 500, 400, 300 nm
    x2 = (d02**2 - d12**2 + d01**2) / (2 * d01)
    tri = np.array([[0.0, 0.0, 0.0], [d01, 0.0, 0.0], [x2, math.sqrt(d02**2 - x2**2), 0.0]])
    c, s = math.cos(0.4), math.sin(0.4)  # the triangle turned out of the box's planes
    rot = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]) @ np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    x = tri @ rot.T + 1.5e-3
    i, j = np.array([1, 2, 2]), np.array([0, 0, 1])
    d = x[i] - x[j]
    n = d / np.linalg.norm(d, axis=1)[:, None]
    raw = np.array([[0.0, 1.5e-8, -4e-9], [3e-9, -2e-9, 1e-8], [-6e-9, 2e-9, 5e-9]])
    xi = raw - n * np.sum(raw * n, axis=1)[:, None]
    return ContactNetwork(R, _mass(R), x, (4e-3, 4e-3, 4e-3), i, j, d, xi, KN, KT, 0.3)


def test_three_sphere_cell_against_the_transcribed_engine_law():
    """The full 18 × 18 matrix of three loaded contacts against central differences of gran/hertz/history's
    own update (shear increment, projection, Hertz factors, torques) transcribed from its source."""
    net = _three_spheres()
    assert np.all(net.overlap > 0)
    K = stiffness_matrix(net).toarray()
    Kfd = _fd_stiffness(net)
    scale = np.abs(Kfd).max()
    assert np.max(np.abs(K - Kfd)) < 1e-6 * scale
    # the loaded springs' terms matter: without them the matrix would be symmetric, the engine's is not
    assert np.max(np.abs(Kfd - Kfd.T)) > 1e-3 * scale


def test_the_strain_coupling_is_the_affine_states_force():
    """b (the generalised force per unit strain) equals the transcribed law's forces after an affine step of
    every sphere (Δx = H x and the periodic image with the box) with the continuum's spin: the strain
    enters through the same law as the displacements."""
    net = _three_spheres()
    b = strain_coupling(net)
    h = 1e-9
    for v, (p, q) in enumerate(((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))):
        H = np.zeros((3, 3))
        H[p, q] = h
        spin = 0.5 * np.array([H[2, 1] - H[1, 2], H[0, 2] - H[2, 0], H[1, 0] - H[0, 1]])
        # the branch vectors change by H d: displace sphere i by H d relative to j; here with each contact's own
        # image, equivalent to moving the spheres by H x with the images following the box
        shifted = ContactNetwork(net.radii, net.masses, net.positions, net.box, net.i, net.j, net.branch + net.branch @ H.T,
                                 net.tangential, KN, KT, 0.3)
        # the springs take the affine relative tangential displacement: reproduce it with one step from the reference
        du = np.zeros((3, 3))
        f_step = []
        for sign in (1, -1):
            Hs = sign * H
            x_aff = net.positions @ Hs.T
            ok = np.allclose(net.branch @ Hs.T, x_aff[net.i] - x_aff[net.j])  # no contact crosses the period here
            assert ok
            f_step.append(_lammps_forces(net, x_aff, np.tile(sign * spin, (3, 1))))
        fd = (f_step[0] - f_step[1]).ravel() / (2 * h)
        assert shifted.n_contacts == 3 and du.shape == (3, 3)
        np.testing.assert_allclose(b[:, v], fd, atol=1e-6 * np.abs(fd).max() + 1e-12 * np.abs(b).max())


# ---------------------------------------------------------------------- the FCC lattice as a packing
def _fcc_spheres(stress, cells=(3, 3, 2)):
    """The prestressed Hertz FCC lattice (granwave's frame: square layers normal to z) as a periodic box of
    spheres: (lattice theory, positions (N, 3) [m], box (3,) [m])."""
    lat = anisotropic_fcc(stress, GLASS, 0.5e-3, RHO)
    A, B, C = lat.cell
    nx, ny, nz = cells
    pos = [((kx + 0.5 * (kz % 2)) * A, (ky + 0.5 * (kz % 2)) * B, kz * C)
           for kz in range(2 * nz) for kx in range(nx) for ky in range(ny)]
    return lat, np.array(pos) + 1e-5, np.array([nx * A, ny * B, 2 * nz * C])


def _fcc_network(stress, cells=(3, 3, 2), lever_arm="radius"):
    lat, pos, box = _fcc_spheres(stress, cells)
    n = len(pos)
    return lat, network_from_spheres(pos, np.full(n, lat.radius), np.full(n, lat.mass), box, KN, KT, 0.3, lever_arm)


@pytest.mark.parametrize("stress", [(2e5, 2e5, 2e5), (2e5, 2e5, 3e5), (1e5, 2e5, 1.6e5)])
def test_fcc_lattice_as_a_packing_gives_the_lattice_theorys_moduli(stress):
    """The FCC lattice written as spheres in a box: its virial is the stress it was built for, its
    virtual-displacement tensor the lattice theory's C, its relaxed moduli the static lattice theory's
    C_static (rotations relaxed by torque balance, translations affine), each to 1e-9 of the largest entry."""
    lat, net = _fcc_network(stress)
    assert net.n == 36 and net.n_contacts == 6 * 36 and np.all(net.contacts_per_sphere == 12)
    np.testing.assert_allclose(np.diag(net.virial()), stress, rtol=1e-9)
    m = network_moduli(net)
    C = voigt(lat.stiffness_tensor)
    assert np.max(np.abs(m.C_born - C)) < 1e-9 * np.abs(C).max()
    # the static theory by central differences at 1e-5 (its own round-off at 1e-7 is 1e-9: l0 − l' cancels)
    Cs = contacts_static_moduli(lat.branch_vectors, lat.k_n, lat.k_t, lat.forces, lat.radius, lat.volume, strain=1e-5)
    assert np.max(np.abs(m.C_relaxed - Cs)) < 1e-9 * np.abs(Cs).max()
    assert m.n_rattlers == 0 and m.residual < 1e-9


@pytest.mark.parametrize("stress", [(2e5, 2e5, 2e5), (2e5, 2e5, 3e5)])
def test_fcc_lattice_as_a_packing_gives_the_lattice_dispersion(stress):
    """The dynamical matrix of the FCC box (tangential force at the contact point, as the lattice theory puts
    it): at every wave vector the box holds along z, the plane wave's structure factor S_L and S_T is one
    frequency, the lattice theory's P and S branch (rotations, pre-stress) to 1e-9; the Lanczos route gives
    the same peak."""
    lat, net = _fcc_network(stress, (3, 3, 4), "contact")
    D, asym = dynamical_matrix(net)
    assert asym < 1e-12  # unloaded springs: K symmetric
    modes = dense_modes(D)
    L = net.box[2]
    for m in (1, 2, 3, 4):
        k = 2 * math.pi * m / L
        ev, vec = np.linalg.eigh(lat.dynamical_matrix(np.array([[0.0, 0.0, k]]))[0])
        for pol in (2, 0):
            S = structure_factor(D, net, k, 2, pol, modes=modes)
            assert S.weight.sum() == pytest.approx(1.0, abs=1e-12)
            # the lattice branch this polarisation excites (its eigenvector's overlap)
            branch = int(np.argmax(np.abs(vec[pol]) ** 2))
            w_lat = math.sqrt(ev[branch])
            on = np.abs(S.omega - w_lat) < 1e-9 * w_lat
            # the plane wave's energy at the branch is its share of the branch's eigenvectors (the S branch shares it
            # with the rotations it couples; degenerate branches together)
            same = np.abs(np.sqrt(np.abs(ev)) - w_lat) < 1e-9 * w_lat
            assert S.weight[on].sum() == pytest.approx(np.sum(np.abs(vec[pol, same]) ** 2), abs=1e-9)
            SL = structure_factor(D, net, k, 2, pol, steps=120)
            assert SL.weight[np.abs(SL.omega - w_lat) < 1e-9 * w_lat].sum() == pytest.approx(S.weight[on].sum(), abs=1e-9)


def test_network_refuses_what_is_not_a_contact_state():
    net = _three_spheres()
    with pytest.raises(InputError, match="does not overlap"):
        ContactNetwork(net.radii, net.masses, net.positions, net.box, net.i, net.j, net.branch * 2.0, net.tangential, KN, KT, 0.3)
    with pytest.raises(InputError, match="tangent plane"):
        ContactNetwork(net.radii, net.masses, net.positions, net.box, net.i, net.j, net.branch, net.branch * 1e-6, KN, KT, 0.3)
    with pytest.raises(InputError, match="lever_arm"):
        ContactNetwork(net.radii, net.masses, net.positions, net.box, net.i, net.j, net.branch, net.tangential, KN, KT, 0.3,
                       lever_arm="middle")
    with pytest.raises(InputError, match="shape"):
        ContactNetwork(net.radii, net.masses, net.positions, net.box, net.i[:2], net.j, net.branch, net.tangential, KN, KT, 0.3)


def test_rattlers_leave_the_relaxed_solve_only():
    """A sphere with one contact follows any strain: it is out of the relaxed solve (the matrix stays
    solvable) and its contact's affine stiffness stays in C_affine."""
    lat, net = _fcc_network((2e5, 2e5, 2e5))
    R = lat.radius
    # one more, smaller sphere touching a single lattice sphere from a gap: put it in the box's empty corner
    x0 = net.positions[0]
    extra = x0 + np.array([0.0, 0.0, -(R + 0.1e-3 - 1e-7)])
    pos = np.vstack([net.positions, extra])
    radii = np.r_[net.radii, 0.1e-3]
    net2 = network_from_spheres(pos, radii, np.r_[net.masses, _mass(0.1e-3)], net.box, KN, KT, 0.3)
    keep = load_bearing(net2)
    if net2.contacts_per_sphere[-1] != 1:
        pytest.skip("the extra sphere does not sit on one contact here")
    assert not keep[-1] and keep[:-1].all()
    m = network_moduli(net2)
    assert m.n_rattlers == 1 and m.residual < 1e-9
    assert not np.allclose(m.C_affine, network_moduli(net).C_affine)


def test_plane_waves_are_unit_vectors_and_lanczos_keeps_the_weight():
    lat, net = _fcc_network((2e5, 2e5, 3e5))
    p = plane_wave(net, np.array([0.0, 0.0, 2 * math.pi / net.box[2]]), np.array([0.0, 0.0, 1.0]))
    assert np.vdot(p, p).real == pytest.approx(1.0, abs=1e-14)
    D, _ = dynamical_matrix(net)
    meas = lanczos_measure(D, p.real, 40)
    assert meas.weight.sum() == pytest.approx(np.vdot(p.real, p.real).real, rel=1e-12)
    assert born_tensor(net).shape == (3, 3, 3, 3)


# ---------------------------------------------------------------------- against the engine
@pytest.fixture(scope="module")
def p50(tmp_path_factory):
    """A 50-bead packing (2 bar, μ 0.3) and its contact network, shared by the engine tests."""
    from granwave.measure.packing import prepare_packing
    from granwave.measure.sample import Packing
    from granwave.scenes.packing import PackingSpec

    d = tmp_path_factory.mktemp("p50")
    prepare_packing(PackingSpec(n=50, aspect=(1.0, 1.0, 1.0), seed=2), d / "pack", plot=False)
    return Packing.load(d / "pack")


@pytest.mark.lammps
def test_hessian_against_the_engines_own_forces(p50, tmp_path):
    """The stiffness matrix of a 50-bead packing against LAMMPS itself: every sphere moved and turned by a
    random increment as a velocity held for one step (``run 0`` would not advance the tangential springs),
    with the pair style's damping off; the central difference of the engine's forces and torques equals
    −K Δq to 1e-6 (measured 1.2e-7 at 1e-10 m, 5e-9 at 1e-11 m: the Hertz law's curvature), while the
    symmetric part of K alone is off by ~1e-2."""
    net = p50.network(out=tmp_path / "network")
    from granwave.measure.network import read_network

    net = read_network(tmp_path / "network", p50)
    lmp = str(Path(sys.executable).parent / "lmp")
    rng = np.random.default_rng(7)
    du = rng.normal(size=(net.n, 3)) * 1e-10
    dth = rng.normal(size=(net.n, 3)) * 1e-10 / net.radii[:, None]
    dt = 1e-9
    mu = p50.spec.friction
    frames = {}
    for sign, tag in ((1.0, "p"), (-1.0, "m")):
        d = tmp_path / tag
        d.mkdir()
        (d / "packing.restart").write_bytes(p50.restart.read_bytes())
        lines = ["read_restart packing.restart", f"pair_style gran/hertz/history {KN!r} {KT!r} 0.0 0.0 {mu!r} 1", "pair_coeff * *",
                 "comm_modify vel yes", "neighbor 1e-4 bin", f"timestep {dt!r}", "velocity all set 0.0 0.0 0.0 units box",
                 "set group all omega 0.0 0.0 0.0", "run 0 post no"]
        for k, aid in enumerate(net.ids):
            v, o = (sign * du[k] / dt).tolist(), (sign * dth[k] / dt).tolist()
            lines.append(f"set atom {aid} vx {v[0]!r} vy {v[1]!r} vz {v[2]!r} omega {o[0]!r} {o[1]!r} {o[2]!r}")
        lines += ["fix move all nve/noforce", "dump f all custom 1 forces.dump id fx fy fz tqx tqy tqz",
                  "dump_modify f format float %.17g sort id", "run 1 post no"]
        (d / "fd.in").write_text("\n".join(lines) + "\n")
        subprocess.run([lmp, "-in", "fd.in", "-log", "log.lammps", "-screen", "none"], cwd=d, check=True)
        last = (d / "forces.dump").read_text().split("ITEM: TIMESTEP")[-1].splitlines()
        at = next(k for k, ln in enumerate(last) if ln.startswith("ITEM: ATOMS"))
        a = np.loadtxt(last[at + 1:])
        frames[tag] = a[np.argsort(a[:, 0]), 1:]
    dF = 0.5 * (frames["p"] - frames["m"])
    K = stiffness_matrix(net)
    q = np.column_stack([du, dth]).ravel()
    pred = -(K @ q).reshape(net.n, 6)
    for part in (slice(0, 3), slice(3, 6)):
        assert np.max(np.abs(dF[:, part] - pred[:, part])) < 1e-6 * np.max(np.abs(dF[:, part]))
    sym = -((0.5 * (K + K.T)) @ q).reshape(net.n, 6)
    assert np.max(np.abs(dF[:, :3] - sym[:, :3])) > 1e-3 * np.max(np.abs(dF[:, :3]))


@pytest.mark.lammps
def test_fcc_lattice_written_as_a_data_file_through_the_engine(tmp_path):
    """The prestressed FCC box written as a LAMMPS data file, read by the engine with gran/hertz/history and
    dumped by the contact-state deck: the network read back from the engine's dumps (its normal forces
    and pressure checked against the law on reading) gives the lattice theory's C and C_static to 1e-9."""
    from granwave.measure.contact_state import read_contact_state
    from granwave.scenes.contact_state import CONTACTS_FILE, PRESSURE_FILE, SPHERES_FILE, ContactStateSpec

    stress = (2e5, 2e5, 3e5)
    lat, pos, box = _fcc_spheres(stress)
    n = len(pos)
    box = box.tolist()
    data = [f"fcc lattice {stress} Pa", "", f"{n} atoms", "1 atom types", f"0 {box[0]!r} xlo xhi", f"0 {box[1]!r} ylo yhi",
            f"0 {box[2]!r} zlo zhi", "", "Atoms # sphere", ""]
    data += [f"{k + 1} 1 {2 * float(lat.radius)!r} {RHO!r} {x!r} {y!r} {z!r}" for k, (x, y, z) in enumerate(pos.tolist())]
    (tmp_path / "fcc.data").write_text("\n".join(data) + "\n")
    (tmp_path / "make.in").write_text("\n".join([
        "units si", "atom_style sphere", "atom_modify map array", "boundary p p p", "read_data fcc.data",
        f"pair_style gran/hertz/history {KN!r} {KT!r} 0.0 0.0 0.3 1", "pair_coeff * *", "comm_modify vel yes",
        "run 0 post no", "write_restart packing.restart"]) + "\n")
    lmp = str(Path(sys.executable).parent / "lmp")
    subprocess.run([lmp, "-in", "make.in", "-log", "make.log", "-screen", "none"], cwd=tmp_path, check=True)
    (tmp_path / "cs.in").write_text(ContactStateSpec().deck().text)
    subprocess.run([lmp, "-in", "cs.in", "-log", "cs.log", "-screen", "none"], cwd=tmp_path, check=True)
    net = read_contact_state(tmp_path / CONTACTS_FILE, tmp_path / SPHERES_FILE, tmp_path / PRESSURE_FILE, KN, KT, 0.3)
    assert net.n_contacts == 6 * n
    m = network_moduli(net)
    C = voigt(lat.stiffness_tensor)
    assert np.max(np.abs(m.C_born - C)) < 1e-9 * np.abs(C).max()
    Cs = contacts_static_moduli(lat.branch_vectors, lat.k_n, lat.k_t, lat.forces, lat.radius, lat.volume, strain=1e-5)
    assert np.max(np.abs(m.C_relaxed - Cs)) < 1e-9 * np.abs(Cs).max()


# ---------------------------------------------------------------------- the wave's modes against known answers
def test_mode_table_of_a_synthetic_column_is_its_known_modes():
    """The wave's per-mode table (wave.json ``modes``) on a column whose slab field is a known sum of damped
    standing waves about the bin: every row's k, ω, f = ω/2π, c = ω/k and decay are the modes' own (a
    mode reported a factor of two off, in ω or in f, fails here)."""
    from granwave.measure.wave_analysis import _mode_rows

    lz, nb, zc = 0.03, 60, 0.011
    z = (np.arange(nb) + 0.5) * lz / nb
    t = np.arange(4000) * 5e-8
    k = 2 * math.pi * np.arange(1, 9) / lz
    omega = 560.0 * k * (1 - 0.02 * (k / k[-1]) ** 2)
    decay = 2e3 * (1 + np.arange(8))
    amp = 1e-7 / (1 + np.arange(8))
    field = sum(a * np.exp(-g * t)[:, None] * np.cos(w * t)[:, None] * np.cos(kk * (z - zc))[None, :]
                for a, g, w, kk in zip(amp, decay, omega, k))
    rows, fit = _mode_rows(field, t, z, zc, lz, 560.0, k[4], 0.0)
    assert [r["m"] for r in rows] == list(range(1, 9))
    for r, kk, w, g in zip(rows, k, omega, decay):
        assert r["k"] == pytest.approx(kk, rel=1e-12)
        assert r["omega"] == pytest.approx(w, rel=1e-6)
        assert r["f"] == pytest.approx(w / (2 * math.pi), rel=1e-6)
        assert r["c"] == pytest.approx(w / kk, rel=1e-6)
        assert r["decay"] == pytest.approx(g, rel=1e-4)
    assert fit.v == pytest.approx(560.0, rel=2e-3)


@pytest.fixture(scope="module")
def p150(tmp_path_factory):
    """A 150-bead column (2.5 x 2.5 x 15 mm, 2 bar, μ 0.3) with its P wave: the shortest packing the wave takes."""
    from granwave.measure.packing import prepare_packing
    from granwave.measure.sample import Packing
    from granwave.scenes.packing import PackingSpec

    d = tmp_path_factory.mktemp("p150")
    prepare_packing(PackingSpec(n=150, aspect=(1.0, 1.0, 6.0), seed=3), d / "pack", plot=False)
    pk = Packing.load(d / "pack")
    pk.wave(plot=False)  # the column is too short for the FFT's long-wave fits: said (logged), not failed
    return pk


@pytest.mark.lammps
def test_wave_modes_against_the_networks_response_to_the_same_kick(p150, capsys):
    """The DEM wave's per-mode table against the network's exact linear response to the same kick (the bin's
    spheres, the wave's time step and stride, its slabs, the same per-mode fit): every fitted mode's ω within
    1e-2 and those of the long-wave fit within 1e-3 (measured on this packing: 2e-5 to 1.9e-3, 1.5e-4 for
    the fitted ones; what remains is the packing's residual motion, which the wave's reference run carries
    and the network at rest does not). The network's moduli and the spectra come from one command."""
    from granwave.cli import main

    assert main(["probe", str(p150.path), "--method", "network", "--spectra"]) == 0
    out = capsys.readouterr().out
    assert "v_P = " in out and "vibrations of the network" in out and "wave_1e-06 (P)" in out
    import json

    sp = json.loads((p150.path / "network" / "spectra.json").read_text())
    rows = sp["waves"]["wave_1e-06"]["rows"]
    assert len(rows) >= 6
    for r in rows:
        assert abs(r["rel"]) < 1e-2, r
        if r["used"]:
            assert abs(r["rel"]) < 1e-3, r
    # the plane-wave peaks of S_L(k, ω) at the same k: within the peak width of the wave's modes
    for r, peak in zip(rows[:2], sp["peaks"]["L z"][:2]):
        assert peak["k"] == pytest.approx(r["k"], rel=1e-12)
        assert abs(peak["omega"] / r["omega_wave"] - 1) < 0.03
    for name in ("dos.png", "sk_omega_L.png", "sk_omega_T.png"):
        assert (p150.path / "network" / name).stat().st_size > 10_000


@pytest.mark.lammps
def test_network_probe_beside_the_dem_probe(p150, capsys):
    """``probe --method network`` on a packing with a DEM probe prints both; the relaxed C33 and C55 agree
    (measured on this packing: +1.2e-5 and +1.1e-4; both columns within 5e-5 of the largest entry), the
    Python API returns the DEM probe's type, and ``show`` reads the directory back the same way."""
    import json

    from granwave import ProbeResult, load
    from granwave.cli import main

    dem = p150.probe(columns=("z", "xz"))
    net = p150.network()
    assert isinstance(net, ProbeResult) and net.method == "network" and dem.method == "dem"
    assert set(net.speeds) == set(dem.speeds) and net.speeds["probe"].how.startswith("contact network")
    D = dem.C_voigt
    big = np.nanmax(np.abs(D))
    assert np.nanmax(np.abs(net.C_voigt - D)) < 1e-3 * big
    assert net.C_voigt[2, 2] == pytest.approx(D[2, 2], rel=1e-3) and net.C_voigt[4, 4] == pytest.approx(D[4, 4], rel=1e-3)
    assert np.all(np.diag(net.C_affine) > np.diag(net.C_voigt))
    again = load(net.path)
    assert again.method == "network" and np.array_equal(again.C_voigt, net.C_voigt)
    assert main(["probe", str(p150.path), "--method", "network"]) == 0
    out = capsys.readouterr().out
    assert "beside it: the DEM strain probe" in out and "against the DEM probe (the 2 columns it strained)" in out
    assert main(["show", str(net.path), "--json"]) == 0
    js = json.loads(capsys.readouterr().out)
    assert js["method"] == "network" and js["dem_probe"]["C_voigt"][2][2] == pytest.approx(D[2, 2])
    assert js["network"]["n"] == 150 and js["headline"]["P"]["method"] == "network"
    assert main(["probe", str(p150.path), "--method", "network", "--strain", "1e-7"]) == 2
    assert "strains nothing" in capsys.readouterr().err
    assert main(["probe", str(p150.path), "--method", "fem"]) == 2
    assert main(["probe", str(p150.path), "--spectra"]) == 2


def _write_state(net: ContactNetwork, d: Path, pressure=None) -> None:
    """The contact-state files of ``net`` as the engine writes them (dump local, dump custom, the pressure line)."""
    from granwave.scenes.contact_state import CONTACT_COLUMNS, CONTACTS_FILE, PRESSURE_FILE, SPHERE_COLUMNS, SPHERES_FILE

    box = "\n".join(f"0 {L!r}" for L in net.box.tolist())
    F = net.normal_force
    rows = [f"{net.ids[i]} {net.ids[j]} {d_[0]!r} {d_[1]!r} {d_[2]!r} {f!r} {t[0]!r} {t[1]!r} {t[2]!r}"
            for i, j, d_, f, t in zip(net.i, net.j, net.branch.tolist(), F.tolist(), net.tangential_force.tolist())]
    (d / CONTACTS_FILE).write_text(f"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n{len(rows)}\nITEM: BOX BOUNDS pp pp pp\n{box}\n"
                                   f"ITEM: ENTRIES {' '.join(CONTACT_COLUMNS)}\n" + "\n".join(rows) + "\n")
    atoms = [f"{a} 1 {r!r} {m!r} {x[0]!r} {x[1]!r} {x[2]!r}" for a, r, m, x in
             zip(net.ids.tolist(), net.radii.tolist(), net.masses.tolist(), net.positions.tolist())]
    (d / SPHERES_FILE).write_text(f"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{net.n}\nITEM: BOX BOUNDS pp pp pp\n{box}\n"
                                  f"ITEM: ATOMS {' '.join(SPHERE_COLUMNS)}\n" + "\n".join(atoms) + "\n")
    pv = net.virial() if pressure is None else pressure
    (d / PRESSURE_FILE).write_text("pressure " + " ".join(repr(float(x)) for x in
                                                          (pv[0, 0], pv[1, 1], pv[2, 2], pv[0, 1], pv[0, 2], pv[1, 2])) + "\n")


def test_an_edited_contact_state_is_refused(tmp_path):
    """The reader ties the dumps to the law and to the engine's pressure: one normal force edited by 1e-6, a
    pressure that is not the dumps', a contact naming a sphere the sphere dump lacks, and a law with other
    coefficients are each a ReadError naming what differs; the files as written read back exactly."""
    from granwave.errors import ReadError
    from granwave.measure.contact_state import read_contact_state
    from granwave.scenes.contact_state import CONTACTS_FILE, PRESSURE_FILE, SPHERES_FILE

    net = _three_spheres()
    files = (tmp_path / CONTACTS_FILE, tmp_path / SPHERES_FILE, tmp_path / PRESSURE_FILE)
    _write_state(net, tmp_path)
    back = read_contact_state(*files, KN, KT, 0.3)
    np.testing.assert_allclose(stiffness_matrix(back).toarray(), stiffness_matrix(net).toarray(), rtol=1e-12,
                               atol=1e-12 * abs(stiffness_matrix(net)).max())
    with pytest.raises(ReadError, match="Hertz law"):
        read_contact_state(*files, KN * 1.01, KT, 0.3)
    text = files[0].read_text().splitlines()
    parts = text[9].split()
    parts[5] = repr(float(parts[5]) * (1 + 1e-6))
    files[0].write_text("\n".join(text[:9] + [" ".join(parts)] + text[10:]) + "\n")
    with pytest.raises(ReadError, match="normal force of contact"):
        read_contact_state(*files, KN, KT, 0.3)
    _write_state(net, tmp_path, pressure=net.virial() * 1.001)
    with pytest.raises(ReadError, match="pair virial"):
        read_contact_state(*files, KN, KT, 0.3)
    _write_state(net, tmp_path)
    files[1].write_text("\n".join(files[1].read_text().splitlines()[:-1]) + "\n")
    with pytest.raises(ReadError, match="does not hold"):
        read_contact_state(*files, KN, KT, 0.3)


def test_chebyshev_routes_against_the_dense_eigenmodes():
    """The large-packing routes are exact where they claim to be: on a disordered 72-sphere box (the FCC cell
    with every sphere's position jittered by 200 nm, a fifth of its contacts open), C(t) of a plane wave from Chebyshev moments, the
    response to a kick (continuous, and the velocity-Verlet map stepped by hand) against the full
    eigen-decomposition, to 1e-9; the kernel-polynomial g(ω) against the eigenfrequencies' histogram
    (cumulative, to 3e-2: its kernel's resolution)."""
    from granwave.theory.network_modes import (_masses, autocorrelation, chebyshev_spectrum, density_of_states,
                                               kick_response, structure_factor)

    lat, pos, box = _fcc_spheres((2e5, 2e5, 2e5), (3, 3, 4))
    rng = np.random.default_rng(3)
    R = np.full(len(pos), lat.radius)
    net = network_from_spheres(pos + 2e-7 * rng.normal(size=pos.shape), R, _mass(R), box, KN, KT, 0.3)
    assert 0.6 * 6 * net.n < net.n_contacts < 6 * net.n  # a fifth of the contacts opened: a disordered network
    D, _ = dynamical_matrix(net)
    modes = dense_modes(D)
    assert modes[0].min() > -1e-12 * modes[0].max()  # stable (a jittered radius would leave unstable modes)
    k = 2 * math.pi / net.box[2]
    t = np.linspace(0.0, 8 * 2 * math.pi / (560.0 * k), 400)
    exact = autocorrelation(structure_factor(D, net, k, 2, 2, modes=modes), t)
    p = plane_wave(net, np.array([0.0, 0.0, k]), np.array([0.0, 0.0, 1.0]))
    from granwave.theory.network_modes import _spectrum_bounds, cosine_coefficients

    bounds = _spectrum_bounds(D)
    cheb = chebyshev_spectrum(D, p[:, None], cosine_coefficients(t[-1:], *bounds).shape[1], bounds)
    np.testing.assert_allclose(cheb.autocorrelation(t)[0], exact, atol=1e-9)
    # a kick of the spheres in one slab, observed as every sphere's v_z
    v0 = np.zeros((net.n, 3))
    v0[net.positions[:, 2] < 0.25 * net.box[2], 2] = 1e-6
    obs = np.zeros((net.n, 3 * net.n))
    obs[np.arange(net.n), 3 * np.arange(net.n) + 2] = 1.0
    lam, vec = modes
    m6 = _masses(net)
    s0 = np.zeros((net.n, 6))
    s0[:, :3] = v0
    s0 = s0.ravel() * np.sqrt(m6)
    root = np.sqrt(np.clip(lam, 0.0, None))
    ref = np.array([(vec @ (np.cos(root * tt) * (vec.T @ s0))).reshape(net.n, 6)[:, 2] / np.sqrt(net.masses) for tt in t[::40]])
    got = kick_response(D, net, v0, t[::40], obs)
    np.testing.assert_allclose(got, ref, atol=1e-9 * 1e-6)
    dt = 2e-8
    steps = 300
    x, v = np.zeros(6 * net.n), s0.copy()
    a = -(D @ x)
    verlet = [v[2::6][:] / np.sqrt(net.masses)]
    for _ in range(steps):
        v_half = v + 0.5 * dt * a
        x = x + dt * v_half
        a = -(D @ x)
        v = v_half + 0.5 * dt * a
        verlet.append(v[2::6] / np.sqrt(net.masses))
    got = kick_response(D, net, v0, np.arange(steps + 1) * dt, obs, timestep=dt)
    np.testing.assert_allclose(got, np.array(verlet), atol=1e-9 * 1e-6)
    dense = density_of_states(D, modes=modes)
    kpm = density_of_states(D, moments=300, vectors=24)
    for f in (0.25, 0.5, 0.75):
        w = f * dense.omega_max
        cd = np.sum(dense.g[dense.omega <= w]) * (dense.omega[1] - dense.omega[0])
        ck = np.sum(kpm.g[kpm.omega <= w]) * (kpm.omega[1] - kpm.omega[0])
        assert ck == pytest.approx(cd, abs=3e-2)
    assert kpm.omega_max == pytest.approx(dense.omega_max, rel=1e-6)


def test_verlet_map_series_on_a_long_record_is_the_chebyshev_polynomial():
    """The engine's velocity-Verlet map advances a mode of eigenvalue λ by v_n = T_n(1 − λΔt²/2) v_0 exactly
    (T_n the Chebyshev polynomial), so the series of cos(nθ(λ)) on the spectrum must give T_n at any λ: on
    a record as long as a 2000-bead S wave's (8532 steps, ω_max Δt = 0.19), to 1e-11, with its tail
    below 1e-12 (the form cos θ = 1 − λΔt²/2 inverted by arccos stalled at a 3e-12 floor there)."""
    from numpy.polynomial import chebyshev as C

    from granwave.theory.network_modes import cosine_coefficients

    dt, w_max = 4.62e-8, 4.05e6
    lo, hi = -1e-6 * w_max**2, 1.001 * w_max**2
    steps = np.arange(0, 8533, 5)
    c = cosine_coefficients(steps * dt, lo, hi, tol=1e-12, timestep=dt)
    assert np.max(np.abs(c[:, -16:])) <= 1e-12
    lam = np.array([0.0, 1e-8, 1e-4, 0.03, 0.5, 0.97]) * w_max**2
    a, b = 0.5 * (hi - lo), 0.5 * (hi + lo)
    series = C.chebval((lam - b) / a, c.T)  # (nt, nλ)
    for n_idx in (1, 300, len(steps) - 1):
        exact = C.chebval(1.0 - 0.5 * lam * dt**2, np.eye(steps[n_idx] + 1)[steps[n_idx]])
        np.testing.assert_allclose(series[n_idx], exact, atol=1e-11)


def test_the_relaxed_solve_refines_until_its_residual_meets_tol():
    """A stiffness whose softest mode is 2e-11 of its stiffest: the solve's shift (1e-12 of the largest
    diagonal entry) leaves a factor 0.05 per refinement step, so two steps leave a residual of 2e-3 and
    the solve must go on to its tolerance; the answer is K⁻¹ b, known exactly for a diagonal K."""
    import scipy.sparse as sp

    from granwave.theory.network import solve_relaxed

    lam = np.geomspace(2e-11, 1.0, 60)
    K = sp.diags(lam).tocsr()
    b = np.ones((60, 2))
    b[:, 1] = np.linspace(-1.0, 2.0, 60)
    q, res = solve_relaxed(K, b)
    assert res <= 1e-8
    np.testing.assert_allclose(K @ q, b, rtol=0, atol=1e-8 * np.max(np.linalg.norm(b, axis=0)))
    np.testing.assert_allclose(q[:, 0], 1.0 / lam, rtol=1e-7)
