#!/usr/bin/env bash
# One task of a Slurm job array running `limbus batch` over a share of the inputs.
#
#   sbatch --array=1-N resources/batch/limbus-array.sbatch OUT_DIR INPUT...
#
# Task K of N processes the K-th deterministic share (`limbus batch --shard K/N`)
# into OUT_DIR/shard-K; `limbus-merge.sbatch` (or `limbus batch --merge`) joins
# the shards' summaries. A task that is killed or requeued resumes: images whose
# report is complete are skipped. INPUTs are what `limbus batch` takes (files,
# folders, manifests), seen from every node (a shared file system).
# LIMBUS names the limbus program (default: limbus on the PATH).
#SBATCH --job-name=limbus-batch
#SBATCH --cpus-per-task=1
#SBATCH --output=limbus-batch-%A_%a.log
set -euo pipefail

if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=1-N $0 OUT_DIR INPUT..." >&2
  exit 2
fi
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
  echo "limbus-array.sbatch: not a job array task (submit with sbatch --array=1-N)" >&2
  exit 2
fi
# The shares are K/N for K = 1..N: the array must be exactly 1-N (a step or a
# gap would leave shares nobody processes).
if [ "${SLURM_ARRAY_TASK_MIN:-1}" != 1 ] || [ "${SLURM_ARRAY_TASK_MAX:-}" != "$SLURM_ARRAY_TASK_COUNT" ]; then
  echo "limbus-array.sbatch: the array must be 1-N (got ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?}" \
    "with $SLURM_ARRAY_TASK_COUNT tasks)" >&2
  exit 2
fi

out=$1
shift
k=$SLURM_ARRAY_TASK_ID
n=$SLURM_ARRAY_TASK_COUNT
# --: an input may start with '-' (it is a file name, not an option).
exec "${LIMBUS:-limbus}" batch --out "$out/shard-$k" --shard "$k/$n" --threads "${SLURM_CPUS_PER_TASK:-1}" -- "$@"
