#!/usr/bin/env bash
# grug_unit.dda (issue 13 item 2): the group mode changes timing only. In AT and LT,
# on a GrUG run: hits (byte for byte), reads and DDA step counts equal the cell
# mode's; the DDA's busy time is exactly groups x (dda_init_cycles + cells stepped /
# dda_steps_per_cycle) in the cell mode and groups x (dda_init_cycles +
# dda_group_cycles) in the group mode, at the 1 GHz default clock (1 ns a cycle).
# Usage: dda_modes.sh GRUGSIM WORK_DIR
set -euo pipefail
grugsim=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
for mode in at lt; do
  for dda in cell group; do
    "$grugsim" run -q --cache-dir "$work/cache" --scene proc:forest:20000:3 --scheme grug --mode $mode \
      --width 24 --height 24 --set grug_unit.dda=$dda --set grug_unit.dda_group_cycles=5 \
      --out "$work/$mode-$dda" --hits "$work/$mode-$dda.csv"
  done
  cmp -s "$work/$mode-cell.csv" "$work/$mode-group.csv" || { echo "dda_modes: $mode hits differ between the DDA modes" >&2; exit 1; }
done
/usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
bad = []
for mode in ("at", "lt"):
    st = {d: json.load(open(f"{w}/{mode}-{d}/stats.json")) for d in ("cell", "group")}
    g = {d: st[d]["schemes"]["grug"] for d in st}
    cfg = st["cell"]["config"]["grug_unit"]
    if cfg["dda"] != "cell" or st["group"]["config"]["grug_unit"]["dda"] != "group": bad.append(f"{mode}: the resolved config does not echo grug_unit.dda")
    for key in ("reads", "ops", "hits", "rays"):
        if g["cell"][key] != g["group"][key]: bad.append(f"{mode}: {key} differ between the DDA modes")
    groups, steps = g["cell"]["ops"]["groups_visited"], g["cell"]["ops"]["dda_steps"]
    init, spc = cfg["dda_init_cycles"], cfg["dda_steps_per_cycle"]
    if spc != 1: bad.append("the test assumes dda_steps_per_cycle = 1")
    want = {"cell": groups * init + steps, "group": groups * (init + 5)}
    for d in ("cell", "group"):
        busy = g[d]["timed"]["overlap"]["dda_busy_ns"]
        print(f"{mode} {d}: {groups} groups, {steps} cells, DDA busy {busy:.0f} ns (want {want[d]}), "
              f"{g[d]['timed']['total_cycles']} cycles")
        if abs(busy - want[d]) > 1e-6: bad.append(f"{mode} {d}: DDA busy {busy} ns, want {want[d]}")
    if groups == 0 or steps <= groups * 5: bad.append(f"{mode}: too few cells per group ({steps} over {groups}) to tell the modes apart")
if bad: sys.exit("dda_modes: " + "; ".join(bad))
print("ok: the DDA modes differ in DDA time only")
PY
