"""The renderer of LIGGGHTS-PUBLIC 3.8 (Debian's ``liggghts``; the ``liggghts`` dialect): every
substitution that engine needs and every refusal of what it cannot express, in one place.

What it renders otherwise than LAMMPS:

- granular atoms (``atom_style granular``, ``newton off``, ``communicate single vel yes``,
  ``hard_particles yes`` for SI stiffnesses); materials as ``fix property/global`` tables;
  Hertz–Mindlin as ``pair gran model hertz`` (from E, ν, restitution 1: undamped), linear contacts as
  ``model hooke/stiffness``, the preparation's ``gran/hertz/history`` as ``model hertz/stiffness`` with
  the same Kn, Kt, gamma_n (the same force law);
- no ``fix halt``: loops of runs left by ``jump`` once the criterion holds (:meth:`Liggghts.run_until`),
  the energy guard left to the runner (:attr:`runner_guards`);
- no ``fix viscous/sphere``: the contacts' damping relaxes spins during a relaxation;
- no ``fix ave/chunk``: one particle per layer (a lattice), ``fix ave/spatial`` (a packing's slabs);
- no ``$(...)``: equal-style variables in printed lines (15 significant digits);
- no bonds: a spring lattice runs as preloaded one-sided contacts of the same k_n
  (:meth:`granwave.scenes.lattice.LatticeSystem.as_preloaded_contacts`).

What it refuses: a spring lattice asked directly, the 2D shear wave that turns disks (``fix nve/sphere
disc``), the stressed fcc's stress check, the shear probe cases (a triclinic box loses every periodic
contact in 3.8.0: :func:`shear_refusal`), a deposit and its join (rendered for the wheel only), the
granular contact law (no ``pair_style granular``: :meth:`Liggghts.granular_refusal` names its closest models).
"""

from __future__ import annotations

import math
from dataclasses import replace

from ..._log import warn
from ...errors import EngineError, InputError
from ...io.packing_lines import stage4_line, stage5_line, stage_mark
from ..deck import Deck, DeckBuilder, Guard, num
from .lammps import Lammps
from .packing_wave import FORCES_DUMP, INITIAL_DUMP, PARTICLE_DUMP_LINE, slab_frames

__all__ = ["Liggghts", "RELAX_RESTITUTION", "shear_refusal"]

RELAX_RESTITUTION = 0.5
"""The restitution coefficient the contacts get while a probe settles and relaxes (there is no ``fix
viscous/sphere``): their tangential damping relaxes the spins; the rest state does not depend on how
it is reached, and the ramp (forces held) and the affine stress are undamped."""

SHEARS = ("xy", "xz", "yz")


def shear_refusal(cases) -> str:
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


