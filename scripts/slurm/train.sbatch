#!/bin/bash
# One worker of a generalist training per array task: task i of an array over 0..N-1 plays the
# candidates k with k mod N = i of every generation the coordinator publishes in EXCHANGE,
# until it finishes. Start the coordinator anywhere that sees EXCHANGE (a login node, or a
# job of its own); a worker that dies is replaced by resubmitting its index.
#
#   ntnsim train-generalist suites/regimes.ron --out runs/generalist --workers exchange &
#   sbatch --array=0-7 scripts/slurm/train.sbatch 8 suites/regimes.ron exchange
#   sbatch --array=3 scripts/slurm/train.sbatch 8 suites/regimes.ron exchange   # replace task 3
#
# NTNSIM names the binary (default: ntnsim on PATH).
#SBATCH --job-name=ntnsim-train
#SBATCH --cpus-per-task=1
#SBATCH --output=ntnsim-train-%A_%a.out
set -euo pipefail
if [ $# -lt 3 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "usage: sbatch --array=0-(N-1) $0 N SUITE EXCHANGE [train-generalist flags…]" >&2
  exit 2
fi
workers=$1 suite=$2 exchange=$3
shift 3
exec "${NTNSIM:-ntnsim}" train-generalist "$suite" --worker "$exchange" \
  --index "${SLURM_ARRAY_TASK_ID}" --of "$workers" --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet "$@"
