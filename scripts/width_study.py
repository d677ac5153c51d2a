#!/usr/bin/python3
"""The fixed-point width study: what numerical accuracy costs in hardware.

Runs bench/width_study (one process per scene, one after the other) and writes
docs/width-study.csv (every point), docs/width-study.png (the figure) and
docs/width-study.md (tables, where mismatches begin, how to reproduce). All three
are written atomically (temp file + rename).

  scripts/width_study.py [--exe PATH] [--scenes-dir DIR] [--out-dir DIR]
                         [--scenes proc:room:20000:1,stanford_bunny.glb]
                         [--bits 10,12,14,16,20,24,28,32] [--grids 8,64,512] [--margins 1,8]
                         [--proc-rays 5000] [--file-rays 1000] [--seed 1]
                         [--from-csv CSV]   (only re-render the docs from an earlier CSV)

Scenes that are not procedural specs are file names looked up in --scenes-dir
(default: ../shared/scenes next to the repository); absent ones are skipped with a
note in the report. Build the executable first:
  cmake -S . -B build/h-width -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
  ninja -j1 -C build/h-width width_study
The default study takes about 4 minutes on one core.
"""
import argparse
import csv
import glob
import io
import os
import shlex
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_SCENES = "proc:room:20000:1,stanford_bunny.glb"
DEFAULT_BITS, DEFAULT_GRIDS, DEFAULT_MARGINS = "10,12,14,16,20,24,28,32", "8,64,512", "1,8"
CLASSES = ["random", "adversarial", "plane", "corner", "grazing"]
# Measured at commit c6fbad2, before the grazing-ray slide (GrugTraversal::runDda, 0b61906):
# every mismatch was a grazing ray; N not listed had none (the room ran N = 10, 16, 24, 32).
HISTORY = [
    ["stanford_bunny.glb (1000)", "8^3", "10: 1, 14: 2, 16: 9, 20: 2; 0 at 12, 24, 28, 32"],
    ["stanford_bunny.glb (1000)", "64^3", "10: 4, 12: 2, 14: 3, 16: 8, 20: 4, 24: 7; 0 at 28, 32"],
    ["stanford_bunny.glb (1000)", "512^3", "10: 2, 12: 7, 14: 8, 16: 7, 20: 10, 24: 4; 0 at 28, 32"],
    ["proc:room:20000:1 (6000)", "8^3", "10: 4, 16: 8, 24: 1; 0 at 32"],
    ["proc:room:20000:1 (6000)", "64^3", "10: 6, 16: 6; 0 at 24, 32"],
    ["proc:room:20000:1 (6000)", "512^3", "10: 1, 16: 12, 24: 6; 0 at 32"],
]
# The same, per 1000 rays, for the figure: (scene, grid) -> {N: mismatches per 1000 rays}.
HISTORY_POINTS = {
    ("stanford_bunny.glb", 8): {10: 1, 12: 0, 14: 2, 16: 9, 20: 2, 24: 0, 28: 0, 32: 0},
    ("stanford_bunny.glb", 64): {10: 4, 12: 2, 14: 3, 16: 8, 20: 4, 24: 7, 28: 0, 32: 0},
    ("stanford_bunny.glb", 512): {10: 2, 12: 7, 14: 8, 16: 7, 20: 10, 24: 4, 28: 0, 32: 0},
    ("proc:room:20000:1", 8): {10: 4 / 6, 16: 8 / 6, 24: 1 / 6, 32: 0},
    ("proc:room:20000:1", 64): {10: 1, 16: 1, 24: 0, 32: 0},
    ("proc:room:20000:1", 512): {10: 1 / 6, 16: 2, 24: 1, 32: 0},
}


def write_atomic(path, data):
    """Writes bytes or text to path via a temp file in the same folder and a rename."""
    tmp = "%s.tmp.%d" % (path, os.getpid())
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(tmp, mode) as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def find_exe(explicit):
    if explicit:
        return explicit
    preferred = os.path.join(REPO, "build", "h-width", "bench", "width_study")
    if os.path.exists(preferred):
        return preferred
    found = sorted(glob.glob(os.path.join(REPO, "build", "*", "bench", "width_study")), key=os.path.getmtime)
    if found:
        return found[-1]
    sys.exit("width_study.py: no width_study executable; build it first (see --help)")


def rel(path):
    try:
        return os.path.relpath(path, REPO)
    except ValueError:
        return path


