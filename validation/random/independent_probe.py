"""Independent cross-check of the strain probe: boundary-driven quasi-static compression.

    python validation/random/independent_probe.py PACK_DIR [--strain 1e-5] [--crossings 20]
                                                  [--rate-check] [--json FILE] [--keep DIR]

PACK_DIR is a directory written by ``granwave pack`` (``packing.restart``,
``packing.json``, ``pack.in``). This script shares no code with granwave's
probe (granwave/scenes/strain.py, granwave/scenes/probe.py); its LAMMPS decks
are written out below as literal text.

Method (physically different from granwave's affine-velocity probe): the
packing is read back at rest, all velocities and spins are zeroed, and it is
integrated normally (``fix nve/sphere``, with ``fix viscous`` and
``fix viscous/sphere`` as background damping) while the box is shortened (or
lengthened) slowly along z by ``fix deform 1 z erate R remap v``. No velocity
profile is imposed: the strain enters where periodic images meet across the z
boundary (``remap v`` gives the images the box velocity) and propagates
inward, so every contact spring, normal and tangential, is loaded by the
particles' real relative motion. The ramp lasts ``--crossings`` sound-crossing
times of the box along z (estimated from the Hertz contact stiffness at the
packing pressure; the crossing count with the *measured* sound speed is
reported too). The deform is then removed and the sample relaxes at the final
box until the kinetic energy (translational + rotational) is tiny; the virial
pressure tensor is then read. +eps (compressive: L_z -> L_z (1 - eps)) and -eps
run concurrently (two processes):

    M33 = (P_zz(+) - P_zz(-)) / (2 eps),   v = sqrt(M33 / rho_bulk).

``--rate-check`` repeats both cases with the ramp twice as long (half the
rate) and reports the change of M33: the loading is quasi-static when it does
not move.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

LMP = Path(sys.executable).parent / "lmp"

# stages printed by the deck: case, stage, step, kinetic energy, lz, six pressure components (compressive +)
LINE = re.compile(r"^(\S+) (\S+) step (\d+) kin (\S+) lz (\S+) p (\S+) (\S+) (\S+) (\S+) (\S+) (\S+)$")


# ----------------------------------------------------------------------------- packing parameters

def _last(pattern: str, text: str, what: str) -> re.Match:
    hits = list(re.finditer(pattern, text, re.M))
    if not hits:
        raise SystemExit(f"cannot find {what} in pack.in")
    return hits[-1]


def packing_parameters(pack_dir: Path) -> dict:
    """Everything the deck needs, read from the packing's files (nothing guessed)."""
    rec = json.loads((pack_dir / "packing.json").read_text())
    spec, res = rec["spec"], rec["result"]
    deck = (pack_dir / "pack.in").read_text()
    # the pair style in force when packing.restart was written: the last one of the preparation deck
    m = _last(r"^pair_style\s+gran/hertz/history\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$", deck,
              "a pair_style gran/hertz/history line")
    kn, kt, gamma_n, gamma_t, mu = (float(m.group(i)) for i in range(1, 6))
    dampflag = int(m.group(6))
    pair_text = " ".join(m.group(i) for i in range(1, 7))  # the restart's values, verbatim
    # cross-check against the material of the spec: Kn = 4/3 E*, Kt = 8 G*
    mat = spec["material"]
    E, nu = float(mat["youngs_modulus"]), float(mat["poisson_ratio"])
    e_star = E / (2.0 * (1.0 - nu**2))
    g_star = E / (2.0 * (1.0 + nu)) / (2.0 * (2.0 - nu))
    expected = (("Kn", kn, 4.0 / 3.0 * e_star), ("Kt", kt, 8.0 * g_star), ("mu", mu, float(spec["friction"])))
    for name, got, want in expected:
        if abs(got - want) > 1e-9 * abs(want):
            raise SystemExit(f"pack.in's final pair_style has {name} = {got!r}, the spec gives {want!r}")
    dt = float(_last(r"^timestep\s+(\S+)\s*$", deck, "a timestep line").group(1))
    gamma = float(_last(r"^fix\s+\S+\s+all\s+viscous\s+(\S+)\s*$", deck, "a fix viscous line").group(1))
    radii = [float(r) for r in spec["radii"]]
    fr = [float(f) for f in spec["fractions"]]
    r2 = sum(f * r * r for f, r in zip(fr, radii)) / sum(fr)
    r_mean = sum(f * r for f, r in zip(fr, radii)) / sum(fr)
    rho = float(spec["density"])
    m_mean = sum(f * 4.0 / 3.0 * math.pi * r**3 * rho for f, r in zip(fr, radii)) / sum(fr)
    box = [float(x) for x in res["box"]]
    phi, p0, Z = float(res["volume_fraction"]), float(res["pressure"]), float(res["Z"])
    # sound speed estimate (for the ramp length only): monodisperse spheres of the mean size at p0,
    # mean contact force F = pi d^2 p / (Z phi), Hertz overlap from F = Kn sqrt(R/2) delta^1.5,
    # tangent normal stiffness k = 1.5 Kn sqrt(R/2 delta), v ~ d sqrt(k / m): a lattice estimate that
    # overestimates the relaxed packing's v, so the true number of crossings in the ramp is somewhat
    # below --crossings; the count with the measured v is reported
    d = 2.0 * r_mean
    force = math.pi * d * d * p0 / (Z * phi)
    r_eff = 0.5 * r_mean
    delta = (force / (kn * math.sqrt(r_eff))) ** (2.0 / 3.0)
    k_est = 1.5 * kn * math.sqrt(r_eff * delta)
    v_est = d * math.sqrt(k_est / m_mean)
    return dict(pair=pair_text, kn=kn, kt=kt, gamma_n=gamma_n, gamma_t=gamma_t, mu=mu, dampflag=dampflag,
                timestep=dt, gamma=gamma, gamma_rot=gamma * 0.4 * r2,  # I/gamma_rot = m/gamma for each sphere
                skin=0.2 * min(radii), rho=rho, rho_bulk=phi * rho, phi=phi, p0=p0, box=box,
                volume=box[0] * box[1] * box[2], v_est=v_est, n=int(res["n"]))


