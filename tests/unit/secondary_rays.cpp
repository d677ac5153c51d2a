// Scene-driven secondary rays: exactly the expected rays per type, none for absent
// effects, shadow rays as any-hit queries, identical across schemes.
#include <unordered_map>

#include <gtest/gtest.h>

#include "FunctionalRun.h"
#include "SceneFixtures.h"
#include "image/ImageBuilder.h"
#include "procedural/Procedural.h"
#include "rays/RayGen.h"
#include "rays/RayJobs.h"

using namespace grug;

namespace {

// A 4x4 floor at y = 0 seen from above by 8x8 rays that all hit it.
Scene floorScene(bool light, bool mirror)
{
    Scene s = test::emptyScene("floor");
    if (mirror) {
        s.materials[0].metallic = 1.0f;
        s.materials[0].roughness = 0.0f;
        s.materials[0].name = "mirror";
    }
    test::addTriangle(s, {-2, 0, -2}, {2, 0, -2}, {2, 0, 2});
    test::addTriangle(s, {-2, 0, -2}, {2, 0, 2}, {-2, 0, 2});
    if (light) {
        Light l;
        l.name = "bulb";
        l.type = LightType::Point;
        l.position = {0, 3, 0};
        s.lights.push_back(l);
    }
    return s;
}

std::vector<Ray> downRays()
{
    std::vector<Ray> rays;
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            Ray r;
            r.o = {-1.5f + 3.0f * float(x) / 7.0f, 5.0f, -1.5f + 3.0f * float(y) / 7.0f};
            r.d = glm::normalize(glm::vec3(0.1f, -1.0f, 0.05f));
            rays.push_back(r);
        }
    return rays;
}

struct TraceRun {
    SchemeStats stats;
    std::vector<RayJob> jobs;
    std::vector<Hit> hits;
};

TraceRun traceAll(const Scene& s, const std::vector<Ray>& rays, Scheme scheme, const EffectPolicy& pol)
{
    ImageBuildParams bp;
    bp.grug.log2Cells = 3;
    const MemoryImage img = buildImage(s, bp);
    const EffectReport fx = analyseEffects(s, pol);
    const SecondaryRays gen(s, fx, pol, 1);
    TraceRun r;
    r.jobs = primaryJobs(rays, Query::Closest);
    r.stats = runFunctionalJobs(img, scheme, r.jobs, gen.any() ? &gen : nullptr, &r.hits);
    return r;
}

uint64_t count(const TraceRun& r, RayType t)
{
    return r.stats.byType[int(t)].rays;
}

} // namespace

TEST(SecondaryRays, NoLightsNoMirrorsMeansPrimaryRaysOnly)
{
    const TraceRun r = traceAll(floorScene(false, false), downRays(), Scheme::Kd, EffectPolicy{});
    EXPECT_EQ(count(r, RayType::Primary), 64u);
    EXPECT_EQ(r.jobs.size(), 64u) << "absent effects spawn nothing";
    for (int t = 1; t < kRayTypeCount; ++t) EXPECT_EQ(r.stats.byType[size_t(t)].rays, 0u);
}

TEST(SecondaryRays, OneShadowRayPerHitAndLight)
{
    const TraceRun r = traceAll(floorScene(true, false), downRays(), Scheme::Kd, EffectPolicy{});
    EXPECT_EQ(count(r, RayType::Primary), 64u);
    EXPECT_EQ(count(r, RayType::Shadow), 64u) << "every primary ray hits the floor, one light";
    EXPECT_EQ(r.stats.byType[int(RayType::Shadow)].hits, 0u) << "nothing between the floor and the light";
    for (const RayJob& j : r.jobs) {
        if (j.type == RayType::Shadow) {
            EXPECT_EQ(j.query, Query::Any) << "shadow rays stop at their first hit";
        }
    }
}

