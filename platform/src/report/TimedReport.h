// stats.json schemes.<s>.timed: the timed machine's report (SchemeMachine::report
// fills it, sim/), from the modules' own reports. No SystemC: the sweep, the ladder,
// the summary and energy read it.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "CacheReport.h"
#include "DramReport.h"
#include "InterconnectReport.h"
#include "StatsFields.h"
#include "TableMemoryReport.h"

namespace grug {

struct CoreReport {
    uint64_t rays = 0;
    double aluBusyFraction = 0;
    uint64_t requests = 0;
    double meanMemoryLatencyNs = 0;
    template <class V> void fields(V& v)
    {
        v("rays", rays);
        v("alu_busy_fraction", aluBusyFraction);
        v("requests", requests);
        v("mean_memory_latency_ns", meanMemoryLatencyNs);
    }
};

// GrUG: how much of the DDA's work the memory accesses hide.
struct OverlapReport {
    double ddaBusyNs = 0, ddaHiddenNs = 0, ddaExposedNs = 0, hiddenFraction = 0, exposedFraction = 0;
    uint64_t groups = 0;
    template <class V> void fields(V& v)
    {
        v("dda_busy_ns", ddaBusyNs);
        v("dda_hidden_ns", ddaHiddenNs);
        v("dda_exposed_ns", ddaExposedNs);
        v("hidden_fraction", hiddenFraction);
        v("exposed_fraction", exposedFraction);
        v("groups", groups);
    }
};

// The caches that are on (the L1s summed, with each core's counts).
struct CachesReport {
    std::optional<CacheReport> l1, l2, tableCache;
    template <class V> void fields(V& v)
    {
        v("l1", l1);
        v("l2", l2);
        v("table_cache", tableCache);
    }
    // Each cache that is on, by its stats.json name, in key order.
    std::vector<std::pair<const char*, const CacheReport*>> levels() const
    {
        std::vector<std::pair<const char*, const CacheReport*>> v;
        if (l1) v.push_back({"l1", &*l1});
        if (l2) v.push_back({"l2", &*l2});
        if (tableCache) v.push_back({"table_cache", &*tableCache});
        return v;
    }
};

struct TimedReport {
    double simulatedNs = 0;
    uint64_t totalCycles = 0;
    double raysPerSecondModelled = 0, cyclesPerRayMean = 0, coreClockMhz = 0, meanMemoryLatencyNs = 0;
    double aluBusyFraction = 0;
    std::vector<CoreReport> cores;
    std::optional<OverlapReport> overlap;         // GrUG
    std::optional<TableMemoryReport> tableMemory; // GrUG
    InterconnectReport interconnect;
    DramReport dram;
    std::optional<CachesReport> caches; // when a cache is on
    template <class V> void fields(V& v)
    {
        v("simulated_ns", simulatedNs);
        v("total_cycles", totalCycles);
        v("rays_per_second_modelled", raysPerSecondModelled);
        v("cycles_per_ray_mean", cyclesPerRayMean);
        v("core_clock_mhz", coreClockMhz);
        v("mean_memory_latency_ns", meanMemoryLatencyNs);
        v("alu_busy_fraction", aluBusyFraction);
        v("cores", cores);
        v("overlap", overlap);
        v("table_memory", tableMemory);
        v("interconnect", interconnect);
        v("dram", dram);
        v("caches", caches);
    }
};

} // namespace grug
