#!/usr/bin/env bash
# Determinism across -j: the same timed sweep (lt and at points, both schemes) run
# with -j 1 and with -j 3 gives a byte-identical results.csv and byte-identical
# stats.json in every point folder.
# Usage: sweep_determinism.sh GRUGSIM SOURCE_DIR WORK_DIR
set -euo pipefail
grugsim=$(realpath "$1")
src=$(realpath "$2")
work=$3
rm -rf "$work" && mkdir -p "$work"
cat > "$work/spec.toml" <<TOML
base = "$src/configs/baseline.toml"
[[axis]]
key = "run.mode"
values = ["lt", "at"]
[[axis]]
key = "core.count"
values = [1, 3]
[[axis]]
key = "dram.scheduler"
values = ["frfcfs", "fcfs"]
[set]
"workload.scene" = "proc:room:3000:1"
"workload.width" = 24
"workload.height" = 24
TOML
"$grugsim" sweep "$work/spec.toml" --out "$work/j1" -j 1 > "$work/j1.log" 2>&1
"$grugsim" sweep "$work/spec.toml" --out "$work/j3" -j 3 > "$work/j3.log" 2>&1
cmp "$work/j1/results.csv" "$work/j3/results.csv" || { echo "FAIL: results.csv differs between -j 1 and -j 3"; exit 1; }
n=0
for d in "$work"/j1/points/*/; do
  id=$(basename "$d")
  cmp "$d/stats.json" "$work/j3/points/$id/stats.json" || { echo "FAIL: point $id stats.json differs"; exit 1; }
  n=$((n + 1))
done
[ "$n" -eq 8 ] || { echo "FAIL: expected 8 points, found $n"; exit 1; }
rows=$(($(wc -l < "$work/j1/results.csv") - 1))
[ "$rows" -eq 8 ] || { echo "FAIL: expected 8 rows in results.csv, found $rows"; exit 1; }
grep -q ",ok," "$work/j1/results.csv" || { echo "FAIL: no point succeeded"; exit 1; }
if grep -v "^id," "$work/j1/results.csv" | grep -vq ",ok,"; then echo "FAIL: a point failed"; cat "$work/j1/results.csv"; exit 1; fi
echo "8 timed points: results.csv and every stats.json identical at -j 1 and -j 3"
# Every column of every row is filled: a column whose stats.json path is misspelt or
# has moved would leave its cells empty (lt and at points of both schemes report
# every column, timed ones included). The kd-tree has no GrUG unit, so its table
# memory and DDA-overlap cells are the only ones that may be empty.
python3 - "$work/j1/results.csv" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
head, body = rows[0], rows[1:]
grug_only = {"kd.overlap_hidden_fraction", "kd.table_memory_wait_mean_ns"}
empty = sorted({head[i] for r in body for i, v in enumerate(r) if v == ""} - grug_only)
if empty:
    print("FAIL: results.csv has empty cells in columns: " + ", ".join(empty))
    sys.exit(1)
print(f"results.csv: {len(head)} columns, none empty in {len(body)} rows")
PY
