"""The contact network of 2000-bead packings against the DEM: moduli, vibrations, cost, and the K = 1.5 case.

    python validation/network/run.py RUNS [--iso n2000_s1 n2000_s2 n2000_s3] [--k15 k15_s1 k15_s2 k15_s3]
                                     [--side-by-side n2000_s1]
                                     [--json validation/network/network.json]

RUNS holds the packings (``granwave pack --n 2000 --seed S --out RUNS/n2000_sS``, and ``--stress-ratio 1.5``
for ``RUNS/k15_sS``) with, for each isotropic one, its DEM probe (``granwave probe RUNS/n2000_sS``: every
column at ±1e-6) and its waves (``granwave wave RUNS/n2000_sS --spectral``, ``... --polarization S``), and
for each K = 1.5 one the DEM probe of C33 and C55 at two strains (``Packing.probe(e, out=DIR/probe_zxz_<e>,
columns=("z", "xz"))`` for e = 1e-6 and 1e-7). Whatever of these is missing is run first (fresh DEM runs,
timed); what is there is read back. The cost of a DEM probe that this script did not run is read from the
``/usr/bin/time -v`` log ``RUNS/probe_<packing>.err`` where one exists (user + system CPU seconds of the
command and its engine processes; its elapsed wall time).

Per isotropic packing: ``granwave probe DIR --method network --spectra --json`` (a fresh network directory,
timed as a child process: wall and CPU), the network's 6 x 6 against the DEM probe's (relative to the
largest entry), the network's ω(k), Γ(k) at the box's k along z against the wave's mode fits
(``fourier-modes``) and the wave's mode table against the network's response to the same kick, the
spectral ratio's c(f) and Q(f) and its cut-off beside the network's, and the cost of each side.
Per K = 1.5 packing: the network's C33 and C55 sticking and with the contacts at (and above 0.999 of)
their Coulomb limit sliding, beside the DEM probe's at both strains, and the fractions of contacts at
and near the limit. Writes the JSON and prints the tables that README.md quotes.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

GRANWAVE = Path(sys.executable).parent / "granwave"


def timed(cmd: list[str]) -> tuple[subprocess.CompletedProcess, float, float]:
    """(completed process, wall [s], CPU [s] of it and its descendants)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    return proc, wall, cpu


def time_log(path: Path) -> dict | None:
    """{wall_s, cpu_s} from a ``/usr/bin/time -v`` log, or None."""
    if not path.exists():
        return None
    text = path.read_text(errors="replace")
    u = re.search(r"User time \(seconds\): ([\d.]+)", text)
    s = re.search(r"System time \(seconds\): ([\d.]+)", text)
    e = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", text)
    if not (u and s and e):
        return None
    parts = [float(x) for x in e.group(1).split(":")]
    wall = sum(p * 60**k for k, p in enumerate(reversed(parts)))
    return {"wall_s": wall, "cpu_s": float(u.group(1)) + float(s.group(1)), "from": str(path)}


def load_avg() -> float:
    return float(Path("/proc/loadavg").read_text().split()[0])


def network_command(pack: Path) -> tuple[dict, dict]:
    """The network probe with spectra in a fresh directory: (its JSON, {wall_s, cpu_s, load})."""
    out = pack / "network"
    if out.exists():
        shutil.rmtree(out)
    load = load_avg()
    proc, wall, cpu = timed([str(GRANWAVE), "probe", str(pack), "--method", "network", "--json"])
    data = json.loads(proc.stdout)
    # the spectra in a second command: the moduli's cost stands alone
    proc2, wall2, cpu2 = timed([str(GRANWAVE), "probe", str(pack), "--method", "network", "--spectra", "--json"])
    return data, {"wall_s": wall, "cpu_s": cpu, "load": load, "analysis_cpu_s": data["network"]["wall_s"]["analysis_cpu"],
                  "engine_wall_s": data["network"]["wall_s"]["engine"], "spectra_wall_s": wall2, "spectra_cpu_s": cpu2}


