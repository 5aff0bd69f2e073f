"""The ``granwave`` command line.

Every failure a user can cause ends with a one-line ``granwave: error: ...``
message and a non-zero exit status (2 for bad input, 1 for a failed run or
missing engine); ``--debug`` shows the traceback as well.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import traceback
from typing import TYPE_CHECKING

from . import __version__
from .errors import EngineError, GranwaveError, InputError
from .lattice import LATTICES
from . import defaults
from .thesis import THESIS_LATTICE_PARAMETERS as THESIS_PARAMETERS

if TYPE_CHECKING:
    from .theory.report import TheoryReport

# Every command imports what it needs when it runs: `granwave --help` and the cheap commands start
# in a fraction of a second (scipy.optimize alone costs 0.3 s).



# --------------------------------------------------------------------------- parsing
class _Parser(argparse.ArgumentParser):
    """argparse, with negative numbers in e-notation read as values: argparse's own test
    (``-1`` or ``-.5``) takes ``--radius -1e-3`` for an option and stops with a usage dump."""

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def _add_lattice_options(p: argparse.ArgumentParser, allow_all: bool, dem: bool = False) -> None:
    names = list(LATTICES) + (["all"] if allow_all else [])
    p.add_argument("lattice", metavar="LATTICE", help=f"one of: {', '.join(names)}")
    g = p.add_argument_group("particles (SI)")
    g.add_argument("--radius", type=float, default=THESIS_PARAMETERS["radius"], help="particle radius r [m] (default 1e-3)")
    g.add_argument("--density", type=float, default=THESIS_PARAMETERS["density"], help="particle density ρ [kg/m^3] (default 2000)")
    c = p.add_argument_group("contacts (SI)")
    c.add_argument("--contact", default="spring", help="spring (tension-capable mass-spring, default), hooke (one-sided, needs a load) or hertz (Hertz-Mindlin)")
    c.add_argument("--kn", type=float, default=None, help="normal stiffness k_n [N/m] for spring/hooke (default 1e5)")
    c.add_argument("--kt", type=float, default=None, help="tangential stiffness k_t [N/m] for spring/hooke (default 0: frictionless)")
    c.add_argument("--E", dest="youngs", type=float, default=None, help="Young's modulus E [Pa] for hertz (default 59e9, glass)")
    c.add_argument("--nu", type=float, default=None, help="Poisson's ratio ν for hertz, in (-1, 0.5) (default 0.2)")
    c.add_argument("--pressure", type=float, default=None, help="isotropic confining pressure [Pa] (hooke/hertz; hertz default 2e5)")
    c.add_argument("--force", type=float, default=None, help="compressive contact force [N] (hooke/hertz)")
    c.add_argument("--overlap", type=float, default=None, help="contact overlap [m] (hooke/hertz)")
    w = p.add_argument_group("wave")
    if dem:
        w.add_argument("--shape", type=int, nargs="+", default=None, help="particles per sideways row, then layers (default thesis: 3 200 in 2D, 4 4 200 in 3D)")
        w.add_argument("--layers", type=int, default=None, help="layers along the propagation axis (the last --shape entry; default 200)")
        w.add_argument("--friction", type=float, default=0.5, help="friction coefficient for contacts with k_t > 0 (hertz: 0 = frictionless)")
        w.add_argument("--timestep", type=float, default=None, help="time step [s] (default t_c/50, checked for stability)")
        w.add_argument("--velocity", type=float, default=None, help="wave: source-layer velocity [m/s] (default 0.01)")
        w.add_argument("--duration-factor", type=float, default=1.5, help="wave: run time in units of the travel time to the top (default 1.5)")
        w.add_argument("--strain", type=float, default=None, help="hooke: target strain (default 1e-4)")
        w.add_argument("--polarization", default="P", help="wave: P (kick along the layer axis, default), S (a shear wave, "
                       "kick along x) or S2 (along y, 3D)")
        w.add_argument("--spectral", action="store_true", help="wave: also the phase velocity c(f), attenuation and cut-off "
                       "frequency between layer pairs, against the exact dispersion")
        w.add_argument("--source", default="kick", help="wave: kick (the source layer's velocity, broadband; default) or "
                       "ricker:F0 (a Ricker wavelet force of centre frequency F0 [Hz], peak velocity of the order of --velocity)")
    else:
        w.add_argument("--direction", type=float, nargs="+", default=None, help="propagation direction, d components (default: the last axis)")
        w.add_argument("--layers", type=int, default=200, help="layers along the propagation axis, for the allowed k range (default 200)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")


def _add_runner_options(p: argparse.ArgumentParser, default: str = "library") -> None:
    restart = " (restart-reading decks need a fresh process)" if default == "binary" else ""
    choices = "library, binary, mpi or mpi-library" if default == "library" else "binary, mpi or mpi-library"
    p.set_defaults(default_runner=default)
    p.add_argument("--runner", default=None, help=f"{choices} (default {default}; binary when --lmp is given){restart}")
    p.add_argument("--np", dest="ranks", type=int, default=2, help="MPI ranks for the mpi runners (default 2)")
    p.add_argument("--lmp", default=None, metavar="PATH", help="the engine binary: a LAMMPS lmp (the wheel's by default; "
                   "Debian's /usr/bin/lmp) or LIGGGHTS (/usr/bin/liggghts); the deck is rendered for it")
    p.add_argument("--mpirun", default=None, metavar="PATH", help="the MPI launcher for --runner mpi (default: the one "
                   "matching the engine's MPI)")
    p.add_argument("--launcher", default="mpirun", help="how --runner mpi starts its ranks: mpirun (default) or srun "
                   "(inside a Slurm allocation)")


def _runner(args: argparse.Namespace, kind: str | None = None):
    """The runner the options name: ``--runner`` (else ``kind``, else the command's default, or
    binary when ``--lmp`` names an engine), with ``--np``, ``--lmp``, ``--mpirun``."""
    from .lammps.runners import make_runner

    kind = args.runner or kind or ("binary" if args.lmp and args.default_runner == "library" else args.default_runner)
    return make_runner(kind, args.ranks, lmp=args.lmp, mpirun=args.mpirun, launcher=args.launcher)


def _parser() -> argparse.ArgumentParser:
    ap = _Parser(
        prog="granwave",
        description="Elastic waves in granular materials: lattice theory and LAMMPS DEM studies (SI units).",
    )
    ap.add_argument("--version", action="version", version=f"granwave {__version__}")
    ap.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    # --debug is accepted after the command too, where the error messages tell users to add it
    debug = _Parser(add_help=False)
    debug.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks on errors")
    add = sub.add_parser
    sub.add_parser = lambda *a, **kw: add(*a, parents=[debug, *kw.pop("parents", [])], **kw)
    sub.required = True

    pi = sub.add_parser("info", help="versions of granwave, LAMMPS (packages, styles), MPI and libraries")
    pi.add_argument("--json", action="store_true", help="print JSON")
    pi.add_argument("--lmp", default=None, metavar="PATH", help="describe this engine binary instead (LAMMPS or LIGGGHTS): "
                    "dialect, version, MPI and its launcher, packages, the styles granwave needs")

    pt = sub.add_parser("theory", help="analytical moduli and wave speeds of a lattice (or 'all')")
    _add_lattice_options(pt, allow_all=True)

    pd = sub.add_parser("dispersion", help="dispersion branches ω(k) of a lattice")
    _add_lattice_options(pd, allow_all=False)
    pd.add_argument("--plot", metavar="FILE", default=None, help="write a k-ω plot (png, pdf, svg)")

    ps = sub.add_parser("simulate", help="run a lattice DEM scene in LAMMPS (wave: thesis 3.4, hooke: thesis 3.3)")
    ps.add_argument("scene", metavar="SCENE", help="wave or hooke")
    _add_lattice_options(ps, allow_all=False, dem=True)
    ps.add_argument("--out", default=None, help="run directory (default runs/<scene>_<lattice>_<time>)")
    _add_runner_options(ps)

    pv = sub.add_parser("validate", help="validate all five methods on the lattices against the theory")
    pv.add_argument("study", metavar="STUDY", help="lattices")
    pv.add_argument("--size", default="small", help="small (CI: 2D 3x40, 3D 3x3x40) or thesis (2D 3x200, 3D 4x4x200)")
    pv.add_argument("--lattice", action="append", default=None, help="only this sample (repeatable; default all): square, hexagonal, sc, bcc, fcc, fcc-hertz, fcc-hertz-frictionless")
    pv.add_argument("--json", metavar="FILE", default=None, help="write the rows as a JSON list")
    pv.add_argument("--plots", metavar="DIR", default=None, help="write k-omega, kinetic-energy and arrival plots")
    pv.add_argument("--workdir", default="runs/validate", help="where the runs go (default runs/validate)")
    _add_runner_options(pv)

    pp = sub.add_parser("pack", help="prepare a random glass-bead packing under isotropic pressure (thesis ch. 5.3)")
    pp.add_argument("--n", type=int, default=defaults.PACK_N, help=f"number of particles (default {defaults.PACK_N})")
    pp.add_argument("--radii", type=float, nargs="+", default=None, help="radius classes [m] (default 0.40e-3 0.45e-3 0.50e-3, equal thirds)")
    pp.add_argument("--uniform", action="store_true", help="radii uniformly distributed between the two --radii values")
    pp.add_argument("--pressure", type=float, default=defaults.PACK_PRESSURE, help=f"target isotropic pressure [Pa] (default {defaults.PACK_PRESSURE:g})")
    pp.add_argument("--friction", type=float, default=0.3, help="friction coefficient after preparation (default 0.3)")
    pp.add_argument("--prep-friction", type=float, default=0.0, help="friction while compressing (default 0: frictionless)")
    pp.add_argument("--E", dest="youngs", type=float, default=59e9, help="Young's modulus [Pa] (default 59e9)")
    pp.add_argument("--nu", type=float, default=0.2, help="Poisson's ratio (default 0.2)")
    pp.add_argument("--density", type=float, default=2500.0, help="particle density [kg/m^3] (default 2500)")
    pp.add_argument("--aspect", type=float, nargs=3, default=None, help="box aspect x y z (default 1 1 5.2, the thesis box)")
    pp.add_argument("--seed", type=int, default=12345, help="random seed (default 12345)")
    pp.add_argument("--insertion", default="engine", help="engine (create_atoms ... overlap, default) or granwave (the same rule "
                    "in Python, loaded with read_data: one initial state on every engine; LAMMPS 2021 always uses it)")
    pp.add_argument("--servo", dest="pressure_control", default="deform/pressure", help="deform/pressure (default) or "
                    "press/berendsen (the fallback an engine without deform/pressure gets automatically)")
    pp.add_argument("--out", default=None, help="run directory (default runs/pack_<seed>_<time>)")
    _add_runner_options(pp)
    pp.add_argument("--json", action="store_true", help="print JSON")
    pp.add_argument("--resume", metavar="DIR", default=None, help="continue the interrupted preparation in DIR from its latest checkpoint")

    pr = sub.add_parser("probe", help="strain probe of a prepared packing: M11, M22, M33, G, v_P (thesis ch. 5.4)")
    pr.add_argument("pack_dir", metavar="DIR", help="a run directory written by `granwave pack`")
    pr.add_argument("--strain", type=float, default=defaults.PROBE_STRAIN, help=f"strain magnitude (default {defaults.PROBE_STRAIN:g}; the loaded probe is linear to ~3e-6, microslip shows at 1e-5)")
    pr.add_argument("--out", default=None, help="run directory (default DIR/probe_<strain>)")
    _add_runner_options(pr, "binary")
    pr.add_argument("--json", action="store_true", help="print JSON")

    pw = sub.add_parser("wave", help="wave speed of a prepared packing: time of flight and space-time FFT (thesis ch. 5.5-5.6)")
    pw.add_argument("pack_dir", metavar="DIR", help="a run directory written by `granwave pack`")
    pw.add_argument("--velocity", type=float, default=defaults.WAVE_KICK, help=f"kick velocity of the source bin [m/s] (default {defaults.WAVE_KICK:g})")
    pw.add_argument("--source", default=None, help="kick (the bin's velocity, broadband; default) or ricker:F0 (a Ricker wavelet "
                    "force of centre frequency F0 [Hz] on the bin)")
    pw.add_argument("--wavelet", type=float, default=None, metavar="HZ", help="the same as --source ricker:HZ")
    pw.add_argument("--polarization", default="P", help="P (the bin kicked along z, default) or S (along x: a shear wave, "
                    "held against the probe's sqrt(C55/rho))")
    pw.add_argument("--spectral", action="store_true", help="also c(f), attenuation and Q(f) between slabs and the cut-off "
                    "frequency (phase_velocity, attenuation, cutoff_frequency in --json)")
    pw.add_argument("--out", default=None, help="run directory (default DIR/wave_<velocity>)")
    _add_runner_options(pw, "binary")
    pw.add_argument("--json", action="store_true", help="print JSON")

    py = sub.add_parser("study", help="ensemble studies of random packings: random (pack, probe, P and S waves per seed), "
                        "size (the same against the number of beads, with cost and the large-N limit) or "
                        "pressure (v_P, v_S against the confining pressure)")
    py.add_argument("study", metavar="STUDY", help="random, pressure, size or calibration")
    py.add_argument("--seeds", type=int, nargs="+", default=None, help="seeds (default 1 2 3 4 5 for random, 1 for pressure)")
    py.add_argument("--n", type=int, nargs="+", default=None, help=f"particles per sample (default {defaults.PACK_N}); "
                    "size: the sizes, increasing (e.g. 500 2000 8000)")
    py.add_argument("--shape", default=None, help="size: column (the thesis aspect 1:1:5.2, default) or cube")
    py.add_argument("--nu", type=float, nargs="+", default=None, help="calibration: Poisson ratios to scan (default 0.2 0.3)")
    py.add_argument("--prep-friction", type=float, nargs="+", default=None,
                    help="calibration: preparation friction coefficients to scan (default 0 0.03 0.1)")
    py.add_argument("--out", default=None, help="output directory (default runs/study_<STUDY>)")
    py.add_argument("--np", dest="ranks", type=int, default=2, help="MPI ranks (default 2; 1 = binary runner)")
    py.add_argument("--aspect", type=float, nargs=3, default=None, help="box aspect x y z (default the thesis box, 1 1 5.2)")
    py.add_argument("--pressures", type=float, nargs="+", default=None, metavar="PA",
                    help="pressure: confining pressures [Pa], increasing (e.g. 2e4 5e4 1e5 2e5 4e5 8e5)")
    py.add_argument("--protocol", nargs="+", default=None, help="pressure: fresh (a new preparation per pressure), loaded "
                    "(one packing loaded step by step) or both (default fresh loaded)")
    py.add_argument("--plots", metavar="DIR", default=None, help="pressure, size: write pressure.png or size.png into DIR")
    py.add_argument("--spectral", action="store_true", help="random: also c(f), attenuation and Q(f) of each P wave, their "
                    "ensemble, the frequency each method measures at, and the laboratory against c(f) (spectral.png)")
    py.add_argument("--source", default=None, help="random --spectral: kick (default: the P wave's own) or ricker:F0 (an extra "
                    "P wave driven by a Ricker wavelet of centre F0 [Hz])")
    py.add_argument("--lab-frequency", type=float, nargs=2, default=None, metavar=("F_LO", "F_HI"),
                    help="random --spectral: the laboratory measurement's frequency band [Hz] (default 5e4 2e5: see "
                    "granwave.studies.spectral_ensemble.LAB_FREQUENCY)")
    py.add_argument("--json", nargs="?", const="-", default=None, metavar="FILE",
                    help="print the summary as JSON (or write it to FILE)")

    pn = sub.add_parser("run", help="run a TOML scene file (see `granwave examples`)")
    pn.add_argument("scene_file", metavar="SCENE.toml")
    pn.add_argument("--out", default=None, help="run directory (overrides [run] out)")
    pn.add_argument("--json", action="store_true", help="print the result as JSON")

    pq = sub.add_parser("deck", help="write the LAMMPS deck of a TOML scene file without running it, or (--job slurm) a "
                        "batch job: every deck of the scene, its data files and a script that runs them and the analysis")
    pq.add_argument("scene_file", metavar="SCENE.toml")
    pq.add_argument("-o", "--output", required=True, help="deck file to write (with --job: the job directory, new or empty)")
    pq.add_argument("--job", default=None, help="slurm: write a batch job (srun lmp per stage, then granwave analyse)")
    pq.add_argument("--nodes", type=int, default=None, help="--job: nodes")
    pq.add_argument("--ntasks-per-node", type=int, default=None, help="--job: MPI ranks per node")
    pq.add_argument("--time", default=None, help="--job: wall-clock limit HH:MM:SS or D-HH:MM:SS")
    pq.add_argument("--partition", default=None, help="--job: Slurm partition (optional)")
    pq.add_argument("--account", default=None, help="--job: Slurm account (optional)")
    pq.add_argument("--lmp", default=None, metavar="PATH", help="--job: the engine the decks are rendered for and the job runs "
                    "(default the wheel's lmp; GRANWAVE_LMP overrides it when the job runs)")

    pa = sub.add_parser("analyse", help="analyse a batch job's finished runs (written by `granwave deck ... --job slurm`)")
    pa.add_argument("job_dir", metavar="DIR", help="the job directory")
    pa.add_argument("--json", action="store_true", help="print JSON")

    pe = sub.add_parser("examples", help="list the built-in example scene files, or print one")
    pe.add_argument("name", nargs="?", default=None, help="example name (e.g. lattice_wave)")

    pk = sub.add_parser("decks", help="regenerate the reference decks in lammps_inputs/ (or --check them)")
    pk.add_argument("--dir", default="lammps_inputs", help="deck directory (default lammps_inputs)")
    pk.add_argument("--check", action="store_true", help="only report stale decks; exit 1 if any")
    return ap


# --------------------------------------------------------------------------- building inputs
def _law(args: argparse.Namespace):
    from .contact import CONTACT_LAWS, HertzMindlin, Hooke, LinearSpring

    name = args.contact
    if name not in CONTACT_LAWS:
        from ._checks import choice

        choice("contact", name, CONTACT_LAWS)
    if name == "hertz":
        for opt, val in (("--kn", args.kn), ("--kt", args.kt)):
            if val is not None:
                raise InputError(f"{opt} does not apply to the hertz contact: its stiffness follows from --E, --nu and the load")
        return HertzMindlin(
            59e9 if args.youngs is None else args.youngs,
            0.2 if args.nu is None else args.nu,
        )
    for opt, val in (("--E", args.youngs), ("--nu", args.nu)):
        if val is not None:
            raise InputError(f"{opt} applies only to the hertz contact, not to {name}")
    kn = THESIS_PARAMETERS["k_n"] if args.kn is None else args.kn
    kt = 0.0 if args.kt is None else args.kt
    return LinearSpring(kn, kt) if name == "spring" else Hooke(kn, kt)


def _load(args: argparse.Namespace, law) -> dict:
    from .contact import DEFAULT_HERTZ_PRESSURE, HertzMindlin

    load = {k: getattr(args, k) for k in ("pressure", "force", "overlap") if getattr(args, k) is not None}
    if isinstance(law, HertzMindlin) and not load:
        load = {"pressure": DEFAULT_HERTZ_PRESSURE}
    return load


def _report(args: argparse.Namespace, name: str):
    from .lattice import Lattice
    from .theory.report import lattice_report

    lattice = Lattice(name, args.radius, args.density)
    law = _law(args)
    direction = args.direction
    if direction is not None and len(direction) != lattice.dim:
        raise InputError(
            f"--direction needs {lattice.dim} components for the {lattice.dim}D {name} lattice, got {direction}"
        )
    return lattice_report(lattice, law, direction=direction, n_layers=args.layers, **_load(args, law))


def _lattice_names(arg: str, allow_all: bool) -> list[str]:
    if allow_all and arg == "all":
        return list(LATTICES)
    from ._checks import choice

    return [choice("lattice", arg, LATTICES)]


# --------------------------------------------------------------------------- output
def _fmt(x: float | None, unit: str = "") -> str:
    if x is None:
        return "-"
    return f"{x:.6g}{(' ' + unit) if unit else ''}"


def _theory_table(reports: list[TheoryReport]) -> str:
    cols = [
        ("lattice", lambda r: r.lattice),
        ("contact", lambda r: r.contact),
        ("Z", lambda r: str(r.Z)),
        ("psi", lambda r: f"{r.volume_fraction:.6f}"),
        ("rho_bulk[kg/m3]", lambda r: f"{r.rho_bulk:.2f}"),
        ("M[Pa]", lambda r: _fmt(r.M)),
        ("G[Pa]", lambda r: _fmt(r.G)),
        ("v_P[m/s]", lambda r: _fmt(r.v_P)),
        ("v_S[m/s]", lambda r: _fmt(r.v_S)),
        ("omega_max[rad/s]", lambda r: _fmt(r.omega_max)),
        ("2pi/t_c[rad/s]", lambda r: _fmt(r.omega_max_chain)),
    ]
    rows = [[h for h, _ in cols]] + [[f(r) for _, f in cols] for r in reports]
    width = [max(len(row[i]) for row in rows) for i in range(len(cols))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(row, width)) for row in rows]
    lines.insert(1, "  ".join("-" * w for w in width))
    r0 = reports[0]
    head = (
        f"granwave {__version__} analytical lattice theory (SI; 2D per metre of thickness)\n"
        f"r = {r0.radius:g} m, rho = {r0.density:g} kg/m^3, contact {r0.contact}, "
        f"direction = last axis unless given; M, G, v from the Christoffel matrix of the "
        f"virtual-displacement stiffness tensor"
    )
    return head + "\n" + "\n".join(lines)


def _json_default(o):
    import numpy as np

    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    raise TypeError(type(o))


def _finite_or_none(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _text(v, indent: int) -> str:
    """A value for the text view: numbers to 6 digits, lists of numbers on one line, matrices one
    row a line, mappings as key=value; never a Python repr."""
    if isinstance(v, bool) or v is None:
        return str(v).lower() if isinstance(v, bool) else "-"
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        if v and all(isinstance(r, (list, tuple)) for r in v):
            return ("\n" + " " * indent).join(_text(r, indent) for r in v)
        return "[" + " ".join(_text(x, indent) for x in v) + "]"
    if isinstance(v, dict):
        return ", ".join(f"{k}={_text(x, indent)}" for k, x in v.items())
    return str(v)


def _emit(summary: dict, as_json: bool) -> None:
    """Print a result: JSON, or one ``key value`` line per entry (a matrix over several lines)."""
    if as_json:
        print(json.dumps(summary, indent=2, default=_json_default))
        return
    width = max((len(k) for k in summary), default=0) + 2
    for k, v in summary.items():
        print(f"{k:{width}s}{_text(v, width)}")


def cmd_theory(args: argparse.Namespace) -> int:
    reports = [_report(args, n)[0] for n in _lattice_names(args.lattice, allow_all=True)]
    if args.json:
        out = [r.to_dict() for r in reports]
        print(json.dumps(out if args.lattice == "all" else out[0], indent=2, default=_json_default))
    else:
        print(_theory_table(reports))
    return 0


def cmd_dispersion(args: argparse.Namespace) -> int:
    from ._checks import figure_path, output_folder

    (name,) = _lattice_names(args.lattice, allow_all=False)
    if args.plot:
        figure_path("--plot", args.plot)
    report, disp = _report(args, name)
    if args.plot:
        from .plotting import plot_dispersion

        output_folder("--plot", args.plot)
        plot_dispersion(disp, args.plot)
    if args.json:
        vg = [[_finite_or_none(float(x)) for x in row] for row in disp.group_velocity]
        out = {
            "lattice": disp.lattice,
            "direction": disp.direction.tolist(),
            "units": {"k": "rad/m", "omega": "rad/s", "v": "m/s"},
            "k": disp.k.tolist(),
            "omega": disp.omega.tolist(),
            "polarization": list(disp.polarization),
            "group_velocity": vg,
            "v_P": disp.v_P,
            "v_S": float(disp.v_S[0]),
            "v_S_all": disp.v_S.tolist(),
            "k_min": disp.k_min,
            "k_max": disp.k_max,
            "omega_max": disp.omega_max_P,
            "omega_max_chain": report.omega_max_chain,
        }
        print(json.dumps(out, indent=2))
        return 0
    import numpy as np

    dirs = ", ".join(f"{x:.6g}" for x in disp.direction)
    print(f"{report.title} ({report.contact} contact), direction ({dirs})")
    print(f"branches: {', '.join(disp.polarization)}   v_P = {disp.v_P:.6g} m/s   v_S = {', '.join(f'{v:.6g}' for v in disp.v_S)} m/s")
    print(f"k range for {args.layers} layers: {_fmt(disp.k_min)} .. {_fmt(disp.k_max)} rad/m;  "
          f"omega_max(P) = {disp.omega_max_P:.6g} rad/s" + (f";  2pi/t_c = {report.omega_max_chain:.6g} rad/s" if report.omega_max_chain else ""))
    idx = np.unique(np.linspace(0, len(disp.k) - 1, min(12, len(disp.k))).astype(int))
    head = "k[rad/m]".rjust(12) + "".join(f"{f'omega_{p}{b}[rad/s]':>18}" for b, p in enumerate(disp.polarization))
    print(head)
    for i in idx:
        print(f"{disp.k[i]:12.5g}" + "".join(f"{disp.omega[b, i]:18.6g}" for b in range(len(disp.polarization))))
    if args.plot:
        print(f"plot written to {args.plot}")
    return 0


def _dist_version(name: str) -> str:
    from importlib import metadata

    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


def _engine_info(path: str) -> dict:
    from .lammps.engines import NEEDED_STYLES, mpi_launcher, probe_binary
    from .lammps.engine import PACKAGES_OF_INTEREST

    e = probe_binary(path)
    out = {"engine": e.label, "dialect": e.dialect, "version": e.version, "path": e.path, "mpi": e.mpi}
    try:
        out["mpirun"] = mpi_launcher(e)[0][0]
    except GranwaveError as exc:
        out["mpirun"] = f"none found ({exc})"
    if e.dialect != "liggghts":
        out["packages"] = {p: p in e.packages for p in PACKAGES_OF_INTEREST}
    out["styles"] = {cat: {s: e.has(cat, s) for s in names} for cat, names in NEEDED_STYLES[e.dialect].items()}
    return out


def cmd_info(args: argparse.Namespace) -> int:
    import platform

    if args.lmp:
        info = _engine_info(args.lmp)
        if args.json:
            print(json.dumps(info, indent=2))
        else:
            for k, v in info.items():
                if isinstance(v, dict) and k == "styles":
                    for cat, styles in v.items():
                        print(f"{cat + ' styles':22s} " + ", ".join(f"{s} {'yes' if ok else 'NO'}" for s, ok in styles.items()))
                elif isinstance(v, dict):
                    print(f"{k:22s} " + ", ".join(f"{p} {'yes' if ok else 'NO'}" for p, ok in v.items()))
                else:
                    print(f"{k:22s} {v}")
        return 0

    import numpy as np

    info: dict = {
        "granwave": __version__,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "numpy": np.__version__,
        "scipy": _dist_version("scipy"),
        "matplotlib": _dist_version("matplotlib"),
        "MDAnalysis": _dist_version("MDAnalysis"),
        "mpich (wheel)": _dist_version("mpich"),
        "mpi4py": _dist_version("mpi4py"),
        "lammps (Python module)": _dist_version("lammps"),
    }
    status = 0
    try:
        from .lammps.engine import PACKAGES_OF_INTEREST, engine_info

        e = engine_info()
        info["LAMMPS"] = {
            "version": e.version,
            "mpi_support": e.mpi_support,
            "mpi_library": e.mpi_library,
            "exceptions": e.exceptions,
            "packages": {p: p in e.packages for p in PACKAGES_OF_INTEREST},
            "styles": e.styles,
        }
        if "GRANULAR" not in e.packages:
            info["LAMMPS"]["problem"] = "the GRANULAR package is missing: DEM scenes cannot run"
            status = 1
    except EngineError as exc:
        info["LAMMPS"] = {"problem": str(exc)}
        status = 1
    if args.json:
        print(json.dumps(info, indent=2))
        return status
    for k, v in info.items():
        if k != "LAMMPS":
            print(f"{k:16s} {v}")
    lmp = info["LAMMPS"]
    if "version" in lmp:
        print(f"{'LAMMPS':16s} {lmp['version']} (MPI support: {lmp['mpi_support']}, library exceptions: {lmp['exceptions']})")
        print(f"{'MPI library':16s} {lmp['mpi_library'] or 'system default'}")
        print(f"{'packages':16s} " + ", ".join(f"{p} {'yes' if ok else 'NO'}" for p, ok in lmp["packages"].items()))
        for cat, styles in lmp["styles"].items():
            print(f"{cat + ' styles':16s} " + ", ".join(f"{s} {'yes' if ok else 'NO'}" for s, ok in styles.items()))
    if "problem" in lmp:
        print(f"{'PROBLEM':16s} {lmp['problem']}")
    from .lammps.engines import engines_on_path

    others = engines_on_path()
    if others:
        print(f"{'engines on PATH':16s} {', '.join(others)} (granwave info --lmp PATH describes one; --lmp PATH runs it)")
    return status


def _scene(args: argparse.Namespace):
    from .scenes import LatticeHooke, LatticeSystem, LatticeWave
    from . import _checks
    from ._checks import choice

    kind = choice("scene", args.scene, ("wave", "hooke"))
    (name,) = _lattice_names(args.lattice, allow_all=False)
    law = _law(args)
    for opt in ("force", "overlap"):
        if getattr(args, opt) is not None:
            raise InputError(f"--{opt}: DEM lattice scenes are confined by --pressure [Pa]")
    from .scenes.lattice import THESIS_SHAPE

    shape = None if args.shape is None else tuple(args.shape)
    if args.layers is not None:
        if shape is not None and shape[-1] != args.layers:
            raise InputError(f"--layers {args.layers} contradicts --shape {' '.join(map(str, shape))} (its last entry)")
        dim = LATTICES[name].dim
        shape = (shape or THESIS_SHAPE[dim])[:-1] + (args.layers,)
    system = LatticeSystem(
        name,
        shape=shape,
        radius=args.radius,
        density=args.density,
        contact=law,
        pressure=args.pressure,
        friction=args.friction,
        timestep=args.timestep,
    )
    if kind == "wave":
        if args.strain is not None:
            raise InputError("--strain applies to the hooke scene")
        kw = {} if args.velocity is None else {"velocity": args.velocity}
        f0 = _checks.source("--source", args.source)
        return LatticeWave(system, duration_factor=args.duration_factor, polarization=args.polarization, wavelet_frequency=f0, **kw)
    if args.polarization != "P":
        raise InputError(f"--polarization {args.polarization} applies to the wave scene; hooke is a P (compression) test")
    if args.velocity is not None:
        raise InputError("--velocity applies to the wave scene")
    if args.source != "kick":
        raise InputError(f"--source {args.source} applies to the wave scene")
    return LatticeHooke(system, strain=args.strain)


def _show_lattice_run(scene, label: str, kind: str, runner, out, as_json: bool) -> int:
    """Run a lattice scene (:func:`granwave.run`, which writes ``result.json``) and print its measured
    speeds (``simulate``, ``run``); a wave scene with ``spectral`` also prints c(f), α(f), Q(f) and the
    cut-off frequency against the exact dispersion."""
    from .api import run
    from .results import format_speeds

    result = run(scene, runner, out)
    rows = result.rows()
    sp = result.spectral
    record = result.record
    if as_json:
        print(json.dumps({"rows": rows, **sp.to_json()} if sp else rows, indent=2, default=_json_default))
        return 0
    pol = getattr(scene, "polarization", "P")
    print(f"granwave {__version__}: {kind} scene, {label}; rel_error against the analytical long-wave "
          f"{'v_P' if pol == 'P' else f'{pol} speed (v_S polarized along ' + 'xyz'[scene.component] + ')'}")
    print(format_speeds(rows))
    if sp:
        lo, hi = sp["band_fraction_of_f_max"]
        print(f"spectral ratio between layer pairs: c(f) within {sp['max_rel_error']:.2e} of the exact omega/k over "
              f"{sp['band'][0] / 1e3:.4g}-{sp['band'][1] / 1e3:.4g} kHz ({lo:.2f}-{hi:.2f} f_max); cut-off "
              f"{sp['cutoff_frequency'] / 1e3:.4g} kHz vs the {sp['cutoff_reference_kind']} {sp['cutoff_reference'] / 1e3:.4g} kHz "
              f"({sp['cutoff_rel_error']:+.2%}); attenuation within its noise at {sp['alpha_within_noise']:.0%} of the band")
    ranks = record["ranks"]
    print(f"run directory {out} ({record['runner']}, {ranks} rank{'s' if ranks > 1 else ''}, {record['steps']} steps, "
          f"dt = {scene.system.time_step.dt:.4g} s, LAMMPS loop {record['loop_s'] or float('nan'):.3g} s)")
    return 0


def _default_out(*parts: str):
    import time as _time
    from pathlib import Path

    return Path("runs") / f"{'_'.join(parts)}_{_time.strftime('%Y%m%d-%H%M%S')}"


def cmd_simulate(args: argparse.Namespace) -> int:
    from pathlib import Path


    scene = _scene(args)
    runner = _runner(args)
    out = Path(args.out) if args.out else _default_out(args.scene, args.lattice)
    if args.spectral and args.scene != "wave":
        raise InputError("--spectral applies to the wave scene")
    if args.spectral:
        import warnings
        from dataclasses import replace

        scene = replace(scene, spectral=True)
        for w in scene.spectral_warnings():
            warnings.warn(w, stacklevel=2)
    return _show_lattice_run(scene, args.lattice, args.scene, runner, out, args.json)


def cmd_validate(args: argparse.Namespace) -> int:
    from ._checks import choice
    from .studies.lattice_validation import SAMPLES, SIZES

    choice("study", args.study, ("lattices",))
    choice("size", args.size, SIZES)
    names = None if args.lattice is None else tuple(choice("lattice", n, SAMPLES) for n in args.lattice)
    return _show_validate(args.size, names, args.workdir, _runner(args), args.plots, args.json)


def _show_validate(size: str, names, workdir, runner, plots, json_file) -> int:
    """Validate the lattices, print the table, write the rows to ``json_file`` (``validate``, ``run``)."""
    from ._atomic import atomic_write_json
    from .studies.lattice_validation import format_table, validate_lattices

    rows = validate_lattices(size, workdir, runner, plots, names)
    print(f"granwave {__version__}: lattice validation, size {size}; rel_error against the analytical long-wave v_P")
    print(format_table(rows))
    if json_file:
        atomic_write_json(json_file, [{k: _finite_or_none(v) for k, v in r.to_dict().items()} for r in rows])
        print(f"rows written to {json_file}")
    return 0


def cmd_pack(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .contact import HertzMindlin
    from .lammps.runners import make_runner
    from .scenes.packing import PackingSpec

    if args.resume:
        from .measure.packing import interrupted_scratch, load_spec_file, prepare_packing

        out = Path(args.resume)
        spec = load_spec_file(out / "spec.json")
        interrupted_scratch(out)
        kind = "binary" if (args.runner or "library") == "library" else args.runner  # a restart needs a fresh process
        result = prepare_packing(spec, out, make_runner(kind, args.ranks, lmp=args.lmp, mpirun=args.mpirun, launcher=args.launcher), resume=True)
        _emit({**result.summary(), "run_dir": str(out), "resumed": True}, args.json)
        return 0

    kw = {}
    if args.radii is not None:
        kw["radii"] = tuple(args.radii)
    if args.aspect is not None:
        kw["aspect"] = tuple(args.aspect)
    if args.uniform:
        if args.radii is None or len(args.radii) != 2:
            raise InputError("--uniform needs --radii R_MIN R_MAX [m]")
        kw["distribution"] = "uniform"
    spec = PackingSpec(n=args.n, pressure=args.pressure, friction=args.friction, prep_friction=args.prep_friction,
                       material=HertzMindlin(args.youngs, args.nu), density=args.density, seed=args.seed,
                       insertion=args.insertion, pressure_control=args.pressure_control, **kw)
    # the input is checked above, before the engine is probed: prepare_packing renders the spec for the engine
    # that runs it (press/berendsen where deform/pressure is missing, granwave's insertion on LAMMPS 2021)
    out = Path(args.out) if args.out else _default_out("pack", str(args.seed))
    return _show_pack(spec, out, _runner(args), args.json)


def _show_pack(spec, out, runner, as_json: bool) -> int:
    """Prepare a packing and print its state beside the thesis' Table 5.5 (``pack``, ``run``)."""
    from .measure.packing import THESIS_TABLE_5_5, prepare_packing

    try:
        result = prepare_packing(spec, out, runner)
    except KeyboardInterrupt:
        print(f"granwave: interrupted; what ran is kept in {out}; continue with: granwave pack --resume {out}", file=sys.stderr)
        return 130
    _emit({**result.summary(), "run_dir": str(out), "thesis_table_5_5": THESIS_TABLE_5_5}, as_json)
    return 0


