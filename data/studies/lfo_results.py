"""Small readers shared by the study scripts (model_study_report.py, paper_figures.py)."""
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
