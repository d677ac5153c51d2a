#!/usr/bin/env bash
# The summary prints ray rates with a unit that fits (a slow timed run is not
# "Mrays/s 0.000"), and timing.json says when schemes shared one SystemC kernel
# (one wall time, not one per scheme). Usage: report_units.sh GRUGSIM WORK_DIR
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
/usr/bin/python3 - "$work/o/timing.json" <<'PY' || { echo "FAIL: timing.json does not say the kernel is shared"; fails=$((fails+1)); }
import json, sys
t = json.load(open(sys.argv[1]))
assert t["shared_kernel"] is True, t
assert all(s["shared_kernel"] is True for s in t["schemes"].values()), t
PY
"$grugsim" run -q --cache-dir none --width 2 --height 2 --scheme kd --mode at --out "$work/k" 2> "$work/stderr" \
  || { echo "FAIL: kd run"; cat "$work/stderr"; exit 1; }
/usr/bin/python3 -c "import json,sys; t=json.load(open('$work/k/timing.json')); sys.exit(t['shared_kernel'] is not False)" \
  || { echo "FAIL: a one-scheme run claims a shared kernel"; fails=$((fails+1)); }
[ $fails -eq 0 ] || { echo "report_units: $fails failures"; exit 1; }
echo "report_units: ok"
