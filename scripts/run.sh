#!/usr/bin/env bash
# The two entry points of the README, on a fresh Debian 12 machine as root:
#   bash scripts/run.sh main   install what is missing, build (Release), run the main job
#   bash scripts/run.sh test   install what is missing, build (Release), run every test
# and for the committed data (docs/reference_data.md): fromdata, refdata, missing, audit.
# Re-running skips packages already installed and an up-to-date build.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
what="${1:-main}"

# Debian packages the project needs (build, tests, benchmark, workflow and figures).
PACKAGES=(cmake g++ ninja-build pkg-config git libeigen3-dev libyaml-cpp-dev libcli11-dev
          libhdf5-dev nlohmann-json3-dev libgtest-dev libgmock-dev python3-h5py python3-numpy
          python3-scipy python3-matplotlib python3-yaml python3-jsonschema python3-pytest snakemake)

bash scripts/apt_missing.sh "${PACKAGES[@]}"

case "$what" in
  fromdata)
    # bash scripts/run.sh fromdata [PROFILE]: claims, the figures the summaries can draw and
    # the index from the committed data/reference/<PROFILE>/ alone -> results/<PROFILE>-fromdata/
    # (docs/reference_data.md). Before the build: it needs neither the engine nor HDF5 results.
    exec /usr/bin/python3 workflow/scripts/fromdata.py --profile "${2:-default}"
    ;;
esac

BUILD="${CRUSHBOX_BUILD:-build}"
if [ ! -f "$BUILD/build.ninja" ]; then
  cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$BUILD" -j "$(nproc)"
export PATH="$PWD/$BUILD/engine:$PATH"
# The workflow (workflow/Snakefile, docs/workflow.md); its rules call Snakemake's own Python.
# Every Snakemake run goes through snakemake_lock.py: a killed run's stale lock is removed
# (one line says so), a live run's stops this one (status 2).
SM=(/usr/bin/python3 workflow/scripts/snakemake_lock.py snakemake)
SNAKEMAKE=("${SM[@]}" --cores "$(nproc)" --rerun-incomplete --keep-going --config build_dir="$BUILD")

case "$what" in
  main)
    mkdir -p results
    echo "== demo scene: examples/scenes/drop_on_floor.yaml -> results/demo_drop.h5"
    crushbox scene examples/scenes/drop_on_floor.yaml -o results/demo_drop.h5
    # One size, one window per thread count: under a minute. The side-by-side comparison
    # with LAMMPS and LIGGGHTS at 4,000 and 30,000 is bench/compare_peers.sh.
    echo "== benchmark: the peers' workload (self-built packing, N = 4000), particle-steps per second"
    crushbox bench --sizes 4000 --threads 1 2 --repeats 1 --steps 2000 | tee results/bench.txt
    echo "== workflow, default profile: every figure and the claims -> results/default/index.html"
    "${SNAKEMAKE[@]}" --configfile config/profiles/default.yaml
    echo "== open results/default/index.html (claims: results/default/claims.md)"
    ;;
  test)
    # Tests run side by side and some use 2-3 threads each: passive waiting keeps an
    # oversubscribed OpenMP team from spinning against its own tests (results unchanged).
    export OMP_WAIT_POLICY=PASSIVE
    ctest --test-dir "$BUILD" -j "$(nproc)" --output-on-failure
    # pytest: analysis metrics and claims on synthetic data, figures, the workflow (run plan,
    # dry run of the paper and overlay profiles, snakemake --lint, the config schema).
    echo "== pytest"
    /usr/bin/python3 -m pytest -q tests/analysis tests/figures tests/workflow
    echo "== workflow, smoke profile -> results/smoke/index.html"
    "${SNAKEMAKE[@]}" --configfile config/profiles/smoke.yaml
    echo "== workflow, paper profile: dry run"
    "${SM[@]}" -n --quiet rules --cores 2
    echo "== workflow, smoke profile through SLURM (one-node local cluster)"
    CRUSHBOX_BUILD="$BUILD" bash tests/workflow/test_slurm.sh
    ;;
  refdata)
    # bash scripts/run.sh refdata [PROFILE] [--partial]: the finished results/<PROFILE> (run `main`
    # or the profile's workflow first) as committed reference data in data/reference/<PROFILE>/
    # (docs/reference_data.md); no HDF5 file is copied. --partial merges the plan's finished runs
    # into the committed ones (a profile accumulated across sessions).
    profile="${2:-default}"
    partial=()
    if [ "$profile" = "--partial" ]; then profile="${3:-default}"; partial=(--partial); fi
    if [ "${3:-}" = "--partial" ]; then partial=(--partial); fi
    /usr/bin/python3 workflow/scripts/collect_reference.py "${partial[@]}" --results "results/$profile" \
      --out "data/reference/$profile" --build-dir "$BUILD"
    ;;
  missing)
    # bash scripts/run.sh missing [PROFILE] [N]: run (at most N of) the runs of PROFILE's plan not
    # yet committed under data/reference/<PROFILE>/runs/, then merge them into it (`refdata
    # PROFILE --partial`), so that a profile too long for one session accumulates over several
    # (docs/reference_data.md, "Accumulating a profile across sessions"). An engine build that
    # is not the committed runs' engine is refused first (exit status 2).
    profile="${2:-default}"
    limit=()
    if [ -n "${3:-}" ]; then limit=(--limit "$3"); fi
    /usr/bin/python3 workflow/scripts/accumulate.py status --profile "$profile" --label before
    targets_text="$(/usr/bin/python3 workflow/scripts/accumulate.py targets --profile "$profile" \
      --build-dir "$BUILD" "${limit[@]}")"
    profile_cfg=()
    if [ "$profile" != paper ]; then profile_cfg=(--configfile "config/profiles/$profile.yaml"); fi
    rc=0
    if [ -n "$targets_text" ]; then
      mapfile -t targets <<< "$targets_text"
      echo "== workflow, profile $profile: ${#targets[@]} missing runs (their specimens come along)"
      "${SNAKEMAKE[@]}" "${profile_cfg[@]}" -- "${targets[@]}" || rc=$?
    else
      echo "== nothing to run for profile $profile"
    fi
    # also after a failed run: whatever finished is collected (--keep-going)
    /usr/bin/python3 workflow/scripts/collect_reference.py --partial --results "results/$profile" \
      --out "data/reference/$profile" --build-dir "$BUILD" || rc=$?
    /usr/bin/python3 workflow/scripts/accumulate.py status --profile "$profile" --label after
    exit "$rc"
    ;;
  audit)
    # bash scripts/run.sh audit RUN [PROFILE]: prepare and shear one run from scratch with the
    # workflow's own rules in a temporary folder and compare its content digest with
    # data/reference/<PROFILE>/runs/RUN/digest.json. Exit 0 identical, 1 different, 2 bad
    # input, 3 the rerun failed. Its engine is this script's build, configured as the
    # reference runs' was (docs/reference_data.md: what the bytes depend on).
    run="${2:-}"
    profile="${3:-default}"
    if [ -z "$run" ]; then
      echo "usage: bash scripts/run.sh audit RUN [PROFILE]   (runs: data/reference/<PROFILE>/runs/)" >&2
      exit 2
    fi
    /usr/bin/python3 workflow/scripts/audit_run.py "$run" --profile "$profile" --build-dir "$BUILD" \
      --cores "$(nproc)"
    ;;
  *)
    echo "usage: bash scripts/run.sh main|test|fromdata [PROFILE]|refdata [PROFILE] [--partial]|missing [PROFILE] [N]|audit RUN [PROFILE]" >&2
    exit 2
    ;;
esac
