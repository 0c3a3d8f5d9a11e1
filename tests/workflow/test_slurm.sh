#!/usr/bin/env bash
# The SLURM profile, for real: start a throw-away one-node SLURM cluster
# (../shared/tools/slurm-local.sh), run the smoke profile through it with
# workflow/profiles/slurm, check the outputs and that the engine jobs ran as SLURM jobs,
# and stop the cluster whatever happens (trap). Needs root (slurm-local.sh does).
#
#   bash tests/workflow/test_slurm.sh            # from anywhere; CRUSHBOX_BUILD=build by default
#
# Outputs go to results/smoke_slurm/ (profile name overridden), removed first, so the run
# starts from nothing and does not touch results/smoke/.
set -euo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$REPO"
BUILD="${CRUSHBOX_BUILD:-build}"
PROFILE_NAME=smoke_slurm
OUT="results/$PROFILE_NAME"

# slurm-local.sh lives beside the repository (../shared/tools); SLURM_LOCAL_SH overrides.
SLURM_LOCAL="${SLURM_LOCAL_SH:-}"
if [ -z "$SLURM_LOCAL" ]; then
  # Also beside the repository this one was cloned from (a clean clone elsewhere).
  origin="$(git -C "$REPO" config --get remote.origin.url 2>/dev/null || true)"
  case "$origin" in /*) ;; file://*) origin="${origin#file://}" ;; *) origin="" ;; esac
  for d in "$REPO/../shared/tools" \
           "$(git -C "$REPO" rev-parse --path-format=absolute --git-common-dir 2>/dev/null)/../../shared/tools" \
           ${origin:+"$origin/../shared/tools"}; do
    if [ -f "$d/slurm-local.sh" ]; then SLURM_LOCAL="$(cd "$d" && pwd)/slurm-local.sh"; break; fi
  done
fi
[ -n "$SLURM_LOCAL" ] && [ -f "$SLURM_LOCAL" ] || { echo "test_slurm: slurm-local.sh not found (set SLURM_LOCAL_SH)" >&2; exit 1; }

fail() { echo "test_slurm: FAIL: $*" >&2; exit 1; }

command -v sbatch >/dev/null 2>&1 && command -v munged >/dev/null 2>&1 || bash "$SLURM_LOCAL" install
export USER="${USER:-$(id -un)}"

started=0
cleanup() {
  local rc=$?
  if [ "$started" = 1 ]; then bash "$SLURM_LOCAL" stop || true; fi
  exit $rc
}
trap cleanup EXIT INT TERM
started=1
bash "$SLURM_LOCAL" start

rm -rf "$OUT"
mkdir -p .snakemake
marker="$(mktemp -p .snakemake slurm-test.XXXXXX)"
t0=$SECONDS
# The profile's thread counts are for paper-scale specimens; the smoke ones (a few hundred
# particles) run fastest on one thread each, and the local node has only 2 CPUs.
export OMP_WAIT_POLICY=PASSIVE
# Through snakemake_lock.py, as scripts/run.sh: the same directory as the smoke run's.
/usr/bin/python3 workflow/scripts/snakemake_lock.py snakemake --profile workflow/profiles/slurm \
  --set-threads prepare=1 shear=1 prepare_validation=1 shear_validation=1 \
  --configfile config/profiles/smoke.yaml "$@" --config profile="$PROFILE_NAME" build_dir="$BUILD"
echo "test_slurm: workflow through SLURM in $((SECONDS - t0)) s"

# Outputs: the index, every figure with its caption, claims, parameters, manifest.
[ -s "$OUT/index.html" ] || fail "no $OUT/index.html"
[ -s "$OUT/claims.json" ] && [ -s "$OUT/claims.md" ] || fail "no claims"
[ -s "$OUT/parameters.md" ] || fail "no parameters.md"
/usr/bin/python3 - "$OUT" <<'PY'
import json, os, sys, yaml
out = sys.argv[1]
m = json.load(open(os.path.join(out, "manifest.json")))
assert m["profile"] == "smoke_slurm", m["profile"]
figs = yaml.safe_load(open("config/config.yaml"))["figures"]
for f in figs:
    for ext in ("png", "pdf", "caption.md"):
        p = os.path.join(out, "figures", f"{f}.{ext}")
        assert os.path.getsize(p) > 0, p
for r in m["runs"]:
    assert os.path.getsize(r["result"]) > 0 and os.path.getsize(r["summary"]) > 0, r["name"]
html = open(os.path.join(out, "index.html")).read()
assert all(f"{f}.png" in html for f in figs)
print(f"test_slurm: {len(m['runs'])} manifest runs, {len(figs)} figures, index ok")
PY

# The engine jobs were SLURM jobs: Snakemake keeps one SLURM log per job.
count_logs() { find ".snakemake/slurm_logs/rule_$1" -name '*.log' -newer "$marker" 2>/dev/null | wc -l; }
n_prep=$(count_logs prepare)
n_shear=$(count_logs shear)
rm -f "$marker"
[ "$n_prep" -ge 1 ] && [ "$n_shear" -ge 1 ] || fail "no SLURM logs for prepare/shear jobs"
echo "test_slurm: OK (SLURM job logs: prepare $n_prep, shear $n_shear)"
