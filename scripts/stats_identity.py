#!/usr/bin/env python3
"""Compare the stats.json (and hits files) of two runs of the stats-identity corpus.

Usage: stats_identity.py WORK NAME...   (WORK/old/NAME and WORK/new/NAME are run folders)

Every leaf of stats.json is compared exactly, except the IGNORED fields. A field
that differs is a failure unless INTENDED lists it (a path pattern, the cases it
applies to and the reason). PROTECTED fields (hits, reads) can never be listed
as intended in any mode, and AT_PROTECTED ones (cycles) never in an AT case (the
reference); an LT case's cycles may move only by an INTENDED entry with its reason. RENAMED maps an old key path to its new one, for a
restructuring that renames a stat: the old binary's value is compared under the
new name.
"""
import fnmatch
import json
import os
import sys

# Not results: the echo of the resolved config, the binary's version, the image format.
IGNORED = [
    "config", "config.*",
    "grugsim_version",
    "image.format_version",
    "image.cache_key",
]

# Must be identical whatever a change intends.
PROTECTED = [
    "hits_agree", "hit_mismatches",
    "schemes.*.hits", "schemes.*.rays", "schemes.*.valid_rays",
    "schemes.*.reads.*", "schemes.*.bytes.*",
    "schemes.*.by_ray_type.*.hits", "schemes.*.by_ray_type.*.reads", "schemes.*.by_ray_type.*.traversal_reads",
]

# Must be identical in every AT case (config run.mode = "at"), whatever a change intends.
AT_PROTECTED = [
    "schemes.*.by_ray_type.*.cycles_per_ray",
    "schemes.*.timed.total_cycles", "schemes.*.timed.cycles_per_ray_mean", "schemes.*.timed.simulated_ns",
]

# Intended differences: (path pattern, case pattern, reason). Each entry says why.
INTENDED = [
    ("warnings", "*", "the configuration's warnings (dram.import's unhonoured settings): a new top-level list"),
    ("schemes.*.timed.dram.energy.*", "*", "DRAM energy by the IDD method: a new block"),
    ("schemes.*.energy", "*",
     "on-chip energy (core, GrUG unit, table memory, done buffer, cache hook) and DRAM energy per component, "
     "per ray, Mrays/J and timed average power (issue 17): a new block"),
    ("schemes.*.area", "*", "area of the GrUG hardware per component (issue 17): a new block"),
    ("workload.invalid_rays", "*",
     "new stat: input rays that are not valid, by reason (all 0 for camera rays; issue 15)"),
    ("image.grug_build.grid_fit", "*", "new stat: the grid fit (build.grug.grid_fit; pow2 in every case here)"),
    ("image.grug_build.cells", "*", "new stat: the grid's cells per axis (2^k each for the pow2 fit)"),
    ("image.grug_build.cells_inside_fraction", "*",
     "new stat: share of the grid's cells that overlap the scene box (issue 13 item 4)"),
    ("image.grug_build.table_mb", "*", "new stat: the hash table's size (= memory_mb.hash_table_mb)"),
    ("image.grug_build.table", "*", "new stat: the hash table's encoding (build.grug.table; direct in every case here)"),
    ("image.regions.table_bricks", "*",
     "new region of the brick table encoding (issue 13 item 3): listed, empty, for a direct table"),
    ("image.regions.table_cells", "*",
     "new region of the brick table encoding (issue 13 item 3): listed, empty, for a direct table"),
    ("effects.reflections.reasons", "*",
     "the mirror rule names roughness: a metal needs roughness <= effects.mirror_max_roughness (issue 15)"),
    # Issue 13 item 5 (docs/paper/TIMED.md, "The queue that looked wrong"): per-channel and per-bank DRAM figures.
    *[(f"schemes.*.timed.dram.channels*.{k}", "*",
       "new stat: per-channel DRAM figures (requests, bursts, bus busy, row hits, latency, banks; AT: queue and "
       "backlog), issue 13 item 5")
      for k in ("requests", "bursts", "data_bus_utilisation", "row_hit_rate", "bank_conflicts", "mean_latency_ns",
                "queue_mean", "backlog", "banks")],
    ("schemes.*.timed.dram.backlog", "*", "new stat: the AT backlog's organisation (dram.backlog), mean wait and size"),
    ("schemes.*.timed.dram.banks", "*", "new stat: bursts per bank, the hottest banks and their regions (issue 13 item 5)"),
    # Changes of the model's timed figures are not listed here but in MODEL_CHANGES
    # below: tolerated only when asked for, so later comparisons keep them exact.
]

