#!/usr/bin/env bash
# Submits a Monte Carlo campaign as a Slurm array job of SHARDS tasks and a merge job that
# depends on it. Usage:
#   HOST_SIM=/shared/bin/host-sim OUT=/shared/mc RUNS=100000 SHARDS=50 deploy/slurm/submit.sh [--wait]
# Optional: SEED (default 1), DURATION_S, SPEED_MPS, SCENARIO. Prints the two job ids.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
: "${HOST_SIM:?set HOST_SIM}" "${OUT:?set OUT}" "${RUNS:?set RUNS}" "${SHARDS:?set SHARDS}"
[ "$SHARDS" -ge 1 ] || { echo "SHARDS must be >= 1" >&2; exit 2; }
export HOST_SIM OUT RUNS SEED="${SEED:-1}" DURATION_S="${DURATION_S:-}" SPEED_MPS="${SPEED_MPS:-}" SCENARIO="${SCENARIO:-}"
mkdir -p "$OUT"
cd "$OUT"
array=$(sbatch --parsable --export=ALL --array="0-$((SHARDS - 1))" "$here/montecarlo.sbatch")
merge=$(sbatch --parsable --export=ALL --dependency="afterok:$array" ${1:+"$1"} "$here/merge.sbatch")
echo "array job $array, merge job $merge"
