// Caches in the timed platform (per-core L1, shared L2, table cache): hits stay bit
// for bit the functional ones, the kernels' reads (per region, per ray) do not
// change, and fewer bytes and requests reach DRAM than without caches. Each machine
// runs in a child process of its own (runTimedApart), so one test can compare a run
// with caches against one without.
#include <gtest/gtest.h>

#include "RayGenerators.h"
#include "TimedRun.h"
#include "image/ImageBuilder.h"
#include "procedural/Procedural.h"
#include "rays/RayGen.h"

using namespace grug;

namespace {

TimedSpec machine(TimedMode mode, bool caches)
{
    TimedSpec s;
    s.mode = mode;
    s.cores = 3;
    s.timing.raysInFlight = 4;
    s.quantumPs = 50000;
    s.dram.channels = 2;
    s.table.inDram = true;
    if (caches) {
        const uint64_t period = s.timing.corePeriodPs;
        s.l1.enabled = true;
        s.l1.geometry = CacheGeometry::fromCapacity(4 * 1024, 64, 4, 4, 2 * period);
        s.l2.enabled = true;
        s.l2.geometry = CacheGeometry::fromCapacity(64 * 1024, 64, 8, 16, 12 * period);
        s.tableCache.enabled = true;
        s.tableCache.geometry = CacheGeometry::fromCapacity(8 * 1024, 64, 4, 8, 2 * period);
    }
    return s;
}

uint64_t u(const nlohmann::json& j)
{
    return j.get<uint64_t>();
}

void checkCaches(TimedMode mode)
{
    const Scene scene = makeProcedural("proc:room:3000:4");
    ImageBuildParams bp;
    bp.grug.log2Cells = 5;
    const MemoryImage img = buildImage(scene, bp);
    std::vector<Ray> rays = primaryRays(chooseCamera(scene, "", 1.0f), 24, 24);
    const auto extra = test::randomRays(scene, 300, 5);
    rays.insert(rays.end(), extra.begin(), extra.end());
    const std::vector<RayJob> jobs = primaryJobs(rays, Query::Closest);

    const std::vector<Scheme> schemes = {Scheme::Kd, Scheme::Grug};
    std::vector<double> wall;
    const auto plain = runTimedApart(img, schemes, jobs, nullptr, machine(mode, false), &wall);
    const auto cached = runTimedApart(img, schemes, jobs, nullptr, machine(mode, true), &wall);
    ASSERT_EQ(plain.size(), 2u);
    ASSERT_EQ(cached.size(), 2u);
    for (size_t s = 0; s < 2; ++s) {
        const Scheme scheme = schemes[s];
        const char* name = schemeName(scheme);
        std::vector<Hit> fh;
        const SchemeStats f = runFunctional(img, scheme, rays, Query::Closest, &fh);
        const auto& c = cached[s];
        ASSERT_EQ(c.hits.size(), rays.size());
        size_t differ = 0;
        for (size_t i = 0; i < rays.size(); ++i) differ += !sameHit(fh[i], c.hits[i]);
        EXPECT_EQ(differ, 0u) << name << ": hits with caches must equal functional hits";
        uint64_t reads = 0, bytes = 0;
        for (int r = 0; r < kRegionCount; ++r) {
            EXPECT_EQ(c.functional.reads[size_t(r)], f.reads[size_t(r)]) << name << " " << regionName(Region(r));
            EXPECT_EQ(c.functional.bytes[size_t(r)], f.bytes[size_t(r)]);
            reads += f.reads[size_t(r)];
            bytes += f.bytes[size_t(r)];
        }
        EXPECT_EQ(c.functional.traversalReadsPerRay, f.traversalReadsPerRay) << name << ": traversal reads per ray";
        EXPECT_EQ(c.functional.readsPerRay, f.readsPerRay) << name << ": reads per ray";

        // Without caches every read reaches DRAM; with them only line fills do, and fewer.
        const auto pd = grug::stats::toJson(plain[s].report)["dram"];
        const auto cd = grug::stats::toJson(cached[s].report)["dram"];
        EXPECT_EQ(u(pd["latency"]["count"]), reads) << name;
        EXPECT_EQ(u(pd["bytes"]), bytes) << name;
        EXPECT_LT(u(cd["latency"]["count"]), reads / 2) << name << ": requests reaching DRAM";
        EXPECT_LT(u(cd["bytes"]), bytes) << name << ": bytes reaching DRAM";
        EXPECT_FALSE(grug::stats::toJson(plain[s].report).contains("caches"));

        const auto caches = grug::stats::toJson(c.report)["caches"];
        for (const char* level : {"l1", "l2"}) {
            const auto& l = caches[level];
            EXPECT_EQ(u(l["accesses"]), u(l["hits"]) + u(l["misses"]) + u(l["merges"])) << name << " " << level;
            EXPECT_GT(u(l["hits"]), 0u) << name << " " << level;
            EXPECT_GT(u(l["misses"]), 0u) << name << " " << level;
            uint64_t sum = 0;
            for (const auto& [region, counts] : l["by_region"].items()) sum += u(counts["accesses"]);
            EXPECT_EQ(sum, u(l["accesses"])) << name << " " << level;
        }
        // Every read a core makes goes through its L1 (at least one line access each).
        const uint64_t coreReads = reads - f.reads[size_t(Region::HashTable)];
        EXPECT_GE(u(caches["l1"]["accesses"]), coreReads) << name;
        EXPECT_EQ(caches["l1"]["per_core"].size(), 3u);
        // The L2 sees exactly the L1 fills (and the table cache's).
        uint64_t below = u(caches["l1"]["misses"]);
        if (scheme == Scheme::Grug) {
            const auto& t = caches["table_cache"];
            EXPECT_GT(u(t["hits"]), 0u);
            EXPECT_GE(u(t["accesses"]), f.reads[size_t(Region::HashTable)]);
            EXPECT_GT(u(t["by_region"]["hash_table"]["accesses"]), 0u);
            below += u(t["misses"]);
        } else {
            EXPECT_FALSE(caches.contains("table_cache"));
        }
        EXPECT_EQ(u(caches["l2"]["accesses"]), below) << name << ": same line size, one L2 access per fill";
        EXPECT_EQ(u(cd["latency"]["count"]), u(caches["l2"]["misses"])) << name << ": DRAM serves the L2's fills";
    }
}

} // namespace

TEST(Caches, ApproximatelyTimedKeepsHitsAndReads)
{
    checkCaches(TimedMode::At);
}

TEST(Caches, LooselyTimedKeepsHitsAndReads)
{
    checkCaches(TimedMode::Lt);
}
