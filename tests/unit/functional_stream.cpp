// The streamed functional run (FunctionalStream.h) against the whole-run driver: the
// same figures, hits and distributions at every chunk size, with secondary rays; the
// histograms behind stats.json's distributions against the sorted per-ray values;
// schemes compared ray for ray; the camera's rays made a chunk at a time.
#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "FunctionalStream.h"
#include "Report.h"
#include "image/ImageBuilder.h"
#include "procedural/Procedural.h"
#include "rays/RayGen.h"

using namespace grug;

namespace {

class VectorRays final : public PrimaryRays {
public:
    explicit VectorRays(std::vector<Ray> rays) : m_rays(std::move(rays)) {}
    bool next(std::vector<Ray>& out, size_t max) override
    {
        const size_t n = std::min(max, m_rays.size() - m_next);
        out.assign(m_rays.begin() + std::ptrdiff_t(m_next), m_rays.begin() + std::ptrdiff_t(m_next + n));
        m_next += n;
        return n > 0;
    }

private:
    std::vector<Ray> m_rays;
    size_t m_next = 0;
};

void expectSameStats(const SchemeStats& a, const SchemeStats& b)
{
    EXPECT_EQ(a.rays, b.rays);
    EXPECT_EQ(a.validRays, b.validRays);
    EXPECT_EQ(a.hits, b.hits);
    EXPECT_EQ(a.reads, b.reads);
    EXPECT_EQ(a.bytes, b.bytes);
    EXPECT_EQ(a.ops.nodeVisits, b.ops.nodeVisits);
    EXPECT_EQ(a.ops.triTests, b.ops.triTests);
    EXPECT_EQ(a.ops.hashLookups, b.ops.hashLookups);
    EXPECT_EQ(a.ops.ddaSteps, b.ops.ddaSteps);
    for (int t = 0; t < kRayTypeCount; ++t) {
        EXPECT_EQ(a.byType[size_t(t)].rays, b.byType[size_t(t)].rays) << rayTypeName(RayType(t));
        EXPECT_EQ(a.byType[size_t(t)].reads, b.byType[size_t(t)].reads) << rayTypeName(RayType(t));
        EXPECT_EQ(a.byType[size_t(t)].hits, b.byType[size_t(t)].hits) << rayTypeName(RayType(t));
    }
    EXPECT_EQ(stats::toJson(functionalReport(a)).dump(), stats::toJson(functionalReport(b)).dump());
}

struct Fixture {
    Scene scene = makeRoom(3000, 7);
    MemoryImage img;
    EffectPolicy policy;
    EffectReport fx;
    std::vector<Ray> rays;
    Fixture()
    {
        ImageBuildParams bp;
        bp.grug.log2Cells = 4;
        img = buildImage(scene, bp);
        policy.shadows = EffectPolicy::Mode::On;
        policy.ao = EffectPolicy::Mode::On;
        policy.aoRays = 2;
        fx = analyseEffects(scene, policy);
        rays = primaryRays(autoFrame(scene.bounds(), 1.0f), 23, 19); // 437 rays: chunks never divide it
    }
};

} // namespace

