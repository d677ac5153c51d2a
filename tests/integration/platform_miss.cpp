// Analytical: a ray that misses the scene costs exactly the hash-and-miss path.
#include <gtest/gtest.h>

#include "SceneFixtures.h"
#include "TimedRun.h"
#include "image/ImageBuilder.h"

using namespace grug;

TEST(PlatformMiss, RayThroughEmptySpaceCostsExactlyTheHashAndMissPath)
{
    // Two small triangles at the corners of a 16^3 grid; the ray crosses an empty group.
    Scene s = test::emptyScene("corners");
    test::addTriangle(s, {0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0});
    test::addTriangle(s, {9.9f, 10, 10}, {10, 9.9f, 10}, {10, 10, 9.9f});
    ImageBuildParams bp;
    bp.grug.log2Cells = 4;
    bp.grug.threshold = Threshold::Cells; // every cell its own group: the ray's cell is empty
    bp.grug.thresholdValue = 1;
    const MemoryImage img = buildImage(s, bp);
    Ray r;
    r.o = {5.0f, 5.0f, -1.0f};
    r.d = {0, 0, 1};
    r.tmax = 1.5f; // ends inside the first group it reaches

    TimedSpec spec;
    spec.mode = TimedMode::At;
    spec.cores = 1;
    spec.timing.raysInFlight = 1;
    spec.dram.channels = 1;
    spec.dram.clockMHz = 1000.0; // same clock as the core: every edge lines up
    const auto res = runTimed(img, {Scheme::Grug}, {r}, Query::Closest, spec);
    const auto& f = res[0].functional;
    ASSERT_EQ(f.reads[int(Region::HashTable)], 1u);
    ASSERT_EQ(f.reads[int(Region::GrugRecords)], 1u);
    ASSERT_EQ(f.totalReads(), 2u) << "an empty group is only a table and a record read";

    const CoreTiming& t = spec.timing;
    const uint64_t cyc = t.corePeriodPs;
    const uint64_t tableAt = (t.cyclesRaySetup + t.hashInitCycles + t.hashCycles) * cyc;
    const uint64_t tableDone = tableAt + spec.table.latencyCycles * cyc;
    // Record read: interconnect latency both ways, one response cycle, idle DRAM read.
    const uint64_t dram = uint64_t(spec.dram.tRcd + spec.dram.tCl + spec.dram.tBurst) * cyc;
    const uint64_t recordDone = tableDone + spec.noc.latencyCycles * cyc + dram + cyc + spec.noc.latencyCycles * cyc;
    const uint64_t dda = (t.ddaInitCycles + f.ops.ddaSteps) * cyc;
    const uint64_t retire = recordDone + dda + t.doneCycles * cyc;
    EXPECT_EQ(res[0].cyclesPerRay[0], retire / cyc);
    EXPECT_EQ(grug::stats::toJson(res[0].report)["total_cycles"].get<uint64_t>(), retire / cyc);
}
