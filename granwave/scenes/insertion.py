"""Random insertion of a packing's spheres by granwave, written as a LAMMPS data file.

The same rule as ``create_atoms ... random N seed NULL overlap D maxtry 1000``: each centre is
drawn uniformly in the periodic box and kept only if it lies at least ``D`` from every centre
kept before it (through the periods), with up to ``maxtry`` draws per sphere. Engines without
``create_atoms ... overlap`` (LAMMPS 2021) load the result with ``read_data``; on any engine the
same file gives the same initial state, which makes a preparation comparable across engines
(numpy's PCG64 stream, so reproducible across versions and machines).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..lammps.deck import num

__all__ = ["insert_spheres", "data_file"]


def insert_spheres(box: tuple[float, float, float], counts: tuple[int, ...], min_distance: float, seed: int,
                   maxtry: int = 1000) -> tuple[np.ndarray, np.ndarray]:
    """Centres (n, 3) [m] in the box [0, L) and their class index (n,) for ``counts`` spheres per
    class, all at least ``min_distance`` [m] apart through the periods; :class:`InputError` when a
    sphere finds no room in ``maxtry`` draws (the box is too full for that distance)."""
    L = np.asarray(box, dtype=float)
    rng = np.random.default_rng(seed)
    n = int(sum(counts))
    pos = np.empty((n, 3))
    kind = np.repeat(np.arange(len(counts)), counts)
    d2 = min_distance**2
    # a cell grid of side >= min_distance: a candidate meets only the 27 neighbouring cells
    ncell = np.maximum(1, np.floor(L / min_distance).astype(int))
    cell = L / ncell
    grid: dict[tuple[int, int, int], list[int]] = {}
    for i in range(n):
        for _ in range(maxtry):
            x = rng.random(3) * L
            c = np.floor(x / cell).astype(int) % ncell
            near = [j for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)
                    for j in grid.get(((c[0] + dx) % ncell[0], (c[1] + dy) % ncell[1], (c[2] + dz) % ncell[2]), ())]
            if near:
                d = pos[near] - x
                d -= L * np.rint(d / L)
                if np.min(np.einsum("ij,ij->i", d, d)) < d2:
                    continue
            pos[i] = x
            grid.setdefault(tuple(int(v) for v in c), []).append(i)
            break
        else:
            raise InputError(f"random insertion: sphere {i + 1} of {n} found no place {min_distance:.4g} m from the others in "
                             f"{maxtry} tries; lower psi_insert (a larger insertion box)")
    return pos, kind


def data_file(box: tuple[float, float, float], pos: np.ndarray, kind: np.ndarray, diameters: np.ndarray,
              density: float, n_types: int) -> str:
    """A LAMMPS data file (``atom_style sphere``: id type diameter density x y z) of the spheres,
    every number exact (``repr``)."""
    lines = ["granwave random insertion (SI)", "", f"{len(pos)} atoms", f"{n_types} atom types", ""]
    for k, axis in enumerate("xyz"):
        lines.append(f"0 {num(float(box[k]))} {axis}lo {axis}hi")
    lines += ["", "Atoms # sphere", ""]
    for i, (p, t, dia) in enumerate(zip(pos, kind, diameters), start=1):
        lines.append(f"{i} {int(t) + 1} {num(float(dia))} {num(float(density))} {num(float(p[0]))} {num(float(p[1]))} {num(float(p[2]))}")
    return "\n".join(lines) + "\n"


def positions_only(text: str) -> str:
    """The data file ``text`` (a LAMMPS ``write_data`` of ``atom_style sphere``) reduced to what any
    engine reads alike: the box and, per atom, id type diameter density x y z (no image flags, no
    velocities, no coefficients), every number as written. LIGGGHTS' ``atom_style granular`` and LAMMPS'
    ``sphere`` read it the same. A triclinic box is refused (LIGGGHTS 3.8 loses the periodic contacts in one: prd_lamda = 0 in its Domain)."""
    lines = text.splitlines()
    head: list[str] = []
    atoms: list[str] = []
    n_types = None
    section = None
    for line in lines[1:]:
        s = line.split("#")[0].strip()
        if not s:
            continue
        words = s.split()
        if words[0][0].isalpha() and not any(w.endswith(("lo", "hi")) for w in words):
            section = words[0]
            continue
        if section is None:
            if s.endswith("atom types"):
                n_types = int(words[0])
            elif s.endswith(("xlo xhi", "ylo yhi", "zlo zhi")):
                head.append(f"{words[0]} {words[1]} {words[2]} {words[3]}")
            elif s.endswith("xy xz yz"):
                if any(float(w) != 0.0 for w in words[:3]):
                    raise InputError("the packing's data file has a tilted (triclinic) box; granwave reads orthogonal boxes only")
        elif section == "Atoms":
            if len(words) < 7:
                raise InputError(f"data file: an Atoms line with fewer than 7 columns (id type diameter density x y z): {line!r}")
            atoms.append(" ".join(words[:7]))
    if n_types is None or len(head) != 3 or not atoms:
        raise InputError("not a LAMMPS data file of spheres: it needs 'atom types', the three box bounds and an Atoms section")
    atoms.sort(key=lambda a: int(a.split()[0]))
    out = ["granwave: positions of a packing (SI; id type diameter density x y z)", "", f"{len(atoms)} atoms",
           f"{n_types} atom types", "", *head, "", "Atoms # sphere", "", *atoms]
    return "\n".join(out) + "\n"
