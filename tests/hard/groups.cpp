// Hits across group boundaries: a long triangle in two groups behind a closer one
// (case 12), a tie exactly at a group's exit with the winner stored only in the next
// group (case 13), exits through group edges and corners (case 21), a 512^3 diagonal
// through empty space (case 22), and shadow rays whose interval ends exactly at an
// occluder or a group boundary (case 23). Checked against brute force, both schemes.
#include <algorithm>

#include "HardCases.h"

using namespace grug;
using namespace grug::hard;

namespace {

constexpr int32_t kFirst = 4; // first triangle after the bounds

// The group record of the cell holding world point p.
uint32_t groupAt(const MemoryImage& img, glm::dvec3 p)
{
    const GridSpace g = img.constants.grid();
    uint32_t c[3];
    for (int a = 0; a < 3; ++a) c[a] = g.cellOfUnits(g.quantize(a, p[a]));
    return tableEntry(img, c);
}

std::vector<GridCase> boundaryGrids()
{
    return {{1, 16, Threshold::Cells, 1}, {1, 32, Threshold::Cells, 1}, {3, 24, Threshold::Cells, 1},
            {3, 32, Threshold::Prims, 1}, {6, 32, Threshold::Cells, 1}, {6, 16, Threshold::Sah, 8}};
}

} // namespace

// Case 12: a long triangle L, nearly parallel to the rays (plane z = 0.2 + 0.2 x), spans
// every group along x; a small triangle S at x = 0.6 (in group B, beyond x = 0.5) lies in
// front of it. Rays run close to +x above L from x < 0.2 (group A) and reach S before
// they reach L (checked: without S they hit L). On the 2^1 grids A's group lists L, so
// the walk there meets L's far hit first (checked). Expected: S wins for every ray (L
// has the lower index, so only t decides), in both schemes, exactly as brute force.
TEST(Groups, LongTriangleAcrossGroupsLosesToACloserOneInTheNextGroup)
{
    Scene s = test::emptyScene("long and small");
    addUnitBounds(s);
    test::addTriangle(s, {0, 0, 0.2f}, {0, 1, 0.2f}, {1, 0.5f, 0.4f}); // L = 4
    Scene withoutS = s;
    test::addTriangle(s, {0.6f, 0.2f, 0.3f}, {0.6f, 0.8f, 0.3f}, {0.6f, 0.5f, 0.6f}); // S = 5
    test::Rng rng(12);
    std::vector<Ray> rays;
    for (int k = 0; k < 300; ++k) {
        const glm::vec3 o(rng.range(0.0f, 0.2f), rng.range(0.45f, 0.55f), rng.range(0.325f, 0.34f));
        const glm::vec3 d(1, rng.range(-0.05f, 0.05f), rng.range(0.0f, 0.02f)); // above L at S, below it by x = 0.8
        const Ray r = makeRay(o, d);
        const Hit h = bruteForce(s, r);
        EXPECT_EQ(h.prim, 5) << "case 12: " << describeRay(r) << " must hit the small triangle, got " << describeHit(h);
        EXPECT_EQ(bruteForce(withoutS, r).prim, 4) << "L lies behind S: " << describeRay(r);
        rays.push_back(r);
    }
    for (const GridCase& gc : boundaryGrids()) {
        const auto b = buildGrugImage(s, gc);
        const std::vector<GroupRecord> recs = groupRecords(b->img);
        if (gc.log2Cells == 1) {
            Driver drv(b->img, Scheme::Grug);
            for (const Ray& r : rays) {
                const RayRun run = drv.run(r, Query::Closest);
                ASSERT_GE(run.records.size(), 2u) << gc.name() << ": the ray must go on past A";
                EXPECT_TRUE(groupTriangles(b->img, recs[run.records[0]]).count(4)) << gc.name() << ": A lists L";
            }
        }
        expectMatchesBruteForce("12 long across groups", s, *b, rays);
    }
    expectMatchesBruteForce("12 long across groups", s, *buildKdImage(s), rays);
}