def cmd_probe(args: argparse.Namespace) -> int:
    from pathlib import Path


    out = Path(args.out) if args.out else Path(args.pack_dir) / f"probe_{args.strain:g}"
    return _show_probe(args.pack_dir, out, args.strain, lambda: _runner(args), args.json)


def _show_probe(pack_dir, out, strain: float, runner, as_json: bool) -> int:
    """Probe a packing and print its moduli (``probe``, ``run``); ``runner`` is made only once the
    directory is known to hold a packing."""
    from pathlib import Path

    from .measure.packing import load_spec
    from .measure.sample import probe_packing

    load_spec(Path(pack_dir))  # a directory without a packing is refused before the engine is looked for
    summary = {**probe_packing(pack_dir, out, strain, runner()).summary(), "run_dir": str(out)}
    if as_json:
        _emit(summary, True)
        return 0
    from .results import format_packing_speeds

    print(format_packing_speeds(summary.pop("rows")))
    _emit(summary, False)
    return 0


def cmd_wave(args: argparse.Namespace) -> int:
    from pathlib import Path


    from . import _checks

    wavelet = args.wavelet
    if args.source is not None:
        if wavelet is not None:
            raise InputError("give --source or --wavelet, not both (--wavelet HZ is --source ricker:HZ)")
        wavelet = _checks.source("--source", args.source)
    tag = "" if args.polarization == "P" else f"_{args.polarization}"
    tag += f"_ricker{wavelet:g}" if wavelet else ""
    out = Path(args.out) if args.out else Path(args.pack_dir) / f"wave{tag}_{args.velocity:g}"
    return _show_wave(args.pack_dir, out, args.velocity, wavelet, lambda: _runner(args), args.json, args.polarization,
                      args.spectral)


