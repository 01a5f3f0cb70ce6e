#!/usr/bin/python3
"""The column set's cost per point from a column-cost sweep (data/studies/column-cost.toml): events
per drive period (the transient from the lattice included, as in the study's runs) at each t_c, their ratio, the event types at the paper's t_c,
<z_cm> at both, and the whole study's events (the full spec's seeds x periods).

    /usr/bin/python3 data/studies/column_cost_report.py SWEEP_DIR FULL_SPEC.toml
"""
import glob
import json
import os
import sys
import tomllib

from estimate_full_set import read_spec


def main():
    root, spec = sys.argv[1], sys.argv[2]
    _, nseeds, full_periods = read_spec(spec)
    rows = {}
    for summ in glob.glob(os.path.join(root, "*", "seed-*", "summary.json")):
        j = json.load(open(summ))
        with open(os.path.join(os.path.dirname(summ), "config.toml"), "rb") as f:
            c = tomllib.load(f)
        periods = c["run"]["periods"] + c["run"].get("transient_periods", 0.0)
        key = (c["drive"]["amplitude"], c["drive"]["strength"])
        rows.setdefault(key, {})[c["collision"]["tc"]] = (j["events"] / periods, j["mean_z_cm"], j["events_by_type"], j["events"])
    tcs = sorted({tc for r in rows.values() for tc in r})
    paper, other = tcs[0], tcs[-1]
    total = {tc: 0.0 for tc in tcs}
    print(f"| A | S | Γ | events/T, t_c = {paper:g} | t_c = {other:g} | ratio | pairs | walls (floor + sides) | list renewals | invalid | ⟨z_cm⟩ {paper:g} | ⟨z_cm⟩ {other:g} |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (A, S) in sorted(rows):
        r = rows[(A, S)]
        a, b = r[paper], r[other]
        e = a[2]
        n = a[3]
        frac = lambda *ks: sum(e.get(k, 0) for k in ks) / n
        print(f"| {A:g} | {S:g} | {S / A:.3g} | {a[0]:.3g} | {b[0]:.3g} | {a[0] / b[0]:.2f} | {frac('pair'):.2f} | {frac('floor', 'side_wall'):.2f} | "
              f"{frac('neighbour_list', 'cell'):.2f} | {frac('invalid'):.2f} | {a[1]:.2f} | {b[1]:.2f} |")
        for tc in tcs:
            total[tc] += r[tc][0] * full_periods * nseeds
    for tc in tcs:
        print(f"\nthe whole set ({nseeds} seeds x {full_periods:g} T) at t_c = {tc:g}: {total[tc]:.3g} events")


if __name__ == "__main__":
    main()
