#!/usr/bin/env bash
# Side-by-side throughput: LAMMPS and LIGGGHTS (Debian packages, ../shared/bench/peers)
# and crushbox on the very same packings, in one sitting. Prints one line per case.
#   bash bench/compare_peers.sh                 (needs: apt-get install lammps liggghts)
#   OUT_DIR=/tmp/peers-out REPEATS=3 bash bench/compare_peers.sh
# The peers' run.sh writes the packings (LAMMPS data files) into OUT_DIR, once.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
PEERS="${PEERS_DIR:-../shared/bench/peers}"
export OUT_DIR="${OUT_DIR:-/tmp/peers-out}"
REPEATS="${REPEATS:-3}"
CRUSHBOX="${CRUSHBOX:-build/engine/crushbox}"
mkdir -p "$OUT_DIR"
[ -x "$CRUSHBOX" ] || { echo "build crushbox first (bash scripts/run.sh main)" >&2; exit 1; }
echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ) $(git rev-parse --short HEAD 2>/dev/null || echo unknown) $(nproc) cores"
REPEATS="$REPEATS" CODES="${CODES:-lammps liggghts lammps-hookehistory}" bash "$PEERS/run.sh"
for n in 4000 30000; do
  "$CRUSHBOX" bench --packing "$OUT_DIR/packing_$n.data" --threads 1 2 --repeats "$REPEATS"
done
