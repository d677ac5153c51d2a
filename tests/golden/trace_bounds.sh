#!/usr/bin/env bash
# trace.vcd_max_mb bounds the VCD: a run whose VCD would outgrow it stops the trace at
# the bound with a warning (stderr and stats.json), keeps a well-formed VCD up to that
# time, and loses none of its results (hits and stats as without a trace); under the
# default bound the same trace is whole. Usage: trace_bounds.sh GRUGSIM WORK_DIR
set -uo pipefail
grugsim=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails+1)); }
run() { # NAME ARGS...
  local name=$1; shift
  "$grugsim" run -q --cache-dir "$work/cache" --scheme both --mode at --width 32 --height 32 \
    --out "$work/$name" --hits "$work/$name.hits.csv" "$@" > "$work/$name.stdout" 2> "$work/$name.stderr"
}
size() { stat -c %s "$1" 2>/dev/null || echo 0; }
# stats.json without the echo of the config and the warnings: the run's results.
results() { python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); [j.pop(k) for k in ("config","warnings")]; print(json.dumps(j["schemes"], sort_keys=True)); print(j["hits_agree"], j["workload"])' "$1"; }

run plain; rc0=$?
run whole --set trace.vcd="$work/whole.vcd"; rc1=$?
whole=$(size "$work/whole.vcd")
if [ $rc0 -ne 0 ] || [ $rc1 -ne 0 ]; then fail "runs exited $rc0 / $rc1"; cat "$work/whole.stderr"
elif [ "$whole" -lt 1000000 ]; then fail "the unbounded VCD has only $whole bytes: the case no longer tests a bound"
elif grep -q "vcd_max_mb" "$work/whole.stderr"; then fail "the default bound stopped a $whole-byte VCD"
else echo "ok: under the default bound the VCD is whole ($whole bytes)"; fi

# A quarter of the whole trace.
mb=$(awk -v b="$whole" 'BEGIN { printf "%.3f", b / 4 / 1e6 }')
run bounded --set trace.vcd="$work/bounded.vcd" --set trace.vcd_max_mb="$mb"; rc=$?
got=$(size "$work/bounded.vcd")
limit=$(awk -v m="$mb" 'BEGIN { printf "%d", m * 1e6 + 65536 }') # the bound plus one write buffer
if [ $rc -ne 0 ]; then fail "bounded run exited $rc"; cat "$work/bounded.stderr"
elif ! grep -qF "trace.vcd_max_mb = $mb" "$work/bounded.stderr"; then fail "no warning naming trace.vcd_max_mb: $(cat "$work/bounded.stderr")"
elif ! grep -qF "stopped at trace.vcd_max_mb" "$work/bounded/stats.json"; then fail "the warning is not in stats.json"
elif [ "$got" -gt "$limit" ] || [ "$got" -lt $((whole / 8)) ]; then fail "bounded VCD has $got bytes (bound $mb MB, whole $whole)"
elif ! python3 - "$work/bounded.vcd" "$work/whole.vcd" <<'PY'
import sys
# Past the header (whose $date differs), the bounded trace is the whole one's start.
a, b = (open(p, "rb").read().split(b"$enddefinitions", 1) for p in sys.argv[1:3])
sys.exit(0 if len(a) == 2 and len(a[1]) > 1000 and b[1].startswith(a[1][: len(a[1]) // 2]) else 1)
PY
then
  fail "the bounded VCD is not the start of the whole one"
elif [ "$(results "$work/bounded/stats.json")" != "$(results "$work/plain/stats.json")" ] || \
     ! cmp -s "$work/bounded.hits.csv" "$work/plain.hits.csv"; then
  fail "a stopped trace changed the run's results"
else echo "ok: trace.vcd_max_mb = $mb stops the VCD at $got bytes with a warning; results unchanged"; fi

[ $fails -eq 0 ] || { echo "trace_bounds: $fails failures"; exit 1; }
echo "trace_bounds: ok"