def _show_wave(pack_dir, out, velocity: float, wavelet, runner, as_json: bool, polarization: str = "P",
               spectral: bool = False) -> int:
    """Run the packing's wave, print its speeds as a table (or JSON) (``wave``, ``run``)."""
    from pathlib import Path

    from .results import format_packing_speeds
    from .measure.packing import load_spec
    from .measure.sample import wave_packing

    load_spec(Path(pack_dir))  # a directory without a packing is refused before the engine is looked for
    from ._checks import choice

    choice("polarization", polarization, ("P", "S"))
    result = wave_packing(pack_dir, out, velocity, runner(), wavelet_frequency=wavelet, polarization=polarization,
                          spectral=spectral)
    if as_json:
        print(json.dumps({**result.summary(), "run_dir": str(out)}, indent=2, default=_json_default))
        return 0
    rec = result.record
    print(f"long-wave reference: {rec['speed_estimate']:.5g} m/s from {rec['speed_estimate_from']}; "
          f"record {rec['duration_s'] * 1e6:.4g} us = {rec['duration_s'] / rec['lowest_mode_period_s']:.3g} periods of k1")
    print(format_packing_speeds(result.rows()))
    for m in result.modes:
        print(f"mode {m['m']}: f = {m['f'] / 1e3:.4g} kHz, c = {m['c']:.5g} +- {m['c_err']:.2g} m/s, "
              f"{m['periods']:.3g} periods{'' if m['used'] else ' (not in the low-k fit)'}")
    sp = result.spectral
    if sp and sp.get("note"):
        print(f"spectral ratio: {sp['note']}")
    elif sp:
        pv = sp["phase_velocity"]
        print(f"spectral ratio between slabs: c(f) over {sp['band'][0] / 1e3:.4g}-{sp['band'][1] / 1e3:.4g} kHz, "
              f"{min(pv['c']):.4g}-{max(pv['c']):.4g} m/s; cut-off {sp['cutoff_frequency'] / 1e3:.4g} kHz at "
              f"{sp['cutoff_height'] * 1e3:.3g} mm from the bin")
    print(f"run directory {out}")
    return 0


