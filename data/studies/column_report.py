#!/usr/bin/python3
"""The column study's numbers (issue #13; docs/reproduction.md): fits every point of one or more
`lfo-sim sweep` folders with lfo-model and writes, per sweep, under --out:

    NAME.json       lfo-model fit DIR --json as {"ensembles": [...], "power_laws": [...]} (every key of
                    every point, and the power laws; empty when fewer than 3 values of S)
    NAME.csv        lfo-model fit DIR --csv
    NAME.md         the tables docs/reproduction.md quotes: per point ω₀, ω₀T, A₀, I₀, Q, the
                    models' ratios and m_g/m_s with their errors; the power laws; the per-claim
                    figures (A₀(400)/A₀(64), the A = 0.4/1 collapse, the models' ranges); and the
                    set's cost (runs, events, wall time) from its summary.json files

    /usr/bin/python3 data/studies/column_report.py --lfo-model build/tools/lfo-model \
        --out data/results runs/column-study runs/width-study

Unfinished runs are left out (lfo-model says how many); each table says how many runs made
each point. Needs Debian's python3-numpy (use /usr/bin/python3).
"""
import glob
import json
import math
import os
import subprocess
import sys
import tomllib

from lfo_results import read_spectrum, study_arguments


def fit(lfo_model, sweep, fmt):
    out = subprocess.run([lfo_model, "fit", sweep, fmt], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"column_report.py: lfo-model fit {sweep} {fmt} failed: {out.stderr.strip()}")
    return out.stdout, out.stderr.strip()


def num(x, digits=3):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.{digits}g}"


def pm(e, key, digits=3):
    v, err = e.get(key), e.get(key + "_error")
    if v is None:
        return "–"
    return num(v, digits) + (f" ± {num(err, 2)}" if err is not None else "")


def cost(sweep):
    """Runs, events and wall seconds of the finished runs, per amplitude and width (from each
    run's resolved config.toml and summary.json)."""
    rows = {}
    for path in glob.glob(os.path.join(sweep, "*", "seed-*", "summary.json")):
        point = os.path.dirname(os.path.dirname(path))
        with open(os.path.join(os.path.dirname(path), "config.toml"), "rb") as f:
            cfg = tomllib.load(f)
        with open(path) as f:
            s = json.load(f)
        key = (cfg["drive"].get("amplitude", float("nan")), cfg["box"]["lx"])
        r = rows.setdefault(key, {"runs": 0, "events": 0, "wall": 0.0, "max_wall": 0.0, "max_point": ""})
        r["runs"] += 1
        r["events"] += s["events"]
        r["wall"] += s["wall_seconds"]
        if s["wall_seconds"] > r["max_wall"]:
            r["max_wall"], r["max_point"] = s["wall_seconds"], os.path.basename(point)
    return rows


def drive_lines(es):
    """Claim 2a: the drive lines against the broad peak, in decades: the raw periodogram's highest
    bin within 3 DFT bins of ω and 2ω against the log-binned spectrum at the fitted ω₀. A line's
    height grows with the record (its power sits in one bin), the broad peak's does not: the
    numbers hold for these records' length."""
    rows = []
    for e in sorted(es, key=lambda e: (e["A"], e["lx"], e["S"])):
        if e.get("omega0_fit") is None or not e.get("spectrum_file") or not os.path.exists(e["spectrum_file"]):
            continue
        raw, smooth = read_spectrum(e["spectrum_file"])
        dw = raw[1][0] - raw[0][0]
        peak = min(smooth, key=lambda r: abs(r[0] - e["omega0_fit"]))[1]
        row = {"A": e["A"], "lx": e["lx"], "S": e["S"]}
        for m in (1, 2):
            near = [p for w, p in raw if abs(w - m * e["omega_f"]) < 3 * dw]
            row[f"line_{m}"] = math.log10(max(near) / peak) if near else None
        rows.append(row)
    return rows


