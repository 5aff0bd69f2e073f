"""Signal analysis: pure functions on arrays (no LAMMPS inside)."""
