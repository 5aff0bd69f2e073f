"""Run given tests against single mutants: does a new test kill them?

    python validation/mutation/kill.py granwave/theory/dispersion.py 1 4 7 -- tests/test_survivors_theory.py
    python validation/mutation/kill.py --record FILE INDEX... -- TESTS...   # and record a kill in results.json

Prints, per mutant index, 'killed' or 'SURVIVED' and the test that failed. The same forked harness as
run.py (the file on disk is never changed); no coverage selection: the tests named are all run. With
``--record`` a kill is written into results.json for the file's current source (``via: kill.py``, the
test that failed), so that a test added after the run counts without a new baseline and coverage pass;
a survivor is never recorded (run.py's own outcome stands).
"""

from __future__ import annotations

import hashlib
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import run as harness  # noqa: E402
from mutants import mutants, mutated_code  # noqa: E402


def main(argv: list[str]) -> int:
    record = argv[:1] == ["--record"]
    argv = argv[1:] if record else argv
    if "--" not in argv or len(argv) < 4:
        print(__doc__, file=sys.stderr)
        return 2
    cut = argv.index("--")
    rel, indices, tests = argv[0], [int(i) for i in argv[1:cut]], argv[cut + 1:]
    scope = harness.TARGETS.get(rel)
    source = (harness.ROOT / rel).read_text()
    by_index = {m.index: m for m in mutants(rel, source, scope)}
    harness._preload()
    res = harness._load_results() if record else None
    src_hash = hashlib.sha256(source.encode()).hexdigest()[:16]
    alive = 0
    for i in indices:
        m = by_index[i]
        code = mutated_code(rel, source, i, scope)
        rep = harness._run_forked(["-x"] + tests, 600, (harness._module_name(rel), harness.ROOT / rel, code))
        failed = [t for t, o in rep.get("outcomes", {}).items() if o == "failed"]
        alive += not failed
        print(f"{rel}:{m.line} [{i}] {m.description}: {'killed by ' + failed[0] if failed else 'SURVIVED'}", flush=True)
        if record and failed:
            res["mutants"][m.id] = {"file": m.file, "index": m.index, "line": m.line, "col": m.col, "scope": m.scope,
                                    "description": m.description, "hash": src_hash,
                                    "source": source.splitlines()[m.line - 1].strip(), "tests": len(tests),
                                    "outcome": "killed", "killed_by": failed[:1], "via": "kill.py",
                                    "wall": rep.get("wall", 0.0)}
    if record:
        harness._save_results(res)
    return 1 if alive else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
