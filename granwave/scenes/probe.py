"""Strain probe of a prepared packing (Hooke's law for the random system; the
thesis' TRUBAL "probe", ch. 5.4).

Each case is its own LAMMPS run from ``packing.restart``,
applies a small affine strain to the box (``change_box ... remap``) with the
other dimensions held, relaxes at that fixed box with the preparation's
damping until the kinetic energy falls below ``ke_tol``, and prints the
virial stress tensor. Cases: the unstrained reference, ±ε along x, y, z
(M_ii = [σ_ii(+ε) − σ_ii(−ε)] / 2ε, the central difference cancelling the
quadratic term), and ±γ simple shear in xy, xz, yz (G = [σ_ij(+γ) − σ_ij(−γ)] / 2γ
with γ the engineering shear strain). Stresses are compressive-positive, as
LAMMPS reports pressure, in Pa.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import _checks
from ..errors import InputError
from ..lammps.deck import Deck, DeckBuilder, filename, num

__all__ = ["ProbeSpec", "CASES"]

AXES = ("x", "y", "z")
SHEARS = ("xy", "xz", "yz")
CASES = ("ref",) + tuple(f"{a}{s}" for a in AXES + SHEARS for s in ("+", "-"))


@dataclass(frozen=True)
class ProbeSpec:
    """``restart``: file name of the packing (in the run's working directory);
    ``strain`` ε (and shear γ) magnitude; ``ke_tol`` [J] rest criterion;
    ``damping`` [kg/s] for fix viscous (the preparation's value); ``check_every``
    steps between rest checks; ``max_steps`` per case; ``timestep`` [s]."""

    restart: str
    strain: float
    ke_tol: float
    damping: float
    timestep: float
    skin: float
    min_steps: int = 10_000
    check_every: int = 500
    max_steps: int = 400_000

    def __post_init__(self) -> None:
        filename(self.restart)
        _checks.in_open_interval("strain", self.strain, 0.0, 1e-2)
        _checks.positive("ke_tol", self.ke_tol, "J")
        _checks.positive("damping", self.damping, "kg/s")
        _checks.positive("timestep", self.timestep, "s")
        _checks.positive("skin", self.skin, "m")
        _checks.positive_int("check_every", self.check_every)
        _checks.positive_int("max_steps", self.max_steps, 1000)
        _checks.positive_int("min_steps", self.min_steps, 1)
        if self.strain > 1e-3:
            raise InputError(f"strain {self.strain:g} is not small: the probe measures the linear response, use <= 1e-3")

    def deck(self, case: str) -> Deck:
        """The deck of one case (``ref``, ``x+``, ..., ``yz-``). One LAMMPS instance per case:
        a second ``clear`` + ``read_restart`` in the same instance does not restore the contact
        history (measured: the re-read packing jumps from E_kin 2e-11 J to 3e-8 J), so the cases
        cannot share one deck."""
        if case not in CASES:
            raise InputError(f"unknown probe case {case!r}; valid choices: {', '.join(CASES)}")
        b = DeckBuilder(f"strain probe of a random packing (thesis ch. 5.4), case {case}", [
            f"packing {self.restart}; strain +-{self.strain!r} (normal and engineering shear), other box lengths held",
            f"relax with fix viscous {self.damping!r} kg/s until E_kin < {self.ke_tol!r} J (check every {self.check_every} steps)",
        ])
        out = b.output("result", "probe_result.txt")
        e = self.strain
        b.section(f"case {case}")
        b.cmd("read_restart", self.restart)
        b.cmd("reset_timestep", "0")
        b.cmd("comm_modify", "vel yes")
        b.cmd("neighbor", num(self.skin), "bin")
        b.cmd("fix", "integrate all nve/sphere")
        b.cmd("fix", "damp all viscous", num(self.damping))
        b.cmd("timestep", num(self.timestep))
        b.cmd("compute", "pv all pressure NULL virial")
        b.cmd("variable", "kin", "equal", "ke")
        b.comment("run 0 restores the contact history from the restart; only then may the box change")
        b.cmd("run", "0 post no")
        if case != "ref":
            comp, sign = case[:-1], (1.0 if case[-1] == "+" else -1.0)
            if comp in AXES:
                # compressive strain +e: the length shrinks by the factor (1 - e)
                b.cmd("change_box", "all", comp, "scale", num(1.0 - sign * e), "remap units box")
            else:
                b.cmd("change_box", "all triclinic")
                # engineering shear gamma: tilt = gamma * (length of the second axis)
                other = {"xy": "ly", "xz": "lz", "yz": "lz"}[comp]
                b.cmd("change_box", "all", comp, "delta", f"$({num(sign * e)}*{other})", "remap units box")
        b.cmd("thermo_style", "custom step ke c_pv[1] c_pv[2] c_pv[3] c_pv[4] c_pv[5] c_pv[6]")
        b.cmd("thermo", str(self.check_every))
        b.cmd("thermo_modify", "norm no flush yes")
        n = self.check_every
        b.comment(f"rest: kinetic energy averaged over {n} steps below the limit, after at least {self.min_steps} steps")
        b.cmd("fix", "kewin all ave/time 1", str(n), str(n), "v_kin")
        b.cmd("variable", "at_rest", "equal", f'"(f_kewin < {num(self.ke_tol)}) && (step >= {self.min_steps})"')
        b.cmd("fix", "rest all halt", str(n), "v_at_rest > 0.5 error continue message yes")
        b.cmd("run", str(self.max_steps))
        b.cmd("print", f'"{case} step $(step) ke $(ke:%.6g) sxx $(c_pv[1]:%.12g) syy $(c_pv[2]:%.12g) szz $(c_pv[3]:%.12g) '
              f'sxy $(c_pv[4]:%.12g) sxz $(c_pv[5]:%.12g) syz $(c_pv[6]:%.12g)"', "file", out, "screen no")
        b.needs("fix", "nve/sphere").needs("fix", "viscous")
        meta = {"scene": "probe", "steps_are_limit": True, "case": case, "strain": e, "ke_tol": self.ke_tol, "max_steps": self.max_steps}
        return b.build(f"probe_{case.replace('+', 'p').replace('-', 'm')}", self.max_steps, self.timestep, meta)
