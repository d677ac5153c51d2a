// The cache kernel against closed forms: a stream that fits misses once per line,
// a stride of sets x line thrashes, LRU order, MSHR merges and stalls (AT and LT),
// hit latency.
#include <gtest/gtest.h>

#include "CacheModel.h"

using namespace grug;

namespace {

CacheGeometry geom(uint32_t sets, uint32_t ways, uint32_t line = 64, uint32_t mshrs = 8, uint64_t hitPs = 2000)
{
    CacheGeometry g;
    g.sets = sets;
    g.ways = ways;
    g.lineBytes = line;
    g.mshrs = mshrs;
    g.hitPs = hitPs;
    return g;
}

// AT access whose miss is filled at once (a blocking cache).
CacheOutcome touch(CacheModel& c, uint64_t addr, Region r = Region::KdNodes)
{
    const CacheOutcome o = c.access(addr, r, 0);
    if (o == CacheOutcome::Miss) c.fill(addr);
    return o;
}

} // namespace

TEST(CacheModel, GeometryFromCapacity)
{
    const CacheGeometry g = CacheGeometry::fromCapacity(16 * 1024, 64, 4, 8, 1000);
    EXPECT_EQ(g.sets, 64u);
    EXPECT_EQ(g.capacityBytes(), 16u * 1024u);
    EXPECT_EQ(CacheGeometry::fromCapacity(64, 64, 4, 1, 0).sets, 1u); // never zero sets
}

TEST(CacheModel, StreamThatFitsMissesOncePerLine)
{
    const uint32_t sets = 8, ways = 4, line = 64;
    CacheModel c(geom(sets, ways, line));
    const uint64_t bytes = uint64_t(sets) * ways * line; // exactly the capacity
    const uint64_t step = 16, passes = 5;
    for (uint64_t p = 0; p < passes; ++p)
        for (uint64_t a = 0; a < bytes; a += step) touch(c, 0x10000 + a);
    const uint64_t lines = bytes / line, accesses = passes * bytes / step;
    EXPECT_EQ(c.stats().total.misses, lines);
    EXPECT_EQ(c.stats().total.hits, accesses - lines);
    EXPECT_EQ(c.stats().total.accesses, accesses);
    EXPECT_EQ(c.stats().fills, lines);
    EXPECT_EQ(c.stats().evictions, 0u);
    EXPECT_EQ(c.stats().byRegion[size_t(Region::KdNodes)].misses, lines);
}

TEST(CacheModel, StrideOfSetsTimesLineThrashes)
{
    const uint32_t sets = 16, ways = 4, line = 32;
    CacheModel c(geom(sets, ways, line));
    const uint64_t stride = uint64_t(sets) * line; // every address maps to set 0
    // Up to `ways` distinct lines: misses once, then hits.
    for (int p = 0; p < 3; ++p)
        for (uint32_t k = 0; k < ways; ++k) touch(c, k * stride);
    EXPECT_EQ(c.stats().total.misses, ways);
    EXPECT_EQ(c.stats().total.hits, 2u * ways);
    // ways + 1 lines in a cycle: LRU always evicts the next one needed, so every access misses.
    CacheModel t(geom(sets, ways, line));
    const uint64_t rounds = 6;
    for (uint64_t p = 0; p < rounds; ++p)
        for (uint32_t k = 0; k <= ways; ++k) EXPECT_EQ(touch(t, k * stride), CacheOutcome::Miss);
    EXPECT_EQ(t.stats().total.misses, rounds * (ways + 1));
    EXPECT_EQ(t.stats().total.hits, 0u);
    EXPECT_EQ(t.stats().evictions, rounds * (ways + 1) - ways);
}

TEST(CacheModel, LeastRecentlyUsedIsEvicted)
{
    CacheModel c(geom(1, 2, 64));
    touch(c, 0);   // A
    touch(c, 64);  // B
    touch(c, 0);   // A again: B is now least recently used
    touch(c, 128); // C evicts B
    EXPECT_TRUE(c.contains(0));
    EXPECT_FALSE(c.contains(64));
    EXPECT_TRUE(c.contains(128));
    touch(c, 64); // B evicts A (C was used after A)
    EXPECT_FALSE(c.contains(0));
    EXPECT_TRUE(c.contains(128));
}

