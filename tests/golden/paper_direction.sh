#!/usr/bin/env bash
# The paper's direction, and both schemes' read accounting, pinned (issue 13 item 6).
# Primary rays only (every effect off), 64x64, a 128^3 grid, functional:
#   * a tiny box scene (proc:room:12:1, 98 triangles): GrUG needs MORE traversal reads
#     than the kd baseline (its record and table reads cost more than the few kd
#     levels they skip);
#   * a large scene (proc:forest:100000:1): GrUG needs FEWER.
# Every traversal read count, in total and by region, of both schemes must equal the
# committed data/paper_direction_expected.json exactly, so a change in either scheme's
# accounting (or its builder) fails here and must be regenerated on purpose:
#   bash tests/golden/paper_direction.sh build/release/platform/grugsim /tmp/pd --regenerate
# and the new file committed with the reason.
# Usage: paper_direction.sh GRUGSIM WORK_DIR [--regenerate]
set -euo pipefail
grugsim=$1 work=$2 regen=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work"
for sc in proc:room:12:1 proc:forest:100000:1; do
  name=${sc//:/_}
  "$grugsim" run -q --cache-dir "$work/cache" --scene "$sc" --scheme both --grid 128 --width 64 --height 64 \
    --set effects.shadows=off --set effects.reflections=off --set effects.refractions=off --set effects.ao=off \
    --out "$work/$name"
done
/usr/bin/python3 - "$work" "$here/data/paper_direction_expected.json" "$regen" <<'PY'
import json, os, sys
work, expected_path, regen = sys.argv[1], sys.argv[2], sys.argv[3] == "--regenerate"
scenes = {"small": "proc_room_12_1", "large": "proc_forest_100000_1"}
got = {}
for key, name in scenes.items():
    st = json.load(open(f"{work}/{name}/stats.json"))
    e = {"scene": st["scene"]["spec"] if "spec" in st["scene"] else name, "triangles": st["scene"]["triangles"],
         "hits_agree": st["hits_agree"]}
    for s in ("kd", "grug"):
        sc = st["schemes"][s]
        e[s] = {"rays": sc["rays"], "hits": sc["hits"], "traversal_reads": sc["reads"]["traversal"],
                "by_region": dict(sorted(sc["reads"]["by_region"].items()))}
    got[key] = e
bad = []
for key, e in got.items():
    if e["kd"]["rays"] != 64 * 64: bad.append(f"{key}: {e['kd']['rays']} rays, want 4096 primary rays only")
    if not e["hits_agree"]: bad.append(f"{key}: kd and GrUG hits disagree")
    r = e["grug"]["traversal_reads"] / max(1, e["kd"]["traversal_reads"])
    print(f"{key} ({e['triangles']} triangles): kd {e['kd']['traversal_reads']}, GrUG {e['grug']['traversal_reads']} traversal reads, GrUG/kd {r:.3f}")
    if key == "small" and not r > 1: bad.append(f"small scene: GrUG/kd = {r:.3f}, the paper has GrUG needing more reads")
    if key == "large" and not r < 1: bad.append(f"large scene: GrUG/kd = {r:.3f}, the paper has GrUG needing fewer reads")
if regen:
    with open(expected_path + ".tmp", "w") as f:
        json.dump(got, f, indent=2, sort_keys=True)
        f.write("\n")
    os.replace(expected_path + ".tmp", expected_path)
    print(f"wrote {expected_path}")
else:
    want = json.load(open(expected_path))
    def diff(a, b, path):
        if isinstance(a, dict) and isinstance(b, dict):
            for k in sorted(set(a) | set(b)):
                diff(a.get(k), b.get(k), f"{path}.{k}" if path else k)
        elif a != b:
            bad.append(f"{path}: {a} (want {b})")
    diff(got, want, "")
if bad:
    sys.exit("paper_direction:\n  " + "\n  ".join(bad))
print("ok: direction and every read count as pinned")
PY