class Liggghts(Lammps):
    """LIGGGHTS-PUBLIC 3.8."""

    dialect = "liggghts"
    engine_name = "LIGGGHTS"
    header_note = "Dialect: liggghts (rendered for LIGGGHTS 3.8)"
    contact_state_refusal = ("the contact network reads a LAMMPS restart of gran/hertz/history through compute pair/local; "
                             "LIGGGHTS 3.8 can read neither (the wheel, LAMMPS 22 Jul 2025, the default, runs it)")
    log_incomplete = None  # its log ends with its last run's "Loop time of" line, no "Total wall time"
    runner_guards = True
    pressure_temperature = "thermo_temp"
    thermo_kin = " v_kin"
    zero_spins = "group all omegax 0.0 omegay 0.0 omegaz 0.0"
    restart_refusal = "granwave starts every LIGGGHTS probe and wave there (the stored tangential history is not carried)"
    renders_deposit = False
    relax_refusal = ("a packing is relaxed again by granwave's LAMMPS stage 5 only; LIGGGHTS 3.8 is not rendered for it: "
                     "run it on the wheel (default) or LAMMPS 2021 (--lmp /usr/bin/lmp)")

    # ------------------------------------------------------------------ scenes as LIGGGHTS runs them
    def lattice_system(self, system):
        """A spring lattice as preloaded one-sided contacts (no bond styles here); others as they are."""
        return system.as_preloaded_contacts() if system.spring else system

    def adapt_lattice_scene(self, scene):
        """A spring lattice's scene on its preloaded contacts, labelled as the spring lattice."""
        return scene.on_system(self.lattice_system(scene.system)) if scene.system.spring else scene

    def probe_case_refusal(self, cases) -> str | None:
        shears = [c for c in cases if c.rstrip("+-") in SHEARS]
        return shear_refusal(shears) if shears else None

    def adapt_lattice_probe(self, scene):
        """The periodic probe without its shear cases (refused where it has no other)."""
        scene = self.adapt_lattice_scene(scene)
        why = self.probe_case_refusal(scene.cases)
        if why is None:
            return scene
        normal = tuple(c for c in scene.cases if c.rstrip("+-") not in SHEARS)
        if not normal:
            raise EngineError(why)
        warn(why + "; the normal cases run")
        return replace(scene, cases=normal)

    # ------------------------------------------------------------------ refusals
    def granular_refusal(self, law) -> str | None:
        """No ``pair_style granular`` here: the refusal names LIGGGHTS' closest models."""
        return (f"LIGGGHTS 3.8 has no pair_style granular (the granular contact law: {law.describe()}); its closest is "
                "pair gran model hertz tangential history (Mindlin's k_t = 8G*a, its history not rescaled on unloading: "
                "tangential mindlin) with rolling_friction epsd2 (a rolling spring k_r = k_t R*^2, rolling sds at its "
                "usual scale) or cdt (a constant rolling torque, no spring), and no twisting resistance; run the law on "
                "LAMMPS (the wheel or LAMMPS 2021), or choose contact 'hertz' here")

    def refuse_lattice(self, system, scene: str, polarization: str = "P") -> None:
        """The granular law, the stressed fcc's stress check, a spring lattice asked directly, the 2D shear
        wave that turns disks."""
        super().refuse_lattice(system, scene, polarization)
        if system.stress is not None:
            raise EngineError(f"the {scene} scene of the stressed (anisotropic) fcc lattice checks the engine's stress with "
                              "compute stress/atom and fix ave/time, which granwave renders for LAMMPS only")
        if system.spring:
            raise EngineError(f"the {scene} scene of the {system.lattice} spring lattice needs tension-capable springs (atom_style "
                              "bond, bond_style harmonic, create_bonds), which LIGGGHTS 3.8 lacks (LAMMPS has them); granwave.run "
                              "renders them there as preloaded contacts (granwave.scenes.lattice.spring_as_contacts)")
        if polarization != "P" and system.dim == 2 and system.frictional:
            raise EngineError(f"the {polarization} wave of the 2D {system.lattice} lattice turns its disks: it needs fix nve/sphere "
                              "disc (the disk's inertia), which LIGGGHTS 3.8 lacks (LAMMPS has it)")

    def substitutions(self, system) -> list[str]:
        out = super().substitutions(system)
        if system.dim == 2 and system.frictional:
            out.append("2D disks integrated by LIGGGHTS' fix nve/sphere (sphere inertia 2/5 m r^2; it has no disc option); "
                       "the P wave along the layer axis does not turn the particles")
        return out

    def hooke_substitutions(self, system) -> list[str]:
        return self.substitutions(system) + ["fix halt: a loop of runs left by jump"]

    def probe_substitutions(self, system) -> list[str]:
        return self.substitutions(system) + [
            "fix halt: a loop of runs left by jump",
            f"fix viscous/sphere: contact damping (restitution {RELAX_RESTITUTION:g}) during the relaxation only"]

    # ------------------------------------------------------------------ the sample
    def _atom_style(self, b: DeckBuilder, spring: bool) -> None:
        b.comment("LIGGGHTS: granular atoms, no newton (contact history), velocities in the ghost atoms, stiff SI particles")
        b.cmd("atom_style", "granular")
        b.cmd("atom_modify", "map array")
        b.cmd("newton", "off")
        b.cmd("communicate", "single vel yes")
        b.cmd("hard_particles", "yes")

    def _layer_index(self, b: DeckBuilder, lay) -> None:
        """None: the probe particles are written, no per-layer average."""

    def integrator(self, system) -> str:
        return "nve/sphere" if system.frictional else "nve"

    def _granular_contacts(self, b: DeckBuilder, system) -> None:
        """Hertz–Mindlin: ``pair gran model hertz tangential history`` from E, ν, the friction coefficient
        and a restitution coefficient of 1 (no damping: an elastic run); its stiffnesses are those of
        ``gran/hertz/history`` with Kn = (4/3)E*, Kt = 8G*. Hooke: ``model hooke/stiffness`` with ``kn``,
        ``kt`` [N/m] and zero ``gamman``, ``gammat`` per type pair, the linear-spring counterpart of
        ``gran/hooke(/history)``."""
        law = system.contact
        mu = system.friction if system.frictional else 0.0
        tangential = "history" if system.frictional else "no_history"
        if not system.hertz:
            kt = law.k_t if system.frictional else 0.0
            b.comment(f"one-sided Hooke contacts: k_n = {law.k_n!r} N/m, k_t = {kt!r} N/m, mu = {mu!r}; gamma_n = gamma_t = 0: no damping")
            b.cmd("fix", "m_kn all property/global kn peratomtypepair 1", num(law.k_n))
            b.cmd("fix", "m_kt all property/global kt peratomtypepair 1", num(kt))
            b.cmd("fix", "m_gn all property/global gamman peratomtypepair 1 0.0")
            b.cmd("fix", "m_gt all property/global gammat peratomtypepair 1 0.0")
            b.cmd("fix", "m_mu all property/global coefficientFriction peratomtypepair 1", num(mu))
            b.cmd("pair_style", "gran model hooke/stiffness tangential", tangential)
            normal = "hooke/stiffness"
        else:
            b.comment(f"Hertz-Mindlin from E = {law.youngs_modulus!r} Pa, nu = {law.poisson_ratio!r}, mu = {mu!r}; restitution 1: no damping")
            b.cmd("fix", "m_E all property/global youngsModulus peratomtype", num(law.youngs_modulus))
            b.cmd("fix", "m_nu all property/global poissonsRatio peratomtype", num(law.poisson_ratio))
            b.cmd("fix", "m_e all property/global coefficientRestitution peratomtypepair 1 1.0")
            b.cmd("fix", "m_mu all property/global coefficientFriction peratomtypepair 1", num(mu))
            b.cmd("pair_style", "gran model hertz tangential", tangential)
            normal = "hertz"
        b.cmd("pair_coeff", "* *")
        b.cmd("neighbor", num(0.2 * system.geometry.radius), "bin")
        b.needs("pair", "gran").needs("gran-normal", normal).needs("gran-tangential", tangential).needs("fix", "property/global")

    def lattice_damping(self, b: DeckBuilder, system, restitution: float) -> None:
        """Re-issue the contact damping of a lattice for a relaxation stage. Hertz: the restitution
        coefficient ``restitution`` (β = ln e); Hooke: gamman = gammat = 2 √(k_n/m*) β' with m* = m/2, so
        that ``restitution`` is the normal restitution of an isolated contact. ``restitution`` 1
        restores the undamped contacts exactly."""
        law = system.contact
        if not system.hertz:
            if restitution >= 1.0:
                g = 0.0
            else:
                lne = math.log(restitution)
                # LIGGGHTS hooke/stiffness: F_damp = -gamma m* v (absolute_damping off); e = exp(-gamma t_c/2)
                w = math.sqrt(law.k_n / (0.5 * system.geometry.mass))
                g = 2.0 * w * (-lne) / math.sqrt(lne * lne + math.pi * math.pi)
            b.cmd("fix", "m_gn all property/global gamman peratomtypepair 1", num(g))
            b.cmd("fix", "m_gt all property/global gammat peratomtypepair 1", num(g if system.frictional else 0.0))
        else:
            b.cmd("fix", "m_e all property/global coefficientRestitution peratomtypepair 1", num(float(restitution)))

    def _lattice_relax_damping(self, system):
        return lambda b: self.lattice_damping(b, system, RELAX_RESTITUTION)

    # ------------------------------------------------------------------ the lattice decks
    def _wave_outputs(self, b: DeckBuilder, scene, stride: int, ax: str, c: int) -> None:
        """One particle per layer (every particle of a layer moves alike in this scene), id-sorted."""
        b.comment("one particle per layer, id-sorted, float64 (the whole-line format: LIGGGHTS has no per-type one)")
        b.cmd("dump", "probes probe custom", str(stride), b.output("probes", "probes.dump", self.wave_frames(scene, stride, "dump")),
              f"id x y z v{ax} c_disp[{c + 1}]")
        b.cmd("dump_modify", "probes sort id format", '"%d %.16g %.16g %.16g %.16g %.16g"')

    def _wave_guard(self, b: DeckBuilder, scene, e_lim: float) -> None:
        """No fix halt: the runner reads the kinetic energy from the thermo rows, printed as often as the outputs."""
        b.section("stability guard and run")
        b.comment(f"granwave stops the run if the kinetic energy (thermo column 3) exceeds {scene.energy_limit:g} x the "
                  f"injected {scene.injected_energy:.6g} J or is NaN: LIGGGHTS has no fix halt")
        b.cmd("thermo_style", "custom step time ke")
        b.cmd("thermo", str(max(1, min(scene.steps // 20, 10 * scene.output_stride))))
        b.cmd("thermo_modify", "lost error norm no flush yes format float %.16g")

    def _time_average_format(self) -> tuple[str, ...]:
        return ()  # no format keyword here: the file's columns are LIGGGHTS' own %g

    def _hooke_run(self, b: DeckBuilder, scene) -> None:
        n = scene.check_every
        chunks = math.ceil(scene.steps_limit / n)
        b.cmd("thermo_style", "custom step time ke v_dl")
        b.comment(f"no fix halt: {chunks} chunks of {n} steps at most, left once at rest; granwave stops the run if the "
                  f"kinetic energy (thermo column 3) exceeds {10 * scene.expected_work:.4g} J or is NaN")
        b.cmd("thermo", str(n))
        b.cmd("thermo_modify", "lost error norm no flush yes format float %.16g")
        self.run_until(b, "at_rest", n, chunks)

    def _hooke_result(self, b: DeckBuilder, scene) -> None:
        result = b.output("result", "hooke_result.txt")  # no $(...) here: equal-style variables, 15 significant digits
        b.cmd("variable", "step_now equal step")
        b.cmd("print", '"step ${step_now} ke ${kin} dl ${dl} force ' + num(scene.total_force) + '"', "file", result, "screen no")

    # ------------------------------------------------------------------ the strain case
    def run_until(self, b: DeckBuilder, flag: str, steps: int, chunks: int, stage: str = "relax",
                  counter: str = "chunk") -> None:
        """The stand-in for ``fix halt ... continue``: at most ``chunks`` runs of ``steps`` each (set-up
        skipped: ``pre no``), left by ``jump`` once the equal-style variable ``flag`` exceeds 0.5; labels
        ``{stage}_loop`` and ``{stage}_done``, loop variable ``counter``."""
        b.cmd("variable", f"{counter} loop", str(chunks))
        b.cmd("label", f"{stage}_loop")
        b.cmd("run", str(steps), "pre no post no")
        b.cmd("if", f'"${{{flag}}} > 0.5"', "then", f'"jump SELF {stage}_done"')
        b.cmd("next", counter)
        b.cmd("jump", f"SELF {stage}_loop")
        b.cmd("label", f"{stage}_done")

    def spins(self, spin) -> tuple[str, ...]:
        return tuple(f"omega{a} {num(w)}" for a, w in zip("xyz", spin))

    def _stress_variables(self, b: DeckBuilder) -> None:
        for i, c in enumerate(("sxx", "syy", "szz", "sxy", "sxz", "syz")):
            b.cmd("variable", c, "equal", f"c_pv[{i + 1}]")
        b.cmd("variable", "step_now equal step")

    def stress_fields(self) -> str:
        """No ``$(...)`` here: equal-style variables, 15 significant digits."""
        return "step ${step_now} ke ${kin} sxx ${sxx} syy ${syy} szz ${szz} sxy ${sxy} sxz ${sxz} syz ${syz}"

    def _relax_damping(self, b: DeckBuilder, relax, spheres: bool, contact_damping) -> None:
        """fix viscous for translations; the contacts' damping (``contact_damping``) for the spins."""
        b.cmd("fix", "damp all viscous", num(relax.damping))
        b.needs("fix", "viscous")
        if spheres:
            if contact_damping is None:
                raise InputError("LIGGGHTS has no fix viscous/sphere: the relaxation of spheres needs contact damping")
            b.comment("no fix viscous/sphere here: the contacts' damping relaxes the spins during this stage")
            contact_damping(b)

    def _relax_run(self, b: DeckBuilder, relax) -> None:
        n = relax.check_every
        chunks = -(-relax.max_steps // n)
        b.comment(f"no fix halt: at most {chunks} chunks of {n} steps, left by jump once at rest")
        b.comment("a set-up run first: the chunks skip their set-up (pre no), and the virial must be tallied from the start")
        b.cmd("run", "0 post no")
        self.run_until(b, "at_rest", n, chunks)
        b.needs("fix", "ave/time")

    # ------------------------------------------------------------------ the preparation
    def adapt_packing_spec(self, spec, engine):
        """granwave's insertion (no ``create_atoms ... overlap`` here); the servo is a ``fix deform variable``."""
        return replace(spec, insertion="granwave") if spec.insertion != "granwave" else spec

    def refuse_preparation(self, spec, resume, start_data) -> None:
        """A column (stage 5 from a data file), a resume, the engine's insertion, the ψ anneal and the
        per-axis servo are rendered for LAMMPS only; the granular law is refused (:meth:`granular_refusal`)."""
        self.refuse_granular(spec.material)
        if start_data is not None:
            raise EngineError("a replicated column is settled by granwave's LAMMPS stage 5 only; LIGGGHTS 3.8 is not "
                              "rendered for it: run the column on the wheel (default) or LAMMPS 2021 (--lmp /usr/bin/lmp)")
        if resume is not None:
            raise EngineError("a LIGGGHTS preparation cannot be resumed: granwave renders --resume for LAMMPS only; "
                              "prepare it again")
        if spec.insertion != "granwave":
            raise EngineError("LIGGGHTS has no create_atoms ... overlap: use insertion='granwave' (for_engine does)")
        not_rendered = [f"{k} {v!r}" for k, v, default in (("psi_target", spec.psi_target, None),
                                                            ("stress_ratio", spec.stress_ratio, 1.0),
                                                            ("per_axis", spec.per_axis, False)) if v != default]
        if not_rendered:
            raise EngineError(f"{', '.join(not_rendered)}: granwave renders the frictionless anneal and the per-axis stress "
                              "servo for LAMMPS only (the wheel, or LAMMPS 2021 with --lmp /usr/bin/lmp); the LIGGGHTS 3.8 "
                              "preparation is the isotropic one: drop the option or prepare the packing on LAMMPS")

    def preparation(self, spec, name: str, resume: tuple | None = None, start_data: str | None = None) -> Deck:
        """granwave's insertion (read_data), the frictionless compression (fix deform final, then trate until
        p > p_t/2), the pressure servo as ``fix deform ... variable`` (strain rate gain (p - p_t)/p_t, clamped
        to rate_jam, the reference length re-read before every chunk), the friction switch (the
        coefficientFriction fix re-issued), the relaxation at constant pressure; loops of runs left by
        ``jump`` for the fix halt criteria, checked on the wheel's steps; the contact list from
        ``pair/gran/local``. Contacts: ``model hertz/stiffness`` with the wheel's Kn, Kt, gamma_n and gamma_t
        = 0 per type pair: F_n = √(δ R*) (Kn δ − m* gamma_n v_n), the force law of ``gran/hertz/history``
        (``model hertz`` with a restitution coefficient damps as δ^¼ and in the tangential direction too:
        validation/engines/README.md measures what that did to ψ)."""
        self.refuse_preparation(spec, resume, start_data)
        dt = spec.timestep
        b = self.builder("random packing preparation (thesis ch. 5.3)", spec.describe("servo (fix deform variable)"))
        self._prep_system_liggghts(b, spec)
        b.section("integration and damping (preparation only)")
        b.cmd("fix", "integrate all nve/sphere")
        b.cmd("fix", "damp all viscous", num(spec.prep_viscous_gamma))
        b.cmd("timestep", num(dt))
        every = self._prep_monitoring_liggghts(b, spec)
        stages = b.output("stages", "stages.txt")
        n_gas, n_jam = spec.stage_steps
        self._compression_liggghts(b, spec, stages)
        self._servo_stages_liggghts(b, spec, every, stages)
        b.section("save")
        b.cmd("write_restart", b.output("restart", "packing.restart"))
        b.cmd("write_data", b.output("data", "packing.data"))
        meta = self.preparation_meta(spec, dt, every)
        meta["substituted"] = ["fix deform/pressure: fix deform ... variable (rate gain (p - p_t)/p_t, clamped)",
                               "fix halt: loops of runs left by jump, to the next multiple of its check interval",
                               "pair_style gran/hertz/history: pair gran model hertz/stiffness tangential history (kn, kt, "
                               "gamman, gammat = 0 per type pair: the same force law)",
                               "compute property/local ... cutoff radius: compute pair/gran/local id"]
        guard = Guard(f"the pressure exceeded {spec.pressure_limit:.4g} Pa, where contacts overlap 10 % of the smallest radius, "
                      "or became NaN", "lower the compression rates (rate_gas, rate_jam) or the time step",
                      ke_limit=spec.pressure_limit, column=3)
        return b.build(name, n_gas + n_jam + 2 * spec.max_steps, dt, meta, steps_are_limit=True, guard=guard,
                       watch=self.preparation_watch(spec))

    @staticmethod
    def _per_type_pair(v: float, nt: int) -> str:
        """One value for every type pair of ``nt`` atom types."""
        return " ".join([num(float(v))] * nt * nt)

    def _prep_system_liggghts(self, b: DeckBuilder, spec) -> None:
        """Granular atoms from granwave's insertion, and gran/hertz/history's force law as hertz/stiffness."""
        kn, kt = spec.material.gran_coefficients()
        nt = len(spec.radii)
        b.section("system")
        b.cmd("units", "si").cmd("dimension", "3").cmd("boundary", "p p p")
        b.cmd("atom_style", "granular").cmd("atom_modify", "map array").cmd("newton", "off")
        b.cmd("communicate", "single vel yes").cmd("hard_particles", "yes")
        b.comment(f"granwave's random insertion (centres >= {2.0 * spec.r_max:.6g} m apart, seed {spec.seed}), as a data file")
        b.cmd("read_data", b.input("insert.data", spec.insertion_data().encode()))
        b.cmd("neighbor", num(0.2 * spec.r_min), "bin")
        b.comment(f"gran/hertz/history's force law: hertz/stiffness with Kn = {kn:.6g} Pa, Kt = {kt:.6g} Pa, gamma_n = "
                  f"{spec.gamma_n:.6g} 1/(s m) (damping ratio {spec.damping_ratio:g} at the target overlap), gamma_t = 0")
        b.cmd("fix", "m_kn all property/global kn peratomtypepair", str(nt), self._per_type_pair(kn, nt))
        b.cmd("fix", "m_kt all property/global kt peratomtypepair", str(nt), self._per_type_pair(kt, nt))
        b.cmd("fix", "m_gn all property/global gamman peratomtypepair", str(nt), self._per_type_pair(spec.gamma_n, nt))
        b.cmd("fix", "m_gt all property/global gammat peratomtypepair", str(nt), self._per_type_pair(0.0, nt))
        b.cmd("fix", "m_mu all property/global coefficientFriction peratomtypepair", str(nt),
              self._per_type_pair(spec.prep_friction, nt))
        b.cmd("pair_style", "gran model hertz/stiffness tangential history").cmd("pair_coeff", "* *")
        b.needs("pair", "gran").needs("gran-normal", "hertz/stiffness").needs("gran-tangential", "history")
        b.needs("fix", "property/global").needs("compute", "pair/gran/local")

    def _solid_volume_variable(self, b: DeckBuilder) -> None:
        """No ``radius`` in atom-style variables: the radius from ``compute property/atom``."""
        b.cmd("compute", "rad all property/atom radius")
        b.cmd("variable", "vp", "atom", '"4.0 / 3.0 * PI * c_rad^3"')

    def _prep_monitoring_liggghts(self, b: DeckBuilder, spec) -> int:
        """ψ, p, E_kin, Z; the virial tallied every step (the servo reads it); the contact list."""
        b.section("monitoring")
        b.cmd("compute", "pv all pressure thermo_temp virial")
        self._state_variables(b)
        every = spec.monitor_every
        b.comment("the virial tallied on every step: the servo's rate reads it (no format keyword here: %g columns); the six")
        b.comment("stresses with it, so that they are current when the final stage line prints them")
        b.cmd("fix", "ptally all ave/time 1 1 1 c_pv", " ".join(f"c_pv[{i}]" for i in range(1, 7)))
        b.cmd("fix", "monitor all ave/time", str(every), "1", str(every), "v_psi c_pv v_kin v_Z", "file",
              b.output("monitor", "monitor.txt"))
        b.comment("the contacts (id1 id2) from pair/gran/local: LIGGGHTS' property/local has no 'cutoff radius'")
        b.cmd("compute", "pairs all pair/gran/local id")
        b.cmd("dump", "contacts all local", str(every), b.output("contacts", "contacts.dump"), "c_pairs[1] c_pairs[2]")
        b.cmd("thermo_style", "custom step time v_psi c_pv ke v_Z")
        b.cmd("thermo", str(every))
        b.cmd("thermo_modify", "lost error norm no flush yes")
        return every

    def _compression_liggghts(self, b: DeckBuilder, spec, stages: str) -> None:
        """Stages 2 (fix deform final) and 3 (trate, in chunks to each multiple of 100 steps, until p > p_t/2)."""
        n_gas, n_jam = spec.stage_steps
        Lg = spec.box_at(spec.psi_gas)
        b.cmd("print", stage_mark(2), "file", stages, "screen no")
        b.section("2. gas compression")
        b.cmd("fix", "squeeze all deform 1", f"x final 0 {num(Lg[0])} y final 0 {num(Lg[1])} z final 0 {num(Lg[2])}", "remap x")
        b.cmd("run", str(n_gas))
        b.cmd("unfix", "squeeze")
        b.cmd("print", stage_mark(3), "append", stages, "screen no")
        b.section("3. jamming at a slower rate, until p > p_t/2 (no fix halt: chunks to each multiple of 100 steps, each set up again)")
        r = num(-spec.rate_jam)
        b.cmd("fix", "squeeze all deform 1", f"x trate {r} y trate {r} z trate {r}", "remap x")
        b.cmd("fix", "pwatch all ave/time 10 10 100 c_pv")
        b.cmd("variable", "jammed", "equal", f'"f_pwatch > {num(0.5 * spec.pressure)}"')
        self.chunk_loop(b, "jam", 100, math.ceil(n_jam / 100), "jammed", refs=False)
        b.cmd("unfix", "pwatch").cmd("unfix", "squeeze")

    def _servo_stages_liggghts(self, b: DeckBuilder, spec, every: int, stages: str) -> None:
        """The fix deform variable servo, stage 4 (near the pressure) and stage 5 (friction on, at rest)."""
        tol_p = num(spec.pressure_tol * spec.pressure)
        P, g, R = num(spec.pressure), num(spec.gain), num(spec.rate_jam)
        b.comment(f"the servo: strain rate er = gain (p - p_t)/p_t within +-{spec.rate_jam:g} 1/s, every axis alike (couple xyz)")
        b.cmd("variable", "er_raw", "equal", f'"{g} * (c_pv - {P}) / {P}"')
        b.comment("clamped by comparisons: LIGGGHTS' variables have no two-argument min/max")
        b.cmd("variable", "er", "equal", f'"v_er_raw - (v_er_raw - {R}) * (v_er_raw > {R}) - (v_er_raw + {R}) * (v_er_raw < -{R})"')
        for a in "xyz":
            b.cmd("variable", f"L0{a}", "equal", f"$(l{a})")
            b.cmd("variable", f"dL{a}", "equal", f'"l{a} * (1.0 + v_er * dt) - v_L0{a}"')
            b.cmd("variable", f"rL{a}", "equal", f'"l{a} * v_er"')
        b.cmd("variable", "near_rest", "equal", f'"abs(c_pv - {P}) < {num(0.05 * spec.pressure)}"')
        b.cmd("variable", "at_rest", "equal", f'"(abs(c_pv - {P}) < {tol_p}) && (ke < {num(spec.ke_threshold)})"')
        servo = "fix servo all deform 1 x variable v_dLx v_rLx y variable v_dLy v_rLy z variable v_dLz v_rLz remap x"
        result = b.output("result", "pack_result.txt")
        b.section("4. pressure control " + ("(frictionless)" if spec.prep_friction == 0 else f"(mu = {spec.prep_friction!r})"))
        b.cmd("print", stage_mark(4), "append", stages, "screen no")
        b.cmd(servo)
        chunks = math.ceil(spec.max_steps / every)
        self.chunk_loop(b, "servo4", every, chunks, "near_rest")
        b.cmd("print", stage4_line(formats=False), "append", result, "screen no")
        b.section(f"5. friction on (mu = {spec.friction!r}), relaxed at constant pressure")
        nt = len(spec.radii)
        b.cmd("fix", "m_mu all property/global coefficientFriction peratomtypepair", str(nt), self._per_type_pair(spec.friction, nt))
        b.cmd("print", stage_mark(5), "append", stages, "screen no")
        self.chunk_loop(b, "servo5", every, chunks, "at_rest")
        b.cmd("print", stage5_line(formats=False), "append", result, "screen no")
        b.cmd("unfix", "servo")

    def chunk_loop(self, b: DeckBuilder, label: str, chunk: int, chunks: int, until: str, refs: bool = True) -> None:
        """The stand-in for ``fix halt {chunk} v_{until} > 0.5 ... continue``: runs to the next multiple of
        ``chunk`` steps (the steps where fix halt checks), at most ``chunks`` + 1 of them, leaving once
        ``v_until`` holds. Every chunk sets up again, as a ``fix deform`` needs: it reads its start box at
        set-up and counts its time from each run's first step (a ``trate`` chunk that skips the set-up
        starts again from the box of the last one: the box stands still); ``refs``: the servo's reference
        lengths ``L0x/y/z`` are re-read before each chunk."""
        b.cmd("run", "0 post no")
        b.cmd("variable", f"n_{label} loop", str(max(1, chunks) + 1))
        b.cmd("label", f"{label}_loop")
        if refs:
            for a in "xyz":
                b.cmd("variable", f"L0{a}", "equal", f"$(l{a})")
        b.cmd("run", f"$({chunk} - step % {chunk})", "post no")
        b.cmd("if", f'"${{{until}}} > 0.5"', "then", f'"jump SELF {label}_done"')
        b.cmd("next", f"n_{label}")
        b.cmd("jump", f"SELF {label}_loop")
        b.cmd("label", f"{label}_done")

    # ------------------------------------------------------------------ the packing's probe and wave
    def packing_restart(self, b: DeckBuilder, restart: str, skin: float, timestep: float | None, what: str,
                        pair=None) -> None:
        """Refused: LIGGGHTS reads no LAMMPS restart (its probe and wave start from the packing's data file)."""
        start = "a LIGGGHTS probe starts from the packing's data file (start_data)" if what == "the probe" else (
            f"{what} on LIGGGHTS starts from the packing's data file (start)")
        raise EngineError(f"{start}: LIGGGHTS cannot read a LAMMPS restart")

    def restitution(self, b: DeckBuilder, n_types: int, e: float) -> None:
        """Every type pair's restitution coefficient ``e`` (1: undamped, exactly: β = ln e = 0)."""
        b.cmd("fix", "m_e all property/global coefficientRestitution peratomtypepair", str(n_types),
              " ".join([num(float(e))] * n_types * n_types))

    def _packing_relax_damping(self, spec):
        return lambda b: self.restitution(b, spec.n_types, RELAX_RESTITUTION)

    def packing_probe_substitutions(self) -> list[str]:
        return ["fix halt: loops of runs left by jump",
                f"fix viscous/sphere: contact damping (restitution {RELAX_RESTITUTION:g}) while settling "
                "and relaxing; none during the ramp (forces held)",
                "gran/hertz/history: pair gran model hertz tangential history (from E, nu; lever arm r - "
                "delta/2)"]

    def _data_atoms(self, b: DeckBuilder, data: str) -> None:
        b.cmd("atom_style", "granular").cmd("atom_modify", "map array").cmd("newton", "off")
        b.cmd("communicate", "single vel yes").cmd("hard_particles", "yes")
        b.cmd("read_data", data)

    def _start_contacts(self, b: DeckBuilder, spec) -> None:
        """Hertz–Mindlin from E, ν and μ, damped by the settling restitution."""
        law, n, mu = spec.material, spec.n_types, spec.friction
        b.comment(f"Hertz-Mindlin from E = {law.youngs_modulus!r} Pa, nu = {law.poisson_ratio!r}, mu = {mu!r}")
        b.cmd("fix", "m_E all property/global youngsModulus peratomtype", " ".join([num(law.youngs_modulus)] * n))
        b.cmd("fix", "m_nu all property/global poissonsRatio peratomtype", " ".join([num(law.poisson_ratio)] * n))
        self.restitution(b, n, RELAX_RESTITUTION)
        b.cmd("fix", "m_mu all property/global coefficientFriction peratomtypepair", str(n), " ".join([num(mu)] * n * n))
        b.cmd("pair_style", "gran model hertz tangential history")
        b.needs("pair", "gran").needs("fix", "property/global")

    def _settle_spins(self, b: DeckBuilder, spec) -> None:
        """None here: the contacts' damping settles the spins."""

    def _settle_run(self, b: DeckBuilder, spec) -> None:
        chunks = -(-spec.max_steps // spec.check_every)
        self.run_until(b, "s_rest", spec.check_every, chunks, stage="settle", counter="settle_chunk")

    def _settle_unfix(self, b: DeckBuilder) -> None:
        """Nothing: no settle_rot fix."""

    def _wave_start_computes(self, run: str):
        """The reference run's contact counts and forces: LIGGGHTS' pair/gran/local must exist before a run."""
        if run != "reference":
            return None

        def computes(b: DeckBuilder) -> None:
            b.comment("contact counts and forces (id1 id2 periodic fx fy fz) for the receivers; LIGGGHTS: before a run")
            b.cmd("compute", "cn all contact/atom")
            b.cmd("compute", "pgl all pair/gran/local id force")

        return computes

    def _wave_undamped(self, b: DeckBuilder, start) -> None:
        b.comment("undamped from here: restitution 1 (beta = ln e = 0) is exact")
        self.restitution(b, start.n_types, 1.0)

    def _bin_region(self, b: DeckBuilder, lo: float, hi: float) -> None:
        """No ``$(...)`` here: the bounds as equal-style variables."""
        b.cmd("variable", "bin_lo", "equal", f'"zlo + {num(lo)}"').cmd("variable", "bin_hi", "equal", f'"zlo + {num(hi)}"')
        b.cmd("region", "r_bin block INF INF INF INF ${bin_lo} ${bin_hi} units box")

    def _initial_dumps(self, b: DeckBuilder) -> None:
        b.cmd("run", "0 post no")
        b.cmd("write_dump", "all custom", b.output("initial", "initial.dump", INITIAL_DUMP), "id x y z radius c_cn",
              'modify sort id format "%d %.16g %.16g %.16g %.16g %.16g"')
        b.cmd("write_dump", "all local", b.output("forces", "forces.dump", FORCES_DUMP), "c_pgl[1] c_pgl[2] c_pgl[4] c_pgl[5] c_pgl[6]",
              'modify format "%.16g %.16g %.16g %.16g %.16g"')
        b.needs("compute", "pair/gran/local")

    def _slab_output(self, b: DeckBuilder, spec, run: str) -> None:
        """fix ave/spatial (no ave/chunk here): bins of the current position (the wave moves particles by far
        less than a slab), a hair wider than lz/n so that round-off cannot open an (n+1)-th bin."""
        n = spec.slabs
        b.comment(f"{n} slabs along z (fix ave/spatial: bins of the current position; no ave/chunk here)")
        b.comment("bin width lz/n, a hair wider so that round-off cannot open an (n+1)-th bin")
        b.cmd("variable", "slab_dz", "equal", f'"lz / {n} * (1.0 + 1e-12)"')
        b.cmd("fix", "slab_out all ave/spatial", str(spec.stride), "1", str(spec.stride), "z lower", "${slab_dz}",
              f"v{spec.component}", "norm all ave one units box file",
              b.output("slabs", f"{run}_slabs.txt", slab_frames(spec, "ave/spatial")))
        b.needs("fix", "ave/spatial")

    def _particle_dump_format(self, b: DeckBuilder) -> None:
        b.cmd("dump_modify", "d_run sort id format", f'"{PARTICLE_DUMP_LINE}"')  # its older syntax: the whole line

    def _wave_needs(self, b: DeckBuilder, spec) -> None:
        """Nothing beyond the shared styles."""

    def packing_wave_substitutions(self) -> list[str]:
        return ["fix ave/chunk: fix ave/spatial (bins of the current position, %g output)",
                "fix viscous/sphere while settling: contact damping (restitution 0.5), then restitution 1",
                "gran/hertz/history: pair gran model hertz tangential history (lever arm r - delta/2)"]
