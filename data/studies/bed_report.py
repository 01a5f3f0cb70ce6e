#!/usr/bin/env python3
"""A bed on the bi-parabolic floor against t_c (issue #12 item 1): cost and physics.

Reads the run folders of data/studies/bed_tc.sh (G<Gamma>_tc<t_c>) and writes NAME.json and
NAME.md: per run the events per period, the bed's mean height and spread, the phase-resolved
floor stress sigma_b(phase) / (N g / l_x l_y) with the flight (the phases where the floor carries
less than 2% of the weight), the phase-resolved floor-frame height of the centre of mass, and the
completely inelastic ball's lift-off and landing on the same floor (physics.md 2.1; the bed as one
body, the Kroll model) for comparison.

usage: /usr/bin/python3 data/studies/bed_report.py RUNS_DIR OUT_BASENAME
"""
import json
import math
import os
import re
import sys

import h5py
import numpy as np

BINS = 50          # phase bins per period (bed_tc.sh samples every 0.01 T: two per bin)
FLIGHT = 0.02      # a phase bin is in flight when the floor carries < 2% of the weight


def ball(gamma, A=1.0, g=1.0):
    """Completely inelastic ball on the bi-parabolic floor: (lift-off phase, landing phase, the
    largest gap above the floor [d]) in units of T, or None when it never leaves (alpha <= g)."""
    omega = math.sqrt(gamma * g / A)
    T = 2 * math.pi / omega
    v0, alpha = 8 * A / T, 32 * A / T**2
    if alpha <= g:
        return None

    def zw(s):
        s = s % T
        return v0 * s - alpha * s * s / 2 if s < T / 2 else -(v0 * (s - T / 2) - alpha * (s - T / 2) ** 2 / 2)

    def gap(s):  # launched at s = 0 with the floor's velocity v0 from z_w(0) = 0
        return v0 * s - g * s * s / 2 - zw(s)

    s, ds, top = 0.0, T / 20000, 0.0
    while s < 3 * T:
        s += ds
        if gap(s) <= 0:
            lo, hi = s - ds, s
            for _ in range(60):
                mid = (lo + hi) / 2
                (lo, hi) = (mid, hi) if gap(mid) > 0 else (lo, mid)
            return {"liftoff_phase": 0.0, "landing_phase": hi / T, "max_gap": top}
        top = max(top, gap(s))
    return {"liftoff_phase": 0.0, "landing_phase": None, "max_gap": top}


def analyse(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    with h5py.File(os.path.join(d, "run.h5"), "r") as f:
        t = f["/series/time"][()]
        z = f["/series/z_cm"][()]
        zw = f["/series/wall_z"][()]
        sigma = f["/series/floor_stress"][()]
        period, n, lx, ly, g, amp = (float(f.attrs[k]) for k in ("period", "n", "lx", "ly", "g", "amplitude"))
    weight = n * g / (lx * ly)
    # sigma_k covers (t_{k-1}, t_k]: its phase is the interval's middle.
    tm = 0.5 * (t[1:] + t[:-1])
    pb = np.floor((tm / period % 1.0) * BINS).astype(int) % BINS
    stress = np.array([sigma[pb == b].mean() / weight for b in range(BINS)])
    pz = np.floor((t / period % 1.0) * BINS + 1e-9).astype(int) % BINS
    height = np.array([(z - zw)[pz == b].mean() for b in range(BINS)])
    air = stress < FLIGHT
    flight = None
    if air.any() and not air.all():
        # The flight: the longest run of airborne bins, cyclically.
        best, start = (0, 0), None
        for k in range(2 * BINS):
            if air[k % BINS]:
                start = k if start is None else start
                if k - start + 1 > best[0]:
                    best = (k - start + 1, start)
            else:
                start = None
        length, first = min(best[0], BINS), best[1] % BINS
        flight = {"liftoff_phase": first / BINS, "landing_phase": ((first + length) % BINS) / BINS, "fraction": length / BINS}
    return {
        "amplitude": amp,
        "events_per_period": s["events"] / s["sim_periods"],
        "periods_per_second": s["sim_periods"] / s["wall_seconds"],
        "mean_z_cm": s["mean_z_cm"],
        "std_z_cm": s["std_z_cm"],
        "tc_elastic_fraction": s["tc_elastic_fraction"],
        "floor_stress_by_phase": [round(x, 4) for x in stress],
        "height_by_phase": [round(x, 4) for x in height],
        "rise": float(height.max() - height.min()),
        "flight": flight,
    }


def main():
    runs, base = sys.argv[1], sys.argv[2]
    rows = []
    for name in sorted(os.listdir(runs)):
        m = re.fullmatch(r"(?:A[0-9.]+_)?G([0-9.]+)_tc([0-9.e+-]+)", name)
        if not m or not os.path.exists(os.path.join(runs, name, "summary.json")):
            continue
        r = analyse(os.path.join(runs, name))
        r.update(gamma=float(m.group(1)), tc=float(m.group(2)))
        r["ball"] = ball(r["gamma"], A=r["amplitude"])
        rows.append(r)
    rows.sort(key=lambda r: (r["amplitude"], r["gamma"], -r["tc"]))
    json.dump({"runs": rows, "flight_threshold": FLIGHT, "phase_bins": BINS}, open(base + ".json", "w"), indent=1)
    with open(base + ".md", "w") as out:
        out.write("| A | Γ | t_c | events/period | periods/s | ⟨z_cm⟩ | std z_cm | rise of z_cm − z_w | flight (phases) | ball: landing phase, max gap |\n")
        out.write("|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            fl = r["flight"]
            fls = f"{fl['liftoff_phase']:.3f} → {fl['landing_phase']:.3f} ({fl['fraction']:.3f})" if fl else "none (on the floor)"
            b = r["ball"]
            bs = f"{b['landing_phase']:.3f}, {b['max_gap']:.3f} d" if b and b["landing_phase"] is not None else ("stays" if b is None else "no landing in 3 T")
            out.write(f"| {r['amplitude']:g} | {r['gamma']:g} | {r['tc']:g} | {r['events_per_period']:.3g} | {r['periods_per_second']:.3g} | {r['mean_z_cm']:.3f} | "
                      f"{r['std_z_cm']:.3f} | {r['rise']:.3f} | {fls} | {bs} |\n")
    print(open(base + ".md").read())


if __name__ == "__main__":
    main()
