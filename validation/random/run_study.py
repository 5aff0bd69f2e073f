"""Regenerate validation/random/summary.{md,json,png}, preparation_seed1.png and arrivals_seed1.png:
the ensemble study of five 2000-particle packings (about 6 minutes on 2 cores).

    python validation/random/run_study.py

Same as `granwave study random --seeds 1 2 3 4 5`, run in a temporary directory
(the run directories hold restart files and dumps, which are not committed).
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

from granwave.studies.random_study import random_study

HERE = Path(__file__).resolve().parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--keep", metavar="DIR", default=None, help="run in DIR and keep the runs (restarts, dumps)")
    args = ap.parse_args()
    tmp = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="granwave-study-"))
    random_study([1, 2, 3, 4, 5], tmp, n=2000, ranks=2)
    for name in ("summary.md", "summary.json", "summary.png"):
        shutil.copyfile(tmp / name, HERE / name)
    shutil.copyfile(tmp / "seed_1" / "pack" / "preparation.png", HERE / "preparation_seed1.png")
    shutil.copyfile(tmp / "seed_1" / "wave" / "arrivals.png", HERE / "arrivals_seed1.png")
    if not args.keep:
        shutil.rmtree(tmp, ignore_errors=True)
    print((HERE / "summary.md").read_text())


if __name__ == "__main__":
    main()
