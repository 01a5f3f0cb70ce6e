#!/usr/bin/python3
"""The model study's report (issue #11): fits every ensemble of a study folder with lfo-model and
writes docs/models-vs-simulation.md with its tables and docs/figures/*.png.

    /usr/bin/python3 data/studies/model_study_report.py --study runs/model-study \
        --lfo-model build/tools/lfo-model --docs docs

Needs Debian's python3-numpy and python3-matplotlib (use /usr/bin/python3). Called by
data/studies/model-study.sh after the runs; it can be re-run alone on a finished study.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

try:
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # one line, exit 2: a missing package is bad input to this script
    sys.exit(f"model_study_report.py: {e}: install Debian's python3-numpy and python3-matplotlib, run with /usr/bin/python3")
from lfo_results import power_law, read_spectrum

GAMMA = 1.67
# Point name -> (group, label). The main grid first, then fillings, variants, hold-outs.
GROUPS = [("grid", "A = 1 and A = 0.4 over S (5×5, F = 12)"),
          ("filling", "fillings at A = 1, S = 400"),
          ("variant", "sensitivity variants of A = 1, S = 400"),
          ("holdout", "hold-out columns (not seen when the cushion model was proposed)")]


def classify(name):
    if name.startswith("A4-") or name.endswith("-lx10"):
        return "holdout"
    if "-F" in name:
        return "filling"
    if name.count("-") >= 2:
        return "variant"
    return "grid"


def fit_point(lfo_model, point_dir):
    seeds = sorted(os.path.join(point_dir, d) for d in os.listdir(point_dir) if d.startswith("seed-")
                   and os.path.exists(os.path.join(point_dir, d, "run.h5")))
    if not seeds:
        return None
    out = subprocess.run([lfo_model, "fit", *seeds, "--json"], capture_output=True, text=True)
    if out.returncode != 0:
        print(f"model_study_report.py: lfo-model fit failed on {point_dir}: {out.stderr.strip()}", file=sys.stderr)
        return None
    d = json.loads(out.stdout)
    g = d["ensembles"][0]
    g["name"] = os.path.basename(point_dir)
    g["group"] = classify(g["name"])
    g["F"] = None
    return g


def v(g, k):
    x = g.get(k)
    return float("nan") if x is None else float(x)


def pm(g, k, digits=3):
    x, e = g.get(k), g.get(k + "_error")
    if x is None:
        return "n/a"
    if e is None:
        return f"{x:.{digits}f}"
    return f"{x:.{digits}f} ± {e:.{digits}f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", required=True)
    ap.add_argument("--lfo-model", required=True)
    ap.add_argument("--docs", required=True)
    a = ap.parse_args()
    if not os.path.isdir(a.study):
        sys.exit(f"model_study_report.py: --study {a.study}: no such folder")
    if not os.access(a.lfo_model, os.X_OK):
        sys.exit(f"model_study_report.py: --lfo-model {a.lfo_model}: not an executable")
    rows = []
    for name in sorted(os.listdir(a.study)):
        p = os.path.join(a.study, name)
        if os.path.isdir(p):
            g = fit_point(a.lfo_model, p)
            if g:
                rows.append(g)
    if not rows:
        sys.exit(f"model_study_report.py: no finished ensemble under {a.study}")
    order = {"grid": 0, "filling": 1, "variant": 2, "holdout": 3}
    rows.sort(key=lambda g: (order[g["group"]], -v(g, "A"), v(g, "S"), g["name"]))
    figdir = os.path.join(a.docs, "figures")
    os.makedirs(figdir, exist_ok=True)
    figures = [plot_omega0(rows, figdir), plot_spectrum(rows, figdir, a.study), plot_why(rows, figdir)]
    profiles = hydro_profiles(rows, a.study, a.lfo_model)
    figures.append(plot_profiles(profiles, figdir))
    write_report(rows, a, [f for f in figures if f], profiles)


def plot_omega0(rows, figdir):
    grid = [g for g in rows if g["group"] == "grid"]
    if not grid:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for A, colour in ((1.0, "C0"), (0.4, "C3")):
        gs = sorted((g for g in grid if abs(v(g, "A") - A) < 1e-9), key=lambda g: v(g, "S"))
        if not gs:
            continue
        S = np.array([v(g, "S") for g in gs])
        for ax, scale in ((axes[0], np.ones_like(S)), (axes[1], 2 * np.pi / np.array([v(g, "omega_f") for g in gs]))):
            ax.errorbar(S, [v(g, "omega0_fit") for g in gs] * scale, yerr=[v(g, "omega0_fit_error") for g in gs] * scale,
                        fmt="o", color=colour, label=f"simulation, fit (A = {A:g})", capsize=3)
            ax.plot(S, [v(g, "omega0_acf") for g in gs] * scale, "x", color=colour, label=f"simulation, ACF (A = {A:g})")
            ax.plot(S, [v(g, "omega0_continuum") for g in gs] * scale, "--", color=colour, alpha=0.6,
                    label=f"continuum √(gρ_g/m_s) (A = {A:g})")
            ax.plot(S, [v(g, "omega0_thermodynamic") for g in gs] * scale, ":", color=colour,
                    label=f"thermodynamic √(γg/h_g) (A = {A:g})")
            ax.plot(S, [v(g, "omega0_cushion") for g in gs] * scale, "-", color=colour, alpha=0.8,
                    label=f"cushion √(γg/h_cushion) [proposal] (A = {A:g})")
            ax.plot(S, [v(g, "omega0_hydro") for g in gs] * scale, "-.", color=colour, lw=1.6,
                    label=f"hydrodynamic, from (A, S, F, e) alone [proposal] (A = {A:g})")
    for ax, unit in ((axes[0], "ω₀ [rad/t_g]"), (axes[1], "ω₀ T [rad per drive period]")):
        ax.set_xscale("log"), ax.set_yscale("log")
        ax.set_xlabel("S = A²ω²/(g d)"), ax.set_ylabel(unit)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=6.5, loc="upper right")
    runs = sum(g["runs"] for g in grid)
    fig.suptitle(f"LFO frequency against S, 5×5 column, F = 12 ({runs} runs; errors: jackknife over seeds, 1σ)", fontsize=10)
    fig.tight_layout()
    path = os.path.join(figdir, "omega0_vs_S.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_why(rows, figdir):
    """Why the paper's models miss, one panel per assumption, over the main grid."""
    grid = [g for g in rows if g["group"] == "grid" and g.get("omega0_fit") is not None]
    if not grid:
        return None
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    for A, colour in ((1.0, "C0"), (0.4, "C3")):
        gs = sorted((g for g in grid if abs(v(g, "A") - A) < 1e-9), key=lambda g: v(g, "S"))
        if not gs:
            continue
        S = np.array([v(g, "S") for g in gs])
        w = np.array([v(g, "omega0_fit") for g in gs])
        ax[0, 0].plot(S, [1 / v(g, "ratio_continuum_fit") ** 2 for g in gs], "o-", color=colour, label=f"A = {A:g}")
        ax[0, 1].plot(S, [v(g, "h_g") for g in gs], "o-", color=colour, label=f"h_g = ⟨z_cm⟩ (A = {A:g})")
        ax[0, 1].plot(S, [v(g, "h_cushion") for g in gs], "s--", color=colour, label=f"h_cushion (A = {A:g})")
        ax[0, 1].plot(S, GAMMA / w ** 2, "k^:", ms=4, label="γg/ω₀², the spring the simulation needs" if A == 1.0 else None)
        ax[1, 0].errorbar(S, [v(g, "m_g_over_m_s") for g in gs], yerr=[v(g, "m_g_over_m_s_error") for g in gs], fmt="o-",
                          color=colour, capsize=3, label=f"A = {A:g}")
        ax[1, 1].plot(S, [v(g, "floor_line_2omega") for g in gs], "o-", color=colour, label=f"σ_b's 2ω line (A = {A:g})")
        ax[1, 1].plot(S, [v(g, "floor_line_2omega_paper") for g in gs], "s--", color=colour, label=f"the paper's (3/2) g ρ_g S (A = {A:g})")
    ax[0, 0].axhline(1, color="k", lw=0.8)
    ax[0, 0].set_ylabel("m_s ω₀² / (g ρ_g)")
    ax[0, 0].set_title("(a) continuum: the gas's weight change is too soft a spring", fontsize=9)
    ax[0, 1].set_ylabel("height [d]")
    ax[0, 1].set_title("(b) thermodynamic: the spring is the cushion, not h_g", fontsize=9)
    ax[1, 0].axhline(GAMMA, color="k", ls="--", lw=0.8, label="γ = 1.67, which the paper's identity needs")
    ax[1, 0].set_ylabel("m_g / m_s")
    ax[1, 0].set_title("(c) the two models' consistency γ = m_g/m_s", fontsize=9)
    ax[1, 1].set_ylabel("2ω amplitude of the bottom stress [m/(d t_g²)]")
    ax[1, 1].set_yscale("log")
    ax[1, 1].set_title("(d) the forcing: σ_b's 2ω line against the paper's", fontsize=9)
    for a in ax.flat:
        a.set_xscale("log"), a.set_xlabel("S"), a.grid(True, which="both", alpha=0.3), a.legend(fontsize=6.5)
    fig.suptitle("Why the paper's models miss (main grid, 5×5 column, F = 12)", fontsize=10)
    fig.tight_layout()
    path = os.path.join(figdir, "why_models_miss.png")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def sim_lab_profile(point_dir):
    """The seeds' lab-frame profiles averaged (the floor's mean at z = 0; lab velocities, so T is the
    grains' own: the floor frame's counts the floor's velocity as temperature): z, φ (mean), T
    (count-weighted mean)."""
    zs, phis, Ts, ws = None, [], [], []
    for d in sorted(os.listdir(point_dir)):
        f = os.path.join(point_dir, d, "profile_lab.csv")
        if not (d.startswith("seed-") and os.path.exists(f)):
            continue
        m = np.genfromtxt(f, delimiter=",", names=True)
        if zs is None:
            zs = m["z"]
        elif len(m["z"]) != len(zs):
            continue
        phis.append(m["packing_fraction"]), Ts.append(np.nan_to_num(m["temperature"])), ws.append(m["count"])
    if zs is None:
        return None
    w = np.sum(ws, axis=0)
    T = np.where(w > 0, np.sum(np.array(Ts) * np.array(ws), axis=0) / np.where(w > 0, w, 1), np.nan)
    return {"z": zs, "phi": np.mean(phis, axis=0), "T": T}


