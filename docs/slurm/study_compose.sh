#!/usr/bin/env bash
# The compose step of a sharded frugal study: the same study without --shard, after every share
# (docs/studies_at_scale.md). It reads the stored runs and runs only what is missing (for `all`: the
# headline's sequential timing runs, the square and the push study). Environment as study_share.sh.
#SBATCH --job-name=frugal-compose
#SBATCH --cpus-per-task=4
#SBATCH --output=frugal-compose-%j.log
set -euo pipefail
: "${DIR:?DIR: the output directory of the study}"
FRUGAL=${FRUGAL:-frugal}
STUDY=${STUDY:-all}
JOBS=${JOBS:-${SLURM_CPUS_PER_TASK:-1}}
# shellcheck disable=SC2086
exec "$FRUGAL" study "$STUDY" --out "$DIR" --jobs "$JOBS" --no-progress ${OPTIONS:-}
