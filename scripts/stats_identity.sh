#!/usr/bin/env bash
# Stats identity: run a fixed corpus with two grugsim binaries, each in its own
# output folder and image cache, and compare every stats.json (and hits file).
#
#   scripts/stats_identity.sh OLD_BIN NEW_BIN [--quick] [--only REGEX] [--keep DIR] [--old-configs DIR]
#                             [--allow-model-change NAME]...
#
# Compared: everything in stats.json except the echo of the resolved config
# (`config`), the binary's version string and the image's format fields (see
# IGNORED in stats_identity.py). Hits, reads, total and per-ray cycles must always
# be identical; other fields may differ only where stats_identity.py lists an
# intended difference, each with its reason. Exit 0: identical (up to the listed
# intended differences), 1: a difference, 2: bad usage or a run failed.
#
# The corpus covers functional, lt and at; kd and GrUG; the base, baseline and
# paper-2009 configs; a queue-full case, a table-in-DRAM case, the fixed DRAM
# model and FCFS/closed page; procedural scenes, stanford_bunny.glb and
# conference.glb; small resolutions (a few minutes in all with a 4c06b8a binary).
# Env: SCENES_DIR (default ../shared/scenes beside the repo), JOBS (default 2).
# --old-configs DIR: the old binary reads its configs from DIR (its own checkout's
# configs/, e.g. `git worktree add /tmp/old OLD_COMMIT`), for when the new configs
# carry keys the old binary does not know.
# --allow-model-change NAME: this comparison spans a change of a timed model itself,
# named in stats_identity.py (MODEL_CHANGES, each with its cases and reason): in those
# cases every timed figure, AT cycles included, may move. Without it they are exact.
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
usage() { echo "usage: scripts/stats_identity.sh OLD_BIN NEW_BIN [--quick] [--only REGEX] [--keep DIR] [--old-configs DIR] [--allow-model-change NAME]" >&2; exit 2; }
[ $# -ge 2 ] || usage
old=$(readlink -f "$1") new=$(readlink -f "$2"); shift 2
quick=0 only='' keep='' oldcfg='' atchanges=''
while [ $# -gt 0 ]; do
  case $1 in
    --quick) quick=1 ;;
    --only) only=${2:?}; shift ;;
    --keep) keep=${2:?}; shift ;;
    --old-configs) oldcfg=$(readlink -f "${2:?}"); shift ;;
    --allow-model-change) atchanges=${atchanges:+$atchanges,}${2:?}; shift ;;
    *) usage ;;
  esac
  shift
done
for b in "$old" "$new"; do [ -x "$b" ] || { echo "stats_identity: not an executable: $b" >&2; exit 2; }; done
# An unknown --allow-model-change name is refused before anything runs.
STATS_IDENTITY_MODEL_CHANGES=$atchanges /usr/bin/python3 "$here/scripts/stats_identity.py" --check-names || exit 2
scenes=${SCENES_DIR:-$here/../shared/scenes}
jobs=${JOBS:-2}
if [ -n "$keep" ]; then work=$keep; mkdir -p "$work"; else work=$(mktemp -d); trap 'rm -rf "$work"' EXIT; fi

