#!/usr/bin/env bash
# One share of a frugal study per task of a Slurm job array (docs/studies_at_scale.md).
#   sbatch --array=1-N docs/slurm/study_share.sh      (docs/slurm/submit.sh does this and the compose job)
# Environment: FRUGAL (the CLI, default: frugal on PATH), DIR (on a file system every node sees), STUDY
# (default all), JOBS (runs at once in this task, default: the CPUs Slurm gave it), OPTIONS (more study
# options, the same for every task and the compose job), WAIT (1: --wait, the default; 0: stop with
# exit status 75 when a stage needs other tasks' runs).
#SBATCH --job-name=frugal-share
#SBATCH --array=1-4
#SBATCH --cpus-per-task=4
#SBATCH --output=frugal-share-%A_%a.log
set -euo pipefail
: "${DIR:?DIR: the output directory of the study, shared by every task}"
: "${SLURM_ARRAY_TASK_ID:?run as a task of a job array (sbatch --array=1-N)}"
FRUGAL=${FRUGAL:-frugal}
STUDY=${STUDY:-all}
JOBS=${JOBS:-${SLURM_CPUS_PER_TASK:-1}}
N=${SLURM_ARRAY_TASK_COUNT:-$((SLURM_ARRAY_TASK_MAX - SLURM_ARRAY_TASK_MIN + 1))}
wait_flag=()
[ "${WAIT:-1}" = 1 ] && wait_flag=(--wait)
# shellcheck disable=SC2086  # OPTIONS is a list of options
exec "$FRUGAL" study "$STUDY" --out "$DIR" --jobs "$JOBS" --no-progress \
  --shard "$SLURM_ARRAY_TASK_ID/$N" "${wait_flag[@]}" ${OPTIONS:-}
