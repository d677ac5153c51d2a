// stats.json schemes.<s>.timed.caches.<level>, filled by Cache::report from a
// CacheModel's counts and geometry.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "StatsFields.h"

namespace grug {

// One L1's counts (caches.l1.per_core).
struct CacheCoreReport {
    uint64_t accesses = 0, hits = 0, misses = 0, merges = 0, mshrStalls = 0;
    template <class V> void counts(V& v)
    {
        v("accesses", accesses);
        v("hits", hits);
        v("misses", misses);
        v("merges", merges);
        v("mshr_stalls", mshrStalls);
    }
    template <class V> void fields(V& v) { counts(v); }
};

struct CacheCountsReport : CacheCoreReport {
    double hitRate = 0;
    template <class V> void fields(V& v)
    {
        counts(v);
        v("hit_rate", hitRate);
    }
};

struct CacheReport : CacheCountsReport {
    uint64_t fills = 0, evictions = 0;
    uint32_t sets = 0, ways = 0, lineBytes = 0, mshrs = 0;
    uint64_t hitCycles = 0;
    std::map<std::string, CacheCountsReport> byRegion;   // regions accessed (or stalled)
    std::optional<std::vector<CacheCoreReport>> perCore; // the L1s: each core's
    uint64_t capacityBytes() const { return uint64_t(sets) * ways * lineBytes; }
    template <class V> void fields(V& v)
    {
        CacheCountsReport::fields(v);
        v("fills", fills);
        v("evictions", evictions);
        v("sets", sets);
        v("ways", ways);
        v("line_bytes", lineBytes);
        v("mshrs", mshrs);
        v("hit_cycles", hitCycles);
        v("by_region", byRegion);
        v("per_core", perCore);
    }
};

} // namespace grug
