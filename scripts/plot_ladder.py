#!/usr/bin/python3
"""Plot a fidelity ladder: error of total cycles against wall time per rung, with the
Pareto frontier (no other rung is both faster and more accurate) marked.
Usage: scripts/plot_ladder.py LADDER_DIR   (reads ladder.json, writes ladder.png)"""
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

d = sys.argv[1]
lad = json.load(open(os.path.join(d, "ladder.json")))
fig, ax = plt.subplots(figsize=(8, 5))
for scheme, marker in (("kd", "o"), ("grug", "s")):
    pts = [(r["wall_seconds"], 100 * r["error"]["total_cycles"], r["rung"]) for r in lad["rungs"]
           if r["scheme"] == scheme and "error" in r]
    if not pts:
        continue
    ax.scatter([p[0] for p in pts], [max(p[1], 0.05) for p in pts], marker=marker, label=scheme)
    for w, e, name in pts:
        ax.annotate(name, (w, max(e, 0.05)), fontsize=7, xytext=(3, 3), textcoords="offset points")
    front = []
    for p in sorted(pts):
        if not front or p[1] < front[-1][1]:
            front.append(p)
    ax.step([p[0] for p in front], [max(p[1], 0.05) for p in front], where="post", linestyle="--", alpha=0.6,
            label=f"{scheme} Pareto frontier")
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlabel("wall time (s)")
ax.set_ylabel("error of total cycles vs at reference (%)")
ax.set_title(f"Fidelity ladder: {lad['scene']} ({int(lad['rays'])} rays)")
ax.legend(fontsize=8)
fig.tight_layout()
tmp = os.path.join(d, "ladder.tmp.png")
fig.savefig(tmp, dpi=110)
os.replace(tmp, os.path.join(d, "ladder.png"))
