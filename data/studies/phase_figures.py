#!/usr/bin/python3
"""The phase diagram, the convection fields and snapshots of each state as PNG (issue #14;
docs/phase.md, docs/reproduction.md).

    /usr/bin/python3 data/studies/phase_figures.py --lfo-model build/tools/lfo-model \
        --out docs/figures/phase SWEEP_DIR...

Each SWEEP_DIR is an `lfo-sim sweep` folder (a grid over box.lx and drive.strength, or a walk)
or a run folder.
Every run is labelled by `lfo-model phase` (default thresholds, or --set NAME=VALUE). Writes:
  phase_diagram.png   per amplitude: the label of every run in (l_x, S); a walk's up and down legs
                      side by side, grey where they disagree (bistable); R beside convection and
                      dashed borders where R changes
  fields.png          density with velocity arrows (floor frame, all windows pooled) of the most
                      convective run and of one run of each other state (at most 4 panels)
  snapshots.png       the last snapshot of one run per state, x-z, coloured by kinetic energy
  phi_bot.png         φ_bot(p) over two periods of the runs of the commonest amplitude and width
  bed_profiles.png    h(x, n) at eight consecutive strobes of the run most like undulations
and phase_figures.json (which runs made each figure). Needs Debian's python3-numpy, -matplotlib, -h5py.
"""
import argparse
import glob
import json
import os
import subprocess
import sys

try:
    import numpy as np
    import h5py
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:
    sys.exit(f"phase_figures.py: {e}: install Debian's python3-numpy, python3-matplotlib and python3-h5py; run with /usr/bin/python3")
from lfo_results import pooled_field, read_vtk

STATES = ["bouncing_bed", "bursts", "undulations", "leidenfrost", "convection", "gas", "unclassified"]
COLOURS = {"bouncing_bed": "tab:brown", "bursts": "tab:orange", "undulations": "tab:olive", "leidenfrost": "tab:blue",
           "convection": "tab:red", "gas": "tab:cyan", "unclassified": "0.6"}


def label_runs(lfo_model, sweep, sets):
    cmd = [lfo_model, "phase", sweep, "--json"] + [a for s in sets for a in ("--set", s)]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"phase_figures.py: {' '.join(cmd)} failed: {out.stderr.strip()}")
    rows = json.loads(out.stdout)
    mpath = os.path.join(sweep, "sweep.json")
    leg = {p["name"]: p.get("walk_leg") for p in json.load(open(mpath))["points"]} if os.path.exists(mpath) else {}
    for r in rows:
        r["leg"] = leg.get(r.get("point"))
    return rows