def cmd_study(args: argparse.Namespace) -> int:
    from ._checks import choice

    choice("study", args.study, ("random", "pressure", "size", "calibration"))
    out = args.out or f"runs/study_{args.study}"
    if args.study != "random":
        for opt in ("source", "lab_frequency"):
            if getattr(args, opt) is not None:
                raise InputError(f"--{opt.replace('_', '-')} applies to the random study's spectral analysis, not to {args.study}")
        if args.spectral:
            raise InputError(f"--spectral applies to the random study, not to {args.study}")
    if args.study != "size" and args.shape is not None:
        raise InputError(f"--shape applies to the size study, not to {args.study}")
    if args.study != "calibration":
        for opt in ("nu", "prep_friction"):
            if getattr(args, opt) is not None:
                raise InputError(f"--{opt.replace('_', '-')} applies to the calibration study, not to {args.study}")
    if args.study == "calibration":
        for opt in ("pressures", "protocol", "aspect"):
            if getattr(args, opt) is not None:
                raise InputError(f"--{opt} does not apply to the calibration study (the thesis box at the laboratory's 1.975 bar)")
        if args.n is not None and len(args.n) != 1:
            raise InputError("--n takes one size for the calibration study")
        return _show_calibration(out, args.nu or [0.2, 0.3], args.prep_friction or [0.0, 0.03, 0.1], args.seeds or [1],
                                 args.n[0] if args.n else defaults.PACK_N, args.ranks, args.json, args.plots)
    if args.study == "size":
        for opt in ("pressures", "protocol", "aspect"):
            if getattr(args, opt) is not None:
                raise InputError(f"--{opt} does not apply to the size study (its box is --shape column or cube)")
        if args.n is None:
            raise InputError("--n is required for the size study: the sizes, increasing (e.g. --n 500 2000 8000)")
        return _show_size_study(args.n, out, args.shape or "column", args.seeds or [1], args.ranks, args.json, args.plots)
    if args.n is not None and len(args.n) != 1:
        raise InputError(f"--n takes one size for the {args.study} study, got {' '.join(map(str, args.n))} (several sizes: "
                         "granwave study size)")
    args.n = args.n[0] if args.n else defaults.PACK_N
    if args.study == "pressure":
        if args.pressures is None:
            raise InputError("--pressures is required for the pressure study (e.g. --pressures 2e4 5e4 1e5 2e5 4e5 8e5) [Pa]")
        return _show_pressure_study(args.pressures, out, args.n, args.seeds or [1], args.protocol, args.ranks, args.aspect,
                                    args.json, args.plots)
    for opt in ("pressures", "protocol", "plots"):
        if getattr(args, opt) is not None:
            raise InputError(f"--{opt} applies to the pressure study, not to {args.study}")
    from . import _checks

    source = _checks.source("--source", args.source) if args.source is not None else None
    if (args.source is not None or args.lab_frequency is not None) and not args.spectral:
        raise InputError("--source and --lab-frequency apply to the spectral analysis: add --spectral")
    return _show_study(args.seeds or [1, 2, 3, 4, 5], out, args.n, args.ranks, args.aspect, args.json,
                       spectral=args.spectral, source=source, lab_frequency=args.lab_frequency)