base="$here/configs/base.toml" baseline="$here/configs/baseline.toml" paper="$here/configs/paper-2009.toml"
noeff="--set effects.shadows=off --set effects.reflections=off --set effects.refractions=off"
# name|arguments (after `grugsim run`). Every case writes hits when it traces one scheme.
cases=(
  "default-func|--scheme both --mode functional --width 64 --height 48"
  "default-lt|--scheme both --mode lt --width 48 --height 36"
  "default-at|--scheme both --mode at --width 48 --height 36"
  "default-at-kd-hits|--scheme kd --mode at --width 24 --height 16 --hits HITS"
  "default-lt-grug-hits|--scheme grug --mode lt --width 24 --height 16 --hits HITS"
  "base-room-at|--config $base --scene proc:room:20000:3 --scheme both --mode at --width 32 --height 24"
  "baseline-terrain-lt|--config $baseline --scene proc:terrain:30000:5 --scheme both --mode lt --width 48 --height 32"
  "baseline-terrain-at|--config $baseline --scene proc:terrain:30000:5 --scheme both --mode at --width 32 --height 24"
  "baseline-forest-func|--config $baseline --scene proc:forest:30000:2 --scheme both --mode functional --width 64 --height 48"
  "queue-full-at|--scheme both --mode at --width 32 --height 24 --set core.count=16 --set dram.queue_depth=2"
  "queue-full-lt|--scheme both --mode lt --width 32 --height 24 --set core.count=16 --set dram.queue_depth=2"
  "table-dram-at|--scheme grug --mode at --width 32 --height 24 --set table_memory.organisation=dram --set core.count=8"
  "table-dram-lt|--scheme grug --mode lt --width 32 --height 24 --set table_memory.organisation=dram --set core.count=8"
  "fixed-dram-at|--scheme both --mode at --width 32 --height 24 --set dram.model=fixed"
  "fcfs-closed-at|--scheme both --mode at --width 32 --height 24 --set dram.scheduler=fcfs --set dram.page_policy=closed"
  "lt-q1us|--scheme both --mode lt --width 32 --height 24 --set lt.quantum_ns=1000"
  "lt-nocont|--scheme both --mode lt --width 32 --height 24 --set lt.contention=false"
)
if [ -d "$scenes" ]; then
  cases+=(
    "bunny-func|--scene $scenes/stanford_bunny.glb --scheme both --mode functional --width 96 --height 54"
    "bunny-lt|--config $base --scene $scenes/stanford_bunny.glb --scheme both --mode lt --width 64 --height 36"
    "bunny-at|--config $base --scene $scenes/stanford_bunny.glb --scheme both --mode at --width 48 --height 27"
  )
  if [ $quick = 0 ]; then
    cases+=(
      "paper-conf-func|--config $paper --scene $scenes/conference.glb --scheme both --mode functional --width 96 --height 54"
      "paper-conf-lt|--config $paper --scene $scenes/conference.glb --scheme both --mode lt --width 96 --height 54"
      "paper-conf-at-grug|--config $paper --scene $scenes/conference.glb --scheme grug --mode at --width 32 --height 18 --hits HITS"
      "paper-conf-at-kd|--config $paper --scene $scenes/conference.glb --scheme kd --mode at --width 48 --height 27 $noeff"
    )
  fi
else
  echo "stats_identity: $scenes missing: glTF cases skipped" >&2
fi

# Parallel runs of one binary share its image cache (images are written atomically).
run_case() { # which name args...
  local which=$1 name=$2; shift 2
  local bin; [ "$which" = old ] && bin=$old || bin=$new
  local out=$work/$which/$name
  rm -rf "$out"; mkdir -p "$work/$which"
  local args=() a
  for a in "$@"; do
    [ "$a" = HITS ] && a=$work/$which/$name.hits.csv
    [ "$which" = old ] && [ -n "$oldcfg" ] && a=${a/#$here\/configs/$oldcfg}
    args+=("$a")
  done
  local t0=$(date +%s.%N)
  if ! "$bin" run -q --cache-dir "$work/cache-$which" --out "$out" "${args[@]}" >"$work/$which/$name.log" 2>&1; then
    echo "FAILED $which $name (exit $?): $(tail -3 "$work/$which/$name.log")"
    return 1
  fi
  printf "%-24s %-4s %6.1f s\n" "$name" "$which" "$(awk -v a="$(date +%s.%N)" -v b="$t0" 'BEGIN{print a-b}')"
}
export -f run_case
export old new work here oldcfg

list=$work/cases.txt; : >"$list"
for c in "${cases[@]}"; do
  name=${c%%|*}; args=${c#*|}
  [ -n "$only" ] && ! [[ $name =~ $only ]] && continue
  for which in old new; do echo "$which $name $args" >>"$list"; done
done
[ -s "$list" ] || { echo "stats_identity: no case matches --only $only" >&2; exit 2; }
echo "stats_identity: $(($(wc -l <"$list") / 2)) cases, $jobs jobs, output in $work"
fail=0
xargs -P "$jobs" -L 1 bash -c 'run_case "$@"' _ <"$list" || fail=1
if [ $fail != 0 ]; then echo "stats_identity: a run failed (logs in $work; use --keep DIR to keep them)" >&2; exit 2; fi
names=$(awk '$1=="old"{print $2}' "$list")
# shellcheck disable=SC2086
STATS_IDENTITY_MODEL_CHANGES=$atchanges /usr/bin/python3 "$here/scripts/stats_identity.py" "$work" $names
