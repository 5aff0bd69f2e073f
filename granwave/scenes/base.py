"""What :func:`granwave.run` asks of every scene, and the defaults most scenes share.

A scene writes decks and reads its finished runs back into its result: it names the decks it runs
and where (run sub-directories of one output directory), the files they read, how many may run at
once, the fallbacks an engine needs, and its analysis. The runner, the reuse of finished runs and
the order of the steps are :mod:`granwave.measure.run`'s.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Protocol, runtime_checkable

from ..lammps.deck import Deck

__all__ = ["Scene", "SceneBase", "default_out", "single_record"]


@runtime_checkable
class Scene(Protocol):
    """What :func:`run` needs of a scene."""

    def for_engine(self, engine) -> "Scene":
        """The scene as ``engine`` can run it (its fallbacks), or an error naming what it lacks."""

    def finished(self, out: Path):
        """The result already finished in ``out`` (a measurement not to repeat), or None."""

    def begin(self, out: Path) -> None:
        """Checks and files the run directory ``out`` needs before any engine runs."""

    def decks(self, dialect: str) -> dict[str, Deck]:
        """Run sub-directory of ``out`` ("" for ``out`` itself) → the deck run there."""

    def inputs(self) -> dict[str, bytes] | None:
        """File name → content every deck reads from its working directory (a restart file)."""

    def workers(self, runner) -> int:
        """How many of the decks may run at once with ``runner``."""

    def analyse(self, records: dict, out: Path):
        """The result of the finished runs (``records``: the keys of :meth:`decks`) in ``out``,
        its result file written there."""

    def default_runner(self):
        """The runner used when none is given."""

    def default_out(self) -> Path:
        """The output directory used when none is given."""


class SceneBase:
    """Defaults of :class:`Scene` for scenes that need no fallback, no set-up, no input files and run
    one deck at a time; ``default_runner`` the in-process library."""

    def for_engine(self, engine):
        return self

    def finished(self, out: Path):
        return None  # finished runs are reused one by one (granwave.measure.run.run_decks), and re-analysed

    def begin(self, out: Path) -> None:
        return None

    def inputs(self) -> dict[str, bytes] | None:
        return None

    def workers(self, runner) -> int:
        return 1

    def default_runner(self, progress: bool = False):
        from ..lammps.runners import LibraryRunner

        return LibraryRunner(progress=progress)

    def default_out(self) -> Path:
        return default_out(type(self).__name__.lower())


def default_out(*parts: str) -> Path:
    """``runs/<parts>_<date-time>``: a new run directory under the working directory."""
    return Path("runs") / f"{'_'.join(parts)}_{time.strftime('%Y%m%d-%H%M%S')}"

def single_record(records):
    """The one run record of a one-deck scene: ``records`` is that record or {"": record}."""
    return records[""] if isinstance(records, dict) else records