// Case 13: T lies in the plane x = 0.5 + 2^-24 (one float ulp into group B: 256 units
// at N = 32, beyond the 8-unit margin, so stored only in B); U lies in the group
// boundary x = 0.5 itself (listed in A and B). From x = -0.5 along +x both are hit at
// t = 1.0, which is A's exit t (1 + 2^-24 rounds to 1): a tie that T wins by its lower
// index. Expected: T at N = 32 is absent from A's triangles, and every ray returns
// brute force's hit (T): the walk must not retire the ray in A with U.
TEST(Groups, HitExactlyAtTheGroupExitStoredOnlyInTheNextGroup)
{
    Scene s = test::emptyScene("tie at exit");
    addUnitBounds(s);
    const float xt = up(0.5f);
    test::addTriangle(s, {xt, 0.2f, 0.2f}, {xt, 0.8f, 0.2f}, {xt, 0.5f, 0.8f});       // T = 4
    test::addTriangle(s, {0.5f, 0.2f, 0.2f}, {0.5f, 0.8f, 0.2f}, {0.5f, 0.5f, 0.8f}); // U = 5
    test::Rng rng(13);
    std::vector<Ray> rays;
    for (int k = 0; k < 200; ++k) {
        const glm::vec3 yz(0, rng.range(0.35f, 0.65f), rng.range(0.25f, 0.5f));
        const float ox = k % 4 == 0 ? -1.5f : (k % 4 == 1 ? -0.5f : (k % 4 == 2 ? 0.0f : 0.25f));
        const Ray r = makeRay({ox, yz.y, yz.z}, {1, 0, 0});
        const Hit h = bruteForce(s, r);
        if (ox == -0.5f || ox == -1.5f) { // the tie: T wins by index, at A's exit t
            EXPECT_EQ(h.prim, 4) << describeRay(r);
            EXPECT_EQ(h.t, 0.5f - ox) << "the tie sits exactly at A's exit t";
        } // from nearer, T and U are 1 unit apart in t, and rounding decides
        rays.push_back(r);
        rays.push_back(makeRay({1.5f, yz.y, yz.z}, {-1, 0, 0})); // from B: T is simply first
        glm::vec3 d = glm::vec3(1, rng.range(-0.2f, 0.2f), rng.range(-0.2f, 0.2f));
        rays.push_back(makeRay(glm::vec3(0.5f, yz.y, yz.z) - d, d)); // oblique, through the tie
    }
    for (const GridCase& gc : boundaryGrids()) {
        const auto b = buildGrugImage(s, gc);
        if (gc.bits == 32 && gc.threshold == Threshold::Cells) {
            const GroupRecord a = groupRecords(b->img)[groupAt(b->img, {0.4999, 0.4, 0.4})]; // next to x = 0.5
            const std::set<uint32_t> inA = groupTriangles(b->img, a);
            EXPECT_TRUE(inA.count(5)) << gc.name() << ": U, on the boundary, is in A";
            EXPECT_FALSE(inA.count(4)) << gc.name() << ": T, 256 units past A, is stored only in B";
        }
        expectMatchesBruteForce("13 tie at group exit", s, *b, rays);
    }
    expectMatchesBruteForce("13 tie at group exit", s, *buildKdImage(s), rays);
}

