#!/usr/bin/env bash
# A study sharded over GNU parallel gives the unsharded study's summary (docs/studies_at_scale.md):
# the quick ratio study (three 1 s closed-loop runs) unsharded, then as 3 shares over GNU parallel into
# one DIR and composed, then through the Slurm scripts run as plain bash (one process per array task).
# Checks: the composed summary equals the unsharded one except the timing fields; every stored run was
# run by the share that owns it (FNV-1a of its key mod N, computed here again); the compose step runs
# nothing.   usage: shard_parallel.sh SOURCE_DIR FRUGAL_BINARY
set -euo pipefail
src=$1
frugal=$2
tmp=$(mktemp -d "${TMPDIR:-/tmp}/frugal-shard-XXXXXX")
trap 'rm -rf "$tmp"' EXIT
opts=(--quick --duration 1 --jobs 1 --no-progress)
py=/usr/bin/python3

"$frugal" study ratio --out "$tmp/plain" "${opts[@]}" > "$tmp/plain.log"

# 3 shares at once, each waiting for the others' runs, then the compose step.
parallel -j3 --halt now,fail=1 "$frugal" study ratio --out "$tmp/gnu" "${opts[@]}" --shard {}/3 --wait --poll 0.2 \
  ::: 1 2 3 > "$tmp/gnu.log"
grep -q "shard 1/3: every run of the ratio study is stored" "$tmp/gnu.log"
# Without --wait a share stops once its own runs are stored: 75 while others' are missing, 0 when complete.
set +e
"$frugal" study ratio --out "$tmp/gnu" "${opts[@]}" --shard 2/3 > /dev/null; rc=$?
set -e
[ "$rc" -eq 0 ] || { echo "a share of a complete study exited with $rc"; exit 1; }
ls -l --time-style=+%s.%N "$tmp/gnu/ratio/runs" > "$tmp/before"
"$frugal" study ratio --out "$tmp/gnu" "${opts[@]}" > "$tmp/compose.log"
ls -l --time-style=+%s.%N "$tmp/gnu/ratio/runs" > "$tmp/after"
cmp -s "$tmp/before" "$tmp/after" || { echo "the compose step changed the store:"; diff "$tmp/before" "$tmp/after"; exit 1; }

# The Slurm scripts, as the array's tasks would run them (all at once: --wait), then the compose job.
export DIR=$tmp/slurm FRUGAL=$frugal STUDY=ratio JOBS=1 OPTIONS="--quick --duration 1"
parallel -j3 --halt now,fail=1 SLURM_ARRAY_TASK_ID={} SLURM_ARRAY_TASK_COUNT=3 bash "$src/docs/slurm/study_share.sh" \
  ::: 1 2 3 > "$tmp/slurm.log"
bash "$src/docs/slurm/study_compose.sh" > "$tmp/slurm_compose.log"

"$py" - "$tmp" <<'PY'
import json, os, sys
tmp = sys.argv[1]
# Measured wall time (of each run, and the QP effort ratio made of two of them) differs between runs.
TIMING = {"qp_solve_ms_per_s", "controller_ms_per_s", "effort_reduction_at_r"}

def fnv1a64(text):
    h = 1469598103934665603
    for c in text.encode():
        h = ((h ^ c) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h

def diff(a, b, path=""):
    out = []
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in TIMING:
                continue
            if k not in a or k not in b:
                out.append(f"{path}/{k}: only in {'unsharded' if k in a else 'sharded'}")
            else:
                out += diff(a[k], b[k], f"{path}/{k}")
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} against {len(b)} elements")
        for i, (x, y) in enumerate(zip(a, b)):
            out += diff(x, y, f"{path}[{i}]")
    elif a != b:
        out.append(f"{path}: {a!r} unsharded, {b!r} sharded")
    return out

plain = json.load(open(f"{tmp}/plain/ratio/summary.json"))
failures = []
for name in ("gnu", "slurm"):
    composed = json.load(open(f"{tmp}/{name}/ratio/summary.json"))
    failures += [f"{name}: {d}" for d in diff(plain, composed)]
    runs_dir = f"{tmp}/{name}/ratio/runs"
    keys = sorted(f[:-5] for f in os.listdir(runs_dir) if f.endswith(".json") and not f.startswith("."))
    plain_keys = sorted(f[:-5] for f in os.listdir(f"{tmp}/plain/ratio/runs") if f.endswith(".json") and not f.startswith("."))
    if keys != plain_keys:
        failures.append(f"{name}: stored runs {keys} against unsharded {plain_keys}")
    for k in keys:
        shard = json.load(open(f"{runs_dir}/{k}.json")).get("shard")
        owner = f"{fnv1a64(k) % 3 + 1}/3"
        if shard != owner:
            failures.append(f"{name}: run {k} stored by share {shard}, owned by {owner}")
if failures:
    print("sharded study differs from the unsharded one:\n  " + "\n  ".join(failures))
    sys.exit(1)
print(f"sharded = unsharded (timing fields {sorted(TIMING)} aside); every run by its owner")
PY
