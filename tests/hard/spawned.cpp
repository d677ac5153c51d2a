// Case 15: spawned rays with tmin > 0, from the hit points of primary rays: the start
// cell is the one of o + tmin d, there is no self-hit, and geometry right next to the
// spawn point is not missed. Checked against brute force for both schemes.
#include "HardCases.h"

using namespace grug;
using namespace grug::hard;

namespace {

std::vector<Ray> primaries(const Scene& s, size_t n, uint64_t seed)
{
    std::vector<Ray> p = test::randomRays(s, n, seed);
    const auto adv = test::adversarialRays(s, n, seed + 1);
    p.insert(p.end(), adv.begin(), adv.end());
    return p;
}

// A corner of the unit cube: floor z = 0, walls x = 0 and y = 0, each two triangles,
// sharing their edges (indexed vertices), plus the far corner so the bounds are [0,1]^3.
Scene cornerScene()
{
    Scene s = test::emptyScene("corner");
    s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
    auto tri = [&](uint32_t a, uint32_t b, uint32_t c) {
        s.triangles.push_back({a, b, c});
        s.triMaterial.push_back(0);
    };
    tri(0, 1, 2); // floor: 0, 1
    tri(0, 2, 3);
    tri(0, 3, 6); // wall x = 0: 2, 3
    tri(0, 6, 4);
    tri(0, 4, 5); // wall y = 0: 4, 5
    tri(0, 5, 1);
    test::addTriangle(s, {1, 1, 1}, {0.98f, 1, 1}, {1, 0.98f, 1});
    return s;
}

} // namespace

// Case 15a: continuations (same ray, tmin just past the hit), new directions from the
// hit point with tmin a few ulps (64 eps of the point's magnitude, per unit of normal
// travel), and the same from the point offset along the normal. Expected: no ray hits
// the triangle it was spawned from; GrUG's start point is the exact floor of
// o + tmin d (in double) whenever that point is inside the grid; hits equal brute force.
TEST(Spawned, SpawnedRaysStartAtOPlusTminDWithoutSelfHits)
{
    const Scene s = hardScene(300, 15);
    std::vector<int32_t> from;
    const std::vector<Ray> rays = spawnedRays(s, primaries(s, 300, 150), 151, &from);
    ASSERT_GT(rays.size(), 600u);
    for (size_t i = 0; i < rays.size(); ++i) {
        const Hit h = bruteForce(s, rays[i]);
        EXPECT_NE(h.prim, from[i]) << "case 15: self-hit of " << describeRay(rays[i]) << ": " << describeHit(h);
    }
    for (const GridCase& gc : standardGrids()) {
        const auto b = buildGrugImage(s, gc);
        const GridSpace g = b->img.constants.grid();
        const AabbD wb = g.worldBox();
        Driver drv(b->img, Scheme::Grug);
        for (const Ray& r : rays) {
            double p[3];
            bool inside = true;
            for (int a = 0; a < 3; ++a) {
                p[a] = double(r.o[a]) + double(r.tmin) * double(r.d[a]);
                inside = inside && p[a] >= wb.lo[a] && p[a] <= wb.hi[a];
            }
            if (!inside) continue;
            drv.kernel().start(r, Query::Closest);
            ASSERT_FALSE(drv.kernel().done()) << describeRay(r);
            const uint32_t* q = static_cast<GrugTraversal&>(drv.kernel()).startUnits();
            for (int a = 0; a < 3; ++a)
                EXPECT_EQ(q[a], g.quantize(a, p[a])) << "case 15, " << gc.name() << ": start of " << describeRay(r);
        }
    }
    expectAllMatch("15 spawned", s, rays);
}

// Case 15b: rays spawned from the floor of a corner at distances 1e-2 .. 5e-5 from a wall
// (well above the spawn epsilon of ~8e-6), towards the wall; and from a wall towards the
// floor. Expected: the adjacent wall (or floor) is hit, never the spawning triangle, in
// brute force and in both schemes.
TEST(Spawned, AdjacentGeometryIsNotMissed)
{
    const Scene s = cornerScene();
    const float eps = 64.0f * std::numeric_limits<float>::epsilon();
    test::Rng rng(152);
    std::vector<Ray> rays;
    std::vector<std::pair<int, int>> expectPrims; // the two triangles of the expected surface
    for (float dist : {1e-2f, 1e-3f, 1e-4f, 5e-5f})
        for (int k = 0; k < 40; ++k) {
            const float along = rng.range(0.05f, 0.95f);
            switch (k % 3) {
            case 0: // from the floor, towards the wall x = 0
                rays.push_back(makeRay({dist, along, 0}, {-1, rng.range(-0.5f, 0.5f), rng.range(0.05f, 1.0f)}, eps));
                expectPrims.push_back({2, 3});
                break;
            case 1: // from the floor, towards the wall y = 0
                rays.push_back(makeRay({along, dist, 0}, {rng.range(-0.5f, 0.5f), -1, rng.range(0.05f, 1.0f)}, eps));
                expectPrims.push_back({4, 5});
                break;
            default: // from the wall x = 0, down to the floor
                rays.push_back(makeRay({0, along, dist}, {rng.range(0.05f, 1.0f), rng.range(-0.5f, 0.5f), -1}, eps));
                expectPrims.push_back({0, 1});
            }
        }
    for (size_t i = 0; i < rays.size(); ++i) {
        const Hit h = bruteForce(s, rays[i]);
        EXPECT_TRUE(h.prim == expectPrims[i].first || h.prim == expectPrims[i].second)
            << "case 15: adjacent surface missed by " << describeRay(rays[i]) << ": " << describeHit(h);
    }
    std::vector<GridCase> grids = standardGrids();
    grids.push_back({9, 24, Threshold::Sah, 8});
    expectAllMatch("15 adjacent geometry", s, rays, grids);
}
