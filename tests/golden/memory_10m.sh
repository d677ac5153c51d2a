#!/usr/bin/env bash
# Ten million input rays on cornell_box.glb (issue 15's measure): with --scheme kd and
# every effect off the run stays under 1 GB of peak RSS; with effects on (the scene's
# area-light shadows and AO) it grows by at most a bounded buffer over a 1M-ray run,
# not per ray. Label slow (about two minutes). Skipped (77) without the shared scenes,
# failed instead under CI=true. Usage: memory_10m.sh GRUGSIM SCENES_DIR WORK_DIR
set -uo pipefail
grugsim=$1 scenes=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
scene=$scenes/cornell_box.glb
if [ ! -f "$scene" ]; then
  [ "${CI:-}" = true ] && { echo "FAIL: $scene missing under CI"; exit 1; }
  echo "SKIP: $scene missing"; exit 77
fi
rm -rf "$work" && mkdir -p "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails+1)); }
python3 "$here/gen_ray_file.py" 10000000 "$work/r10m.csv" || exit 1
python3 "$here/gen_ray_file.py" 1000000 "$work/r1m.csv" || exit 1
noeff="--set effects.shadows=off --set effects.reflections=off --set effects.refractions=off --set effects.ao=off"
rss() { # NAME ARGS...: sets rc and kb
  local name=$1; shift
  read -r rc kb < <(python3 "$here/maxrss.py" "$work/$name.out" "$work/$name.err" "$grugsim" run -q \
    --cache-dir "$work/cache" --scene "$scene" --scheme kd "$@")
}

rss off --rays "$work/r10m.csv" $noeff --hits "$work/h10m.csv"
if [ "$rc" != 0 ]; then fail "10M rays, effects off: exit $rc"; cat "$work/off.err"
elif [ "$(wc -l < "$work/h10m.csv")" != 10000001 ]; then fail "the hits file does not hold 10M rays"
elif [ "$kb" -ge 1000000 ]; then fail "10M rays, effects off: peak RSS $kb kB, want < 1 GB"
else echo "ok: 10M rays, kd, effects off: peak RSS $kb kB (< 1 GB)"; fi

fx="--set effects.shadows=on --set effects.ao=on --set effects.ao_rays=2"
rss fx1 --rays "$work/r1m.csv" $fx; small=$kb; rc1=$rc
rss fx10 --rays "$work/r10m.csv" $fx --out "$work/fx10"; big=$kb; rc2=$rc
if [ "$rc1" != 0 ] || [ "$rc2" != 0 ]; then fail "effects runs exited $rc1 / $rc2"; cat "$work/fx10.err"
elif ! grep -q '"ao"' "$work/fx10/stats.json" || ! grep -q '"shadow"' "$work/fx10/stats.json"; then
  fail "the effects run traced no shadow or AO rays"
elif [ $((big - small)) -ge 32768 ]; then fail "effects on: $small kB at 1M rays, $big kB at 10M: grows per ray"
else echo "ok: effects on: peak RSS $small kB at 1M rays, $big kB at 10M (a bounded buffer)"; fi
rm -f "$work"/r10m.csv "$work"/h10m.csv
[ $fails -eq 0 ] || { echo "memory_10m: $fails failures"; exit 1; }
echo "memory_10m: ok"
