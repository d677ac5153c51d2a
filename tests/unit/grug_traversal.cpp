// GrUG returns exactly the brute-force hit, and the kd baseline's, on seeded
// random and adversarial rays, on several scenes and grid sizes; and its hash
// table and forest satisfy their invariants.
#include <set>

#include <gtest/gtest.h>

#include "Oracle.h"
#include "RayGenerators.h"
#include "SceneFixtures.h"
#include "TestSupport.h"
#include "accel/Clip.h"
#include "image/ImageBuilder.h"
#include "procedural/Procedural.h"
#include "scene/GltfLoader.h"

using namespace grug;

namespace {

ImageBuildParams gridParams(int log2Cells, int bits = 24)
{
    ImageBuildParams p;
    p.grug.log2Cells = log2Cells;
    p.grug.fixedBits = bits;
    return p;
}

// Rays lying in grid planes and starting on them, which stress the integer space.
std::vector<Ray> gridPlaneRays(const Scene& s, const GridSpace& g, size_t n, uint64_t seed)
{
    std::vector<std::pair<int, float>> planes;
    for (int a = 0; a < 3; ++a)
        for (uint32_t c = 0; c <= g.cells[a]; c += std::max(1u, g.cells[a] / 8)) {
            const float f = float(g.cellPlane(a, c));
            if (double(f) == g.cellPlane(a, c)) planes.push_back({a, f});
        }
    return test::inPlaneRays(s, planes, n, seed);
}

void checkGrug(const Scene& s, int log2Cells, size_t nRays, uint64_t seed)
{
    const MemoryImage img = buildImage(s, gridParams(log2Cells));
    std::vector<Ray> rays = test::randomRays(s, nRays, seed);
    const auto adv = test::adversarialRays(s, nRays, seed + 1);
    rays.insert(rays.end(), adv.begin(), adv.end());
    const auto planes = gridPlaneRays(s, img.constants.grid(), nRays / 2, seed + 2);
    rays.insert(rays.end(), planes.begin(), planes.end());

    test::expectGrugMatchesOracleAndKd(s, img, rays, "grid 2^" + std::to_string(log2Cells));
}

} // namespace

TEST(GrugTraversal, RandomSoupAtManyGridSizes)
{
    const Scene s = test::randomSoup(1500, 3);
    for (int k : {0, 1, 2, 4, 6, 8}) checkGrug(s, k, 1200, 100 + uint64_t(k));
}

TEST(GrugTraversal, GridFinerThanTheTriangles)
{
    const Scene s = test::randomSoup(200, 4, 0.01f);
    checkGrug(s, 8, 1500, 200);
}

TEST(GrugTraversal, QuadGridWithEdgesOnCellPlanes)
{
    // 16x16 unit quads over a 16-unit extent: every quad edge is a cell plane at 16 cells.
    const Scene s = test::quadGrid(16, 16);
    for (int k : {2, 4, 5}) checkGrug(s, k, 1500, 300 + uint64_t(k));
}

TEST(GrugTraversal, ProceduralScenes)
{
    checkGrug(makeProcedural("proc:room:4000:3"), 5, 1500, 400);
    checkGrug(makeProcedural("proc:terrain:4000:5"), 6, 1500, 410);
    checkGrug(makeProcedural("proc:forest:6000:9"), 6, 1500, 420);
}

TEST(GrugTraversal, CornellBoxSpheres)
{
    GRUG_REQUIRE_SHARED_SCENE(path, "cornell_box_spheres.glb");
    const Scene s = loadGltf(path);
    for (int k : {3, 7}) checkGrug(s, k, 1500, 500 + uint64_t(k));
}

TEST(GrugTraversal, StanfordBunny)
{
    GRUG_REQUIRE_SHARED_SCENE(path, "stanford_bunny.glb");
    checkGrug(loadGltf(path), 7, 400, 600);
}

TEST(GrugForest, HashTableTilesTheGridWithDisjointGroups)
{
    const Scene s = makeProcedural("proc:room:3000:2");
    for (int k : {0, 3, 5}) {
        GrugBuildParams p;
        p.log2Cells = k;
        const GrugForest f = buildGrug(s, p);
        test::expectForestTilesGrid(f);
    }
}

TEST(GrugForest, EveryGroupListsEveryTriangleTouchingIt)
{
    const Scene s = test::randomSoup(800, 8);
    GrugBuildParams p;
    p.log2Cells = 4;
    const GrugForest f = buildGrug(s, p);
    for (const GroupRecord& rec : f.records) {
        std::set<uint32_t> listed;
        if (rec.root != kNoSubtree) {
            std::vector<uint32_t> stack{rec.root};
            while (!stack.empty()) {
                const KdNode n = f.nodes[stack.back()];
                const uint32_t i = stack.back();
                stack.pop_back();
                if (!n.isLeaf()) {
                    stack.push_back(i + 1);
                    stack.push_back(n.aboveChild());
                } else if (n.primCount() == 1) {
                    listed.insert(n.primOrOffset());
                } else {
                    for (uint32_t k = 0; k < n.primCount(); ++k) listed.insert(f.leafIndices[n.primOrOffset() + k]);
                }
            }
        }
        const uint32_t lo[3] = {rec.lo[0], rec.lo[1], rec.lo[2]}, hi[3] = {rec.hi[0], rec.hi[1], rec.hi[2]};
        const AabbD box = f.grid.cellBox(lo, hi, 0);
        for (uint32_t t = 0; t < s.triangles.size(); ++t) {
            const auto& tri = s.triangles[t];
            const AabbD c = clipTriangleBounds(glm::dvec3(s.positions[tri[0]]), glm::dvec3(s.positions[tri[1]]),
                                               glm::dvec3(s.positions[tri[2]]), box);
            if (!c.empty()) {
                EXPECT_TRUE(listed.count(t)) << "triangle " << t << " missing from its group";
            }
        }
    }
}

TEST(GrugTraversal, MissCostsNoLookupAndEmptySpaceCostsOneGroup)
{
    Scene s = test::emptyScene("two");
    test::addTriangle(s, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    test::addTriangle(s, {0, 0, 1}, {1, 0, 1}, {0, 1, 1});
    const MemoryImage img = buildImage(s, gridParams(4));
    Ray away;
    away.o = {5, 5, 5};
    away.d = {1, 0, 0};
    const auto miss = runFunctional(img, Scheme::Grug, {away}, Query::Closest, nullptr);
    EXPECT_EQ(miss.totalReads(), 0u);
    EXPECT_EQ(miss.ops.hashLookups, 0u);
    Ray hit;
    hit.o = {0.25f, 0.25f, -1.0f};
    hit.d = {0, 0, 1};
    std::vector<Hit> h;
    const auto st = runFunctional(img, Scheme::Grug, {hit}, Query::Closest, &h);
    EXPECT_EQ(h[0].prim, 0);
    EXPECT_EQ(st.reads[int(Region::HashTable)], st.ops.hashLookups);
    EXPECT_EQ(st.reads[int(Region::GrugRecords)], st.ops.groupsVisited);
    EXPECT_GE(st.ops.hashLookups, 1u);
}
