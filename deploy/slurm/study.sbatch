#!/bin/bash
# A 1000-trial `inspect study` (5 sizes x 100 seeds x 2 plans) as a Slurm job array: task I runs
# `--shard I/SHARDS` (SLURM_ARRAY_TASK_ID) into its own directory. A requeued or resubmitted task
# resumes its shard (the trials already in its results.jsonl are skipped).
#
#   mkdir -p logs
#   jid=$(sbatch --parsable deploy/slurm/study.sbatch)
#   sbatch --dependency=afterok:"$jid" --wrap 'inspect merge study/shard-* --out study/merged'
#
# Keep --array=0-(SHARDS-1) and SHARDS in step; the array must start at 0.
#SBATCH --job-name=inspect-study
#SBATCH --array=0-9
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=12:00:00
#SBATCH --requeue
#SBATCH --output=logs/study-%A_%a.out
set -euo pipefail

SHARDS=10
OUT="${STUDY_OUT:-$PWD/study}"
INSPECT="${INSPECT:-inspect}"
# One rayon thread per allocated core.
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-2}"

exec "$INSPECT" study --targets 10,20,30,40,50 --seeds 100 --plans mip,naive \
    --shard "${SLURM_ARRAY_TASK_ID}/${SHARDS}" \
    --out "${OUT}/shard-${SLURM_ARRAY_TASK_ID}"
