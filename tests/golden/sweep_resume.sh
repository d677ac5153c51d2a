#!/usr/bin/env bash
# Kill-and-resume of `grugsim sweep`: start a sweep, kill -9 it mid-run, start
# it again, and check that every point is present exactly once, that points
# finished before the kill were not run again, and that results.csv equals the
# one of an uninterrupted -j1 sweep (order by expansion, not completion).
# Usage: sweep_resume.sh GRUGSIM SOURCE_DIR [WORK_DIR]
set -euo pipefail
grugsim=$(realpath "$1")
src=$(realpath "$2")
work=${3:-$(mktemp -d)}
mkdir -p "$work"
rm -rf "$work/a" "$work/b"

cat > "$work/spec.toml" <<TOML
base = "$src/configs/baseline.toml"
[[axis]]
key = "core.count"
values = [1, 2, 3, 4, 5, 6]
[[axis]]
key = "workload.scene"
values = ["proc:room:20000:1"]
[set]
"run.mode" = "functional"
"workload.width" = 160
"workload.height" = 160
TOML

total=$("$grugsim" sweep "$work/spec.toml" --dry-run | head -1 | awk '{print $2}')
echo "points: $total"

finished() { find "$work/a/points" -mindepth 1 -maxdepth 1 -type d ! -name '*.tmp.*' 2>/dev/null | wc -l; }

"$grugsim" sweep "$work/spec.toml" --out "$work/a" -j 2 > "$work/first.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
    [ "$(finished)" -ge 2 ] && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
done
kill -9 "$pid" 2>/dev/null || { echo "FAIL: the sweep finished before it could be killed"; exit 1; }
wait "$pid" 2>/dev/null || true
sleep 0.5
before=$(finished)
echo "killed -9 after $before of $total points; temp folders left: $(find "$work/a/points" -maxdepth 1 -name '*.tmp.*' | wc -l)"
[ "$before" -lt "$total" ] || { echo "FAIL: nothing left to resume"; exit 1; }
# The runs die with the sweep (PR_SET_PDEATHSIG), so nothing writes any more.
if ps -eo args | grep -F -- "$work/a/points" | grep -v grep >/dev/null; then
    echo "FAIL: point runs outlived the killed sweep"; exit 1
fi
declare -A stamp
for d in $(find "$work/a/points" -mindepth 1 -maxdepth 1 -type d ! -name '*.tmp.*'); do
    stamp[$(basename "$d")]=$(stat -c %Y.%i "$d/stats.json")
done

"$grugsim" sweep "$work/spec.toml" --out "$work/a" -j 2 | tee "$work/second.log"
grep -q "already finished" "$work/second.log" || { echo "FAIL: resume did not skip finished points"; exit 1; }

ids=$("$grugsim" sweep "$work/spec.toml" --dry-run | tail -n +2 | awk '{print $1}')
for id in $ids; do
    n=$(find "$work/a/points" -mindepth 1 -maxdepth 1 -name "$id*" | wc -l)
    [ "$n" -eq 1 ] && [ -f "$work/a/points/$id/stats.json" ] || { echo "FAIL: point $id present $n times"; exit 1; }
    if [ -n "${stamp[$id]:-}" ] && [ "${stamp[$id]}" != "$(stat -c %Y.%i "$work/a/points/$id/stats.json")" ]; then
        echo "FAIL: finished point $id was run again"; exit 1
    fi
done
extra=$(find "$work/a/points" -mindepth 1 -maxdepth 1 | wc -l)
[ "$extra" -eq "$total" ] || { echo "FAIL: $extra entries in points/, expected $total"; exit 1; }
rows=$(tail -n +2 "$work/a/results.csv" | grep -c ',ok,')
[ "$rows" -eq "$total" ] || { echo "FAIL: results.csv has $rows ok rows, expected $total"; exit 1; }
echo "every point present exactly once: $total folders, $rows ok rows, ${#stamp[@]} kept from before the kill"

"$grugsim" sweep "$work/spec.toml" --out "$work/b" -j 1 > /dev/null
cmp "$work/a/results.csv" "$work/b/results.csv" || { echo "FAIL: results.csv differs between -j2 resumed and -j1"; exit 1; }
echo "results.csv identical to an uninterrupted -j1 sweep"
echo PASS
