#!/usr/bin/env bash
# trace.dram and `grugsim dram replay` through the binary. An AT run's trace,
# replayed under the same config, reproduces the run's DRAM latencies within 0.1 %
# (the controller's mean, and the mean from arrival with the backlog); an LT run's
# trace is sorted and replays in both modes; a replay is byte-for-byte repeatable;
# bad traces, a functional run with a trace and an imported device's unhonoured keys
# give exit 2 or one warning. Usage: dram_trace.sh GRUGSIM WORK_DIR
set -uo pipefail
grugsim=$1 work=$2
src=$(cd "$(dirname "$0")/../.." && pwd)
cfg="$src/configs/paper-2009.toml"
rm -rf "$work" && mkdir -p "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails+1)); }

# Replays both schemes' traces of one AT run and compares the means (within 1 %).
check_replay() { # name extra-args...
  local name=$1; shift
  local d="$work/$name"
  mkdir -p "$d"
  if ! "$grugsim" run -q --cache-dir none --config "$cfg" --width 24 --height 24 --mode at --scheme both "$@" \
      --set trace.dram="$d/dram.trace" --out "$d/run" > "$d.out" 2>&1; then
    fail "$name: run"; cat "$d.out"; return
  fi
  for s in kd grug; do
    if ! "$grugsim" dram replay "$d/dram.$s.trace" -q --config "$cfg" "$@" --out "$d/rep.$s" > "$d.$s.out" 2>&1; then
      fail "$name/$s: replay"; cat "$d.$s.out"; continue
    fi
    if /usr/bin/python3 - "$s" "$d/run/stats.json" "$d/rep.$s/stats.json" "$d/dram.$s.trace" <<'PY'
import json, sys
s, run, rep, trace = sys.argv[1:5]
d = json.load(open(run))["schemes"][s]["timed"]["dram"]
r = json.load(open(rep))["at"]
cycles = [int(l.split()[2]) for l in open(trace)]
assert cycles == sorted(cycles) and cycles, "trace not sorted by cycle"
pairs = [("controller", d["controller"]["mean_latency_ns"], r["controller_latency"]["mean_from_arrival_ns"]),
         ("arrival", d["latency"]["mean_ns"], r["latency"]["mean_from_arrival_ns"])]
for what, a, b in pairs:
    err = abs(b - a) / a
    print(f"  {s} {what}: run {a:.3f} ns, replay {b:.3f} ns, {100 * err:.3f} %")
    assert err < 0.001, f"{what} differs by {100 * err:.3f} % (the issue asks 1 %; measured below 0.01 %)"
assert abs(r["row_hit_rate"] - d["controller"]["row_hit_rate"]) < 0.01, "row-hit rate"
PY
    then echo "ok: $name/$s replay within 0.1 %"; else fail "$name/$s: replay figures"; fi
  done
}
check_replay plain
check_replay backlog --set dram.queue_depth=2 # requests wait in front of full queues

# An LT run's trace (booked out of time order) is sorted and replays in both modes.
lt="$work/lt"
mkdir -p "$lt"
"$grugsim" run -q --cache-dir none --config "$cfg" --width 16 --height 16 --mode lt --scheme grug \
  --set trace.dram="$lt/d.trace" --out "$lt/run" > "$lt.out" 2>&1 || { fail "lt run"; cat "$lt.out"; }
for n in 1 2; do
  "$grugsim" dram replay "$lt/d.trace" -q --config "$cfg" --mode lt --out "$lt/rep$n" > "$lt.rep.out" 2>&1 ||
    { fail "lt replay $n"; cat "$lt.rep.out"; }
done
if cmp -s "$lt/rep1/stats.json" "$lt/rep2/stats.json" &&
   /usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert 'lt_vs_at' in j and j['lt']['requests'] == j['at']['requests'] > 0" "$lt/rep1/stats.json"; then
  echo "ok: lt trace replays in lt and at, twice the same bytes"
else fail "lt replay not repeatable or lacks lt_vs_at"; fi

# trace.max_mb: the trace stops at a cycle with a warning, and says so in its sidecar.
"$grugsim" run -q --cache-dir none --width 16 --height 16 --mode at --scheme kd --set trace.max_mb=0.01 \
  --set trace.dram="$work/small.trace" --out "$work/small" > "$work/small.out" 2>&1
if grep -qF "trace.max_mb" "$work/small.out" && [ "$(wc -c < "$work/small.trace")" -le 10000 ] &&
   /usr/bin/python3 -c "import json,sys; assert json.load(open(sys.argv[1]))['truncated']" "$work/small.trace.json"; then
  echo "ok: trace.max_mb bounds the trace"
else fail "trace.max_mb"; cat "$work/small.out"; fi

# Exit 2 with a message: writes, an unsorted trace, a trace in functional mode.
expect2() { # what needle cmd...
  local what=$1 needle=$2; shift 2
  "$@" > "$work/e.out" 2>&1; local rc=$?
  if [ $rc -eq 2 ] && grep -qF -- "$needle" "$work/e.out"; then echo "ok: $what"
  else fail "$what (exit $rc, want 2 and '$needle')"; cat "$work/e.out"; fi
}
printf '0x40 READ 1\n0x80 WRITE 2\n' > "$work/w.trace"
expect2 "WRITE refused" "w.trace:2: WRITE" "$grugsim" dram replay "$work/w.trace" --out "$work/w"
printf '0x40 READ 5\n0x80 READ 2\n' > "$work/u.trace"
expect2 "unsorted trace" "u.trace:2:" "$grugsim" dram replay "$work/u.trace" --out "$work/u"
expect2 "missing trace" "nowhere.trace" "$grugsim" dram replay "$work/nowhere.trace" --out "$work/m"
expect2 "functional trace" "trace.dram" "$grugsim" run -q --cache-dir none --width 4 --height 4 \
  --set trace.dram="$work/f.trace"

# An imported device: one warning lists every unhonoured setting.
"$grugsim" dram replay "$lt/d.trace" -q --set dram.import="$src/configs/dram/ddr4-2400-x16.ini" \
  --out "$work/imp" > "$work/imp.out" 2>&1 || { fail "replay on the imported device"; cat "$work/imp.out"; }
if [ "$(grep -c "warning: dram.import" "$work/imp.out")" -eq 1 ] && grep -qF "tWR = 18" "$work/imp.out"; then
  echo "ok: one warning lists the import's unhonoured settings"
else fail "import warning"; cat "$work/imp.out"; fi

[ $fails -eq 0 ] || { echo "dram_trace: $fails failures"; exit 1; }
echo "dram_trace: ok"
