#!/usr/bin/python3
"""Reproduce the paper's Figures 5 (memory) and 8 (traversal reads) on real scenes.

Runs `grugsim run --scheme both` for every scene and grid size (primary rays at the
paper's 1920x1080 by default; every point is its own process), then writes:
  OUT/figures.csv      one row per (scene, grid)
  OUT/figures.md       Markdown tables, ours beside the paper's published numbers
  OUT/fig8_reads.png   bar chart: traversal reads per ray, kd vs GrUG
  OUT/sah_sensitivity.md  with --sah-costs: memory and reads of both schemes at the
                       largest grid for each kd traversal cost K_T (build.kd.traversal_cost,
                       which also builds GrUG's per-group subtrees)
Example:
  scripts/paper_figures.py --grugsim build/release/platform/grugsim \
      --scenes-dir ../shared/scenes --out docs/paper -j 2
"""
import argparse
import concurrent.futures as cf
import csv
import json
import os
import subprocess
import sys
import tempfile

# Paper, Figure 5 (MB). Our stand-ins are named in PROVENANCE.md beside the scenes.
PAPER_FIG5 = {
    "Ulm Box": (492, 0.01, 0.01, 0.01, 512.00, 512.02),
    "Stanford Bunny": (69451, 1.34, 0.87, 1.41, 512.00, 514.28),
    "Fairy Forest": (172561, 2.66, 2.32, 1.02, 512.00, 515.34),
    "Cabin": (217903, 3.12, 2.88, 0.70, 512.00, 515.58),
    "Atrium": (559992, 9.30, 8.77, 1.61, 512.00, 522.38),
    "Conference": (987522, 8.54, 8.23, 0.93, 512.00, 521.17),
}
STAND_IN = {
    "cornell_box.glb": "Ulm Box",
    "stanford_bunny.glb": "Stanford Bunny",
    "sponza_dabrovic.glb": "Atrium",
    "conference.glb": "Conference",
}
# Interior views for architectural scenes without a camera (an outside view of a closed
# room only sees its walls, which says little about traversal). Others use the scene's
# camera (sponza) or automatic framing (objects).
VIEWS = {
    "conference.glb": ["--set", "workload.eye=1500,320,-150", "--set", "workload.look_at=-800,200,-150",
                       "--set", "workload.fov_deg=60"],
    "sibenik.glb": ["--set", "workload.eye=-17,-9,0", "--set", "workload.look_at=17,-5,0",
                    "--set", "workload.fov_deg=60"],
}
# The paper's figures count primary rays only: every secondary effect is off, whatever
# the scene's lights and materials call for (they are on by default and would average
# shadow and reflection rays into the reads per ray).
PRIMARY_ONLY = ["--set", "effects.shadows=off", "--set", "effects.reflections=off",
                "--set", "effects.refractions=off", "--set", "effects.ao=off"]
DEFAULT_SCENES = ["cornell_box.glb", "cornell_box_spheres.glb", "stanford_bunny.glb", "sponza_dabrovic.glb",
                  "sibenik.glb", "stanford_dragon_100k.glb", "conference.glb"]


