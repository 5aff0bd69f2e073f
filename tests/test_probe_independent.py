"""Independent cross-check of the strain probe on a Hertz–Mindlin FCC crystal.

The crystal and the probe are hand-written LAMMPS commands (no granwave deck
builder): glass spheres r = 0.45 mm, ρ = 2500 kg/m³, E = 59 GPa, ν = 0.2,
μ = 0.3, fully periodic, 4 × 4 × 4 repeat cells of granwave's fcc
orientation (l, l, √2 l; basis (0,0,0), (½,½,½)) at the spacing confined to
2 bar. granwave supplies only that spacing and the exact reference,
:func:`granwave.theory.static.static_moduli`.

The probe here is *boundary-driven and quasi-static*, physically different
from granwave's affine-velocity ramp: the crystal starts at rest, is
integrated normally (nve/sphere with translational and rotational viscous
damping) while ``fix deform ... erate R remap v`` moves the box slowly (z
length for C33, yz tilt for C44); no velocity profile is imposed, the strain
enters through the periodic images at the z boundary and propagates inward,
so every spring is loaded by the particles' real relative motion. Then the
deform is removed and the crystal relaxes at the final box; C33 = (P_zz(+) −
P_zz(−)) / 2ε, C44 = −(P_yz(+) − P_yz(−)) / 2γ (LAMMPS pressure tensor,
compressive positive; tension-positive moduli).

Also checked: granwave's own probe (LatticeProbe, affine velocity field with
forces held) agrees with this one, and the old ``change_box ... remap`` probe
returns the frictionless C33, far outside the tolerance.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from granwave import HertzMindlin, Lattice, confine
from granwave.theory.static import static_moduli

pytestmark = pytest.mark.lammps

LMP = Path(sys.executable).parent / "lmp"

RADIUS, DENSITY, YOUNG, POISSON, FRICTION, PRESSURE = 4.5e-4, 2500.0, 59e9, 0.2, 0.3, 2e5
CELLS = 4
STRAIN = 1e-6
RAMP_CROSSINGS = 20  # ramp length in sound-crossing times of the box along z (slowest wave of the case)

# Tolerance, measured (LAMMPS 22 Jul 2025 wheel, these decks, ε = γ = 1e-6), relative to static_moduli:
#   boundary-driven C33 -3.878e-7, C44 -1.242e-7, the same to 4 digits for ramps of 5, 10, 20 and 40
#   crossing times (halving the rate 20 -> 40 moves C33 by <= 3e-11, C44 by <= 3e-12); 1000 further
#   relaxation steps move nothing (E_kin ~ 1e-40 J). The deviation is the O(ε²) curvature of the Hertz law, which
#   the linearised static_moduli leaves out: it scales as ε² (C33: -3.5e-9 at ε = 1e-7, -3.9e-5 at 1e-5;
#   the overlap is only 2.3e-4 l, so ε = 1e-6 changes it by 0.4 %). granwave's LatticeProbe agrees with
#   this probe to 1.0e-10 (C33) and 2.9e-11 (C44). The remap probe returns the frictionless C33 (and C44)
#   to 2e-7, 47 % below the frictional value.
# TOL = 5e-6: 13 times the largest measured deviation, 1e5 times below the remap probe's error.
TOL = 5e-6

LINE = re.compile(r"^RESULT (\S+) (\S+) step (\d+) kin (\S+) lz (\S+) yz (\S+) p (\S+) (\S+) (\S+) (\S+) (\S+) (\S+)$")


def _contact_coefficients() -> tuple[float, float]:
    """gran/hertz/history Kn = 4/3 E*, Kt = 8 G* (E* = E / 2(1 − ν²), G* = G / 2(2 − ν))."""
    e_star = YOUNG / (2.0 * (1.0 - POISSON**2))
    g_star = YOUNG / (2.0 * (1.0 + POISSON)) / (2.0 * (2.0 - POISSON))
    return 4.0 / 3.0 * e_star, 8.0 * g_star


def _crystal() -> dict:
    """The confined crystal, its reference moduli and the run parameters."""
    lat, state = confine(Lattice("fcc", radius=RADIUS, density=DENSITY), HertzMindlin(YOUNG, POISSON),
                         pressure=PRESSURE)
    C = static_moduli(lat, state)
    C_frictionless = static_moduli(lat, replace(state, k_t=0.0))
    m = lat.mass
    t_c = math.pi * math.sqrt(m / state.k_n)
    dt = t_c / 50.0
    l = lat.spacing
    lz = CELLS * math.sqrt(2.0) * l
    rho_bulk = 2.0 * m / (math.sqrt(2.0) * l**3)  # two spheres per (l, l, √2 l) cell
    # damping: the slowest mode of the box along z (wavelength lz) about critically damped,
    # rotations on the same time scale (I / γ_rot = m / γ)
    omega_min = 2.0 * math.pi * math.sqrt(C[3, 3] / rho_bulk) / lz
    gamma = 2.0 * m * omega_min
    return dict(lat=lat, state=state, C=C, C0=C_frictionless, l=l, m=m, dt=dt, lz=lz, rho=rho_bulk,
                gamma=gamma, gamma_rot=gamma * 0.4 * RADIUS**2)


@pytest.fixture(scope="module")
def crystal():
    return _crystal()


def _crossing_steps(cr: dict, modulus: float) -> float:
    return cr["lz"] / math.sqrt(modulus / cr["rho"]) / cr["dt"]


def _deck(cr: dict, case: str, method: str, ramp_steps: int, relax_steps: int = 2000) -> str:
    """The hand-written deck of one case: ``z+``/``z-`` (compressive +) or ``yz+``/``yz-`` (tilt +γ lz);
    ``method`` "ramp" (boundary-driven, quasi-static) or "remap" (change_box ... remap: the old probe)."""
    kn, kt = _contact_coefficients()
    comp, sign = case[:-1], (1.0 if case[-1] == "+" else -1.0)
    duration = ramp_steps * cr["dt"]
    fields = ("step $(step) kin $(v_kin:%.6g) lz $(lz:%.17g) yz $(yz:%.17g) p $(c_pv[1]:%.17g) $(c_pv[2]:%.17g) "
              "$(c_pv[3]:%.17g) $(c_pv[4]:%.17g) $(c_pv[5]:%.17g) $(c_pv[6]:%.17g)")
    if method == "ramp":
        rate = (-sign if comp == "z" else sign) * STRAIN / duration
        load = f"""\
