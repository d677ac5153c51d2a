#!/usr/bin/env bash
# Golden test of the whole program on a tiny procedural scene (proc:room:2000:1):
#   1. camera mode (64x48) twice: stats.json must be byte-identical (determinism), and a
#      curated set of its values must match data/tiny_stats_expected.json within the
#      tolerances listed in CURATED below (whole logs and files are never compared);
#   2. --rays mode with the committed data/tiny_rays.csv: HITS.csv must equal the
#      committed data/tiny_hits_kd.csv byte for byte;
# Both runs trace kd and GrUG (--scheme both): a ray on which they disagree makes
# grugsim exit 3, and hits_agree is a curated value, so either scheme breaking fails.
#   3. with --gen-rays: the committed hits, and the camera run's hits, must equal the
#      brute-force oracle's (gen_rays --brute-hits), so the golden files stay oracle-made.
#
# Regenerate the golden files (only when a change of numbers is intended and understood),
# from the repository root, with a fresh build:
#   bash tests/golden/golden_tiny.sh --regenerate --grugsim build/release/platform/grugsim \
#        --gen-rays build/release/bench/gen_rays --data tests/golden/data --work /tmp/golden_tiny
# It writes the rays with gen_rays, the hits with the brute-force oracle, refuses to go
# on unless grugsim's kd hits equal the oracle's, and only then records the stats.
set -euo pipefail

SCENE=proc:room:2000:1
grugsim= genrays= data= work= regen=0
while [ $# -gt 0 ]; do
    case "$1" in
        --grugsim) grugsim=$2; shift 2 ;;
        --gen-rays) genrays=$2; shift 2 ;;
        --data) data=$2; shift 2 ;;
        --work) work=$2; shift 2 ;;
        --regenerate) regen=1; shift ;;
        *) echo "golden_tiny: unknown argument '$1'" >&2; exit 2 ;;
    esac
done
if [ -z "$grugsim" ] || [ -z "$data" ] || [ -z "$work" ]; then
    echo "golden_tiny: --grugsim, --data and --work are required" >&2
    exit 2
fi
if [ "$regen" = 1 ] && [ -z "$genrays" ]; then
    echo "golden_tiny: --regenerate needs --gen-rays (the golden hits come from the brute-force oracle)" >&2
    exit 2
fi
rm -rf "$work"
mkdir -p "$work"

# Curated stats: dotted path in stats.json, then "exact" or a relative tolerance.
# Counts that define correctness (rays, hits) are exact; read and operation counts may
# drift slightly with harmless builder changes, so they get a stated margin.
CURATED='
schema_version                        exact
scene.triangles                       exact
scene.content_hash                    exact
workload.rays                         exact
hits_agree                            exact
schemes.kd.rays                       exact
schemes.kd.valid_rays                 exact
schemes.kd.hits                       exact
schemes.kd.reads.traversal            0.02
schemes.kd.reads.total                0.02
schemes.kd.ops.tri_tests              0.02
schemes.kd.ops.node_visits            0.02
schemes.kd.per_ray.traversal_reads.mean 0.02
schemes.grug.rays                     exact
schemes.grug.hits                     exact
schemes.grug.reads.traversal          0.02
schemes.grug.reads.total              0.02
schemes.grug.ops.dda_steps            0.02
'

# stats.py record|check MODE STATS.json EXPECTED.json: one section per mode (camera, rays).
stats_py() {
    CURATED="$CURATED" python3 - "$@" <<'PY'
import json, os, sys

action, mode, stats_path, expected_path = sys.argv[1:5]
curated = [l.split() for l in os.environ["CURATED"].strip().splitlines()]
with open(stats_path) as f:
    stats = json.load(f)

def get(path):
    v = stats
    for k in path.split("."):
        if not isinstance(v, dict) or k not in v:
            return None
        v = v[k]
    return v

if action == "record":
    try:
        with open(expected_path) as f:
            expected = json.load(f)
    except FileNotFoundError:
        expected = {}
    expected["_comment"] = "Curated stats.json values for tests/golden/golden_tiny.sh; regenerate with its --regenerate."
    expected[mode] = {p: {"value": get(p), "tol": tol} for p, tol in curated}
    with open(expected_path + ".tmp", "w") as f:
        json.dump(expected, f, indent=2, sort_keys=True)
        f.write("\n")
    os.replace(expected_path + ".tmp", expected_path)
    sys.exit(0)

with open(expected_path) as f:
    expected = json.load(f)[mode]
bad = 0
for path, tol in curated:
    if path not in expected:
        print("  FAIL %-42s not in %s (new curated value? regenerate)" % (path, expected_path))
        bad += 1
        continue
    want = expected[path]["value"]
    got = get(path)
    if tol == "exact":
        ok = got == want
        note = "exact"
    else:
        rel = float(tol)
        ok = isinstance(got, (int, float)) and not isinstance(got, bool) and abs(got - want) <= rel * abs(want)
        note = "within %g%%" % (rel * 100)
    print("  %-4s %-42s got %-14s want %-14s (%s)" % ("ok" if ok else "FAIL", path, got, want, note))
    bad += not ok
if bad:
    print("golden_tiny: %d curated %s-mode stats differ from %s" % (bad, mode, expected_path))
sys.exit(1 if bad else 0)
PY
}

