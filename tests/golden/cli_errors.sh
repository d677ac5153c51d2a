#!/usr/bin/env bash
# Every bad input gets a clear message naming the file, key or value, exit code 2,
# and no half-written results. Usage: cli_errors.sh GRUGSIM WORK_DIR
set -uo pipefail
grugsim=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
fails=0
# expect PHRASE -- ARGS...: exit code 2, stderr contains PHRASE, no stats.json in $work/out
expect() {
  local phrase=$1; shift; shift
  rm -rf "$work/out"
  "$grugsim" run --cache-dir none -q --out "$work/out" "$@" > "$work/stdout" 2> "$work/stderr"
  local rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL ($rc, want 2): $*"; cat "$work/stderr"; fails=$((fails+1)); return; fi
  if ! grep -qF -- "$phrase" "$work/stderr"; then
    echo "FAIL (message lacks '$phrase'): $*"; cat "$work/stderr"; fails=$((fails+1)); return; fi
  if [ -e "$work/out/stats.json" ]; then echo "FAIL (stats.json written): $*"; fails=$((fails+1)); return; fi
  echo "ok: $phrase"
}
printf 'not a gltf' > "$work/garbage.glb"
printf '{"asset": {"version": "2.0"}, "buffers": [{"uri": "../outside.bin", "byteLength": 4}]}' > "$work/outside.gltf"
printf 'abcd' > "$work/../outside.bin"
printf '[core]\ncont = 4\n' > "$work/typo.toml"
printf '[core]\ncount = "four"\n' > "$work/type.toml"
printf 'ox,oy,oz\n' > "$work/badrays.csv"
# A glTF whose only vertex is NaN.
/usr/bin/python3 - "$work" <<'PY'
import base64, json, struct, sys
w = sys.argv[1]
pos = struct.pack("<9f", float("nan"), 0, 0, 1, 0, 0, 0, 1, 0)
doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
       "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
       "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
       "bufferViews": [{"buffer": 0, "byteLength": len(pos)}],
       "buffers": [{"byteLength": len(pos), "uri": "data:application/octet-stream;base64," + base64.b64encode(pos).decode()}]}
open(f"{w}/nan.gltf", "w").write(json.dumps(doc))
PY
expect "--jobs: Value 0 not in range 1 to 1024" -- --mode lt -j 0
expect "missing.glb" -- --scene "$work/missing.glb"
expect "garbage.glb" -- --scene "$work/garbage.glb"
expect "outside the scene folder" -- --scene "$work/outside.gltf"
expect "not finite" -- --scene "$work/nan.gltf"
expect "unknown key 'core.cont'" -- --config "$work/typo.toml"
expect "core.count" -- --config "$work/type.toml"
expect "core.count: must be in 1..1024 (got 0)" -- --cores 0
expect "build.grug.grid_cells" -- --grid 100
expect "run.mode" -- --mode fast
expect "max_table_mib" -- --grid 1024 --scheme grug
expect "unknown key 'core.clok_mhz'" -- --set core.clok_mhz=5
expect "badrays.csv:1" -- --rays "$work/badrays.csv"
expect "proc:nope" -- --scene proc:nope
expect "missing.toml" -- --config "$work/missing.toml"
expect "grug_unit.dda: must be one of cell, group (got \"groups\")" -- --set grug_unit.dda=groups
expect "build.grug.grid_fit: must be one of pow2, bounds (got \"tight\")" -- --set build.grug.grid_fit=tight
expect "build.grug.table: must be one of direct, brick, brick_kd (got \"bricks\")" -- --set build.grug.table=bricks
expect "build.grug.table_brick: must be a power of two in 2..64 (got 3)" -- --set build.grug.table_brick=3
expect "dram.backlog: must be one of per_channel, shared" -- --set dram.backlog=fifo
expect "--set: interconnect.arbitration: run.mode = \"lt\" cannot model it: LT books the request calendar in call order and has no arbiter; use run.mode = \"at\" (got \"fixed_priority\")" -- --mode lt --set interconnect.arbitration=fixed_priority
printf '[run]\nmode = "lt"\n[interconnect]\narbitration = "fixed_priority"\n' > "$work/fixed_lt.toml"
expect "fixed_lt.toml:4: interconnect.arbitration: run.mode = \"lt\" cannot model it" -- --config "$work/fixed_lt.toml"
# The ladder runs LT rungs: a fixed_priority config fails before any rung runs (no output folder).
rm -rf "$work/ladder"
"$grugsim" ladder -q --cache-dir none --out "$work/ladder" --set interconnect.arbitration=fixed_priority \
  > "$work/stdout" 2> "$work/stderr"