// Case 21: rays exactly through cell corners and along cell face diagonals (exits where
// two or three faces have equal t), in scenes with triangles that have a vertex on those
// corners. Expected: the groups visited are exactly the distinct groups of the integer
// DDA's own cell sequence (ties step the lowest axis first), in order, each at most once
// (no ping-pong); groupsVisited <= ddaSteps + 1 <= 3 * cells + 1; hits equal brute force.
TEST(Groups, ExitThroughAGroupEdgeOrCornerChoosesTheNextGroupWithoutPingPong)
{
    for (int k : {1, 2, 3, 5}) {
        const float cell = std::ldexp(1.0f, -k);
        const uint32_t n = 1u << k;
        Scene s = test::emptyScene("corners");
        addUnitBounds(s);
        test::Rng rng(21 + uint64_t(k));
        for (int t = 0; t < 120; ++t) {
            const glm::vec3 c(float(rng.below(n + 1)) * cell, float(rng.below(n + 1)) * cell,
                              float(rng.below(n + 1)) * cell);
            const glm::vec3 e1 = 0.3f * cell * randomUnit(rng), e2 = 0.3f * cell * randomUnit(rng);
            test::addTriangle(s, c, c + e1, c + e2);
        }
        std::vector<Ray> rays;
        const glm::vec3 dirs[] = {{1, 1, 1},  {1, 1, -1}, {-1, 1, 1}, {-1, -1, -1}, {1, 1, 0},
                                  {0, -1, 1}, {1, 0, -1}, {2, 1, 1},  {1, -2, 2}};
        for (int r = 0; r < 150; ++r) {
            const glm::vec3 c(float(rng.below(n + 1)) * cell, float(rng.below(n + 1)) * cell,
                              float(rng.below(n + 1)) * cell);
            const glm::vec3 d = dirs[r % 9];
            rays.push_back(makeRay(c - 0.5f * cell * d, d)); // exact: through the corner c
            rays.push_back(makeRay(c, d));
            rays.push_back(makeRay(c - 3.0f * d, d)); // from outside
        }
        for (const GridCase& gc :
             {GridCase{k, 16, Threshold::Cells, 1}, GridCase{k, 32, Threshold::Cells, 1},
              GridCase{k, 24, Threshold::Prims, 1}, GridCase{k, 24, Threshold::Cells, 1, 0, GridFit::Bounds}}) {
            const auto b = buildGrugImage(s, gc);
            const GridSpace g = b->img.constants.grid();
            Driver drv(b->img, Scheme::Grug);
            for (const Ray& r : rays) {
                drv.kernel().start(r, Query::Closest);
                if (drv.kernel().done()) continue;
                uint32_t q[3];
                std::copy_n(static_cast<GrugTraversal&>(drv.kernel()).startUnits(), 3, q);
                const RayRun run = drv.run(r, Query::Closest);
                // The integer DDA's cell sequence from the same start, as groups.
                IntegerDda dda;
                const float df[3] = {r.d.x, r.d.y, r.d.z};
                dda.init(g, q, df);
                std::vector<uint32_t> want;
                for (uint32_t guard = 0; guard < 4 * n + 4; ++guard) {
                    const uint32_t* cl = dda.cell();
                    if (cl[0] >= g.cells[0] || cl[1] >= g.cells[1] || cl[2] >= g.cells[2]) break;
                    const uint32_t rec = tableEntry(b->img, cl);
                    if (want.empty() || want.back() != rec) want.push_back(rec);
                    if (dda.step() < 0) break;
                }
                const std::string what = "case 21, " + gc.name() + ": " + describeRay(r);
                ASSERT_LE(run.records.size(), want.size()) << what;
                EXPECT_TRUE(std::equal(run.records.begin(), run.records.end(), want.begin()))
                    << what << ": groups visited differ from the DDA's sequence";
                std::vector<uint32_t> sorted = run.records;
                std::sort(sorted.begin(), sorted.end());
                EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end())
                    << what << ": a group revisited";
                EXPECT_EQ(run.ops.groupsVisited, run.records.size());
                EXPECT_LE(run.ops.groupsVisited, run.ops.ddaSteps + 1) << what;
                EXPECT_LE(run.ops.ddaSteps, 3u * n) << what;
            }
            expectMatchesBruteForce("21 corner exits", s, *b, rays);
        }
        expectMatchesBruteForce("21 corner exits", s, *buildKdImage(s), rays);
    }
}

