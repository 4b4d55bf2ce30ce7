#!/usr/bin/env bash
# One shard of a Monte Carlo campaign per array task (submit with deploy/slurm/submit.sh,
# which also queues the merge). Task I of an array of N runs `--shard I/N`: the runs i with
# i mod N = I, so any N gives the same merged report.
#
# Environment (exported by submit.sh): HOST_SIM (the host-sim binary, on a path every node
# sees), RUNS, SEED, DURATION_S, SPEED_MPS, OUT (a shared directory), SCENARIO (optional).
#SBATCH --job-name=auv-montecarlo
#SBATCH --cpus-per-task=2
#SBATCH --output=auv-montecarlo-%A_%a.out
set -euo pipefail
: "${HOST_SIM:?set HOST_SIM}" "${RUNS:?set RUNS}" "${OUT:?set OUT}"
i=${SLURM_ARRAY_TASK_ID:?run as an array job}
n=${SLURM_ARRAY_TASK_COUNT:?run as an array job}
args=(montecarlo)
[ -n "${SCENARIO:-}" ] && args+=("$SCENARIO")
args+=(--runs "$RUNS" --seed "${SEED:-1}" --shard "$i/$n" --out "$OUT/shard-$i")
[ -n "${DURATION_S:-}" ] && args+=(--duration-s "$DURATION_S")
[ -n "${SPEED_MPS:-}" ] && args+=(--speed-mps "$SPEED_MPS")
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
exec "$HOST_SIM" "${args[@]}"
