#!/usr/bin/env bash
# What `grugsim sweep` tells a batch log (stderr a file, not a terminal): its ETA line,
# why a point failed (exit code and the last line of its error), that constraints
# removing every point are an error (exit 2, each constraint named), and float ranges
# in the decimals meant (0.3, not 0.30000000000000004), and that a point's stats.json
# lacking a figure is an error naming both.
# Usage: sweep_messages.sh GRUGSIM SOURCE_DIR WORK_DIR
set -uo pipefail
grugsim=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fails=0
fail() { echo "FAIL: $1"; [ -f "${2:-}" ] && cat "$2"; fails=$((fails+1)); }

cat > "$work/fail.toml" <<TOML
base = "$src/configs/baseline.toml"
[[axis]]
key = "workload.scene"
values = ["proc:room:2000:1", "proc:nope"]
[set]
"workload.width" = 8
"workload.height" = 8
TOML
"$grugsim" sweep "$work/fail.toml" --out "$work/f" -j 1 > "$work/f.out" 2> "$work/f.err"
rc=$?
[ $rc -eq 1 ] || fail "a sweep with a failed point exits $rc, not 1" "$work/f.err"
grep -qE '^sweep: [0-9]+ done, [0-9]+ failed, 2 total, ETA [0-9hms?]+$' "$work/f.err" \
  && echo "ok: the ETA line reaches a log" || fail "no ETA line in the log" "$work/f.err"
grep -qE '^sweep: point [0-9a-f]+ failed \(exit 2: grugsim: error: scene spec "proc:nope": unknown kind "nope"' "$work/f.err" \
  && echo "ok: the console says why the point failed" || fail "no reason for the failed point" "$work/f.err"

cat > "$work/none.toml" <<TOML
base = "$src/configs/baseline.toml"
[[axis]]
key = "core.count"
values = [1, 2]
[constraints]
require = ["core.count > 8"]
TOML
"$grugsim" sweep "$work/none.toml" --out "$work/n" > "$work/n.out" 2> "$work/n.err"
rc=$?
if [ $rc -eq 2 ] && grep -qF "constraints.require removes every one of the 2 points" "$work/n.err" \
   && grep -qF "none.toml:6: 'core.count > 8' removes 2 of 2" "$work/n.err" && [ ! -e "$work/n/results.csv" ]; then
  echo "ok: constraints removing every point are an error"
else
  fail "constraints removing every point: exit $rc" "$work/n.err"
fi

cat > "$work/float.toml" <<TOML
base = "$src/configs/baseline.toml"
[[axis]]
key = "lt.quantum_ns"
range = {from = 0.1, to = 0.5, step = 0.1}
TOML
"$grugsim" sweep "$work/float.toml" --dry-run > "$work/d.out" 2> "$work/d.err" || fail "dry run" "$work/d.err"
if grep -q "lt.quantum_ns=0.3$" "$work/d.out" && ! grep -q "0000000" "$work/d.out"; then
  echo "ok: float ranges in the decimals meant"
else
  fail "float range values" "$work/d.out"
fi
# A finished point whose stats.json lacks a figure (edited, or written by another
# version): the aggregation names the file and the figure, exits 2 and leaves the
# results.csv it had.
cat > "$work/lack.toml" <<TOML
base = "$src/configs/baseline.toml"
[[axis]]
key = "core.count"
values = [1, 2]
[set]
"workload.scene" = "proc:room:2000:1"
"workload.width" = 8
"workload.height" = 8
"run.scheme" = "kd"
TOML
if "$grugsim" sweep "$work/lack.toml" --out "$work/l" -j 1 > "$work/l1.out" 2> "$work/l1.err"; then
  cp "$work/l/results.csv" "$work/l.csv.before"
  point=$(ls "$work/l/points" | head -1)
  python3 - "$work/l/points/$point/stats.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
del j["schemes"]["kd"]["reads"]
json.dump(j, open(sys.argv[1], "w"))
PY
  "$grugsim" sweep "$work/lack.toml" --out "$work/l" -j 1 > "$work/l2.out" 2> "$work/l2.err"
  rc=$?
  if [ $rc -eq 2 ] && grep -qF "points/$point/stats.json: schemes.kd.reads: missing" "$work/l2.err" \
     && cmp -s "$work/l/results.csv" "$work/l.csv.before"; then
    echo "ok: a stats.json lacking a figure is named, with the figure, and results.csv is kept"
  else
    fail "a stats.json lacking a figure: exit $rc" "$work/l2.err"
  fi
else
  fail "the two-point sweep" "$work/l1.err"
fi
[ $fails -eq 0 ] || { echo "sweep_messages: $fails failures"; exit 1; }
echo "sweep_messages: ok"