TEST(CacheModel, MshrMergeAndStall)
{
    CacheModel c(geom(4, 2, 64, 2));
    EXPECT_EQ(c.access(0, Region::Triangles, 1), CacheOutcome::Miss);
    EXPECT_EQ(c.access(8, Region::Triangles, 2), CacheOutcome::Merge); // same line, outstanding
    EXPECT_EQ(c.access(64, Region::Triangles, 3), CacheOutcome::Miss);
    EXPECT_TRUE(c.mshrFull());
    EXPECT_EQ(c.access(128, Region::KdNodes, 4), CacheOutcome::Stall);
    EXPECT_EQ(c.access(128, Region::KdNodes, 4, true), CacheOutcome::Stall); // a retry is not a second stall
    EXPECT_EQ(c.access(0, Region::Triangles, 5), CacheOutcome::Merge);
    EXPECT_EQ(c.fill(0), (std::vector<uint64_t>{1, 2, 5}));
    EXPECT_FALSE(c.mshrFull());
    EXPECT_EQ(c.access(128, Region::KdNodes, 4, true), CacheOutcome::Miss);
    EXPECT_EQ(c.access(4, Region::Triangles, 6), CacheOutcome::Hit);
    const CacheStats& s = c.stats();
    EXPECT_EQ(s.total.misses, 3u);
    EXPECT_EQ(s.total.merges, 2u);
    EXPECT_EQ(s.total.mshrStalls, 1u);
    EXPECT_EQ(s.total.hits, 1u);
    EXPECT_EQ(s.total.accesses, 6u);
    EXPECT_EQ(s.byRegion[size_t(Region::KdNodes)].mshrStalls, 1u);
    EXPECT_EQ(s.byRegion[size_t(Region::Triangles)].merges, 2u);
    EXPECT_EQ(c.fill(64), (std::vector<uint64_t>{3}));
    EXPECT_EQ(c.fill(128), (std::vector<uint64_t>{4}));
    EXPECT_EQ(c.outstanding(), 0u);
}

TEST(CacheModel, HitLatencyAndLtBookings)
{
    const uint64_t hit = 3000;
    CacheModel c(geom(4, 2, 64, 1, hit));
    // A miss: the fill may leave after the tag check.
    auto a = c.ltAccess(0, Region::KdNodes, 1000);
    EXPECT_EQ(a.outcome, CacheOutcome::Miss);
    EXPECT_EQ(a.startPs, 1000 + hit);
    c.ltFill(0, a.startPs, 50000);
    // Before the fill arrives: a merge, ready with the fill.
    auto m = c.ltAccess(16, Region::KdNodes, 2000);
    EXPECT_EQ(m.outcome, CacheOutcome::Merge);
    EXPECT_EQ(m.readyPs, 50000u);
    // The only MSHR is busy until 50000: a second line's miss stalls until then.
    auto b = c.ltAccess(64, Region::KdNodes, 2000);
    EXPECT_EQ(b.outcome, CacheOutcome::Miss);
    EXPECT_EQ(b.startPs, 50000u);
    c.ltFill(64, b.startPs, 90000);
    EXPECT_EQ(c.stats().total.mshrStalls, 1u);
    // After the fill: a hit, ready hit latency after the access.
    auto h = c.ltAccess(0, Region::KdNodes, 60000);
    EXPECT_EQ(h.outcome, CacheOutcome::Hit);
    EXPECT_EQ(h.readyPs, 60000 + hit);
    // A booked fill takes its way only once the kernel's time passes its arrival.
    EXPECT_FALSE(c.contains(0));
    // Pruned bookings are forgotten; the live one still holds the MSHR.
    c.ltPrune(60000);
    EXPECT_TRUE(c.contains(0));   // arrived at 50000
    EXPECT_FALSE(c.contains(64)); // arrives at 90000
    auto e = c.ltAccess(192, Region::KdNodes, 60000);
    EXPECT_EQ(e.startPs, 90000u);
    EXPECT_EQ(c.stats().total.mshrStalls, 2u);
    // Without the MSHR limit (lt.contention = false) a miss never waits.
    auto f = c.ltAccess(256, Region::KdNodes, 60000, false);
    EXPECT_EQ(f.startPs, 60000 + hit);
}
