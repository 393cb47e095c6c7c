#!/usr/bin/env bash
# Times two versions of the QP solver (src/qp) against each other in one process.
#
#     scripts/solver_ab.sh A_REV [B_REV] [CACHED_PASSES] [MEMORY_PASSES]
#
# A_REV and B_REV are git revisions; B_REV defaults to the working tree ("WORKTREE"). Each
# version's src/qp is compiled with the Release flags and with its namespace renamed, both are
# linked with bench/ab/main.cpp (from the working tree, as are the problems of
# bench/qp_family.hpp), and the program alternates between them on the same problems: the cold
# solve and the warm + frozen (R = 5) solve, on 100 cached problems and on all 1000 from memory,
# the cold solve under matrices frozen for R = 5 from memory, and warm + frozen R = 20 with 8 MiB
# of other memory written before each solve.
# On this project's noisy 2-core machine separate benchmark processes differ by up to 1.4×; this
# comparison stays within about ±1 % between runs. Takes about a minute (most of it compiling).
set -euo pipefail
if [ $# -lt 1 ] || [ "$1" = "-h" ] || [ "$1" = "--help" ]; then
  sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
rev_a=$1
rev_b=${2:-WORKTREE}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
flags=(-std=c++20 -O3 -DNDEBUG -march=native -I/usr/include/eigen3)

export_qp() {  # export_qp REV DIR: that revision's src/qp as DIR/qp
  mkdir -p "$2"
  if [ "$1" = WORKTREE ]; then
    cp -r "$root/src/qp" "$2/qp"
  else
    git -C "$root" rev-parse --verify --quiet "$1^{commit}" >/dev/null || { echo "solver_ab: unknown revision $1" >&2; exit 2; }
    git -C "$root" archive "$1" src/qp | tar -x -C "$2" --strip-components=1
  fi
}

pids=()
for v in A B; do
  rev=$rev_a; [ $v = B ] && rev=$rev_b
  export_qp "$rev" "$work/$v"
  for f in "$work/$v"/qp/*.cpp "$root/bench/ab/variant.cpp"; do
    g++ "${flags[@]}" -I"$work/$v" -I"$root/bench" -Dfrugal=frugal_$v -Dab_variant=ab_variant_$v \
        -c "$f" -o "$work/${v}_$(basename "$f" .cpp).o" &
    pids+=($!)
  done
done
for p in "${pids[@]}"; do wait "$p"; done
g++ "${flags[@]}" -I"$root/src" -I"$root/bench" "$root/bench/ab/main.cpp" "$work"/*.o -o "$work/ab_main"
"$work/ab_main" "$rev_a" "$rev_b" "${3:-30}" "${4:-6}"
