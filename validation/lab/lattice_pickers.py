"""Hypothesis 1 on the known answer: the laboratory's pickers against the travel length on the Hertz FCC
glass column (r 0.45 mm, E 59 GPa, nu 0.2, mu 0.3, 1.975 bar, kicked, fixed bottom), from the exact
column response (granwave.theory.column, the lattice's branch along z; no engine: the engine agrees to
2e-4, tests/test_firstbreak.py). Writes lattice_pickers.json and prints a markdown table.

    python validation/lab/lattice_pickers.py
"""

import json
import math
import time
from pathlib import Path

import numpy as np

from granwave import LatticeSystem, LatticeWave
from granwave.contact import HertzMindlin
from granwave.signal.firstbreak import LAB_PICKERS, first_break_samples
from granwave.theory.column import branch_on_q, column_velocity

t0 = time.perf_counter()
DIST_MM = (7.6, 14.0, 32.0, 113.0)
s = LatticeSystem("fcc", (3, 3, 200), radius=4.5e-4, density=2500.0, contact=HertzMindlin(59e9, 0.2), friction=0.3,
                  pressure=1.975e5)
w = LatticeWave(s)
h, v_P = s.layout.h, s.theory.v_P
q, wq = branch_on_q(*w.branch, h)
layers = np.array([1 + round(d * 1e-3 / h) for d in DIST_MM])
T = 1.6 * (layers[-1] - 1) * h / v_P
dt = math.pi / (wq.max() * 10.0)  # 20 samples per period of the branch top
t = np.arange(int(T / dt)) * dt
v = column_velocity(q, wq, layers, t)  # semi-infinite: the far platen's own reflection is not modelled
rows = []
for p in LAB_PICKERS:
    for i, n in enumerate(layers):
        d = (n - 1) * h
        tb = first_break_samples(v[:, i], p) * dt
        rows.append({"picker": p, "distance_mm": d * 1e3, "v": d / tb, "excess": d / tb / v_P - 1.0})
out = {"v_P": v_P, "layer_spacing_m": h, "rows": rows, "wall_s": time.perf_counter() - t0}
Path(__file__).with_name("lattice_pickers.json").write_text(json.dumps(out, indent=1))
print(f"Hertz FCC glass column, v_P = {v_P:.1f} m/s (long-wave); first-break speed [m/s] by travel distance")
print("| picker | " + " | ".join(f"{d:g} mm" for d in DIST_MM) + " |")
print("|---|" + "---|" * len(DIST_MM))
for p in LAB_PICKERS:
    vals = [r for r in rows if r["picker"] == p]
    print(f"| {p} | " + " | ".join(f"{r['v']:.0f} ({r['excess']:+.1%})" for r in vals) + " |")
print(f"wall {out['wall_s']:.1f} s")
