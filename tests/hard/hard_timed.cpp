// The hard rays through the timed platform: a few hundred rays from cases 4-8, 14 and 15
// (in-plane, edge-line, every sign of zero, denormal and zero directions, NaN and
// infinity, misses and box-touching rays, spawned rays) on the hard scene, run by
// runTimed for both schemes side by side. Expected: hits identical to the functional
// mode (bit for bit), the same reads per region and per ray. One SystemC elaboration per
// process, so each TEST calls runTimed once (ctest runs each TEST in its own process).
#include <gtest/gtest.h>

#include "HardCases.h"
#include "TimedRun.h"

using namespace grug;
using namespace grug::hard;

namespace {

std::vector<Ray> timedRays(const Scene& s, const GridSpace& g)
{
    std::vector<Ray> rays;
    auto add = [&](const std::vector<Ray>& v, size_t most) {
        for (size_t i = 0; i < v.size() && i < most; ++i) rays.push_back(v[i]);
    };
    std::vector<std::pair<int, float>> planes;
    for (int a = 0; a < 3; ++a)
        for (float p : gridPlanes(g, a, true)) planes.push_back({a, p});
    const std::vector<Ray> inPlane = planeRays(s, planes, 100, 501); // case 4
    add(inPlane, 100);
    add(edgeLineRays(g, 60, 502), 60);                                           // case 5
    for (const Ray& r : edgeLineRays(g, 12, 507)) add(signedZeroVariants(r), 8); // case 6
    add(denormalRays(40, 503), 40);                                              // case 7
    rays.push_back(makeRay({-0.5f, -5e-41f, 5e-41f}, {1, 1e-40f, -1e-40f}));     // case 7, denormal offset
    rays.push_back(makeRay({0.5f, 0.5f, 0.5f}, glm::vec3(0)));                   // case 7, zero direction
    add(nonFiniteRays(), 64);                                                    // case 8
    add(boxEdgeRays(), 32);                                                      // case 14
    test::Rng rng(504);
    for (int k = 0; k < 30; ++k) { // case 14: far misses
        const glm::vec3 o = glm::vec3(0.5f) + 4.0f * randomUnit(rng);
        rays.push_back(makeRay(o, glm::normalize(o - glm::vec3(0.5f)) + 0.2f * randomUnit(rng)));
    }
    add(spawnedRays(s, test::randomRays(s, 40, 505), 506), 120); // case 15
    return rays;
}

void checkTimedAgainstFunctional(TimedMode mode)
{
    const Scene s = hardScene();
    ImageBuildParams bp;
    bp.grug.log2Cells = 4;
    bp.grug.fixedBits = 24;
    bp.grug.threshold = Threshold::Prims;
    bp.grug.thresholdValue = 1;
    const MemoryImage img = buildImage(s, bp);
    const std::vector<Ray> rays = timedRays(s, img.constants.grid());
    ASSERT_GE(rays.size(), 300u);

    TimedSpec spec;
    spec.mode = mode;
    spec.cores = 3;
    spec.timing.raysInFlight = 4;
    spec.quantumPs = 50000;
    spec.dram.channels = 2;
    spec.quiet = true;
    const auto timed = runTimed(img, {Scheme::Kd, Scheme::Grug}, rays, Query::Closest, spec);
    ASSERT_EQ(timed.size(), 2u);
    for (size_t k = 0; k < 2; ++k) {
        const Scheme scheme = k == 0 ? Scheme::Kd : Scheme::Grug;
        std::vector<Hit> fh;
        const SchemeStats f = runFunctional(img, scheme, rays, Query::Closest, &fh);
        const TimedSchemeResult& t = timed[k];
        ASSERT_EQ(t.hits.size(), rays.size());
        size_t differ = 0;
        for (size_t i = 0; i < rays.size(); ++i)
            if (!identicalHit(fh[i], t.hits[i]) && differ++ < 5)
                ADD_FAILURE() << schemeName(scheme) << " ray " << i << " " << describeRay(rays[i]) << ": functional "
                              << describeHit(fh[i]) << ", timed " << describeHit(t.hits[i]);
        EXPECT_EQ(differ, 0u) << schemeName(scheme) << ": timed hits must equal functional hits";
        for (int r = 0; r < kRegionCount; ++r)
            EXPECT_EQ(t.functional.reads[size_t(r)], f.reads[size_t(r)])
                << schemeName(scheme) << " " << regionName(Region(r));
        EXPECT_EQ(t.functional.readsPerRay, f.readsPerRay) << schemeName(scheme) << ": reads per ray";
        EXPECT_EQ(t.functional.ops.hashLookups, f.ops.hashLookups);
        EXPECT_EQ(t.functional.ops.ddaSteps, f.ops.ddaSteps);
        EXPECT_EQ(t.functional.validRays, f.validRays);
        EXPECT_GT(f.hits, rays.size() / 4) << "the selection must hit the scene often";
        EXPECT_LT(f.validRays, rays.size()) << "and include invalid rays";
        // The invalid rays and the misses outside the box read nothing in either mode.
        for (size_t i = 0; i < rays.size(); ++i)
            if (!rayIsValid(rays[i])) {
                EXPECT_EQ(f.readsPerRay[i], 0u) << describeRay(rays[i]);
            }
    }
}

} // namespace

TEST(HardTimed, ApproximatelyTimedMatchesFunctionalOnHardRays)
{
    checkTimedAgainstFunctional(TimedMode::At);
}

TEST(HardTimed, LooselyTimedMatchesFunctionalOnHardRays)
{
    checkTimedAgainstFunctional(TimedMode::Lt);
}
