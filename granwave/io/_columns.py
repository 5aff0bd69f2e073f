"""Column lookup shared by the series types: ``series["vz"]`` with a helpful KeyError."""

from __future__ import annotations

import numpy as np


def column(self, name: str) -> np.ndarray:
    """The array of column ``name`` in ``self.data``; a KeyError lists the columns."""
    try:
        return self.data[name]
    except KeyError:
        raise KeyError(f"no column {name!r}; columns: {', '.join(self.data)}") from None
