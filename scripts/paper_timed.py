#!/usr/bin/python3
"""The timed reproduction: GrUG against the stack kd-tree in time, energy and area.

Runs `grugsim run --scheme both` on configs/paper-2009.toml (30 cores at 1296 MHz,
GDDR3, the 512^3 hash table in DRAM, no table cache) for every scene, in `--mode lt`
(the timing study's mode) and, beside it, `--mode at` (the reference) as the check;
primary rays only and the interior views of scripts/paper_figures.py, as in the
paper's comparisons. Then writes OUT/TIMED.md (and OUT/timed.csv, OUT/timed_edp.png
when matplotlib is there) with, per scene and scheme: cycles per ray, modelled rays/s,
DRAM bandwidth and share of peak, the DDA time hidden behind intersection, on-chip and
DRAM energy per ray, Mrays/J, energy-delay product, and the GrUG hardware's area.

Also (every figure in TIMED.md comes from a run this script makes or reads):
  "The queue that looked wrong": conference.glb in its default (outside) view, GrUG,
    AT at 480x270 with dram.backlog = shared and per_channel, and LT beside them,
    with per-channel and per-bank DRAM figures;
  --sweep DIR: the results of `grugsim sweep configs/sweeps/grug_in_time.toml --out DIR`.

Example (about 15 minutes on a 2-core machine at 480x270):
  scripts/paper_timed.py --grugsim build/release/platform/grugsim --scenes-dir ../shared/scenes \\
      --width 480 --height 270 --sweep /tmp/grug_in_time --out docs/paper -j 2
"""
import argparse
import concurrent.futures as cf
import csv
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paper_figures import DEFAULT_SCENES, PRIMARY_ONLY, VIEWS  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)


def run(args, scene, mode, width, height, scheme="both", extra=(), view=True, primary=True):
    with tempfile.TemporaryDirectory(prefix="grug-timed-") as out:
        cmd = [args.grugsim, "run", "--config", args.config, "--scene", os.path.join(args.scenes_dir, scene),
               "--scheme", scheme, "--mode", mode, "--width", str(width), "--height", str(height), "--out", out, "-q",
               "-j", "1"]  # its own pool runs points at once; each scheme's wall time is its own
        cmd += (PRIMARY_ONLY if primary else []) + (VIEWS.get(scene, []) if view else []) + list(extra)
        if args.cache_dir:
            cmd += ["--cache-dir", args.cache_dir]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}): {p.stderr.strip()[-800:]}")
        with open(os.path.join(out, "stats.json")) as f:
            st = json.load(f)
        with open(os.path.join(out, "timing.json")) as f:
            tm = json.load(f)
    return st, tm


def figures(st, tm, scheme):
    s = st["schemes"][scheme]
    t = s["timed"]
    e = s["energy"]
    d = t["dram"]
    rays = s["rays"]
    cores = st["config"]["core"]["count"]
    sim_ns = t["simulated_ns"]
    e_ray_nj = e["per_ray_pj"]["total"] * 1e-3
    t_ray_ns = sim_ns / rays
    return {
        "rays": rays, "hits": s["hits"],
        "cycles_per_ray": t["cycles_per_ray_mean"],                 # a ray's latency, issue to retire
        "core_cycles_per_ray": t["total_cycles"] * cores / rays,    # throughput cost: cores x frame / rays
        "total_cycles": t["total_cycles"],
        "mrays_per_s": t["rays_per_second_modelled"] * 1e-6,
        "dram_gbps": d["bandwidth_gbps"], "dram_pct_peak": d["percent_of_peak"],
        "dram_bus": d["controller"]["data_bus_utilisation"],
        "dram_latency_ns": d["latency"]["mean_ns"],
        "hidden": t["overlap"]["hidden_fraction"] if "overlap" in t else None,
        "onchip_nj": e["per_ray_pj"]["on_chip"] * 1e-3, "dram_nj": e["per_ray_pj"]["dram"] * 1e-3,
        "total_nj": e_ray_nj, "mrays_per_j": e["mrays_per_joule"],
        "edp": e_ray_nj * t_ray_ns,                                 # nJ x ns per ray: (E/ray) x (T/ray)
        "area_mm2": s["area"]["total_mm2"],
        "wall_s": tm["schemes"][scheme]["wall_seconds"],
    }


