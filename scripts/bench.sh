#!/usr/bin/env bash
# `make bench`: every measurement of the project, none of which `make test` runs.
#
#     scripts/bench.sh [BUILD_DIR]        (default build; BENCH_QUICK=1: one short pass of each, to
#                                          check that the tools still run, nothing read from it)
#
#  1. every BUILD_DIR/bench_* (Google Benchmark; 5 repetitions, medians and spread);
#  2. scripts/solver_ab.sh HEAD WORKTREE: the working tree's solver against the last commit's, in one
#     process (skipped outside a git checkout);
#  3. scripts/bench_survey.py: bench_qp's cold and warm + frozen (R = 5) benchmarks run again and again
#     (SURVEY_RUNS, default 5, SURVEY_PAUSE seconds apart, default 5);
#  4. scripts/bench_python.py: the Python bindings' overhead on the recorded controller QPs (the Python
#     call's wall time against the solver's own C++ time of the same call).
# Figures worth keeping go to docs/benchmarks.md with the command, the date and the machine.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
quick=${BENCH_QUICK:-0}
reps=5; ab=(); runs=${SURVEY_RUNS:-5}; pause=${SURVEY_PAUSE:-5}; py_repeat=20
if [ "$quick" = 1 ]; then reps=1; ab=(2 2); runs=1; pause=0; py_repeat=1; fi

for b in "$build"/bench_*; do
  [ -x "$b" ] || continue
  echo "== $(basename "$b")"
  if [ "$quick" = 1 ]; then
    "$b" --benchmark_min_time=0.01 --benchmark_repetitions=1
  else
    "$b" --benchmark_repetitions=$reps --benchmark_report_aggregates_only=true
  fi
done
if git -C "$root" rev-parse --git-dir > /dev/null 2>&1; then
  echo "== solver A/B: HEAD against the working tree"
  "$root/scripts/solver_ab.sh" HEAD WORKTREE "${ab[@]}"
fi
echo "== bench_qp survey"
/usr/bin/python3 "$root/scripts/bench_survey.py" "$build/bench_qp" --runs "$runs" --pause "$pause"
echo "== Python bindings overhead"
PYTHONPATH="$build/python" /usr/bin/python3 "$root/scripts/bench_python.py" --repeat "$py_repeat"
