#!/usr/bin/env bash
# What a run must not keep silent about, through the real binary with stderr a file
# (as in a batch log): progress lines at run.progress_interval_s (none with -q),
# invalid input rays counted by reason (stats.json, summary, warning), a scene
# without triangles, and a scene outside the supported coordinate range (a warning
# naming the range; none inside it). Usage: run_warnings.sh GRUGSIM WORK_DIR
set -uo pipefail
grugsim=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
fails=0
fail() { echo "FAIL: $1"; [ -f "${2:-}" ] && cat "$2"; fails=$((fails+1)); }
py() { /usr/bin/python3 - "$@"; }

# Progress reaches a non-terminal stderr as plain lines: done/total, rate, ETA. (Both
# schemes trace each chunk of rays in turn, so one line counts both: "tracing kd+grug".)
"$grugsim" run --cache-dir none --width 96 --height 96 --set run.progress_interval_s=0.001 \
  > "$work/p.out" 2> "$work/p.err" || fail "functional run" "$work/p.err"
if grep -qE '^tracing (kd|grug|kd\+grug): [0-9]+/[0-9]+ rays \([0-9.]+%\), [0-9.]+ [kMG]?rays/s, (ETA [0-9hms?]+|done in [0-9hms]+)$' "$work/p.err" \
   && ! grep -q $'\r' "$work/p.err"; then echo "ok: functional progress lines"; else fail "no plain progress lines" "$work/p.err"; fi
"$grugsim" run --cache-dir none --mode lt --width 64 --height 64 --set run.progress_interval_s=0.001 \
  > "$work/t.out" 2> "$work/t.err" || fail "lt run" "$work/t.err"
grep -qE '^simulating( kd| grug)?: [0-9]+/[0-9]+ rays .*rays/s, ' "$work/t.err" && echo "ok: timed progress lines" \
  || fail "no timed progress lines" "$work/t.err"
"$grugsim" run -q --cache-dir none --width 96 --height 96 --set run.progress_interval_s=0.001 \
  > "$work/q.out" 2> "$work/q.err" || fail "quiet run" "$work/q.err"
if [ -s "$work/q.err" ] || [ -s "$work/q.out" ]; then fail "-q printed something" "$work/q.err"; else echo "ok: -q is silent"; fi

# Invalid input rays: counted by reason, in stats.json, the summary and a warning.
cat > "$work/rays.csv" <<'CSV'
ox,oy,oz,dx,dy,dz,tmin,tmax
0,2,3,0,0,-1,0,inf
nan,0,0,1,0,0,0,inf
0,0,0,0,nan,1,0,inf
0,0,0,0,0,0,0,inf
0,0,0,inf,0,0,0,1
0,0,0,1,0,0,-1,inf
0,0,0,1,0,0,5,1
0,0,0,1,0,0,0,nan
CSV
"$grugsim" run --cache-dir none --rays "$work/rays.csv" --out "$work/r" > "$work/r.out" 2> "$work/r.err" \
  || fail "rays run" "$work/r.err"
py "$work/r/stats.json" <<'PY' && echo "ok: invalid rays by reason in stats.json" || fail "stats.json invalid_rays"
import json, sys
j = json.load(open(sys.argv[1]))
want = {"nan": 3, "infinite": 1, "zero_direction": 1, "negative_tmin": 1, "tmin_above_tmax": 1}
assert j["workload"]["invalid_rays"] == want, j["workload"]["invalid_rays"]
assert any("7 input rays" in w and "3 nan" in w for w in j["warnings"]), j["warnings"]
assert all(s["valid_rays"] <= s["rays"] for s in j["schemes"].values())
PY
grep -qF "invalid input rays (traced as misses): 3 nan, 1 infinite, 1 zero_direction, 1 negative_tmin, 1 tmin_above_tmax" \
  "$work/r.out" && echo "ok: invalid rays in the summary" || fail "summary lacks the invalid rays" "$work/r.out"
grep -qF "grugsim: warning: 7 input rays of $work/rays.csv are not valid and traced as misses" "$work/r.err" \
  && echo "ok: invalid rays warning" || fail "no invalid-rays warning" "$work/r.err"

# Scenes: none, too large, too small, and at the ends of the range (no warning).
echo '{"asset": {"version": "2.0"}, "scenes": [{"nodes": []}], "scene": 0}' > "$work/empty.gltf"
py "$work" <<'PY'
import base64, json, struct, sys
def box(path, s):
    v = [(x * s, y * s, z * s) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = [p for a, b, c, d in faces for p in (v[a], v[b], v[c], v[a], v[c], v[d])]
    pos = struct.pack("<%df" % (3 * len(tris)), *[x for p in tris for x in p])
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
           "materials": [{"pbrMetallicRoughness": {"metallicFactor": 0.0}}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(tris), "type": "VEC3",
                          "min": [-s] * 3, "max": [s] * 3}],
           "bufferViews": [{"buffer": 0, "byteLength": len(pos)}],
           "buffers": [{"byteLength": len(pos), "uri": "data:application/octet-stream;base64," + base64.b64encode(pos).decode()}]}
    open(path, "w").write(json.dumps(doc))
w = sys.argv[1]
box(w + "/big.gltf", 1e13)
box(w + "/small.gltf", 1e-20)
box(w + "/unit.gltf", 1.0)
box(w + "/upper_end.gltf", 2.0 ** 39)
box(w + "/lower_end.gltf", 2.0 ** -31)  # a side of 2^-30
PY
for s in empty big small unit upper_end lower_end; do
  "$grugsim" run -q --cache-dir none --width 8 --height 8 --scene "$work/$s.gltf" --out "$work/$s" \
    > "$work/$s.out" 2> "$work/$s.err" || fail "$s run" "$work/$s.err"
done
grep -qF "grugsim: warning: scene $work/empty.gltf has no triangles: every ray misses" "$work/empty.err" \
  && echo "ok: empty scene warns" || fail "empty scene does not warn" "$work/empty.err"
for s in big small; do
  grep -qF "the supported range is |coordinate| <= 2^39 (5.5e+11) and a bounding box of at least 2^-30" "$work/$s.err" \
    && echo "ok: $s scene warns with the range" || fail "$s scene does not warn" "$work/$s.err"
done
for s in unit upper_end lower_end; do
  [ -s "$work/$s.err" ] && fail "$s scene warns" "$work/$s.err" || echo "ok: $s scene has no warning"
done
py "$work" <<'PY' && echo "ok: scene warnings in stats.json; both ends hit" || fail "stats.json scene warnings or hits at the ends"
import json, sys
w = sys.argv[1]
load = lambda s: json.load(open(f"{w}/{s}/stats.json"))
assert load("empty")["warnings"] == ["scene " + w + "/empty.gltf has no triangles: every ray misses"], load("empty")["warnings"]
for s in ("big", "small"):
    assert any("supported range" in x for x in load(s)["warnings"]), load(s)["warnings"]
unit = load("unit")["schemes"]["kd"]["hits"]
assert unit > 0
for s in ("upper_end", "lower_end"):
    j = load(s)
    assert j["warnings"] == [], j["warnings"]
    # An 8x8 frame of a closed box seen from outside: the same hits as the unit box.
    assert j["schemes"]["kd"]["hits"] == j["schemes"]["grug"]["hits"] == unit and j["hits_agree"], (s, j["schemes"])
PY
[ $fails -eq 0 ] || { echo "run_warnings: $fails failures"; exit 1; }
echo "run_warnings: ok"