TEST(FunctionalStream, SameResultsAsOneWholeRunAtEveryChunkSize)
{
    const Fixture f;
    const SecondaryRays gen(f.scene, f.fx, f.policy, 3);
    ASSERT_TRUE(gen.any());
    std::vector<SchemeStats> whole;
    std::vector<std::vector<Hit>> wholeHits(2);
    std::vector<std::vector<RayJob>> wholeJobs(2);
    for (int s = 0; s < 2; ++s) {
        wholeJobs[s] = primaryJobs(f.rays, Query::Closest);
        whole.push_back(runFunctionalJobs(f.img, Scheme(s), wholeJobs[s], &gen, &wholeHits[s]));
    }
    ASSERT_GT(wholeJobs[0].size(), f.rays.size() * 2) << "the fixture must spawn secondary rays";
    for (size_t chunk : {size_t(1), size_t(7), size_t(100), size_t(100000)}) {
        VectorRays src(f.rays);
        StreamOptions opt;
        opt.schemes = {Scheme::Kd, Scheme::Grug};
        opt.secondary = &gen;
        opt.chunkRays = chunk;
        std::vector<Hit> primaryHits;
        size_t jobs = 0;
        const StreamOutcome o = runFunctionalStream(f.img, src, opt, [&](const ChunkResults& c) {
            EXPECT_EQ(c.firstRay, primaryHits.size());
            EXPECT_LE(c.primaries, chunk);
            for (size_t i = 0; i < c.primaries; ++i) {
                EXPECT_EQ(c.jobs[0][i].pixel, c.firstRay + i);
                primaryHits.push_back(c.hits[0][i]);
            }
            jobs += c.jobs[1].size();
        });
        SCOPED_TRACE("chunk " + std::to_string(chunk));
        EXPECT_EQ(o.primaries, f.rays.size());
        EXPECT_EQ(o.mismatches, 0u);
        EXPECT_EQ(jobs, wholeJobs[1].size());
        for (int s = 0; s < 2; ++s) expectSameStats(o.stats[size_t(s)], whole[size_t(s)]);
        ASSERT_EQ(primaryHits.size(), f.rays.size());
        for (size_t i = 0; i < f.rays.size(); ++i) EXPECT_TRUE(sameHit(primaryHits[i], wholeHits[0][i])) << i;
        EXPECT_TRUE(o.stats[0].readsPerRay.empty()) << "a stream keeps no per-ray vectors";
    }
}

TEST(FunctionalStream, CameraRaysInChunksAreTheFramesRays)
{
    const Fixture f;
    const Camera cam = autoFrame(f.scene.bounds(), 23.0f / 19.0f);
    const std::vector<Ray> all = primaryRays(cam, 23, 19);
    CameraPrimaries src(cam, 23, 19);
    std::vector<Ray> chunk, joined;
    while (src.next(chunk, 10)) joined.insert(joined.end(), chunk.begin(), chunk.end());
    ASSERT_EQ(joined.size(), all.size());
    for (size_t i = 0; i < all.size(); ++i) {
        EXPECT_EQ(joined[i].o, all[i].o) << i;
        EXPECT_EQ(joined[i].d, all[i].d) << i;
    }
}

TEST(FunctionalStream, HitComparisonCountsEveryDifference)
{
    std::vector<std::vector<RayJob>> jobs(2, primaryJobs(std::vector<Ray>(4), Query::Closest));
    std::vector<std::vector<Hit>> hits(2, std::vector<Hit>(4));
    HitComparison same({Scheme::Kd, Scheme::Grug});
    same.add(jobs, hits);
    EXPECT_EQ(same.mismatches(), 0u);
    hits[1][2].prim = 5;
    hits[1][2].t = 1.0f;
    jobs[1].pop_back(); // a ray the second scheme lacks: one for the count, not per chunk
    hits[1].pop_back();
    HitComparison diff({Scheme::Kd, Scheme::Grug});
    diff.add(jobs, hits);
    diff.add(jobs, hits);
    EXPECT_EQ(diff.mismatches(), 2u + 1u) << "two differing hits, one scheme with a different ray count";
}

TEST(CountHistogram, PercentilesAndMeanEqualTheSortedValues)
{
    std::mt19937 rng(5);
    for (size_t n : {size_t(1), size_t(2), size_t(99), size_t(1000), size_t(20001)}) {
        std::vector<uint32_t> v(n);
        CountHistogram h;
        for (auto& x : v) {
            const uint32_t r = rng();
            x = (r & 7) == 0 ? 65536u + (r >> 8) : r % 300; // dense values and a sparse tail past 2^16
            h.add(x);
        }
        const Distribution a = distribution(v), b = distribution(h);
        EXPECT_EQ(a.mean, b.mean) << n;
        EXPECT_EQ(a.p50, b.p50) << n;
        EXPECT_EQ(a.p90, b.p90) << n;
        EXPECT_EQ(a.p99, b.p99) << n;
        EXPECT_EQ(a.max, b.max) << n;
        std::sort(v.begin(), v.end());
        for (size_t r = 0; r < n; r += 1 + n / 50) EXPECT_EQ(h.atRank(r), v[r]) << n << " rank " << r;
    }
    const Distribution empty = distribution(CountHistogram{});
    EXPECT_EQ(empty.max, 0u);
    EXPECT_EQ(empty.mean, 0.0);
}
