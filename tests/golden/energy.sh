#!/usr/bin/env bash
# On-chip energy is a function of counts that every mode shares: a functional run's
# core, GrUG-unit, table-memory, done-buffer and cache energy equal an AT run's (and
# an LT run's) on the same rays, exactly. DRAM: the functional read-burst energy
# equals AT's read_pj (the same bursts), functional reports no activate/refresh/
# standby energy and says so; the fixed model's is bytes x dram.power.pj_per_byte in
# both modes. Timed average power = total energy / simulated time.
# Usage: energy.sh GRUGSIM WORK_DIR
set -euo pipefail
grugsim=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
common=(--width 24 --height 16 --scheme both --cache-dir "$work/cache" -q)
for mode in functional at lt; do
  "$grugsim" run "${common[@]}" --mode $mode --out "$work/$mode"
  "$grugsim" run "${common[@]}" --mode $mode --out "$work/$mode-fixed" --set dram.model=fixed
done
"$grugsim" run "${common[@]}" --mode functional --out "$work/functional-tdram" --set table_memory.organisation=dram
"$grugsim" run "${common[@]}" --mode at --out "$work/at-tdram" --set table_memory.organisation=dram
/usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
def load(n): return json.load(open(f"{w}/{n}/stats.json"))["schemes"]
bad = []
on_chip = ["core", "grug_unit", "table_memory", "done_buffer", "cache"]
for f, t in [("functional", "at"), ("functional", "lt"), ("functional-fixed", "at-fixed"), ("functional-tdram", "at-tdram")]:
    F, T = load(f), load(t)
    for s in F:
        ef, et = F[s]["energy"], T[s]["energy"]
        for c in on_chip:
            if ef["components"][c] != et["components"][c]:
                bad.append(f"{s}: {c} energy differs between {f} and {t}")
        if ef["on_chip_pj"] != et["on_chip_pj"]:
            bad.append(f"{s}: on-chip energy {ef['on_chip_pj']} ({f}) != {et['on_chip_pj']} ({t})")
        if F[s]["area"] != T[s]["area"]:
            bad.append(f"{s}: area differs between {f} and {t}")
        if t.startswith("at"):
            rf, rt = ef["components"]["dram"]["read_pj"], et["components"]["dram"]["read_pj"]
            if abs(rf - rt) > 1e-9 * max(1.0, abs(rt)):
                bad.append(f"{s}: DRAM read energy {rf} ({f}) != {rt} ({t})")
        d = ef["components"]["dram"]
        if any(k in d for k in ("activate_pj", "refresh_pj", "active_standby_pj")) or "no DRAM activate" not in d["note"]:
            bad.append(f"{s}: {f} DRAM energy must be read bursts only, with a note")
        tot, ns = et["total_pj"], T[s]["timed"]["simulated_ns"]
        if abs(et["average_power_mw"]["total"] - tot / ns) > 1e-9 * tot / ns:
            bad.append(f"{s}: {t} average power is not total energy / simulated time")
    print(f"{f} vs {t}: " + ", ".join(f"{s} on-chip {F[s]['energy']['per_ray_pj']['on_chip']:.1f} pJ/ray, "
                                      f"DRAM read {F[s]['energy']['components']['dram']['read_pj']:.4g} pJ" for s in F))
fx = json.load(open(f"{w}/functional-fixed/stats.json"))
for s, sch in fx["schemes"].items():
    dram_bytes = sum(b for r, b in sch["bytes"]["by_region"].items() if r != "hash_table")
    want = dram_bytes * fx["config"]["dram"]["power"]["pj_per_byte"]
    if sch["energy"]["components"]["dram"]["read_pj"] != want:
        bad.append(f"{s}: fixed-model functional DRAM energy is not bytes x pj_per_byte")
g = load("functional")["grug"]["energy"]["components"]
if g["table_memory"]["accesses"] == 0 or load("functional-tdram")["grug"]["energy"]["components"]["table_memory"]["accesses"] != 0:
    bad.append("table-memory accesses: expected some in SRAM, none with the table in DRAM")
if bad: sys.exit("energy: " + "; ".join(bad))
PY
