#!/usr/bin/env bash
# Golden test of the timed modes on a tiny scene: for --scheme both, the hits of
# functional, lt and at runs are identical to the committed brute-force hits, the
# read counts per region are identical across modes, an at run is deterministic
# (byte-identical stats.json twice), and the timed figures are sane (bandwidth at
# or under peak, overlap fractions in [0, 1]).
# Usage: golden_modes.sh GRUGSIM DATA_DIR WORK_DIR
set -euo pipefail
grugsim=$1 data=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
scene=proc:room:2000:1
rays=$data/tiny_rays.csv
want=$data/tiny_hits_kd.csv
for mode in functional lt at; do
  "$grugsim" run --scene $scene --rays "$rays" --hits "$work/hits_$mode.csv" --scheme both --mode $mode \
    --cores 2 --out "$work/$mode" --cache-dir none -q
  cmp "$work/hits_$mode.csv" "$want" || { echo "golden_modes: $mode hits differ from the brute-force hits"; exit 1; }
done
"$grugsim" run --scene $scene --rays "$rays" --scheme both --mode at --cores 2 --out "$work/at2" --cache-dir none -q
cmp "$work/at/stats.json" "$work/at2/stats.json" || { echo "golden_modes: at stats.json is not deterministic"; exit 1; }
/usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
st = {m: json.load(open(f"{w}/{m}/stats.json")) for m in ("functional", "lt", "at")}
bad = []
for scheme in ("kd", "grug"):
    f = st["functional"]["schemes"][scheme]
    for m in ("lt", "at"):
        s = st[m]["schemes"][scheme]
        if s["reads"] != f["reads"] or s["bytes"] != f["bytes"]:
            bad.append(f"{m}/{scheme}: reads differ from functional")
        if s["per_ray"]["traversal_reads"] != f["per_ray"]["traversal_reads"]:
            bad.append(f"{m}/{scheme}: per-ray reads differ")
        t = s["timed"]
        if not (t["total_cycles"] > 0 and t["dram"]["bytes"] > 0):
            bad.append(f"{m}/{scheme}: no timing")
        if t["dram"]["bandwidth_gbps"] > t["dram"]["peak_gbps"] * 1.0001:
            bad.append(f"{m}/{scheme}: DRAM bandwidth above peak")
        if scheme == "grug":
            o = t["overlap"]
            if not (0 <= o["hidden_fraction"] <= 1 and 0 <= o["exposed_fraction"] <= 1):
                bad.append(f"{m}/grug: overlap fractions out of range")
if bad:
    print("golden_modes:", "; ".join(bad)); sys.exit(1)
print("golden_modes: hits, reads and timing checks passed for lt and at")
PY
