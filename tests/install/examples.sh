#!/usr/bin/env bash
# Installs the build tree into a temporary prefix, builds examples/ out of tree against it with
# find_package(frugal CONFIG), runs each example (each checks its own result), and compiles the
# solver example once more with pkg-config against libfrugal_qp.so.
# Usage: examples.sh <source dir> <build dir>
set -euo pipefail
src=$1 build=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/frugal-install.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$src/examples" -B "$work/build" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" \
  > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/build" -j 2 > "$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
# The installed models, not the source tree's: the examples and the CLI look there.
export FRUGAL_MODELS_DIR=$prefix/share/frugal/models
for e in solve_qp keep_factorization controller_loop other_robot; do
  echo "== $e"
  "$work/build/$e"
done
echo "== pkg-config frugal-qp"
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
# shellcheck disable=SC2046
c++ -o "$work/solve_qp_pc" "$src/examples/solve_qp.cpp" $(pkg-config --cflags --libs frugal-qp) -Wl,-rpath,"$prefix/lib"
# ldd's output captured first: grep -q in a pipe under pipefail fails when ldd gets SIGPIPE.
libs=$(ldd "$work/solve_qp_pc")
grep -q "$prefix/lib/libfrugal_qp.so" <<< "$libs" || { echo "not linked against libfrugal_qp.so"; echo "$libs"; exit 1; }
"$work/solve_qp_pc"
echo "== installed CLI"
unset FRUGAL_MODELS_DIR  # found beside the program: <prefix>/bin/../share/frugal/models
"$prefix/bin/frugal" simulate --duration 0.2 --out "$work/run" > /dev/null
test -s "$work/run/summary.json"
echo "== installed Python module"
PYTHONPATH=$prefix/lib/python3/dist-packages /usr/bin/python3 -c "
import numpy as np, frugal
x = frugal.solve_qp(np.eye(2), np.array([-1.0, -1.0]), G=np.array([[1.0, 1.0]]), h=np.array([1.0]))
assert np.allclose(x, [0.5, 0.5], atol=1e-12), x
assert frugal.__file__.startswith('$prefix'), frugal.__file__
print('import frugal from', frugal.__file__, '->', x)"
