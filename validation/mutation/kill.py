"""Run given tests against single mutants: does a new test kill them?

    python validation/mutation/kill.py granwave/theory/dispersion.py 1 4 7 -- tests/test_survivors_theory.py

Prints, per mutant index, 'killed' or 'SURVIVED' and the test that failed. The same forked harness as
run.py (the file on disk is never changed); no coverage selection: the tests named are all run.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import run as harness  # noqa: E402
from mutants import mutants, mutated_code  # noqa: E402


def main(argv: list[str]) -> int:
    if "--" not in argv or len(argv) < 4:
        print(__doc__, file=sys.stderr)
        return 2
    cut = argv.index("--")
    rel, indices, tests = argv[0], [int(i) for i in argv[1:cut]], argv[cut + 1:]
    scope = harness.TARGETS.get(rel)
    source = (harness.ROOT / rel).read_text()
    by_index = {m.index: m for m in mutants(rel, source, scope)}
    harness._preload()
    alive = 0
    for i in indices:
        m = by_index[i]
        code = mutated_code(rel, source, i, scope)
        rep = harness._run_forked(["-x"] + tests, 600, (harness._module_name(rel), harness.ROOT / rel, code))
        failed = [t for t, o in rep.get("outcomes", {}).items() if o == "failed"]
        alive += not failed
        print(f"{rel}:{m.line} [{i}] {m.description}: {'killed by ' + failed[0] if failed else 'SURVIVED'}", flush=True)
    return 1 if alive else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
