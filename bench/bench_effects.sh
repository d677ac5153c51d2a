#!/usr/bin/env bash
# What effects cost: a scene without lights costs the same with effects on auto as
# with every effect off, and turning an effect on costs in proportion to its rays.
# Functional mode, medians of REPS runs side by side.
# Usage: bench/bench_effects.sh [BUILD_DIR]   env: RES (WxH), REPS, SCHEME
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
grugsim=${1:-$here/build/release}/platform/grugsim
res=${RES:-256x256}
reps=${REPS:-5}
scheme=${SCHEME:-grug}
w=${res%x*}; h=${res#*x}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
off="--set effects.shadows=off --set effects.reflections=off --set effects.refractions=off"
run() { # run SCENE LABEL ARGS...
  local scene=$1 label=$2; shift 2
  local times=() rays=0
  for r in $(seq "$reps"); do
    "$grugsim" run --scene "$scene" --scheme $scheme --width "$w" --height "$h" --out "$work/o" \
      --cache-dir "$work/cache" -q "$@"
    times+=("$(/usr/bin/python3 -c "import json; print(json.load(open('$work/o/timing.json'))['schemes']['$scheme']['wall_seconds'])")")
  done
  rays=$(/usr/bin/python3 -c "import json; print(json.load(open('$work/o/stats.json'))['schemes']['$scheme']['rays'])")
  local med
  med=$(printf "%s\n" "${times[@]}" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
  /usr/bin/python3 -c "print('%-24s %-34s %9d %9.4f %11.3f' % ('$scene', '$label', $rays, $med, $med / $rays * 1e6))"
}
printf "%-24s %-34s %9s %9s %11s\n" scene effects rays wall_s us/ray
run proc:forest:20000:1 "auto (no lights: nothing runs)"
run proc:forest:20000:1 "all off" $off
run proc:room:20000:1 "all off" $off
run proc:room:20000:1 "shadows only" --set effects.reflections=off --set effects.refractions=off
run proc:room:20000:1 "shadows + reflections" --set effects.refractions=off
run proc:room:20000:1 "auto (shadows, refl., refr.)"
