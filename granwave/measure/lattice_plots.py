"""Figures of the lattice study: k–ω spectrum with the theory's branches and the
picked ridge; kinetic energy over time and position (thesis Fig. 4.5);
arrival time against position with the fits."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..plotting import plt, save_figure
from ..signal.arrival import front_fit_speed, kinetic_energy


def plot_wave_analysis(system, wa, disp, out: Path, label: str | None = None) -> list[Path]:
    """Write kw_, ke_ and arrival_<label>.png into ``out`` (label: default the lattice's name);
    returns the paths."""
    name = label or system.lattice
    h = system.layout.h
    v_ref = system.theory.v_P
    paths = []
    # --- k–ω
    spec = wa.spectrum
    kmax = np.pi / h
    wmax = 1.15 * float(np.max(disp.omega[disp.branch("P")]))
    wi = spec.omega <= wmax
    col = spec.amplitude[wi].max(axis=0)
    # only the k bins that carry modes (with the fixed-free extension, every other bin is empty)
    ki = (spec.k <= kmax * 1.0001) & (col >= 1e-3 * col.max())
    A = spec.amplitude[np.ix_(wi, ki)]
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    img = ax.pcolormesh(spec.k[ki], spec.omega[wi], np.log10(A / A.max() + 1e-12), shading="auto", cmap="magma", vmin=-6, vmax=0)
    fig.colorbar(img, ax=ax, label="log10 |V(k, ω)| (normalised)")
    labels = {"P": "theory P branch", "S": "theory S branch (not excited)", "R": "theory rotational branch"}
    for b, pol in enumerate(disp.polarization):
        first = b == disp.branch(pol)[0]
        ax.plot(disp.k, disp.omega[b], color="cyan" if pol == "P" else "white", lw=1.0, ls="-" if pol == "P" else "--",
                label=labels[pol] if first else None)
    r = wa.ridge
    sel = r.k <= kmax
    ax.plot(r.k[sel], r.omega[sel], "o", ms=2.5, mfc="none", mec="lime", label="picked ridge")
    v_f = wa.speeds["fourier"][0]
    kk = np.array([0, 0.5 * kmax])
    ax.plot(kk, v_f * kk, color="yellow", lw=0.8, label=f"fitted long-wave slope {v_f:.5g} m/s")
    ax.set_xlim(0, kmax)
    ax.set_ylim(0, wmax)
    ax.set_xlabel("wave number k [rad/m]")
    ax.set_ylabel("angular frequency ω [rad/s]")
    ax.set_title(f"{system.geometry.kind.title}: space-time FFT of the axial velocity")
    ax.legend(fontsize=7, loc="lower right")
    paths.append(out / f"kw_{name}.png")
    save_figure(fig, paths[-1])
    # --- kinetic energy over time and position
    ke = kinetic_energy(wa.v, system.geometry.mass)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    img = ax.pcolormesh(wa.time * 1e3, wa.x * 1e3, np.log10(ke.T / ke.max() + 1e-12), shading="auto", cmap="viridis", vmin=-8, vmax=0)
    fig.colorbar(img, ax=ax, label="log10 E_kin / max (per layer particle)")
    ax.plot((wa.x - wa.x[1]) / v_ref * 1e3, wa.x * 1e3, "w--", lw=0.8, label=f"x / v_P (theory {v_ref:.5g} m/s)")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("initial position along the axis [mm]")
    ax.set_title(f"{system.geometry.kind.title}: kinetic energy of the propagating wave")
    ax.legend(fontsize=7, loc="lower right")
    paths.append(out / f"ke_{name}.png")
    save_figure(fig, paths[-1])
    # --- arrivals, and their lag behind x/v_P
    nl = system.n_layers
    interior = slice(2, nl - 3)
    fit = front_fit_speed(wa.x[interior], wa.t_u[interior], x_source=wa.x[1])
    d = wa.x[interior] - wa.x[1]
    A = np.column_stack([d, np.cbrt(d), np.ones_like(d)])
    coef, *_ = np.linalg.lstsq(A, wa.t_u[interior], rcond=None)
    straight = (wa.x - wa.x[1]) / v_ref
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(6.0, 6.0), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
    ax.plot(wa.x * 1e3, wa.t_u * 1e3, ".", ms=3, label="first displacement peak")
    ax.plot(wa.x * 1e3, wa.t_ke * 1e3, "x", ms=3, label="first kinetic-energy peak")
    ax.plot(wa.x[interior] * 1e3, (A @ coef) * 1e3, "k-", lw=1, label=f"front fit: v = {fit.v:.5g} ± {fit.v_err:.2g} m/s")
    ax.plot(wa.x * 1e3, straight * 1e3, "r--", lw=0.8, label=f"(x − x_source)/v_P, theory {v_ref:.5g} m/s")
    ax.set_ylabel("arrival time [ms]")
    ax.set_title(f"{system.geometry.kind.title}: arrival time against position")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    ax2.plot(wa.x * 1e3, (wa.t_u - straight) * 1e6, ".", ms=3, label="displacement pick − (x − x_s)/v_P")
    ax2.plot(wa.x * 1e3, (wa.t_ke - straight) * 1e6, "x", ms=3, label="kinetic-energy pick − (x − x_s)/v_P")
    ax2.plot(wa.x[interior] * 1e3, (A @ coef - straight[interior]) * 1e6, "k-", lw=1, label="front fit: b d^(1/3) + c + d(1/v − 1/v_P)")
    ax2.set_xlabel("receiver position along the axis [mm]")
    ax2.set_ylabel("lag [µs]")
    ax2.legend(fontsize=7)
    ax2.grid(alpha=0.3)
    paths.append(out / f"arrival_{name}.png")
    save_figure(fig, paths[-1])
    return paths