def profile_numbers(z, phi, T):
    """φ_max and its height, the cluster's extent (where φ ≥ φ_max/2), T at the lowest bin holding
    matter (φ > 10⁻³) and at φ_max."""
    k = int(np.nanargmax(phi))
    dense = np.where(phi >= 0.5 * phi[k])[0]
    floor = int(np.argmax((phi > 1e-3) & np.isfinite(T) & (T > 0)))
    return {"phi_max": float(phi[k]), "z_phi_max": float(z[k]), "cluster_lo": float(z[dense[0]]), "cluster_hi": float(z[dense[-1]]),
            "T_floor": float(T[floor]), "T_phi_max": float(T[k])}


def hydro_profiles(rows, study, lfo_model):
    """Per ensemble with a hydrodynamic prediction: the simulated (lab frame) and the model's profiles."""
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for g in rows:
            if g.get("omega0_hydro") is None:
                continue
            point = os.path.join(study, g["name"])
            csv = os.path.join(tmp, g["name"] + ".csv")
            r = subprocess.run([lfo_model, "predict", "--hydro", "--run", point, "--profile", csv, "--json"], capture_output=True, text=True)
            sim = sim_lab_profile(point)
            if r.returncode != 0 or sim is None:
                continue
            m = np.genfromtxt(csv, delimiter=",", names=True)
            out.append({"name": g["name"], "group": g["group"], "sim": sim, "hydro": {"z": m["z"], "phi": m["phi"], "T": m["T"]},
                        "n_sim": profile_numbers(sim["z"], sim["phi"], sim["T"]),
                        "n_hydro": profile_numbers(m["z"], m["phi"], m["T"])})
    return out