# Changes of a timed model itself, each allowed only when the comparison names it
# (`stats_identity.sh OLD NEW --allow-model-change NAME`, for the commit that made
# it): then every timed figure of its cases, AT cycles included, may move.
MODEL_CHANGES = {
    # A --scheme both timed run simulates each scheme alone (TimedApart): its LT figures
    # are the scheme's own LT run, no longer shifted by the other machine's processes
    # interleaving in one kernel (AT was already independent). LT cases only: "*-lt*"
    # and "lt-*" (a bare "*lt*" also matches default-at, "lt" in "default").
    "schemes_apart": (["*-lt*", "lt-*"],
                      "a --scheme both timed run simulates each scheme alone: its LT figures are the scheme's own "
                      "LT run (AT was already independent)"),
    # dram.backlog = "per_channel" (the new default): a request for an idle channel no
    # longer waits behind one for a full channel, and a request spanning channels
    # enters each channel's queue on its own. It moves every AT figure of the cases
    # whose channel queues fill (queue_depth 2; the table in DRAM; paper-2009) and
    # nothing in the others (their backlog is always empty). docs/paper/TIMED.md.
    "backlog_per_channel": (["queue-full-at", "table-dram-at", "paper-conf-at-*"],
                            "the AT backlog per channel (dram.backlog = per_channel; docs/paper/TIMED.md)"),
    # AT's table memory gives an access the port that freed last among those free when
    # its bank is (best fit), not the earliest-free port: an access waiting for a busy
    # bank no longer holds the port a later access to a free bank could have used. It
    # moves the AT GrUG figures of the cases with the on-chip table (2 ports) where
    # table banks collide (default config: table wait 0.0108 -> 0.0097 ns, LT 0.0081;
    # total cycles -0.2 %), and nothing where the table is in DRAM.
    "table_port_best_fit": (["default-at", "base-room-at", "baseline-terrain-at", "queue-full-at",
                             "fixed-dram-at", "fcfs-closed-at", "bunny-at"],
                            "AT table memory: best-fit port instead of the earliest-free one"),
    # Two LT rules, closer to AT together (docs/LADDER.md, the paper-2009 paragraph): a
    # request held back by a full DRAM controller queue enters at the first exit with
    # room counting the requests held back before it (they all used to enter at the
    # first exit), and LT books the interconnect in whole cycles from the clock edge
    # (off-grid out-of-order bookings left unusable slivers). It moves the LT cases
    # whose queues fill or whose times are off the core clock: the 16-core depth-2
    # case (kd -56 % -> +4 % cycles against AT), the table in DRAM, paper-2009.
    "lt_backlog_and_noc_cycles": (["queue-full-lt", "table-dram-lt", "paper-conf-lt"],
                                  "LT: held-back requests take one queue exit each; the interconnect "
                                  "booked in whole cycles"),
}
MODEL_FIELDS = ["schemes.*.timed", "schemes.*.by_ray_type.*.cycles_per_ray"]

# Renamed stats: old path -> new path.
RENAMED = {
}


def flatten(x, prefix, out):
    if isinstance(x, dict):
        for k, v in x.items():
            flatten(v, f"{prefix}.{k}" if prefix else k, out)
    elif isinstance(x, list) and any(isinstance(e, (dict, list)) for e in x):
        for i, v in enumerate(x):
            flatten(v, f"{prefix}[{i}]", out)
    else:
        out[prefix] = x
    return out


