#!/usr/bin/env bash
# The summary prints ray rates with a unit that fits (a slow timed run is not
# "Mrays/s 0.000"), and timing.json gives each scheme of a --scheme both timed run
# its own wall_seconds (each simulated alone), or says that the figure is shared when
# a trace keeps them in one SystemC kernel. Schemes simulated at once (-j 2) or one
# after the other (-j 1) give the same stats.json, and timing.json says which ran.
# Usage: report_units.sh GRUGSIM WORK_DIR
set -uo pipefail
grugsim=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
fails=0
"$grugsim" run --cache-dir none --width 2 --height 2 --scheme both --mode at --out "$work/o" \
  > "$work/stdout" 2> "$work/stderr" || { echo "FAIL: run"; cat "$work/stderr"; exit 1; }
# Every rate: a non-zero number and a unit.
if grep -qE '[[:space:]]0\.0+ [kMG]?rays/s' "$work/stdout" \
   || [ "$(grep -cE '[1-9][0-9.]* [kMG]?rays/s' "$work/stdout")" -lt 4 ]; then
  echo "FAIL: rates without a fitting unit:"; cat "$work/stdout"; fails=$((fails+1))
else
  echo "ok: rates have units"
fi
/usr/bin/python3 - "$work/o/timing.json" <<'PY' || { echo "FAIL: timing.json does not give each scheme its own wall time"; fails=$((fails+1)); }
import json, sys
t = json.load(open(sys.argv[1]))
assert t["shared_kernel"] is False, t
walls = [s["wall_seconds"] for s in t["schemes"].values()]
assert all(s["shared_kernel"] is False for s in t["schemes"].values()), t
assert len(walls) == 2 and walls[0] != walls[1] and all(w > 0 for w in walls), t
assert abs(sum(walls) - t["simulation_wall_seconds"]) < 1e-9, t
assert t["schemes_at_once"] in (1, 2) and t["elapsed_seconds"] > 0, t
PY
for j in 1 2; do
  "$grugsim" run -q --cache-dir none --width 16 --height 16 --scheme both --mode lt -j $j --out "$work/j$j" \
    2> "$work/stderr" || { echo "FAIL: run -j $j"; cat "$work/stderr"; exit 1; }
  /usr/bin/python3 -c "import json,sys; t=json.load(open('$work/j$j/timing.json')); sys.exit(t['schemes_at_once'] != $j)" \
    || { echo "FAIL: -j $j: timing.json does not say $j schemes at once"; fails=$((fails+1)); }
done
cmp -s "$work/j1/stats.json" "$work/j2/stats.json" \
  && echo "ok: -j 1 and -j 2 give the same stats.json" \
  || { echo "FAIL: -j 1 and -j 2 give different stats.json"; fails=$((fails+1)); }
grep -q "shared wall time" "$work/stdout" && { echo "FAIL: the summary calls separate wall times shared"; fails=$((fails+1)); }
# A trace holds both schemes in one file: they share one kernel, and timing.json says so.
"$grugsim" run --cache-dir none --width 2 --height 2 --scheme both --mode at --out "$work/tr" \
  --set trace.chrome="$work/trace.json" > "$work/stdout_tr" 2> "$work/stderr" || { echo "FAIL: traced run"; cat "$work/stderr"; exit 1; }
/usr/bin/python3 - "$work/tr/timing.json" <<'PY' || { echo "FAIL: timing.json does not say the kernel is shared"; fails=$((fails+1)); }
import json, sys
t = json.load(open(sys.argv[1]))
assert t["shared_kernel"] is True, t
assert all(s["shared_kernel"] is True for s in t["schemes"].values()), t
walls = {s["wall_seconds"] for s in t["schemes"].values()}
assert walls == {t["simulation_wall_seconds"]}, t
assert t["schemes_at_once"] == 1, t
PY
grep -q "shared wall time" "$work/stdout_tr" || { echo "FAIL: the summary does not say the wall time is shared"; fails=$((fails+1)); }
"$grugsim" run -q --cache-dir none --width 2 --height 2 --scheme kd --mode at --out "$work/k" 2> "$work/stderr" \
  || { echo "FAIL: kd run"; cat "$work/stderr"; exit 1; }
/usr/bin/python3 -c "import json,sys; t=json.load(open('$work/k/timing.json')); sys.exit(t['shared_kernel'] is not False)" \
  || { echo "FAIL: a one-scheme run claims a shared kernel"; fails=$((fails+1)); }
[ $fails -eq 0 ] || { echo "report_units: $fails failures"; exit 1; }
echo "report_units: ok"
