#!/usr/bin/env python3
"""Cost per period against Gamma with and without riding (issue #12 item 1).

Reads the run folders of data/studies/riding_cost.sh (A<A>_G<Gamma>_<riding>) and writes
NAME.json and NAME.md: per (A, Gamma) the events per period and periods per second with riding on
and off, the riders' counts, and the bed's mean height <z_cm> and spread with each, so that the
cost and the physics are read side by side. A run that did not finish (its .err names the
signal) is listed as such.

usage: /usr/bin/python3 data/studies/riding_report.py RUNS_DIR OUT_BASENAME
"""
import json
import os
import re
import sys


def main(runs, out):
    rows = {}
    for name in sorted(os.listdir(runs)):
        m = re.fullmatch(r"A([\d.]+)_G([\d.]+)_(true|false)", name)  # (the _head runs are read with theirs)
        if not m:
            continue
        A, G, riding = float(m.group(1)), float(m.group(2)), m.group(3) == "true"
        d = os.path.join(runs, name)
        entry = {"finished": os.path.exists(os.path.join(d, "summary.json"))}
        head = os.path.join(d + "_head", "summary.json")
        if entry["finished"] and os.path.exists(head):
            s, h = json.load(open(os.path.join(d, "summary.json"))), json.load(open(head))
            # The 20 periods after the transient: the full run less its transient run alone.
            entry["window_events_per_period"] = (s["events"] - h["events"]) / (s["sim_periods"] - h["sim_periods"])
        if entry["finished"]:
            s = json.load(open(os.path.join(d, "summary.json")))
            entry.update(events_per_period=s["events"] / s["sim_periods"], periods_per_second=s["periods_per_second"],
                         mean_z_cm=s["mean_z_cm"], std_z_cm=s["std_z_cm"], max_overlap=s["max_overlap"],
                         riding=s.get("riding"), relative_energy_residual=s["energy_budget"]["relative_residual"])
        else:
            err = open(d + ".err").read().strip() if os.path.exists(d + ".err") else ""
            entry["error"] = err.splitlines()[-1] if err else "not run"
        rows.setdefault((A, G), {})["on" if riding else "off"] = entry
    table = [{"A": A, "Gamma": G, **{k: v for k, v in r.items()}} for (A, G), r in sorted(rows.items())]
    with open(out + ".json", "w") as f:
        json.dump(table, f, indent=1)

    def cost(e, key="events_per_period"):
        if e is None:
            return "—"
        if not e["finished"]:
            return "not done"
        return "%.3g" % e[key] if key in e else "—"

    def z(e):
        return "%.3f ± %.3f" % (e["mean_z_cm"], e["std_z_cm"]) if e and e["finished"] else "—"

    lines = ["# Cost per period against Γ, riding on and off", "",
             "The built-in column (5 × 5, F = 12, t_c = 1e-6, bi-parabolic floor), 20 periods after 10, one run each;",
             "`bash data/studies/riding_cost.sh LFO_SIM OUT`, then `/usr/bin/python3 data/studies/riding_report.py OUT NAME`.",
             "Events per period over the whole run (transient and settling included) and over the 20 periods",
             "after the transient (the run less its transient run alone); ⟨z_cm⟩ ± its spread over the window.", "",
             "| A | Γ | events/period, riding off | riding on | after the transient, off | on | ⟨z_cm⟩ off | ⟨z_cm⟩ on | rides per period (on) | periods/s (on) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in table:
        off, on = r.get("off"), r.get("on")
        rides = "%.3g" % (on["riding"]["rides"] / 30.0) if on and on["finished"] and on.get("riding") else "—"
        pps = "%.3g" % on["periods_per_second"] if on and on["finished"] else "—"
        w = "window_events_per_period"
        lines.append("| %g | %g | %s | %s | %s | %s | %s | %s | %s | %s |" % (r["A"], r["Gamma"], cost(off), cost(on), cost(off, w), cost(on, w),
                                                                       z(off), z(on), rides, pps))
    unfinished = [(r["A"], r["Gamma"], k, e["error"]) for r in table for k, e in r.items() if isinstance(e, dict) and not e["finished"]]
    if unfinished:
        lines += ["", "Not done:"] + ["- A = %g, Γ = %g, riding %s: %s" % u for u in unfinished]
    with open(out + ".md", "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
