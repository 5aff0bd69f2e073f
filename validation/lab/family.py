"""The family of fits: every (E, ν, isotropic stress, K) run at 2000 beads, its speed at 113 mm by the
laboratory's pickers, and which of them reach the band. Reads the lab studies' JSON files, prints the
table (markdown), writes family.json, the picture family.png, and README.md's family table and answer list
(the blocks between their comment markers).

    python validation/lab/family.py            # from the repository root; no engine, a few seconds

Sources: lab_n2000.json (E 59 GPa at 1.975 bar, K 1, 1.25, 1.5; E 70 GPa isotropic), lab_n2000_rest.json
(E 63 GPa isotropic), combined_e70_n2000.json (E 70 GPa, K 1 and 1.5), family/*.json (validation/lab/family.sh).
A grid point found in two files must agree to 1e-9 (the same samples), else the script stops.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
BAND = (672.0, 746.0)
OLD = ("lab_n2000.json", "lab_n2000_rest.json", "combined_e70_n2000.json")
PICKERS = ("threshold-10%", "aic", "threshold-1%", "sta-lta")
GRID_E = ((59e9, 0.2), (63e9, 0.2), (70e9, 0.2), (73e9, 0.2), (73e9, 0.22))
GRID_P = (1.975e5, 2.975e5)
GRID_K = (1.0, 1.25, 1.5)


def _key(lab: dict, hyp: str, value) -> tuple | None:
    """(E [Pa], ν, isotropic stress σ_xx [Pa], K) of a study row, None for a knob outside the grid."""
    E, nu = lab["youngs_modulus"], lab["poisson_ratio"]
    p = round(0.5 * (lab["pressure"][0] + lab["pressure"][1]), 6)
    if hyp == "baseline":
        return (E, nu, p, 1.0)
    if hyp == "stress_ratio":
        return (E, nu, p, float(value))
    if hyp == "E":
        return (float(value), nu, p, 1.0)
    if hyp == "nu":
        return (E, float(value), p, 1.0)
    return None


def collect(files) -> dict:
    """{(E, ν, σ, K): {"file", "n_seeds", "psi", "Z_mech", "<pol> <method>": (v, std)}} over ``files``."""
    grid: dict = {}
    for f in files:
        d = json.loads(Path(f).read_text())
        if d.get("n") != 2000:
            continue
        for r in d["rows"]:
            k = _key(d["lab"], r["hypothesis"], r["value"])
            if k is None:
                continue
            g = grid.setdefault(k, {})
            name = f"{r['polarization']} {r['method']}"
            val = (r["v"], r["v_err"], r["n_seeds"])
            if name in g and g["_file"] != Path(f).name:
                old = g[name]
                same = all((a is None and b is None) or (a is not None and b is not None and
                                                            math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9))
                           for a, b in zip(old, val))
                if not same:
                    sys.exit(f"{f}: {k} {name} = {val} differs from {g['_file']}'s {old}: not the same samples")
                continue
            g[name] = val
            g.setdefault("_file", Path(f).name)
            g["psi"], g["Z_mech"] = r["psi"], r["Z_mech"]
    return grid


def reach(v) -> str:
    if v is None or not math.isfinite(v):
        return ""
    return "in band" if BAND[0] <= v <= BAND[1] else (f"{v - BAND[0]:+.0f}" if v < BAND[0] else f"{v - BAND[1]:+.0f}")


def fmt(x) -> str:
    v, e, n = x if x else (None, None, 0)
    if v is None or not math.isfinite(v):
        return "—"
    return f"{v:.0f} ± {e:.0f}" if n and n > 1 else f"{v:.0f}"


def table(grid: dict) -> list[str]:
    head = ("| E [GPa] | ν | σ_xx [bar] | K | seeds | ψ | Z_mech | " + " | ".join(f"{p} at 113 mm" for p in PICKERS)
            + " | 10 % | AIC | source |")
    out = [head, "|" + "---|" * (head.count("|") - 1)]
    for E, nu in GRID_E:
        for p in GRID_P:
            for K in GRID_K:
                g = grid.get((E, nu, p, K))
                if g is None:
                    out.append(f"| {E / 1e9:g} | {nu:g} | {p / 1e5:g} | {K:g} | not run | | | " + " | ".join("" for _ in PICKERS)
                               + " | | | |")
                    continue
                vals = [g.get(f"P column {pk} at 113 mm") for pk in PICKERS]
                n = vals[0][2] if vals[0] else 0
                out.append(f"| {E / 1e9:g} | {nu:g} | {p / 1e5:g} | {K:g} | {n} | {g['psi']:.4f} | {g['Z_mech']:.2f} | "
                           + " | ".join(fmt(v) for v in vals)
                           + f" | {reach(vals[0][0] if vals[0] else None)} | {reach(vals[1][0] if vals[1] else None)} | "
                             f"{g['_file']} |")
    return out


def answer(grid: dict) -> list[str]:
    """The README's answer list: every grid point run whose mean speed at 113 mm reaches the band, by the
    10 % threshold (and then also by AIC) or by AIC only."""
    out = []
    for label, by10 in (("by the 10 % threshold (and by AIC)", True), ("by AIC only (the 10 % threshold below the band)", False)):
        items = []
        for (E, nu, p, K), g in sorted(grid.items()):
            t10, aic = g.get("P column threshold-10% at 113 mm"), g.get("P column aic at 113 mm")
            r10 = bool(t10) and t10[0] is not None and BAND[0] <= t10[0] <= BAND[1]
            ra = bool(aic) and aic[0] is not None and BAND[0] <= aic[0] <= BAND[1]
            if (by10 and r10) or (not by10 and ra and not r10):
                items.append(f"  - E {E / 1e9:g} GPa, ν {nu:g}, σ_xx {p / 1e5:g} bar, K {K:g}: {fmt(t10)} m/s by the 10 % "
                             f"threshold, {fmt(aic)} by AIC ({t10[2]} seeds)")
        out += [f"- {label}:"] + (items or ["  - none"])
    n_run = len(grid)
    out += ["", f"({n_run} of the {len(GRID_E) * len(GRID_P) * len(GRID_K)} grid points have run; the others are "
            "\"not run\" in the table above and say nothing either way.)"]
    return out


def _replace(text: str, name: str, lines: list[str]) -> str:
    """``text`` with the block between ``<!-- name -->`` and ``<!-- /name -->`` replaced by ``lines``."""
    start, end = f"<!-- {name} -->", f"<!-- /{name} -->"
    i, j = text.find(start), text.find(end)
    if i < 0 or j < i:
        sys.exit(f"README.md has no {start} ... {end} block")
    return text[: i + len(start)] + "\n" + "\n".join(lines) + "\n" + text[j:]


def plot(grid: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True)
    colors = {1.0: "tab:blue", 1.25: "tab:orange", 1.5: "tab:red"}
    for ax, pk in zip(axes, ("threshold-10%", "aic")):
        ax.axhspan(*BAND, color="0.85", label="laboratory 672-746 m/s")
        for p, ls, mk in ((1.975e5, "-", "o"), (2.975e5, "--", "s")):
            for K in GRID_K:
                pts = [(E / 1e9 + (0.25 if nu == 0.22 else 0.0), *grid[(E, nu, p, K)][f"P column {pk} at 113 mm"][:2])
                       for E, nu in GRID_E if (E, nu, p, K) in grid and grid[(E, nu, p, K)].get(f"P column {pk} at 113 mm")]
                if not pts:
                    continue
                x, v, e = zip(*pts)
                ax.errorbar(x, v, yerr=e, ls=ls, marker=mk, color=colors[K], capsize=2,
                            mfc="white" if p > 2e5 else colors[K], label=f"{p / 1e5:g} bar, K {K:g}")
        ax.set_xlabel("E [GPa] (73.25: E 73 GPa, ν 0.22)")
        ax.set_title(f"{pk} at 113 mm, 2000 beads, seeds 1-3")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("v_P [m/s]")
    axes[1].legend(fontsize=7, loc="lower right")
    fig.suptitle("The family of fits: filled 1.975 bar (the cell), open 2.975 bar (one bar of vacuum inside); "
                 "points are runs, absent points were not run", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> int:
    files = [HERE / f for f in OLD] + sorted((HERE / "family").glob("*.json"))
    grid = collect([f for f in files if f.exists()])
    print("\n".join(table(grid)))
    rows = [{"E": k[0], "nu": k[1], "stress_xx": k[2], "K": k[3], "source": g["_file"], "psi": g["psi"], "Z_mech": g["Z_mech"],
             **{name: list(val) for name, val in g.items() if not name.startswith("_") and name not in ("psi", "Z_mech")}}
            for k, g in sorted(grid.items())]
    (HERE / "family.json").write_text(json.dumps({"band": BAND, "rows": rows}, indent=1) + "\n")
    plot(grid, HERE / "family.png")
    readme = HERE / "README.md"
    text = _replace(readme.read_text(), "family table", table(grid))
    readme.write_text(_replace(text, "family answer", answer(grid)))
    print(f"wrote family.json, family.png and README.md's family table and answer ({len(grid)} grid points run)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