# ----------------------------------------------------------------------------- the deck

def deck(case: str, sign: float, strain: float, ramp_steps: int, par: dict, ke_tol: float,
         min_relax: int, max_relax: int, check: int = 1000, extra: int = 2000) -> str:
    dt = par["timestep"]
    rate = -sign * strain / (ramp_steps * dt)  # compressive +: L_z shrinks by (1 - strain)
    fields = ("step $(step) kin $(v_kin:%.6g) lz $(lz:%.15g) p $(c_pv[1]:%.15g) $(c_pv[2]:%.15g) $(c_pv[3]:%.15g) "
              "$(c_pv[4]:%.15g) $(c_pv[5]:%.15g) $(c_pv[6]:%.15g)")
    rest_step = ramp_steps + min_relax
    return f"""\
# independent boundary-driven quasi-static probe, case {case}: eps = {sign * strain!r} along z
# ramp {ramp_steps} steps at erate {rate!r} 1/s, no imposed velocity profile; then relax
units si
read_restart packing.restart
reset_timestep 0
# the restart's pair style, re-declared with its own values (same style: settings only, history kept)
pair_style gran/hertz/history {par["pair"]}
pair_coeff * *
comm_modify vel yes
neighbor {par["skin"]!r} bin
timestep {dt!r}

compute pv all pressure NULL virial
compute ket all ke
compute erot all erotate/sphere
variable kin equal "c_ket + c_erot"
thermo_style custom step v_kin c_pv[1] c_pv[2] c_pv[3] c_pv[4] c_pv[5] c_pv[6] lz
thermo_modify norm no flush yes
thermo {check}
# restores the contact history from the restart before anything changes
run 0 post no
print "{case} start {fields}" file result.txt screen no

velocity all set 0.0 0.0 0.0 units box
set group all omega 0.0 0.0 0.0
fix integrate all nve/sphere
fix damp all viscous {par["gamma"]!r}
fix damp_rot all viscous/sphere {par["gamma_rot"]!r}

# boundary-driven ramp: only the box moves; the strain enters through the periodic images
fix load all deform 1 z erate {rate!r} remap v
run {ramp_steps}
unfix load
print "{case} ramped {fields}" append result.txt screen no

# relax at the final box until at rest
fix kewin all ave/time 1 {check} {check} v_kin
variable at_rest equal "(f_kewin < {ke_tol!r}) && (step >= {rest_step})"
fix rest all halt {check} v_at_rest > 0.5 error continue message no
run {max_relax}
unfix rest
print "{case} relaxed {fields}" append result.txt screen no
# a further stretch of relaxation: the drift of the stress across it is the residual error
run {extra}
print "{case} check {fields}" append result.txt screen no
"""