def _show_pressure_study(pressures, out, n: int, seeds, protocols, ranks: int, aspect, json_to, plots) -> int:
    """Run the pressure study, print its exponents and write the rows (``study pressure``)."""
    from ._atomic import atomic_write_json
    from .studies.pressure_study import PROTOCOLS, check_pressures, pressure_study

    check_pressures(pressures)  # before anything runs
    protocols = tuple(protocols or PROTOCOLS)
    s = pressure_study(pressures, out, n=n, seeds=tuple(seeds), protocols=protocols, ranks=ranks, aspect=aspect, plots_dir=plots)
    if json_to == "-":
        print(json.dumps(s, indent=2, default=_json_default))
        return 0
    if json_to:
        atomic_write_json(json_to, s)
    print(f"granwave {__version__}: pressure study, {n} beads, seeds {' '.join(map(str, seeds))}; v ∝ p^n fitted over "
          f"{len(s['pressures'])} pressures")
    print(f"{'protocol':>8} {'method':>16} {'pol':>3} {'n':>8} {'± s.e.':>8}")
    for e in s["exponents_by_method"]:
        print(f"{e['protocol']:>8} {e['method']:>16} {e['polarization']:>3} {e['n']:8.4f} {e['err']:8.4f}")
    lat = s["lattice_fcc_hertz"]
    print(f"Hertz FCC lattice: n_P = {lat['n_P']:.4f}, n_S = {lat['n_S']:.4f} (exact 1/6 = {1 / 6:.4f})")
    print("stage wall times [s]: " + ", ".join(f"{k} {v:.0f}" for k, v in s["stage_wall_s"].items()) + f"; total {s['wall_s']:.0f}")
    if json_to:
        print(f"rows written to {json_to}")
    return 0


