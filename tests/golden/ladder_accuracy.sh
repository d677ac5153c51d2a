#!/usr/bin/env bash
# The fidelity ladder end to end on the embedded default scene: every rung runs (each
# in its own process), the ladder reports identical functional figures on every rung,
# writes ladder.csv/json/png, and LT at q = 10 and 100 ns stays within 6 % of the
# reference's total cycles for both schemes (docs/LADDER.md; measured 1-3.4 % at
# 64x48), the calibrated fixed-DRAM rung beats the default one, and the energy rows
# appear: on-chip energy's error is 0 (identical counts), DRAM energy's error is reported.
# Speed is not asserted here (bench, not tests): see docs/LADDER.md.
# Usage: ladder_accuracy.sh GRUGSIM WORK_DIR
set -euo pipefail
grugsim=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
"$grugsim" ladder --scene proc:default --width 48 --height 32 --quanta 10 100 --out "$work/ladder" \
  --cache-dir "$work/cache" -q > "$work/stdout.txt"
grep -q "functional figures identical on every rung: yes" "$work/stdout.txt" ||
  { echo "ladder_accuracy: functional figures differ between rungs"; cat "$work/stdout.txt"; exit 1; }
for f in ladder.csv ladder.json ladder.png; do
  [ -s "$work/ladder/$f" ] || { echo "ladder_accuracy: $f missing"; exit 1; }
done
/usr/bin/python3 - "$work/ladder/ladder.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
seen = 0
for r in rows:
    if r["rung"] in ("lt q=10ns", "lt q=100ns"):
        seen += 1
        err = abs(float(r["err_cycles"]))
        print(f"{r['rung']:12s} {r['scheme']:5s} cycles error {100 * err:.2f} %")
        if err > 0.06:
            sys.exit(f"ladder_accuracy: {r['rung']} {r['scheme']}: cycles error {100 * err:.1f} % > 6 %")
if seen != 4:
    sys.exit(f"ladder_accuracy: expected 4 LT rows with contention, found {seen}")
# Energy (issue 17): every timed rung reports the energy errors. On-chip energy comes from
# counts every mode shares (no caches here), so its error is exactly 0; DRAM energy is
# timed (activates, standby) and its error is reported, a number on every timed rung.
timed = [r for r in rows if r["err_cycles"]]
for r in timed:
    for k in ("err_dram_energy_per_ray", "err_on_chip_energy_per_ray", "err_energy_per_ray"):
        if r.get(k, "") == "":
            sys.exit(f"ladder_accuracy: {r['rung']} {r['scheme']}: no {k}")
    if float(r["err_on_chip_energy_per_ray"]) != 0.0:
        sys.exit(f"ladder_accuracy: {r['rung']} {r['scheme']}: on-chip energy error {r['err_on_chip_energy_per_ray']} != 0")
lt_dram = [float(r["err_dram_energy_per_ray"]) for r in timed if r["rung"].startswith("lt q=")]
if not lt_dram or max(lt_dram) <= 0.0:
    sys.exit("ladder_accuracy: LT's DRAM energy error should be a measured, non-zero number")
print(f"energy: on-chip error 0 on {len(timed)} timed rows; LT DRAM energy error up to {100 * max(lt_dram):.1f} %")
if not any(r["rung"] == "at (reference)" for r in rows):
    sys.exit("ladder_accuracy: no reference rung")
# The fixed-latency DRAM set from the reference's mean latency is closer than the
# default 100 ns one, for both schemes (banks and rows are then the only difference).
for scheme in ("kd", "grug"):
    err = {r["rung"]: abs(float(r["err_cycles"])) for r in rows if r["scheme"] == scheme and r["err_cycles"]}
    if "at fixed-dram (cal.)" not in err:
        sys.exit("ladder_accuracy: no calibrated fixed-DRAM rung")
    print(f"fixed dram {scheme:5s}: {100 * err['at fixed-dram']:.1f} % -> calibrated {100 * err['at fixed-dram (cal.)']:.1f} %")
    if not err["at fixed-dram (cal.)"] < err["at fixed-dram"]:
        sys.exit(f"ladder_accuracy: calibrating the fixed DRAM did not reduce the error ({scheme})")
PY
