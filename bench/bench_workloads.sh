#!/usr/bin/env bash
# The timed-speed workloads, measured side by side: every repetition runs each
# workload with the new binary and (with --vs) an older one back to back, so a
# ratio comes from one run on one machine. Prints medians of REPS and the ratio.
#
#   bench/bench_workloads.sh [--vs OLD_BIN] [--old-configs DIR] [--reps N] [--only REGEX] [NEW_BIN]
#
# --old-configs DIR: the old binary reads its configs from DIR (its checkout's
# configs/), when the new configs carry keys it does not know.
#
# Workloads (paper-2009 = configs/paper-2009.toml, automatic framing):
#   W1-grug    paper-2009, conference.glb, --mode at --scheme grug, 120x68
#   W1-kd      the same with --scheme kd
#   W2-lt      paper-2009, conference.glb, --mode lt --scheme both, 480x270
#   W2-func    functional on the same rays as W2 (sum of the schemes' wall_seconds)
#   W2-wait    W2 as a user waits for it: the schemes at once (run's default -j), the
#              timed simulation's elapsed_seconds (a binary without -j: its sum)
#   cornell-4  cornell_box.glb 64x64 --mode at, default config, 4 cores (whole process)
#   cornell-16 the same with 16 cores (whole process)
#   cached-1x1 conference.glb at 512^3, 1x1 pixels, both schemes, cached image (whole process)
#   build-512  the same with --cache-dir none: the kd + GrUG build (whole process)
# Simulation seconds are timing.json's simulation_wall_seconds for timed runs and
# the sum of the per-scheme wall_seconds for functional runs; "whole process" is
# the process's wall time. Every workload but W2-wait runs a binary that has
# `run -j` with -j 1 (schemes one after the other, each alone on the machine, as
# older binaries and functional runs do). Env: SCENES_DIR.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
new=$here/build/release/platform/grugsim old='' reps=3 only='' oldcfg=''
while [ $# -gt 0 ]; do
  case $1 in
    --vs) old=$(readlink -f "${2:?}"); shift ;;
    --reps) reps=${2:?}; shift ;;
    --old-configs) oldcfg=$(readlink -f "${2:?}"); shift ;;
    --only) only=${2:?}; shift ;;
    -*) echo "usage: bench/bench_workloads.sh [--vs OLD_BIN] [--reps N] [--only REGEX] [NEW_BIN]" >&2; exit 2 ;;
    *) new=$(readlink -f "$1") ;;
  esac
  shift
done
scenes=${SCENES_DIR:-$here/../shared/scenes}
paper=$here/configs/paper-2009.toml
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
new_given=$new old_given=$old
# Copies, so that a rebuild during the benchmark cannot swap a binary under it.
cp "$new" "$work/grugsim-new"; new=$work/grugsim-new
if [ -n "$old" ]; then cp "$old" "$work/grugsim-old"; old=$work/grugsim-old; fi
conf=$scenes/conference.glb
declare -A args=(
  [W1-grug]="--config $paper --scene $conf --mode at --scheme grug --width 120 --height 68"
  [W1-kd]="--config $paper --scene $conf --mode at --scheme kd --width 120 --height 68"
  [W2-lt]="--config $paper --scene $conf --mode lt --scheme both --width 480 --height 270"
  [W2-wait]="--config $paper --scene $conf --mode lt --scheme both --width 480 --height 270"
  [W2-func]="--config $paper --scene $conf --mode functional --scheme both --width 480 --height 270"
  [cornell-4]="--scene $scenes/cornell_box.glb --mode at --width 64 --height 64 --set core.count=4"
  [cornell-16]="--scene $scenes/cornell_box.glb --mode at --width 64 --height 64 --set core.count=16"
  [cached-1x1]="--scene $conf --grid 512 --width 1 --height 1 --scheme both --mode functional"
  [build-512]="--scene $conf --grid 512 --width 1 --height 1 --scheme both --mode functional --cache-dir none"
)
order=(W1-grug W1-kd W2-lt W2-wait W2-func cornell-4 cornell-16 cached-1x1 build-512)
declare -A whole=([cornell-4]=1 [cornell-16]=1 [cached-1x1]=1 [build-512]=1)

# One run: prints the seconds the workload is measured in.
measure() { # bin name
  local bin=$1 name=$2 out=$work/out cache=$work/cache-$(echo "$1" | md5sum | cut -c1-8)
  rm -rf "$out"
  local extra=(--cache-dir "$cache")
  [[ ${args[$name]} == *"--cache-dir none"* ]] && extra=()
  local jobs=0
  "$bin" run --help 2>/dev/null | grep -q -- '--jobs' && jobs=1
  [ $jobs = 1 ] && [ "$name" != W2-wait ] && extra+=(-j 1)
  local t0 t1
  t0=$(date +%s.%N)
  local a=${args[$name]}
  [ "$bin" = "$old" ] && [ -n "$oldcfg" ] && a=${a//$here\/configs/$oldcfg}
  # shellcheck disable=SC2086
  "$bin" run -q --out "$out" "${extra[@]}" $a >/dev/null
  t1=$(date +%s.%N)
  if [ -n "${whole[$name]:-}" ]; then
    awk -v a="$t1" -v b="$t0" 'BEGIN{print a-b}'
  else
    local key=simulation_wall_seconds
    [ "$name" = W2-wait ] && [ $jobs = 1 ] && key=elapsed_seconds
    /usr/bin/python3 -c "import json; t=json.load(open('$out/timing.json')); print(t.get('$key') or sum(s['wall_seconds'] for s in t['schemes'].values()))"
  fi
}
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

commit=$(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)
echo "# bench_workloads: new = ${new_given} (checkout $commit)${old_given:+, old = $old_given}, medians of $reps, $(date -u +%Y-%m-%d)"
# Warm each binary's image cache (not timed): the 512^3 image and the paper-2009 one.
for bin in "$new" ${old:+"$old"}; do
  [ -z "$only" ] || [[ cached-1x1 =~ $only ]] && measure "$bin" cached-1x1 >/dev/null
  [ -z "$only" ] || [[ W1-kd =~ $only ]] || [[ W2-lt =~ $only ]] && measure "$bin" W1-kd >/dev/null
done
if [ -n "$old" ]; then
  printf "| %-10s | %10s | %10s | %8s |\n|---|---:|---:|---:|\n" workload "old s" "new s" "old/new"
else
  printf "| %-10s | %10s |\n|---|---:|\n" workload "new s"
fi
for name in "${order[@]}"; do
  [ -n "$only" ] && ! [[ $name =~ $only ]] && continue
  : >"$work/t_new"; : >"$work/t_old"
  for _ in $(seq "$reps"); do
    measure "$new" "$name" >>"$work/t_new"
    [ -n "$old" ] && measure "$old" "$name" >>"$work/t_old"
  done
  n=$(median <"$work/t_new")
  if [ -n "$old" ]; then
    o=$(median <"$work/t_old")
    printf "| %-10s | %10.3f | %10.3f | %7.1fx |\n" "$name" "$o" "$n" "$(awk -v a="$o" -v b="$n" 'BEGIN{print a/b}')"
  else
    printf "| %-10s | %10.3f |\n" "$name" "$n"
  fi
done
