#!/usr/bin/env bash
# The hash table in DRAM (table_memory.organisation = dram): a lookup's reported wait
# is its whole round trip (interconnect, DRAM, back), measured the same way in AT and
# LT. On an unloaded machine (1 core, 1 ray in flight) the two modes agree exactly,
# and the round trip is at least both interconnect latencies plus a DRAM row hit
# (tCL + tBurst). (AT once measured only the response leg: the interconnect
# overwrites the payload's arrival time.)
# Usage: table_in_dram.sh GRUGSIM WORK_DIR
set -euo pipefail
grugsim=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
common=(--scene proc:room:2000:1 --width 16 --height 16 --scheme grug --cache-dir "$work/cache" -q
        --set table_memory.organisation=dram --set core.count=1 --set core.rays_in_flight=1
        --set effects.shadows=off --set effects.reflections=off --set effects.refractions=off)
for mode in at lt; do
  "$grugsim" run "${common[@]}" --mode $mode --out "$work/$mode"
done
/usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
st = {m: json.load(open(f"{w}/{m}/stats.json")) for m in ("at", "lt")}
t = {m: st[m]["schemes"]["grug"]["timed"] for m in st}
cfg = st["at"]["config"]
period_ns = 1e3 / cfg["interconnect"]["clock_mhz"] if "clock_mhz" in cfg["interconnect"] else 1e3 / cfg["core"]["clock_mhz"]
dram_ck_ns = 1e3 / cfg["dram"]["clock_mhz"]
floor = 2 * cfg["interconnect"]["latency_cycles"] * period_ns + (cfg["dram"]["t_cl"] + cfg["dram"]["t_burst"]) * dram_ck_ns
at, lt = t["at"]["table_memory"]["wait"], t["lt"]["table_memory"]["wait"]
print(f"table round trip: at {at['mean_ns']:.3f} ns, lt {lt['mean_ns']:.3f} ns over {at['count']} lookups; floor {floor:.1f} ns")
bad = []
if at["count"] == 0: bad.append("no table lookups")
if at["count"] != lt["count"]: bad.append("lookup counts differ")
if abs(at["mean_ns"] - lt["mean_ns"]) > 1e-6: bad.append("at and lt disagree on an unloaded machine")
if at["mean_ns"] < floor: bad.append(f"at round trip {at['mean_ns']:.3f} ns is below the floor {floor:.1f} ns")
if t["at"]["total_cycles"] != t["lt"]["total_cycles"]: bad.append("total cycles differ on an unloaded machine")
if bad: sys.exit("table_in_dram: " + "; ".join(bad))
PY
