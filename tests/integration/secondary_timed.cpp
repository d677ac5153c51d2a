// Secondary rays in the timed machine: the same rays and hits as the functional mode.
#include <unordered_map>

#include <gtest/gtest.h>

#include "TimedRun.h"
#include "image/ImageBuilder.h"
#include "procedural/Procedural.h"
#include "rays/RayGen.h"

using namespace grug;

namespace {
void check(TimedMode mode, uint64_t quantumPs)
{
    const Scene s = makeProcedural("proc:room:3000:2");
    ImageBuildParams bp;
    bp.grug.log2Cells = 4;
    const MemoryImage img = buildImage(s, bp);
    const std::vector<Ray> rays = primaryRays(chooseCamera(s, "", 1.0f), 20, 20);
    const EffectPolicy pol;
    const EffectReport fx = analyseEffects(s, pol);
    const SecondaryRays gen(s, fx, pol, 1);
    ASSERT_TRUE(gen.any());
    TimedSpec spec;
    spec.mode = mode;
    spec.quantumPs = quantumPs;
    spec.cores = 4;
    spec.dram.channels = 2;
    const auto timed = runTimed(img, {Scheme::Kd, Scheme::Grug}, primaryJobs(rays, Query::Closest), &gen, spec);
    for (size_t k = 0; k < 2; ++k) {
        const Scheme scheme = k == 0 ? Scheme::Kd : Scheme::Grug;
        std::vector<RayJob> jobs = primaryJobs(rays, Query::Closest);
        std::vector<Hit> hits;
        const SchemeStats f = runFunctionalJobs(img, scheme, jobs, &gen, &hits);
        const auto& t = timed[k];
        ASSERT_EQ(t.jobs.size(), jobs.size()) << schemeName(scheme);
        std::unordered_map<RayName, size_t, RayNameHash> byName;
        for (size_t i = 0; i < jobs.size(); ++i) byName[nameOf(jobs[i])] = i;
        size_t differ = 0;
        for (size_t i = 0; i < t.jobs.size(); ++i) {
            const size_t j = byName.at(nameOf(t.jobs[i]));
            differ +=
                t.jobs[i].query == Query::Closest ? !sameHit(t.hits[i], hits[j]) : t.hits[i].valid() != hits[j].valid();
        }
        EXPECT_EQ(differ, 0u) << schemeName(scheme);
        for (int r = 0; r < kRayTypeCount; ++r)
            EXPECT_EQ(t.functional.byType[size_t(r)].rays, f.byType[size_t(r)].rays) << rayTypeName(RayType(r));
        EXPECT_EQ(t.functional.totalReads(), f.totalReads());
    }
}
} // namespace

TEST(SecondaryTimed, AtSpawnsTheSameRaysAndHitsAsFunctional)
{
    check(TimedMode::At, 0);
}

// A large quantum lets cores run far apart: secondary rays spawned by one core
// must still wake another core that is synchronising (a lost wake-up once left
// rays unfinished here).
TEST(SecondaryTimed, LtWithALargeQuantumFinishesEveryRay)
{
    check(TimedMode::Lt, 10000000);
}