def parse(path: Path) -> dict:
    out = {}
    for line in path.read_text().splitlines():
        m = LINE.match(line.strip())
        if m:
            out[m.group(2)] = {"step": int(m.group(3)), "kin": float(m.group(4)), "lz": float(m.group(5)),
                               "p": [float(m.group(i)) for i in range(6, 12)]}
    return out


def run_pair(work: Path, restart: Path, strain: float, ramp_steps: int, par: dict, ke_tol: float,
             min_relax: int, max_relax: int) -> tuple[dict, float]:
    """+strain and -strain concurrently; returns ({'+': stages, '-': stages}, wall seconds)."""
    procs = {}
    t0 = time.perf_counter()
    for sign, tag in ((1.0, "+"), (-1.0, "-")):
        d = work / f"ramp{ramp_steps}_{'p' if sign > 0 else 'm'}"
        d.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(restart, d / "packing.restart")
        (d / "deck.in").write_text(deck(f"z{tag}", sign, strain, ramp_steps, par, ke_tol, min_relax, max_relax))
        procs[tag] = (d, subprocess.Popen([str(LMP), "-in", "deck.in", "-log", "log.lammps", "-screen", "none"],
                                          cwd=d, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE))
    res = {}
    for tag, (d, p) in procs.items():
        _, err = p.communicate()
        if p.returncode != 0:
            tail = (d / "log.lammps").read_text()[-2000:] if (d / "log.lammps").exists() else ""
            raise SystemExit(f"LAMMPS failed in {d} (rc {p.returncode}):\n{err.decode()[-2000:]}\n{tail}")
        res[tag] = parse(d / "result.txt")
        if "check" not in res[tag]:
            raise SystemExit(f"{d}/result.txt holds no final stress")
    return res, time.perf_counter() - t0