def dem_probe(pack: Path, runs: Path) -> tuple[dict, dict]:
    """The DEM probe (every column, ±1e-6): its probe.json and its cost."""
    done = pack / "probe_1e-06" / "probe.json"
    cost = time_log(runs / f"probe_{pack.name}.err")
    if not done.exists():
        load = load_avg()
        _, wall, cpu = timed([str(GRANWAVE), "probe", str(pack), "--json"])
        cost = {"wall_s": wall, "cpu_s": cpu, "load": load, "from": "this script"}
    return json.loads(done.read_text()), cost


def side_by_side(pack: Path) -> dict:
    """The network command and a fresh DEM probe (every column, ±1e-6, into a temporary directory), one after
    the other at the same load: {network, dem: {wall_s, cpu_s}, load_start, load_end}."""
    import tempfile

    load = load_avg()
    _, wall, cpu = timed([str(GRANWAVE), "probe", str(pack), "--method", "network", "--json"])
    with tempfile.TemporaryDirectory(dir=pack) as tmp:
        _, dwall, dcpu = timed([str(GRANWAVE), "probe", str(pack), "--out", str(Path(tmp) / "probe"), "--json"])
    return {"network": {"wall_s": wall, "cpu_s": cpu}, "dem": {"wall_s": dwall, "cpu_s": dcpu},
            "load_start": load, "load_end": load_avg()}


def iso_row(pack: Path, runs: Path) -> dict:
    import granwave
    from granwave.measure.network import read_network

    dem, dem_cost = dem_probe(pack, runs)
    net, net_cost = network_command(pack)
    C, D = np.array(net["C_voigt"]), np.array(dem["result"]["C_voigt"])
    big = float(np.max(np.abs(D)))
    row = {
        "packing": pack.name, "n": net["network"]["n"], "Z": net["network"]["Z"],
        "C_network": C.tolist(), "C_dem": D.tolist(),
        "max_dev": float(np.max(np.abs(C - D)) / big),
        "C33": [C[2, 2], D[2, 2]], "C55": [C[4, 4], D[4, 4]],
        "C33_rel": C[2, 2] / D[2, 2] - 1, "C55_rel": C[4, 4] / D[4, 4] - 1,
        "affine_max_dev": float(np.max(np.abs(np.array(net["C_affine"]) - np.array(dem["result"]["C_affine"]))) / big),
        "v_P": [net["v_P"], dem["result"]["v_P"]], "coulomb": net["network"]["coulomb"],
        "n_rattlers": net["network"]["n_rattlers"], "asymmetry": net["network"]["asymmetry"],
        "cost": {"network": net_cost, "dem": dem_cost,
                 "dem_cases_wall_s": float(sum(r["wall_s"] for r in dem.get("runs", {}).values()))},
    }
    # the contacts near their Coulomb limit, sliding: what the probe's finite strain does to them
    from granwave.theory.network import network_moduli

    netw = read_network(pack / "network", granwave.Packing.load(pack))
    for th in (0.999, 0.99):
        Cs = network_moduli(netw, coulomb="slide", slide_above=th).C_relaxed
        row[f"slide_above_{th:g}"] = {"max_dev": float(np.max(np.abs(Cs - D)) / big), "C33_rel": Cs[2, 2] / D[2, 2] - 1,
                                      "C55_rel": Cs[4, 4] / D[4, 4] - 1}
    small = pack / "probe_zxz_1e-07" / "probe.json"
    if small.exists():
        D7 = np.array(json.loads(small.read_text())["result"]["C_voigt"], dtype=float)
        row["dem_1e-07"] = {"C33": D7[2, 2], "C55": D7[4, 4], "C33_rel": C[2, 2] / D7[2, 2] - 1, "C55_rel": C[4, 4] / D7[4, 4] - 1}
    # the network's stability: its lowest eigenvalue (ARPACK, about a minute on 2000 beads) against the top one
    import scipy.sparse.linalg as sla

    from granwave.theory.network_modes import dynamical_matrix

    Dm, _ = dynamical_matrix(netw)
    lam = [float(sla.eigsh(Dm, k=1, which=w, return_eigenvectors=False, tol=1e-6, maxiter=20000)[0]) for w in ("SA", "LA")]
    row["lambda_min_over_max"] = lam[0] / lam[1]
    sp = json.loads((pack / "network" / "spectra.json").read_text())
    row["dos"] = {k: sp["dos"][k] for k in ("omega_max", "cutoff", "method")}
    row["peaks"] = {k: v[:8] for k, v in sp["peaks"].items()}
    row["peak_top_k"] = {k: v[-1] for k, v in sp["peaks"].items()}  # the box's largest k along the axis
    row["waves_vs_network"] = sp["waves"]
    # the network's long-wave limit from its own per-mode fits of the same modes (when spectra.json predates it)
    from granwave.signal.fourier import Ridge, low_k_speed

    for w in sp["waves"].values():
        rows = [r for r in w.get("rows", []) if r["used"]]
        if rows and not (w.get("fourier_modes") or {}).get("network"):
            k = np.array([r["k"] for r in rows])
            fit = low_k_speed(Ridge(k, np.array([r["omega_network"] for r in rows]), np.ones_like(k)), k.max() * (1 + 1e-12), order=1)
            w["fourier_modes_network"] = fit.v
    row["spectra_wall_s"] = sp["wall_s"]
    for pol, name in (("P", "wave_1e-06"), ("S", "wave_S_1e-06")):
        f = pack / name / "wave.json"
        if not f.exists():
            continue
        w = json.loads(f.read_text())
        modes = {r["method"]: r for r in w["rows"]}.get("fourier-modes")
        entry = {"fourier_modes_v": modes["v"] if modes else None, "modes": w["modes"][:8]}
        key = "L z" if pol == "P" else "T z (x)"
        if key in sp["peaks"] and modes and modes["v"]:
            entry["network_c_k1"] = sp["peaks"][key][0]["c"]
            entry["network_c_k1_rel"] = sp["peaks"][key][0]["c"] / modes["v"] - 1
        wr = granwave.load(pack / name)
        if wr.spectral:  # its c(f), Q(f) (none where its note says why) and its cut-off, the far slab's 1e-2 edge
            ssp = wr.spectral
            entry["spectral"] = {"f": ssp.f.tolist(), "c": ssp.c.tolist(), "Q": ssp.data.get("attenuation", {}).get("Q", []),
                                 "cutoff_frequency": ssp.data.get("cutoff_frequency"), "note": ssp.note}
        row[f"wave_{pol}"] = entry
    return row


