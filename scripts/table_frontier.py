#!/usr/bin/python3
"""Hash-table encodings (build.grug.table): memory against traversal reads.

For every scene, grid fit and encoding (direct, and each of --encodings) runs
`grugsim run --mode functional` on primary rays only (effects off, the interior views
of paper_figures.py), and writes:
  OUT/table_frontier.csv   one row per (scene, fit, encoding)
  OUT/table_frontier.md    Figure 5-form memory (table regions, total GrUG, kd) and
                           traversal reads per ray, each encoding against direct
The kd tree runs alone once per scene and fit (it depends on neither); every GrUG
run's hits file is compared with kd's byte for byte (so direct's and brick's are equal).
Example:
  scripts/table_frontier.py --grugsim build/release/platform/grugsim \\
      --scenes-dir ../shared/scenes --out /tmp/frontier --width 480 --height 270 --grid 512
"""
import argparse
import concurrent.futures as cf
import csv
import filecmp
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paper_figures import PRIMARY_ONLY, VIEWS  # noqa: E402  (the same rays as the paper figures)

MB = float(1 << 20)


def run(args, scene, fit, enc, brick, scheme, keep):
    out = os.path.join(keep, f"{scene}-{fit}-{enc}{brick or ''}-{scheme}")
    os.makedirs(out, exist_ok=True)
    hits = os.path.join(out, "hits.csv")
    cmd = [args.grugsim, "run", "--scene", os.path.join(args.scenes_dir, scene), "--scheme", scheme,
           "--mode", "functional", "--grid", str(args.grid), "--width", str(args.width), "--height",
           str(args.height), "--out", out, "--hits", hits, "-q",
           "--set", f"build.grug.grid_fit={fit}", "--set", f"build.grug.table={enc}"]
    if brick:
        cmd += ["--set", f"build.grug.table_brick={brick}"]
    cmd += PRIMARY_ONLY + VIEWS.get(scene, []) + (["--cache-dir", args.cache_dir] if args.cache_dir else [])
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}): {p.stderr.strip()}")
    with open(os.path.join(out, "stats.json")) as f:
        st = json.load(f)
    return st, hits, cmd


def row_of(scene, fit, enc, brick, st, kd, same_hits, cmd):
    gr = st["schemes"]["grug"]
    rays = gr["rays"]
    by = gr["reads"]["by_region"]
    gb = st["image"]["grug_build"]
    regions = st["image"]["regions"]
    table_regions = {k: v["bytes"] / MB for k, v in regions.items() if "table" in k and v["bytes"]}
    mem = st["memory_mb"]
    table_reads = sum(v for k, v in by.items() if "table" in k)
    return {
        "scene": scene, "fit": fit, "encoding": enc + (str(brick) if brick else ""),
        "cells": "x".join(str(c) for c in gb["cells"]), "rays": rays, "groups": gb["groups"],
        "table_mb": gb["table_mb"], "table_regions_mb": " + ".join(f"{k} {v:.2f}" for k, v in table_regions.items()),
        "table_blocks": gb.get("table_blocks", ""), "table_bricks": gb.get("table_bricks", ""),
        "grug_tree_mb": mem["grug_tree_mb"], "boundary_mb": mem["boundary_mb"], "grug_total_mb": mem["grug_total_mb"],
        "kd_tree_mb": mem["kd_tree_mb"],
        "table_reads_per_ray": table_reads / rays,
        "level2_reads_per_ray": by.get("table_cells", 0) / rays,
        "grug_reads_per_ray": gr["reads"]["traversal"] / rays,
        "kd_reads_per_ray": kd["reads"]["traversal"] / kd["rays"],
        "hits": gr["hits"], "same_hits_as_kd": same_hits,
        "command": " ".join(cmd),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grugsim", required=True)
    ap.add_argument("--scenes-dir", required=True)
    ap.add_argument("--scenes", default="stanford_bunny.glb,conference.glb")
    ap.add_argument("--fits", default="pow2,bounds")
    ap.add_argument("--encodings", default="brick4,brick8,brick16,brick_kd4,brick_kd8,brick_kd16",
                    help="compact encodings beside direct: brickB or brick_kdB (B cells per brick edge)")
    ap.add_argument("--grid", type=int, default=512)
    ap.add_argument("--width", type=int, default=480)
    ap.add_argument("--height", type=int, default=270)
    ap.add_argument("--cache-dir", default="")
    ap.add_argument("--out", required=True)
    ap.add_argument("-j", type=int, default=1)
    args = ap.parse_args()
    scenes = [s for s in args.scenes.split(",") if s]
    fits = [f for f in args.fits.split(",") if f]
    import re
    encodings = []
    for e in [e for e in args.encodings.split(",") if e]:
        m = re.fullmatch(r"(brick|brick_kd)(\d+)", e)
        if not m:
            sys.exit(f"table_frontier: bad encoding {e} (brickB or brick_kdB)")
        encodings.append((m.group(1), int(m.group(2))))
    os.makedirs(args.out, exist_ok=True)
    keep = tempfile.mkdtemp(prefix="grug-table-")
    rows = []

    def point(scene, fit):
        # kd alone (it depends on neither the fit nor the encoding), GrUG direct, then
        # each brick size; every GrUG hits file must equal kd's byte for byte.
        sk, khits, _ = run(args, scene, fit, "direct", None, "kd", keep)
        kd = sk["schemes"]["kd"]
        out = []
        for enc, b in [("direct", None)] + encodings:
            sb, bhits, bcmd = run(args, scene, fit, enc, b, "grug", keep)
            sb["memory_mb"]["kd_tree_mb"] = sk["memory_mb"]["kd_tree_mb"]
            out.append(row_of(scene, fit, enc, b, sb, kd, filecmp.cmp(khits, bhits, shallow=False), bcmd))
        return out

    with cf.ThreadPoolExecutor(max_workers=args.j) as ex:
        futs = [ex.submit(point, s, f) for s in scenes for f in fits]
        for f in futs:
            rows += f.result()
    with open(os.path.join(args.out, "table_frontier.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    lines = ["| scene | fit | cells | table | table regions (MiB) | table MiB | GrUG total MiB | kd MiB | "
             "table reads/ray | of them level 2 | GrUG trav. reads/ray | vs direct | kd reads/ray | hits = kd's |",
             "|---|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    direct = {(r["scene"], r["fit"]): r for r in rows if r["encoding"] == "direct"}
    for r in rows:
        d = direct[(r["scene"], r["fit"])]
        rel = r["grug_reads_per_ray"] / d["grug_reads_per_ray"] - 1.0
        lines.append(f"| {r['scene']} | {r['fit']} | {r['cells']} | {r['encoding']} | {r['table_regions_mb']} | "
                     f"{r['table_mb']:.2f} | {r['grug_total_mb']:.2f} | {r['kd_tree_mb']:.2f} | "
                     f"{r['table_reads_per_ray']:.3f} | {r['level2_reads_per_ray']:.3f} | "
                     f"{r['grug_reads_per_ray']:.3f} | {rel * 100:+.1f} % | {r['kd_reads_per_ray']:.3f} | "
                     f"{'yes' if r['same_hits_as_kd'] else 'NO'} |")
    with open(os.path.join(args.out, "table_frontier.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"runs kept in {keep}", file=sys.stderr)


if __name__ == "__main__":
    main()
