#!/usr/bin/env bash
# CI check: a small campaign through a one-node Slurm (start-single-node.sh) merges to
# exactly the single-process report (every run's record and the totals; wall time aside).
# Usage: deploy/slurm/check.sh HOST_SIM_BINARY
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$(realpath "${1:?host-sim binary}")
# Exit 3 (not 1) when Slurm itself cannot be started here: CI reports that as skipped.
"$here/start-single-node.sh" >/dev/null || { echo "slurm: could not start a one-node cluster" >&2; exit 3; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
common=(--runs 12 --seed 5 --duration-s 40)
"$bin" montecarlo "${common[@]}" --out "$work/single" >/dev/null
HOST_SIM=$bin OUT=$work/slurm RUNS=12 SEED=5 DURATION_S=40 SHARDS=3 "$here/submit.sh" --wait
python3 - "$work/single/montecarlo.json" "$work/slurm/merged/montecarlo.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for r in (a, b):
    r["totals"].pop("wall_s")
if a != b:
    sys.exit("slurm: merged report differs from the single-process run")
print(f"slurm: 3 array tasks merged = single-process run ({len(a['runs'])} runs, "
      f"{a['totals']['converged']} converged)")
PY