def k15_row(pack: Path) -> dict:
    import granwave
    from granwave.measure.network import read_network
    from granwave.theory.network import network_moduli

    pk = granwave.Packing.load(pack)
    for e in (1e-6, 1e-7):
        d = pack / f"probe_zxz_{e:g}"
        if not (d / "probe.json").exists():
            pk.probe(e, out=d, columns=("z", "xz"))
    if not (pack / "network" / "probe.json").exists():
        pk.network()
    net = read_network(pack / "network", pk)
    rho = pk.rho_bulk
    row = {"packing": pack.name, "n": net.n, "Z_mech": pk.state.Z_mech, "psi": pk.state.volume_fraction,
           "stress": np.diag(net.virial()).tolist()}
    mob = net.mobilisation
    row["coulomb"] = {"at_limit": float(np.mean(net.at_limit)), "above_0.999": float(np.mean(mob >= 0.999)),
                      "above_0.99": float(np.mean(mob >= 0.99)), "above_0.9": float(np.mean(mob >= 0.9))}
    net_rows = {}
    for name, mode, th in (("stick", "stick", 1.0), ("slide at the limit", "slide", 1 - 1e-9), ("slide above 0.999", "slide", 0.999)):
        m = network_moduli(net, coulomb=mode, slide_above=th)
        net_rows[name] = {"C33": float(m.C_relaxed[2, 2]), "C55": float(m.C_relaxed[4, 4]),
                          "v_P": math.sqrt(m.C_relaxed[2, 2] / rho), "v_S": math.sqrt(m.C_relaxed[4, 4] / rho),
                          "residual": m.residual}
        if name == "stick":
            net_rows[name]["C33_affine"] = float(m.C_affine[2, 2])
    row["network"] = net_rows
    # the DEM wave (where run: granwave wave RUNS/k15_sS) against the elastic network's response to its kick
    if (pack / "wave_1e-06" / "wave.json").exists():
        from granwave.measure.network_spectra import wave_against_network

        row["waves_vs_network"] = wave_against_network(pk, net)
    row["dem"] = {}
    for e in (1e-6, 1e-7):
        p = granwave.load(pack / f"probe_zxz_{e:g}")
        row["dem"][f"{e:g}"] = {"C33": float(p.C_voigt[2, 2]), "C55": float(p.C_voigt[4, 4]),
                                "v_P": p.speeds["probe"].value, "v_S": p.speeds["probe-shear"].value,
                                "C33_affine": float(p.C_affine[2, 2])}
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", type=Path)
    ap.add_argument("--iso", nargs="*", default=["n2000_s1", "n2000_s2", "n2000_s3"])
    ap.add_argument("--k15", nargs="*", default=["k15_s1", "k15_s2", "k15_s3"])
    ap.add_argument("--json", type=Path, default=Path(__file__).parent / "network.json")
    ap.add_argument("--fresh", action="store_true", help="drop the packings an earlier run wrote into --json")
    ap.add_argument("--side-by-side", nargs="*", default=[], metavar="PACKING",
                    help="also time the network command and a fresh DEM probe of these packings one after the other")
    a = ap.parse_args(argv)
    out = {"date": time.strftime("%Y-%m-%d %H:%M"), "load_start": load_avg(), "iso": [], "k15": []}
    old = json.loads(a.json.read_text()) if a.json.exists() and not a.fresh else {}
    if old:  # packings measured by an earlier run and not given now are kept
        out["iso"] = [r for r in old.get("iso", []) if r["packing"] not in a.iso]
        out["k15"] = [r for r in old.get("k15", []) if r["packing"] not in a.k15]
        out["earlier"] = old.get("earlier", []) + [{k: old.get(k) for k in ("date", "load_start", "load_end")}]
    for name in a.iso:
        r = iso_row(a.runs / name, a.runs)
        out["iso"].append(r)
        out["iso"].sort(key=lambda x: x["packing"])
        c = r["cost"]
        print(f"{name}: 6x6 max dev {r['max_dev']:.2e} (affine {r['affine_max_dev']:.2e}); C33 {r['C33_rel']:+.2e}, C55 "
              f"{r['C55_rel']:+.2e}; network {c['network']['wall_s']:.1f} s wall, {c['network']['cpu_s']:.1f} s CPU; DEM "
              f"{(c['dem'] or {}).get('wall_s', float('nan')):.0f} s wall, {(c['dem'] or {}).get('cpu_s', float('nan')):.0f} s CPU",
              flush=True)
        for pol in ("P", "S"):
            w = r.get(f"wave_{pol}")
            if w and "network_c_k1_rel" in w:
                print(f"  {pol}: wave fourier-modes {w['fourier_modes_v']:.1f} m/s, network c(k1) {w['network_c_k1_rel']:+.2%}")
    if a.side_by_side:
        out["side_by_side"] = {name: side_by_side(a.runs / name) for name in a.side_by_side}
    elif "side_by_side" in old:
        out["side_by_side"] = old["side_by_side"]
    for name, c in out.get("side_by_side", {}).items():
        print(f"{name} side by side: network {c['network']['wall_s']:.1f} s wall, {c['network']['cpu_s']:.1f} s CPU; DEM "
              f"{c['dem']['wall_s']:.1f} s wall, {c['dem']['cpu_s']:.1f} s CPU", flush=True)
    for name in a.k15:
        if not (a.runs / name / "packing.json").exists():
            print(f"{name}: no packing, skipped")
            continue
        r = k15_row(a.runs / name)
        out["k15"].append(r)
        out["k15"].sort(key=lambda x: x["packing"])
        print(f"{name}: at the Coulomb limit {r['coulomb']['at_limit']:.1%}, above 0.999 {r['coulomb']['above_0.999']:.1%}; "
              + "; ".join(f"network {k} v_P {v['v_P']:.1f}" for k, v in r["network"].items()) + "; "
              + "; ".join(f"DEM {e} v_P {v['v_P']:.1f}" for e, v in r["dem"].items()), flush=True)
    out["load_end"] = load_avg()
    a.json.write_text(json.dumps(out, indent=1))
    tables = a.json.with_name("tables.md")
    tables.write_text(markdown(out))
    print(f"wrote {a.json} and {tables}")
    return 0


