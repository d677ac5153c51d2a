#!/usr/bin/env bash
# Caches through the binary: configs/modern.toml (per-core L1, shared L2) and a table
# cache in front of a DRAM-resident table, in AT and LT. Hits equal the functional
# run's byte for byte, the kernels' reads do not change, fewer requests reach DRAM,
# and every cache reports hits, misses, merges and MSHR stalls. Bad cache keys exit 2
# naming the key.
# Usage: caches.sh GRUGSIM WORK_DIR
set -euo pipefail
grugsim=$1 work=$2
here=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$work" && mkdir -p "$work"
fail() { echo "caches: $*" >&2; exit 1; }
common=(--config "$here/configs/modern.toml" --width 16 --height 16 --cache-dir "$work/cache" -q
        --set table_memory.organisation=dram --set table_memory.cache_kib=16)
for scheme in kd grug; do
  for mode in functional at lt; do
    "$grugsim" run "${common[@]}" --scheme $scheme --mode $mode --hits "$work/$scheme-$mode.csv" --out "$work/$scheme-$mode"
  done
  for mode in at lt; do
    cmp -s "$work/$scheme-functional.csv" "$work/$scheme-$mode.csv" || fail "$scheme $mode hits differ from functional"
  done
done
"$grugsim" run "${common[@]}" --scheme grug --mode at --out "$work/off" \
  --set cache.l1.enabled=false --set cache.l2.enabled=false --set table_memory.cache_kib=0
/usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
bad = []
off = json.load(open(f"{w}/off/stats.json"))["schemes"]["grug"]
if "caches" in off["timed"]: bad.append("caches reported with every cache off")
for scheme in ("kd", "grug"):
    f = json.load(open(f"{w}/{scheme}-functional/stats.json"))["schemes"][scheme]
    for mode in ("at", "lt"):
        s = json.load(open(f"{w}/{scheme}-{mode}/stats.json"))["schemes"][scheme]
        tag = f"{scheme} {mode}"
        if s["reads"] != f["reads"]: bad.append(f"{tag}: reads differ from functional")
        t = s["timed"]
        levels = ["l1", "l2"] + (["table_cache"] if scheme == "grug" else [])
        for lv in levels:
            c = t["caches"].get(lv)
            if c is None:
                bad.append(f"{tag}: no {lv} stats"); continue
            if c["accesses"] != c["hits"] + c["misses"] + c["merges"]: bad.append(f"{tag} {lv}: accesses != hits + misses + merges")
            if c["hits"] == 0 or c["misses"] == 0: bad.append(f"{tag} {lv}: no hits or no misses")
            for k in ("merges", "mshr_stalls", "by_region"):
                if k not in c: bad.append(f"{tag} {lv}: no {k}")
        if scheme == "grug" and "hash_table" not in t["caches"]["table_cache"]["by_region"]:
            bad.append(f"{tag}: the table cache saw no hash_table reads")
        dram = t["dram"]["latency"]["count"]
        print(f"{tag}: reads {f['reads']['total']}, DRAM requests {dram}, l1 hit rate {t['caches']['l1']['hit_rate']:.3f}, "
              f"l2 {t['caches']['l2']['hit_rate']:.3f}, cycles {t['total_cycles']}")
        if dram >= f["reads"]["total"]: bad.append(f"{tag}: {dram} DRAM requests, not fewer than {f['reads']['total']} reads")
offd = off["timed"]["dram"]["latency"]["count"]
ond = json.load(open(f"{w}/grug-at/stats.json"))["schemes"]["grug"]["timed"]["dram"]["latency"]["count"]
print(f"grug at: DRAM requests {offd} without caches, {ond} with")
if ond >= offd: bad.append("caches did not reduce DRAM requests")
if bad: sys.exit("caches: " + "; ".join(bad))
PY
# Bad values exit 2 and name the key.
expect2() {
  local key=$1; shift
  set +e; out=$("$grugsim" run --width 4 --height 4 --mode at --cache-dir "$work/cache" -q --out "$work/bad" "$@" 2>&1); rc=$?; set -e
  [ $rc -eq 2 ] || fail "expected exit 2 for $key, got $rc: $out"
  grep -q "$key" <<<"$out" || fail "message does not name $key: $out"
}
expect2 cache.l1.mshrs --set cache.l1.enabled=true --set cache.l1.mshrs=0
expect2 table_memory.cache_kib --set table_memory.organisation=dram --set table_memory.cache_kib=1 --set table_memory.cache_ways=3
expect2 table_memory.cache_kib --set table_memory.cache_kib=16
# Cache tags count against run.max_memory_mb (1 GiB L1s on 1024 cores: 0.8 TB of tags).
expect2 cache.l1.size_kib --set cache.l1.enabled=true --set cache.l1.size_kib=1048576 --set core.count=1024 \
  --set run.max_memory_mb=100000
echo "caches: ok"
