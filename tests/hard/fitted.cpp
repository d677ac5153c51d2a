// Hard cases on a fitted grid (build.grug.grid_fit = "bounds") whose cell counts are
// not powers of two: the adversarial unit-cube scene scaled to [0, 0.75] x [0, 0.625] x
// [0, 1], so at 2^k cells per axis the grid keeps 0.75 * 2^k x 0.625 * 2^k x 2^k cells
// (6 x 5 x 8 at k = 3) and its max faces x = 0.75, y = 0.625 lie inside the pow2 grid.
// Every cell plane is an exact float. Expected: the grid ends at n_a on every axis (max
// faces quantise into the last cell, the hash stays inside the nx*ny*nz table, the DDA
// leaves the grid there), and every ray family equals brute force in kd and GrUG.
#include "HardCases.h"

using namespace grug;
using namespace grug::hard;

namespace {

const glm::vec3 kScale{0.75f, 0.625f, 1.0f};

Scene fittedScene()
{
    Scene s = hardScene();
    for (glm::vec3& p : s.positions) p *= kScale;
    return s;
}

std::vector<GridCase> fittedGrids()
{
    const GridFit b = GridFit::Bounds;
    return {{0, 16, Threshold::Cells, 1, 0, b}, {3, 16, Threshold::Cells, 1, 0, b}, {3, 24, Threshold::Prims, 1, 0, b},
            {3, 32, Threshold::Sah, 8, 0, b},   {6, 16, Threshold::Prims, 1, 0, b}, {6, 24, Threshold::Cells, 1, 0, b},
            {6, 32, Threshold::Sah, 1, 0, b}};
}

// Rays from and onto the fitted grid's max faces, edges and corner.
std::vector<Ray> maxFaceRays(uint64_t seed)
{
    test::Rng r(seed);
    std::vector<Ray> out;
    const glm::vec3 hi = kScale;
    for (int k = 0; k < 400; ++k) {
        glm::vec3 o(r.range(0, hi.x), r.range(0, hi.y), r.range(0, hi.z));
        const int m = int(r.below(7)) + 1; // which coordinates sit on the max face
        for (int a = 0; a < 3; ++a)
            if (m >> a & 1) o[a] = hi[a];
        glm::vec3 d = randomUnit(r);
        if (r.below(3) == 0)
            for (int a = 0; a < 3; ++a)
                if (m >> a & 1) d[a] = r.below(2) ? 0.0f : -0.0f; // in the face plane
        out.push_back(makeRay(o, d));
        // The same point entered from outside.
        Ray in = makeRay(o + 2.0f * glm::vec3(r.range(0.1f, 1), r.range(0.1f, 1), r.range(0.1f, 1)), glm::vec3(0));
        in.d = o - in.o;
        out.push_back(in);
    }
    return out;
}

} // namespace

TEST(FittedGrid, CountsAreNotPowersOfTwoAndTheGridEndsAtTheSceneMax)
{
    const Scene s = fittedScene();
    const Aabb b = s.bounds();
    ASSERT_EQ(b.hi, kScale);
    ASSERT_EQ(b.lo, glm::vec3(0));
    for (int k : {3, 6, 9}) {
        const GridSpace g = GridSpace::fit(b, k, 24, GridFit::Bounds);
        const uint32_t n = 1u << k;
        EXPECT_EQ(g.cells[0], n / 4 * 3);
        EXPECT_EQ(g.cells[1], n / 8 * 5);
        EXPECT_EQ(g.cells[2], n);
        for (int a = 0; a < 3; ++a) {
            EXPECT_EQ(g.worldBox().hi[a], double(kScale[a])) << "the grid's max face is the scene's";
            EXPECT_EQ(g.quantize(a, double(kScale[a])), g.maxUnit(a));
            EXPECT_EQ(g.cellOfUnits(g.quantize(a, double(down(kScale[a])))), g.cells[a] - 1);
            EXPECT_EQ(g.quantize(a, double(up(kScale[a]))), g.maxUnit(a)) << "beyond max: clamped";
        }
        EXPECT_EQ(g.hash(g.cells[0] - 1, g.cells[1] - 1, g.cells[2] - 1), g.cellCount() - 1);
    }
}

