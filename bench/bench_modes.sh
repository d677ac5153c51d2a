#!/usr/bin/env bash
# Simulator speed per fidelity mode: simulated rays per wall-second for the
# functional, lt and at modes, per scheme, and each timed mode's ratio to
# functional (the ceiling). Medians of REPS runs, measured side by side.
# Usage: bench/bench_modes.sh [BUILD_DIR]   env: SCENES_DIR, RES (WxH), REPS, CONFIG
#        bench/bench_modes.sh --workloads [--vs OLD_BIN] [...]: the timed-speed
#        workloads (W1, W2, the cached 512^3 run, ...) side by side with an older
#        binary, medians with the commit (bench/bench_workloads.sh).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
if [ "${1:-}" = --workloads ]; then shift; exec "$here/bench/bench_workloads.sh" "$@"; fi
build=${1:-$here/build/release}
grugsim=$build/platform/grugsim
scenes=${SCENES_DIR:-$here/../shared/scenes}
res=${RES:-480x270}
reps=${REPS:-3}
config=${CONFIG:-$here/configs/baseline.toml}
w=${res%x*}; h=${res#*x}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cache=$work/cache
declare -A views=(
  [conference.glb]="--set workload.eye=1500,320,-150 --set workload.look_at=-800,200,-150 --set workload.fov_deg=60"
)
printf "%-20s %-6s %-10s %10s %12s %10s\n" scene scheme mode wall_s Mrays/s vs_func
for scene in stanford_bunny.glb conference.glb; do
  for scheme in kd grug; do
    declare -A med=()
    for mode in functional lt at; do
      times=()
      for r in $(seq "$reps"); do
        out=$work/o_${mode}_${r}
        "$grugsim" run --config "$config" --scene "$scenes/$scene" --scheme $scheme --mode $mode \
          --width "$w" --height "$h" ${views[$scene]:-} --out "$out" --cache-dir "$cache" -q \
          --set effects.shadows=off --set effects.reflections=off --set effects.refractions=off
        times+=("$(/usr/bin/python3 -c "import json,sys; t=json.load(open('$out/timing.json')); print(t.get('simulation_wall_seconds', t['schemes']['$scheme']['wall_seconds']))")")
      done
      med[$mode]=$(printf "%s\n" "${times[@]}" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
    done
    for mode in functional lt at; do
      rays=$((w * h)) # primary rays (scene effects are switched off below)
      /usr/bin/python3 -c "t=${med[$mode]}; f=${med[functional]}; print('%-20s %-6s %-10s %10.3f %12.4f %10.1fx' % ('$scene', '$scheme', '$mode', t, $rays/t/1e6, t/f))"
    done
  done
done