def states(sweep, tenths=10, factor=4.0):
    """The states each point's runs visit [PROPOSAL]: the stroboscopic ⟨z_cm⟩ over each tenth of
    every run; where the pooled tenth means of a point fall apart at a gap wider than `factor` ×
    the median within-run scatter of a run's tenth means, the point holds two states (lower and
    upper), and each run is said to stay in one or to move between them."""
    import h5py
    import numpy as np
    out = []
    for point in sorted(glob.glob(os.path.join(sweep, "*", ""))):
        runs = sorted(glob.glob(os.path.join(point, "seed-*", "run.h5")))
        if not runs:
            continue
        with open(os.path.join(os.path.dirname(runs[0]), "config.toml"), "rb") as f:
            cfg = tomllib.load(f)
        means = {}
        for r in runs:
            with h5py.File(r, "r") as f:
                z = f["series/stroboscopic_z_cm"][:]
            if len(z) < tenths:
                continue
            means[os.path.basename(os.path.dirname(r))] = [float(np.mean(c)) for c in np.array_split(z, tenths)]
        if not means:
            continue
        pooled = sorted(v for m in means.values() for v in m)
        scatter = float(np.median([np.std(m) for m in means.values()]))
        gaps = [(pooled[i + 1] - pooled[i], i) for i in range(len(pooled) - 1)]
        gap, at = max(gaps) if gaps else (0.0, 0)
        row = {"A": cfg["drive"].get("amplitude"), "lx": cfg["box"]["lx"], "S": cfg["drive"].get("strength"),
               "point": os.path.basename(os.path.dirname(point)), "scatter": scatter, "two_states": False}
        if scatter > 0 and gap > factor * scatter:
            cut = 0.5 * (pooled[at] + pooled[at + 1])
            lower = [v for v in pooled if v < cut]
            upper = [v for v in pooled if v >= cut]
            row.update(two_states=True, lower=float(np.mean(lower)), upper=float(np.mean(upper)), runs={})
            for seed, m in means.items():
                up = [v >= cut for v in m]
                row["runs"][seed] = ("upper" if all(up) else "lower" if not any(up) else
                                     "upper to lower" if up[0] and not up[-1] else "lower to upper" if up[-1] and not up[0] else "both")
        out.append(row)
    return out


