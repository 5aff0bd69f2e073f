"""The five hypotheses' table of validation/lab/README.md from the rows `granwave study lab --json` wrote.

    python validation/lab/table.py validation/lab/lab_n500.json > validation/lab/table_n500.md
    python validation/lab/table.py validation/lab/lab_n2000.json --pickers   # + every picker on the column
    python validation/lab/table.py validation/lab/lab_n2000.json validation/lab/lab_n2000_rest.json   # one table of two studies

Per hypothesis and value (mean ± std over seeds): ψ, Z_mech, the probe's relaxed and affine v_P, the
probe's v_S, the coherent cross-correlation v_P (a long-wave method), the laboratory picker's v_P at
the box's platen, on the stacked column at 32 mm and at the laboratory's length (where the study ran
the column) and carried to the laboratory's length by the lattice's Airy law, the gap to 672–746 m/s
(of the column's pick where there is one, else of the carried one) and a verdict against the
baseline of the same seeds: closes it (inside the band), narrows it by X m/s (more than the seed
spread), widens it, or no effect (within the seed spread). ``--pickers``: a second table, every
laboratory picker at the box's platen and on the column.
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


PICKERS = ("threshold-1%", "threshold-5%", "threshold-10%", "threshold-20%", "sta-lta", "aic")


def merged(paths: list[str]) -> dict:
    """One study's JSON from several of the same laboratory, size and seeds (e.g. the strongest knobs first,
    the rest later): their rows, each (hypothesis, value, polarization, method) once; a row two files hold
    (the baseline every study runs) must agree (the same samples), else the files are refused."""
    docs = [json.load(open(p)) for p in paths]
    first = docs[0]
    out = {**first, "rows": [], "notes": []}
    seen: dict = {}
    for p, d in zip(paths, docs):
        if (d["lab"], d["n"], d["seeds"]) != (first["lab"], first["n"], first["seeds"]):
            sys.exit(f"{p}: another laboratory, size or seeds than {paths[0]}: not one table")
        for r in d["rows"]:
            k = (r["hypothesis"], r["value"], r["polarization"], r["method"])
            if k in seen:
                a, b = seen[k]["v"], r["v"]
                if not (a == b or (a != a and b != b) or abs(a - b) <= 1e-9 * abs(a)):
                    sys.exit(f"{p}: its {k[0]} {k[1]} {k[2]} {k[3]} ({b}) is not the one of the files before ({a}): not the "
                             "same samples (rerun the older study to summarise it with this granwave)")
                continue
            seen[k] = r
            out["rows"].append(r)
        out["notes"] += [n for n in d.get("notes", []) if n not in out["notes"]]
    return out


def main(paths: list[str], pickers: bool = False) -> None:
    data = merged(paths)
    rows = data["rows"]
    picker = data["lab"]["picker"]
    L = 0.5 * sum(data["lab"]["length"]) * 1e3
    at_lab = f"platen {picker} at {L:.0f} mm"
    col_lab, col_32 = f"column {picker} at {L:.4g} mm", f"column {picker} at 32 mm"
    have_col = any(r["method"] == col_lab for r in rows)
    keys = []
    for r in rows:
        k = (r["hypothesis"], r["value"])
        if k not in keys:
            keys.append(k)
    get = {(r["hypothesis"], r["value"], r["polarization"], r["method"]): r for r in rows}
    lab_key = col_lab if have_col else at_lab
    base = get.get(("baseline", None, "P", lab_key))
    cols = (f" {picker} v_P column 32 mm | {picker} v_P column {L:.0f} mm | {picker} v_P at {L:.0f} mm (carried) |" if have_col
            else f" {picker} v_P at {L:.0f} mm |")
    print(f"| hypothesis | value | ψ | Z_mech | probe v_P | affine v_P | probe v_S | xcorr v_P | {picker} v_P (box) |{cols} "
          "gap | verdict |")
    print("|---" * (14 if have_col else 12) + "|")
    for h, v in keys:
        def g(pol, m):
            return get.get((h, v, pol, m))

        lab = g("P", lab_key)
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
        n_all = len(data["seeds"])
        if lab and h != "baseline" and lab.get("n_seeds", n_all) < n_all:
            verdict += f" ({lab['n_seeds']} of {n_all} seeds)" if lab["n_seeds"] else " (no seed: see the notes)"
        any_ = lab or g("P", "probe")
        psi = f"{any_['psi']:.4f}" if any_ else "—"
        zm = f"{any_['Z_mech']:.2f}" if any_ else "—"
        val = "—" if v is None else f"{v:g}"
        gp = f"{gap:+.0f}" if math.isfinite(gap) else "—"
        picks = (f"{_cell(g('P', col_32))} | {_cell(lab)} | {_cell(g('P', at_lab))}" if have_col else _cell(lab))
        print(f"| {h} | {val} | {psi} | {zm} | {_cell(g('P', 'probe'))} | {_cell(g('P', 'probe-affine'))} | "
              f"{_cell(g('S', 'probe'))} | {_cell(g('P', 'coherent-xcorr'))} | {_cell(g('P', f'platen {picker}'))} | "
              f"{picks} | {gp} | {verdict} |")
    for note in data.get("notes", []):
        if "yielded" in note or "not reached" in note:
            print(f"\n{note}")
    if pickers and have_col:
        print()
        print("| hypothesis | value | " + " | ".join(f"{p} box / 32 / {L:.0f} mm" for p in PICKERS) + " |")
        print("|---|---|" + "---|" * len(PICKERS))
        for h, v in keys:
            cells = [" / ".join(_cell(get.get((h, v, "P", m))) for m in (f"platen {p}", f"column {p} at 32 mm",
                                                                         f"column {p} at {L:.4g} mm")) for p in PICKERS]
            print(f"| {h} | {'—' if v is None else f'{v:g}'} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main([a for a in sys.argv[1:] if not a.startswith("--")], "--pickers" in sys.argv[1:])
