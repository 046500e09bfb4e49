#!/usr/bin/env bash
# Joins the summaries of a limbus-array.sbatch run: OUT_DIR/shard-* -> OUT_DIR/merged.
#
#   sbatch --dependency=afterany:ARRAY_JOB_ID resources/batch/limbus-merge.sbatch OUT_DIR
#
# afterany, not afterok: a shard with a failing image exits 3, and its failure
# notes belong in the merged summary too. The merge exits 3 as well when any
# image failed, 0 when all are done.
#SBATCH --job-name=limbus-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=limbus-merge-%j.log
set -euo pipefail

if [ $# -ne 1 ]; then
  echo "usage: sbatch $0 OUT_DIR" >&2
  exit 2
fi
out=$1
shopt -s nullglob
shards=("$out"/shard-*)
if [ ${#shards[@]} -eq 0 ]; then
  echo "limbus-merge.sbatch: no shard folders in $out (did the array run?)" >&2
  exit 2
fi
exec "${LIMBUS:-limbus}" batch --merge "${shards[@]}" --out "$out/merged"