TEST(FittedGrid, TheTableHasNxNyNzEntries)
{
    const Scene s = fittedScene();
    for (const GridCase& gc : fittedGrids()) {
        const auto b = buildGrugImage(s, gc);
        const GridSpace g = b->img.constants.grid();
        ASSERT_EQ(g.fitMode, GridFit::Bounds) << gc.name();
        if (!b->img.constants.tableEncoding)
            EXPECT_EQ(b->img.elements(Region::HashTable), g.cellCount()) << gc.name();
        else
            EXPECT_EQ(b->img.elements(Region::TableBricks), b->img.constants.tableLayout().brickCount()) << gc.name();
        for (const GroupRecord& r : groupRecords(b->img))
            for (int a = 0; a < 3; ++a) ASSERT_LT(uint32_t(r.hi[a]), g.cells[a]) << gc.name();
        const uint32_t last[3] = {g.cells[0] - 1, g.cells[1] - 1, g.cells[2] - 1};
        EXPECT_LT(tableEntry(b->img, last), b->img.elements(Region::GrugRecords));
    }
}

TEST(FittedGrid, RandomAdversarialAndPlaneRaysEqualBruteForce)
{
    const Scene s = fittedScene();
    std::vector<Ray> rays = test::randomRays(s, 600, 901);
    const auto adv = test::adversarialRays(s, 600, 902);
    rays.insert(rays.end(), adv.begin(), adv.end());
    const GridSpace g = GridSpace::fit(s.bounds(), 3, 24, GridFit::Bounds);
    std::vector<std::pair<int, float>> planes;
    for (int a = 0; a < 3; ++a)
        for (float p : gridPlanes(g, a, true)) planes.push_back({a, p});
    const auto inPlane = planeRays(s, planes, 600, 903);
    rays.insert(rays.end(), inPlane.begin(), inPlane.end());
    const auto edges = edgeLineRays(g, 300, 904);
    rays.insert(rays.end(), edges.begin(), edges.end());
    expectAllMatch("fitted: random, adversarial, in-plane, edge-line", s, rays, fittedGrids());
}

TEST(FittedGrid, MaxFaceEdgeAndCornerRaysEqualBruteForce)
{
    const Scene s = fittedScene();
    expectAllMatch("fitted: max faces", s, maxFaceRays(905), fittedGrids());
}

TEST(FittedGrid, DegenerateAndSpawnedRaysEqualBruteForce)
{
    const Scene s = fittedScene();
    std::vector<Ray> rays = denormalRays(300, 906);
    const auto nf = nonFiniteRays();
    rays.insert(rays.end(), nf.begin(), nf.end());
    const auto prim = test::randomRays(s, 300, 907);
    const auto sp = spawnedRays(s, prim, 908);
    rays.insert(rays.end(), sp.begin(), sp.end());
    expectAllMatch("fitted: denormal, non-finite, spawned", s, rays, fittedGrids());
}

TEST(FittedGrid, At512TheDiagonalsLeaveTheGridAtItsCounts)
{
    // An empty interior: only the unit-bounds slivers, scaled. The main diagonals cross
    // at most nx + ny + nz cells, each group once, and end at the grid's far corner.
    Scene s = test::emptyScene("fitted-diagonals");
    addUnitBounds(s);
    for (glm::vec3& p : s.positions) p *= kScale;
    const GridCase gc{9, 24, Threshold::Sah, 1, 0, GridFit::Bounds};
    const auto b = buildGrugImage(s, gc);
    const GridSpace g = b->img.constants.grid();
    ASSERT_EQ(g.cells[0], 384u);
    ASSERT_EQ(g.cells[1], 320u);
    Driver drv(b->img, Scheme::Grug);
    std::vector<Ray> rays;
    for (int m = 0; m < 8; ++m) {
        glm::vec3 o, d;
        for (int a = 0; a < 3; ++a) {
            const bool pos = m >> a & 1;
            o[a] = pos ? -0.5f * kScale[a] : 1.5f * kScale[a];
            d[a] = pos ? kScale[a] : -kScale[a];
        }
        rays.push_back(makeRay(o, d));
    }
    for (const Ray& r : rays) {
        const RayRun run = drv.run(r, Query::Closest);
        ASSERT_TRUE(run.error.empty()) << run.error;
        ASSERT_TRUE(run.finished);
        EXPECT_LE(run.ops.ddaSteps, uint64_t(g.cells[0] + g.cells[1] + g.cells[2])) << describeRay(r);
        std::set<uint32_t> seen(run.records.begin(), run.records.end());
        EXPECT_EQ(seen.size(), run.records.size()) << "no group twice: " << describeRay(r);
    }
    expectAllMatch("fitted: 512 diagonals", s, rays, {gc});
}
