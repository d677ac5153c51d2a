// The stack kd-tree traversal returns exactly the brute-force hit (same watertight
// test, same tie-break), on random and adversarial rays, on several scenes.
#include <gtest/gtest.h>

#include "Oracle.h"
#include "RayGenerators.h"
#include "SceneFixtures.h"
#include "TestSupport.h"
#include "image/ImageBuilder.h"
#include "procedural/Procedural.h"
#include "scene/GltfLoader.h"

using namespace grug;

namespace {

// Split planes of the built tree, read back from the image, for in-plane rays.
std::vector<std::pair<int, float>> splitPlanes(const MemoryImage& img, size_t maxPlanes)
{
    std::vector<std::pair<int, float>> planes;
    const uint64_t n = img.elements(Region::KdNodes);
    for (uint64_t i = 0; i < n && planes.size() < maxPlanes; ++i) {
        const uint8_t* p = img.at(Region::KdNodes, img.base(Region::KdNodes) + i * 8, 8);
        KdNode node;
        node.word0 = loadU32(p);
        node.word1 = loadU32(p + 4);
        if (!node.isLeaf()) planes.push_back({node.axis(), node.split()});
    }
    return planes;
}

void checkScene(const Scene& s, size_t nRandom, size_t nAdversarial, uint64_t seed)
{
    const MemoryImage img = buildImage(s, ImageBuildParams{});
    std::vector<Ray> rays = test::randomRays(s, nRandom, seed);
    const auto adv = test::adversarialRays(s, nAdversarial, seed + 1);
    rays.insert(rays.end(), adv.begin(), adv.end());
    const auto inPlane = test::inPlaneRays(s, splitPlanes(img, 200), nAdversarial / 2, seed + 2);
    rays.insert(rays.end(), inPlane.begin(), inPlane.end());

    const auto closest = test::compareWithBruteForce(s, img, Scheme::Kd, rays, Query::Closest);
    EXPECT_EQ(closest.mismatches, 0u) << closest.firstMismatch;
    EXPECT_GT(closest.hits, rays.size() / 20) << "the rays should hit something";
    const auto any = test::compareWithBruteForce(s, img, Scheme::Kd, rays, Query::Any);
    EXPECT_EQ(any.mismatches, 0u) << any.firstMismatch;
}

} // namespace

TEST(KdTraversal, MatchesBruteForceOnRandomSoup)
{
    checkScene(test::randomSoup(3000, 1), 3000, 3000, 10);
}

TEST(KdTraversal, MatchesBruteForceOnQuadGrid)
{
    checkScene(test::quadGrid(24, 24), 2000, 3000, 20);
}

TEST(KdTraversal, MatchesBruteForceOnProceduralRoom)
{
    checkScene(makeProcedural("proc:room:4000:3"), 2000, 2000, 30);
}

TEST(KdTraversal, MatchesBruteForceOnTerrain)
{
    checkScene(makeProcedural("proc:terrain:4000:5"), 2000, 2000, 40);
}

TEST(KdTraversal, MatchesBruteForceOnForest)
{
    checkScene(makeProcedural("proc:forest:6000:9"), 2000, 2000, 50);
}

TEST(KdTraversal, MatchesBruteForceOnCornellBoxSpheres)
{
    GRUG_REQUIRE_SHARED_SCENE(path, "cornell_box_spheres.glb");
    checkScene(loadGltf(path), 2000, 3000, 60);
}

TEST(KdTraversal, MatchesBruteForceOnStanfordBunny)
{
    GRUG_REQUIRE_SHARED_SCENE(path, "stanford_bunny.glb");
    checkScene(loadGltf(path), 300, 700, 70);
}

TEST(KdTraversal, EmptySceneCostsNoReads)
{
    const Scene s = test::emptyScene("empty");
    const MemoryImage img = buildImage(s, ImageBuildParams{});
    const auto st =
        runFunctional(img, Scheme::Kd, test::randomRays(test::randomSoup(10, 1), 100, 3), Query::Closest, nullptr);
    EXPECT_EQ(st.totalReads(), 0u);
    EXPECT_EQ(st.hits, 0u);
}

TEST(KdTraversal, MissingTheSceneBoxCostsNoReads)
{
    const Scene s = test::randomSoup(500, 2);
    const MemoryImage img = buildImage(s, ImageBuildParams{});
    Ray away;
    away.o = {5, 5, 5};
    away.d = {1, 0, 0};
    const auto st = runFunctional(img, Scheme::Kd, {away}, Query::Closest, nullptr);
    EXPECT_EQ(st.totalReads(), 0u);
    Ray in;
    in.o = {0.5f, 0.5f, -3.0f};
    in.d = {0, 0, 1};
    const auto st2 = runFunctional(img, Scheme::Kd, {in}, Query::Closest, nullptr);
    EXPECT_GT(st2.reads[int(Region::KdNodes)], 0u);
}
