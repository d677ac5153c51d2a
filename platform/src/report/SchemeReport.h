// stats.json schemes.<s>: one scheme's figures as typed structs. The functional
// block (Report.cpp fills it from SchemeStats), the rays per type, the timed report
// (TimedReport.h), energy and area (Energy.cpp). RunCommand writes them with
// stats::toJson; the sweep, the ladder and the summary read them back with
// schemeReports (strict: a figure missing from a stats.json is an error naming it).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "StatsFields.h"
#include "TimedReport.h"

namespace grug {

struct DistributionReport {
    double mean = 0;
    uint32_t p50 = 0, p90 = 0, p99 = 0, max = 0;
    template <class V> void fields(V& v)
    {
        v("mean", mean);
        v("p50", p50);
        v("p90", p90);
        v("p99", p99);
        v("max", max);
    }
};

struct ReadsReport {
    uint64_t total = 0, traversal = 0;
    std::map<std::string, uint64_t> byRegion; // regions read
    template <class V> void fields(V& v)
    {
        v("total", total);
        v("traversal", traversal);
        v("by_region", byRegion);
    }
};

struct BytesReport {
    std::map<std::string, uint64_t> byRegion; // regions read
    template <class V> void fields(V& v) { v("by_region", byRegion); }
};

struct PerRayReport {
    DistributionReport traversalReads, reads;
    double nodeVisitsMean = 0, triTestsMean = 0, hashLookupsMean = 0, groupsVisitedMean = 0, ddaStepsMean = 0;
    template <class V> void fields(V& v)
    {
        v("traversal_reads", traversalReads);
        v("reads", reads);
        v("node_visits_mean", nodeVisitsMean);
        v("tri_tests_mean", triTestsMean);
        v("hash_lookups_mean", hashLookupsMean);
        v("groups_visited_mean", groupsVisitedMean);
        v("dda_steps_mean", ddaStepsMean);
    }
};

struct OpsReport {
    uint64_t nodeVisits = 0, leafVisits = 0, triTests = 0, pushes = 0, pops = 0, hashLookups = 0, groupsVisited = 0,
             ddaSteps = 0;
    template <class V> void fields(V& v)
    {
        v("node_visits", nodeVisits);
        v("leaf_visits", leafVisits);
        v("tri_tests", triTests);
        v("pushes", pushes);
        v("pops", pops);
        v("hash_lookups", hashLookups);
        v("groups_visited", groupsVisited);
        v("dda_steps", ddaSteps);
    }
};

struct RayTypeReport {
    uint64_t rays = 0, hits = 0, reads = 0, traversalReads = 0, bytes = 0;
    double readsPerRay = 0, traversalReadsPerRay = 0, cyclesPerRay = 0;
    template <class V> void fields(V& v)
    {
        v("rays", rays);
        v("hits", hits);
        v("reads", reads);
        v("traversal_reads", traversalReads);
        v("bytes", bytes);
        v("reads_per_ray", readsPerRay);
        v("traversal_reads_per_ray", traversalReadsPerRay);
        v("cycles_per_ray", cyclesPerRay);
    }
};

// The functional figures: the same in every mode for the same rays.
struct FunctionalReport {
    uint64_t rays = 0, validRays = 0, hits = 0;
    ReadsReport reads;
    BytesReport bytes;
    PerRayReport perRay;
    OpsReport ops;
    std::map<std::string, RayTypeReport> byRayType; // the ray types traced
    template <class V> void fields(V& v)
    {
        v("rays", rays);
        v("valid_rays", validRays);
        v("hits", hits);
        v("reads", reads);
        v("bytes", bytes);
        v("per_ray", perRay);
        v("ops", ops);
        v("by_ray_type", byRayType);
    }
};

struct EnergyPerRayReport {
    double core = 0, grugUnit = 0, tableMemory = 0, doneBuffer = 0, cache = 0, dram = 0, onChip = 0, total = 0;
    template <class V> void fields(V& v)
    {
        v("core", core);
        v("grug_unit", grugUnit);
        v("table_memory", tableMemory);
        v("done_buffer", doneBuffer);
        v("cache", cache);
        v("dram", dram);
        v("on_chip", onChip);
        v("total", total);
    }
};

struct PowerReport {
    double onChip = 0, dram = 0, total = 0;
    template <class V> void fields(V& v)
    {
        v("on_chip", onChip);
        v("dram", dram);
        v("total", total);
    }
};

// One counted operation (energy.components.<c>.ops.<op>): count x pJ each.
struct EnergyOpReport {
    uint64_t count = 0;
    double pjEach = 0, pj = 0;
    template <class V> void fields(V& v)
    {
        v("count", count);
        v("pj_each", pjEach);
        v("pj", pj);
    }
};

// The core's or the GrUG unit's operations.
struct EnergyOpsReport {
    double totalPj = 0;
    std::map<std::string, EnergyOpReport> ops;
    template <class V> void fields(V& v)
    {
        v("total_pj", totalPj);
        v("ops", ops);
    }
};

// The table memory's or the done buffer's accesses.
struct EnergyAccessReport {
    uint64_t accesses = 0;
    double pjEach = 0, totalPj = 0;
    std::optional<std::string> organisation, note; // the table memory
    template <class V> void fields(V& v)
    {
        v("accesses", accesses);
        v("pj_each", pjEach);
        v("total_pj", totalPj);
        v("organisation", organisation);
        v("note", note);
    }
};

struct EnergyCacheLevelReport {
    uint64_t count = 0;
    double pjEach = 0, pj = 0;
    uint64_t capacityBytes = 0;
    template <class V> void fields(V& v)
    {
        v("count", count);
        v("pj_each", pjEach);
        v("pj", pj);
        v("capacity_bytes", capacityBytes);
    }
};

struct EnergyCacheReport {
    uint64_t count = 0;
    std::optional<double> pjEach; // no cache: 0
    double pj = 0;
    std::optional<std::map<std::string, EnergyCacheLevelReport>> levels; // timed runs with caches
    std::string note;
    template <class V> void fields(V& v)
    {
        v("count", count);
        v("pj_each", pjEach);
        v("pj", pj);
        v("levels", levels);
        v("note", note);
    }
};

// DRAM energy: the timed report's (IDD parts) or a functional run's (reads only).
struct EnergyDramReport {
    std::optional<double> activatePj, refreshPj, activeStandbyPj, prechargedStandbyPj; // timed
    std::optional<uint64_t> readBytes, readBursts;                                     // functional: fixed, banked
    std::optional<double> pjPerBurst;                                                  // functional, banked
    double readPj = 0, totalPj = 0;
    std::string method;
    std::optional<std::string> note; // functional
    template <class V> void fields(V& v)
    {
        v("activate_pj", activatePj);
        v("refresh_pj", refreshPj);
        v("active_standby_pj", activeStandbyPj);
        v("precharged_standby_pj", prechargedStandbyPj);
        v("read_bytes", readBytes);
        v("read_bursts", readBursts);
        v("pj_per_burst", pjPerBurst);
        v("read_pj", readPj);
        v("total_pj", totalPj);
        v("method", method);
        v("note", note);
    }
};

struct EnergyComponentsReport {
    EnergyOpsReport core, grugUnit;
    EnergyAccessReport tableMemory, doneBuffer;
    EnergyCacheReport cache;
    EnergyDramReport dram;
    template <class V> void fields(V& v)
    {
        v("core", core);
        v("grug_unit", grugUnit);
        v("table_memory", tableMemory);
        v("done_buffer", doneBuffer);
        v("cache", cache);
        v("dram", dram);
    }
};

// schemes.<s>.energy (docs/ENERGY.md).
struct EnergyReport {
    std::string technology, note;
    EnergyComponentsReport components;
    double onChipPj = 0, totalPj = 0;
    EnergyPerRayReport perRayPj;
    double mraysPerJoule = 0;
    std::optional<PowerReport> averagePowerMw; // timed runs; null in functional ones
    std::optional<std::string> powerNote;      // functional runs
    template <class V> void fields(V& v)
    {
        v("technology", technology);
        v("note", note);
        v("components", components);
        v("on_chip_pj", onChipPj);
        v("total_pj", totalPj);
        v("per_ray_pj", perRayPj);
        v("mrays_per_joule", mraysPerJoule);
        v.nullable("average_power_mw", averagePowerMw);
        v("power_note", powerNote);
    }
};

struct AreaUnitsReport {
    int count = 0;
    double mm2Each = 0, mm2 = 0;
    uint64_t flipFlopsEach = 0, adderCellsEach = 0;
    double closedFormExitMm2Each = 0;
    std::string closedFormNote;
    template <class V> void fields(V& v)
    {
        v("count", count);
        v("mm2_each", mm2Each);
        v("mm2", mm2);
        v("flip_flops_each", flipFlopsEach);
        v("adder_cells_each", adderCellsEach);
        v("closed_form_exit_mm2_each", closedFormExitMm2Each);
        v("closed_form_note", closedFormNote);
    }
};

struct AreaPartReport {
    int count = 0;
    double mm2Each = 0, mm2 = 0;
    template <class V> void fields(V& v)
    {
        v("count", count);
        v("mm2_each", mm2Each);
        v("mm2", mm2);
    }
};

struct AreaMm2Report {
    double mm2 = 0;
    template <class V> void fields(V& v) { v("mm2", mm2); }
};

struct AreaCacheLevelReport {
    int count = 0;
    double kibEach = 0, mm2Each = 0, mm2 = 0;
    template <class V> void fields(V& v)
    {
        v("count", count);
        v("kib_each", kibEach);
        v("mm2_each", mm2Each);
        v("mm2", mm2);
    }
};

struct AreaCacheReport {
    double mm2 = 0;
    std::map<std::string, AreaCacheLevelReport> levels; // the caches that are on
    std::string note;
    template <class V> void fields(V& v)
    {
        v("mm2", mm2);
        v("levels", levels);
        v("note", note);
    }
};

// schemes.<s>.area: the GrUG hardware a scheme uses.
struct AreaReport {
    std::string technology, note;
    AreaUnitsReport grugUnits;
    AreaPartReport doneBuffers;
    AreaMm2Report tableMemory;
    AreaCacheReport cache;
    double totalMm2 = 0;
    template <class V> void fields(V& v)
    {
        v("technology", technology);
        v("note", note);
        v("grug_units", grugUnits);
        v("done_buffers", doneBuffers);
        v("table_memory", tableMemory);
        v("cache", cache);
        v("total_mm2", totalMm2);
    }
};

struct SchemeReport : FunctionalReport {
    std::optional<TimedReport> timed; // lt and at
    EnergyReport energy;
    AreaReport area;
    template <class V> void fields(V& v)
    {
        FunctionalReport::fields(v);
        v("timed", timed);
        v("energy", energy);
        v("area", area);
    }
};

// stats.json memory_mb: region sizes in the form of the paper's Figure 5 (Report.h).
struct MemoryReport {
    double kdTreeMb = 0, grugTreeMb = 0, boundaryMb = 0, hashTableMb = 0, grugTotalMb = 0, trianglesMb = 0;
    template <class V> void fields(V& v)
    {
        v("kd_tree_mb", kdTreeMb);
        v("grug_tree_mb", grugTreeMb);
        v("boundary_mb", boundaryMb);
        v("hash_table_mb", hashTableMb);
        v("grug_total_mb", grugTotalMb);
        v("triangles_mb", trianglesMb);
    }
};

// stats.json's schemes, by name (throws stats::StatsError naming a missing figure).
inline std::map<std::string, SchemeReport> schemeReports(const nlohmann::json& stats)
{
    std::map<std::string, SchemeReport> m;
    if (!stats.is_object() || !stats.contains("schemes")) throw stats::StatsError("schemes: missing");
    stats::fromJson(stats["schemes"], m, "schemes");
    return m;
}

} // namespace grug
