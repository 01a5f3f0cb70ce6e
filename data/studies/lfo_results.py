"""Small readers shared by the study scripts (model_study_report.py, paper_figures.py,
phase_figures.py), and usable from any analysis in Python (docs/file-formats.md)."""
import math
import os

import numpy as np


def read_spectrum(path):
    """lfo-model's spectrum.csv: (raw, smoothed) arrays of (omega [rad/t_g], psd [d² t_g])."""
    raw, smooth, part = [], [], 0
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line:
                part = 1
                continue
            if line.startswith("#") or line.startswith("omega"):
                continue
            w, _, p = map(float, line.split(","))
            (raw if part == 0 else smooth).append((w, p))
    return np.array(raw), np.array(smooth)


def read_welch(path):
    """lfo-model's spectrum_welch.csv: a dict of arrays omega [rad/t_g], omega_over_drive, psd,
    psd_lo, psd_hi (its 95% interval) [d² t_g] and dof (docs/model.md, "Spectra")."""
    with open(path) as f:
        rows = [line.strip() for line in f if line.strip() and not line.startswith("#")]
    names = rows[0].split(",")
    values = np.array([[float(x) for x in r.split(",")] for r in rows[1:]])
    return {k: values[:, i] for i, k in enumerate(names)}


def fit_ensembles(lfo_model, folder, script, *flags):
    """The ensembles of `lfo-model fit FOLDER --json [flags]` as a list (its "ensembles"); a failure
    exits with one line naming the script and lfo-model's message."""
    import json
    import subprocess
    import sys
    out = subprocess.run([lfo_model, "fit", folder, "--json", *flags], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"{script}: lfo-model fit {folder} failed: {out.stderr.strip()}")
    d = json.loads(out.stdout)
    return d["ensembles"]


def write_atomic(path, text):
    """Writes `text` to `path` whole or not at all (a temporary file beside it, then a rename)."""
    tmp = os.path.join(os.path.dirname(path) or ".", "." + os.path.basename(path) + ".tmp")
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def study_arguments(description, script, numbers=False):
    """The study scripts' command line: SWEEP_DIR... --lfo-model PATH --out DIR (and, if asked,
    --numbers FILE), each sweep folder checked (a folder without sweep.json exits with one line naming it)."""
    import argparse
    import sys
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("sweeps", nargs="+")
    ap.add_argument("--lfo-model", required=True)
    ap.add_argument("--out", required=True)
    if numbers:
        ap.add_argument("--numbers", help="write the figures' numbers as JSON here")
        ap.add_argument("--only", help="comma-separated figures to make (default: all)")
    a = ap.parse_args()
    for s in a.sweeps:
        if not os.path.exists(os.path.join(s, "sweep.json")):
            sys.exit(f"{script}: {s}: not a sweep folder (no sweep.json)")
    return a


def read_vtk(path):
    """An lfo snapshot (legacy VTK): (t [t_g], positions N×3 [d], kinetic energy N [m d²/t_g²])."""
    lines = open(path).read().split("\n")
    t = float(lines[1].split("t = ")[1].split()[0])
    n = int(lines[4].split()[1])
    pts = np.array([list(map(float, l.split())) for l in lines[5:5 + n]])
    k = lines.index("SCALARS kinetic_energy double 1")
    return t, pts, np.array([float(v) for v in lines[k + 2:k + 2 + n]])


def pooled_field(run):
    """The phase observer's floor-frame fields of a run folder, all windows pooled (weights:
    samples × density): x, z' [d], number density [d⁻³], V_x, V_z [d/t_g], arrays [z'][x]."""
    import h5py
    with h5py.File(os.path.join(run, "run.h5"), "r") as f:
        g = f["phase"]
        w = g["window_samples"][()].astype(float)
        wd = np.nan_to_num(g["number_density"][()]) * w[:, None, None]
        tot = wd.sum(0)
        safe = np.where(tot > 0, tot, np.nan)
        vx = (np.nan_to_num(g["velocity_x"][()]) * wd).sum(0) / safe
        vz = (np.nan_to_num(g["velocity_z"][()]) * wd).sum(0) / safe
        return g["x"][()], g["z"][()], tot / w.sum(), vx, vz


def power_law(x, y, err):
    """Weighted least squares of log y = log a + b log x (x > 0, y > 0 with errors err > 0; points
    without one are left out); returns (b, 95% half-width), NaN for fewer than 3 points. The
    half-width is Student's t for n − 2 dof up to 6 (2.0 beyond), times the slope's standard error
    scaled by the reduced χ² where the points scatter more than their errors (never shrunk)."""
    x, y, err = map(np.asarray, (x, y, err))
    ok = np.isfinite(x) & (x > 0) & np.isfinite(y) & (y > 0) & np.isfinite(err) & (err > 0)
    x, y, err = x[ok], y[ok], err[ok]
    if len(x) < 3:
        return float("nan"), float("nan")
    X = np.vstack([np.ones_like(x), np.log(x)]).T
    w = (y / err) ** 2  # 1/σ² of log y
    cov = np.linalg.inv(X.T @ (X * w[:, None]))
    beta = cov @ (X.T @ (w * np.log(y)))
    resid = np.log(y) - X @ beta
    chi2 = float(np.sum(w * resid ** 2)) / max(len(x) - 2, 1)
    se = math.sqrt(cov[1, 1] * max(chi2, 1.0))
    t = {1: 12.71, 2: 4.30, 3: 3.18, 4: 2.78, 5: 2.57, 6: 2.45}.get(len(x) - 2, 2.0)
    return float(beta[1]), t * se
