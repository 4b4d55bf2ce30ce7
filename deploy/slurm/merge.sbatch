#!/usr/bin/env bash
# Joins the shards of deploy/slurm/montecarlo.sbatch into OUT/merged/montecarlo.json: equal,
# run for run, to one process running the whole campaign. Queued by submit.sh with
# --dependency=afterok on the array job, so it runs only when every shard succeeded.
#SBATCH --job-name=auv-montecarlo-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=auv-montecarlo-merge-%j.out
set -euo pipefail
: "${HOST_SIM:?set HOST_SIM}" "${OUT:?set OUT}"
exec "$HOST_SIM" montecarlo merge "$OUT"/shard-* --out "$OUT/merged"