def run_point(args, scene, grid, kt=None):
    extra = ["--set", f"build.kd.traversal_cost={kt}"] if kt is not None else []
    with tempfile.TemporaryDirectory(prefix="grug-fig-") as out:
        cmd = [args.grugsim, "run", "--scene", os.path.join(args.scenes_dir, scene), "--scheme", "both",
               "--grid", str(grid), "--width", str(args.width), "--height", str(args.height),
               "--out", out, "-q"] + PRIMARY_ONLY + extra + VIEWS.get(scene, []) + (["--cache-dir", args.cache_dir] if args.cache_dir else [])
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}): {p.stderr.strip()}")
        with open(os.path.join(out, "stats.json")) as f:
            st = json.load(f)
        with open(os.path.join(out, "timing.json")) as f:
            tm = json.load(f)
    kd, gr = st["schemes"]["kd"], st["schemes"]["grug"]
    rays = kd["rays"]
    if rays != args.width * args.height:
        raise RuntimeError(f"{scene}: {rays} rays traced, want {args.width * args.height} primary rays only")
    mem = st["memory_mb"]
    return {
        "scene": scene, "traversal_cost": kt if kt is not None else 15, "view": "interior" if scene in VIEWS else ("scene camera" if st["workload"]["camera"] not in ("auto", "") else "auto-framed"),
        "triangles": st["scene"]["triangles"], "grid": grid, "rays": rays,
        "hits": kd["hits"], "hits_agree": st["hits_agree"],
        "kd_reads": kd["reads"]["traversal"], "grug_reads": gr["reads"]["traversal"],
        "kd_reads_per_ray": kd["reads"]["traversal"] / rays, "grug_reads_per_ray": gr["reads"]["traversal"] / rays,
        "ratio": gr["reads"]["traversal"] / max(1, kd["reads"]["traversal"]),
        "kd_node_reads": kd["reads"]["by_region"].get("kd_nodes", 0),
        "kd_leaf_list_reads": kd["reads"]["by_region"].get("kd_leaf_lists", 0),
        "grug_node_reads": gr["reads"]["by_region"].get("grug_nodes", 0),
        "grug_leaf_list_reads": gr["reads"]["by_region"].get("grug_leaf_lists", 0),
        "grug_record_reads": gr["reads"]["by_region"].get("grug_records", 0),
        "grug_table_reads": gr["reads"]["by_region"].get("hash_table", 0),
        "groups_per_ray": gr["per_ray"]["groups_visited_mean"], "dda_steps_per_ray": gr["per_ray"]["dda_steps_mean"],
        "kd_tri_tests_per_ray": kd["per_ray"]["tri_tests_mean"], "grug_tri_tests_per_ray": gr["per_ray"]["tri_tests_mean"],
        "kd_tree_mb": mem["kd_tree_mb"], "grug_tree_mb": mem["grug_tree_mb"], "boundary_mb": mem["boundary_mb"],
        "hash_table_mb": mem["hash_table_mb"], "grug_total_mb": mem["grug_total_mb"],
        "groups": st["image"]["grug_build"]["groups"],
        "kd_wall_s": tm["schemes"]["kd"]["wall_seconds"], "grug_wall_s": tm["schemes"]["grug"]["wall_seconds"],
    }


def write_md(rows, args, path, commit):
    lines = []
    lines.append("# Paper Figures 5 and 8, reproduced\n")
    lines.append(f"Generated by `scripts/paper_figures.py --width {args.width} --height {args.height} "
                 f"--grids {args.grids}` at commit `{commit}`; primary rays, traversal reads only "
                 f"(triangle reads excluded, as in the paper).\n")
    lines.append("## Figure 5 form: memory (MB = 2^20 bytes)\n")
    lines.append("| scene | grid | polygons | kd-tree | GrUG tree | boundary | hash table | total | paper (stand-in for) |")
    lines.append("|---|---|---:|---:|---:|---:|---:|---:|---|")
    for r in rows:
        p = STAND_IN.get(r["scene"])
        paper = ""
        if p and r["grid"] == 512:
            v = PAPER_FIG5[p]
            paper = f"{p}: {v[0]} polys, kd {v[1]}, tree {v[2]}, bound {v[3]}, table {v[4]}, total {v[5]}"
        lines.append(f"| {r['scene']} | {r['grid']}^3 | {r['triangles']} | {r['kd_tree_mb']:.2f} | "
                     f"{r['grug_tree_mb']:.2f} | {r['boundary_mb']:.2f} | {r['hash_table_mb']:.2f} | "
                     f"{r['grug_total_mb']:.2f} | {paper} |")
    lines.append("\n## Figure 8 form: traversal reads\n")
    lines.append("| scene | view | grid | rays | hits | kd reads/ray | GrUG reads/ray | GrUG/kd | groups/ray | DDA steps/ray | hits agree |")
    lines.append("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---|")
    for r in rows:
        lines.append(f"| {r['scene']} | {r['view']} | {r['grid']}^3 | {r['rays']} | {r['hits']} | {r['kd_reads_per_ray']:.2f} | "
                     f"{r['grug_reads_per_ray']:.2f} | {r['ratio']:.3f} | {r['groups_per_ray']:.2f} | "
                     f"{r['dda_steps_per_ray']:.1f} | {'yes' if r['hits_agree'] else 'NO'} |")
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(path + ".tmp", path)