PROFILE_PANELS = ["A1-S64", "A1-S144", "A1-S400", "A1-S1000", "A1-S400-F8", "A1-S400-e0.90"]


def plot_profiles(profiles, figdir):
    by = {p["name"]: p for p in profiles}
    names = [n for n in PROFILE_PANELS if n in by]
    if not names:
        return None
    fig, ax = plt.subplots(2, len(names), figsize=(2.6 * len(names), 6.5), sharey="col")
    ax = np.atleast_2d(ax).reshape(2, len(names))
    for j, n in enumerate(names):
        p = by[n]
        ax[0, j].plot(p["sim"]["phi"], p["sim"]["z"], "k-", lw=1.2, label="simulation")
        ax[0, j].plot(p["hydro"]["phi"], p["hydro"]["z"], "C0--", lw=1.2, label="hydrodynamic")
        ax[1, j].semilogx(np.where(p["sim"]["phi"] > 1e-3, p["sim"]["T"], np.nan), p["sim"]["z"], "k-", lw=1.2, label="simulation")
        ax[1, j].semilogx(p["hydro"]["T"], p["hydro"]["z"], "C0--", lw=1.2, label="hydrodynamic")
        ax[0, j].set_title(n, fontsize=9)
        ax[0, j].set_xlabel("φ"), ax[1, j].set_xlabel("T [m d²/t_g²]")
        zmax = 1.6 * max(p["n_sim"]["cluster_hi"], p["n_hydro"]["cluster_hi"]) + 2
        for i in range(2):
            ax[i, j].set_ylim(0, zmax), ax[i, j].grid(True, alpha=0.3)
    ax[0, 0].set_ylabel("z [d] (the floor's mean at 0)"), ax[1, 0].set_ylabel("z [d]")
    ax[0, 0].legend(fontsize=7), ax[1, 0].legend(fontsize=7)
    fig.suptitle("Steady profiles: the simulation (seeds averaged, lab frame) against the hydrodynamic model from (A, S, F, e) alone", fontsize=9)
    fig.tight_layout()
    path = os.path.join(figdir, "hydro_profiles.png")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def profiles_section(profiles):
    L = ["\n### Its profiles against the simulation's\n"]
    if not profiles:
        return L + ["No ensemble has both (no hydrodynamic prediction, or no floor-frame profile in its runs).\n"]
    L.append("The simulation's lab-frame profiles (seeds averaged; the floor's mean at z = 0, as the model's; lab "
             "velocities, since the floor frame counts the floor's velocity as temperature) against the model's. The "
             "simulated profiles are time averages over the LFO, which moves the cluster by ≈ A₀ (smearing φ) and adds "
             "≈ ω₀²A₀²/3 to T there (0.16 at A = 1, S = 400); the model's are its steady state. The cluster is where "
             "φ ≥ φ_max/2; T at the floor is the lowest bin holding matter. Figure: "
             "[hydro_profiles.png](figures/hydro_profiles.png).\n")
    L.append("| ensemble | φ_max sim / hydro | its height sim / hydro [d] | cluster sim [d] | cluster hydro [d] | T floor sim / hydro | T at φ_max sim / hydro |")
    L.append("|" + "---|" * 7)
    for p in profiles:
        a, b = p["n_sim"], p["n_hydro"]
        L.append(f"| {p['name']} | {a['phi_max']:.3f} / {b['phi_max']:.3f} | {a['z_phi_max']:.2f} / {b['z_phi_max']:.2f} | "
                 f"{a['cluster_lo']:.1f} – {a['cluster_hi']:.1f} | {b['cluster_lo']:.1f} – {b['cluster_hi']:.1f} | "
                 f"{a['T_floor']:.3g} / {b['T_floor']:.3g} | {a['T_phi_max']:.3g} / {b['T_phi_max']:.3g} |")
    r = lambda key: [p["n_hydro"][key] / p["n_sim"][key] for p in profiles if p["n_sim"][key] > 0]
    th = [(p["n_hydro"]["cluster_hi"] - p["n_hydro"]["cluster_lo"]) / (p["n_sim"]["cluster_hi"] - p["n_sim"]["cluster_lo"])
          for p in profiles if p["n_sim"]["cluster_hi"] > p["n_sim"]["cluster_lo"]]
    L.append(f"\nOver the {len(profiles)} ensembles, hydro/sim: φ_max {span(r('phi_max'))}, its height {span(r('z_phi_max'))}, "
             f"the cluster's thickness {span(th)}, T at the floor {span(r('T_floor'))}, T at φ_max {span(r('T_phi_max'), 2, 'g')}: the model's cluster is {span([1 / x for x in r('T_phi_max')], 2, 'g')} times colder "
             f"than the simulated one (T at φ_max {span([p['n_sim']['T_phi_max'] for p in profiles], 3, 'g')} in the simulation, "
             f"{span([p['n_hydro']['T_phi_max'] for p in profiles], 2, 'g')} in the model) and packed to φ_c, where the simulated "
             f"cluster stays at φ_max = {span([p['n_sim']['phi_max'] for p in profiles], 2)}.")
    return L