def scene_point(args, scene, mode, width, height):
    st, tm = run(args, scene, mode, width, height)
    if not st["hits_agree"]:
        raise RuntimeError(f"{scene} {mode}: kd and GrUG hits disagree")
    if st["schemes"]["kd"]["rays"] != width * height:
        raise RuntimeError(f"{scene}: {st['schemes']['kd']['rays']} rays traced, want {width * height} primary rays")
    return {"scene": scene, "mode": mode, "width": width, "height": height, "triangles": st["scene"]["triangles"],
            "kd": figures(st, tm, "kd"), "grug": figures(st, tm, "grug"),
            "area": st["schemes"]["grug"]["area"], "config": st["config"]}


def queue_point(args, label, mode, extra):
    st, tm = run(args, "conference.glb", mode, 480, 270, scheme="grug", extra=extra, view=False, primary=False)
    g = st["schemes"]["grug"]
    t = g["timed"]
    return {"label": label, "mode": mode, "extra": " ".join(extra), "total_cycles": t["total_cycles"],
            "cycles_per_ray": t["cycles_per_ray_mean"], "dram": t["dram"],
            "table_wait_ns": t["table_memory"]["wait"]["mean_ns"], "rays": g["rays"],
            "table_bytes": g["bytes"].get("by_region", {}).get("hash_table") if isinstance(g.get("bytes"), dict) else None}


def f(x, spec):
    return "—" if x is None else format(x, spec)


def ratio(a, b):
    return a / b if b else float("nan")


