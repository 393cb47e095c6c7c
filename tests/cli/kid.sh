#!/usr/bin/env bash
# Every kind of CLI command on the second robot (the kid: a URDF, unedited, plus its robot.json), with
# its quickest options, end to end (issue 18; the long versions and their results: docs/kid.md):
#   simulate (square, recording its QPs; walk, one step), render, qp pack / solve / replay on the
#   recorded QPs, study ratio --quick.
# Checks that each ran on the kid (its QP size n = 60, m = 80, its hand's start), stayed up, solved
# every QP, and wrote what it says.          usage: kid.sh SOURCE_DIR FRUGAL_BINARY
set -euo pipefail
src=$1
frugal=$2
kid=$src/models/kid/robot.json
tmp=$(mktemp -d "${TMPDIR:-/tmp}/frugal-kid-XXXXXX")
trap 'rm -rf "$tmp"' EXIT
py=/usr/bin/python3
fail() { echo "kid CLI test: $*" >&2; exit 1; }

echo "== simulate (square, 0.5 s, QPs recorded)"
"$frugal" simulate --robot "$kid" --duration 0.5 --record-qp "$tmp/qp" --out "$tmp/square" > "$tmp/square.log"
$py - "$tmp/square" <<'EOF'
import csv, json, sys
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
assert s["config"]["robot"].endswith("kid/robot.json"), s["config"]["robot"]
assert not s["fell"] and s["qp_failures"] == 0 and s["control_periods"] == 100, s
assert s["errors"]["hand_position_m"]["max"] < 1e-3, s["errors"]
row = next(csv.DictReader(open(d + "/trajectory.csv")))
# The kid's left hand starts at (0.272, 0.162, 0.883) m (models/kid/README.md), the humanoid's elsewhere.
hand = [float(row[k]) for k in ("hand_x_m", "hand_y_m", "hand_z_m")]
assert all(abs(a - b) < 2e-3 for a, b in zip(hand, (0.272, 0.162, 0.883))), hand
EOF

echo "== simulate (walk, 1 step)"
"$frugal" simulate --robot "$kid" --scenario walk --steps 1 --out "$tmp/walk" > "$tmp/walk.log"
$py - "$tmp/walk/summary.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["scenario"] == "walk" and s["config"]["robot"].endswith("kid/robot.json"), s["config"]
assert not s["fell"] and s["qp_failures"] == 0, s
assert s["walk"]["steps_completed"] == 1 and s["walk"]["stopped_on_both_feet"], s["walk"]
EOF

echo "== render"
"$frugal" render --robot "$kid" --out "$tmp/kid.png" --width 64 --height 48 > "$tmp/render.log"
[ "$(head -c 8 "$tmp/kid.png" | od -An -tx1 | tr -d ' ')" = 89504e470d0a1a0a ] || fail "render wrote no PNG"
[ "$(od -An -tu1 -j16 -N8 "$tmp/kid.png" | tr -s ' ')" = " 0 0 0 64 0 0 0 48" ] || fail "the PNG is not 64 x 48"

echo "== qp pack, solve, replay (the kid's recorded QPs)"
"$frugal" qp pack "$tmp/qp" "$tmp/kid.qps" > "$tmp/pack.log"
grep -q "100 problems (n = 60, m = 80)" "$tmp/pack.log" || fail "qp pack: $(cat "$tmp/pack.log")"
"$frugal" qp solve "$tmp/qp/000050.qp" --json > "$tmp/solve.json"
$py -c "
import json, sys
r = json.load(open('$tmp/solve.json'))
assert r['status'] == 'optimal', r
assert max(r['kkt'].values()) < 1e-8, r['kkt']" || fail "qp solve: $(cat "$tmp/solve.json")"
"$frugal" qp replay "$tmp/qp" --update-ratio 5 --warm-start > "$tmp/replay.log"
grep -q "replayed 100 problems" "$tmp/replay.log" && grep -q "statuses    optimal 100$" "$tmp/replay.log" ||
  fail "qp replay: $(cat "$tmp/replay.log")"

echo "== study ratio --quick"
"$frugal" study ratio --robot "$kid" --quick --duration 1 --jobs 2 --no-progress --out "$tmp/study" > "$tmp/study.log"
$py - "$tmp/study/ratio/summary.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["schema"].startswith("frugal-study-ratio/"), s["schema"]
assert s["at_r1"]["fell"] is False and s["at_r1"]["qp_failures"] == 0, s["at_r1"]
assert s["highest_r_within"] >= 1, s["highest_r_within"]
EOF
echo "kid CLI test: every command ran on the kid"
