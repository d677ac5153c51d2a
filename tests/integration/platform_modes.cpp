// The whole timed platform against the functional mode: identical hits and read
// counts in AT and LT, for both schemes. Each TEST elaborates its own machine, so
// run them through ctest (one process per test), as SystemC requires.
#include <gtest/gtest.h>

#include "RayGenerators.h"
#include "TimedRun.h"
#include "image/ImageBuilder.h"
#include "procedural/Procedural.h"
#include "rays/RayGen.h"

using namespace grug;

namespace {

TimedSpec smallMachine(TimedMode mode)
{
    TimedSpec s;
    s.mode = mode;
    s.cores = 3;
    s.timing.raysInFlight = 4;
    s.quantumPs = 50000;
    s.dram.channels = 2;
    return s;
}

void checkAgainstFunctional(TimedMode mode)
{
    const Scene scene = makeProcedural("proc:room:3000:4");
    ImageBuildParams bp;
    bp.grug.log2Cells = 5;
    const MemoryImage img = buildImage(scene, bp);
    std::vector<Ray> rays = primaryRays(chooseCamera(scene, "", 1.0f), 24, 24);
    const auto extra = test::randomRays(scene, 300, 5);
    rays.insert(rays.end(), extra.begin(), extra.end());

    const auto timed = runTimed(img, {Scheme::Kd, Scheme::Grug}, rays, Query::Closest, smallMachine(mode));
    ASSERT_EQ(timed.size(), 2u);
    for (size_t s = 0; s < 2; ++s) {
        const Scheme scheme = s == 0 ? Scheme::Kd : Scheme::Grug;
        std::vector<Hit> fh;
        const SchemeStats f = runFunctional(img, scheme, rays, Query::Closest, &fh);
        const auto& t = timed[s];
        size_t differ = 0;
        for (size_t i = 0; i < rays.size(); ++i) differ += !sameHit(fh[i], t.hits[i]);
        EXPECT_EQ(differ, 0u) << schemeName(scheme) << ": timed hits must equal functional hits";
        for (int r = 0; r < kRegionCount; ++r) {
            EXPECT_EQ(t.functional.reads[size_t(r)], f.reads[size_t(r)])
                << schemeName(scheme) << " " << regionName(Region(r));
            EXPECT_EQ(t.functional.bytes[size_t(r)], f.bytes[size_t(r)]);
        }
        EXPECT_EQ(t.functional.traversalReadsPerRay, f.traversalReadsPerRay) << "read counts per ray";
        EXPECT_EQ(t.functional.ops.ddaSteps, f.ops.ddaSteps);
        EXPECT_GT(grug::stats::toJson(t.report)["total_cycles"].get<uint64_t>(), 0u);
        EXPECT_GT(grug::stats::toJson(t.report)["dram"]["bytes"].get<uint64_t>(), 0u);
    }
    const auto ov = grug::stats::toJson(timed[1].report)["overlap"];
    EXPECT_GT(ov["dda_busy_ns"].get<double>(), 0.0);
    EXPECT_LE(ov["hidden_fraction"].get<double>() + ov["exposed_fraction"].get<double>(), 1.0 + 1e-9);
}

} // namespace

TEST(PlatformModes, ApproximatelyTimedMatchesFunctional)
{
    checkAgainstFunctional(TimedMode::At);
}

TEST(PlatformModes, LooselyTimedMatchesFunctional)
{
    checkAgainstFunctional(TimedMode::Lt);
}