TEST(SecondaryRays, MirrorsSpawnReflectionsUpToMaxDepth)
{
    EffectPolicy pol;
    const TraceRun r = traceAll(floorScene(false, true), downRays(), Scheme::Kd, pol);
    EXPECT_EQ(count(r, RayType::Reflection), 64u) << "reflections go up into empty space and miss";
    EXPECT_EQ(r.stats.byType[int(RayType::Reflection)].hits, 0u);
    pol.reflections = EffectPolicy::Mode::Off;
    EXPECT_EQ(traceAll(floorScene(false, true), downRays(), Scheme::Kd, pol).jobs.size(), 64u) << "off means off";
    pol = EffectPolicy{};
    pol.maxDepth = 0;
    EXPECT_EQ(traceAll(floorScene(false, true), downRays(), Scheme::Kd, pol).jobs.size(), 64u);
}

TEST(SecondaryRays, AmbientOcclusionOnlyWhenAsked)
{
    EffectPolicy pol;
    EXPECT_EQ(count(traceAll(floorScene(false, false), downRays(), Scheme::Kd, pol), RayType::Ao), 0u);
    pol.ao = EffectPolicy::Mode::On;
    pol.aoRays = 3;
    EXPECT_EQ(count(traceAll(floorScene(false, false), downRays(), Scheme::Kd, pol), RayType::Ao), 64u * 3u);
}

TEST(SecondaryRays, NoSelfIntersection)
{
    const TraceRun r = traceAll(floorScene(true, true), downRays(), Scheme::Kd, EffectPolicy{});
    for (size_t i = 0; i < r.jobs.size(); ++i) {
        if (r.jobs[i].type != RayType::Primary) {
            EXPECT_FALSE(r.hits[i].valid()) << "ray " << i << " hit its own floor";
        }
    }
}

TEST(SecondaryRays, LitRoomWithMirrorIsIdenticalAcrossSchemes)
{
    const Scene s = makeProcedural("proc:room:3000:2");
    const std::vector<Ray> rays = primaryRays(chooseCamera(s, "", 1.0f), 32, 32);
    const TraceRun kd = traceAll(s, rays, Scheme::Kd, EffectPolicy{});
    const TraceRun gr = traceAll(s, rays, Scheme::Grug, EffectPolicy{});
    EXPECT_GT(count(kd, RayType::Shadow), 0u);
    EXPECT_GT(count(kd, RayType::Reflection), 0u);
    EXPECT_GT(count(kd, RayType::Refraction), 0u);
    ASSERT_EQ(kd.jobs.size(), gr.jobs.size());
    std::unordered_map<RayName, size_t, RayNameHash> byName;
    for (size_t i = 0; i < gr.jobs.size(); ++i) byName[nameOf(gr.jobs[i])] = i;
    size_t differ = 0;
    for (size_t i = 0; i < kd.jobs.size(); ++i) {
        const size_t k = byName.at(nameOf(kd.jobs[i]));
        const bool same = kd.jobs[i].query == Query::Closest ? sameHit(kd.hits[i], gr.hits[k])
                                                             : kd.hits[i].valid() == gr.hits[k].valid();
        differ += !same;
    }
    EXPECT_EQ(differ, 0u);
    for (int t = 0; t < kRayTypeCount; ++t) EXPECT_EQ(kd.stats.byType[size_t(t)].rays, gr.stats.byType[size_t(t)].rays);
}

TEST(SecondaryRays, ForestWithoutLightsPaysNothingForShadows)
{
    const Scene s = makeProcedural("proc:forest:3000:1");
    const std::vector<Ray> rays = primaryRays(chooseCamera(s, "", 1.0f), 24, 24);
    const TraceRun r = traceAll(s, rays, Scheme::Grug, EffectPolicy{});
    EXPECT_EQ(r.jobs.size(), rays.size());
    const SchemeStats plain = runFunctional(buildImage(s,
                                                       [] {
                                                           ImageBuildParams bp;
                                                           bp.grug.log2Cells = 3;
                                                           return bp;
                                                       }()),
                                            Scheme::Grug, rays, Query::Closest, nullptr);
    EXPECT_EQ(r.stats.totalReads(), plain.totalReads()) << "the same work as a primary-only run";
}
