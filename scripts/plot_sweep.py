#!/usr/bin/python3
"""Plots a `grugsim sweep` results.csv.

Line plot: a stat against one axis, one line per value of a second axis
(--by KEY) or per scheme (--by scheme, with the stat named without its scheme
prefix, e.g. traversal_reads_per_ray). Heat map: --heat with --x and --y axes.

  plot_sweep.py DIR/results.csv --x build.grug.grid_cells --by workload.scene \\
      --stat grug.traversal_reads_per_ray --out reads.png
  plot_sweep.py DIR/results.csv --x build.grug.grid_cells --by scheme \\
      --stat traversal_reads_per_ray --logx
  plot_sweep.py DIR/results.csv --heat --x core.count --y table_memory.ports \\
      --stat grug.rays_per_second_modelled
Stacked bars: --energy draws, per scheme, the energy per ray by component (core,
GrUG unit, table memory, done buffer, cache, DRAM; the energy_*_per_ray_pj
columns) at each value of --x:
  plot_sweep.py DIR/results.csv --energy --x build.grug.grid_cells
Rows whose status is not "ok" are left out. Other axes must be fixed by the
sweep (or filtered with --where KEY=VALUE, repeatable).
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def num(s):
    try:
        return float(s)
    except ValueError:
        return None


def sort_key(v):
    n = num(v)
    return (0, n, "") if n is not None else (1, 0.0, v)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("--stat", help="results.csv column (scheme-less with --by scheme)")
    ap.add_argument("--energy", action="store_true", help="stacked bars of energy per ray by component, per scheme")
    ap.add_argument("--x", required=True, help="axis key on the x axis")
    ap.add_argument("--by", help="axis key with one line per value, or 'scheme'")
    ap.add_argument("--y", help="second axis key for --heat")
    ap.add_argument("--heat", action="store_true")
    ap.add_argument("--where", action="append", default=[], help="KEY=VALUE row filter")
    ap.add_argument("--logx", action="store_true")
    ap.add_argument("--logy", action="store_true")
    ap.add_argument("--title")
    ap.add_argument("--out", help="PNG (default: next to the CSV, named after the stat)")
    a = ap.parse_args()
    if a.energy:
        a.stat = a.stat or "energy_per_ray_pj"
    elif not a.stat:
        ap.error("--stat is required (or --energy)")

    with open(a.csv, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r.get("status", "ok") == "ok"]
    for w in a.where:
        k, _, v = w.partition("=")
        rows = [r for r in rows if r.get(k) == v]
    if not rows:
        sys.exit("plot_sweep: no finished rows")
    cols = rows[0].keys()
    for k in [a.x] + ([a.y] if a.heat else []) + ([a.by] if a.by and a.by != "scheme" else []):
        if k not in cols:
            sys.exit(f"plot_sweep: no column {k!r} (have: {', '.join(cols)})")
    out = a.out or os.path.join(os.path.dirname(os.path.abspath(a.csv)), a.stat.replace(".", "_") + ".png")
    if a.energy:
        return energy_bars(a, rows, cols, out)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))

    if a.heat:
        if a.stat not in cols:
            sys.exit(f"plot_sweep: no column {a.stat!r}")
        xs = sorted({r[a.x] for r in rows}, key=sort_key)
        ys = sorted({r[a.y] for r in rows}, key=sort_key)
        grid = [[float("nan")] * len(xs) for _ in ys]
        for r in rows:
            v = num(r[a.stat])
            if v is not None:
                grid[ys.index(r[a.y])][xs.index(r[a.x])] = v
        im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(len(xs)), xs)
        ax.set_yticks(range(len(ys)), ys)
        ax.set_xlabel(a.x)
        ax.set_ylabel(a.y)
        for yi, line in enumerate(grid):
            for xi, v in enumerate(line):
                if v == v:
                    ax.text(xi, yi, f"{v:.3g}", ha="center", va="center", color="w", fontsize=7)
        fig.colorbar(im, ax=ax, label=a.stat)
    else:
        series = {}
        if a.by == "scheme":
            schemes = sorted({c.split(".", 1)[0] for c in cols if c.endswith("." + a.stat)})
            if not schemes:
                sys.exit(f"plot_sweep: no column <scheme>.{a.stat}")
            for s in schemes:
                series[s] = [(r[a.x], num(r[f"{s}.{a.stat}"])) for r in rows]
        else:
            if a.stat not in cols:
                sys.exit(f"plot_sweep: no column {a.stat!r}")
            for r in rows:
                series.setdefault(r[a.by] if a.by else a.stat, []).append((r[a.x], num(r[a.stat])))
        for label in sorted(series, key=sort_key):
            pts = sorted(((x, y) for x, y in series[label] if y is not None), key=lambda p: sort_key(p[0]))
            xnum = all(num(x) is not None for x, _ in pts)
            ax.plot([num(x) if xnum else x for x, _ in pts], [y for _, y in pts], marker="o", label=label)
        ax.set_xlabel(a.x)
        ax.set_ylabel(a.stat)
        if a.logx:
            ax.set_xscale("log", base=2)
        if a.logy:
            ax.set_yscale("log")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    ax.set_title(a.title or os.path.basename(os.path.dirname(os.path.abspath(a.csv))))
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(out)


ENERGY_PARTS = ["core", "grug_unit", "table_memory", "done_buffer", "cache", "dram"]


def energy_bars(a, rows, cols, out):
    schemes = sorted({c.split(".", 1)[0] for c in cols if c.endswith(".energy_dram_per_ray_pj")})
    if not schemes:
        sys.exit("plot_sweep: no <scheme>.energy_*_per_ray_pj columns (a sweep by a grugsim with energy)")
    xs = sorted({r[a.x] for r in rows}, key=sort_key)
    fig, axes = plt.subplots(1, len(schemes), figsize=(4.2 * len(schemes) + 1.0, 4.4), sharey=True, squeeze=False)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, s in zip(axes[0], schemes):
        bottom = [0.0] * len(xs)
        for i, part in enumerate(ENERGY_PARTS):
            col = f"{s}.energy_{part}_per_ray_pj"
            if col not in cols:
                continue
            vals = [0.0] * len(xs)
            for r in rows:
                v = num(r[col])
                if v is not None:
                    vals[xs.index(r[a.x])] = v
            if not any(vals):
                continue
            ax.bar(range(len(xs)), vals, bottom=bottom, label=part, color=colors[i % len(colors)])
            bottom = [b + v for b, v in zip(bottom, vals)]
        ax.set_xticks(range(len(xs)), xs)
        ax.set_xlabel(a.x)
        ax.set_title(s)
        ax.grid(axis="y", alpha=0.3)
        if a.logy:
            ax.set_yscale("log")
    axes[0][0].set_ylabel("energy per ray (pJ)")
    seen = {}
    for ax in axes[0]:
        for h, l in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(l, h)
    labels = [p for p in ENERGY_PARTS if p in seen]
    axes[0][-1].legend([seen[p] for p in labels], labels, fontsize=8)
    fig.suptitle(a.title or os.path.basename(os.path.dirname(os.path.abspath(a.csv))))
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
