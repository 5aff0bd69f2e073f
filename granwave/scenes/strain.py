"""The strain-probe case, shared by packings and periodic lattices.

A case applies one small homogeneous strain to a fully periodic sample at
rest and measures the stress once the sample has come back to rest. The
strain must reach *every* contact spring: ``gran/hertz/history`` (and the
other history styles) build the tangential spring from relative velocities
integrated over steps, so a strain applied by ``change_box ... remap``
(an instantaneous jump of positions) loads the normal springs only and
leaves each tangential spring as it was (measured: the remap probe of a
Hertz–Mindlin FCC crystal returns the frictionless C33).

Here the strain is an affine *velocity* field held for ``ramp_steps``:

1. ramp: all particles get the affine velocity v = ε̇ (x − x_c) of the
   case (ε̇ = ±ε / (ramp_steps Δt)) and the continuum's spin ω = ½ ∇ × v
   (zero for normal strains), integrated with forces
   held (``fix nve/noforce``) while ``fix deform ... erate ... remap v``
   moves the box at the same rate. Periodic images then move with the box
   velocity, so every contact, across the boundary too, sees its affine
   relative velocity, and its springs, normal and tangential, take the
   affine increment exactly. The stress at the end of the ramp (forces
   re-evaluated by ``run 0`` at the final box) is the affine, unrelaxed
   response, with particles turned with the continuum;
2. relax: velocities zeroed, box held, ``nve/sphere`` with translational
   and rotational viscous damping until the kinetic energy (translational
   plus rotational) averaged over ``check_every`` steps is below
   ``ke_tol``, after at least ``min_steps``.

Strain conventions: normal cases ``x+`` ... are compressive (the length
shrinks by 1 − ε), shear cases ``xy+`` ... are tilts by +γ L⊥ (LAMMPS' xy
tilt: u_x = γ y; xz: u_x = γ z; yz: u_y = γ z), engineering shear strain.
The stresses printed are LAMMPS' virial pressure tensor (compressive
positive) in Pa: xx yy zz xy xz yz.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import _checks
from ..errors import InputError
from ..lammps.deck import DeckBuilder, num

__all__ = ["AXES", "SHEARS", "CASES", "STRAIN_CASES", "RelaxCriterion", "write_strain_case", "result_line",
           "liggghts_shear_refusal"]

AXES = ("x", "y", "z")
SHEARS = ("xy", "xz", "yz")
CASES = ("ref",) + tuple(f"{a}{s}" for a in AXES + SHEARS for s in ("+", "-"))
"""The unstrained reference, then ± each normal strain and each shear."""
STRAIN_CASES = CASES[1:]

# shear plane -> (moving component, gradient axis)
_TILT = {"xy": ("x", "y"), "xz": ("x", "z"), "yz": ("y", "z")}


@dataclass(frozen=True)
class RelaxCriterion:
    """How a case comes back to rest: ``damping`` γ [kg/s] of ``fix viscous``,
    ``rot_damping`` [kg m²/s] of ``fix viscous/sphere`` (None: no rotational
    degrees of freedom), ``ke_tol`` [J] on the mean kinetic energy over
    ``check_every`` steps, at least ``min_steps`` and at most ``max_steps``; ``damping_time``
    [s]: m̄/γ, the drag time of a zero-temperature ``fix langevin ... omega yes`` that replaces
    both viscous fixes on LAMMPS 2021 (no ``fix viscous/sphere``; the rest state does not depend on
    how it is reached)."""

    damping: float
    ke_tol: float
    rot_damping: float | None = None
    min_steps: int = 2000
    check_every: int = 500
    max_steps: int = 400_000
    damping_time: float | None = None

    def __post_init__(self) -> None:
        _checks.positive("damping", self.damping, "kg/s")
        if self.rot_damping is not None:
            _checks.positive("rot_damping", self.rot_damping, "kg m^2/s")
        _checks.positive("ke_tol", self.ke_tol, "J")
        _checks.positive_int("check_every", self.check_every)
        _checks.positive_int("min_steps", self.min_steps, 1)
        _checks.positive_int("max_steps", self.max_steps, 1000)



def run_until(b: DeckBuilder, flag: str, steps: int, chunks: int, stage: str = "relax", counter: str = "chunk") -> None:
    """LIGGGHTS' stand-in for ``fix halt ... continue`` (it has none): at most ``chunks`` runs of ``steps``
    each (set-up skipped: ``pre no``), left by ``jump`` once the equal-style variable ``flag`` exceeds 0.5;
    labels ``{stage}_loop`` and ``{stage}_done``, loop variable ``counter``."""
    b.cmd("variable", f"{counter} loop", str(chunks))
    b.cmd("label", f"{stage}_loop")
    b.cmd("run", str(steps), "pre no post no")
    b.cmd("if", f'"${{{flag}}} > 0.5"', "then", f'"jump SELF {stage}_done"')
    b.cmd("next", counter)
    b.cmd("jump", f"SELF {stage}_loop")
    b.cmd("label", f"{stage}_done")

def write_strain_case(b: DeckBuilder, case: str, strain: float, ramp_steps: int, timestep: float,
                      relax: RelaxCriterion, result_file: str, contact_damping=None) -> None:
    """Write the ramp, the relaxation and the result line of ``case`` into ``b``; the
    sample (atoms, contacts, ``timestep``, ``comm_modify vel yes``) must already be set
    up and at rest. ``ref`` skips the ramp.

    LIGGGHTS 3.8 (``b.dialect``): no ``fix viscous/sphere``, no ``fix halt``, no ``$(...)``. Spins
    are relaxed by the contacts' own damping, which ``contact_damping(b)`` (a callable) switches on
    for the relaxation (``fix viscous`` still damps translations); the relaxation runs in chunks of
    ``check_every`` steps, left by ``jump`` at rest; the result lines come from equal-style
    variables (15 significant digits)."""
    liggghts = b.dialect == "liggghts"
    if case not in CASES:
        raise InputError(f"unknown probe case {case!r}; valid choices: {', '.join(CASES)}")
    _checks.in_open_interval("strain", strain, 0.0, 1e-2)
    _checks.positive_int("ramp_steps", ramp_steps, 1)
    spheres = relax.rot_damping is not None
    b.cmd("compute", "pv all pressure", "thermo_temp" if liggghts else "NULL", "virial")
    if spheres:
        b.cmd("compute", "erot all erotate/sphere")
        b.cmd("variable", "kin", "equal", '"ke + c_erot"')
        b.needs("compute", "erotate/sphere")
    else:
        b.cmd("variable", "kin", "equal", "ke")
    # LAMMPS 2021 and LIGGGHTS evaluate a variable's compute between runs only if the thermo output made it current
    extra = " v_kin" if b.dialect in ("lammps-2021", "liggghts") else ""
    b.cmd("thermo_style", f"custom step ke c_pv[1] c_pv[2] c_pv[3] c_pv[4] c_pv[5] c_pv[6]{extra}")
    b.cmd("thermo_modify", "norm no flush yes")
    if liggghts:
        for i, c in enumerate(("sxx", "syy", "szz", "sxy", "sxz", "syz")):
            b.cmd("variable", c, "equal", f"c_pv[{i + 1}]")
        b.cmd("variable", "step_now equal step")
    b.cmd("velocity", "all set 0.0 0.0 0.0 units box")
    if spheres:
        b.cmd("set", "group all omegax 0.0 omegay 0.0 omegaz 0.0" if liggghts else "group all omega 0.0 0.0 0.0")
    if case != "ref":
        comp, sign = case[:-1], (1.0 if case[-1] == "+" else -1.0)
        duration = ramp_steps * timestep
        b.section(f"ramp: affine strain of case {case} as a velocity field over {ramp_steps} steps, forces held")
        if comp in AXES:
            rate = -sign * strain / duration  # compressive +: the length shrinks by (1 - strain)
            moving = grad = comp
        else:
            rate = sign * strain / duration  # engineering shear rate: the tilt grows by rate * L_perp * t
            moving, grad = _TILT[comp]
            b.cmd("change_box", "all triclinic")
        b.cmd("variable", "aff", "atom", f'"{num(rate)} * ({grad} - ({grad}lo + 0.5 * l{grad}))"')
        vel = ["NULL", "NULL", "NULL"]
        vel[AXES.index(moving)] = "v_aff"
        b.cmd("fix", "strain all deform 1", comp, "erate", num(rate), "remap v")
        b.cmd("velocity", "all set", *vel, "units box")
        if spheres and comp in SHEARS:
            # particles turn with the continuum, ω = ½ curl v: xy -> ω_z = -rate/2, xz -> ω_y = +rate/2,
            # yz -> ω_x = -rate/2; otherwise the affine state carries unbalanced torques and an
            # asymmetric stress (the relaxation then turns them)
            spin = {"xy": (0.0, 0.0, -0.5 * rate), "xz": (0.0, 0.5 * rate, 0.0), "yz": (-0.5 * rate, 0.0, 0.0)}[comp]
            if liggghts:
                b.cmd("set", "group all", *(f"omega{a} {num(w)}" for a, w in zip("xyz", spin)))
            else:
                b.cmd("set", "group all omega", *(num(w) for w in spin))
        b.cmd("fix", "move all nve/noforce")
        b.needs("fix", "nve/noforce").needs("fix", "deform")
        b.cmd("thermo", str(ramp_steps))
        b.cmd("run", str(ramp_steps))
        b.cmd("unfix", "strain").cmd("unfix", "move")
        b.cmd("velocity", "all set 0.0 0.0 0.0 units box")
        b.comment("fix deform sets the box after a step's forces: run 0 evaluates the stress at the final box and positions")
        b.comment("(a setup force call does not advance the contact history)")
        b.cmd("run", "0 post no")
        b.cmd("print", f'"{case} affine {_stress_fields(liggghts)}"', "file", result_file, "screen no")
    b.section("relax at the strained box until at rest")
    b.cmd("fix", "integrate all", "nve/sphere" if spheres else "nve")
    b.needs("fix", "nve/sphere" if spheres else "nve")
    if liggghts:
        b.cmd("fix", "damp all viscous", num(relax.damping))
        b.needs("fix", "viscous")
        if spheres:
            if contact_damping is None:
                raise InputError("LIGGGHTS has no fix viscous/sphere: the relaxation of spheres needs contact damping")
            b.comment("no fix viscous/sphere here: the contacts' damping relaxes the spins during this stage")
            contact_damping(b)
    elif spheres and b.dialect == "lammps-2021":
        if relax.damping_time is None:
            raise InputError("LAMMPS 2021 has no fix viscous/sphere: the relaxation needs a damping_time for fix langevin")
        b.comment(f"no fix viscous/sphere here: a zero-temperature langevin drags velocities and spins over {relax.damping_time:.4g} s")
        b.cmd("fix", "damp all langevin 0.0 0.0", num(relax.damping_time), "4242 omega yes")
        b.needs("fix", "langevin")
    else:
        b.cmd("fix", "damp all viscous", num(relax.damping))
        b.needs("fix", "viscous")
        if spheres:
            b.cmd("fix", "damp_rot all viscous/sphere", num(relax.rot_damping))
            b.needs("fix", "viscous/sphere")
    n = relax.check_every
    b.cmd("thermo", str(n))
    b.comment(f"rest: kinetic energy averaged over {n} steps below {relax.ke_tol:.4g} J, after at least {relax.min_steps} steps")
    b.cmd("fix", "kewin all ave/time 1", str(n), str(n), "v_kin")
    b.cmd("variable", "at_rest", "equal", f'"(f_kewin < {num(relax.ke_tol)}) && (step >= {relax.min_steps})"')
    if liggghts:
        chunks = -(-relax.max_steps // n)
        b.comment(f"no fix halt: at most {chunks} chunks of {n} steps, left by jump once at rest")
        b.comment("a set-up run first: the chunks skip their set-up (pre no), and the virial must be tallied from the start")
        b.cmd("run", "0 post no")
        run_until(b, "at_rest", n, chunks)
        b.needs("fix", "ave/time")
    else:
        b.cmd("fix", "rest all halt", str(n), "v_at_rest > 0.5 error continue message yes")
        b.needs("fix", "halt").needs("fix", "ave/time")
        b.cmd("run", str(relax.max_steps))
    b.cmd("print", f'"{case} relaxed {_stress_fields(liggghts)}"', "append" if case != "ref" else "file", result_file, "screen no")


def _stress_fields(liggghts: bool = False) -> str:
    if liggghts:  # LIGGGHTS has no $(...): equal-style variables, 15 significant digits
        return "step ${step_now} ke ${kin} sxx ${sxx} syy ${syy} szz ${szz} sxy ${sxy} sxz ${sxz} syz ${syz}"
    return ("step $(step) ke $(v_kin:%.6g) sxx $(c_pv[1]:%.15g) syy $(c_pv[2]:%.15g) szz $(c_pv[3]:%.15g) "
            "sxy $(c_pv[4]:%.15g) sxz $(c_pv[5]:%.15g) syz $(c_pv[6]:%.15g)")


def result_line() -> str:
    """The regular expression of one result line: case, stage (affine|relaxed), step, ke, six stresses."""
    return r"^(\S+) (affine|relaxed) step (\d+) ke (\S+) sxx (\S+) syy (\S+) szz (\S+) sxy (\S+) sxz (\S+) syz (\S+)$"


def liggghts_shear_refusal(cases) -> str:
    """Why LIGGGHTS 3.8 cannot run the shear cases ``cases``: their tilt needs a triclinic box, and the
    LIGGGHTS-PUBLIC 3.8.0 release (Debian's ``liggghts`` 3.8.0+repack1) constructs its Domain with
    ``prd_lamda = 0.0`` (``src/domain.cpp`` line 144; it is never set again, and upstream set it to 1.0
    only after the release, CFDEMproject/LIGGGHTS-PUBLIC commit 1945ea49, 2020). In a triclinic box
    ``Comm::setup`` divides the ghost cut-off by it (``src/comm.cpp`` lines 487 and 530-532: ``maxneed``
    becomes INT_MIN + 1), so no swap is set up and no ghost atom is sent, with any ``communicate cutoff``,
    order of commands or way of making the box (``change_box all triclinic``, a ``prism`` region, a tilted
    data file); ``Domain::pbc`` wraps by the same zero period (``src/domain.cpp`` line 548). Every contact
    across the periods is lost (measured: Nghost 0, a 4^3 sc sample keeps 3/4 of its pressure). No input
    can set it, and an orthogonal box imposes no mean shear strain, so the shear columns cannot be probed
    on this build (validation/engines/README.md)."""
    return (f"the shear probe case(s) {', '.join(cases)} need a triclinic box, and LIGGGHTS-PUBLIC 3.8.0 communicates no "
            "ghost atoms in one (its Domain sets prd_lamda = 0, src/domain.cpp:144, which Comm::setup divides the ghost "
            "cut-off by, src/comm.cpp:530: every contact across the periods is lost; no input sets it, fixed upstream "
            "only after 3.8.0); the wheel (LAMMPS 22 Jul 2025, the default) and LAMMPS 2021 (--lmp /usr/bin/lmp) run them")
