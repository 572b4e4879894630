#!/bin/bash
# One shard of the whole reproduction per array task: task i of an array over 0..N-1 runs the
# study's runs whose global index is i mod N into WORK/i (resuming an earlier attempt's).
# Submit from the repository (the default learned policy and trainings are read from it).
#
#   sbatch --array=0-15 scripts/slurm/reproduce.sbatch 16 shards [ntnsim reproduce flags…]
#   ntnsim reproduce --merge shards/{0..15} --out results/reproduction [the same flags]   # the report
#
# N is given, not read from SLURM_ARRAY_TASK_COUNT, so that resubmitting some indices only
# keeps each one's shard. NTNSIM names the binary (default: ntnsim on PATH).
#SBATCH --job-name=ntnsim-reproduce
#SBATCH --cpus-per-task=1
#SBATCH --output=ntnsim-reproduce-%A_%a.out
set -euo pipefail
if [ $# -lt 2 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "usage: sbatch --array=0-(N-1) $0 N WORK [ntnsim reproduce flags…]" >&2
  exit 2
fi
shards_count=$1 work=$2
shift 2
exec "${NTNSIM:-ntnsim}" reproduce --shard "${SLURM_ARRAY_TASK_ID}/${shards_count}" \
  --out "${work}/${SLURM_ARRAY_TASK_ID}" --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet "$@"
