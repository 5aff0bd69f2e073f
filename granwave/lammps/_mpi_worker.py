"""``python -m granwave.lammps._mpi_worker DECK LOG``: run a deck in-process on
every MPI rank (started by :class:`granwave.lammps.runners.MpiRunner`)."""

from __future__ import annotations

import sys

from .engine import start_lammps


def main(argv: list[str]) -> int:
    deck, log = argv
    lmp = start_lammps(["-log", log, "-screen", "none", "-nocite"])
    try:
        lmp.file(deck)
    except Exception as exc:  # LAMMPS errors: print like the binary does, exit non-zero
        print(f"ERROR: {exc}", file=sys.stderr, flush=True)
        return 1
    finally:
        lmp.close()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
