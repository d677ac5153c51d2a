#!/usr/bin/env bash
# Builds bench_functional in a release build, runs the build and functional benchmarks
# (median of 3 repetitions) and prints one table:
#   scene, triangles, build s, s/Mtri, kd Mrays/s, embree Mrays/s, embree/kd
#
#   bench/run_bench.sh [extra bench_functional flags, e.g. --benchmark_filter='conference']
#
# Environment: BUILD_DIR (default build/release, configured with the release preset when
# missing), JOBS (build parallelism, default 1: the benchmark machine should stay quiet),
# GRUG_SCENES_DIR (shared scenes; default ../shared/scenes next to the repository),
# GRUG_BENCH_RES=WxH (ray resolution, default 1920x1080). The raw Google Benchmark JSON is
# kept in $BUILD_DIR/bench_functional.json.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$repo/build/release}
jobs=${JOBS:-1}

if [ ! -f "$build/CMakeCache.txt" ]; then
    if [ "$build" = "$repo/build/release" ]; then
        (cd "$repo" && cmake --preset release)
    else
        cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
    fi
fi
btype=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build/CMakeCache.txt")
case "$btype" in
    Release|RelWithDebInfo) ;;
    *) echo "run_bench: $build is a '$btype' build; benchmarks need Release or RelWithDebInfo" >&2; exit 2 ;;
esac
cmake --build "$build" --target bench_functional -j "$jobs"

out=$build/bench_functional.json
"$build/bench/bench_functional" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
    --benchmark_out="$out" --benchmark_out_format=json "$@"

python3 - "$out" <<'PY'
import json, os, sys

with open(sys.argv[1]) as f:
    doc = json.load(f)
scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
rows, order = {}, []
for b in doc["benchmarks"]:
    if b.get("aggregate_name") != "median":
        continue
    kind, scene = b["run_name"].split("/")[:2]
    if scene not in rows:
        rows[scene] = {}
        order.append(scene)
    r = rows[scene]
    if kind == "BM_Build":
        r["tri"] = b.get("triangles")
        r["build"] = b["real_time"] * scale[b["time_unit"]]
        r["spm"] = b.get("s_per_Mtri")
    elif kind == "BM_Functional":
        r["kd"] = b.get("Mrays_per_s")
    elif kind == "BM_Embree":
        r["em"] = b.get("Mrays_per_s")

def f(v, spec):
    return format(v, spec) if v is not None else "-"

print()
print("medians of 3 repetitions; %s primary rays per traced scene" % os.environ.get("GRUG_BENCH_RES", "1920x1080"))
hdr = "%-16s %10s %9s %8s %11s %15s %10s" % ("scene", "triangles", "build s", "s/Mtri", "kd Mrays/s",
                                             "embree Mrays/s", "embree/kd")
print(hdr)
print("-" * len(hdr))
for s in order:
    r = rows[s]
    ratio = r["em"] / r["kd"] if r.get("kd") and r.get("em") else None
    print("%-16s %10s %9s %8s %11s %15s %10s" % (s, f(r.get("tri"), ".0f"), f(r.get("build"), ".3f"),
                                                f(r.get("spm"), ".2f"), f(r.get("kd"), ".3f"),
                                                f(r.get("em"), ".3f"), f(ratio, ".1f")))
PY
