#!/usr/bin/python3
"""Estimates a full study set's run time from its quick set (issue #14): the quick runs' measured
cost per drive period (summary.json wall_seconds over transient + measured periods), times the
full set's periods and seeds; box widths the quick set lacks are scaled from its widest box by N.

    /usr/bin/python3 data/studies/estimate_full_set.py QUICK_SWEEP_DIR FULL_SPEC.toml
"""
import glob
import json
import math
import os
import sys
import tomllib


def flat(t, prefix=""):
    out = {}
    for k, v in t.items():
        if isinstance(v, dict):
            out.update(flat(v, prefix + k + "."))
        else:
            out[prefix + k] = v
    return out


def seed_count(seeds):
    """How many seeds a spec's `seeds` names: a list, one integer, or the text --seeds takes
    ("1-10", "7", "1-3,9")."""
    if isinstance(seeds, list):
        return len(seeds)
    if isinstance(seeds, int):
        return 1
    return sum(int(p.split("-")[1]) - int(p.split("-")[0]) + 1 if "-" in p else 1 for p in seeds.split(","))


def read_spec(path):
    """A sweep spec with its `set` and `grid` flattened to dotted keys, its seed count and each
    run's periods (transient included)."""
    with open(path, "rb") as f:
        s = tomllib.load(f)
    for sec in ("set", "grid"):
        s[sec] = flat(s.get(sec, {}))
    return s, seed_count(s["seeds"]), s["set"]["run.periods"] + s["set"].get("run.transient_periods", 0)


def main():
    quick, spec = sys.argv[1], sys.argv[2]
    s, nseeds, full_periods = read_spec(spec)
    cost = {}  # (lx, S) -> core-seconds per period
    for summ in glob.glob(os.path.join(quick, "*", "seed-*", "summary.json")):
        j = json.load(open(summ))
        with open(os.path.join(os.path.dirname(summ), "config.toml"), "rb") as f:
            cfg = tomllib.load(f)
        cost[(cfg["box"]["lx"], cfg["drive"]["strength"])] = j["wall_seconds"] / j["sim_periods"]
    if not cost:
        sys.exit(f"estimate_full_set.py: {quick}: no finished run")
    grid = s.get("grid", {})
    lxs = grid.get("box.lx", [s["set"].get("box.lx", 5.0)])
    Ss = grid.get("drive.strength") or s.get("walk", {}).get("values")
    steps = 1
    if "walk" in s:
        steps = 2 if s["walk"].get("direction", "up-down") in ("up-down", "down-up") else 1

    def per_period(lx, S):
        """The quick cost of (l_x, S); else of the nearest quick S (in log) in its widest box,
        scaled by N ∝ l_x at fixed F and l_y."""
        if (lx, S) in cost:
            return cost[(lx, S)], False
        near = min({k[1] for k in cost}, key=lambda q: abs(math.log(q / S)))
        ref = max((k for k in cost if k[1] == near), key=lambda k: k[0])
        return cost[ref] * lx / ref[0], True

    total, longest, missing = 0.0, 0.0, 0
    for lx in lxs:
        chain = 0.0
        for S in Ss:
            c, borrowed = per_period(lx, S)
            missing += borrowed
            run = c * full_periods
            total += run * nseeds * steps
            chain += run * steps
            longest = max(longest, run)
        if "walk" in s:
            longest = max(longest, chain)  # a walk's steps run one after another
    unit = "walk chain" if "walk" in s else "run"
    print(f"{spec}: {len(lxs)} widths x {len(Ss)} S{' x 2 legs' if steps == 2 else ''} x {nseeds} seeds x {full_periods:g} T:"
          f" {total / 3600:.1f} core-hours = {total / 3600 / 2:.1f} h on 2 cores; on a 64-core node max({total / 3600 / 64:.2f} h,"
          f" the longest {unit} {longest / 3600:.2f} h)" + (f"; {missing} points costed from a neighbouring quick point" if missing else ""))


if __name__ == "__main__":
    main()
