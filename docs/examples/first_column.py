"""A first column from Python: run it, fit it, plot z_cm(t), the spectrum with the models and the
centred profile (docs/python.md).

    PYTHONPATH=build/python /usr/bin/python3 docs/examples/first_column.py --out runs/first
    # installed: PYTHONPATH=PREFIX/lib/python3.11/dist-packages, or nothing for PREFIX=/usr/local

The paper's column (l_x = l_y = 5 d, F = 12, A = 1 d, S = 400), three seeds of 1000 drive
periods (about 10 s on one core; --periods 100 for a look in a second). Writes OUT/first_column.png.
"""
import argparse
import os

import matplotlib

if not os.environ.get("DISPLAY"):
    matplotlib.use("Agg")  # headless: write the figure only
import matplotlib.pyplot as plt
import numpy as np

import lfo

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("--out", default="first-column", help="the ensemble's folder (default: first-column)")
ap.add_argument("--periods", type=float, default=1000, help="drive periods per run after the transient (default 1000)")
ap.add_argument("--seeds", default="1-3", help="seeds, e.g. 1-3 (default)")
ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
a = ap.parse_args()

cfg = lfo.Config()                       # the built-in column, data/configs/column.toml
cfg["run.periods"] = a.periods
print(cfg, "->", a.out)
lfo.run(cfg, a.out, seeds=a.seeds, jobs=a.jobs, force=True)

# Every quantity with its error (jackknife over the seeds) beside the models.
e = lfo.fit(a.out, as_frame=False)[0]
pm = lambda k: f"{e[k]:.4g} ± {e[k + '_error']:.2g}" if e.get(k) is not None and e.get(k + "_error") is not None else str(e.get(k))
print(f"omega0 (fit of the spectrum) = {pm('omega0_fit')} rad/t_g, LFO resolved: {e['lfo_resolved']}"
      + ("" if e["lfo_resolved"] else f" ({e['lfo_test']['why']})"))
for m in ("continuum", "thermodynamic", "hydro"):
    w = e.get(f"omega0_{m}")
    print(f"  {m:13s} omega0 = {w:.4g} rad/t_g  ratio to the fit {e.get(f'ratio_{m}_fit')}" if w else f"  {m}: n/a")

run = lfo.read_run(os.path.join(a.out, "seed-0001"))
s = lfo.spectrum(a.out)
fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
T = run.attrs["period"]
k = min(len(run.t), int(200 * T / run.attrs["sample_interval"]))  # the first 200 periods
ax[0].plot(run.t[:k] / T, run.z_cm[:k], lw=0.6)
ax[0].set(xlabel="t / T", ylabel="z_cm [d]", title="centre of mass (seed 1)")

ax[1].loglog(s["omega"], s["psd"], color="0.8", lw=0.5, label="periodogram")
ax[1].loglog(s["omega_smoothed"], s["psd_smoothed"], color="k", label="log-binned")
if np.isfinite(s["psd_fit"]).any():
    ax[1].loglog(s["omega"], s["psd_fit"], "r--", label="oscillator fit")
for key, c in (("omega0_fit", "r"), ("omega0_continuum", "C0"), ("omega0_thermodynamic", "C2")):
    if s.get(key):
        ax[1].axvline(s[key], color=c, ls=":", label=key.replace("omega0_", "ω₀ "))
if e.get("omega0_hydro"):
    ax[1].axvline(e["omega0_hydro"], color="C1", ls=":", label="ω₀ hydro")
ax[1].set(xlabel="ω [rad/t_g]", ylabel="PSD of z_cm [d² t_g]", title=f"spectrum, {s['runs']} runs")
ax[1].set_xlim(s["omega"][0], 0.7 * s["omega_f"])
ax[1].set_ylim(bottom=0.3 * np.nanmin(s["psd_smoothed"][s["omega_smoothed"] < 0.7 * s["omega_f"]]))
ax[1].legend(fontsize=8)

c = run.centred
ax[2].plot(c["zeta"], c["number_density"])
ax[2].set(xlabel="z − z_cm [d]", ylabel="ρ [d⁻³]", title="centred profile ρ(z − z_cm)")
fig.tight_layout()
png = os.path.join(a.out, "first_column.png")
fig.savefig(png, dpi=110)
print("figure:", png)
