#!/usr/bin/env bash
# Output paths are checked before any work: one that cannot be written, or that is
# an input (rays, config, include, scene) or another output, is refused with exit 2
# naming it, and nothing is built or overwritten. A reused --out folder keeps no
# stale result of an earlier run. Usage: output_paths.sh GRUGSIM WORK_DIR
set -uo pipefail
grugsim=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails+1)); }
# expect PHRASE -- ARGS...: exit 2, PHRASE on stderr, and no work done: the image
# cache folder stays empty (a check after simulating would have built the image).
expect() {
  local phrase=$1; shift; shift
  rm -rf "$work/cache" && mkdir -p "$work/cache"
  "$grugsim" run -q --cache-dir "$work/cache" --width 4 --height 4 "$@" > "$work/stdout" 2> "$work/stderr"
  local rc=$?
  if [ $rc -ne 2 ]; then fail "($rc, want 2): $*"; cat "$work/stderr"; return; fi
  if ! grep -qF -- "$phrase" "$work/stderr"; then fail "(message lacks '$phrase'): $*"; cat "$work/stderr"; return; fi
  if [ -n "$(ls -A "$work/cache")" ]; then fail "(work was done before the check): $*"; return; fi
  echo "ok: $phrase"
}
printf 'ox,oy,oz,dx,dy,dz,tmin,tmax\n0,1,-3,0,0,1,0,inf\n0.5,1,-3,0,0,1,0,inf\n' > "$work/rays.csv"
printf '[run]\nmode = "lt"\n' > "$work/inc.toml"
printf 'include = "inc.toml"\n[core]\ncount = 2\n' > "$work/exp.toml"
sums() { md5sum "$work/rays.csv" "$work/inc.toml" "$work/exp.toml"; }
before=$(sums)

# Cannot be written (as root too: /proc takes no new files).
expect "--out /proc: cannot be written" -- --out /proc
expect "--out $work/rays.csv/o: cannot be created" -- --out "$work/rays.csv/o"
expect "--hits /proc/hits.csv: cannot be written" -- --hits /proc/hits.csv
expect "--hits $work: is a folder" -- --hits "$work"
expect "trace.vcd $work/nodir/q.vcd: cannot be written: folder $work/nodir does not exist" -- \
  --mode lt --set trace.vcd="$work/nodir/q.vcd"
expect "trace.chrome /proc/t.json: cannot be written" -- --mode lt --set trace.chrome=/proc/t.json
# Outputs that are inputs, compared by canonical path.
expect "--hits $work/rays.csv is the --rays $work/rays.csv" -- --rays "$work/rays.csv" --hits "$work/rays.csv"
expect "is the --rays" -- --rays "$work/rays.csv" --hits "$work/../$(basename "$work")/rays.csv"
expect "trace.vcd $work/exp.toml is the config file" -- --config "$work/exp.toml" --set trace.vcd="$work/exp.toml"
expect "trace.chrome $work/inc.toml is the config file" -- --config "$work/exp.toml" --set trace.chrome="$work/inc.toml"
ln -f "$work/rays.csv" "$work/rays-link.csv"
expect "is the --rays" -- --rays "$work/rays-link.csv" --hits "$work/rays.csv"
cp "$work/rays.csv" "$work/stats.json"
expect "--out file $work/stats.json is the --rays" -- --rays "$work/stats.json" --out "$work"
expect "is also the --out file" -- --out "$work/o" --hits "$work/o/stats.json"
# A --hits file inside a new --out folder is fine: that folder is created first.
"$grugsim" run -q --cache-dir none --width 4 --height 4 --scheme kd --out "$work/new/o" --hits "$work/new/o/hits.csv" \
  2> "$work/stderr" && [ -s "$work/new/o/hits.csv" ] || { fail "--hits in a new --out folder"; cat "$work/stderr"; }
[ "$before" = "$(sums)" ] || fail "an input file changed"
[ -e "$work/nodir" ] && fail "trace folder created"

# Stale results: a timed run, then a functional run, then a rays-file run in one --out.
out="$work/reuse"
mkdir -p "$out" && echo keep > "$out/notes.txt" && echo keep > "$out/cycles.png.bak"
"$grugsim" run -q --cache-dir none --width 4 --height 4 --scheme kd --mode lt --out "$out" 2> "$work/stderr" \
  || { fail "timed run"; cat "$work/stderr"; }
[ -e "$out/cycles.png" ] || fail "timed run wrote no cycles.png"
"$grugsim" run -q --cache-dir none --width 4 --height 4 --scheme kd --out "$out" 2> "$work/stderr" \
  || { fail "functional run"; cat "$work/stderr"; }
[ -e "$out/cycles.png" ] && fail "functional run kept the timed run's cycles.png"
[ -e "$out/reads.png" ] && [ -e "$out/frame.exr" ] || fail "functional run lacks reads.png/frame.exr"
/usr/bin/python3 -c "import sys; sys.exit(b'cycles_kd' in open('$out/frame.exr','rb').read())" \
  || fail "frame.exr still has a cycles layer"
"$grugsim" run -q --cache-dir none --rays "$work/rays.csv" --scheme kd --out "$out" 2> "$work/stderr" \
  || { fail "rays-file run"; cat "$work/stderr"; }
for f in frame.exr color.png reads.png; do [ -e "$out/$f" ] && fail "rays-file run kept $f"; done
for f in notes.txt cycles.png.bak stats.json timing.json config.resolved.toml; do
  [ -e "$out/$f" ] || fail "$f missing after the rays-file run"; done
[ $fails -eq 0 ] || { echo "output_paths: $fails failures"; exit 1; }
echo "output_paths: ok"