rc=$?
if [ $rc -ne 2 ] || ! grep -qF "ladder: rung 'lt q=1ns' (nothing run): --set: interconnect.arbitration: run.mode = \"lt\" cannot model it" "$work/stderr" || [ -e "$work/ladder" ]; then
  echo "FAIL ($rc): ladder with fixed_priority arbitration"; cat "$work/stderr"; fails=$((fails+1))
else
  echo "ok: ladder refuses fixed_priority before its LT rungs"
fi
# sweep usage errors: exit 2, a message naming the value, nothing run.
expect_sweep() {
  local phrase=$1; shift; shift
  rm -rf "$work/sweep"
  "$@" > "$work/stdout" 2> "$work/stderr"
  local rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL ($rc, want 2): sweep $*"; cat "$work/stderr"; fails=$((fails+1)); return; fi
  if ! grep -qF -- "$phrase" "$work/stderr"; then
    echo "FAIL (message lacks '$phrase'): sweep $*"; cat "$work/stderr"; fails=$((fails+1)); return; fi
  if [ -e "$work/sweep/points" ]; then echo "FAIL (points/ created): sweep $*"; fails=$((fails+1)); return; fi
  echo "ok: $phrase"
}
src=$(cd "$(dirname "$0")/../.." && pwd)
printf 'base = "%s/configs/baseline.toml"\n[[axis]]\nkey = "core.count"\nvalues = [1, 2]\n' "$src" > "$work/sweep.toml"
expect_sweep "unknown --backend 'slurmx'" -- "$grugsim" sweep "$work/sweep.toml" --out "$work/sweep" --backend slurmx
expect_sweep "\`sbatch\`, which is not on PATH" -- env PATH=/nonexistent "$grugsim" sweep "$work/sweep.toml" \
  --out "$work/sweep" --backend slurm
expect_sweep "--sbatch-arg --clusters=other: --clusters is set by the slurm backend" -- "$grugsim" sweep \
  "$work/sweep.toml" --out "$work/sweep" --backend slurm --sbatch-arg=--clusters=other
expect_sweep "need --backend slurm" -- "$grugsim" sweep "$work/sweep.toml" --out "$work/sweep" --slurm-time 1:00
expect_sweep "need --backend slurm" -- "$grugsim" sweep "$work/sweep.toml" --out "$work/sweep" --slurm-max-array 5
expect_sweep "--slurm-max-array: Value 0 not in range" -- "$grugsim" sweep "$work/sweep.toml" --out "$work/sweep" \
  --backend slurm --slurm-max-array 0
# A second runner on a folder another runner holds: exit 2, nothing of the first touched.
rm -rf "$work/locked" && mkdir -p "$work/locked/points/keepme.tmp.1"
exec 9> "$work/locked/.lock"
flock -n 9 || { echo "FAIL: cannot take the test's own lock"; exit 1; }
"$grugsim" sweep "$work/sweep.toml" --out "$work/locked" 9>&- > "$work/stdout" 2> "$work/stderr"
rc=$?
exec 9>&-
if [ $rc -ne 2 ] || ! grep -qF "is in use by another" "$work/stderr" || [ ! -d "$work/locked/points/keepme.tmp.1" ]; then
  echo "FAIL ($rc): a second sweep runner on a locked folder"; cat "$work/stderr"; fails=$((fails+1))
else
  echo "ok: is in use by another"
fi
[ $fails -eq 0 ] || { echo "cli_errors: $fails failures"; exit 1; }
echo "cli_errors: all bad inputs rejected with exit code 2"