def _show_calibration(out, nus, prep_frictions, seeds, n: int, ranks: int, json_to, plots) -> int:
    """Run the calibration scan and print its points and the stated answer (``study calibration``)."""
    from ._atomic import atomic_write_json
    from .studies.calibration import _check, calibration_study

    _check("nu", nus, 0.0, 0.5)
    _check("prep_friction", prep_frictions, 0.0, 2.0)
    s = calibration_study(out, tuple(nus), tuple(prep_frictions), tuple(seeds), n, ranks, plots_dir=plots)
    if json_to == "-":
        print(json.dumps(s, indent=2, default=_json_default))
        return 0
    if json_to:
        atomic_write_json(json_to, s)
    lab = s["lab"]
    print(f"granwave {__version__}: calibration at {s['pressure'] / 1e5:.4g} bar, {n} beads; laboratory psi "
          f"{lab['psi'][0]:g}-{lab['psi'][1]:g}, v_P {lab['v_P'][0]:g}-{lab['v_P'][1]:g} m/s")
    for p in s["points"]:
        print(f"  nu {p['nu']:g}  prep friction {p['prep_friction']:g}  seed {p['seed']}: psi {p['psi']:.4f}  Z {p['Z']:.3f}  "
              + "  ".join(f"{m} {v:.1f}" for m, v in p["v_P"].items()))
    for m, a in s["answers"].items():
        if a.get("inside"):
            print(f"  {m}: inside the laboratory box at " + ", ".join(f"nu {x['nu']:g}/mu0 {x['prep_friction']:g}" for x in a["inside"]))
        elif "closest" in a:
            c = a["closest"]
            print(f"  {m}: no scanned point inside; closest nu {c['nu']:g}, mu0 {c['prep_friction']:g}: {c['v']:.1f} m/s at psi "
                  f"{c['psi']:.4f}, {c['gap']:.0f} m/s {c['side']} the band; dv/dnu {s['sensitivity'][m]['dv_dnu']:.3g}, "
                  f"dv/dpsi {s['sensitivity'][m]['dv_dpsi']:.3g} m/s")
    return 0


