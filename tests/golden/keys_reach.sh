#!/usr/bin/env bash
# Every key of the timed machine reaches its module: for each key of the [core],
# [grug_unit], [table_memory], [interconnect], [cache.*], [dram] and [lt] tables in
# configs/README.md, a run with the key at another value (in a context where it
# matters, e.g. a cache key with that cache on) must change the timed figures, the
# energy or the area in stats.json against the same run without it. A key that is read
# and documented but wired to nothing fails here. A new key must be given a case below
# (or an exemption with its reason), or the test fails too.
# Usage: keys_reach.sh GRUGSIM WORK_DIR
set -euo pipefail
grugsim=$1 work=$2
here=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$work" && mkdir -p "$work"
exec /usr/bin/python3 - "$grugsim" "$work" "$here" <<'PY'
import json, re, subprocess, sys
grugsim, work, src = sys.argv[1:4]

CTX = {  # context: the --set pairs under which a key matters
    "at": [], "lt": ["run.mode=lt"], "group": ["grug_unit.dda=group"],
    "tdram": ["table_memory.organisation=dram"],
    "tcache": ["table_memory.organisation=dram", "table_memory.cache_kib=16"],
    "l1": ["cache.l1.enabled=true"], "l2": ["cache.l2.enabled=true"],
    "bg": ["dram.bank_groups=2"], "ccd": ["dram.t_ccd_s=2", "dram.t_ccd_l=8"],
    "rows": ["dram.address_mapping=chrarocobgba", "dram.rows=2"],  # the channel bits above the row's
    "refresh": ["dram.refresh=true", "dram.t_refi=400"],
    "fixed": ["dram.model=fixed"], "full": ["dram.queue_depth=2"],
}
CASES = {  # key: (value, context)
    "core.count": ("2", "at"), "core.clock_mhz": ("700", "at"), "core.rays_in_flight": ("3", "at"),
    "core.cycles_node": ("7", "at"), "core.cycles_leaf": ("6", "at"), "core.cycles_triangle": ("30", "at"),
    "core.cycles_push": ("5", "at"), "core.cycles_pop": ("5", "at"), "core.cycles_ray_setup": ("40", "at"),
    "grug_unit.hash_init_cycles": ("9", "at"), "grug_unit.hash_cycles": ("9", "at"),
    "grug_unit.dda_init_cycles": ("20", "at"), "grug_unit.dda": ("group", "at"),
    "grug_unit.dda_steps_per_cycle": ("4", "at"), "grug_unit.dda_group_cycles": ("30", "group"),
    "grug_unit.done_buffer_capacity": ("2", "at"), "grug_unit.done_cycles": ("9", "at"),
    "grug_unit.rehash_cycles": ("9", "at"),
    "table_memory.organisation": ("dram", "at"), "table_memory.banks": ("1", "at"),
    "table_memory.ports": ("1", "at"), "table_memory.latency_cycles": ("20", "at"),
    "table_memory.cache_kib": ("16", "tdram"), "table_memory.cache_line_bytes": ("16", "tcache"),
    "table_memory.cache_ways": ("1", "tcache"), "table_memory.cache_hit_cycles": ("20", "tcache"),
    "table_memory.cache_mshrs": ("1", "tcache"),
    "interconnect.bytes_per_cycle": ("4", "at"), "interconnect.latency_cycles": ("20", "at"),
    "interconnect.arbitration": ("fixed_priority", "at"),
    "cache.l1.enabled": ("true", "at"), "cache.l1.size_kib": ("1", "l1"), "cache.l1.line_bytes": ("16", "l1"),
    "cache.l1.ways": ("1", "l1"), "cache.l1.hit_cycles": ("20", "l1"), "cache.l1.mshrs": ("1", "l1"),
    "cache.l2.enabled": ("true", "at"), "cache.l2.size_kib": ("4", "l2"), "cache.l2.line_bytes": ("16", "l2"),
    "cache.l2.ways": ("1", "l2"), "cache.l2.hit_cycles": ("40", "l2"), "cache.l2.mshrs": ("1", "l2"),
    "dram.model": ("fixed", "at"), "dram.preset": ("gddr3", "at"),
    "dram.import": (f"{src}/configs/dram/gddr5.ini", "at"),
    "dram.channels": ("1", "at"), "dram.banks": ("2", "at"), "dram.row_bytes": ("256", "at"),
    "dram.burst_bytes": ("64", "at"), "dram.clock_mhz": ("400", "at"), "dram.t_rcd": ("20", "at"),
    "dram.t_cl": ("30", "at"), "dram.t_rp": ("30", "at"), "dram.t_ras": ("60", "at"), "dram.t_burst": ("8", "at"),
    "dram.bank_groups": ("2", "ccd"), "dram.t_ccd_s": ("6", "bg"), "dram.t_ccd_l": ("10", "bg"),
    "dram.t_rrd_s": ("8", "bg"), "dram.t_rrd_l": ("12", "bg"), "dram.t_faw": ("80", "bg"),
    "dram.t_rtp": ("40", "at"), "dram.rows": ("4", "rows"), "dram.address_mapping": ("rarochbgbaco", "at"),
    "dram.scheduler": ("fcfs", "at"), "dram.page_policy": ("closed", "at"), "dram.refresh": ("true", "at"),
    "dram.t_refi": ("1000", "refresh"), "dram.t_rfc": ("300", "refresh"), "dram.queue_depth": ("2", "at"),
    "dram.backlog": ("shared", "full"), "dram.fixed_latency_ns": ("300", "fixed"), "dram.fixed_gbps": ("1", "fixed"),
    "dram.power.vdd": ("1.5", "at"), "dram.power.idd0": ("90", "at"), "dram.power.idd2n": ("50", "at"),
    "dram.power.idd3n": ("60", "at"), "dram.power.idd4r": ("250", "at"), "dram.power.idd5ab": ("400", "refresh"),
    "dram.power.devices": ("8", "at"), "dram.power.pj_per_byte": ("50", "fixed"),
    "lt.quantum_ns": ("5", "lt"), "lt.contention": ("false", "lt"),
}
EXEMPT = {  # key: why no run can show it
    "dram.power.idd4w": "write-burst current: the model issues reads only (docs/ENERGY.md)",
}
TABLES = ("core", "grug_unit", "table_memory", "interconnect", "cache", "dram", "lt")
readme = open(f"{src}/configs/README.md").read()
keys = [k for k in re.findall(r"^\| `([a-z_0-9]+\.[a-z_0-9.]+)` \|", readme, re.M) if k.split(".")[0] in TABLES]
missing = [k for k in keys if k not in CASES and k not in EXEMPT]
stale = [k for k in list(CASES) + list(EXEMPT) if k not in keys]
if missing or stale:
    sys.exit(f"keys_reach: keys without a case: {missing}; cases for keys not in configs/README.md: {stale}")

def figures(sets, name):
    out = f"{work}/{name}"
    cmd = [grugsim, "run", "-q", "--cache-dir", f"{work}/cache", "--scene", "proc:room:3000:1", "--scheme", "both",
           "--mode", "at", "--width", "16", "--height", "16", "--out", out]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"keys_reach: {' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()[-300:]}")
    st = json.load(open(f"{out}/stats.json"))
    return json.dumps({s: {k: v.get(k) for k in ("timed", "energy", "area")} for s, v in st["schemes"].items()},
                      sort_keys=True)

base = {c: figures(sets, "ctx-" + c) for c, sets in CTX.items()}
dead = []
for k in keys:
    if k in EXEMPT:
        continue
    v, c = CASES[k]
    if figures(CTX[c] + [f"{k}={v}"], "key-" + k) == base[c]:
        dead.append(f"{k}={v} (context {c})")
if dead:
    sys.exit("keys_reach: these keys change nothing in the timed figures, energy or area: " + "; ".join(dead))
print(f"keys_reach: {len(keys) - len(EXEMPT)} keys each change the run; {len(EXEMPT)} exempt with reasons")
PY
