#!/bin/bash
# Table I (or any experiment) as a Slurm job array: one array task per shard, each
# running its deterministic slice with `capbench run --shard i/N` into its own
# folder; a dependent job merges the shards and prints the table. --resume makes a
# requeued or preempted task continue where it stopped.
#
#   jid=$(sbatch --parsable experiments/slurm/table1.sbatch)
#   sbatch --dependency=afterok:$jid --wrap \
#     "build/release/experiments/capbench merge runs/table1/shard-* --out runs/table1/all && \
#      build/release/experiments/capbench table runs/table1/all --paper > runs/table1/all/table.md"
#
# Environment: CAPBENCH_BIN (the capbench executable), EXPERIMENT (the YAML),
# OUT_ROOT (where shard-<i>/ folders go). Submit from the repository root.
#SBATCH --job-name=capbench-table1
#SBATCH --array=0-5
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=00:30:00
#SBATCH --output=slurm-%x-%A_%a.out
#SBATCH --requeue
set -euo pipefail
bin=${CAPBENCH_BIN:-build/release/experiments/capbench}
experiment=${EXPERIMENT:-experiments/table1.yaml}
out_root=${OUT_ROOT:-runs/table1}
shards=${SLURM_ARRAY_TASK_COUNT:-$((SLURM_ARRAY_TASK_MAX + 1))}
i=${SLURM_ARRAY_TASK_ID:?run this with sbatch (a job array)}
mkdir -p "$out_root"
exec "$bin" run "$experiment" --out "$out_root/shard-$i" --shard "$i/$shards" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume --no-table