def run_scene(exe, spec, path, label, rays, a, log):
    """Runs the executable for one scene; returns (rows, stderr lines, command line)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "points.csv")
        cmd = [exe, "--scene", path, "--label", label, "--bits", a.bits, "--grids", a.grids, "--margins", a.margins,
               "--rays", str(rays), "--seed", str(a.seed), "--examples", "3", "--csv", out]
        shown = [rel(exe), "--scene", rel(path) if not spec.startswith("proc:") else spec] + cmd[3:-1] + ["OUT.csv"]
        print("width_study.py: " + " ".join(shlex.quote(c) for c in shown), file=sys.stderr, flush=True)
        proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
        lines = []
        for line in proc.stderr:
            lines.append(line.rstrip("\n"))
            if line.startswith("width_study:"):
                print(line, end="", file=log, flush=True)
        if proc.wait() != 0:
            sys.exit("width_study.py: %s failed (exit %d):\n%s" % (label, proc.returncode, "\n".join(lines[-20:])))
        with open(out) as f:
            rows = list(csv.DictReader(f))
    return rows, lines, " ".join(shlex.quote(c) for c in shown)


def num(r, k):
    v = r[k]
    return float(v) if any(c in v for c in ".e") else int(v)


def fmt(v, digits=3):
    if isinstance(v, int):
        return str(v)
    if v == 0:
        return "0"
    if abs(v) >= 1e5 or abs(v) < 1e-3:
        return "%.2g" % v
    return ("%." + str(digits) + "g") % v


def md_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def key(r):
    return (r["scene"], int(r["grid"]), int(r["bits"]), int(r["margin"]))


def plot(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenes = sorted({r["scene"] for r in rows}, key=lambda s: (not s.startswith("proc:"), s))
    grids = sorted({int(r["grid"]) for r in rows})
    colours = {g: c for g, c in zip(grids, ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"])}
    markers = {s: m for s, m in zip(scenes, ["o", "s", "^", "D"])}
    fig, ax = plt.subplots(2, 3, figsize=(16, 9.5))
    ax = ax.ravel()

    def series(scene, grid, margin, f):
        pts = sorted((int(r["bits"]), f(r)) for r in rows
                     if r["scene"] == scene and int(r["grid"]) == grid and int(r["margin"]) == margin)
        return [p[0] for p in pts], [p[1] for p in pts]

    margins = sorted({int(r["margin"]) for r in rows})
    big = max(margins)
    for s in scenes:
        for g in grids:
            lab = "%s, %d^3" % (s.split(":")[1] if s.startswith("proc:") else s.rsplit(".", 1)[0], g)
            for m in margins:
                ls = "-" if m == big else "--"
                x, y = series(s, g, m, lambda r: 1000.0 * int(r["mismatches"]) / int(r["rays"]))
                ax[0].plot(x, y, ls, color=colours[g], marker=markers[s], ms=4, label=lab if m == big else None)
                x, y = series(s, g, m, lambda r: float(r["trav_reads_per_ray"]))
                ax[4].plot(x, y, ls, color=colours[g], marker=markers[s], ms=4, label=lab if m == big else None)
            x, y = series(s, g, big, lambda r: 100.0 * (int(r["dda_mismatch_random"]) + int(r["dda_mismatch_adversarial"]))
                          / max(1, int(r["dda_rays"])))
            ax[1].plot(x, [max(v, 1e-3) for v in y], "-", color=colours[g], marker=markers[s], ms=4, label=lab)
            x, y = series(s, g, big, lambda r: float(r["dda_max_stray_units"]))
            ax[2].plot(x, [max(v, 1e-9) for v in y], "-", color=colours[g], marker=markers[s], ms=4, label=lab)
            x, y = series(s, g, big, lambda r: float(r["dda_max_tail_units"]) / float(2 ** (int(r["bits"]) - int(r["log2_grid"]))))
            ax[3].plot(x, [max(v, 1e-9) for v in y], "-", color=colours[g], marker=markers[s], ms=4, label=lab)
    first = True
    for (s, g), pts in HISTORY_POINTS.items():
        if s in scenes and g in colours:
            xs = sorted(pts)
            ax[0].plot(xs, [pts[b] for b in xs], ":", color=colours[g], marker=markers[s], ms=3, alpha=0.6,
                       label="before the grazing fix (c6fbad2)" if first else None)
            first = False
    ax[0].set_title("(a) hit mismatches vs brute force (closest)")
    ax[0].set_ylabel("mismatched rays per 1000")
    ax[1].set_title("(b) integer vs float DDA: walks that differ\n(random + adversarial rays; 0 drawn at 1e-3)")
    ax[1].set_ylabel("% of rays entering the grid")
    ax[1].set_yscale("log")
    ax[2].set_title("(c) interior stray: the margin the walk needs\n(0 drawn at 1e-9)")
    ax[2].set_ylabel("max distance, grid units")
    ax[2].set_yscale("log")
    for m in margins:
        ax[2].axhline(m, color="grey", lw=0.8, ls=":" if m != big else "-")
        ax[2].text(x[0] if x else 10, m * 1.15, "margin %d" % m, color="grey", fontsize=8)
    ax[3].set_title("(d) grid-exit tail: real ray inside the grid\nafter the quantised ray left")
    ax[3].set_ylabel("max tail, cells")
    ax[3].set_yscale("log")
    ax[4].set_title("(e) traversal reads per ray (margin %d solid, %s dashed)" %
                    (big, ",".join(str(m) for m in margins if m != big) or "-"))
    ax[4].set_ylabel("reads per ray (paper's count)")
    bits = sorted({int(r["bits"]) for r in rows})
    ax[5].plot(bits, [39 * b for b in bits], "k-", marker="o", ms=4, label="DDA datapath bits (39N)")
    ax[5].plot(bits, [3 * b for b in bits], "k--", marker="o", ms=4, label="tmax accumulator width (3N)")
    ax[5].set_title("(f) hardware-cost proxy")
    ax[5].set_ylabel("bits")
    ax[5].legend(fontsize=8)
    for a_ in ax:
        a_.set_xlabel("fixed-point bits N")
        a_.set_xticks(bits)
        a_.grid(alpha=0.3)
    ax[0].legend(fontsize=7, ncol=2)
    fig.suptitle("GrUG fixed-point width study (defaults: N = 24, margin 8)")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    write_atomic(path, buf.getvalue())


def report(rows, meta):
    by = {key(r): r for r in rows}
    scenes = sorted({r["scene"] for r in rows}, key=lambda s: (not s.startswith("proc:"), s))
    grids = sorted({int(r["grid"]) for r in rows})
    bits = sorted({int(r["bits"]) for r in rows})
    margins = sorted({int(r["margin"]) for r in rows})
    L = []
    w = L.append
    w("# Fixed-point width study: what numerical accuracy costs in hardware")
    w("")
    w("Generated by `scripts/width_study.py` from `bench/width_study.cpp`; data in "
      "[width-study.csv](width-study.csv), figure [width-study.png](width-study.png). "
      "Every number below is deterministic for the given seed.")
    w("")
    w("For each fixed-point width N (`build.grug.fixed_bits`), grid (cells per axis) and group margin "
      "(`build.grug.margin_units`, in grid units) the study builds the GrUG image, traces seeded rays through "
      "the functional GrUG traversal and compares every hit with brute force, and separately walks the "
      "integer DDA (`IntegerDda`, from the traversal's own quantised start point) against the float "
      "reference (`FloatDda`, on the unquantised ray) across the whole grid.")
    w("")
    w("## How to reproduce")
    w("")
    w("```")
    w("cmake -S . -B build/h-width -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo")
    w("ninja -j1 -C build/h-width width_study")
    w(meta["script_cmd"])
    w("```")
    w("")
    w("which ran (one after the other, %.0f s in all):" % meta["seconds"])
    w("")
    w("```")
    for c in meta["commands"]:
        w(c)
    w("```")
    w("")
    for note in meta["notes"]:
        w("- " + note)
    if meta["notes"]:
        w("")
    w("Rays per point (tmin 0, tmax inf): half **random** (origins in the scene box grown by 20 %, directions "
      "uniform on the sphere); one sixth **adversarial** (aimed exactly at vertices, edge midpoints and edge "
      "points, a quarter of them axis-aligned); one sixth built on the point's own grid: **plane** (in a cell "
      "plane, or along a cell edge line, with direction components exactly 0) and **corner** (through a cell "
      "corner); one sixth **grazing** (almost parallel to a face of the grid, slope 1e-7 .. 1e-1, towards a "
      "vertex within 2 units of that face).")
    w("")

    # ---- where mismatches begin
    w("## Where hit mismatches begin")
    w("")
    dflt = [r for r in rows if int(r["bits"]) == 24 and int(r["margin"]) == 8]
    total_d = sum(int(r["mismatches"]) for r in dflt)
    rays_d = sum(int(r["rays"]) for r in dflt)
    if dflt:
        if total_d == 0:
            w("**At the defaults (N = 24, margin 8) there are no mismatches** (%d rays over %d points)." %
              (rays_d, len(dflt)))
        else:
            cls = {c: sum(int(r["mismatch_" + c]) for r in dflt) for c in CLASSES}
            w("**At the defaults (N = 24, margin 8) there are %d mismatched closest hits in %d rays** (%s)." %
              (total_d, rays_d, ", ".join("%s %d" % (c, n) for c, n in cls.items() if n)))
    w("")
    rows_where = []
    for s in scenes:
        for g in grids:
            for m in margins:
                pts = [by[(s, g, b, m)] for b in bits if (s, g, b, m) in by]
                bad = [p for p in pts if int(p["mismatches"]) > 0]
                per_class = {}
                for p in bad:
                    for c in CLASSES:
                        if int(p["mismatch_" + c]):
                            per_class.setdefault(c, []).append(p["bits"])
                clean_from = None
                for p in sorted(pts, key=lambda p: -int(p["bits"])):
                    if int(p["mismatches"]) > 0:
                        break
                    clean_from = int(p["bits"])
                rows_where.append([s, "%d^3" % g, m,
                                   ", ".join("%s:%d" % (p["bits"], int(p["mismatches"])) for p in bad) or "none",
                                   "; ".join("%s at N=%s" % (c, ",".join(v)) for c, v in per_class.items()) or "-",
                                   "N >= %d" % clean_from if clean_from is not None else "never"])
    w(md_table(["scene", "grid", "margin", "mismatches (N:count)", "ray classes", "zero from"], rows_where))
    w("")
    nongrazing = sum(int(r["mismatches"]) - int(r["mismatch_grazing"]) for r in rows)
    grazing = sum(int(r["mismatch_grazing"]) for r in rows)
    anyh = sum(int(r["anyhit_mismatches"]) for r in rows)
    kd = sum(int(r["kd_mismatches"]) for r in rows)
    w("Over all %d points: %d mismatches from random, adversarial, plane and corner rays, %d from grazing rays; "
      "%d any-hit hit/miss disagreements; %d kd-baseline mismatches on the same rays." %
      (len(rows), nongrazing, grazing, anyh, kd))
    w("")
    max_stray = max(float(r["dda_max_stray_units"]) for r in rows)
    max_tail_cells = max(float(r["dda_max_tail_units"]) / 2 ** (int(r["bits"]) - int(r["log2_grid"])) for r in rows)
    w("### The margin, and the grid-exit tail")
    w("")
    w("Inside the grid the margin argument of docs/GRUG.md holds: the quantised ray (start floored to a unit, "
      "direction rounded to N bits) stays within 1 + 0.5 units of the real ray, so a real-ray point in a cell the "
      "integer DDA skips lies within 1.5 units of a cell it visits. Column `dda_max_stray_units` measures this "
      "directly; its largest value over the whole study is %s units, at every N (the bound is in units, not "
      "cells, so it does not grow as N shrinks). A margin of 2 units is therefore enough at any N, and margin 1 "
      "is exposed only to a triangle that lies wholly inside the 1 .. 1.5-unit sliver, which no ray of the "
      "study met." % fmt(max_stray))
    w("")
    w("Where the quantised ray leaves the grid the argument fails: a start-point error of up to 1.5 units "
      "normal to a face becomes 1.5 / slope units along the ray, so a ray grazing a face at slope s may see its "
      "quantised twin leave the grid up to 1.5 / s units before the real ray does, and no group along that "
      "tail would be visited. The margin cannot cover it (the tail runs along the face, not across it). Column "
      "`dda_max_tail_units` measures the tail of the raw DDA: up to %s cells here. " % fmt(max_tail_cells))
    if grazing:
        w("In this run the traversal still loses hits there (the `grazing` mismatches above): that is a traversal "
          "bug, not a width choice.")
    else:
        w("The traversal covers it since commit 0b61906: when the DDA leaves the grid while the real ray's "
          "crossing of that face lies in another cell of the layer, it slides along the face "
          "(`GrugTraversal::runDda`), and no grazing ray of this run loses its hit.")
    w("")
    w("Before that fix (measured at commit c6fbad2 with the same ray generator, margin 8) grazing rays lost hits "
      "at most widths up to 24 bits, on every grid, and at none at 28 or 32, because a unit, and with it the "
      "tail in world units, shrinks as 2^-N for the slopes sampled (1e-7 .. 1e-1):")
    w("")
    w(md_table(["scene (rays per point)", "grid", "mismatched rays by N (margin 8; margin 1 within 2 of these)"],
               HISTORY))
    w("")
    ex = [l for l in meta["examples"] if l.startswith("mismatch:") and " bits=24 " in l and " margin=8 " in l]
    if ex:
        w("Mismatches at the defaults, replayable (`%.9g`):")
        w("")
        w("```")
        for l in ex[:8]:
            w(l[len("mismatch: "):])
        w("```")
        w("")

    # ---- DDA accuracy
    w("## DDA accuracy: integer walk vs float reference")
    w("")
    w("Per (scene, grid, N); the DDA does not depend on the margin. *differ* = rays whose cell sequence differs "
      "from the float reference, as a share of the rays entering the grid, for the random and adversarial "
      "classes (precision) and for plane and corner rays (exact ties: a ray through a cell corner is a tie the "
      "integer DDA breaks by axis order and the float reference by rounding, so corner rays differ at any N). "
      "*extra steps* = integer minus float steps, mean per ray. *stray* = the largest distance (grid units) "
      "from a real-ray point in a skipped cell to the nearest visited cell while the quantised ray is inside "
      "the grid: the margin must exceed it. *tail* = rays whose real ray runs more than 8 units inside the "
      "grid after the quantised ray has left it.")
    w("")
    t = []
    for s in scenes:
        for g in grids:
            for b in bits:
                r = by.get((s, g, b, max(margins)))
                if not r:
                    continue
                n = max(1, int(r["dda_rays"]))
                prec = 100.0 * (int(r["dda_mismatch_random"]) + int(r["dda_mismatch_adversarial"])) / n
                ties = 100.0 * (int(r["dda_mismatch_plane"]) + int(r["dda_mismatch_corner"])) / n
                t.append([s, "%d^3" % g, b, 2 ** (b - int(r["log2_grid"])), "%.2f %%" % prec, "%.2f %%" % ties,
                          fmt(float(r["dda_extra_steps_mean"])), fmt(float(r["dda_max_stray_units"])),
                          r["dda_stray_over_1"], r["dda_tail_over_8"]])
    w(md_table(["scene", "grid", "N", "units/cell", "differ (random+adv)", "differ (plane+corner)",
                "extra steps", "stray (units)", "stray > 1", "tail > 8"], t))
    w("")

    # ---- cost
    w("## What each width costs")
    w("")
    ref_bits = 24 if 24 in bits else max(bits)
    w("Work per ray (all rays of the point, margin %d / margin %d) and the memory of the GrUG structure. At small "
      "N the margin is a large part of a cell (margin_cells), groups list more triangles and the walk does more "
      "work. Since correctness does not depend on N (above), N buys only this work and the DDA's agreement with "
      "the float walk. How far below the default N = %d can the width go before the work grows? The smallest N "
      "whose traversal reads per ray (margin %d) stay within 5 %% of those at N = %d for every N up to it:" %
      (max(margins), min(margins), ref_bits, max(margins), ref_bits))
    w("")
    neutral = []
    for s in scenes:
        for g in grids:
            ref = by.get((s, g, ref_bits, max(margins)))
            if not ref:
                continue
            base = float(ref["trav_reads_per_ray"])
            ok_from = ref_bits
            for b in sorted((b for b in bits if b <= ref_bits), reverse=True):
                r = by.get((s, g, b, max(margins)))
                if not r or float(r["trav_reads_per_ray"]) > 1.05 * base:
                    break
                ok_from = b
            r = by[(s, g, ok_from, max(margins))]
            neutral.append([s, "%d^3" % g, ok_from, "log2(grid) + %d" % (ok_from - (g.bit_length() - 1)),
                            fmt(float(r["margin_cells"])), fmt(float(r["trav_reads_per_ray"])), fmt(base),
                            "%d (%+.0f %% vs N = %d)" % (39 * ok_from, 100.0 * (ok_from - ref_bits) / ref_bits, ref_bits)])
    w(md_table(["scene", "grid", "smallest N", "", "margin_cells", "reads/ray", "reads/ray at N = %d" % ref_bits,
                "datapath bits"], neutral))
    w("")
    w("Below that, the margin becomes a sizeable part of a cell and the work climbs steeply (at N = log2(grid) + 1 "
      "the 8-unit margin spans 4 cells). Above it, reads per ray vary by a few per cent from point to point: the "
      "margin changes the group lists and so the subtree builds. On the room, whose walls lie exactly on grid "
      "faces, margin 8 costs 7 .. 15 % more reads than margin 1 at N = 24 and 32 (not at 28); the mechanism "
      "was not isolated.")
    w("")
    t = []
    for s in scenes:
        for g in grids:
            for b in bits:
                rs = [by.get((s, g, b, m)) for m in (max(margins), min(margins))]
                if not rs[0]:
                    continue
                two = lambda k: " / ".join(fmt(float(r[k])) for r in rs if r)
                t.append([s, "%d^3" % g, b, fmt(float(rs[0]["margin_cells"])), two("trav_reads_per_ray"),
                          two("tri_tests_per_ray"), two("groups_per_ray"), two("dda_steps_per_ray"),
                          fmt(float(rs[0]["kd_trav_reads_per_ray"])), "%.1f" % (int(rs[0]["grug_bytes"]) / 2 ** 20)])
    w(md_table(["scene", "grid", "N", "margin_cells", "reads/ray", "tri tests/ray", "groups/ray", "DDA steps/ray",
                "kd reads/ray", "GrUG MiB"], t))
    w("")
    w("Hardware-cost proxy of the DDA datapath (from `Dda.h`): start position and direction N bits per axis; "
      "tmax and delta per axis as exact integers on a common denominator, N + 2N bits; per step a 3-way minimum "
      "of tmax (2 comparators of 3N bits) and 3 adders of 3N bits; the hash index concatenates the top "
      "log2(grid) bits of each axis (3 log2(grid) bits, independent of N). `datapath_bits` = registers "
      "(3 positions, 3 directions, 3 tmax, 3 delta) + comparator and adder widths = 39N.")
    w("")
    t = [[b, b, b, 3 * b, "2 x %d" % (3 * b), "3 x %d" % (3 * b), 39 * b] for b in bits]
    w(md_table(["N", "position bits", "direction bits", "tmax/delta bits", "comparators", "adders", "datapath bits"], t))
    w("")
    w("Table index bits: " + ", ".join("%d for %d^3" % (3 * (g.bit_length() - 1), g) for g in grids) + ".")
    w("")

    # ---- all points
    w("## All points")
    w("")
    t = []
    for r in sorted(rows, key=lambda r: (scenes.index(r["scene"]), int(r["grid"]), int(r["bits"]), int(r["margin"]))):
        t.append([r["scene"], "%d^3" % int(r["grid"]), r["bits"], r["margin"], r["rays"], r["mismatches"],
                  r["mismatch_grazing"], r["anyhit_mismatches"], r["dda_mismatch_rays"], fmt(float(r["dda_max_stray_units"])),
                  fmt(float(r["trav_reads_per_ray"])), fmt(float(r["tri_tests_per_ray"])), r["datapath_bits"],
                  r["index_bits"]])
    w(md_table(["scene", "grid", "N", "margin", "rays", "mismatches", "of which grazing", "any-hit", "DDA differ",
                "stray", "reads/ray", "tri tests/ray", "datapath bits", "index bits"], t))
    w("")
    w("## CSV columns")
    w("")
    w("`mismatches`, `mismatch_<class>`: closest hits that differ from brute force (sameHit: triangle and t). "
      "`anyhit_mismatches`: any-hit queries whose hit/miss differs. `kd_mismatches`: the kd baseline on the "
      "same rays. `rays_in_grid`: rays that made at least one read. `dda_*`: the DDA comparison (rays walked, "
      "rays whose walks differ, by class, `dda_start_disagree` = rays whose start point this study computed "
      "differently from the kernel (must be 0), `dda_start_outside` = walks from a start point just outside the "
      "grid (the widened clip admits rays that pass within rounding of it; no stray or tail is measured), integer and float steps summed, their difference summed, mean "
      "and largest, `dda_max_stray_units`, `dda_stray_over_1`, `dda_max_tail_units`, `dda_tail_over_8`). "
      "`groups_per_ray`, `hash_lookups_per_ray`, `dda_steps_per_ray`, `trav_reads_per_ray` (the paper's count: "
      "everything but triangles), `reads_per_ray`, `tri_tests_per_ray`: GrUG work per ray over all rays; "
      "`kd_*`: the kd baseline. `groups`, `mean_tris_per_group`, `table_bytes`, `grug_bytes`: the structure. "
      "`pos_bits` .. `datapath_bits`, `index_bits`: the hardware proxy above. `build_s`, `run_s`: wall time "
      "(not deterministic).")
    w("")
    return "\n".join(L)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe")
    ap.add_argument("--scenes-dir", default=os.path.join(REPO, "..", "shared", "scenes"))
    ap.add_argument("--out-dir", default=os.path.join(REPO, "docs"))
    ap.add_argument("--scenes", default=DEFAULT_SCENES)
    ap.add_argument("--bits", default=DEFAULT_BITS)
    ap.add_argument("--grids", default=DEFAULT_GRIDS)
    ap.add_argument("--margins", default=DEFAULT_MARGINS)
    ap.add_argument("--proc-rays", type=int, default=5000, help="rays per point on procedural scenes")
    ap.add_argument("--file-rays", type=int, default=1000,
                    help="rays per point on scene files (brute force on the bunny is 69k tests per ray)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--from-csv", help="re-render the docs from this CSV instead of running")
    a = ap.parse_args()

    os.makedirs(a.out_dir, exist_ok=True)
    csv_path = os.path.join(a.out_dir, "width-study.csv")
    script_cmd = "scripts/width_study.py"
    default_scenes_dir = os.path.join(REPO, "..", "shared", "scenes")
    if os.path.abspath(a.scenes_dir) != os.path.abspath(default_scenes_dir):
        script_cmd += " --scenes-dir %s" % shlex.quote(rel(os.path.abspath(a.scenes_dir)))
    for flag, val, dflt in [("--scenes", a.scenes, DEFAULT_SCENES), ("--bits", a.bits, DEFAULT_BITS),
                            ("--grids", a.grids, DEFAULT_GRIDS), ("--margins", a.margins, DEFAULT_MARGINS),
                            ("--proc-rays", a.proc_rays, 5000), ("--file-rays", a.file_rays, 1000),
                            ("--seed", a.seed, 1)]:
        if val != dflt:
            script_cmd += " %s %s" % (flag, val)
    meta = {"commands": [], "notes": [], "examples": [], "seconds": 0.0, "script_cmd": script_cmd}
    t0 = time.time()
    if a.from_csv:
        with open(a.from_csv) as f:
            rows = list(csv.DictReader(f))
        meta["notes"].append("Re-rendered from an earlier CSV; replayable mismatch lines are not included.")
    else:
        exe = find_exe(a.exe)
        rows = []
        header = None
        for spec in [s for s in a.scenes.split(",") if s]:
            if spec.startswith("proc:"):
                path, label, rays = spec, spec, a.proc_rays
            else:
                path = os.path.join(a.scenes_dir, spec)
                label, rays = spec, a.file_rays
                if not os.path.exists(path):
                    meta["notes"].append("Skipped %s: not found in %s." % (spec, rel(os.path.abspath(a.scenes_dir))))
                    print("width_study.py: skipping %s (not found in %s)" % (spec, a.scenes_dir), file=sys.stderr)
                    continue
            got, lines, cmd = run_scene(exe, spec, path, label, rays, a, sys.stderr)
            rows += got
            meta["commands"].append(cmd)
            meta["examples"] += [l for l in lines if l.startswith(("mismatch:", "dda-"))]
        meta["seconds"] = time.time() - t0
        if not rows:
            sys.exit("width_study.py: no scene ran")
    header = list(rows[0].keys())
    out = io.StringIO()
    wr = csv.DictWriter(out, fieldnames=header, lineterminator="\n")
    wr.writeheader()
    wr.writerows(rows)
    if not a.from_csv or os.path.abspath(a.from_csv) != os.path.abspath(csv_path):
        write_atomic(csv_path, out.getvalue())
    plot(rows, os.path.join(a.out_dir, "width-study.png"))
    write_atomic(os.path.join(a.out_dir, "width-study.md"), report(rows, meta))
    print("width_study.py: wrote %s, width-study.png, width-study.md (%d points)" % (rel(csv_path), len(rows)),
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