def _f(x, fmt=".1f"):
    return "–" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, fmt)


def markdown(out: dict) -> str:
    """The tables README.md quotes, from the JSON."""
    L = [f"Generated by `python validation/network/run.py` on {out['date']} (load average {out['load_start']:.1f} at the "
         f"start, {out['load_end']:.1f} at the end, 2 cores shared).", "",
         "## Moduli: network against the DEM probe (2000 beads, 2 bar, ±1e-6)", "",
         "| packing | max abs(C_net − C_DEM) / max C | affine | C33 net/DEM − 1 | C55 net/DEM − 1 | √(mean M / ρ) net / DEM [m/s] | "
         "contacts at / above 0.99 of the Coulomb limit | λ_min/λ_max |", "|---|---|---|---|---|---|---|---|"]
    for r in out["iso"]:
        co = r["coulomb"]
        L.append(f"| {r['packing']} | {r['max_dev']:.2e} | {r['affine_max_dev']:.2e} | {r['C33_rel']:+.2e} | {r['C55_rel']:+.2e} | "
                 f"{r['v_P'][0]:.2f} / {r['v_P'][1]:.2f} | {co['at_limit']:.3%} / {co['above_0.99']:.3%} | "
                 f"{r.get('lambda_min_over_max', float('nan')):.1e} |")
    L += ["", "The same with the contacts at or above 0.99 of their Coulomb limit sliding (what the probe's ±1e-6 does to "
          "those it loads), and against the DEM probe at ±1e-7 where it was run (columns z and xz):", ""]
    for r in out["iso"]:
        sl = r["slide_above_0.99"]
        line = (f"- {r['packing']}: sliding above 0.99: max dev {sl['max_dev']:.2e}, C33 {sl['C33_rel']:+.2e}, C55 "
                f"{sl['C55_rel']:+.2e}")
        if "dem_1e-07" in r:
            line += f"; elastic network against the DEM probe at 1e-7: C33 {r['dem_1e-07']['C33_rel']:+.2e}, C55 {r['dem_1e-07']['C55_rel']:+.2e}"
        L.append(line)
    L += ["", "## Cost", "", "The network command as run here; the DEM probe as it was run (its `/usr/bin/time -v` log, a machine "
          "shared with other runs: its wall time is not comparable, its CPU time nearly so; the side-by-side line below is "
          "the comparison).", "",
          "| packing | network: command wall [s] | command CPU [s] | analysis CPU [s] | DEM probe: wall [s] | CPU [s] | "
          "CPU ratio | wall ratio |", "|---|---|---|---|---|---|---|---|"]
    for r in out["iso"]:
        n, d = r["cost"]["network"], r["cost"]["dem"] or {}
        cpu_net = n["analysis_cpu_s"] + 0.0
        L.append(f"| {r['packing']} | {n['wall_s']:.1f} | {n['cpu_s']:.1f} | {n['analysis_cpu_s']:.2f} | {_f(d.get('wall_s'), '.0f')} | "
                 f"{_f(d.get('cpu_s'), '.0f')} | {_f(d.get('cpu_s', float('nan')) / n['cpu_s'], '.0f')} (command), "
                 f"{_f(d.get('cpu_s', float('nan')) / cpu_net, '.0f')} (analysis) | {_f(d.get('wall_s', float('nan')) / n['wall_s'], '.0f')} |")
    for name, c in out.get("side_by_side", {}).items():
        n, d = c["network"], c["dem"]
        L += ["", f"Side by side on {name} (the network command, then a fresh DEM probe, load average "
              f"{c['load_start']:.1f} → {c['load_end']:.1f}): network {n['wall_s']:.1f} s wall, {n['cpu_s']:.1f} s CPU; "
              f"DEM probe {d['wall_s']:.1f} s wall, {d['cpu_s']:.1f} s CPU: {d['wall_s'] / n['wall_s']:.0f}× the wall time, "
              f"{d['cpu_s'] / n['cpu_s']:.0f}× the CPU time of the whole command."]
    L += ["", "## Waves: the network's modes against the DEM wave's (along z)", "",
          "| packing | pol | wave fourier-modes [m/s] | network, same fit of its own response [m/s] | network c(k1) [m/s] | "
          "per-mode ω, network/wave − 1 (m = 1..8) |", "|---|---|---|---|---|---|"]
    for r in out["iso"]:
        for name, w in r["waves_vs_network"].items():
            fm = w.get("fourier_modes") or {}
            net_fit = fm.get("network") or w.get("fourier_modes_network")
            pol = w["polarization"]
            ck = r["peaks"]["L z" if pol == "P" else "T z (x)"][0]["c"]
            L.append(f"| {r['packing']} | {pol} | {_f(fm.get('wave') or r.get(f'wave_{pol}', {}).get('fourier_modes_v'))} | "
                     f"{_f(net_fit)} | {ck:.1f} | " + ", ".join(f"{x['rel']:+.1e}" for x in w.get("rows", [])) + " |")
    L += ["", "## The spectral ratio of the same P wave beside the network's spectrum", ""]
    for r in out["iso"]:
        sp, dos = (r.get("wave_P") or {}).get("spectral"), r["dos"]
        if not sp:
            continue
        cf = ", ".join(f"{f / 1e3:.0f} kHz {c:.0f} m/s Q {q:.3g}" for f, c, q in zip(sp["f"], sp["c"], sp["Q"] or [math.nan] * len(sp["f"])))
        L.append(f"- {r['packing']}: c(f), Q(f): {cf or 'none (' + sp['note'].split(':')[0] + ')'}; the far slab's spectrum "
                 f"ends (1e-2 of its peak) at {_f((sp['cutoff_frequency'] or math.nan) / 1e3, '.0f')} kHz; the network's g(ω) "
                 f"holds 99 % of its modes below {dos['cutoff'] / 2e3 / math.pi:.0f} kHz, its top at {dos['omega_max'] / 2e3 / math.pi:.0f} kHz, "
                 f"its S_L(k, ω) peak at the box's largest k along z ({r['peak_top_k']['L z']['k']:.3g} rad/m) at "
                 f"{r['peak_top_k']['L z']['f'] / 1e3:.0f} kHz")
    L += ["", "## ω(k), Γ(k) of the network along z (seed rows: f [kHz], c [m/s], 1/Q = Γ/ω)", ""]
    for r in out["iso"]:
        for key, rows in r["peaks"].items():
            L.append(f"- {r['packing']} S_{key}: " + "; ".join(f"{x['f'] / 1e3:.1f} kHz, {x['c']:.0f} m/s, {x['inverse_q']:.2g}"
                                                              for x in rows[:8]))
    L += ["", "## K = 1.5 (σ_xx = σ_yy = 2 bar held): the network's C33 beside the DEM probe's at two strains", "",
          "| packing | at the limit | above 0.999 | network v_P stick / slide at limit / slide above 0.999 [m/s] | "
          "DEM v_P at 1e-6 / 1e-7 [m/s] | network v_S stick | DEM v_S 1e-6 / 1e-7 |", "|---|---|---|---|---|---|---|"]
    for r in out["k15"]:
        n, d, co = r["network"], r["dem"], r["coulomb"]
        L.append(f"| {r['packing']} | {co['at_limit']:.1%} | {co['above_0.999']:.1%} | "
                 f"{n['stick']['v_P']:.1f} / {n['slide at the limit']['v_P']:.1f} / {n['slide above 0.999']['v_P']:.1f} | "
                 f"{d['1e-06']['v_P']:.1f} / {d['1e-07']['v_P']:.1f} | {n['stick']['v_S']:.1f} | "
                 f"{d['1e-06']['v_S']:.1f} / {d['1e-07']['v_S']:.1f} |")
    for r in out["k15"]:
        for name, w in r.get("waves_vs_network", {}).items():
            fm = w.get("fourier_modes") or {}
            L.append(f"- {r['packing']} {name}: the DEM wave's modes against the elastic network's response to the same kick, "
                     "ω network/wave − 1: " + ", ".join(f"{x['rel']:+.1e}" for x in w.get("rows", []))
                     + f"; long-wave mode fit: wave {_f(fm.get('wave'))}, network {_f(fm.get('network'))} m/s")
    return "\n".join(L) + "\n"


if __name__ == "__main__":
    sys.exit(main())