def write_csv(rows, path):
    keys = ["scene", "mode", "width", "height", "scheme"] + list(rows[0]["kd"].keys())
    with open(path + ".tmp", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for r in rows:
            for sc in ("kd", "grug"):
                w.writerow([r["scene"], r["mode"], r["width"], r["height"], sc] + [r[sc][k] for k in keys[5:]])
    os.replace(path + ".tmp", path)


def plot(rows, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("paper_timed: matplotlib not available: no plot", file=sys.stderr)
        return False
    sel = [r for r in rows if r["mode"] == "lt"]
    names = [r["scene"].replace(".glb", "") for r in sel]
    x = range(len(sel))
    fig, axs = plt.subplots(1, 3, figsize=(13, 4))
    for ax, key, label in zip(axs, ("core_cycles_per_ray", "total_nj", "edp"),
                              ("time: GrUG/kd core-cycles per ray", "energy: GrUG/kd nJ per ray",
                               "EDP: GrUG/kd (E/ray x T/ray)")):
        vals = [ratio(r["grug"][key], r["kd"][key]) for r in sel]
        ax.bar(list(x), vals, color=["tab:green" if v < 1 else "tab:red" for v in vals])
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_xticks(list(x))
        ax.set_xticklabels(names, rotation=30, ha="right", fontsize=8)
        ax.set_title(label, fontsize=9)
        for i, v in zip(x, vals):
            ax.text(i, v, f"{v:.2f}", ha="center", va="bottom", fontsize=7)
    fig.suptitle("GrUG against kd on paper-2009 (LT); below 1 = GrUG better", fontsize=10)
    fig.tight_layout()
    fig.savefig(path + ".tmp.png", dpi=100)
    os.replace(path + ".tmp.png", path)
    return True


def sweep_rows(d):
    with open(os.path.join(d, "results.csv")) as fh:
        res = list(csv.DictReader(fh))
    axes = [k for k in res[0].keys() if k not in ("id", "status") and "." in k and not k.startswith(("kd.", "grug."))
            and k not in ("grug_total_mb", "hash_table_mb")]
    rows = []
    for r in res:
        if r["status"] != "ok":
            continue
        with open(os.path.join(d, "points", r["id"], "stats.json")) as fh:
            st = json.load(fh)
        with open(os.path.join(d, "points", r["id"], "timing.json")) as fh:
            tm = json.load(fh)
        rows.append({"axes": {a: r[a] for a in axes}, "kd": figures(st, tm, "kd"), "grug": figures(st, tm, "grug"),
                     "table_mb": st["memory_mb"]["hash_table_mb"], "area": st["schemes"]["grug"]["area"]})
    return axes, rows


def write_md(args, rows, queue, sweep, commit, plotted, path):
    L = []
    lt_res = f"{args.width}x{args.height}"
    full = args.width == 1920 and args.height == 1080
    L.append("# GrUG in time: the timed reproduction\n")
    L.append(f"Generated by `scripts/paper_timed.py`, runs at commit `{commit}` (working tree "
             f"{'clean' if args.clean else 'with uncommitted changes'})"
             + (f"; this page rewritten from their saved results (`--reuse`) at `{args.now_commit}`" if args.reuse else "")
             + ":\n")
    L.append("```sh")
    L.append(f"scripts/paper_timed.py --grugsim {args.grugsim_shown} --scenes-dir {args.scenes_dir_shown} "
             f"--width {args.width} --height {args.height} --at-width {args.at_width} --at-height {args.at_height}"
             + (f" --sweep {args.sweep}" if args.sweep else "") + " --out OUT -j 2")
    if args.reuse:
        L.append(f"scripts/paper_timed.py ... --reuse OUT/timed_runs.json --sweep {args.sweep or '-'} "
                 f"--note {args.note or '-'} --sweep-note {args.sweep_note_path or '-'} --out {args.out}   # this page")
    L.append("```\n")
    L.append(f"Machine: `{os.path.relpath(args.config, REPO)}` (30 cores at 1296 MHz, 8 rays in flight each, "
             "8-channel GDDR3 at 140.8 GB/s peak, the 512^3 hash table in DRAM behind no table cache). Every run is "
             "`grugsim run --scheme both`, **primary rays only** (every effect off, as `paper_figures.py` does for "
             "the paper's comparisons), the interior views of `paper_figures.py` for conference and sibenik. "
             f"LT (`--mode lt`, q = 100 ns) at **{lt_res}**" +
             ("" if full else " (not the paper's 1920x1080: a full-HD LT run of every interior scene was too slow "
              "for this 2-core machine's budget; `--width 1920 --height 1080` runs it)") +
             f"; AT (`--mode at`, the reference) at {args.at_width}x{args.at_height} beside it as the check. "
             "Every run checks that kd and GrUG return identical hits (all did).\n")
    L.append("Definitions: *cycles/ray* is a ray's latency from issue to retirement (`timed.cycles_per_ray_mean`); "
             "*core-cycles/ray* is the throughput cost, total cycles x cores / rays; *Mrays/s* at the config's "
             "clock (`rays_per_second_modelled`); *hidden* is the share of DDA busy time concurrent with the same "
             "ray's intersection (`overlap.hidden_fraction`); energies per ray from `schemes.*.energy.per_ray_pj` "
             "(on chip: CACTI-class 45 nm estimates; DRAM: the IDD method, docs/ENERGY.md); *EDP* = energy per ray x "
             "time per ray (simulated time / rays), in nJ·ns (its GrUG/kd ratio is the frame's EDP ratio); *area* "
             "is the GrUG hardware (`schemes.grug.area.total_mm2`: 30 units and done buffers; kd adds none).\n")
    for mode in ("lt", "at"):
        sel = [r for r in rows if r["mode"] == mode]
        if not sel:
            continue
        res = f"{sel[0]['width']}x{sel[0]['height']}"
        L.append(f"## {mode.upper()} at {res}\n")
        L.append("| scene | scheme | cycles/ray | core-cycles/ray | Mrays/s | DRAM GB/s | % of peak | DDA hidden | "
                 "on-chip nJ/ray | DRAM nJ/ray | Mrays/J | EDP nJ·ns | area mm² |")
        L.append("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for r in sel:
            for sc in ("kd", "grug"):
                x = r[sc]
                L.append(f"| {r['scene'].replace('.glb', '')} | {sc} | {x['cycles_per_ray']:.0f} | "
                         f"{x['core_cycles_per_ray']:.0f} | {x['mrays_per_s']:.1f} | {x['dram_gbps']:.2f} | "
                         f"{x['dram_pct_peak']:.1f} | {f(x['hidden'], '.2f')} | {x['onchip_nj']:.2f} | "
                         f"{x['dram_nj']:.1f} | {x['mrays_per_j']:.2f} | {x['edp']:.1f} | "
                         f"{x['area_mm2']:.2f} |")
        L.append("")
        L.append(f"GrUG / kd ({mode.upper()}): below 1 GrUG is better.\n")
        L.append("| scene | triangles | time (core-cycles/ray) | on-chip energy | DRAM energy | total energy | EDP | "
                 "DRAM bytes |")
        L.append("|---|---:|---:|---:|---:|---:|---:|---:|")
        for r in sel:
            k, g = r["kd"], r["grug"]
            L.append(f"| {r['scene'].replace('.glb', '')} | {r['triangles']} | "
                     f"{ratio(g['core_cycles_per_ray'], k['core_cycles_per_ray']):.2f} | "
                     f"{ratio(g['onchip_nj'], k['onchip_nj']):.2f} | {ratio(g['dram_nj'], k['dram_nj']):.2f} | "
                     f"{ratio(g['total_nj'], k['total_nj']):.2f} | {ratio(g['edp'], k['edp']):.2f} | "
                     f"{ratio(g['dram_gbps'] * g['total_cycles'], k['dram_gbps'] * k['total_cycles']):.2f} |")
        L.append("")
    lt = [r for r in rows if r["mode"] == "lt"]
    at = {r["scene"]: r for r in rows if r["mode"] == "at"}
    if lt and at and lt[0]["width"] == args.at_width and lt[0]["height"] == args.at_height:
        L.append("## LT against AT (same frames)\n")
        L.append("| scene | kd cycles LT/AT | GrUG cycles LT/AT | kd energy LT/AT | GrUG energy LT/AT | "
                 "GrUG/kd time, LT | GrUG/kd time, AT |")
        L.append("|---|---:|---:|---:|---:|---:|---:|")
        for r in lt:
            a = at.get(r["scene"])
            if not a:
                continue
            L.append(f"| {r['scene'].replace('.glb', '')} | {ratio(r['kd']['total_cycles'], a['kd']['total_cycles']):.3f} | "
                     f"{ratio(r['grug']['total_cycles'], a['grug']['total_cycles']):.3f} | "
                     f"{ratio(r['kd']['total_nj'], a['kd']['total_nj']):.3f} | "
                     f"{ratio(r['grug']['total_nj'], a['grug']['total_nj']):.3f} | "
                     f"{ratio(r['grug']['core_cycles_per_ray'], r['kd']['core_cycles_per_ray']):.2f} | "
                     f"{ratio(a['grug']['core_cycles_per_ray'], a['kd']['core_cycles_per_ray']):.2f} |")
        L.append("")
    # The verdict, from the LT rows (AT where there is no LT).
    base = lt or list(at.values())
    if base:
        L.append("## Where GrUG wins, by how much, at what cost\n")
        area = base[0]["area"]
        units = area["grug_units"]
        wins = {k: [] for k in ("core_cycles_per_ray", "total_nj", "edp")}
        for r in base:
            for k in wins:
                q = ratio(r["grug"][k], r["kd"][k])
                wins[k].append((r["scene"].replace(".glb", ""), q))
        names = {"core_cycles_per_ray": "time (core-cycles per ray)", "total_nj": "energy per ray",
                 "edp": "energy-delay product"}
        for k, lst in wins.items():
            won = [(s, q) for s, q in lst if q < 1]
            lost = [(s, q) for s, q in lst if q >= 1]
            txt = (", ".join(f"{s} {100 * (1 - q):.0f} % lower" for s, q in won) or "on no scene")
            L.append(f"- **{names[k]}**: GrUG wins on {txt}" +
                     (f"; loses on {', '.join(f'{s} ({q:.2f}x)' for s, q in lost)}" if lost else "") + ".")
        L.append(f"- **Hardware cost**: {area['total_mm2']:.2f} mm² of GrUG hardware (45 nm, CACTI-class): "
                 f"{units['count']} units of {units['mm2_each']:.3f} mm² and {area['done_buffers']['count']} done "
                 f"buffers of {area['done_buffers']['mm2_each']:.3f} mm²; the table itself is "
                 f"{base[0]['config']['build']['grug']['grid_cells']}^3 x 4 B of DRAM (512 MiB), no SRAM.")
        L.append("")
        L.append(args.verdict_note)
        L.append("")
    if plotted:
        L.append("![GrUG/kd in time, energy and EDP](timed_edp.png)\n")
    if queue:
        L.extend(queue_md(queue))
    if sweep:
        L.extend(sweep_md(args, *sweep))
    with open(path + ".tmp", "w") as fh:
        fh.write("\n".join(L) + "\n")
    os.replace(path + ".tmp", path)


def queue_md(q):
    L = ["## The queue that looked wrong\n",
         "The symptom (issue 13, item 5): conference.glb at 480x270 in AT on paper-2009, GrUG, in its default "
         "(outside) view: the DRAM's `queue_mean` ~220 with 240 requests possible in flight (30 cores x 8 rays), "
         "while the data bus is ~7 % busy and table lookups wait over a microsecond. Commands (shadows etc. at their "
         "defaults; the scene has no lights or mirrors, so these are primary rays):\n", "```sh"]
    for r in q:
        L.append(f"grugsim run --config configs/paper-2009.toml --scene ../shared/scenes/conference.glb --scheme grug "
                 f"--mode {r['mode']} --width 480 --height 270 {r['extra']}".rstrip())
    L.append("```\n")
    L.append("| run | total cycles | cycles/ray | DRAM `queue_mean` | backlog mean | backlog wait ns | controller "
             "latency ns | latency from arrival ns | data bus busy | row hits | table wait ns |")
    L.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in q:
        d = r["dram"]
        b = d.get("backlog", {})
        L.append(f"| {r['label']} | {r['total_cycles']} | {r['cycles_per_ray']:.0f} | {d['queue_mean']:.1f} | "
                 f"{f(b.get('mean'), '.1f')} | {f(b.get('wait_mean_ns'), '.0f')} | "
                 f"{d['controller']['mean_latency_ns']:.0f} | {d['latency']['mean_ns']:.0f} | "
                 f"{100 * d['controller']['data_bus_utilisation']:.1f} % | "
                 f"{100 * d['controller']['row_hit_rate']:.0f} % | {r['table_wait_ns']:.0f} |")
    L.append("")
    L.append("Per channel (`dram.channels[]`), AT:\n")
    at = [r for r in q if r["mode"] == "at"]
    L.append("| channel | bursts | row hits | " + " | ".join(
        f"{r['label']}: bus busy, queue mean, backlog mean, backlog wait ns" for r in at) + " |")
    L.append("|---:|---:|---:|" + "---|" * len(at))
    for c in range(len(at[0]["dram"]["channels"])):
        ch0 = at[-1]["dram"]["channels"][c]
        cells = []
        for r in at:
            ch = r["dram"]["channels"][c]
            cells.append(f"{100 * ch['data_bus_utilisation']:.1f} %, {ch['queue_mean']:.1f}, "
                         f"{ch['backlog']['mean']:.1f}, {ch['backlog']['wait_mean_ns']:.0f}")
        L.append(f"| {c} | {ch0['bursts']} | {100 * ch0['row_hit_rate']:.0f} % | " + " | ".join(cells) + " |")
    L.append("")
    bk = at[-1]["dram"]["banks"]
    tbl_total = sum(h["by_region"].get("hash_table", 0) for h in bk["hottest"])
    L.append(f"The hottest banks (`dram.banks.hottest`; {bk['count']} banks, the hottest carries "
             f"{bk['max_over_mean']:.1f}x the mean bank's bursts; counted at arrival, the same in every run above):\n")
    L.append("| channel | bank | bursts | share | hash-table bursts | other regions |")
    L.append("|---:|---:|---:|---:|---:|---|")
    for h in bk["hottest"]:
        rg = dict(h["by_region"])
        t = rg.pop("hash_table", 0)
        top = max(rg.items(), key=lambda kv: kv[1]) if rg else ("", 0)
        L.append(f"| {h['channel']} | {h['bank']} | {h['bursts']} | {100 * h['share']:.1f} % | {t} | "
                 f"most {top[0]} ({top[1]}) |")
    L.append("")
    shared = next((r for r in at if "shared" in r["extra"]), None)
    per = next((r for r in at if "shared" not in r["extra"]), None)
    ltr = next((r for r in q if r["mode"] == "lt"), None)
    L.append("**Finding.** Both, and they are separable:\n")
    if shared and per:
        L.append(f"- **Hardware: a table hot spot.** The hash table's entries are 4 bytes with z fastest, so one "
                 f"z-column of 512 cells is 2 KiB, exactly the interleave period of `rarocobgbach` on this device "
                 f"(32 B bursts x 8 channels x 8 banks): an entry's channel and bank depend only on its cell's z "
                 f"(with the table's base 2 KiB-aligned, channel = (z / 8) mod 8 and bank = (z / 64) mod 8). The "
                 f"hottest bank, channel 7 bank 7, is z = 504..511, the grid's last cells along z: consistent with "
                 f"the outside view's rays entering the grid through that face, so that one bank takes the lookups "
                 f"of a whole face, at a low row-hit rate (successive x are rows apart). That bank is busy with row cycles "
                 f"(tRAS + tRP per miss) while the other 63 and the data bus idle: requests pile up behind it "
                 f"whatever the controller does. This is what the address mapping and the table layout would do in "
                 f"hardware; the remedy is a mapping that spreads a face's entries (the verdict above measures one on "
                 f"the bunny) or a table layout that does, not a model fix.")
        L.append(f"- **Model artifact: head of line.** With the one shared backlog (`dram.backlog = \"shared\"`, "
                 f"the only one before this change) every request behind a channel-7 request waited, whatever its "
                 f"channel: backlog waits on every channel, {shared['total_cycles']} cycles. With a backlog per "
                 f"channel (`per_channel`, the new default: a request is split into one piece per channel, as a "
                 f"crossbar splits it over partitions, and each channel admits in arrival order) the other channels' "
                 f"backlogs empty and the frame takes {per['total_cycles']} cycles "
                 f"({100 * (per['total_cycles'] / shared['total_cycles'] - 1):+.1f} %). `queue_mean` barely moves "
                 f"({shared['dram']['queue_mean']:.0f} -> {per['dram']['queue_mean']:.0f}): almost every ray's "
                 f"request really is waiting, for the hot bank.")
    if ltr and per and shared:
        L.append(f"- **LT agrees with the fixed AT.** LT books each channel's queue on its own (DramReservation), "
                 f"so it never had the artifact: LT {ltr['total_cycles']} cycles, "
                 f"{100 * (ltr['total_cycles'] / per['total_cycles'] - 1):+.1f} % from AT per channel, against "
                 f"{100 * (ltr['total_cycles'] / shared['total_cycles'] - 1):+.1f} % from the shared backlog.")
    L.append("- Stats that change with `per_channel` (AT only; LT and functional are bit-identical): every timed "
             "figure of a run whose channel queues fill (total cycles, cycles per ray, rays/s, DRAM latency and "
             "bandwidth, queue and backlog figures, table and interconnect waits, DDA overlap, DRAM energy and "
             "power); runs whose backlog stays empty are unchanged. `scripts/stats_identity.py` lists them "
             "(INTENDED and AT_MODEL_CHANGES).")
    L.append("")
    return L


def sweep_md(args, axes, rows):
    L = ["## The sweep: GrUG in time across its design choices\n",
         "```sh", f"grugsim sweep configs/sweeps/grug_in_time.toml --out {args.sweep} -j 2",
         f"scripts/paper_timed.py ... --sweep {args.sweep}", "```\n",
         "conference.glb interior, 160x90 primary rays, LT, paper-2009 machine; each row is one point; ratios are "
         "GrUG / kd of the same run (kd does not depend on these axes: its figures are the same in every row).\n"]
    short = {a: a.split(".")[-1] for a in axes}
    L.append("| " + " | ".join(short[a] for a in axes) +
             " | table MB | GrUG Mrays/s | time GrUG/kd | energy GrUG/kd | EDP GrUG/kd | DRAM nJ/ray | GrUG area mm² |")
    L.append("|" + "---|" * len(axes) + "---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        g, k = r["grug"], r["kd"]
        L.append("| " + " | ".join(r["axes"][a] for a in axes) +
                 f" | {r['table_mb']:.1f} | {g['mrays_per_s']:.1f} | "
                 f"{ratio(g['core_cycles_per_ray'], k['core_cycles_per_ray']):.2f} | "
                 f"{ratio(g['total_nj'], k['total_nj']):.2f} | {ratio(g['edp'], k['edp']):.2f} | "
                 f"{g['dram_nj']:.1f} | {g['area_mm2']:.2f} |")
    L.append("")
    best = {}
    for key, name in (("core_cycles_per_ray", "time"), ("total_nj", "energy"), ("edp", "EDP")):
        r = min(rows, key=lambda r: ratio(r["grug"][key], r["kd"][key]))
        best[name] = r
        q = ratio(r["grug"][key], r["kd"][key])
        n = sum(1 for x in rows if ratio(x["grug"][key], x["kd"][key]) < 1)
        L.append(f"- **{name}**: GrUG beats kd in {n} of {len(rows)} points; best {q:.2f}x at "
                 + ", ".join(f"{short[a]} = {r['axes'][a]}" for a in axes) + f" ({r['area_mm2'] if 'area_mm2' in r else r['grug']['area_mm2']:.2f} mm²).")
    L.append("")
    L.append(args.sweep_note)
    L.append("")
    return L


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grugsim", required=True)
    ap.add_argument("--scenes-dir", required=True)
    ap.add_argument("--config", default=os.path.join(REPO, "configs", "paper-2009.toml"))
    ap.add_argument("--scenes", default=",".join(DEFAULT_SCENES))
    ap.add_argument("--width", type=int, default=1920, help="LT frame (default the paper's 1920x1080)")
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--at-width", type=int, default=480, help="AT check frame")
    ap.add_argument("--at-height", type=int, default=270)
    ap.add_argument("--no-at", action="store_true")
    ap.add_argument("--no-queue", action="store_true", help="skip the queue investigation's runs")
    ap.add_argument("--sweep", default="", help="a finished `grugsim sweep configs/sweeps/grug_in_time.toml` folder")
    ap.add_argument("--note", default="", help="text file: the verdict's explanation, placed under the verdict")
    ap.add_argument("--sweep-note", default="", help="text file: the sweep's explanation")
    ap.add_argument("--cache-dir", default="")
    ap.add_argument("--out", required=True)
    ap.add_argument("--reuse", default="", help="a timed_runs.json of an earlier run: rewrite TIMED.md from it, run nothing")
    ap.add_argument("-j", type=int, default=1)
    args = ap.parse_args()
    args.grugsim_shown, args.scenes_dir_shown = args.grugsim, args.scenes_dir
    args.verdict_note = open(args.note).read().strip() if args.note else ""
    args.sweep_note_path = args.sweep_note
    args.sweep_note = open(args.sweep_note).read().strip() if args.sweep_note else ""
    scenes = [s for s in args.scenes.split(",") if s]
    for s in scenes:
        if not os.path.exists(os.path.join(args.scenes_dir, s)):
            sys.exit(f"paper_timed: scene {s} not found in {args.scenes_dir}")
    os.makedirs(args.out, exist_ok=True)
    points = [(s, "lt", args.width, args.height) for s in scenes]
    if not args.no_at:
        points += [(s, "at", args.at_width, args.at_height) for s in scenes]
    qpoints = [] if args.no_queue else [("AT, backlog shared (before)", "at", ["--set", "dram.backlog=shared"]),
                                        ("AT, backlog per channel (now)", "at", []),
                                        ("LT", "lt", [])]
    rows, queue = [None] * len(points), [None] * len(qpoints)
    git = lambda *a: subprocess.run(["git", *a], capture_output=True, text=True, cwd=HERE).stdout.strip()
    commit = git("rev-parse", "--short", "HEAD") or "unknown"
    args.clean = git("status", "--porcelain", "--untracked-files=no") == ""
    args.now_commit = commit
    if args.reuse:
        with open(args.reuse) as fh:
            saved = json.load(fh)
        rows, queue = saved["rows"], saved["queue"]
        commit, args.clean = saved.get("commit", "unknown"), saved.get("clean", False)
        points = qpoints = []
    with cf.ThreadPoolExecutor(max_workers=args.j) as ex:
        futs = {ex.submit(scene_point, args, *p): ("s", i) for i, p in enumerate(points)}
        futs.update({ex.submit(queue_point, args, *p): ("q", i) for i, p in enumerate(qpoints)})
        for fu in cf.as_completed(futs):
            kind, i = futs[fu]
            if kind == "s":
                rows[i] = r = fu.result()
                print(f"{r['scene']:28s} {r['mode']} {r['width']}x{r['height']}: core-cycles/ray kd "
                      f"{r['kd']['core_cycles_per_ray']:.0f} grug {r['grug']['core_cycles_per_ray']:.0f}, nJ/ray kd "
                      f"{r['kd']['total_nj']:.1f} grug {r['grug']['total_nj']:.1f}", flush=True)
            else:
                queue[i] = fu.result()
                print(f"queue: {queue[i]['label']}: {queue[i]['total_cycles']} cycles", flush=True)
    if not args.reuse:
        with open(os.path.join(args.out, "timed_runs.json.tmp"), "w") as fh:
            json.dump({"rows": rows, "queue": queue, "commit": commit, "clean": args.clean}, fh)
        os.replace(os.path.join(args.out, "timed_runs.json.tmp"), os.path.join(args.out, "timed_runs.json"))
    write_csv(rows, os.path.join(args.out, "timed.csv"))
    plotted = plot(rows, os.path.join(args.out, "timed_edp.png"))
    sweep = sweep_rows(args.sweep) if args.sweep else None
    write_md(args, rows, queue, sweep, commit, plotted, os.path.join(args.out, "TIMED.md"))


if __name__ == "__main__":
    main()
