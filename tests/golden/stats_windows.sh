#!/usr/bin/env bash
# stats.max_windows bounds every per-window series: a tiny stats.window_ns used to
# grow them without bound (GBs of stats.json, then std::bad_alloc). Now such a run
# stops with exit 2 naming the key and how far each scheme got (a scheme whose last ray
# finished long before is more likely stuck), in seconds and in bounded memory; a run within
# the bound is unaffected. Usage: stats_windows.sh GRUGSIM WORK_DIR
set -uo pipefail
grugsim=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
fails=0
# At most 2 GiB of address space and 60 s: the unbounded series would exceed both.
( ulimit -v 2097152; timeout 60 "$grugsim" run -q --cache-dir none --width 16 --height 16 --scheme both --mode at \
    --set stats.window_ns=0.001 --out "$work/w" ) > "$work/stdout" 2> "$work/stderr"
rc=$?
if [ $rc -ne 2 ] || ! grep -qF "stats.max_windows = 1000000" "$work/stderr" || ! grep -qF "stats.window_ns" "$work/stderr"; then
  echo "FAIL ($rc, want 2 and a message naming stats.max_windows): window_ns=0.001"; head -c 2000 "$work/stderr"; fails=$((fails+1))
elif [ -e "$work/w/stats.json" ]; then
  echo "FAIL: stats.json written by a run that stopped"; fails=$((fails+1))
else
  echo "ok: window_ns=0.001 stops at stats.max_windows"
fi
# The same bound set lower, in lt mode.
"$grugsim" run -q --cache-dir none --width 4 --height 4 --scheme kd --mode lt --set stats.max_windows=2 \
  --set stats.window_ns=1 --out "$work/lt" > "$work/stdout" 2> "$work/stderr"
rc=$?
if [ $rc -ne 2 ] || ! grep -qF "stats.max_windows = 2" "$work/stderr"; then
  echo "FAIL ($rc, want 2): lt past stats.max_windows=2"; cat "$work/stderr"; fails=$((fails+1))
elif ! grep -qE "with rays still running \(kd: [0-9]+ of 16 done(, the last at [0-9.e+]+ ns)?\)" "$work/stderr"; then
  echo "FAIL: the message does not say how far the scheme got"; cat "$work/stderr"; fails=$((fails+1))
else
  echo "ok: lt stops at stats.max_windows=2"
fi
# Within the bound: the run completes and its series fit the bound.
"$grugsim" run -q --cache-dir none --width 4 --height 4 --scheme both --mode at --set stats.window_ns=10 \
  --out "$work/ok" > "$work/stdout" 2> "$work/stderr"
rc=$?
if [ $rc -ne 0 ]; then echo "FAIL ($rc, want 0): window_ns=10"; cat "$work/stderr"; fails=$((fails+1))
elif ! /usr/bin/python3 - "$work/ok/stats.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
n = max(len(j["schemes"][s]["timed"]["dram"]["bandwidth_series_gbps"]) for s in j["schemes"])
sys.exit(0 if 0 < n <= 1000000 else 1)
PY
then echo "FAIL: window series missing or over the bound"; fails=$((fails+1))
else echo "ok: a run within the bound completes"; fi
[ $fails -eq 0 ] || { echo "stats_windows: $fails failures"; exit 1; }
echo "stats_windows: ok"
