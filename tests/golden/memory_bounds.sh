#!/usr/bin/env bash
# Memory bounds through the binary (configs/README.md, Bounds):
#  * a functional run streams its rays file: peak memory grows by at most 64 B per input
#    ray (measured between 100k and 1.1M rays, kd, effects off), and with effects on
#    (shadow and AO rays, both schemes) by at most 8 B per ray: a bounded buffer;
#  * a frame or a timed run's rays over run.max_memory_mb stop at once with exit 2,
#    naming the keys, and write nothing; a run within the bound is unaffected.
# Usage: memory_bounds.sh GRUGSIM WORK_DIR
set -uo pipefail
grugsim=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails+1)); }
noeff="--set effects.shadows=off --set effects.reflections=off --set effects.refractions=off --set effects.ao=off"
# proc:default is the embedded lit room, about 20 x 20 x 20 around the origin.
for n in 100000 1100000; do
  python3 "$here/gen_ray_file.py" $n "$work/r$n.csv" --lo -9 1 -9 --hi 9 9 9 || exit 1
done

# rss NAME ARGS...: runs grugsim run ARGS, sets rc and kb (peak RSS).
rss() {
  local name=$1; shift
  read -r rc kb < <(python3 "$here/maxrss.py" "$work/$name.out" "$work/$name.err" "$grugsim" run -q --cache-dir "$work/cache" "$@")
}
per_ray() { # small_kb big_kb rays: bytes per ray between the two runs
  awk -v a="$1" -v b="$2" -v n="$3" 'BEGIN { printf "%.1f", (b - a) * 1024 / n }'
}

# The first run of each scheme set builds the memory image (more memory than a run from
# the cache): warm the cache, then measure runs that load it.
for schemes in kd both; do rss warm-$schemes --rays "$work/r100000.csv" --scheme $schemes $noeff; done
rss small --rays "$work/r100000.csv" --scheme kd $noeff --hits "$work/h100000.csv"; small=$kb; rc1=$rc
rss big --rays "$work/r1100000.csv" --scheme kd $noeff --hits "$work/h1100000.csv"; big=$kb; rc2=$rc
b=$(per_ray "$small" "$big" 1000000)
if [ "$rc1" != 0 ] || [ "$rc2" != 0 ]; then fail "kd runs exited $rc1 / $rc2"; cat "$work/big.err"
elif [ "$(wc -l < "$work/h1100000.csv")" != 1100001 ]; then fail "the hits file does not have 1100000 rays"
elif awk -v b="$b" 'BEGIN { exit !(b > 64) }'; then fail "kd, effects off: $b B per ray (${small} kB -> ${big} kB), want <= 64"
else echo "ok: kd, effects off: $b B per input ray (${small} kB at 100k rays, ${big} kB at 1.1M)"; fi

fx="--scheme both --set effects.ao=on --set effects.ao_rays=2"
rss fxsmall --rays "$work/r100000.csv" $fx --out "$work/fxsmall.d"; small=$kb; rc1=$rc
rss fxbig --rays "$work/r1100000.csv" $fx --out "$work/fxbig.d"; big=$kb; rc2=$rc
b=$(per_ray "$small" "$big" 1000000)
if [ "$rc1" != 0 ] || [ "$rc2" != 0 ]; then fail "effects runs exited $rc1 / $rc2"; cat "$work/fxbig.err"
elif ! grep -q '"ao"' "$work/fxbig.d/stats.json" || ! grep -q '"shadow"' "$work/fxbig.d/stats.json"; then
  fail "the effects runs traced no shadow or AO rays"
elif awk -v b="$b" 'BEGIN { exit !(b > 8) }'; then fail "effects on: $b B per ray (${small} kB -> ${big} kB), want <= 8"
else echo "ok: both schemes, shadows and AO: $b B per input ray (${small} kB -> ${big} kB)"; fi