# boundary-driven ramp: only the box moves (remap v: periodic images carry the box velocity)
fix load all deform 1 {comp} erate {rate!r} remap v
run {ramp_steps}
unfix load
"""
    elif comp == "z":
        load = f"change_box all z scale {1.0 - sign * STRAIN!r} remap units box\n"
    else:
        load = f"change_box all yz final {sign * STRAIN * cr['lz']!r} remap units box\n"
    return f"""\
# hand-written FCC crystal, Hertz-Mindlin, case {case}, method {method}
units si
dimension 3
boundary p p p
atom_style sphere
atom_modify map array
lattice custom {cr["l"]!r} a1 1 0 0 a2 0 1 0 a3 0 0 {math.sqrt(2.0)!r} basis 0 0 0 basis 0.5 0.5 0.5 origin 0.25 0.25 0.25
region box block 0 {CELLS} 0 {CELLS} 0 {CELLS}
create_box 1 box
create_atoms 1 box
set type 1 diameter {2.0 * RADIUS!r}
set type 1 mass {cr["m"]!r}
pair_style gran/hertz/history {kn!r} {kt!r} 0.0 0.0 {FRICTION!r} 0
pair_coeff * *
comm_modify vel yes
neighbor {0.2 * RADIUS!r} bin
timestep {cr["dt"]!r}
{"change_box all triclinic" if comp == "yz" else ""}

