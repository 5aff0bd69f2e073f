"""The JSON record a finished run directory holds."""

from __future__ import annotations

import json
import os
from pathlib import Path

from ..errors import ReadError

__all__ = ["read_record"]


def read_record(run_dir: str | os.PathLike) -> dict:
    """The record of a *finished* run; a directory without one is incomplete."""
    p = Path(run_dir) / "record.json"
    if not p.exists():
        hint = " (its run failed: see failed/)" if (Path(run_dir) / "failed").exists() else ""
        raise ReadError(f"{run_dir} holds no finished run: record.json is missing{hint}")
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise ReadError(f"cannot read {p}: {exc}") from exc