def phase_diagram(rows, out):
    amps = sorted({r["A"] for r in rows})
    fig, axes = plt.subplots(1, len(amps), figsize=(5.5 * len(amps), 4.5), squeeze=False)
    for ax, A in zip(axes[0], amps):
        sub = [r for r in rows if r["A"] == A]
        # Bistable: a walk's up and down legs labelled differently at one (l_x, S).
        by = {}
        for r in sub:
            by.setdefault((r["lx"], round(r["S"], 9)), set()).add(r["phase"])
        for (lx, S), labels in by.items():
            if len(labels) > 1 and any(r["leg"] for r in sub):  # grey behind that width only
                ax.fill_between([lx / 1.25, lx * 1.25], S / 1.04, S * 1.04, color="0.8", zorder=0)
        for r in sub:
            dx = {"up": -0.12, "down": 0.12}.get(r["leg"], 0.0)
            x = r["lx"] * (1 + dx)
            marker = {"up": "^", "down": "v"}.get(r["leg"], "o")
            ax.scatter(x, r["S"], color=COLOURS[r["phase"]], marker=marker, s=60, edgecolor="k", zorder=2)
            if r["phase"] == "convection":
                ax.annotate(f"R={r['rolls']}", (x, r["S"]), textcoords="offset points", xytext=(6, 4), fontsize=7)
        # Roll-count borders: a dashed segment where R changes between neighbouring convective
        # points of one box width (at the geometric mean of their S).
        for lx in sorted({r["lx"] for r in sub}):
            conv = sorted([r for r in sub if r["lx"] == lx and r["phase"] == "convection" and not r["leg"]], key=lambda r: r["S"])
            for a, b in zip(conv, conv[1:]):
                if a["rolls"] != b["rolls"]:
                    y = (a["S"] * b["S"]) ** 0.5
                    ax.plot([lx / 1.15, lx * 1.15], [y, y], "k--", lw=1)
                    ax.annotate(f"R {a['rolls']}→{b['rolls']}", (lx * 1.15, y), fontsize=6, va="center")
        ax.set_xscale("log")
        ax.set_yscale("log")
        lxs = sorted({r["lx"] for r in sub})
        ax.set_xticks(lxs)
        ax.set_xticklabels([f"{v:g}" for v in lxs])
        ax.minorticks_off()
        ax.set_xlim(min(lxs) / 1.4, max(lxs) * 1.4)
        ax.set_xlabel("box width $l_x$ [d]")
        ax.set_ylabel("shaking strength S = $A^2\\omega^2/(g d)$")
        ax.set_title(f"A = {A:g} d, $l_y$ = {sub[0]['ly']:g} d")
        for s in STATES:
            if any(r["phase"] == s for r in sub):
                ax.scatter([], [], color=COLOURS[s], edgecolor="k", label=s.replace("_", " "))
        ax.legend(fontsize=7, loc="best", framealpha=0.6)
    fig.suptitle("lfo phase labels (physics.md §8; ▲ walk up, ▼ walk down, grey: up and down differ)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def phi_bot(rows, out):
    """φ_bot(p) over two periods of every run of one amplitude and width, coloured by label."""
    A = max({r["A"] for r in rows}, key=lambda a: sum(r["A"] == a for r in rows))
    lxs = [r["lx"] for r in rows if r["A"] == A]
    lx = max(set(lxs), key=lxs.count)
    sub = sorted([r for r in rows if r["A"] == A and r["lx"] == lx and not r["leg"]], key=lambda r: r["S"])
    if not sub:
        return []
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for r in sub:
        g = h5py.File(os.path.join(r["dir"], "run.h5"), "r")["phase"]
        ax.plot(g["phase"][()], g["phi_bot"][()], color=COLOURS[r["phase"]], label=f"S = {r['S']:g} ({r['phase'].replace('_', ' ')})")
    ax.set_xlabel("phase (t mod 2T)/T")
    ax.set_ylabel("φ_bot: packing fraction of z' ∈ [a, a + 2]")
    ax.set_title(f"A = {A:g} d, $l_x$ = {lx:g} d: a bed lands as a solid (≈ 0.6), a floating cluster is only brushed", fontsize=8)
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return [r["dir"] for r in sub]


def bed_profiles(rows, out):
    """h(x, n) at eight consecutive strobes of the run whose shape flips most from one flight to
    the next (c2_flight most negative): undulations, if any."""
    cand = [r for r in rows if r["phase_indicators"].get("c2_flight") is not None]
    if not cand:
        return []
    r = min(cand, key=lambda r: r["phase_indicators"]["c2_flight"])
    h = h5py.File(os.path.join(r["dir"], "run.h5"), "r")["phase/bed_height"][()]
    if h.shape[0] < 16 or h.shape[1] < 2:
        return []
    x = (np.arange(h.shape[1]) + 0.5) * float(r["lx"]) / h.shape[1]
    n0 = h.shape[0] // 2
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for n in range(n0, n0 + 8):
        ax.plot(x, h[n], color=plt.cm.viridis((n - n0) / 7), label=f"n = {n}")
    ax.set_xlabel("x [d]")
    ax.set_ylabel("bed height h(x, n) [d] (upper half, floor frame)")
    i = r["phase_indicators"]
    ax.set_title(f"{r['phase']}: A = {r['A']:g}, S = {r['S']:g}, $l_x$ = {r['lx']:g}; C2 one flight apart = {i['c2_flight']:.2f},"
                 f" bed_doubling = {i['bed_doubling']:.2f}", fontsize=8)
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return [r["dir"]]


def fields(rows, out, chosen=None):
    conv = sorted([r for r in rows if r["phase"] == "convection"], key=lambda r: -(r["phase_indicators"]["mean_flow"] or 0))
    picks = conv[:1]
    for s in STATES:
        if s != "convection" and len(picks) < 4:
            picks += [r for r in rows if r["phase"] == s][:1]
    if chosen:  # the runs asked for, in the order given
        by_dir = {os.path.normpath(r["dir"]): r for r in rows}
        picks = [by_dir[os.path.normpath(c)] for c in chosen if os.path.normpath(c) in by_dir]
    if not picks:
        return []
    fig, axes = plt.subplots(1, len(picks), figsize=(4.2 * len(picks), 4.5), squeeze=False)
    for ax, r in zip(axes[0], picks):
        x, z, d, vx, vz = pooled_field(r["dir"])
        top = min(len(z), int(np.nanmax(np.where(d.sum(1) > 0.02 * d.sum(1).max(), np.arange(len(z)), 0))) + 3)
        im = ax.imshow(d[:top] * np.pi / 6, origin="lower", extent=[0, x[-1] + x[0], 0, z[top - 1] + z[0]], aspect="auto", cmap="viridis")
        X, Z = np.meshgrid(x, z[:top])
        step = max(1, len(x) // 20)
        # No arrows where the bins are nearly empty (their means are noise).
        ok = d[:top] > 0.05 * np.nanmax(d[:top])
        U, W = np.where(ok, vx[:top], np.nan), np.where(ok, vz[:top], np.nan)
        ax.quiver(X[::2, ::step], Z[::2, ::step], U[::2, ::step], W[::2, ::step], color="w", scale=None, width=0.004)
        fig.colorbar(im, ax=ax, label="packing fraction (centre counts × π/6)")
        ax.set_xlabel("x [d]")
        ax.set_ylabel("z' = z − $z_w$ [d]")
        ax.set_title(f"{r['phase'].replace('_', ' ')}: A = {r['A']:g}, S = {r['S']:g}, $l_x$ = {r['lx']:g}", fontsize=8)
    fig.suptitle("mean velocity (arrows, floor frame, scaled per panel) over density, all windows pooled", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return [r["dir"] for r in picks]


def snapshots(rows, out):
    picks = []
    for s in STATES:
        for r in rows:
            if r["phase"] == s and glob.glob(os.path.join(r["dir"], "snapshots", "*.vtk")):
                picks.append(r)
                break
    if not picks:
        return []
    fig, axes = plt.subplots(1, len(picks), figsize=(3.6 * len(picks), 4.5), squeeze=False)
    for ax, r in zip(axes[0], picks):
        snap = sorted(glob.glob(os.path.join(r["dir"], "snapshots", "*.vtk")))[-1]
        _, pts, ke = read_vtk(snap)
        sc = ax.scatter(pts[:, 0], pts[:, 2], c=np.log10(np.maximum(ke, 1e-6)), s=4, cmap="inferno")
        fig.colorbar(sc, ax=ax, label="log10 kinetic energy [m d²/t_g²]")
        ax.set_xlabel("x [d]")
        ax.set_ylabel("z [d] (lab)")
        ax.set_title(f"{r['phase'].replace('_', ' ')}\nA = {r['A']:g}, S = {r['S']:g}, $l_x$ = {r['lx']:g}", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return [r["dir"] for r in picks]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweeps", nargs="+")
    ap.add_argument("--lfo-model", default="lfo-model")
    ap.add_argument("--out", default="docs/figures/phase")
    ap.add_argument("--set", action="append", default=[], help="a classifier threshold NAME=VALUE (repeatable)")
    ap.add_argument("--fields", nargs="+", default=[], help="run folders to show in fields.png (default: the most convective run and one run of each other state)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = [r for s in a.sweeps for r in label_runs(a.lfo_model, s, a.set)]
    if not rows:
        sys.exit("phase_figures.py: no finished run in the sweeps")
    made = {"phase_diagram.png": [r["dir"] for r in rows], "thresholds": a.set}
    phase_diagram(rows, os.path.join(a.out, "phase_diagram.png"))
    made["fields.png"] = fields(rows, os.path.join(a.out, "fields.png"), a.fields)
    made["snapshots.png"] = snapshots(rows, os.path.join(a.out, "snapshots.png"))
    made["phi_bot.png"] = phi_bot(rows, os.path.join(a.out, "phi_bot.png"))
    made["bed_profiles.png"] = bed_profiles(rows, os.path.join(a.out, "bed_profiles.png"))
    made["labels"] = {r["dir"]: r["phase"] for r in rows}
    with open(os.path.join(a.out, "phase_figures.json"), "w") as f:
        json.dump(made, f, indent=1)
    print(f"phase_figures.py: {len(rows)} runs labelled; figures in {a.out}")


if __name__ == "__main__":
    main()
