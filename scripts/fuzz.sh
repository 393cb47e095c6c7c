#!/usr/bin/env bash
# The libFuzzer target of the .qp reader + solver (fuzz/fuzz_qp.cpp, what it checks in
# fuzz/qp_input_check.hpp), apart from the normal build:
#
#     scripts/fuzz.sh [SECONDS] [extra libFuzzer flags...]      (SECONDS 0: build and replay only)
#
# Builds the target with clang 14 (-fsanitize=fuzzer,address,undefined, ccache when present) into
# build-fuzz/ (FRUGAL_FUZZ_DIR), replays every input that ever failed (tests/qp/data/fuzz_findings
# and tests/qp/data/fuzz_regressions), then fuzzes for SECONDS (default 60) from a seed corpus of
# the project's test data (the Maros–Meszaros files up to 32 KB and those inputs). It ends with the
# number of inputs executed; a failing input is written to build-fuzz/artifacts/ and the script
# fails: keep it as a regression in tests/qp/data/fuzz_regressions/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/deps.sh"
seconds=${1:-60}
[ $# -gt 0 ] && shift
out=${FRUGAL_FUZZ_DIR:-$root/build-fuzz}
mkdir -p "$out/obj" "$out/corpus" "$out/seeds" "$out/artifacts"
cxx=(clang++-14)
command -v ccache >/dev/null && cxx=(ccache clang++-14)
flags=(-std=c++20 -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
       -I"$root/src" -I"$root/fuzz" -I/usr/include/eigen3)

# Build: the solver's sources with the fuzzer's coverage instrumentation, then the target.
# (Compiler output goes to build.log, shown only when the build fails.)
pids=()
for f in "$root"/src/qp/*.cpp; do
  "${cxx[@]}" "${flags[@]}" -fsanitize=fuzzer-no-link -c "$f" -o "$out/obj/$(basename "$f" .cpp).o" \
    > "$out/obj/$(basename "$f" .cpp).log" 2>&1 &
  pids+=($!)
done
failed=0
for p in "${pids[@]}"; do wait "$p" || failed=1; done
"${cxx[@]}" "${flags[@]}" -fsanitize=fuzzer "$root/fuzz/fuzz_qp.cpp" "$out"/obj/*.o -o "$out/fuzz_qp" \
  > "$out/obj/fuzz_qp.log" 2>&1 || failed=1
if [ $failed -ne 0 ]; then
  cat "$out"/obj/*.log | grep -E -A5 "error" | head -60
  echo "fuzz.sh: the fuzz target does not build (logs in $out/obj/)"
  exit 1
fi

# Every input that ever failed, once each (a crash or a sanitizer report fails the script).
mapfile -t regressions < <(find "$root/tests/qp/data/fuzz_findings" "$root/tests/qp/data/fuzz_regressions" \
                                -type f ! -name '*.md' | sort)
"$out/fuzz_qp" -rss_limit_mb=2048 -timeout=10 "${regressions[@]}" > "$out/regressions.log" 2>&1 ||
  { tail -40 "$out/regressions.log"; echo "fuzz.sh: a regression input fails (log: $out/regressions.log)"; exit 1; }
echo "fuzz.sh: ${#regressions[@]} regression inputs pass"
if [ "$seconds" = 0 ]; then exit 0; fi  # replay only

# Seeds: the test data's small files (libFuzzer truncates inputs to -max_len).
find "$root/tests/qp/data" -type f -name '*.qp' -size -32k -exec cp {} "$out/seeds/" \;
log="$out/fuzz.log"
set +e
"$out/fuzz_qp" -max_total_time="$seconds" -max_len=32768 -timeout=10 -rss_limit_mb=2048 \
  -dict="$root/fuzz/qp.dict" -artifact_prefix="$out/artifacts/" -print_final_stats=1 "$@" \
  "$out/corpus" "$out/seeds" > "$log" 2>&1
rc=$?
set -e
runs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || true)
if [ $rc -ne 0 ]; then
  grep -B2 -A30 -E "ERROR|fuzz_qp:|Test unit written" "$log" | head -60
  echo "fuzz.sh: the fuzzer found a failing input after ${runs:-?} runs (log: $log, input in $out/artifacts/)"
  exit 1
fi
echo "fuzz.sh: ${runs:-?} inputs executed in ${seconds} s, no failure (corpus: $(ls "$out/corpus" | wc -l) inputs)"