def evaluate(res: dict, strain: float, par: dict, ramp_steps: int) -> dict:
    p, m = res["+"], res["-"]
    lz0 = p["start"]["lz"]
    eps_p = 1.0 - p["relaxed"]["lz"] / lz0  # the strain actually applied (compressive +)
    eps_m = 1.0 - m["relaxed"]["lz"] / lz0
    szz0 = p["start"]["p"][2]
    M33 = (p["relaxed"]["p"][2] - m["relaxed"]["p"][2]) / (eps_p - eps_m)
    M33_check = (p["check"]["p"][2] - m["check"]["p"][2]) / (eps_p - eps_m)
    v = math.sqrt(M33 / par["rho_bulk"])
    ramp_time = ramp_steps * par["timestep"]
    return {
        "M33": M33, "v": v, "strain": strain, "eps_applied": [eps_p, eps_m], "ramp_steps": ramp_steps,
        "ramp_crossings_estimated": ramp_time * par["v_est"] / lz0,
        "ramp_crossings_measured": ramp_time * v / lz0,
        "M33_plus_one_sided": (p["relaxed"]["p"][2] - szz0) / eps_p,
        "M33_minus_one_sided": (m["relaxed"]["p"][2] - szz0) / eps_m,
        "drift_after_extra_steps": M33_check - M33,
        "M33_at_end_of_ramp": (p["ramped"]["p"][2] - m["ramped"]["p"][2]) / (eps_p - eps_m),
        "M13_M23": [(p["relaxed"]["p"][i] - m["relaxed"]["p"][i]) / (eps_p - eps_m) for i in (0, 1)],
        "relax_steps": [p["relaxed"]["step"] - ramp_steps, m["relaxed"]["step"] - ramp_steps],
        "kin_relaxed": [p["relaxed"]["kin"], m["relaxed"]["kin"]],
        "stages": res,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pack_dir", type=Path)
    ap.add_argument("--strain", type=float, default=1e-5)
    ap.add_argument("--crossings", type=float, default=20.0,
                    help="ramp length in (estimated) sound-crossing times along z")
    ap.add_argument("--rate-check", action="store_true", help="also run with the ramp twice as long")
    ap.add_argument("--json", type=Path, help="write the results here")
    ap.add_argument("--keep", type=Path, help="run in this directory and keep it (default: a temporary one)")
    a = ap.parse_args(argv)
    t_start = time.perf_counter()
    par = packing_parameters(a.pack_dir)
    restart = a.pack_dir / "packing.restart"
    lz = par["box"][2]
    t_cross = lz / par["v_est"]
    ramp = max(1000, math.ceil(a.crossings * t_cross / par["timestep"]))
    # rest: kinetic energy below 1e-8 of the probe's strain energy (estimate 1/2 rho v_est^2 eps^2 V): the
    # residual motion then carries a relative stress error of order sqrt(1e-8) = 1e-4 at most; relaxed for
    # at least 5 crossing times; the drift over 2000 further steps is reported as the measured residual
    ke_tol = 1e-8 * 0.5 * par["rho_bulk"] * par["v_est"] ** 2 * a.strain**2 * par["volume"]
    min_relax = math.ceil(5 * t_cross / par["timestep"])
    max_relax = 400_000
    work = a.keep or Path(tempfile.mkdtemp(prefix="independent_probe_"))
    print(f"packing {a.pack_dir}: n = {par['n']}, phi = {par['phi']:.6f}, p0 = {par['p0']:.6g} Pa, box z {lz:.6g} m")
    print(f"pair_style gran/hertz/history {par['pair']} (from pack.in, checked against the spec); "
          f"timestep {par['timestep']:.6g} s; damping {par['gamma']:.6g} kg/s, rot {par['gamma_rot']:.4g} kg m^2/s")
    print(f"sound-speed estimate {par['v_est']:.1f} m/s: crossing time {t_cross:.4g} s = "
          f"{t_cross / par['timestep']:.0f} steps; "
          f"ramp {ramp} steps; rest at E_kin < {ke_tol:.3g} J after >= {min_relax} steps")
    results = {}
    for r in ([ramp, 2 * ramp] if a.rate_check else [ramp]):
        res, wall = run_pair(work, restart, a.strain, r, par, ke_tol, min_relax, max_relax)
        ev = evaluate(res, a.strain, par, r)
        ev["wall_s"] = wall
        results[r] = ev
        print(f"ramp {r} steps ({ev['ramp_crossings_estimated']:.1f} estimated / {ev['ramp_crossings_measured']:.1f} "
              f"measured crossings): M33 = {ev['M33']:.6g} Pa = {ev['M33'] / 1e6:.4f} MPa, v = {ev['v']:.3f} m/s "
              f"[one-sided + {ev['M33_plus_one_sided'] / 1e6:.4f}, - {ev['M33_minus_one_sided'] / 1e6:.4f} MPa; "
              f"end of ramp {ev['M33_at_end_of_ramp'] / 1e6:.4f} MPa; drift over 2000 more steps "
              f"{ev['drift_after_extra_steps']:.3g} Pa; relax steps {ev['relax_steps']}, E_kin {ev['kin_relaxed']}; "
              f"wall {wall:.1f} s]")
    main_ev = results[ramp]
    summary = {"method": "boundary-driven quasi-static compression (fix deform z erate, remap v, nve/sphere + viscous)",
               "pack_dir": str(a.pack_dir), "M33": main_ev["M33"], "v": main_ev["v"], "rho_bulk": par["rho_bulk"],
               "strain": a.strain, "parameters": {k: v for k, v in par.items()}, "ke_tol": ke_tol,
               "runs": {str(k): v for k, v in results.items()}}
    if a.rate_check:
        half = results[2 * ramp]
        summary["rate_check_relative_change"] = (half["M33"] - main_ev["M33"]) / main_ev["M33"]
        print(f"rate check: halving the rate changes M33 by {summary['rate_check_relative_change']:+.3e} (relative)")
    wall = time.perf_counter() - t_start
    summary["wall_s"] = wall
    print(f"M33 = {main_ev['M33']:.6g} Pa, v = sqrt(M33 / rho_bulk) = {main_ev['v']:.3f} m/s "
          f"(rho_bulk {par['rho_bulk']:.6g} kg/m^3); wall time {wall:.1f} s")
    if a.json:
        a.json.write_text(json.dumps(summary, indent=1))
    if a.keep is None:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