def _show_size_study(sizes, out, shape: str, seeds, ranks: int, json_to, plots) -> int:
    """Run the size study, print per method its speeds against N, the extrapolation and the cost (``study size``)."""
    from pathlib import Path

    from ._atomic import atomic_write_json
    from ._checks import choice
    from .studies.size_study import SHAPES, check_sizes, size_study

    check_sizes(sizes)
    choice("shape", shape, SHAPES)
    s = size_study(sizes, out, shape, tuple(seeds), ranks, plots_dir=plots)
    if json_to == "-":
        print(json.dumps({k: v for k, v in s.items() if k != "samples"}, indent=2, default=_json_default))
        return 0
    if json_to:
        atomic_write_json(json_to, s)
    print(f"granwave {__version__}: size study, {shape} samples of {' '.join(map(str, s['sizes']))} beads, seeds "
          f"{' '.join(map(str, seeds))}; mean ± std over seeds [m/s], large-N value by the better of v_inf + a/L and v_inf + a/N")
    for k, e in s["extrapolated"].items():
        vals = "  ".join(f"{r['v']:.1f}±{r['spread']:.1f}" if math.isfinite(r["spread"]) else f"{r['v']:.1f}"
                         for r in s["rows"] if f"{r['method']} {r['polarization']}" == k)
        print(f"  {k:22s} {vals}   -> {e['value']:.1f} ± {e['err']:.2g} ({e['form']})")
    for st, c in s["cost"].items():
        print(f"  cost {st:8s}: steps ∝ N^{c['steps_exponent']:.2f}, wall ∝ N^{c['wall_exponent']:.2f}; bead-steps/s "
              f"{min(c['bead_steps_per_s']):.3g}-{max(c['bead_steps_per_s']):.3g}")
    print(f"rows in {Path(out) / 'size.json'}" + (f"; size.png in {plots}" if plots else ""))
    return 0


def _show_study(seeds, out, n: int, ranks: int, aspect, as_json, spectral: bool = False, source: float | None = None,
                lab_frequency=None) -> int:
    """Run the random ensemble study and print its summary (``study random``, ``run``)."""
    from pathlib import Path

    from .studies.random_study import random_study

    if not all(isinstance(x, int) and not isinstance(x, bool) for x in seeds) or len(set(seeds)) != len(seeds):
        raise InputError(f"seeds must be distinct integers, got {seeds!r}")
    s = random_study(seeds, out, n=n, ranks=ranks, aspect=aspect, spectral=spectral, source=source, lab_frequency=lab_frequency)
    if as_json and as_json != "-":
        from ._atomic import atomic_write_json

        atomic_write_json(as_json, {k: v for k, v in s.items() if k != "samples"})
        print(f"summary written to {as_json}")
    elif as_json:
        print(json.dumps({k: v for k, v in s.items() if k != "samples"}, indent=2, default=_json_default))
    else:
        print((Path(out) / "summary.md").read_text())
    return 0


def _single_deck(sf, dialect: str = "lammps"):
    from .scenefile import single_deck

    return single_deck(sf, dialect)


def cmd_deck(args: argparse.Namespace) -> int:
    from ._atomic import atomic_write_text
    from .scenefile import load_scene

    from ._checks import output_folder

    job_opts = ("nodes", "ntasks_per_node", "time", "partition", "account")
    if args.job is None:
        given = [o for o in job_opts if getattr(args, o) is not None]
        if given:
            raise InputError(f"--{given[0].replace('_', '-')} applies to a batch job: add --job slurm")
        deck = _single_deck(load_scene(args.scene_file))
        output_folder("-o", args.output)
        atomic_write_text(args.output, deck.text)
        print(f"deck written to {args.output} ({deck.steps} steps, dt = {deck.timestep:.6g} s)")
        return 0
    return _write_job(args)


def _write_job(args: argparse.Namespace) -> int:
    """``deck SCENE.toml -o DIR --job slurm``: the scene's decks staged under DIR/run, job.json and job.sh."""
    import shutil
    from pathlib import Path

    from ._checks import choice
    from .lammps.engines import default_binary, probe_binary
    from .lammps.jobs import SCHEDULERS, SlurmOptions, write_job
    from .scenefile import load_scene
    from .measure.jobs import JOB_SCENES, job_stages

    choice("--job", args.job, SCHEDULERS)
    missing = [o for o in ("nodes", "ntasks_per_node", "time") if getattr(args, o) is None]
    if missing:
        raise InputError(f"--job {args.job} needs {', '.join('--' + m.replace('_', '-') for m in missing)} "
                         "(e.g. --nodes 2 --ntasks-per-node 64 --time 12:00:00)")
    opts = SlurmOptions(args.nodes, args.ntasks_per_node, args.time, args.partition, args.account)
    sf = load_scene(args.scene_file)
    if sf.scene not in JOB_SCENES:
        raise InputError(f"scene {sf.scene!r} has no batch job: --job applies to {', '.join(JOB_SCENES)} (a study runs "
                         "many scenes; write one job per scene)")
    engine = probe_binary(args.lmp or sf.run.get("lmp") or default_binary())
    job = Path(args.output).resolve()
    if job.exists() and any(job.iterdir()):
        raise InputError(f"-o {job}: the job directory must be new or empty")
    stages = job_stages(sf, job / "run", engine)
    name = f"granwave-{sf.label or sf.scene}"
    meta = {"scene": sf.scene, "scene_file": str(Path(args.scene_file).resolve())}
    if "pack_dir" in sf.objects.get("settings", {}):
        meta["pack_dir"] = str(Path(sf.objects["settings"]["pack_dir"]).resolve())
    script = write_job(stages, job, opts, name, engine, meta)
    shutil.copyfile(args.scene_file, job / "scene.toml")
    print(f"job written to {job}: {len(stages)} stage{'s' if len(stages) != 1 else ''}, {opts.ntasks} ranks on {opts.nodes} "
          f"node{'s' if opts.nodes > 1 else ''}; submit with `cd {job} && sbatch job.sh` (or run it here: bash {script})")
    return 0


