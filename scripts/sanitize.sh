#!/usr/bin/env bash
# The whole test suite in an AddressSanitizer + UndefinedBehaviorSanitizer build (clang 14, -O1 -g,
# no -march=native), in its own build directory; the first report of either sanitizer is fatal.
#
#   scripts/sanitize.sh [BUILD_DIR]      (default build-asan; .ci/run calls it after make test)
#
# Builds the CLI and every test binary (not the benchmarks) and runs ctest there, except the
# tools.* tests (they check a benchmark script), install.* (it installs and builds the examples
# with the Release flags) and python.* (an instrumented extension cannot load into an
# uninstrumented interpreter): those check packaging, while src/ runs here through the test binaries.
#
# Mesa and LeakSanitizer: rendering (EGL surfaceless) loads Mesa's software driver swrast_dri.so,
# which allocates a few objects it keeps in its own globals (112 B per render) and eglTerminate
# unloads the driver without freeing them. LSan then reports them as leaked from "<unknown module>"
# (the driver is gone, so no suppression can name it). The tests that render (Render.*, and StudyAll.*
# whose `frugal study all` renders the report's pictures) therefore run
# in a second pass with the driver preloaded, so that it stays mapped and its globals still hold
# that memory; nothing else is hidden. scripts/lsan.supp names the only modules whose leaks may be
# suppressed (Mesa's), and LSan prints every suppression it uses. cli.kid renders too (`frugal render`).
# Environment: JOBS (default nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build-asan}
JOBS=${JOBS:-$(nproc)}
./scripts/deps.sh

if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  mkdir -p "$BUILD"
  cmake -S . -B "$BUILD" -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DFRUGAL_NATIVE=OFF -DFRUGAL_SANITIZE=address,undefined \
        "${launcher[@]}" > "$BUILD/configure.log" 2>&1 || { cat "$BUILD/configure.log"; exit 1; }
fi

targets=$(cmake --build "$BUILD" --target help | sed -n -E 's/^\.\.\. (frugal|test_[a-z_]+)$/\1/p')
[ -n "$targets" ] || { echo "sanitize: no test targets found in $BUILD"; exit 1; }
# shellcheck disable=SC2086
cmake --build "$BUILD" -j "$JOBS" --target $targets > "$BUILD/build.log" 2>&1 ||
  { grep -E -B2 -A12 "error|Error" "$BUILD/build.log" | head -150; echo "sanitize: build failed, full log in $BUILD/build.log"; exit 1; }

supp="$PWD/scripts/lsan.supp"
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=1:strict_init_order=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$supp:print_suppressions=1"
driver=$(ls /usr/lib/*/dri/swrast_dri.so 2>/dev/null | head -1 || true)
[ -n "$driver" ] || { echo "sanitize: Mesa's swrast_dri.so not found (scripts/deps.sh installs libgl1-mesa-dri)"; exit 1; }
echo "sanitize: ASan + UBSan suite in $BUILD ($(echo $targets | wc -w) targets)"
cd "$BUILD"
ctest --output-on-failure -j "$JOBS" -E '^(tools|install|python|Render|StudyAll|cli)\.'
echo "sanitize: the rendering tests, with $driver kept loaded"
LD_PRELOAD="$driver" ctest --output-on-failure -j "$JOBS" -R '^(Render|StudyAll|cli)\.'
