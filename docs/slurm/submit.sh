#!/usr/bin/env bash
# Submits a sharded frugal study to Slurm: an array of SHARDS shares, then the compose job once every
# task has ended well (docs/studies_at_scale.md).
#   FRUGAL=… DIR=… STUDY=all SHARDS=16 JOBS=8 [OPTIONS="--quick"] docs/slurm/submit.sh
set -euo pipefail
: "${DIR:?DIR: the output directory of the study, on a file system every node sees}"
SHARDS=${SHARDS:-4}
JOBS=${JOBS:-4}
here=$(cd "$(dirname "$0")" && pwd)
export DIR FRUGAL STUDY JOBS OPTIONS WAIT
array=$(sbatch --parsable --export=ALL --array=1-"$SHARDS" --cpus-per-task="$JOBS" "$here/study_share.sh")
compose=$(sbatch --parsable --export=ALL --dependency=afterok:"${array%%;*}" --cpus-per-task="$JOBS" \
  "$here/study_compose.sh")
echo "shares: job ${array%%;*} (array 1-$SHARDS); compose: job ${compose%%;*}"
