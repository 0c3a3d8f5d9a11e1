#!/usr/bin/env bash
# Crushing benchmark: one consolidated state (bench/crushing.yaml, seeded), prepared once
# and cached, then sheared the same fixed distance (so the same number of steps) by each
# binary given, alternating, median of REPEATS. Prints per run: wall time, particle-steps
# per second, crush events and neighbour-list rebuilds.
#   bash bench/crushing.sh                              # build/engine/crushbox
#   OUT_DIR=/tmp/crush-bench REPEATS=3 bash bench/crushing.sh OLD_BINARY NEW_BINARY
# The state is prepared by the first binary; every binary must read that state format.
# A first binary older than this config's keys (e.g. 1e56458, the issue's reference) gets its
# own config in CONFIG0 (bench/crushing_1e56458.yaml: growth in steps, no smooth start); the
# other binaries then shear the same state with this config at shear.ramp_mm 0, the state's
# stored preparation config replaced by their own resolved one (`crushbox config`), which
# they compare with theirs before shearing:
#   CONFIG0=bench/crushing_1e56458.yaml bash bench/crushing.sh OLD_BINARY NEW_BINARY
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
OUT="${OUT_DIR:-/tmp/crush-bench}"
REPEATS="${REPEATS:-3}"
THREADS="${THREADS:-1}"
PY="${PYTHON:-/usr/bin/python3}"
BINS=("$@")
[ ${#BINS[@]} -gt 0 ] || BINS=(build/engine/crushbox)
for b in "${BINS[@]}"; do [ -x "$b" ] || { echo "crushing.sh: no executable $b" >&2; exit 2; }; done
mkdir -p "$OUT"
CFG=bench/crushing.yaml
CONFIG0="${CONFIG0:-}"
CFGS=() STATES=()
STATE="$OUT/state${CONFIG0:+_config0}.h5"
if [ ! -s "$STATE" ]; then
  echo "# preparing $STATE with ${BINS[0]} (untimed)" >&2
  "${BINS[0]}" prepare "${CONFIG0:-$CFG}" -o "$STATE.tmp" --threads "$THREADS" 2>"$OUT/prepare.log"
  mv "$STATE.tmp" "$STATE"
fi
for k in "${!BINS[@]}"; do
  if [ -z "$CONFIG0" ]; then CFGS[$k]=$CFG; STATES[$k]=$STATE; continue; fi
  if [ "$k" = 0 ]; then CFGS[$k]=$CONFIG0; STATES[$k]=$STATE; continue; fi
  CFGS[$k]="$OUT/crushing_noramp.yaml"
  sed 's/local_damping: 0.7}/local_damping: 0.7, ramp_mm: 0}/' "$CFG" > "${CFGS[$k]}"
  grep -q "ramp_mm: 0" "${CFGS[$k]}" || { echo "crushing.sh: cannot set shear.ramp_mm in $CFG" >&2; exit 2; }
  STATES[$k]="$OUT/state_adopted_$k.h5"
  "${BINS[$k]}" config "${CFGS[$k]}" -o "$OUT/resolved_$k.json"
  cp "$STATE" "${STATES[$k]}.tmp"
  "$PY" - "${STATES[$k]}.tmp" "$OUT/resolved_$k.json" <<'PYEOF'
import json
import sys
import h5py
state, resolved = sys.argv[1:]
new = json.load(open(resolved))
with h5py.File(state, "r+") as f:
    cfg = json.loads(f.attrs["config"])
    for key in ("seed", "axial_stress_kPa", "box", "specimen", "contact", "dynamics", "compression",
                "consolidation", "servo"):  # the sections `shear` compares (prepare_mismatch)
        cfg[key] = new.get(key)
    f.attrs["config"] = json.dumps(cfg)
PYEOF
  mv "${STATES[$k]}.tmp" "${STATES[$k]}"
done
echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ) $(git rev-parse --short HEAD 2>/dev/null || echo unknown) threads=$THREADS config=$CFG${CONFIG0:+ config0=$CONFIG0}"
printf "%-40s %6s %9s %12s %8s %9s %10s\n" binary repeat seconds psteps_per_s crushes rebuilds particles
for rep in $(seq 1 "$REPEATS"); do
  for k in "${!BINS[@]}"; do
    b="${BINS[$k]}"
    res="$OUT/result_${k}_${rep}.h5"
    rm -f "$res" "$res".*
    t0=$(date +%s.%N)
    "$b" shear "${CFGS[$k]}" --state "${STATES[$k]}" -o "$res" --threads "$THREADS" 2>"$OUT/shear_${k}_${rep}.log"
    t1=$(date +%s.%N)
    rebuilds=$(grep -o '[0-9]* neighbour-list rebuilds' "$OUT/shear_${k}_${rep}.log" | awk '{print $1}')
    "$PY" - "$res" "$t0" "$t1" "$b" "$rep" "${rebuilds:-?}" <<'PYEOF'
import sys
import h5py
import numpy as np
path, t0, t1, binary, rep, rebuilds = sys.argv[1:]
with h5py.File(path, "r") as f:
    s = f["series"]
    step = np.asarray(s["step"], dtype=float)
    n = np.asarray(s["particle_count"], dtype=float)
    crushes = f["crush_events"]["parent_id"].shape[0] if "crush_events" in f else 0
# particle-steps of the shear stage: each output interval at the count it ends with
psteps = float(np.sum(np.diff(step) * n[1:]))
sec = float(t1) - float(t0)
print(f"{binary:<40s} {rep:>6s} {sec:9.2f} {psteps / sec:12.4g} {crushes:8d} {rebuilds:>9s} {int(n[-1]):10d}")
PYEOF
  done
done
