#!/usr/bin/env bash
# Error messages that name what the user wrote: the flag (not the key it sets), a
# duplicate flag, a value with a fourth number, a leaf where a table is, a cache
# folder that is a file, and a failed ladder rung (its exit code and error text,
# not a wait status), and `run --print-config`. Every error case: exit code 2. Usage: cli_messages.sh GRUGSIM WORK_DIR
set -uo pipefail
grugsim=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
fails=0
# expect PHRASE NOT_PHRASE -- COMMAND...: exit 2, stderr has PHRASE and not NOT_PHRASE ("" = no check)
expect() {
  local phrase=$1 absent=$2; shift 3
  "$@" > "$work/stdout" 2> "$work/stderr"
  local rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL ($rc, want 2): $*"; cat "$work/stderr"; fails=$((fails+1)); return; fi
  if ! grep -qF -- "$phrase" "$work/stderr"; then
    echo "FAIL (message lacks '$phrase'): $*"; cat "$work/stderr"; fails=$((fails+1)); return; fi
  if [ -n "$absent" ] && grep -qF -- "$absent" "$work/stderr"; then
    echo "FAIL (message has '$absent'): $*"; cat "$work/stderr"; fails=$((fails+1)); return; fi
  echo "ok: $phrase"
}
run=("$grugsim" run -q --width 4 --height 4)
expect "--width: workload.width: must be in 1..16384 (got 0)" "--set" -- "$grugsim" run -q --cache-dir none --width 0
expect "--cores: core.count: must be in 1..1024 (got 0)" "--set" -- "$grugsim" run -q --cache-dir none --cores 0
expect "--width is given 2 times (4, 8); give it once" "At Most" -- "${run[@]}" --cache-dir none --width 8
expect "--out is given 2 times" "At Most" -- "${run[@]}" --cache-dir none --out "$work/a" --out "$work/b"
printf '[workload]\neye = "1,2,3,4"\nlook_at = "0,0,0"\n' > "$work/eye.toml"
expect "eye.toml:2: workload.eye: must be exactly 3 finite numbers \"x,y,z\" (got \"1,2,3,4\")" "" -- \
  "${run[@]}" --cache-dir none --config "$work/eye.toml"
printf '[workload]\neye = "0,0,5"\nlook_at = "1,2,3,4"\n' > "$work/look.toml"
expect "look.toml:3: workload.look_at: must be exactly 3 finite numbers" "" -- "${run[@]}" --cache-dir none --config "$work/look.toml"
printf 'run = 5\n' > "$work/leaf.toml"
expect "leaf.toml:1: unknown key 'run'" "" -- "${run[@]}" --cache-dir none --config "$work/leaf.toml" --mode functional
printf 'x' > "$work/plainfile"
expect "--cache-dir $work/plainfile: is a file, not a folder" "" -- "${run[@]}" --cache-dir "$work/plainfile"
expect "--cache-dir $work/plainfile/sub: cannot be created: $work/plainfile is a file" "" -- \
  "${run[@]}" --cache-dir "$work/plainfile/sub"
expect "\$GRUG_CACHE_DIR (the default cache folder) $work/plainfile: is a file" "" -- \
  env GRUG_CACHE_DIR="$work/plainfile" "${run[@]}"
expect "--cache-dir $work/plainfile: is a file" "" -- "$grugsim" cache list --cache-dir "$work/plainfile"
expect "ladder: rung 'functional' failed with exit code 2; its error:" "(512)" -- \
  "$grugsim" ladder -q --scene proc:nope --cache-dir none --out "$work/ladder"
grep -qF 'unknown kind "nope"' "$work/stderr" || { echo "FAIL: the ladder does not relay the rung's error"; cat "$work/stderr"; fails=$((fails+1)); }
# run --print-config: a bad value is refused as a run refuses it; a good config is
# printed resolved (flags and --set applied), runs nothing, writes no --out, and
# reads back to the same text.
expect "--set: dram.t_rcd: must be in 1..1000000 (got 0)" "" -- "$grugsim" run --print-config --set dram.t_rcd=0
if "$grugsim" run --print-config --cores 8 --set dram.queue_depth=7 --out "$work/pc-out" > "$work/pc.toml" 2> "$work/pc.err" \
   && grep -qx "count = 8" "$work/pc.toml" && grep -qx "queue_depth = 7" "$work/pc.toml" && [ ! -e "$work/pc-out" ] \
   && "$grugsim" run --print-config --config "$work/pc.toml" | cmp -s - "$work/pc.toml"; then
  echo "ok: run --print-config prints the resolved config and runs nothing"
else
  echo "FAIL: run --print-config"; cat "$work/pc.err"; fails=$((fails+1))
fi
[ $fails -eq 0 ] || { echo "cli_messages: $fails failures"; exit 1; }
echo "cli_messages: every message names what was written"