def matches(path, patterns):
    # `a.*` matches a and anything below it; list indices are wildcards too.
    plain = path.replace("[", ".[")
    for p in patterns:
        if fnmatch.fnmatchcase(path, p) or fnmatch.fnmatchcase(plain, p):
            return True
        if fnmatch.fnmatchcase(path, p + ".*") or fnmatch.fnmatchcase(path, p + "[*"):
            return True
    return False


def segments(path):
    return path.replace("[", ".[").split(".")


def matches_exact(path, patterns):
    # Protected fields: each `*` stands for one path segment (schemes.*.rays is a
    # scheme's total, not schemes.kd.timed.cores[3].rays); a trailing `.*` any below.
    got = segments(path)
    for p in patterns:
        want = segments(p)
        below = want[-1] == "*" and len(want) > 1
        if below:
            want = want[:-1]
        if len(got) < len(want) or (not below and len(got) != len(want)):
            continue
        if all(fnmatch.fnmatchcase(g, w) for g, w in zip(got, want)):
            return True
    return False


def intended(path, case):
    for pat, cases, why in INTENDED:
        if matches(path, [pat]) and fnmatch.fnmatchcase(case, cases):
            return why
    return None


def main():
    for pat, _, _ in INTENDED:
        for prot in PROTECTED:
            if fnmatch.fnmatchcase(pat, prot) or fnmatch.fnmatchcase(prot, pat):
                sys.exit(f"stats_identity: intended difference {pat} touches protected field {prot}")
    allowed = [a for a in os.environ.get("STATS_IDENTITY_MODEL_CHANGES", "").split(",") if a]
    for a in allowed:
        if a not in MODEL_CHANGES:
            print(f"stats_identity: --allow-model-change {a}: unknown (known: {', '.join(MODEL_CHANGES)})",
                  file=sys.stderr)
            sys.exit(2)
    if sys.argv[1:] == ["--check-names"]:  # the shell script's check before any run
        return 0
    work, names = sys.argv[1], sys.argv[2:]
    at_cases = [c for a in allowed for c in MODEL_CHANGES[a][0]]
    for a in allowed:
        cases, why = MODEL_CHANGES[a]
        INTENDED.extend((f, c, why) for c in cases for f in MODEL_FIELDS)
    bad = 0
    noted = {}
    for name in names:
        paths = [os.path.join(work, w, name, "stats.json") for w in ("old", "new")]
        try:
            old, new = (flatten(json.load(open(p)), "", {}) for p in paths)
        except (OSError, ValueError) as e:
            print(f"{name}: cannot read stats: {e}")
            bad += 1
            continue
        for o, n in RENAMED.items():
            if o in old:
                old[n] = old.pop(o)
        at_change = any(fnmatch.fnmatchcase(name, c) for c in at_cases)
        protected = PROTECTED + (AT_PROTECTED if new.get("config.run.mode") == "at" and not at_change else [])
        diffs = []
        for k in sorted(set(old) | set(new)):
            if matches(k, IGNORED):
                continue
            a, b = old.get(k, "<absent>"), new.get(k, "<absent>")
            if a == b:
                continue
            why = intended(k, name)
            if why and not matches_exact(k, protected):
                noted.setdefault(why, set()).add(name)
                continue
            diffs.append((k, a, b))
        hits = [os.path.join(work, w, name + ".hits.csv") for w in ("old", "new")]
        if all(os.path.exists(h) for h in hits):
            if open(hits[0], "rb").read() != open(hits[1], "rb").read():
                diffs.append(("<hits file>", "differs", ""))
        if diffs:
            bad += 1
            print(f"{name}: {len(diffs)} field(s) differ")
            for k, a, b in diffs[:12]:
                prot = " [protected]" if matches_exact(k, protected) else ""
                print(f"    {k}{prot}: {str(a)[:60]} -> {str(b)[:60]}")
            if len(diffs) > 12:
                print(f"    ... {len(diffs) - 12} more")
        else:
            print(f"{name}: identical")
    for why, cases in noted.items():
        print(f"intended difference ({len(cases)} case(s)): {why}")
    print(f"stats_identity: {len(names) - bad} of {len(names)} cases identical" +
          (" (up to the intended differences above)" if noted else ""))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
