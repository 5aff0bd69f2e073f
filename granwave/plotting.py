"""Figures (matplotlib, non-interactive Agg backend), written atomically."""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ._atomic import atomic_write  # noqa: E402
from .theory.dispersion import Dispersion  # noqa: E402

_COLOURS = {"P": "tab:blue", "S": "tab:orange", "R": "tab:green"}
_NAMES = {"P": "P (longitudinal)", "S": "S (transverse)", "R": "rotational"}


def save_figure(fig, path: str | os.PathLike) -> None:
    """Save ``fig`` to ``path`` atomically and close it (format from the suffix)."""
    fmt = os.path.splitext(str(path))[1].lstrip(".") or "png"
    atomic_write(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=150, bbox_inches="tight"))
    plt.close(fig)


def plot_dispersion(disp: Dispersion, path: str | os.PathLike, title: str | None = None) -> None:
    """k–ω plot of all branches, coloured by polarisation, with the sample's k range."""
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    seen = set()
    for b, pol in enumerate(disp.polarization):
        label = None if pol in seen else _NAMES[pol]
        seen.add(pol)
        ax.plot(disp.k, disp.omega[b], color=_COLOURS[pol], lw=1.6, label=label)
    kk = np.array([0.0, disp.k.max() * 0.25])
    ax.plot(kk, disp.v_P * kk, "k--", lw=0.8, label=f"long-wave P slope {disp.v_P:.4g} m/s")
    for kx, name in ((disp.k_min, "k_min"), (disp.k_max, "k_max")):
        if kx is not None:
            ax.axvline(kx, color="grey", lw=0.6, ls=":")
            ax.annotate(name, (kx, 0), textcoords="offset points", xytext=(2, 2), fontsize=7, color="grey")
    ax.set_xlabel("wave number k [rad/m]")
    ax.set_ylabel("angular frequency ω [rad/s]")
    d = ", ".join(f"{x:.3g}" for x in disp.direction)
    ax.set_title(title or f"{disp.lattice}: dispersion along ({d})")
    ax.set_xlim(0, disp.k.max())
    ax.set_ylim(bottom=min(0.0, float(np.min(disp.omega))))
    ax.legend(fontsize=8, loc="best")
    ax.grid(alpha=0.3)
    save_figure(fig, path)
