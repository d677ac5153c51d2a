// The bounds fit (build.grug.grid_fit = "bounds"): per-axis cell counts n_a that are
// not powers of two, in the same exact integer space as the pow2 fit. Exact floor,
// cell planes, the last cell holding max, the hash's index range, the stored form in
// the image constants, and hits equal to brute force and the kd baseline.
#include <cmath>
#include <limits>
#include <set>

#include <gtest/gtest.h>

#include "Oracle.h"
#include "RayGenerators.h"
#include "SceneFixtures.h"
#include "TestSupport.h"
#include "accel/GrugBuilder.h"
#include "accel/GridSpace.h"
#include "image/ImageBuilder.h"
#include "procedural/Procedural.h"
#include "scene/GltfLoader.h"

using namespace grug;

namespace {

const Aabb kOddBox{{-1.3f, 0.25f, 7.0f}, {2.9f, 0.26f, 1000.0f}};
const Aabb kFarBox{{-3.7f, 148376.0f, -223423.5f}, {5.1f, 148390.0f, -223400.0f}};

} // namespace

TEST(GridFit, BoundsKeepsThePow2SpaceAndTrimsTheCells)
{
    for (const Aabb& box : {kOddBox, kFarBox})
        for (int k : {0, 1, 4, 6, 9}) {
            const GridSpace p = GridSpace::fit(box, k, 24);
            const GridSpace b = GridSpace::fit(box, k, 24, GridFit::Bounds);
            EXPECT_EQ(p.fitMode, GridFit::Pow2);
            EXPECT_EQ(b.fitMode, GridFit::Bounds);
            const AabbD w = b.worldBox();
            for (int a = 0; a < 3; ++a) {
                EXPECT_EQ(p.cells[a], 1u << k);
                EXPECT_EQ(b.exp[a], p.exp[a]) << "same cell size";
                EXPECT_EQ(b.originUnits[a], p.originUnits[a]) << "same origin";
                EXPECT_GE(b.cells[a], 1u);
                EXPECT_LE(b.cells[a], 1u << k);
                EXPECT_LE(b.gridUnits(a), uint64_t(1) << b.bits) << "the N-bit space holds the grid";
                // Covers min..max: less than a unit of slack below, less than a cell above.
                EXPECT_LE(w.lo[a], double(box.lo[a]));
                EXPECT_LT(double(box.lo[a]) - w.lo[a], b.unit(a));
                EXPECT_GE(w.hi[a], double(box.hi[a]));
                EXPECT_LT(w.hi[a] - double(box.hi[a]), b.cellSize(a)) << "axis " << a << " k=" << k;
                EXPECT_EQ(w.hi[a], b.cellPlane(a, b.cells[a]));
            }
            EXPECT_EQ(b.cellCount(), uint64_t(b.cells[0]) * b.cells[1] * b.cells[2]);
            EXPECT_DOUBLE_EQ(b.cellsInsideFraction(box), 1.0) << "every fitted cell overlaps the box";
            if (k >= 4) {
                EXPECT_LT(b.cellCount(), p.cellCount()) << "these boxes are not powers of two";
                EXPECT_LT(p.cellsInsideFraction(box), 1.0);
            }
        }
}

TEST(GridFit, NonPowerOfTwoCountsOnAKnownBox)
{
    // [0, 0.75] x [0, 0.625] x [0, 1] at 8 cells per axis: cells of 1/8, 6 x 5 x 8 of them.
    const Aabb box{{0, 0, 0}, {0.75f, 0.625f, 1}};
    const GridSpace g = GridSpace::fit(box, 3, 16, GridFit::Bounds);
    EXPECT_EQ(g.cells[0], 6u);
    EXPECT_EQ(g.cells[1], 5u);
    EXPECT_EQ(g.cells[2], 8u);
    EXPECT_EQ(g.cellCount(), 240u);
    for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(g.cellSize(a), 0.125);
        EXPECT_EQ(g.worldBox().hi[a], double(box.hi[a])) << "max on the top plane: no slack";
        // The last cell includes max (the clamp), and beyond max too.
        EXPECT_EQ(g.quantize(a, box.hi[a]), g.maxUnit(a));
        EXPECT_EQ(g.cellOfUnits(g.quantize(a, box.hi[a])), g.cells[a] - 1);
        EXPECT_EQ(g.quantize(a, 1e30), g.maxUnit(a));
        EXPECT_EQ(g.quantize(a, -1e30), 0u);
        EXPECT_EQ(g.quantize(a, std::numeric_limits<double>::quiet_NaN()), 0u);
    }
    EXPECT_LT(g.maxUnit(0), g.maxUnit()) << "the grid ends inside the N-bit space";
    // Pow2 on the same box: 8^3 cells. x = 0.75 and y = 0.625 lie on the planes 6 and 5,
    // which belong to the cells above them (the grid goes on), so 7 x 6 x 8 overlap.
    const GridSpace p = GridSpace::fit(box, 3, 16);
    EXPECT_DOUBLE_EQ(p.cellsInsideFraction(box), 336.0 / 512.0);
}