def plot_spectrum(rows, figdir, study):
    g = next((g for g in rows if g["name"] == "A1-S400"), None)
    if g is None or not g.get("spectrum_file"):
        return None
    raw, smooth = read_spectrum(g["spectrum_file"])
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    ax.loglog(raw[:, 0], raw[:, 1], color="0.8", lw=0.5, label="averaged PSD (DFT bins)")
    ax.loglog(smooth[:, 0], smooth[:, 1], "k.-", ms=3, lw=0.8, label="log-binned (30/decade)")
    if g.get("omega0_fit") is not None and g.get("fit_PL") is not None:
        wn, gam, PL = v(g, "omega0_fit_omega_n"), v(g, "omega0_fit_damping"), v(g, "fit_PL")
        w = np.logspace(np.log10(raw[0, 0]), np.log10(v(g, "omega_f") / 2), 400)
        ax.loglog(w, PL * wn ** 4 / ((wn ** 2 - w ** 2) ** 2 + gam ** 2 * w ** 2), "C0", label="damped-oscillator fit")
        lo, hi = g["fit_window"]
        ax.axvspan(lo, hi, color="C0", alpha=0.08, label="fitted range")
        ax.axvline(v(g, "omega0_fit"), color="C0", ls="--", lw=0.8)
    ax.axvline(v(g, "omega0_fft"), color="k", ls=":", lw=0.8, label="argmax")
    for k, c in (("omega0_thermodynamic", "C1"), ("omega0_continuum", "C2"), ("omega0_cushion", "C3")):
        if g.get(k) is not None:
            ax.axvline(v(g, k), color=c, lw=1, label=k.replace("omega0_", "model: "))
    ax.set_xlim(raw[0, 0], v(g, "omega_f") * 0.6)
    ax.set_xlabel("ω [rad/t_g]"), ax.set_ylabel("PSD of z_cm [d² t_g]")
    ax.set_title(f"A = 1, S = 400: {g['runs']} runs × 5000 T averaged", fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    path = os.path.join(figdir, "spectrum_A1_S400.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def span(vals, digits=2, kind="f"):
    vals = [x for x in vals if x is not None and math.isfinite(x)]
    return f"{min(vals):.{digits}{kind}} … {max(vals):.{digits}{kind}}" if vals else "–"


def why_section(allfit, hi):
    """Why the paper's models miss, claim by claim, from the same fits (figure: why_models_miss.png)."""
    L = ["\n## Why the paper's models miss\n",
         "Each of the paper's assumptions against what the same ensembles measure (all ensembles; S ≥ 144 where "
         "said). Figure: [why_models_miss.png](figures/why_models_miss.png), one panel each.\n"]
    k = [1 / v(g, "ratio_continuum_fit") ** 2 for g in allfit if g.get("ratio_continuum_fit")]
    L.append(f"1. **The continuum model's spring** (ω₀² = g ρ_g/m_s: the restoring force is the change of the gas "
             f"column's weight as the interface moves). The column's spring, m_s ω₀², is {span(k)} times g ρ_g "
             f"(panel a): the gas under the cluster is a pressure spring, compressed by the cluster, not a "
             f"hydrostatic one. This alone is the model's miss (continuum/fit = "
             f"{span([v(g, 'ratio_continuum_fit') for g in allfit], 3)}).")
    th = [v(g, "ratio_thermodynamic_fit") for g in allfit]
    cu = [v(g, "ratio_cushion_fit") for g in hi if g.get("ratio_cushion_fit")]
    hr = [v(g, "h_cushion") / v(g, "h_g") for g in allfit if g.get("h_cushion")]
    L.append(f"2. **The thermodynamic model's spring height** (ω₀² = γg/h_g with h_g = ⟨z_cm⟩). The height a γ = 1.67 "
             f"spring needs, γg/ω₀², lies h_offset = {span([v(g, 'h_offset') for g in allfit])} d below ⟨z_cm⟩; the "
             f"cushion under the cluster is h_cushion = {span(hr)} × h_g (panel b). With h_cushion in place of h_g "
             f"the same formula gives cushion/fit = {span(cu, 3)} at S ≥ 144, against thermodynamic/fit = "
             f"{span(th, 3)}: the spring's height accounts for the model's miss, γ = 1.67 does not need to change.")
    mg = [v(g, "m_g_over_m_s") for g in allfit]
    L.append(f"3. **The identity of the two models, γ = m_g/m_s** (the paper's consistency condition). m_g/m_s = "
             f"{span(mg)} (panel c), {span([GAMMA / x for x in mg], 1)} times short of 1.67: the gas carries less "
             f"than the cluster's mass, and the two models cannot both hold; here neither does.")
    fl = [v(g, "floor_line_2omega_over_paper") for g in allfit if g.get("floor_line_2omega_over_paper") is not None]
    ex = [v(g, "stress_excess_paper") for g in allfit if g.get("stress_excess_paper") is not None]
    sw = [v(g, "stress_over_weight") for g in allfit if g.get("stress_over_weight") is not None]
    if fl:
        L.append(f"4. **The forcing** (the bottom stress = weight + (3/2) g ρ_g S cos 2ωt + (1/2) g ρ_g S, physics.md §7.1). "
                 f"σ_b's 2ω line is {span(fl)} of (3/2) g ρ_g S (panel d), and the mean stress is the weight "
                 f"(⟨σ_b + σ_side⟩/weight = {span(sw, 4)}), not the weight plus (1/2) g ρ_g S = {span(ex, 1)} weights. "
                 f"Neither term sets ω₀ (a constant shifts the centre, a 2ω force drives a response at 2ω), so the "
                 f"forced oscillator's ω₀ is the continuum model's and misses with it; the LFO itself is a noise-driven "
                 f"mode (docs/model.md \"What drives the LFO\").")
    else:
        L.append("4. **The forcing**: not tested (these runs did not record the floor stress).")
    return L


def hydro_section(rows):
    """The hydrodynamic model (from the control parameters alone) beside each ensemble."""
    gs = [g for g in rows if g.get("omega0_hydro") is not None]
    L = ["\n## The hydrodynamic model, from (A, S, F, e, box) alone [PROPOSAL, docs/model.md]\n"]
    if not gs:
        return L + ["Not evaluated (`lfo-model fit --no-hydro`, or no ensemble has a floating cluster in the model).\n"]
    L.append("`lfo-model fit`'s `omega0_hydro`, `Q_hydro`, `z_cm_hydro`, `phi_max_hydro` at each ensemble's parameters, "
             "beside the simulation's ω₀ (fit), Q and ⟨z_cm⟩. No simulated profile enters the model.\n")
    L.append("| ensemble | ω₀ fit | ω₀ hydro | hydro/fit | Q fit | Q hydro | ⟨z_cm⟩ sim [d] | ⟨z_cm⟩ hydro [d] | hydro/sim | φ_max hydro |")
    L.append("|" + "---|" * 10)
    for g in gs:
        L.append(f"| {g['name']} | {pm(g, 'omega0_fit', 4)} | {v(g, 'omega0_hydro'):.4f} | {v(g, 'ratio_hydro_fit'):.3f} | "
                 f"{v(g, 'Q_fit'):.2f} | {v(g, 'Q_hydro'):.2f} | {pm(g, 'h_g', 2)} | {v(g, 'z_cm_hydro'):.2f} | "
                 f"{v(g, 'z_cm_hydro') / v(g, 'h_g'):.3f} | {v(g, 'phi_max_hydro'):.3f} |")
    miss = [g["name"] for g in rows if g.get("omega0_fit") is not None and g.get("omega0_hydro") is None]
    hi = [g for g in gs if v(g, "S") >= 144]
    L.append(f"\nAt S ≥ 144: hydro/fit = {span([v(g, 'ratio_hydro_fit') for g in hi], 3)}, Q_hydro/Q_fit = "
             f"{span([v(g, 'Q_hydro') / v(g, 'Q_fit') for g in hi])}, ⟨z_cm⟩ hydro/sim = "
             f"{span([v(g, 'z_cm_hydro') / v(g, 'h_g') for g in hi], 3)} (the issue's aim: ω₀ and ⟨z_cm⟩ within 5%, Q within 30%)."
             + (f" No model number for {', '.join(miss)}: " + "; ".join(f"{g['name']}: {g.get('hydro_note')}" for g in rows if g['name'] in miss) if miss else ""))
    return L


def write_report(rows, a, figures, profiles):
    L = []
    L.append("# The paper's models against lfo's simulations\n")
    L.append("Generated by `data/studies/model-study.sh` (runs, resumable) and "
             "`data/studies/model_study_report.py` (this page and its figures); do not edit by hand — "
             "docs/model.md discusses it. Every ensemble is fitted by `lfo-model fit` "
             f"(lfo {rows[0].get('lfo_version', '')}): ω₀ three ways, errors from the jackknife over its seeds (1σ), "
             "the two-phase inputs of physics.md §6.6, the paper's two models (§7.1, §7.2) and the cushion "
             "variant (§7.5, a PROPOSAL found after seeing exploratory runs), γ = 1.67. ω₀ in rad/t_g.\n")
    L.append("Columns: `fit` the peak of the damped-oscillator fit of the averaged spectrum (`omega0_fit`), "
             "`ACF` the autocorrelation fit's frequency ω_d (`omega0_acf`; ω_d > ω_peak by ≈ 1/(8Q²)), `argmax` the "
             "log-binned maximum (`omega0_fft`, error incl. its bin), `Q` from the spectral fit; the ratios are "
             "model/`omega0_fit`; `γ_eff` = ω₀² h_g/g, which the thermodynamic model needs to be γ = 1.67, and "
             "`h_offset` = h_g − γg/ω₀², the height by which ⟨z_cm⟩ overshoots the spring the model needs.\n")
    for key, title in GROUPS:
        gs = [g for g in rows if g["group"] == key]
        if not gs:
            continue
        L.append(f"\n## {title}\n")
        L.append("| ensemble | runs | ⟨z_cm⟩ = h_g [d] | σ(z_cm) = A₀ [d] | ω₀ fit | ω₀ ACF | ω₀ argmax | Q | continuum/fit "
                 "| thermodynamic/fit | cushion/fit (f = 0.4 / 0.5 / 0.6) | h_cushion [d] | m_g/m_s | γ_eff | h_offset [d] |")
        L.append("|" + "---|" * 15)
        for g in gs:
            w = v(g, "omega0_fit")
            c = lambda k: v(g, k) / w
            L.append(f"| {g['name']} | {g['runs']} | {pm(g, 'h_g', 2)} | {pm(g, 'A0', 3)} | {pm(g, 'omega0_fit', 4)} | "
                     f"{pm(g, 'omega0_acf', 4)} | {pm(g, 'omega0_fft', 3)} | {v(g, 'Q_fit'):.2f} | "
                     f"{pm(g, 'ratio_continuum_fit', 3)} | {pm(g, 'ratio_thermodynamic_fit', 3)} | "
                     f"{c('omega0_cushion_f40'):.3f} / {pm(g, 'ratio_cushion_fit', 3)} / {c('omega0_cushion_f60'):.3f} | "
                     f"{pm(g, 'h_cushion', 2)} | {pm(g, 'm_g_over_m_s', 3)} | {pm(g, 'gamma_eff', 2)} | {pm(g, 'h_offset', 2)} |")
    # Counts for the claims.
    L.append("\n## What the numbers say\n")
    grid = [g for g in rows if g["group"] == "grid"]
    allfit = [g for g in rows if g.get("omega0_fit") is not None]
    def within(gs, key, tol):
        ok = [g for g in gs if g.get(key) is not None and abs(v(g, key) - 1) <= tol]
        return len(ok), len(gs)
    hi = [g for g in allfit if v(g, "S") >= 144]
    for key, label in (("ratio_thermodynamic_fit", "thermodynamic √(γg/h_g)"), ("ratio_continuum_fit", "continuum √(gρ_g/m_s)"),
                       ("ratio_cushion_fit", "cushion √(γg/h_cushion) [PROPOSAL]")):
        vals = [v(g, key) for g in allfit if g.get(key) is not None]
        n5, n = within(hi, key, 0.05)
        L.append(f"- {label}: model/fit between {min(vals):.3f} and {max(vals):.3f} over all {len(vals)} ensembles; "
                 f"within ±5% of the fitted ω₀ in {n5} of {n} ensembles with S ≥ 144.")
    for grp in ("grid", "filling", "variant", "holdout"):
        gs = [g for g in allfit if g["group"] == grp and g.get("ratio_cushion_fit") is not None]
        if gs:
            n5, n = within(gs, "ratio_cushion_fit", 0.05)
            L.append(f"  - cushion, {grp}: within ±5% in {n5} of {n}.")
    mgms = [v(g, "m_g_over_m_s") for g in allfit]
    ge = [v(g, "gamma_eff") for g in allfit]
    ho = [v(g, "h_offset") for g in allfit]
    L.append(f"- m_g/m_s = {min(mgms):.2f} … {max(mgms):.2f} (the paper's identity of its two models needs γ = 1.67); "
             f"γ_eff = ω₀² h_g/g = {min(ge):.2f} … {max(ge):.2f}; h_offset = {min(ho):.2f} … {max(ho):.2f} d.")
    L += why_section(allfit, hi)
    L += hydro_section(rows)
    L += profiles_section(profiles)
    L.append("\n### Power laws ω₀ ∝ S^b (main grid, weighted by the jackknife errors, 95% intervals)\n")
    L.append("| A | points | b of ω₀ [rad/t_g] vs S | b of ω₀T [rad/period] vs S | b of ω₀ [rad/t_g] vs ω_f | b of A₀ vs S |")
    L.append("|---|---|---|---|---|---|")
    for A in sorted({v(g, "A") for g in grid}, reverse=True):
        gs = sorted((g for g in grid if v(g, "A") == A and g.get("omega0_fit") is not None), key=lambda g: v(g, "S"))
        S = [v(g, "S") for g in gs]
        w = [v(g, "omega0_fit") for g in gs]
        e = [v(g, "omega0_fit_error") for g in gs]
        per = [2 * math.pi * v(g, "omega0_fit") / v(g, "omega_f") for g in gs]
        per_e = [2 * math.pi * v(g, "omega0_fit_error") / v(g, "omega_f") for g in gs]
        wf = [v(g, "omega_f") for g in gs]
        b1, c1 = power_law(S, w, e)
        b2, c2 = power_law(S, per, per_e)
        b3, c3 = power_law(wf, w, e)
        b4, c4 = power_law(S, [v(g, "A0") for g in gs], [v(g, "A0_error") for g in gs])
        L.append(f"| {A:g} | {len(gs)} | {b1:.3f} ± {c1:.3f} | {b2:.3f} ± {c2:.3f} | {b3:.3f} ± {c3:.3f} | {b4:.3f} ± {c4:.3f} |")
    L.append("\nAt fixed A, ω_f = √S/A, so the exponent against ω_f is twice that against S, and ω₀T = 2πω₀/ω_f "
             "adds −1/2 to the exponent against S. The paper's \"faster than inverse linear, ~S^(−3/2)\" is "
             "compared with these in docs/model.md.\n")
    L.append("\n## Figures\n")
    for f in figures:
        L.append(f"![{os.path.basename(f)}](figures/{os.path.basename(f)})\n")
    L.append("\n## Regenerate\n")
    L.append("```sh\ndata/studies/model-study.sh --out runs/model-study --jobs 2   # runs (resumable), then this report\n"
             "/usr/bin/python3 data/studies/model_study_report.py --study runs/model-study "
             "--lfo-model build/tools/lfo-model --docs docs   # the report alone\n```\n")
    L.append(f"Ensembles: {len(rows)}; runs: {sum(g['runs'] for g in rows)}.\n")
    path = os.path.join(a.docs, "models-vs-simulation.md")
    fd, tmp = tempfile.mkstemp(dir=a.docs, prefix=".models-vs-simulation.", suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        f.write("\n".join(L))
    os.replace(tmp, path)
    print(f"model_study_report.py: wrote {path} ({len(rows)} ensembles) and {len(figures)} figure(s)")


if __name__ == "__main__":
    main()
