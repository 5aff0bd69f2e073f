"""``fix ave/chunk`` output as arrays."""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import ReadError
from ._columns import column

__all__ = ["LayerSeries", "read_ave_chunk", "read_ave_spatial", "read_slabs", "scan_slabs", "slab_kind"]


@dataclass(frozen=True)
class LayerSeries:
    """Per-chunk (per-layer) time series.

    ``steps`` (nf,) int timesteps; ``time`` (nf,) s = steps × dt;
    ``chunks`` (nc,) chunk IDs (layer index + 1 for granwave's layers);
    ``count`` (nf, nc) particles per chunk; ``columns`` the value names as in
    the file header; ``data`` name → (nf, nc) float64 in the deck's units
    (SI: velocities m/s, displacements m).
    """

    steps: np.ndarray
    time: np.ndarray
    chunks: np.ndarray
    count: np.ndarray
    columns: tuple[str, ...]
    data: dict[str, np.ndarray]

    __getitem__ = column


def _flat(path: str | os.PathLike, what: str, head: str, skip: int) -> tuple[tuple[str, ...], np.ndarray]:
    """(value columns, every number after the three header lines) of a slab file whose third header line
    starts with ``head`` (``skip`` names before the value columns); a damaged number is a ReadError."""
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise ReadError(f"cannot read {what} file {path}: {exc}") from exc
    parts = text.split("\n", 3)
    header = [ln for ln in parts[:3] if ln.startswith("#")]
    if len(header) != 3 or not header[2].startswith(head):
        raise ReadError(f"{path} is not a granwave {what} file (expected '{head} ...' header)")
    columns = tuple(header[2].split()[skip:])
    body = parts[3] if len(parts) > 3 else ""
    if "#" in body:  # a comment line after the header (not written by the engines here): left out
        body = "\n".join(ln for ln in body.splitlines() if not ln.startswith("#"))
    with warnings.catch_warnings():
        # text mode (whitespace-separated numbers); numpy warns where it stops short of the end
        warnings.simplefilter("error", DeprecationWarning)
        try:
            flat = np.fromstring(body, dtype=np.float64, sep=" ")
        except (DeprecationWarning, ValueError) as exc:
            raise ReadError(f"{path}: malformed {what} data ({exc})") from None
    return columns, flat


_FORMATS = {"ave/chunk": ("# Chunk Ncount", 3, 3, 2), "ave/spatial": ("# Bin Coord Ncount", 4, 2, 3)}
"""format → (header, names before the values, numbers before a frame's rows, numbers before a row's values)."""


_LAST: list = [None]
"""The last slab file parsed, [(identity, result)] (or [None]). A run's outputs are verified (every number
read) and then read by the analysis in the same process: one parse serves both. The identity is the
file's device, inode, size and modification time (not its path: a finished run is renamed into place),
so a file written or edited since is parsed again; the arrays are read-only, so that no reader can alter
what the next one gets."""


def _identity(path, kind: str) -> tuple | None:
    """(device, inode, size, mtime [ns], kind) of a slab file, None where it cannot be stat'ed."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, kind)  # a run's rename into place keeps all of them


def _frames(path, kind: str) -> tuple[tuple[str, ...], np.ndarray, int, int, bool]:
    """(columns, the whole frames (nf, frame size), rows per frame, row width, whether a cut-short frame follows),
    the frames read-only (see :data:`_LAST`)."""
    key = _identity(path, kind)
    last = _LAST[0]  # one read of the shared entry: another thread may replace it
    if key is not None and last is not None and last[0] == key:
        return last[1]
    result = _parse_frames(path, kind)
    result[1].setflags(write=False)
    _LAST[0] = (key, result) if key is not None else None
    return result


def _parse_frames(path, kind: str) -> tuple[tuple[str, ...], np.ndarray, int, int, bool]:
    head, skip, lead, before = _FORMATS[kind]
    columns, flat = _flat(path, kind, head, skip)
    if flat.size < lead:
        raise ReadError(f"{path} holds no frames")
    nc = int(flat[1])
    width = before + len(columns)
    frame = lead + nc * width
    whole = flat.size // frame
    frames = flat[: whole * frame].reshape(-1, frame)
    if np.any(frames[:, 1].astype(np.int64) != nc):
        raise ReadError(f"{path}: the number of {'chunks' if kind == 'ave/chunk' else 'bins'} changes between frames")
    return columns, frames, nc, width, flat.size % frame != 0


def slab_kind(path: str | os.PathLike) -> str:
    """``ave/chunk`` (LAMMPS) or ``ave/spatial`` (LIGGGHTS), from a slab file's third header line."""
    try:
        with open(path, encoding="utf-8") as fh:
            head = [fh.readline() for _ in range(3)]
    except (OSError, UnicodeDecodeError) as exc:
        raise ReadError(f"cannot read slab file {path}: {exc}") from exc
    return "ave/spatial" if head[2].startswith("# Bin Coord Ncount") else "ave/chunk"


def scan_slabs(path: str | os.PathLike, kind: str | None = None) -> tuple[int, int, bool]:
    """(whole frames, rows per frame, whether a frame cut short follows them) of a slab file, every number
    read; a damaged number or a changing row count is a :class:`ReadError` naming the file."""
    _, frames, nc, _, partial = _frames(path, kind or slab_kind(path))
    return frames.shape[0], nc, partial


def read_ave_chunk(path: str | os.PathLike, dt: float) -> LayerSeries:
    """Read a ``fix ave/chunk ... ave one`` file written with IDs only (no Coord columns)."""
    columns, frames, nc, width, partial = _frames(path, "ave/chunk")
    if partial:
        raise ReadError(f"{path} ends in a partial frame (after {frames.shape[0]} whole frames of {3 + nc * width} values)")
    heads = frames[:, :3].astype(np.int64)
    nf = frames.shape[0]
    arr = frames[:, 3:].reshape(nf, nc, width)
    steps = heads[:, 0]
    return LayerSeries(
        steps=steps,
        time=steps * float(dt),
        chunks=arr[0, :, 0].astype(np.int64),
        count=arr[:, :, 1],
        columns=columns,
        data={c: arr[:, :, 2 + i] for i, c in enumerate(columns)},
    )


def read_ave_spatial(path: str | os.PathLike, dt: float) -> LayerSeries:
    """Read a ``fix ave/spatial ... ave one`` file (LIGGGHTS 3.8, one dimension: "Bin Coord Ncount
    values" rows) as the :class:`LayerSeries` of its bins (IDs 1..n); the Coord column is dropped."""
    columns, frames, nb, width, partial = _frames(path, "ave/spatial")
    if partial:
        raise ReadError(f"{path} ends in a partial frame (after {frames.shape[0]} whole frames of {2 + nb * width} values)")
    arr = frames[:, 2:].reshape(frames.shape[0], nb, width)
    steps = frames[:, 0].astype(np.int64)
    return LayerSeries(steps=steps, time=steps * float(dt), chunks=arr[0, :, 0].astype(np.int64), count=arr[:, :, 2],
                       columns=columns, data={c: arr[:, :, 3 + i] for i, c in enumerate(columns)})


def read_slabs(path: str | os.PathLike, dt: float) -> LayerSeries:
    """A slab file of either engine: ``fix ave/chunk`` (LAMMPS) or ``fix ave/spatial`` (LIGGGHTS)."""
    return read_ave_spatial(path, dt) if slab_kind(path) == "ave/spatial" else read_ave_chunk(path, dt)