def cmd_examples(args: argparse.Namespace) -> int:
    from .scenefile import EXAMPLES_DIR

    files = sorted(EXAMPLES_DIR.glob("*.toml"))
    if args.name is None:
        for f in files:
            print(f"{f.stem:20s} {f}")
        return 0
    from ._checks import choice

    name = choice("example", args.name, [f.stem for f in files])
    print((EXAMPLES_DIR / f"{name}.toml").read_text(), end="")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    """A scene file runs through the same path as its command (``simulate``, ``pack``, ``probe``,
    ``wave``, ``validate``, ``study``): same defaults, same output."""
    from pathlib import Path

    from .lammps.runners import make_runner
    from .scenefile import load_scene

    sf = load_scene(args.scene_file)
    run = sf.run
    out = Path(args.out or run.get("out") or _default_out(sf.label or sf.scene))
    ranks = run.get("ranks", 2)
    kind = run.get("runner", "binary" if sf.scene in ("probe", "wave") or "lmp" in run else "library")
    engine = {"lmp": run.get("lmp"), "mpirun": run.get("mpirun"), "launcher": run.get("launcher", "mpirun")}
    return _run_scene(sf, out, lambda: make_runner(kind, ranks, **engine), args.json, ranks)


def _run_scene(sf, out, make, as_json: bool, ranks: int = 2) -> int:
    """The path of a parsed scene file's command into ``out``, with the runner ``make()`` builds
    (``run``; ``analyse`` with the runner that adopts a batch job's runs)."""
    st = sf.objects.get("settings", {})
    if sf.scene in ("lattice-wave", "lattice-hooke"):
        from .measure.jobs import scene_of

        scene = scene_of(sf)
        return _show_lattice_run(scene, scene.name, sf.scene.removeprefix("lattice-"), make(), out, as_json)
    if sf.scene == "pack":
        return _show_pack(sf.objects["scene"], out, make(), as_json)
    if sf.scene == "probe":
        return _show_probe(st["pack_dir"], out, st.get("strain", defaults.PROBE_STRAIN), make, as_json)
    if sf.scene == "wave":
        return _show_wave(st["pack_dir"], out, st.get("velocity", defaults.WAVE_KICK), st.get("wavelet_frequency"),
                          make, as_json, st.get("polarization", "P"))
    if sf.scene == "validate-lattices":
        from ._checks import choice
        from .studies.lattice_validation import SAMPLES, SIZES

        size = choice("size", st.get("size", "small"), SIZES)
        names = tuple(choice("lattice", n, SAMPLES) for n in st.get("lattices", list(SAMPLES)))
        return _show_validate(size, names, out, make(), None, out / "rows.json" if as_json else None)
    # study-random
    return _show_study(st.get("seeds", [1, 2, 3, 4, 5]), out, st.get("n", defaults.PACK_N), ranks, st.get("aspect"), "-" if as_json else None)


def cmd_analyse(args: argparse.Namespace) -> int:
    """The analysis of a batch job's finished runs (``granwave deck ... --job``): the scene's usual
    path, its runs adopted from the job directory instead of run."""
    from pathlib import Path

    from .lammps.jobs import AdoptRunner
    from .scenefile import load_scene

    job = Path(args.job_dir)
    meta_path = job / "job.json"
    if not meta_path.exists():
        raise InputError(f"{job} holds no job.json: write a job with `granwave deck SCENE.toml -o DIR --job slurm`")
    meta = json.loads(meta_path.read_text(encoding="utf-8"))
    sf = load_scene(job / "scene.toml")
    if meta.get("pack_dir"):  # the packing the job's decks were written from, wherever the job runs from
        sf.objects["settings"] = {**sf.objects["settings"], "pack_dir": meta["pack_dir"]}
    return _run_scene(sf, job / "run", lambda: AdoptRunner(meta.get("lmp")), args.json)


def cmd_decks(args: argparse.Namespace) -> int:
    from .scenes.reference_decks import stale_reference_decks, write_reference_decks

    if args.check:
        stale = stale_reference_decks(args.dir)
        if stale:
            print(f"stale decks in {args.dir}: {', '.join(stale)}; run `granwave decks` to regenerate", file=sys.stderr)
            return 1
        print(f"all reference decks in {args.dir} are current")
        return 0
    for p in write_reference_decks(args.dir):
        print(p)
    return 0


COMMANDS = {
    "info": cmd_info,
    "theory": cmd_theory,
    "dispersion": cmd_dispersion,
    "simulate": cmd_simulate,
    "validate": cmd_validate,
    "pack": cmd_pack,
    "probe": cmd_probe,
    "wave": cmd_wave,
    "study": cmd_study,
    "run": cmd_run,
    "deck": cmd_deck,
    "analyse": cmd_analyse,
    "examples": cmd_examples,
    "decks": cmd_decks,
}


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``granwave`` command; returns the exit status."""
    import warnings

    ap = _parser()
    args = ap.parse_args(argv)
    seen: set[str] = set()

    def show(message, category, filename, lineno, file=None, line=None):
        """A warning as one line, when it happens (before the long run it concerns), each text once."""
        msg = str(message)
        if issubclass(category, UserWarning) and msg not in seen:
            seen.add(msg)
            print(f"granwave: warning: {msg}", file=sys.stderr, flush=True)

    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = show
        return _dispatch(args)


_OPTION_OF = {"poisson_ratio": "--nu", "youngs_modulus": "--E", "k_n": "--kn", "k_t": "--kt", "radius": "--radius",
              "density": "--density", "pressure": "--pressure", "friction": "--friction", "timestep": "--timestep",
              "velocity": "--velocity", "strain": "--strain", "duration_factor": "--duration-factor", "n": "--n",
              "seed": "--seed", "prep_friction": "--prep-friction", "n_layers": "--layers", "insertion": "--insertion",
              "pressure_control": "--servo", "polarization": "--polarization"}
"""Parameter names in the library's messages → the option a command-line user typed."""


def _in_user_terms(message: str, command: str) -> str:
    """The message with a leading library parameter name replaced by its command-line option."""
    if command in ("run", "deck"):  # scene files use the library's key names
        return message
    head, sep, rest = message.partition(" ")
    bare = head.split("[")[0]
    return f"{_OPTION_OF[bare]}{head[len(bare):]}{sep}{rest}" if bare in _OPTION_OF else message


def _dispatch(args: argparse.Namespace) -> int:
    try:
        return COMMANDS[args.command](args)
    except InputError as exc:
        if args.debug:
            traceback.print_exc()
        print(f"granwave: error: {_in_user_terms(str(exc), args.command)}", file=sys.stderr)
        return 2
    except GranwaveError as exc:
        if args.debug:
            traceback.print_exc()
        print(f"granwave: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("granwave: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`
        sys.stderr.close()
        return 0
    except OSError as exc:  # a file that cannot be written or read
        if args.debug:
            traceback.print_exc()
        print(f"granwave: error: {exc.strerror or exc}{f': {exc.filename}' if exc.filename else ''}", file=sys.stderr)
        return 1
    except Exception as exc:  # a bug: say so, without a traceback unless asked
        if args.debug:
            traceback.print_exc()
        print(f"granwave: internal error: {type(exc).__name__}: {exc} (run with --debug for the traceback, and please "
              "report it)", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
