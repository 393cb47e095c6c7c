#!/usr/bin/env bash
# Installs the build tree into a temporary prefix and checks what a user of that prefix gets:
#   - the layers' libraries: libfrugal_<layer>.a and libfrugal_<layer>.so.0.1 with its SONAME, a
#     RUNPATH of $ORIGIN, and the shared layers below it as its own dependencies;
#   - examples/ built out of tree with find_package(frugal CONFIG) twice, against the static targets
#     (frugal::<layer>) and against the shared ones (frugal::<layer>_shared, -DFRUGAL_EXAMPLES_SHARED=ON);
#     each program run (each checks its own result); readelf and ldd say which libraries each uses;
#   - the solver example compiled once more with pkg-config against libfrugal_qp.so;
#   - the installed CLI and the installed Python module.
# Usage: examples.sh <source dir> <build dir>
set -euo pipefail
src=$1 build=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/frugal-install.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
lib=$prefix/lib
layers=(qp model sim control experiment)
fail() { echo "install test: $*" >&2; exit 1; }
needed() { readelf -d "$1" | sed -n -E 's/.*\(NEEDED\).*\[(.*)\]/\1/p'; }
cmake --install "$build" --prefix "$prefix" > "$work/install.log"

echo "== installed libraries"
# The shared layers each shared layer links directly (CMakeLists.txt), and all the layers below it: its
# DT_NEEDED holds the first and may hold more of the second (CMake passes a dependency's own public
# dependencies to the link too), never a layer above it or a static archive's copy.
declare -A direct=([qp]="" [model]="" [sim]="model" [control]="qp model" [experiment]="control sim")
declare -A below=([qp]="" [model]="" [sim]="model" [control]="qp model" [experiment]="qp model sim control")
for l in "${layers[@]}"; do
  so=$lib/libfrugal_$l.so.0.1
  test -f "$lib/libfrugal_$l.a" || fail "no $lib/libfrugal_$l.a"
  test -f "$so" || fail "no $so"
  test "$(readlink "$lib/libfrugal_$l.so")" = "libfrugal_$l.so.0.1" || fail "libfrugal_$l.so is not a link to libfrugal_$l.so.0.1"
  dyn=$(readelf -d "$so")
  grep -q "(SONAME).*\[libfrugal_$l.so.0.1\]" <<< "$dyn" || fail "$so: SONAME is not libfrugal_$l.so.0.1: $(grep SONAME <<< "$dyn")"
  grep -q '(RUNPATH).*\[\$ORIGIN\]' <<< "$dyn" || fail "$so: RUNPATH is not \$ORIGIN: $(grep -E 'RPATH|RUNPATH' <<< "$dyn")"
  deps=$(needed "$so" | grep '^libfrugal_' | sort | tr '\n' ' ' || true)
  for d in ${direct[$l]}; do
    grep -q "libfrugal_$d.so.0.1" <<< "$deps" || fail "$so does not link libfrugal_$d.so.0.1 (links [$deps])"
  done
  for d in $deps; do
    [[ " ${below[$l]} " == *" $(sed -E 's/libfrugal_(.*)\.so\.0\.1/\1/' <<< "$d") "* ]] ||
      fail "$so links $d, which is not a layer below $l"
  done
  # Every frugal layer it loads resolves inside the prefix (through $ORIGIN, no LD_LIBRARY_PATH).
  resolved=$(ldd "$so")
  if grep -q "not found" <<< "$resolved"; then fail "$so: $(grep 'not found' <<< "$resolved")"; fi
  for d in ${direct[$l]}; do
    grep -q "libfrugal_$d.so.0.1 => $lib/libfrugal_$d.so.0.1" <<< "$resolved" || fail "$so does not load $lib/libfrugal_$d.so.0.1: $resolved"
  done
  echo "libfrugal_$l: .a, .so.0.1 (SONAME, RUNPATH \$ORIGIN, links [${deps% }])"
done
# The solver alone: Eigen (header-only) and the C++ run time, no MuJoCo.
if needed "$lib/libfrugal_qp.so.0.1" | grep -q mujoco; then fail "libfrugal_qp.so links MuJoCo"; fi

launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# The installed models, not the source tree's: the examples and the CLI look there.
export FRUGAL_MODELS_DIR=$prefix/share/frugal/models
examples=(solve_qp keep_factorization controller_loop other_robot)
for mode in static shared; do
  b=$work/build-$mode
  shared=OFF; [ $mode = shared ] && shared=ON
  cmake -S "$src/examples" -B "$b" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
    -DFRUGAL_EXAMPLES_SHARED=$shared "${launcher[@]}" > "$work/configure-$mode.log" || { cat "$work/configure-$mode.log"; exit 1; }
  cmake --build "$b" -j 2 > "$work/build-$mode.log" 2>&1 || { cat "$work/build-$mode.log"; exit 1; }
  for e in "${examples[@]}"; do
    frugal_libs=$(needed "$b/$e" | grep '^libfrugal_' | tr '\n' ' ' || true)
    if [ $mode = static ]; then
      test -z "$frugal_libs" || fail "static $e loads [$frugal_libs]"
    else
      # The layers it links directly; ldd (the loader's view) shows where each is found.
      case $e in solve_qp | keep_factorization) want="libfrugal_qp.so.0.1" ;; *) want="libfrugal_control.so.0.1 libfrugal_sim.so.0.1" ;; esac
      for w in $want; do grep -q "$w" <<< "$frugal_libs" || fail "shared $e does not link $w (NEEDED: $frugal_libs)"; done
      resolved=$(ldd "$b/$e")
      if grep -q "not found" <<< "$resolved"; then fail "shared $e: $(grep 'not found' <<< "$resolved")"; fi
      frugal_loaded=$(grep -o "libfrugal_[a-z]*\.so\.0\.1 => [^ ]*" <<< "$resolved" | tr '\n' ';')
      grep -q "libfrugal_" <<< "$frugal_loaded" || fail "shared $e loads no libfrugal_*.so"
      if grep -o "=> [^ ]*libfrugal[^ ]*" <<< "$resolved" | grep -v -q "=> $lib/"; then
        fail "shared $e loads a libfrugal_*.so from outside $lib: $frugal_loaded"
      fi
    fi
    echo "== $e ($mode${frugal_libs:+: $frugal_libs})"
    "$b/$e"
  done
done

echo "== pkg-config frugal-qp"
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
# shellcheck disable=SC2046
c++ -o "$work/solve_qp_pc" "$src/examples/solve_qp.cpp" $(pkg-config --cflags --libs frugal-qp) -Wl,-rpath,"$prefix/lib"
# ldd's output captured first: grep -q in a pipe under pipefail fails when ldd gets SIGPIPE.
libs=$(ldd "$work/solve_qp_pc")
grep -q "$prefix/lib/libfrugal_qp.so" <<< "$libs" || { echo "not linked against libfrugal_qp.so"; echo "$libs"; exit 1; }
"$work/solve_qp_pc"
echo "== installed CLI (static layers)"
cli_libs=$(needed "$prefix/bin/frugal" | grep '^libfrugal_' || true)
test -z "$cli_libs" || fail "the installed CLI loads $cli_libs"
unset FRUGAL_MODELS_DIR  # found beside the program: <prefix>/bin/../share/frugal/models
"$prefix/bin/frugal" simulate --duration 0.2 --out "$work/run" > /dev/null
test -s "$work/run/summary.json"
echo "== installed Python module (static layers)"
module=$(ls "$prefix"/lib/python3/dist-packages/frugal*.so)
py_libs=$(needed "$module" | grep '^libfrugal_' || true)
test -z "$py_libs" || fail "the installed Python module loads $py_libs"
PYTHONPATH=$prefix/lib/python3/dist-packages /usr/bin/python3 -c "
import numpy as np, frugal
x = frugal.solve_qp(np.eye(2), np.array([-1.0, -1.0]), G=np.array([[1.0, 1.0]]), h=np.array([1.0]))
assert np.allclose(x, [0.5, 0.5], atol=1e-12), x
assert frugal.__file__.startswith('$prefix'), frugal.__file__
print('import frugal from', frugal.__file__, '->', x)"
