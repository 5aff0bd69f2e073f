"""A packing's linear-response wave as modern LAMMPS reads it: one run (``reference`` or ``excited``)
from the packing's restart (or its data file, settled), undamped, box fixed; the excited run's bin kicked
or driven by a Ricker force; the outputs its analysis reads (slab means, per-particle velocities for the
time of flight, the reference's initial state and contact forces).

A part of :class:`granwave.lammps.render.lammps.Lammps`; the run's settings are the scene's
:class:`granwave.scenes.random_wave.RandomWaveSpec`.
"""

from __future__ import annotations

from ...io.outputs import Expect
from ..deck import Deck, DeckBuilder, num

__all__ = ["PackingWaveDecks", "INITIAL_DUMP", "FORCES_DUMP", "slab_frames"]


PARTICLE_DUMP_LINE = "%d %.6g %.6g %.6g %.16g"
"""The wave's per-particle dump line: id, x y z to six digits, the recorded velocity component to every digit."""

INITIAL_DUMP = Expect("dump", 1, every_atom=True)
"""What the reference run's initial state (a one-frame dump of every atom) must hold."""
FORCES_DUMP = Expect("local", 1)
"""What the reference run's contact forces at t = 0 (a one-frame local dump) must hold."""


def slab_frames(spec, kind: str) -> Expect:
    """What a wave's slab file (format ``kind``) must hold: from step 0 (the wave's steps start there) to
    the last, one frame every stride, ``spec.slabs`` slabs each."""
    return Expect(kind, spec.steps // spec.stride + 1, spec.slabs)


class PackingWaveDecks:
    """The packing wave's decks (mixed into a renderer; its hooks below)."""

    def packing_wave(self, spec, run: str) -> Deck:
        """The deck of run ``run`` of ``spec`` (a RandomWaveSpec)."""
        self.refuse_granular(spec.law)
        b = self.builder(f"wave through a random packing as a linear response (thesis ch. 5.5): {run} run", spec.describe())
        b.section(run)
        if spec.start is not None:
            self.packing_start(b, spec.start, self._wave_start_computes(run))
            self._wave_undamped(b, spec.start)
        else:
            self.packing_restart(b, spec.restart, spec.skin, None, "the random-packing wave")
            b.comment("undamped: same stiffness and friction as the preparation, damping set to zero")
            if spec.law is not None:
                self.pair_granular(b, spec.law, spec.friction)
            else:
                b.cmd("pair_style", "gran/hertz/history", num(spec.kn), num(spec.kt), "0.0 0.0", num(spec.friction), "1")
                b.cmd("pair_coeff", "* *")
        b.cmd("fix", "integrate all nve/sphere")
        b.cmd("timestep", num(spec.timestep))
        b.cmd("velocity", "all set 0.0 0.0 0.0 units box")
        b.cmd("set", self.zero_spins)
        if run == "excited":
            self._wave_source(b, spec)
        else:
            self._initial_dumps(b)
        self._slab_output(b, spec, run)
        tof = self._wave_runs(b, spec, run)
        b.needs("fix", "nve/sphere").needs("compute", "contact/atom")
        self._wave_needs(b, spec)
        meta = {"scene": "random_wave", "run": run, "dt": spec.timestep, "stride": spec.stride, "velocity": spec.velocity,
                "wavelet_frequency": spec.wavelet_frequency, "bin_center": spec.bin_center, "bin_half": spec.bin_half,
                "steps": spec.steps, "tof_steps": tof, "slabs": spec.slabs}
        if spec.law is not None:
            meta["contact"] = spec.law.tag
        if spec.start is not None:
            meta["start"] = (f"data file {spec.start.start_data}: positions only (the restart was written by another engine); "
                             "tangential history from zero, settled at the packing's box before the wave")
        substituted = self.packing_wave_substitutions()
        if substituted:
            meta["substituted"] = substituted
        return b.build(f"wave_{run}", spec.steps - tof if 0 < tof < spec.steps else spec.steps, spec.timestep, meta)

    def _wave_start_computes(self, run: str):
        """What the start from a data file must define before its first run (nothing here)."""
        return None

    def _wave_undamped(self, b: DeckBuilder, start) -> None:
        """The contacts undamped after the settling start (here: the settle's damping was fix viscous alone)."""

    def _wave_source(self, b: DeckBuilder, spec) -> None:
        """The bin at ``bin_center`` ± ``bin_half`` above the box's lower bound, kicked or driven."""
        lo, hi = spec.bin_center - spec.bin_half, spec.bin_center + spec.bin_half
        b.comment("bin_center is measured from the box's lower z bound")
        self._bin_region(b, lo, hi)
        b.cmd("group", "source region r_bin")
        c = "xyz".index(spec.component)
        if spec.wavelet_frequency is None:
            vel = ["NULL"] * 3
            vel[c] = num(spec.velocity)
            b.cmd("velocity", "source set", " ".join(vel), "units box")
        else:
            f, A = spec.wavelet_frequency, spec.wavelet_amplitude
            t0 = 1.5 / f
            b.comment(f"Ricker wavelet, centre frequency {f!r} Hz, peak force {A!r} N per bin particle, centred at t0 = {t0!r} s")
            b.cmd("variable", "arg", "equal", f'"(PI * {num(f)} * (time - {num(t0)}))^2"')
            b.cmd("variable", "fz", "equal", f'"{num(A)} * (1.0 - 2.0 * v_arg) * exp(-v_arg)"')
            force = ["0.0"] * 3
            force[c] = "v_fz"
            b.cmd("fix", "source_force source addforce", " ".join(force))

    def _bin_region(self, b: DeckBuilder, lo: float, hi: float) -> None:
        b.cmd("region", "r_bin block INF INF INF INF", f"$(zlo+{num(lo)})", f"$(zlo+{num(hi)})", "units box")

    def _initial_dumps(self, b: DeckBuilder) -> None:
        """The reference run's initial state (positions, radii, contact counts) and contact forces at t = 0."""
        self._initial_computes(b)
        b.cmd("run", "0 post no")
        b.cmd("write_dump", "all custom", b.output("initial", "initial.dump", INITIAL_DUMP), "id x y z radius c_cn",
              "modify sort id format float %.16g")
        b.comment("contact forces at t = 0, for force-chain receivers")
        b.cmd("write_dump", "all local", b.output("forces", "forces.dump", FORCES_DUMP), "c_pairs[1] c_pairs[2] c_pforce",
              "modify format float %.16g")

    def _initial_computes(self, b: DeckBuilder) -> None:
        b.cmd("compute", "cn all contact/atom")
        b.cmd("compute", "pairs all property/local patom1 patom2 cutoff radius")
        b.cmd("compute", "pforce all pair/local force cutoff radius")

    def _slab_output(self, b: DeckBuilder, spec, run: str) -> None:
        """The slab means of the recorded velocity component, each particle assigned once by its initial position."""
        n = spec.slabs
        b.comment(f"{n} slabs along z, each particle assigned once by its initial position")
        b.cmd("variable", "slab_f", "atom", f'"floor((z - zlo) * {n} / lz)"')
        b.cmd("variable", "slab_id", "atom", f'"v_slab_f - (v_slab_f >= {n}) + 1"')
        b.cmd("compute", "slabs all chunk/atom v_slab_id nchunk once ids once discard yes")
        b.cmd("fix", "slab_out all ave/chunk", str(spec.stride), "1", str(spec.stride), f"slabs v{spec.component}",
              "norm all ave one file", b.output("slabs", f"{run}_slabs.txt", slab_frames(spec, "ave/chunk")), 'format " %.16g"')

    def _wave_runs(self, b: DeckBuilder, spec, run: str) -> int:
        """The per-particle dump (for the time of flight only), the thermo output and the runs; returns
        the steps of per-particle output."""
        tof = (spec.steps if spec.tof_steps is None else spec.tof_steps) if spec.particle_output else 0
        if spec.particle_output:
            frames = Expect("dump", tof // spec.stride + 1, every_atom=True)
            b.cmd("dump", "d_run all custom", str(spec.stride), b.output("velocity", f"{run}.dump", frames), f"id x y z v{spec.component}")
            self._particle_dump_format(b)
        else:
            b.comment("no per-particle output: the slab means carry the laboratory's measurement")
        b.cmd("thermo_style", "custom step ke")
        b.cmd("thermo", str(max(1, spec.steps // 10)))
        b.cmd("thermo_modify", "norm no flush yes lost error")
        if not spec.particle_output:
            b.cmd("run", str(spec.steps))
        elif tof < spec.steps:
            b.comment(f"per-particle output for the time of flight only ({tof} steps); the slabs run on")
            b.cmd("run", str(tof))
            b.cmd("undump", "d_run")
            b.cmd("run", str(spec.steps - tof))
        else:
            b.cmd("run", str(spec.steps))
        return tof

    def _particle_dump_format(self, b: DeckBuilder) -> None:
        """The velocity with every digit (the analysis subtracts the reference run's from it), the positions
        with six (MDAnalysis needs them; the analysis takes the beads' positions from the initial frame)."""
        b.cmd("dump_modify", "d_run sort id format line", f'"{PARTICLE_DUMP_LINE}"')

    def _wave_needs(self, b: DeckBuilder, spec) -> None:
        b.needs("pair", "granular" if spec.law is not None else "gran/hertz/history").needs("compute", "pair/local").needs("compute", "chunk/atom").needs("fix", "ave/chunk")

    def packing_wave_substitutions(self) -> list[str]:
        """What a packing wave deck renders in place of what the scene asks (nothing here)."""
        return []