TEST(GridFit, QuantizeIsTheExactFloor)
{
    for (int bits : {12, 16, 24, 32}) {
        const GridSpace g = GridSpace::fit(kFarBox, 5, bits, GridFit::Bounds);
        test::Rng r{uint64_t(bits) + 50};
        for (int i = 0; i < 20000; ++i) {
            const int a = int(r.below(3));
            const float x = r.range(kFarBox.lo[a], kFarBox.hi[a]);
            const uint32_t q = g.quantize(a, x);
            ASSERT_LE(q, g.maxUnit(a));
            EXPECT_LE(g.worldOfUnits(a, q), double(x));
            if (q < g.maxUnit(a)) {
                EXPECT_GT(g.worldOfUnits(a, int64_t(q) + 1), double(x));
            }
            EXPECT_LT(g.cellOfUnits(q), g.cells[a]);
        }
    }
}

TEST(GridFit, CellPlanesAgreeWithTheCells)
{
    const Aabb box{{0.1f, -2.0f, 3.0f}, {1.7f, 5.0f, 3.5f}};
    for (int k : {3, 5, 7}) {
        const GridSpace g = GridSpace::fit(box, k, 20, GridFit::Bounds);
        for (int a = 0; a < 3; ++a)
            for (uint32_t c = 1; c < g.cells[a]; ++c) {
                const double plane = g.cellPlane(a, c);
                EXPECT_EQ(g.cellOfUnits(g.quantize(a, plane)), c) << "a point on plane c is in cell c";
                EXPECT_EQ(g.cellOfUnits(g.quantize(a, std::nextafter(plane, -1e300))), c - 1);
            }
    }
}

TEST(GridFit, HashIsABijectionOntoTheTable)
{
    const Aabb box{{0, 0, 0}, {0.75f, 0.625f, 0.3f}};
    const GridSpace g = GridSpace::fit(box, 4, 24, GridFit::Bounds);
    ASSERT_LT(g.cellCount(), 4096u);
    std::vector<uint8_t> seen(g.cellCount(), 0);
    for (uint32_t x = 0; x < g.cells[0]; ++x)
        for (uint32_t y = 0; y < g.cells[1]; ++y)
            for (uint32_t z = 0; z < g.cells[2]; ++z) {
                const uint64_t h = g.hash(x, y, z);
                ASSERT_LT(h, g.cellCount());
                EXPECT_EQ(h, (uint64_t(x) * g.cells[1] + y) * g.cells[2] + z);
                EXPECT_EQ(seen[h]++, 0) << "cell " << x << "," << y << "," << z;
            }
    EXPECT_EQ(g.hash(g.cells[0] - 1, g.cells[1] - 1, g.cells[2] - 1), g.cellCount() - 1);
    // Pow2: the hash is still the bit concatenation.
    const GridSpace p = GridSpace::fit(box, 4, 24);
    EXPECT_EQ(p.hash(3, 5, 7), (3u << 8) | (5u << 4) | 7u);
}

TEST(GridFit, FlatAndPointBoxesHaveOneCellAlongTheFlatAxes)
{
    const GridSpace planar = GridSpace::fit(Aabb{{0, 5, 0}, {10, 5, 3}}, 4, 24, GridFit::Bounds);
    EXPECT_EQ(planar.cells[1], 1u);
    EXPECT_EQ(planar.cellOfUnits(planar.quantize(1, 5.0)), 0u);
    EXPECT_GT(planar.cells[0], 8u);
    const GridSpace point = GridSpace::fit(Aabb{{2, 2, 2}, {2, 2, 2}}, 4, 24, GridFit::Bounds);
    EXPECT_EQ(point.cellCount(), 1u);
    EXPECT_DOUBLE_EQ(point.cellsInsideFraction(Aabb{{2, 2, 2}, {2, 2, 2}}), 1.0);
}