def report(name, d, note, costs):
    es = sorted(d["ensembles"], key=lambda e: (e["A"], e["lx"], e["S"]))
    L = [f"# {name}: the fitted points", "", f"From `lfo-model fit` over the finished runs ({note or 'all finished'}).",
         "Errors: jackknife over seeds, 1σ; `–`: unknown (one run) or not computed. ω₀ in rad/t_g, ω₀T in",
         "rad per drive period, A₀ = σ(z_cm) in d. ratio_*: model ω₀ / fitted ω₀.", "",
         "| A | l_x | S | runs | ω₀ (fit) | ω₀T | A₀ | I₀ | Q | continuum/fit | thermodynamic/fit | cushion/fit | m_g/m_s | LFO |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for e in es:
        w = e.get("omega0_fit")
        wT = None if w is None else 2 * math.pi * w / e["omega_f"]
        L.append(f"| {e['A']:g} | {e['lx']:g} | {num(e['S'], 4)} | {e['runs']} | {pm(e, 'omega0_fit', 4)} | {num(wT)} | "
                 f"{pm(e, 'A0')} | {pm(e, 'I0')} | {num(e.get('Q_fit'))} | {pm(e, 'ratio_continuum_fit')} | "
                 f"{pm(e, 'ratio_thermodynamic_fit')} | {pm(e, 'ratio_cushion_fit')} | {pm(e, 'm_g_over_m_s')} | "
                 f"{'yes' if e.get('lfo_resolved') else '**no**'} |")
    L += ["", "## Power laws y = a S^b (95% interval of b; resolved points only)", "",
          "| A | l_x | quantity | b | interval | points | r² |", "|---|---|---|---|---|---|---|"]
    for p in d.get("power_laws", []):
        L.append(f"| {p['A']:g} | {p['lx']:g} | {p['quantity']} | {p['exponent']:.3f} | "
                 f"[{p['exponent_low']:.3f}, {p['exponent_high']:.3f}] | {p['points']} | {p['r2']:.3f} |")
    # Per-claim figures.
    by = {(e["A"], e["lx"], round(e["S"])): e for e in es}
    L += ["", "## Figures the claims use", ""]
    for A in sorted({e["A"] for e in es}):
        a64, a400 = by.get((A, 5.0, 64)), by.get((A, 5.0, 400))
        if a64 and a400 and a64.get("A0") and a400.get("A0"):
            L.append(f"* A = {A:g}: A₀(400)/A₀(64) = {a400['A0'] / a64['A0']:.2f}")
    for S in sorted({round(e["S"]) for e in es}):
        e04, e1 = by.get((0.4, 5.0, S)), by.get((1.0, 5.0, S))
        if e04 and e1 and e04.get("omega0_fit") and e1.get("omega0_fit"):
            err = math.hypot(e04.get("omega0_fit_error") or 0, e1.get("omega0_fit_error") or 0)
            L.append(f"* S = {S}: ω₀(A = 0.4)/ω₀(A = 1) = {e04['omega0_fit'] / e1['omega0_fit']:.3f} "
                     f"(difference {e04['omega0_fit'] - e1['omega0_fit']:+.4f} ± {err:.4f} rad/t_g)")
    # Claim 4: the width, ω₀(l_x)/ω₀(5) at one A and S, with both errors.
    for (A, lx, S), e in sorted(by.items()):
        base = by.get((A, 5.0, S))
        if lx == 5.0 or not base or not e.get("lfo_resolved") or not base.get("lfo_resolved"):
            continue
        err = math.hypot(e.get("omega0_fit_error") or 0, base.get("omega0_fit_error") or 0)
        L.append(f"* A = {A:g}, S = {S}: ω₀(l_x = {lx:g})/ω₀(l_x = 5) = {e['omega0_fit'] / base['omega0_fit']:.3f} "
                 f"(difference {e['omega0_fit'] - base['omega0_fit']:+.4f} ± {err:.4f} rad/t_g; {e['runs']} and {base['runs']} runs; "
                 f"phase {e.get('phase')})")
    # Claim 2a: the drive lines against the broad peak, in decades (drive_lines below).
    for r in d.get("drive_lines", []):
        lines = [f"{x:+.2f}" if x is not None else "–" for x in (r["line_1"], r["line_2"])]
        L.append(f"* A = {r['A']:g}, l_x = {r['lx']:g}, S = {round(r['S'])}: drive line at ω / broad peak = 10^{lines[0]}, "
                 f"at 2ω = 10^{lines[1]}")
    for key, label in (("ratio_continuum_fit", "continuum/fit"), ("ratio_thermodynamic_fit", "thermodynamic/fit"),
                       ("ratio_cushion_fit", "cushion/fit"), ("m_g_over_m_s", "m_g/m_s")):
        for sel, what in ((lambda e: e["A"] <= 1 and e["S"] >= 143.9, "A ≤ 1, S ≥ 144"), (lambda e: True, "every resolved point")):
            v = [e[key] for e in es if sel(e) and e.get("lfo_resolved") and e.get(key) is not None]
            if v:
                L.append(f"* {label}, {what}: {min(v):.3f} … {max(v):.3f} ({len(v)} points)")
    L += ["", "## Cost (finished runs, this 2-core machine, wall time while other work shared it)", "",
          "| A | l_x | runs | events | wall [core-h] | longest run |", "|---|---|---|---|---|---|"]
    for (A, lx), r in sorted(costs.items()):
        L.append(f"| {A:g} | {lx:g} | {r['runs']} | {r['events']:.3g} | {r['wall'] / 3600:.2f} | "
                 f"{r['max_point']} ({r['max_wall']:.0f} s) |")
    return "\n".join(L) + "\n"


def main():
    a = study_arguments(__doc__.splitlines()[0], "column_report.py")
    os.makedirs(a.out, exist_ok=True)
    for sweep in a.sweeps:
        name = os.path.basename(os.path.normpath(sweep))
        js, note = fit(a.lfo_model, sweep, "--json")
        csv, _ = fit(a.lfo_model, sweep, "--csv")
        d = json.loads(js)
        note = note.replace("lfo-model: note: ", "")
        costs = cost(sweep)
        # What the tables quote beyond lfo-model's keys, as data (docs/reproduction.md is made from
        # these files by render_reproduction.py).
        d["drive_lines"] = drive_lines(d["ensembles"])
        d["cost"] = [{"A": A, "lx": lx, "runs": r["runs"], "events": r["events"], "wall_seconds": r["wall"],
                      "longest_point": r["max_point"], "longest_seconds": r["max_wall"]} for (A, lx), r in sorted(costs.items())]
        d["note"] = note
        d["states"] = states(sweep)
        for ext, text in (("json", json.dumps(d, indent=2) + "\n"), ("csv", csv), ("md", report(name, d, note, costs))):
            path = os.path.join(a.out, f"{name}.{ext}")
            with open(path + ".tmp", "w") as f:
                f.write(text)
            os.replace(path + ".tmp", path)
        print(f"column_report.py: {name}: {len(d['ensembles'])} points into {a.out}/{name}.{{json,csv,md}}")


if __name__ == "__main__":
    main()
