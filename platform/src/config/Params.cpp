// The schema: every config key, its default, range and one-line meaning, and the
// cross-checks between keys. The DRAM table and its presets are in ParamsDram.cpp.
// Keep configs/README.md in step (the unit_config test checks every key is there).
#include "Params.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "Config.h"
#include "SchemaReader.h"

namespace grug {

namespace {

constexpr int64_t kMaxCount = int64_t(1) << 40;

// An enum key whose enumerators are declared in the order of names; the field's
// current value is the default.
template <class E>
E choice(Config& c, const std::string& key, E def, const std::vector<std::string>& names, const char* doc)
{
    return E(c.getChoice(key, names.at(size_t(def)), names, doc));
}

int cycles(Config& c, const std::string& key, int def, const char* doc)
{
    return int(c.getInt(key, def, 0, kMaxConfigCycles, doc));
}

int log2Exact(uint64_t pow2)
{
    int k = 0;
    while ((uint64_t(1) << k) < pow2) ++k;
    return k;
}

} // namespace

bool parseXyz(const std::string& text, float out[3])
{
    const char* p = text.c_str();
    for (int i = 0; i < 3; ++i) {
        char* end = nullptr;
        const float f = std::strtof(p, &end);
        if (end == p || !std::isfinite(f)) return false;
        out[i] = f;
        p = end;
        while (*p == ' ' || *p == '\t') ++p;
        if (i < 2) {
            if (*p != ',') return false;
            ++p;
        }
    }
    return *p == '\0'; // a fourth number (or anything else) after the third is an error
}

const char* modeName(RunParams::Mode m)
{
    switch (m) {
    case RunParams::Mode::Functional:
        return "functional";
    case RunParams::Mode::Lt:
        return "lt";
    case RunParams::Mode::At:
        return "at";
    }
    return "?";
}

const char* schemeName(RunParams::Scheme s)
{
    switch (s) {
    case RunParams::Scheme::Kd:
        return "kd";
    case RunParams::Scheme::Grug:
        return "grug";
    case RunParams::Scheme::Both:
        return "both";
    }
    return "?";
}

const char* queryName(RunParams::Query q)
{
    return q == RunParams::Query::Closest ? "closest" : "any";
}

RunParams RunParams::fromConfig(Config& c)
{
    RunParams p;
    p.mode = choice(c, "run.mode", p.mode, {"functional", "lt", "at"},
                    "Simulation mode: functional (no timing), lt (loosely timed, quantum), at (approximately timed).");
    p.scheme = choice(c, "run.scheme", p.scheme, {"kd", "grug", "both"},
                      "Acceleration scheme(s) to run: the stack kd-tree baseline, GrUG, or both on the same rays.");
    p.query = choice(c, "run.query", p.query, {"closest", "any"},
                     "Ray query: closest hit, or any hit (occlusion, ends at the first hit found).");
    p.seed = uint64_t(
        c.getInt("run.seed", p.seed, 0, INT64_MAX, "Seed of every random choice in the run (ray sampling, effects)."));
    p.maxMemoryMb = c.getInt("run.max_memory_mb", p.maxMemoryMb, 0, int64_t(1) << 40,
                             "Refuse a run whose estimated memory (frame, rays a timed run holds, GrUG table) "
                             "exceeds this many MB (10^6 bytes); 0 = auto, 3/4 of physical memory.");
    p.progressIntervalS =
        c.getDouble("run.progress_interval_s", p.progressIntervalS, 0, 86400,
                    "Seconds between progress lines (rays done/total, rate, ETA) when stderr is not a "
                    "terminal (pipes, batch logs); 0 = none. A terminal gets a bar redrawn in place; "
                    "--quiet silences both.");
    return p;
}

WorkloadParams WorkloadParams::fromConfig(Config& c)
{
    WorkloadParams p;
    p.scene = c.getString("workload.scene", p.scene,
                          "Scene: a .glb/.gltf file, a proc: spec, or \"\" for the embedded default scene.");
    p.preset = c.getEnum("workload.preset", p.preset, {"", "paper-1080p"},
                         "Workload preset: paper-1080p sets width = 1920 and height = 1080 (the paper's frames).");
    if (p.preset == "paper-1080p")
        c.applyPreset("workload.preset", {{"workload.width", "1920"}, {"workload.height", "1080"}});
    p.width = int(c.getInt("workload.width", p.width, 1, 16384, "Frame width in pixels (one primary ray per pixel)."));
    p.height = int(c.getInt("workload.height", p.height, 1, 16384, "Frame height in pixels."));
    p.camera = c.getString("workload.camera", p.camera,
                           "Camera name in the scene; \"\" = the first camera, or auto-framed when there is none.");
    p.raysFile = c.getString("workload.rays_file", p.raysFile,
                             "RAYS.csv file to trace instead of camera rays; \"\" = camera rays.");
    p.eye = c.getString("workload.eye", p.eye,
                        "Explicit camera position \"x,y,z\" (world units); \"\" = the scene's or auto camera.");
    p.lookAt =
        c.getString("workload.look_at", p.lookAt, "Point the explicit camera looks at, \"x,y,z\"; needs workload.eye.");
    p.fovDeg =
        c.getDouble("workload.fov_deg", p.fovDeg, 1, 179, "Vertical field of view of the explicit camera, degrees.");
    if (p.eye.empty() != p.lookAt.empty())
        c.fail(p.eye.empty() ? "workload.eye" : "workload.look_at", "workload.eye and workload.look_at go together");
    auto parse3 = [&c](const std::string& key, const std::string& v, float out[3]) {
        if (!v.empty() && !parseXyz(v, out)) c.fail(key, "must be exactly 3 finite numbers \"x,y,z\"");
    };
    parse3("workload.eye", p.eye, p.eyeXyz);
    parse3("workload.look_at", p.lookAt, p.lookAtXyz);
    if (!p.eye.empty() && p.eyeXyz[0] == p.lookAtXyz[0] && p.eyeXyz[1] == p.lookAtXyz[1] &&
        p.eyeXyz[2] == p.lookAtXyz[2])
        c.fail("workload.look_at", "must differ from workload.eye");
    return p;
}

KdBuildParams KdBuildCfg::buildParams() const
{
    KdBuildParams b;
    b.traversalCost = traversalCost;
    b.intersectCost = intersectCost;
    b.emptyBonus = emptyBonus;
    b.maxDepth = maxDepth;
    b.maxLeafPrims = maxLeafPrims;
    return b;
}

KdBuildCfg KdBuildCfg::fromConfig(Config& c)
{
    KdBuildCfg p;
    p.traversalCost = c.getDouble("build.kd.traversal_cost", p.traversalCost, 0.001, 1e6,
                                  "SAH cost of one traversal step, K_T (Wald & Havran 2006).");
    p.intersectCost =
        c.getDouble("build.kd.intersect_cost", p.intersectCost, 0.001, 1e6, "SAH cost of one triangle test, K_I.");
    p.emptyBonus = c.getDouble("build.kd.empty_bonus", p.emptyBonus, 0, 1,
                               "SAH discount for splits with one empty side: cost factor 1 - empty_bonus.");
    p.maxDepth = int(c.getInt("build.kd.max_depth", p.maxDepth, 0, kMaxKdDepth,
                              "Maximum tree depth; 0 = auto, min(round(8 + 1.3 log2 N), 60)."));
    p.maxLeafPrims =
        uint32_t(c.getInt("build.kd.max_leaf_prims", p.maxLeafPrims, 0, 1 << 30,
                          "Force a split attempt above this many triangles per leaf; 0 = SAH alone decides."));
    return p;
}

GrugBuildParams GrugBuildCfg::buildParams(const KdBuildCfg& subtree) const
{
    GrugBuildParams b;
    b.log2Cells = log2Cells;
    b.fixedBits = fixedBits;
    b.gridFit = gridFit;
    b.threshold = threshold;
    b.thresholdValue = thresholdValue;
    b.marginUnits = marginUnits;
    b.subtree = subtree.buildParams();
    b.maxTableBytes = maxTableMib << 20;
    b.table = table;
    b.tableBrickLog2 = log2Exact(tableBrick);
    return b;
}

GrugBuildCfg GrugBuildCfg::fromConfig(Config& c)
{
    GrugBuildCfg p;
    p.gridCells = uint32_t(c.getPow2("build.grug.grid_cells", p.gridCells, 1, uint64_t(1) << kMaxGridLog2,
                                     "Grid cells per axis (the hash table has grid_cells^3 entries; fewer with "
                                     "grid_fit = \"bounds\"); the paper uses 512."));
    p.log2Cells = log2Exact(p.gridCells);
    p.fixedBits =
        int(c.getInt("build.grug.fixed_bits", p.fixedBits, kMinFixedBits, kMaxFixedBits,
                     "Fixed-point bits N per axis of the integer grid space and the DDA; at least log2(grid_cells)."));
    if (p.fixedBits < p.log2Cells) {
        if (c.later("build.grug.fixed_bits", "build.grug.grid_cells") == "build.grug.grid_cells")
            c.fail("build.grug.grid_cells", "log2 of it (" + std::to_string(p.log2Cells) +
                                                ") exceeds build.grug.fixed_bits = " + std::to_string(p.fixedBits) +
                                                " (" + c.origin("build.grug.fixed_bits") + ")");
        c.fail("build.grug.fixed_bits",
               "must be at least log2(build.grug.grid_cells) = " + std::to_string(p.log2Cells) +
                   " (build.grug.grid_cells = " + std::to_string(p.gridCells) + ", " +
                   c.origin("build.grug.grid_cells") + ")");
    }
    p.gridFit = choice(c, "build.grug.grid_fit", p.gridFit, {"pow2", "bounds"},
                       "Grid fit: pow2 = grid_cells per axis over power-of-two extents; bounds = the same "
                       "cells, only those covering the scene's min..max (docs/GRUG.md).");
    p.threshold = choice(c, "build.grug.threshold", p.threshold, {"sah", "prims", "cells", "depth"},
                         "Where grid-aligned splitting stops (see workloads/accel/GrugBuilder.h).");
    p.thresholdValue =
        uint32_t(c.getInt("build.grug.threshold_value", p.thresholdValue, 0, 1 << 30,
                          "Parameter of the threshold: triangles (sah, prims), cells (cells) or depth (depth)."));
    p.marginUnits = uint32_t(c.getInt("build.grug.margin_units", p.marginUnits, 0, 1 << 20,
                                      "Group triangle-list margin in integer grid units; 0 = default (8)."));
    p.maxTableMib = uint64_t(c.getInt("build.grug.max_table_mib", p.maxTableMib, 1, 1 << 20,
                                      "Refuse to build a hash table larger than this many MiB (every table region of "
                                      "its encoding; direct: 4 bytes per cell)."));
    p.table = choice(c, "build.grug.table", p.table, {"direct", "brick", "brick_kd"},
                     "Hash-table encoding: direct = one 4-byte record index per cell (the paper's, "
                     "table region hash_table); brick = a 4-byte entry per brick of table_brick^3 cells "
                     "holding a uniform brick's record (one read) or pointing to the brick's block of "
                     "per-cell entries (a second, dependent read), regions table_bricks and table_cells; "
                     "brick_kd = the same with a 16-byte entry that holds the brick's groups inline as "
                     "a small kd tree when it fits (one read), else the block pointer (docs/GRUG.md).");
    p.tableBrick = uint32_t(
        c.getPow2("build.grug.table_brick", p.tableBrick, uint64_t(1) << kMinBrickLog2, uint64_t(1) << kMaxBrickLog2,
                  "build.grug.table = \"brick\" or \"brick_kd\": cells per brick edge (a brick is table_brick^3 "
                  "cells; at the grid's max faces partial)."));
    return p;
}

CoreParams CoreParams::fromConfig(Config& c)
{
    CoreParams p;
    p.count =
        int(c.getInt("core.count", p.count, 1, 1024, "Number of ray-traversal cores; each has its own GrUG unit."));
    p.clockMhz = c.getDouble("core.clock_mhz", p.clockMhz, 1, 100000, "Core (and GrUG unit) clock in MHz.");
    readTable(c, "core", static_cast<CoreConfig&>(p));
    return p;
}

TableMemoryParams TableMemoryParams::fromConfig(Config& c)
{
    TableMemoryParams p;
    readTable(c, "table_memory", static_cast<TableMemoryConfig&>(p));
    p.cacheKib = int(c.getInt("table_memory.cache_kib", p.cacheKib, 0, 1 << 20,
                              "organisation = dram: KiB of table cache in front of DRAM; 0 = no table cache."));
    p.cacheLineBytes = uint32_t(c.getPow2("table_memory.cache_line_bytes", p.cacheLineBytes, 4, 4096,
                                          "Line size of the table cache in bytes."));
    p.cacheWays = int(
        c.getInt("table_memory.cache_ways", p.cacheWays, 1, 64, "Associativity of the table cache (ways per set)."));
    p.cacheHitCycles =
        cycles(c, "table_memory.cache_hit_cycles", p.cacheHitCycles, "Table cache hit latency in core cycles.");
    p.cacheMshrs =
        int(c.getInt("table_memory.cache_mshrs", p.cacheMshrs, 1, 4096,
                     "Outstanding line misses of the table cache (MSHRs); a miss to an outstanding line merges, "
                     "one more waits for a free MSHR."));
    if (p.cacheKib > 0 && !p.inDram)
        c.fail("table_memory.cache_kib", "a table cache needs table_memory.organisation = \"dram\"");
    if (p.cacheKib > 0 && uint64_t(p.cacheKib) * 1024 < p.cacheLineBytes)
        c.fail("table_memory.cache_kib", "smaller than one table_memory.cache_line_bytes line");
    const uint64_t setBytes = uint64_t(p.cacheLineBytes) * uint64_t(p.cacheWays);
    if (p.cacheKib > 0 && (uint64_t(p.cacheKib) * 1024) % setBytes != 0)
        c.fail("table_memory.cache_kib",
               "must be a multiple of cache_line_bytes * cache_ways = " + std::to_string(setBytes) +
                   " bytes (cache_line_bytes = " + std::to_string(p.cacheLineBytes) +
                   ", cache_ways = " + std::to_string(p.cacheWays) + ")");
    return p;
}

InterconnectParams InterconnectParams::fromConfig(Config& c)
{
    InterconnectParams p;
    readTable(c, "interconnect", static_cast<InterconnectConfig&>(p));
    return p;
}

CacheParams CacheParams::fromConfig(Config& c, const std::string& level)
{
    const bool l1 = level == "l1";
    const std::string t = "cache." + level + ".";
    CacheParams p = l1 ? CacheParams{} : CacheParams::l2();
    p.enabled = c.getBool(t + "enabled", p.enabled,
                          l1 ? "Private L1 data cache per core." : "Shared L2 cache in front of DRAM.");
    p.sizeKib = int(c.getInt(t + "size_kib", p.sizeKib, 1, 1 << 20, "Capacity in KiB."));
    p.lineBytes = uint32_t(c.getPow2(t + "line_bytes", p.lineBytes, 16, 4096, "Line size in bytes."));
    p.ways = int(c.getInt(t + "ways", p.ways, 1, 64, "Associativity (ways per set)."));
    p.hitCycles = cycles(c, t + "hit_cycles", p.hitCycles, "Hit latency in core cycles.");
    p.mshrs = int(c.getInt(
        t + "mshrs", p.mshrs, 1, 4096,
        "Outstanding line misses (MSHRs); a miss to an outstanding line merges, one more waits for a free MSHR."));
    const uint64_t bytes = uint64_t(p.sizeKib) * 1024, setBytes = uint64_t(p.lineBytes) * uint64_t(p.ways);
    const uint64_t sets = bytes / setBytes;
    if (bytes % setBytes != 0 || sets == 0 || (sets & (sets - 1)) != 0)
        c.fail(t + "size_kib", "must be line_bytes * ways * (a power of two) bytes (line_bytes = " +
                                   std::to_string(p.lineBytes) + ", ways = " + std::to_string(p.ways) + ")");
    return p;
}

LtParams LtParams::fromConfig(Config& c)
{
    LtParams p;
    p.quantumNs = c.getDouble("lt.quantum_ns", p.quantumNs, 0.001, 1e6,
                              "Loosely-timed global quantum in ns (how far a core may run ahead).");
    p.contention = c.getBool("lt.contention", p.contention,
                             "Model contention in lt mode (shared-resource occupancy); false = latencies only.");
    return p;
}

TraceParams TraceParams::fromConfig(Config& c)
{
    TraceParams p;
    p.vcd = c.getString("trace.vcd", p.vcd, "VCD waveform output file; \"\" = off.");
    p.chrome = c.getString("trace.chrome", p.chrome, "Chrome/Perfetto trace-event JSON output file; \"\" = off.");
    p.dram = c.getString("trace.dram", p.dram,
                         "DRAM request trace (DRAMsim3 format, one line per burst, and FILE.json beside it), lt/at; "
                         "with both schemes the scheme goes before the extension; \"\" = off.");
    p.maxMb = c.getDouble("trace.max_mb", p.maxMb, 0.001, 1e6,
                          "Bound on the DRAM trace file, MB; past it the trace stops (a warning says where).");
    p.vcdMaxMb = c.getDouble("trace.vcd_max_mb", p.vcdMaxMb, 0.001, 1e6,
                             "Bound on the VCD file, MB (10^6 bytes); there the VCD stops (a warning says when) "
                             "and the run goes on.");
    p.rayBegin = uint64_t(c.getInt("trace.ray_begin", p.rayBegin, 0, kMaxCount, "First ray index traced."));
    p.rayEnd = uint64_t(c.getInt("trace.ray_end", p.rayEnd, 0, kMaxCount,
                                 "Ray index after the last one traced; 0 = ray_begin + 1000."));
    p.timeBeginNs =
        c.getDouble("trace.time_begin_ns", p.timeBeginNs, 0, 1e15, "Simulated time (ns) at which tracing starts.");
    p.timeEndNs = c.getDouble("trace.time_end_ns", p.timeEndNs, 0, 1e15,
                              "Simulated time (ns) at which tracing stops; 0 = unbounded.");
    if (p.rayEnd != 0 && p.rayEnd <= p.rayBegin) {
        if (c.later("trace.ray_end", "trace.ray_begin") == "trace.ray_begin")
            c.fail("trace.ray_begin", "must be less than trace.ray_end = " + std::to_string(p.rayEnd));
        c.fail("trace.ray_end", "must be 0 or greater than trace.ray_begin = " + std::to_string(p.rayBegin));
    }
    if (p.timeEndNs != 0 && p.timeEndNs <= p.timeBeginNs) {
        if (c.later("trace.time_end_ns", "trace.time_begin_ns") == "trace.time_begin_ns")
            c.fail("trace.time_begin_ns", "must be less than trace.time_end_ns");
        c.fail("trace.time_end_ns", "must be 0 or greater than trace.time_begin_ns");
    }
    return p;
}

StatsParams StatsParams::fromConfig(Config& c)
{
    StatsParams p;
    p.windowNs = c.getDouble("stats.window_ns", p.windowNs, 0.001, 1e12,
                             "Length in ns of the windows of time-series statistics.");
    p.maxWindows = c.getInt("stats.max_windows", p.maxWindows, 1, 100000000,
                            "Most windows a time series may hold; a timed run that would simulate beyond "
                            "max_windows * window_ns stops with an error (raise window_ns or this).");
    return p;
}

EffectsParams EffectsParams::fromConfig(Config& c)
{
    const std::vector<std::string> modes = {"auto", "off", "on"};
    EffectsParams p;
    p.shadows =
        choice(c, "effects.shadows", p.shadows, modes, "Shadow rays to the lights; auto = when the scene has lights.");
    p.reflections = choice(c, "effects.reflections", p.reflections, modes,
                           "Reflection rays; auto = when the scene has mirror (smooth metallic) materials.");
    p.refractions = choice(c, "effects.refractions", p.refractions, modes,
                           "Refraction rays; auto = when the scene has transmissive materials.");
    p.ao = choice(c, "effects.ao", p.ao, modes,
                  "Ambient-occlusion rays; a scene never calls for them, so auto = off; on runs them.");
    p.aoRays = int(c.getInt("effects.ao_rays", p.aoRays, 1, 1024, "Ambient-occlusion rays per primary hit."));
    p.metallicThreshold =
        c.getDouble("effects.metallic_threshold", p.metallicThreshold, 0, 1,
                    "A material at least this metallic, and smooth (mirror_max_roughness), spawns reflection rays.");
    p.mirrorMaxRoughness =
        c.getDouble("effects.mirror_max_roughness", p.mirrorMaxRoughness, 0, 1,
                    "A metal is a mirror (one reflection ray per hit) only up to this roughness; a rougher "
                    "metal spawns none (glossy reflection is not modelled, docs/EFFECTS.md).");
    p.maxDepth =
        int(c.getInt("effects.max_depth", p.maxDepth, 0, 14, "Maximum bounces of reflection/refraction rays."));
    p.areaLightSamples =
        int(c.getInt("effects.area_light_samples", p.areaLightSamples, 1, 1024, "Shadow rays per area light per hit."));
    return p;
}

Params Params::fromConfig(Config& c)
{
    Params p;
    p.run = RunParams::fromConfig(c);
    p.workload = WorkloadParams::fromConfig(c);
    p.kd = KdBuildCfg::fromConfig(c);
    p.grugBuild = GrugBuildCfg::fromConfig(c);
    p.core = CoreParams::fromConfig(c);
    readTable(c, "grug_unit", p.grugUnit);
    p.table = TableMemoryParams::fromConfig(c);
    p.noc = InterconnectParams::fromConfig(c);
    p.l1 = CacheParams::fromConfig(c, "l1");
    p.l2 = CacheParams::fromConfig(c, "l2");
    p.dram = DramParams::fromConfig(c);
    p.lt = LtParams::fromConfig(c);
    p.trace = TraceParams::fromConfig(c);
    p.stats = StatsParams::fromConfig(c);
    p.effects = EffectsParams::fromConfig(c);
    p.energy = EnergyParams::fromConfig(c);
    // What the interconnect and the table memory take from other tables.
    p.noc.periodPs = p.table.periodPs = p.core.periodPs();
    p.noc.windowPs = p.table.windowPs = p.stats.windowPs();
    p.noc.ltContention = p.lt.contention;
    if (p.run.mode == RunParams::Mode::Lt && !p.noc.roundRobin)
        c.fail("interconnect.arbitration", "run.mode = \"lt\" cannot model it: LT books the request calendar in "
                                           "call order and has no arbiter; use run.mode = \"at\"");
    return p;
}

std::string Params::documentation()
{
    Config c;
    fromConfig(c);
    return c.documentation();
}

} // namespace grug