TEST(GridFit, ImageConstantsKeepTheFit)
{
    ImageConstants c;
    const GridSpace p = GridSpace::fit(kOddBox, 6, 24);
    c.setGrid(p);
    EXPECT_EQ(c.gridCells, 0u) << "pow2 images keep the padding word at zero (their bytes do not change)";
    EXPECT_EQ(c.grid().fitMode, GridFit::Pow2);
    EXPECT_EQ(c.grid().cellCount(), p.cellCount());
    for (int k : {0, 6, 10}) {
        const GridSpace b = GridSpace::fit(kOddBox, k, 24, GridFit::Bounds);
        c.setGrid(b);
        const GridSpace r = c.grid();
        EXPECT_EQ(r.fitMode, GridFit::Bounds);
        for (int a = 0; a < 3; ++a) {
            EXPECT_EQ(r.cells[a], b.cells[a]);
            EXPECT_EQ(r.exp[a], b.exp[a]);
            EXPECT_EQ(r.originUnits[a], b.originUnits[a]);
        }
    }
}

namespace {

ImageBuildParams boundsParams(int k)
{
    ImageBuildParams p;
    p.grug.log2Cells = k;
    p.grug.gridFit = GridFit::Bounds;
    return p;
}

void checkBounds(const Scene& s, int k, size_t nRays, uint64_t seed)
{
    const MemoryImage img = buildImage(s, boundsParams(k));
    const GridSpace g = img.constants.grid();
    ASSERT_EQ(g.fitMode, GridFit::Bounds);
    EXPECT_EQ(img.elements(Region::HashTable), g.cellCount());
    std::vector<Ray> rays = test::randomRays(s, nRays, seed);
    const auto adv = test::adversarialRays(s, nRays, seed + 1);
    rays.insert(rays.end(), adv.begin(), adv.end());
    std::vector<std::pair<int, float>> planes;
    for (int a = 0; a < 3; ++a)
        for (uint32_t c = 0; c <= g.cells[a]; c += std::max(1u, g.cells[a] / 8)) {
            const float f = float(g.cellPlane(a, c));
            if (double(f) == g.cellPlane(a, c)) planes.push_back({a, f});
        }
    const auto inPlane = test::inPlaneRays(s, planes, nRays / 2, seed + 2);
    rays.insert(rays.end(), inPlane.begin(), inPlane.end());

    test::expectGrugMatchesOracleAndKd(s, img, rays, "bounds grid 2^" + std::to_string(k));
}

} // namespace

TEST(GridFit, ForestTilesTheFittedGrid)
{
    const Scene s = makeProcedural("proc:room:3000:2");
    for (int k : {0, 3, 5}) {
        GrugBuildParams p;
        p.log2Cells = k;
        p.gridFit = GridFit::Bounds;
        const GrugForest f = buildGrug(s, p);
        test::expectForestTilesGrid(f);
    }
}

TEST(GridFit, PowTwoKeyIsUnchangedAndBoundsIsInTheKey)
{
    ImageBuildParams p;
    const std::string pow2 = p.canonical();
    EXPECT_EQ(pow2.find("fit="), std::string::npos) << "pow2 cache keys stay as they were";
    p.grug.gridFit = GridFit::Bounds;
    EXPECT_NE(p.canonical().find(";fit=bounds"), std::string::npos);
}

TEST(GridFit, HitsEqualBruteForceAndKdOnProceduralScenes)
{
    const Scene soup = test::randomSoup(1500, 3);
    for (int k : {0, 1, 4, 6, 8}) checkBounds(soup, k, 1000, 700 + uint64_t(k));
    checkBounds(makeProcedural("proc:room:4000:3"), 5, 1500, 720);
    checkBounds(makeProcedural("proc:terrain:4000:5"), 6, 1500, 730);
    checkBounds(makeProcedural("proc:forest:6000:9"), 6, 1500, 740);
    checkBounds(test::quadGrid(16, 16), 4, 1500, 750);
}

TEST(GridFit, HitsEqualBruteForceAndKdOnTheBunny)
{
    GRUG_REQUIRE_SHARED_SCENE(path, "stanford_bunny.glb");
    const Scene s = loadGltf(path);
    for (int k : {7, 9}) checkBounds(s, k, 400, 760 + uint64_t(k));
}