def write_sah_md(rows, args, path, commit, grid):
    lines = ["# Sensitivity of Figures 5 and 8 to the kd baseline's SAH traversal cost\n",
             f"Generated by `scripts/paper_figures.py --width {args.width} --height {args.height} "
             f"--grids {args.grids} --sah-costs {args.sah_costs}` at commit `{commit}`; {grid}^3 grid, "
             "primary rays, traversal reads only. K_T = `build.kd.traversal_cost` (K_I = 20); it builds "
             "the kd baseline and GrUG's per-group subtrees alike.\n",
             "| scene | K_T | kd-tree MB | GrUG tree MB | kd reads/ray | GrUG reads/ray | GrUG/kd | hits agree |",
             "|---|---:|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        lines.append(f"| {r['scene']} | {r['traversal_cost']:g} | {r['kd_tree_mb']:.2f} | {r['grug_tree_mb']:.2f} | "
                     f"{r['kd_reads_per_ray']:.2f} | {r['grug_reads_per_ray']:.2f} | {r['ratio']:.3f} | "
                     f"{'yes' if r['hits_agree'] else 'NO'} |")
    with open(path + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(path + ".tmp", path)


def plot(rows, path, grid):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not available: no plot", file=sys.stderr)
        return
    sel = [r for r in rows if r["grid"] == grid]
    if not sel:
        return
    names = [r["scene"].replace(".glb", "") for r in sel]
    x = range(len(sel))
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.bar([i - 0.2 for i in x], [r["kd_reads_per_ray"] for r in sel], 0.4, label="stack kd-tree")
    ax.bar([i + 0.2 for i in x], [r["grug_reads_per_ray"] for r in sel], 0.4, label=f"GrUG {grid}^3")
    for i, r in zip(x, sel):
        ax.text(i + 0.2, r["grug_reads_per_ray"], f"{r['ratio']:.2f}", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(list(x))
    ax.set_xticklabels(names, rotation=20, ha="right")
    ax.set_ylabel("traversal reads per primary ray")
    ax.set_title("Traversal memory reads (paper Fig. 8 form); labels: GrUG/kd")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path + ".tmp.png", dpi=110)
    os.replace(path + ".tmp.png", path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grugsim", required=True)
    ap.add_argument("--scenes-dir", required=True)
    ap.add_argument("--scenes", default=",".join(DEFAULT_SCENES))
    ap.add_argument("--grids", default="64,128,256,512")
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--cache-dir", default="")
    ap.add_argument("--out", required=True)
    ap.add_argument("--sah-costs", default="", help="e.g. 15,60: also write sah_sensitivity.md at the largest grid")
    ap.add_argument("--sah-only", action="store_true", help="with --sah-costs: skip the figures, write only the sensitivity table")
    ap.add_argument("-j", type=int, default=1)
    args = ap.parse_args()
    scenes = [s for s in args.scenes.split(",") if s]
    try:
        grids = [int(g) for g in args.grids.split(",")]
        costs = [float(k) for k in args.sah_costs.split(",") if k]
    except ValueError:
        ap.error(f"--grids and --sah-costs take numbers separated by commas, e.g. --grids 128,512 --sah-costs 15,60 "
                 f"(got --grids {args.grids!r} --sah-costs {args.sah_costs!r})")
    for s in scenes:
        if not os.path.exists(os.path.join(args.scenes_dir, s)):
            sys.exit(f"paper_figures: scene {s} not found in {args.scenes_dir}")
    os.makedirs(args.out, exist_ok=True)
    points = [] if args.sah_only else [(s, g, None) for s in scenes for g in grids]
    points += [(s, max(grids), k) for s in scenes for k in costs]
    rows = [None] * len(points)
    with cf.ThreadPoolExecutor(max_workers=args.j) as ex:
        futs = {ex.submit(run_point, args, s, g, k): i for i, (s, g, k) in enumerate(points)}
        for f in cf.as_completed(futs):
            i = futs[f]
            rows[i] = f.result()
            r = rows[i]
            print(f"{r['scene']:28s} {r['grid']:4d}^3  K_T {r['traversal_cost']:<4g} kd {r['kd_reads_per_ray']:7.2f}  grug {r['grug_reads_per_ray']:7.2f}"
                  f"  ratio {r['ratio']:.3f}  agree {r['hits_agree']}", flush=True)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                            cwd=os.path.dirname(os.path.abspath(__file__))).stdout.strip() or "unknown"
    sah = [r for r, (_, _, k) in zip(rows, points) if k is not None]
    rows = [r for r, (_, _, k) in zip(rows, points) if k is None]
    if sah:
        write_sah_md(sah, args, os.path.join(args.out, "sah_sensitivity.md"), commit, max(grids))
    if not rows:
        if not all(r["hits_agree"] for r in sah):
            sys.exit("paper_figures: some runs had disagreeing hits between kd and GrUG")
        return
    csv_path = os.path.join(args.out, "figures.csv")
    with open(csv_path + ".tmp", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    os.replace(csv_path + ".tmp", csv_path)
    write_md(rows, args, os.path.join(args.out, "figures.md"), commit)
    plot(rows, os.path.join(args.out, "fig8_reads.png"), max(grids))
    if not all(r["hits_agree"] for r in rows + sah):
        sys.exit("paper_figures: some runs had disagreeing hits between kd and GrUG")


if __name__ == "__main__":
    main()