// Case 22: the main diagonals of a 512^3 grid through empty space (and slightly off
// them), from outside, from a corner and from inside. Expected: a miss, at most
// 3 * 512 DDA steps (ties step one axis at a time), one lookup per group visited,
// no group twice; brute force agrees.
TEST(Groups, FullDiagonalOf512CubedGridInAtMost3x512DdaSteps)
{
    Scene s = test::emptyScene("empty diagonal");
    addUnitBounds(s);
    std::vector<Ray> rays;
    for (int m = 0; m < 8; ++m) {
        const glm::vec3 c(m & 1 ? 1.0f : 0.0f, m & 2 ? 1.0f : 0.0f, m & 4 ? 1.0f : 0.0f);
        const glm::vec3 d = glm::vec3(1.0f) - 2.0f * c; // from corner c to the opposite one
        rays.push_back(makeRay(c - 0.5f * d, d));
        rays.push_back(makeRay(c, d));
        rays.push_back(makeRay(c + 0.125f * d, d));
        rays.push_back(makeRay(c - 0.5f * d, d + glm::vec3(1e-6f, -1e-6f, 0)));
    }
    const auto b = buildGrugImage(s, {9, 32, Threshold::Cells, 1});
    Driver drv(b->img, Scheme::Grug);
    for (const Ray& r : rays) {
        EXPECT_FALSE(bruteForce(s, r).valid());
        const RayRun run = drv.run(r, Query::Closest);
        ASSERT_TRUE(run.finished) << describeRay(r);
        EXPECT_FALSE(run.hit.valid());
        EXPECT_GT(run.ops.ddaSteps, 0u);
        EXPECT_LE(run.ops.ddaSteps, 3u * 512u) << "case 22: " << describeRay(r);
        EXPECT_EQ(run.ops.hashLookups, run.ops.groupsVisited);
        EXPECT_LE(run.ops.groupsVisited, run.ops.ddaSteps + 1);
        std::vector<uint32_t> sorted = run.records;
        std::sort(sorted.begin(), sorted.end());
        EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << describeRay(r);
    }
    expectMatchesBruteForce("22 512 diagonal", s, *b, rays);
}

// Case 23: shadow rays aimed at points of triangles, including the triangle in the group
// boundary x = 0.5 and the floor in z = 0.5, with t* the brute-force closest t.
// Expected, for the closed interval [tmin, tmax]: tmax = t* hits (any-hit and closest),
// tmax = nextafter(t*, 0) misses, tmin = t* still finds a hit at t*; the same intervals
// ending exactly at the ray's float crossing of a group boundary plane; every variant
// equals brute force in both schemes and both queries.
TEST(Groups, ShadowRayIntervalsEndingExactlyAtAnOccluderOrAGroupBoundary)
{
    const Scene s = hardScene();
    test::Rng rng(23);
    std::vector<Ray> rays;
    size_t atOccluder = 0;
    for (int k = 0; k < 300; ++k) {
        // Targets: the boundary triangle (index 10), the z = 0.5 floor (6, 7), or any.
        const uint32_t tri =
            k % 3 == 0 ? 10u : (k % 3 == 1 ? 6u + rng.below(2) : rng.below(uint32_t(s.triangles.size())));
        const auto& t = s.triangles[tri];
        const float u = rng.uniform(), v = rng.uniform() * (1.0f - u);
        const glm::vec3 target = (1 - u - v) * s.positions[t[0]] + u * s.positions[t[1]] + v * s.positions[t[2]];
        const glm::vec3 o(rng.range(-0.2f, 1.2f), rng.range(-0.2f, 1.2f), rng.range(-0.2f, 1.2f));
        Ray r = makeRay(o, target - o);
        const Hit h = bruteForce(s, r);
        if (!h.valid()) continue;
        ++atOccluder;
        Ray atT = r, below = r, fromT = r;
        atT.tmax = h.t;
        below.tmax = std::nextafter(h.t, 0.0f);
        fromT.tmin = h.t;
        EXPECT_TRUE(bruteForce(s, atT, Query::Any).valid()) << "t == tmax hits: " << describeRay(atT);
        EXPECT_FALSE(bruteForce(s, below, Query::Any).valid()) << "below the closest t: " << describeRay(below);
        EXPECT_EQ(bruteForce(s, fromT).t, h.t) << "t == tmin hits: " << describeRay(fromT);
        rays.insert(rays.end(), {atT, below, fromT});
        // Ending exactly where the ray crosses x = 0.5 or z = 0.5 (its float parameter).
        for (int a : {0, 2})
            if (r.d[a] != 0.0f) {
                const float tb = (0.5f - r.o[a]) / r.d[a];
                if (!(tb > 0.0f)) continue;
                for (float tm : {std::nextafter(tb, 0.0f), tb, std::nextafter(tb, kInf)}) {
                    Ray e = r;
                    e.tmax = tm;
                    rays.push_back(e);
                    e.tmax = kInf;
                    e.tmin = tm;
                    rays.push_back(e);
                }
            }
    }
    EXPECT_GT(atOccluder, 200u);
    expectAllMatch("23 shadow interval ends", s, rays, boundaryGrids());
}
