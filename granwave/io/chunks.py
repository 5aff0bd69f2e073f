"""``fix ave/chunk`` output as arrays."""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from ..errors import ReadError
from ._columns import column

__all__ = ["LayerSeries", "read_ave_chunk"]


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


def read_ave_chunk(path: str | os.PathLike, dt: float) -> LayerSeries:
    """Read a ``fix ave/chunk ... ave one`` file written with IDs only (no Coord columns)."""
    try:
        with open(path, encoding="utf-8") as fh:
            lines = fh.read().splitlines()
    except OSError as exc:
        raise ReadError(f"cannot read chunk file {path}: {exc}") from exc
    header = [ln for ln in lines[:3] if ln.startswith("#")]
    if len(header) != 3 or not header[2].startswith("# Chunk Ncount"):
        raise ReadError(f"{path} is not a granwave ave/chunk file (expected '# Chunk Ncount ...' header)")
    columns = tuple(header[2].split()[3:])
    body = "\n".join(ln for ln in lines[3:] if not ln.startswith("#"))
    import warnings

    with warnings.catch_warnings():
        # text mode (whitespace-separated numbers); numpy warns where it stops short of the end
        warnings.simplefilter("error", DeprecationWarning)
        try:
            flat = np.fromstring(body, dtype=np.float64, sep=" ")
        except (DeprecationWarning, ValueError) as exc:
            raise ReadError(f"{path}: malformed chunk data ({exc})") from None
    if flat.size < 3:
        raise ReadError(f"{path} holds no frames")
    nc = int(flat[1])
    width = 2 + len(columns)
    frame = 3 + nc * width  # "step nchunks total" then nc rows
    if flat.size % frame:
        raise ReadError(f"{path} ends in a partial frame ({flat.size} values, {frame} per frame)")
    frames = flat.reshape(-1, frame)
    heads = frames[:, :3].astype(np.int64)
    if np.any(heads[:, 1] != nc):
        raise ReadError(f"{path}: the number of chunks changes between frames")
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