# A rays file that is a pipe is read once, by the run (it is not counted first): the
# same hits as from the file, functional and timed.
"$grugsim" run -q --cache-dir "$work/cache" --rays <(cat "$work/r100000.csv") --scheme kd $noeff \
  --hits "$work/pipe.csv" > "$work/pipe.out" 2> "$work/pipe.err"
rc=$?
head -1001 "$work/r100000.csv" > "$work/r1000.csv"
"$grugsim" run -q --cache-dir "$work/cache" --rays "$work/r1000.csv" --scheme kd --mode lt $noeff \
  --hits "$work/lt-file.csv" > /dev/null 2>&1
"$grugsim" run -q --cache-dir "$work/cache" --rays <(cat "$work/r1000.csv") --scheme kd --mode lt $noeff \
  --hits "$work/lt-pipe.csv" > "$work/lt-pipe.out" 2> "$work/lt-pipe.err"
rc2=$?
if [ $rc -ne 0 ] || ! cmp -s "$work/pipe.csv" "$work/h100000.csv"; then fail "functional from a pipe ($rc): $(cat "$work/pipe.err")"
elif [ $rc2 -ne 0 ] || ! cmp -s "$work/lt-pipe.csv" "$work/lt-file.csv" || [ "$(wc -l < "$work/lt-pipe.csv")" != 1001 ]; then
  fail "lt from a pipe ($rc2): $(cat "$work/lt-pipe.err")"
else echo "ok: rays from a pipe give the file's hits (functional and lt)"; fi

# refused NAME PHRASE... ARGS (after --): exit 2 within 20 s, every phrase on stderr, nothing written.
refused() {
  local name=$1; shift
  local phrases=()
  while [ "$1" != -- ]; do phrases+=("$1"); shift; done; shift
  local t0=$SECONDS
  ( ulimit -v 4194304; timeout 60 "$grugsim" run -q --cache-dir "$work/cache" --out "$work/$name" "$@" ) \
    > "$work/$name.stdout" 2> "$work/$name.stderr"
  local rc=$? p
  if [ $rc -ne 2 ]; then fail "$name: exit $rc, want 2"; head -c 1500 "$work/$name.stderr"; return; fi
  for p in "${phrases[@]}"; do
    grep -qF -- "$p" "$work/$name.stderr" || { fail "$name: no '$p' in: $(cat "$work/$name.stderr")"; return; }
  done
  [ $((SECONDS - t0)) -le 20 ] || { fail "$name: took $((SECONDS - t0)) s to refuse"; return; }
  [ ! -e "$work/$name" ] || { fail "$name: wrote $work/$name"; return; }
  echo "ok: $name refused: $(cut -c1-160 "$work/$name.stderr")..."
}
refused frame-func "workload.width x workload.height = 8192 x 8192" "run.max_memory_mb = 1000" -- \
  --width 8192 --height 8192 --set run.max_memory_mb=1000
refused rays-lt "workload.rays_file" "run.mode = lt" "run.max_memory_mb = 50" -- \
  --rays "$work/r1100000.csv" --scheme kd --mode lt --set run.max_memory_mb=50
phys_kb=$(awk '/^MemTotal:/ { print $2 }' /proc/meminfo)
if [ "${phys_kb:-0}" -lt 100000000 ]; then # the default bound: 3/4 of physical memory
  refused frame-at-auto "workload.width x workload.height = 16384 x 16384" "run.max_memory_mb = 0 (auto" -- \
    --width 16384 --height 16384 --mode at
else
  echo "skip: the 16384 x 16384 AT frame fits 3/4 of this machine's memory"
fi
if "$grugsim" run -q --cache-dir "$work/cache" --width 64 --height 64 --mode lt --set run.max_memory_mb=200 \
    --out "$work/within" > "$work/within.stdout" 2> "$work/within.stderr" && [ -s "$work/within/stats.json" ]; then
  echo "ok: a run within run.max_memory_mb runs"
else fail "a run within the bound failed: $(cat "$work/within.stderr")"; fi

[ $fails -eq 0 ] || { echo "memory_bounds: $fails failures"; exit 1; }
echo "memory_bounds: ok"