# This golden fixes primary-ray figures: the scene's secondary rays are switched off
# (golden_modes covers the effects).
PRIMARY_ONLY=(--set effects.shadows=off --set effects.reflections=off --set effects.refractions=off)
camera_run() { # camera_run OUTDIR [extra args]
    local out=$1
    shift
    "$grugsim" run --scene "$SCENE" --width 64 --height 48 --scheme both --out "$out" --cache-dir none -q \
        "${PRIMARY_ONLY[@]}" "$@"
}
rays_run() { # rays_run OUTDIR
    "$grugsim" run --scene "$SCENE" --rays "$data/tiny_rays.csv" --hits "$1/hits.csv" --scheme both --out "$1" \
        --cache-dir none -q "${PRIMARY_ONLY[@]}"
}

if [ "$regen" = 1 ]; then
    mkdir -p "$data"
    # ~200 mixed rays, then hand-made edge cases. The ray from (0,1.5,0) first hits a
    # wall at t = 4 exactly: tmax 3.5 cuts it short, tmax 4 keeps it (closed interval).
    # (0,0,0) lies on the floor (a hit at t = 0). Then a tmin beyond tmax, a zero
    # direction and a NaN origin, which are invalid and must miss.
    "$genrays" --scene "$SCENE" --out "$work/rays.csv" --n 200 --seed 1 --kind mixed
    {
        cat "$work/rays.csv"
        echo "0,1.5,0,1,0.25,0.125,0,3.5"
        echo "0,1.5,0,1,0.25,0.125,0,4"
        echo "0,0,0,1,0.25,0.125,0,inf"
        echo "0,1.5,0,1,0,0,2,1"
        echo "0,1.5,0,0,0,0,0,inf"
        echo "nan,1.5,0,1,0,0,0,inf"
    } > "$data/tiny_rays.csv"
    "$genrays" --brute-hits "$data/tiny_hits_kd.csv" --scene "$SCENE" --rays "$data/tiny_rays.csv"
    rays_run "$work/rays"
    if ! cmp -s "$work/rays/hits.csv" "$data/tiny_hits_kd.csv"; then
        echo "golden_tiny: grugsim's kd hits differ from the brute-force oracle; not recording stats:" >&2
        diff "$data/tiny_hits_kd.csv" "$work/rays/hits.csv" | head -20 >&2
        exit 1
    fi
    camera_run "$work/cam" --hits "$work/cam/hits.csv"
    "$genrays" --scene "$SCENE" --out "$work/cam_rays.csv" --kind camera --width 64 --height 48
    "$genrays" --brute-hits "$work/cam_brute.csv" --scene "$SCENE" --rays "$work/cam_rays.csv"
    if ! cmp -s "$work/cam/hits.csv" "$work/cam_brute.csv"; then
        echo "golden_tiny: camera-mode kd hits differ from the brute-force oracle; not recording stats" >&2
        exit 1
    fi
    rm -f "$data/tiny_stats_expected.json"
    stats_py record camera "$work/cam/stats.json" "$data/tiny_stats_expected.json"
    stats_py record rays "$work/rays/stats.json" "$data/tiny_stats_expected.json"
    echo "golden_tiny: regenerated $data/tiny_rays.csv, tiny_hits_kd.csv, tiny_stats_expected.json"
    exit 0
fi

fail=0

echo "== camera mode, run twice (determinism + curated stats)"
camera_run "$work/cam1" --hits "$work/cam1/hits.csv"
camera_run "$work/cam2"
if cmp -s "$work/cam1/stats.json" "$work/cam2/stats.json"; then
    echo "  ok   stats.json byte-identical across two runs"
else
    echo "  FAIL stats.json differs between two identical runs:"
    diff "$work/cam1/stats.json" "$work/cam2/stats.json" | head -20 || true
    fail=1
fi
stats_py check camera "$work/cam1/stats.json" "$data/tiny_stats_expected.json" || fail=1

echo "== --rays mode with the committed rays"
rays_run "$work/rays"
if cmp -s "$work/rays/hits.csv" "$data/tiny_hits_kd.csv"; then
    echo "  ok   HITS.csv equals $data/tiny_hits_kd.csv ($(($(wc -l < "$data/tiny_hits_kd.csv") - 1)) rays)"
else
    echo "  FAIL HITS.csv differs from $data/tiny_hits_kd.csv (expected < > got):"
    diff "$data/tiny_hits_kd.csv" "$work/rays/hits.csv" | head -20 || true
    fail=1
fi
stats_py check rays "$work/rays/stats.json" "$data/tiny_stats_expected.json" || fail=1

if [ -n "$genrays" ]; then
    echo "== brute-force oracle"
    "$genrays" --brute-hits "$work/brute.csv" --scene "$SCENE" --rays "$data/tiny_rays.csv" > /dev/null
    if cmp -s "$work/brute.csv" "$data/tiny_hits_kd.csv"; then
        echo "  ok   committed hits equal the oracle's"
    else
        echo "  FAIL committed hits differ from the oracle's (scene generator or intersection test changed?):"
        diff "$data/tiny_hits_kd.csv" "$work/brute.csv" | head -20 || true
        fail=1
    fi
    "$genrays" --scene "$SCENE" --out "$work/cam_rays.csv" --kind camera --width 64 --height 48 > /dev/null
    "$genrays" --brute-hits "$work/cam_brute.csv" --scene "$SCENE" --rays "$work/cam_rays.csv" > /dev/null
    if cmp -s "$work/cam1/hits.csv" "$work/cam_brute.csv"; then
        echo "  ok   camera-mode hits equal the oracle's"
    else
        echo "  FAIL camera-mode hits differ from the oracle's:"
        diff "$work/cam_brute.csv" "$work/cam1/hits.csv" | head -20 || true
        fail=1
    fi
else
    echo "== brute-force oracle: skipped (no --gen-rays)"
fi

if [ "$fail" = 0 ]; then echo "PASS: golden_tiny"; else echo "FAIL: golden_tiny"; fi
exit "$fail"
