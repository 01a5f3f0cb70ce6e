#!/usr/bin/env bash
# Callgrind instruction counts per collision of lfo-sim (docs/performance.md): the φ = 0.45
# elastic smooth bulk (t_c = 0) at N = 1000 and 32000, each as the difference of two runs of
# different windows divided by the difference of their collisions (start-up and output cancel),
# and the whole 300 T column run. Usage: bench/callgrind_counts.sh LFO_SIM [WORKDIR]
set -euo pipefail
SIM=$(realpath "$1")
WORK=${2:-/tmp/lfo-callgrind}
mkdir -p "$WORK"
/usr/bin/python3 - "$WORK" <<'PY'
import math, sys
work = sys.argv[1]
for n, windows in ((1000, (1.0, 3.0)), (32000, (1.0, 1.5))):
    phi = 0.45  # the lattice of lfo::sim::bulk_config_toml
    L = (n * math.pi / 6 / phi) ** (1 / 3)
    side = math.ceil(n ** (1 / 3) - 1e-9)
    sp = math.floor(L / side * 1e6) / 1e6
    pert = max(0, math.floor((sp - 1) / 2 * 1e6) / 1e6 - 1e-6)
    for tag, w in zip("ab", windows):
        open(f"{work}/bulk{n}{tag}.toml", "w").write(
            f"[box]\nlx={L!r}\nly={L!r}\nlz={L!r}\nx='periodic'\ny='periodic'\nz='periodic'\n[particles]\nn={n}\n"
            f"[drive]\nshape='none'\n[gravity]\ng=0.0\n[init]\nspacing={sp!r}\nperturbation={pert!r}\n"
            f"[collision]\nnormal_restitution=1.0\nfriction=0.0\ntc=0.0\n[run]\ntransient=1.0\nduration={w}\nsample_interval={w}\n")
PY
count() {  # count NAME ARGS...: instructions, then collisions
  rm -rf "$WORK/$1"
  valgrind --tool=callgrind --callgrind-out-file="$WORK/$1.out" "$SIM" run --quiet --out "$WORK/$1" "${@:2}" 2>"$WORK/$1.log"
  echo "$(grep -o 'Collected : [0-9]*' "$WORK/$1.log" | grep -o '[0-9]*$') $(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['collisions'])" "$WORK/$1/summary.json")"
}
for n in 1000 32000; do
  read -r ia ca < <(count "bulk${n}a" "$WORK/bulk${n}a.toml")
  read -r ib cb < <(count "bulk${n}b" "$WORK/bulk${n}b.toml")
  echo "N = $n: $(( (ib - ia) / (cb - ca) )) instructions per collision ($((cb - ca)) collisions)"
done
read -r ic cc < <(count column --set run.periods=200 --set run.transient_periods=100)
echo "column, 300 T: $ic instructions"
