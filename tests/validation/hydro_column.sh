#!/usr/bin/env bash
# Issue #22 (validation label): the hydrodynamic model against lfo's own simulation of the paper's
# column (A = 1, S = 400, F = 12; 4 seeds × 2000 T after 100 T with output.heat_flux, ≈ 15 s on 2
# cores), piece by piece. Tolerances from the measured figures (docs/model.md, docs/validation.md):
#  - ω₀: the model's 0.4201 is deterministic; the simulated ω₀ of 4 × 2000 T carries a jackknife
#    error ≈ 2% (measured): hydro/fit = 1.077 (model study) within ±3σ → [1.01, 1.15];
#  - ⟨z_cm⟩: hydro/sim = 0.905 (model study), both nearly exact (the simulated one to 0.2%): ±0.025;
#  - in the cluster (φ ≥ φ_max/2): the model's loss D + D_side on the measured n, T is 0.985 of the
#    measured loss (3000 T runs), its EOS 0.90 of the weight's pressure: [0.9, 1.1] and [0.8, 1.0];
#    Fourier's law carries 0.26 of the measured flux — the documented miss, held to [0.15, 0.40] so
#    that a change of the transport closure shows here and in docs/model.md.
set -u
SIM=$1
MODEL=$2
SRC=$3
WORK=$4
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$WORK" && mkdir -p "$WORK"
"$SIM" run --out "$WORK/col" --seeds 1-4 --jobs 2 --set run.periods=2000 --set run.transient_periods=100 \
  --set output.heat_flux=true --quiet || fail "lfo-sim run"
"$MODEL" fit "$WORK/col" --json --no-spectrum > "$WORK/fit.json" 2>"$WORK/fit.err" || fail "lfo-model fit: $(cat "$WORK/fit.err")"
/usr/bin/python3 "$SRC/data/studies/heat_flux_report.py" --lfo-model "$MODEL" --out "$WORK/hf" --figure "$WORK/hf/heat_flux.png" "$WORK/col" \
  >/dev/null 2>"$WORK/hf.err" || fail "heat_flux_report.py: $(cat "$WORK/hf.err")"
/usr/bin/python3 - "$WORK/fit.json" "$WORK/hf/heat-flux.json" <<'PY' || exit 1
import json, sys
fit = json.load(open(sys.argv[1]))
e = fit["ensembles"][0]
hf = json.load(open(sys.argv[2]))["ensembles"][0]
cluster = next(b for b in hf["bands"] if b["band"] == "cluster")
checks = [("ratio_hydro_fit", e["ratio_hydro_fit"], 1.01, 1.15),
          ("z_cm_hydro / h_g", e["z_cm_hydro"] / e["h_g"], 0.88, 0.93),
          ("cluster loss: model/measured", cluster["sink_ratio"], 0.9, 1.1),
          ("cluster EOS: p(n, T)/weight above", cluster["p_ratio"], 0.8, 1.0),
          ("cluster heat flux: Fourier/measured", cluster["q_ratio"], 0.15, 0.40)]
bad = 0
for name, x, lo, hi in checks:
    ok = x is not None and lo <= x <= hi
    bad += not ok
    print(f"figure: {name} = {x:.4g} (allowed {lo} … {hi}){'' if ok else '  <-- FAIL'}")
print(f"figure: omega0_fit = {e['omega0_fit']:.4f} ± {e['omega0_fit_error']:.4f}, omega0_hydro = {e['omega0_hydro']:.4f}")
sys.exit(1 if bad else 0)
PY
echo "hydro_column: ok"
