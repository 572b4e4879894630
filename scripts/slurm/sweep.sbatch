#!/bin/bash
# One shard of a sweep per array task: task i of an array over 0..N-1 runs the sweep's runs
# whose index is i mod N into SHARDS/i (resuming what an earlier attempt of that task left).
#
#   sbatch --array=0-7 scripts/slurm/sweep.sbatch 8 scenarios/fig_hap_cpu.ron shards [ntnsim sweep flags…]
#   sbatch --array=3 scripts/slurm/sweep.sbatch 8 scenarios/fig_hap_cpu.ron shards   # rerun task 3 only
#   ntnsim merge shards/{0..7} --out results/fig_hap_cpu                              # once all are done
#
# N is given, not read from SLURM_ARRAY_TASK_COUNT, so that resubmitting some indices only
# keeps each one's shard. NTNSIM names the binary (default: ntnsim on PATH).
#SBATCH --job-name=ntnsim-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=ntnsim-sweep-%A_%a.out
set -euo pipefail
if [ $# -lt 3 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "usage: sbatch --array=0-(N-1) $0 N SCENARIO SHARDS [ntnsim sweep flags…]" >&2
  exit 2
fi
shards_count=$1 scenario=$2 shards=$3
shift 3
exec "${NTNSIM:-ntnsim}" sweep "$scenario" --shard "${SLURM_ARRAY_TASK_ID}/${shards_count}" \
  --out "${shards}/${SLURM_ARRAY_TASK_ID}" --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet "$@"
