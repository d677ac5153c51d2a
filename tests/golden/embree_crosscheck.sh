#!/usr/bin/env bash
# Cross-checks grugsim's kd-tree hits against Intel Embree on one shared scene:
# gen_rays (mixed camera + random rays) -> grugsim run --rays -> embree_check.
# Passes only when embree_check finds no unexplained disagreement (it exits 0).
#
#   embree_crosscheck.sh --grugsim G --gen-rays R --embree-check E --scenes-dir D
#                        --scene NAME.glb --work DIR [--n 20000] [--seed 1]
#
# $GRUG_SCENES_DIR, when set, overrides --scenes-dir (as it does for the C++ tests).
# A missing scenes folder or scene skips the test (exit 77) unless CI=true, where it fails.
set -euo pipefail

n=20000
seed=1
grugsim= genrays= check= scenes= scene= work=
while [ $# -gt 0 ]; do
    case "$1" in
        --grugsim) grugsim=$2 ;;
        --gen-rays) genrays=$2 ;;
        --embree-check) check=$2 ;;
        --scenes-dir) scenes=$2 ;;
        --scene) scene=$2 ;;
        --work) work=$2 ;;
        --n) n=$2 ;;
        --seed) seed=$2 ;;
        *) echo "embree_crosscheck: unknown argument '$1'" >&2; exit 2 ;;
    esac
    shift 2
done
for v in grugsim genrays check scene work; do
    if [ -z "${!v}" ]; then echo "embree_crosscheck: missing --${v}" >&2; exit 2; fi
done
scenes=${GRUG_SCENES_DIR:-$scenes}

if [ -z "$scenes" ] || [ ! -f "$scenes/$scene" ]; then
    if [ "${CI:-}" = "true" ]; then
        echo "FAIL: CI=true but shared scene '$scene' is missing from '${scenes:-<unset>}'"
        exit 1
    fi
    echo "SKIP: shared scene '$scene' not found in '${scenes:-<unset>}' (set GRUG_SCENES_DIR)"
    exit 77
fi

mkdir -p "$work"
stem=${scene%.*}
rays=$work/$stem.rays.csv
hits=$work/$stem.hits_kd.csv
report=$work/$stem.embree.json

"$genrays" --scene "$scenes/$scene" --out "$rays" --n "$n" --seed "$seed" --kind mixed
"$grugsim" run --scene "$scenes/$scene" --rays "$rays" --hits "$hits" --scheme both --cache-dir none -q
rc=0
"$check" --scene "$scenes/$scene" --rays "$rays" --hits "$hits" --report "$report" --show 20 || rc=$?
case $rc in
    0) echo "PASS: $scene: no unexplained disagreements with Embree (report $report)" ;;
    1) echo "FAIL: $scene: unexplained disagreements with Embree (cases above; report $report)" ;;
    *) echo "FAIL: $scene: embree_check exited with $rc" ;;
esac
[ "$rc" -eq 0 ]
