// A cache's timing as data (no SystemC): set-associative tags with true LRU, a hit
// latency and a file of MSHRs (miss status holding registers). It holds tags only;
// the bytes are the memory image's, served by whoever answers the request.
//
// Rules (times in picoseconds):
//  * An access is to one line (a read spanning two lines is two accesses). Set =
//    line index modulo sets; a hit moves the line to most recently used.
//  * Hit: the data is ready hitPs after the access.
//  * Miss to a line that is already outstanding: it merges into that line's MSHR
//    (no new fill) and is ready when the fill arrives.
//  * Miss to a new line: the tag check takes hitPs, then the line needs a free MSHR;
//    it holds it until the fill arrives, and the fill installs the line (the LRU way
//    of its set is evicted). When every MSHR is busy the miss stalls until one
//    frees (counted once per stalled access in mshr_stalls).
// AT calls access()/fill() in time order. LT calls ltAccess()/ltFill() in any order
// (cores run up to a quantum apart): a booked fill is known at once with its ready
// time (an access before it merges, one after it hits) and takes a way when the
// kernel's time passes its arrival (ltPrune); the MSHRs are a booking of intervals
// (at most `mshrs` start overlapping at any instant).
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <unordered_map>
#include <vector>

#include "image/Layout.h"

namespace grug {

struct CacheGeometry {
    uint32_t lineBytes = 64; // a power of two
    uint32_t sets = 64;      // any count >= 1 (line index modulo sets)
    uint32_t ways = 4;
    uint32_t mshrs = 8; // >= 1
    uint64_t hitPs = 2000;

    uint64_t capacityBytes() const { return uint64_t(lineBytes) * sets * ways; }
    // sets = bytes / (lineBytes * ways) (at least 1).
    static CacheGeometry fromCapacity(uint64_t bytes, uint32_t lineBytes, uint32_t ways, uint32_t mshrs,
                                      uint64_t hitPs);
};

struct CacheCounts {
    uint64_t accesses = 0, hits = 0, misses = 0, merges = 0, mshrStalls = 0;
    CacheCounts& operator+=(const CacheCounts& o)
    {
        accesses += o.accesses;
        hits += o.hits;
        misses += o.misses;
        merges += o.merges;
        mshrStalls += o.mshrStalls;
        return *this;
    }
};

// accesses = hits + misses + merges (a stalled access is counted when it is served).
struct CacheStats {
    CacheCounts total;
    std::array<CacheCounts, kRegionCount> byRegion{};
    uint64_t fills = 0, evictions = 0;
    CacheStats& operator+=(const CacheStats& o)
    {
        total += o.total;
        for (int r = 0; r < kRegionCount; ++r) byRegion[size_t(r)] += o.byRegion[size_t(r)];
        fills += o.fills;
        evictions += o.evictions;
        return *this;
    }
};

enum class CacheOutcome : uint8_t { Hit, Merge, Miss, Stall };

class CacheModel {
public:
    explicit CacheModel(const CacheGeometry& g);
    const CacheGeometry& geometry() const { return m_g; }
    uint64_t lineOf(uint64_t addr) const { return addr >> m_lineShift; }
    uint64_t lineAddress(uint64_t line) const { return line << m_lineShift; }

    // --- AT: calls in time order ---
    // The access of `token` to the line holding addr. Miss: an MSHR now holds the
    // line with token as its first waiter, and the caller fetches the line. Merge:
    // token waits in the line's MSHR. Stall: nothing changed; retry after a fill()
    // (pass retried = true then, so the stall is counted once).
    CacheOutcome access(uint64_t addr, Region r, uint64_t token, bool retried = false);
    // The line holding addr arrived: installs it, frees its MSHR and returns its
    // waiters in arrival order (the missing access first).
    std::vector<uint64_t> fill(uint64_t addr);
    bool mshrFull() const { return m_mshr.size() >= m_g.mshrs; }
    size_t outstanding() const { return m_mshr.size(); }

    // --- LT: calls in any order ---
    struct LtResult {
        CacheOutcome outcome = CacheOutcome::Hit; // Hit, Merge or Miss (a stall shows as startPs > tPs + hitPs)
        uint64_t readyPs = 0;                     // Hit, Merge: when the data is ready
        uint64_t startPs = 0;                     // Miss: when the fill may leave (an MSHR is free)
    };
    // limitMshrs = false: MSHRs never stall (latencies only).
    LtResult ltAccess(uint64_t addr, Region r, uint64_t tPs, bool limitMshrs = true);
    // The fill of a miss from ltAccess left at startPs and arrived at readyPs.
    void ltFill(uint64_t addr, uint64_t startPs, uint64_t readyPs);
    // Nothing will be booked before nowPs any more.
    void ltPrune(uint64_t nowPs);

    // Tag state (for tests): is the line holding addr cached?
    bool contains(uint64_t addr) const;
    const CacheStats& stats() const { return m_stats; }

private:
    struct Way {
        uint64_t line = ~uint64_t(0);
        uint64_t lastUse = 0;
        bool valid = false;
    };
    static_assert(sizeof(Way) == 24, "MemoryBudget counts 24 bytes a line (kCacheTagBytesPerLine)");
    Way* find(uint64_t line);
    const Way* find(uint64_t line) const;
    Way& install(uint64_t line); // evicts the LRU way of its set
    void count(Region r, CacheOutcome o);
    uint64_t ltMshrFree(uint64_t tPs) const;

    CacheGeometry m_g;
    uint32_t m_lineShift = 6;
    std::vector<Way> m_ways;                                    // sets * ways
    uint64_t m_clock = 0;                                       // LRU stamps
    std::unordered_map<uint64_t, std::vector<uint64_t>> m_mshr; // AT: line -> waiters
    std::vector<std::pair<uint64_t, uint64_t>> m_ltMshr;        // LT: booked [start, end)
    std::unordered_map<uint64_t, uint64_t> m_ltPending;         // LT: line -> fill arrival, not yet installed
    uint64_t m_ltFillPs = 0, m_ltFills = 0;                     // LT: fill durations so far (their mean)
    CacheStats m_stats;
};

} // namespace grug
