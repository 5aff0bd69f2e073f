"""The five hypotheses' table of validation/lab/README.md from the rows `granwave study lab --json` wrote.

    python validation/lab/table.py validation/lab/lab_n500.json > validation/lab/table_n500.md

Per hypothesis and value (mean ± std over seeds): ψ, Z_mech, the probe's relaxed and affine v_P, the
probe's v_S, the coherent cross-correlation v_P (a long-wave method), the laboratory picker's v_P at
the box's platen and carried to the laboratory's length (the lattice's Airy law), its gap to 672–746
m/s and a verdict against the baseline of the same seeds: closes it (inside the band), narrows it by
X m/s (more than the seed spread), widens it, or no effect (within the seed spread).
"""

from __future__ import annotations

import json
import math
import sys


def _cell(r):
    if r is None or r["v"] is None or not math.isfinite(r["v"]):
        return "—"
    e = r["v_err"]
    return f"{r['v']:.0f}" + (f" ± {e:.0f}" if e is not None and math.isfinite(e) and e > 0 else "")


def main(path: str) -> None:
    data = json.load(open(path))
    rows = data["rows"]
    picker = data["lab"]["picker"]
    L = 0.5 * sum(data["lab"]["length"]) * 1e3
    at_lab = f"platen {picker} at {L:.0f} mm"
    keys = []
    for r in rows:
        k = (r["hypothesis"], r["value"])
        if k not in keys:
            keys.append(k)
    get = {(r["hypothesis"], r["value"], r["polarization"], r["method"]): r for r in rows}
    base = get.get(("baseline", None, "P", at_lab))
    print(f"| hypothesis | value | ψ | Z_mech | probe v_P | affine v_P | probe v_S | xcorr v_P | {picker} v_P (box) | "
          f"{picker} v_P at {L:.0f} mm | gap | verdict |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for h, v in keys:
        def g(pol, m):
            return get.get((h, v, pol, m))

        lab = g("P", at_lab)
        gap = lab["gap"] if lab else float("nan")
        verdict = "—"
        if lab and base and math.isfinite(gap) and h != "baseline":
            spread = math.hypot(base["v_err"] or 0.0, lab["v_err"] or 0.0)
            d = abs(base["gap"]) - abs(gap)
            if gap == 0:
                verdict = "closes it"
            elif d > spread:
                verdict = f"narrows it by {d:.0f} m/s"
            elif d < -spread:
                verdict = f"widens it by {-d:.0f} m/s"
            else:
                verdict = "no effect (within the seed spread)"
        any_ = lab or g("P", "probe")
        psi = f"{any_['psi']:.4f}" if any_ else "—"
        zm = f"{any_['Z_mech']:.2f}" if any_ else "—"
        val = "—" if v is None else f"{v:g}"
        gp = f"{gap:+.0f}" if math.isfinite(gap) else "—"
        print(f"| {h} | {val} | {psi} | {zm} | {_cell(g('P', 'probe'))} | {_cell(g('P', 'probe-affine'))} | "
              f"{_cell(g('S', 'probe'))} | {_cell(g('P', 'coherent-xcorr'))} | {_cell(g('P', f'platen {picker}'))} | "
              f"{_cell(lab)} | {gp} | {verdict} |")


if __name__ == "__main__":
    main(sys.argv[1])