compute pv all pressure NULL virial
compute ket all ke
compute erot all erotate/sphere
variable kin equal "c_ket + c_erot"
thermo_style custom step v_kin c_pv[3] c_pv[6] lz yz
thermo_modify norm no
thermo 500
run 0 post no
print "RESULT {case} start {fields}" file result.txt screen no
velocity all set 0.0 0.0 0.0 units box
set group all omega 0.0 0.0 0.0
fix integrate all nve/sphere
fix damp all viscous {cr["gamma"]!r}
fix damp_rot all viscous/sphere {cr["gamma_rot"]!r}
{load}
# relax at the final box
run {relax_steps}
print "RESULT {case} relaxed {fields}" append result.txt screen no
run 1000
print "RESULT {case} check {fields}" append result.txt screen no
"""


def _run(work: Path, decks: dict[str, str]) -> dict[str, dict]:
    """Run ``{name: deck}`` two at a time (one process each); ``{name: {stage: {...}}}``."""

    def one(item):
        name, text = item
        d = work / name
        d.mkdir(parents=True, exist_ok=True)
        (d / "deck.in").write_text(text)
        p = subprocess.run([str(LMP), "-in", "deck.in", "-log", "log.lammps", "-screen", "none"], cwd=d,
                           capture_output=True, text=True)
        assert p.returncode == 0, f"LAMMPS failed in {d}:\n{p.stderr[-2000:]}\n{(d / 'log.lammps').read_text()[-2000:]}"
        out = {}
        for line in (d / "result.txt").read_text().splitlines():
            m = LINE.match(line.strip())
            if m:
                g = m.groups()
                out[g[1]] = {"step": int(g[2]), "kin": float(g[3]), "lz": float(g[4]), "yz": float(g[5]),
                             "p": np.array([float(x) for x in g[6:]])}
        return name, out

    with ThreadPoolExecutor(max_workers=2) as pool:
        return dict(pool.map(one, decks.items()))


def _moduli(res: dict[str, dict], prefix: str = "") -> dict[str, float]:
    """C33 and C44 [Pa] from the relaxed stresses, with the strain actually applied (box lengths)."""
    out = {}
    if f"{prefix}z+" in res:
        p, m = res[f"{prefix}z+"], res[f"{prefix}z-"]
        lz0 = p["start"]["lz"]
        e_p, e_m = 1.0 - p["relaxed"]["lz"] / lz0, 1.0 - m["relaxed"]["lz"] / lz0  # compressive +
        out["C33"] = (p["relaxed"]["p"][2] - m["relaxed"]["p"][2]) / (e_p - e_m)
        out["C33_check"] = (p["check"]["p"][2] - m["check"]["p"][2]) / (e_p - e_m)
    if f"{prefix}yz+" in res:
        p, m = res[f"{prefix}yz+"], res[f"{prefix}yz-"]
        g_p, g_m = p["relaxed"]["yz"] / p["relaxed"]["lz"], m["relaxed"]["yz"] / m["relaxed"]["lz"]
        out["C44"] = -(p["relaxed"]["p"][5] - m["relaxed"]["p"][5]) / (g_p - g_m)
        out["C44_check"] = -(p["check"]["p"][5] - m["check"]["p"][5]) / (g_p - g_m)
    return out


@pytest.fixture(scope="module")
def boundary_driven(crystal, tmp_path_factory):
    """C33 and C44 of the boundary-driven probe at RAMP_CROSSINGS and at twice that (half the rate)."""
    C = crystal["C"]
    ramp = {"z": math.ceil(RAMP_CROSSINGS * _crossing_steps(crystal, C[2, 2])),
            "yz": math.ceil(RAMP_CROSSINGS * _crossing_steps(crystal, C[3, 3]))}
    decks = {}
    for k in (1, 2):
        for case in ("z+", "z-", "yz+", "yz-"):
            decks[f"r{k}_{case}"] = _deck(crystal, case, "ramp", k * ramp[case[:-1]])
    res = _run(tmp_path_factory.mktemp("boundary"), decks)
    return {k: _moduli(res, f"r{k}_") for k in (1, 2)}, res


def test_boundary_driven_probe_matches_static_moduli(crystal, boundary_driven):
    C = crystal["C"]
    mod, res = boundary_driven
    for k in (1, 2):
        assert mod[k]["C33"] == pytest.approx(C[2, 2], rel=TOL)
        assert mod[k]["C44"] == pytest.approx(C[3, 3], rel=TOL)
        # relaxed: 1000 further steps do not move the result
        assert mod[k]["C33_check"] == pytest.approx(mod[k]["C33"], rel=TOL / 10)
        assert mod[k]["C44_check"] == pytest.approx(mod[k]["C44"], rel=TOL / 10)
    # quasi-static: halving the rate does not move the result
    assert mod[2]["C33"] == pytest.approx(mod[1]["C33"], rel=TOL / 10)
    assert mod[2]["C44"] == pytest.approx(mod[1]["C44"], rel=TOL / 10)
    # the strain reached the whole sample (not the seam only): the tangential springs carry load, C33 is
    # the frictional value, well away from the frictionless one
    assert abs(mod[1]["C33"] - crystal["C0"][2, 2]) > 100 * TOL * C[2, 2]


def test_granwave_probe_matches_boundary_driven(crystal, boundary_driven, tmp_path):
    from granwave.contact import HertzMindlin as GwHertzMindlin
    from granwave.lammps.runners import LibraryRunner
    from granwave.scenes.lattice import LatticeSystem
    from granwave.scenes.lattice_probe import LatticeProbe
    from granwave.measure.probe import run_cases

    system = LatticeSystem("fcc", radius=RADIUS, density=DENSITY, contact=GwHertzMindlin(YOUNG, POISSON),
                           friction=FRICTION)  # 2e5 Pa default
    probe = LatticeProbe(system)
    assert probe.cells == CELLS and probe.system.geometry.spacing == pytest.approx(crystal["l"], rel=1e-12)
    cases = ["z+", "z-", "yz+", "yz-"]
    # LibraryRunner changes the process-wide working directory (os.chdir); concurrent in-process runs once wrote
    # into each other's directories (found here). Library runs are now serialised by a lock, so the default
    # workers is safe; tests/test_runs.py::test_library_runs_in_threads_do_not_mix holds that regression.
    rows, _, _ = run_cases({c: probe.deck(c) for c in cases}, tmp_path / "gw", LibraryRunner(progress=False))
    P = {c: np.array(r["relaxed"]["p"]) for c, r in rows.items()}
    # LAMMPS order xx yy zz xy xz yz; z+ compresses by ε (granwave/scenes/strain.py), yz+ tilts by +γ lz;
    # tension-positive moduli as in granwave/signal/probe.py: C33 = ΔP_zz / 2ε, C44 = −ΔP_yz / 2γ
    C33 = (P["z+"][2] - P["z-"][2]) / (2 * probe.strain)
    C44 = -(P["yz+"][5] - P["yz-"][5]) / (2 * probe.strain)
    mine = boundary_driven[0][1]
    assert C33 == pytest.approx(mine["C33"], rel=TOL)
    assert C44 == pytest.approx(mine["C44"], rel=TOL)


def test_remap_probe_is_caught(crystal, tmp_path):
    """The old probe (change_box ... remap, an instantaneous jump of positions) loads the normal springs only:
    its C33 is the frictionless one, far outside the tolerance of the check above."""
    res = _run(tmp_path, {f"remap_{c}": _deck(crystal, c, "remap", 0) for c in ("z+", "z-", "yz+", "yz-")})
    mod = _moduli(res, "remap_")
    C, C0 = crystal["C"], crystal["C0"]
    for key, (i, j) in (("C33", (2, 2)), ("C44", (3, 3))):
        assert abs(mod[key] - C[i, j]) > 100 * TOL * C[i, j]  # the check above would catch it
        assert mod[key] == pytest.approx(C0[i, j], rel=TOL)  # it is the frictionless modulus
