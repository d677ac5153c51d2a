// Hard scenes: a closed sphere far from the origin (case 16), degenerate triangles at
// 1e6 (case 17), 10^4 duplicates (case 18), planar scenes (case 19) and a kd tree as
// deep as the depth cap allows (case 24). Checked against brute force, both schemes.
#include <cmath>
#include <numeric>

#include "HardCases.h"

using namespace grug;
using namespace grug::hard;

namespace {

// A closed UV sphere as an indexed mesh: every edge is shared by exactly two triangles
// with bit-identical vertices, so a watertight test cannot leak through it.
Scene uvSphere(glm::vec3 centre, float radius, int rings, int segments)
{
    Scene s = test::emptyScene("sphere");
    s.positions.push_back(centre + glm::vec3(0, 0, radius));
    for (int r = 1; r < rings; ++r) {
        const float th = 3.14159265f * float(r) / float(rings);
        for (int k = 0; k < segments; ++k) {
            const float ph = 6.2831853f * float(k) / float(segments);
            s.positions.push_back(
                centre + radius * glm::vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
        }
    }
    s.positions.push_back(centre - glm::vec3(0, 0, radius));
    const uint32_t south = uint32_t(s.positions.size() - 1);
    auto at = [&](int r, int k) { return uint32_t(1 + (r - 1) * segments + (k % segments)); };
    auto tri = [&](uint32_t a, uint32_t b, uint32_t c) {
        s.triangles.push_back({a, b, c});
        s.triMaterial.push_back(0);
    };
    for (int k = 0; k < segments; ++k) {
        tri(0, at(1, k), at(1, k + 1));
        tri(south, at(rings - 1, k + 1), at(rings - 1, k));
        for (int r = 1; r < rings - 1; ++r) {
            tri(at(r, k), at(r + 1, k), at(r + 1, k + 1));
            tri(at(r, k), at(r + 1, k + 1), at(r, k + 1));
        }
    }
    return s;
}

KdTree buildWholeKd(const Scene& s, const KdBuildParams& p)
{
    std::vector<uint32_t> prims(s.triangles.size());
    std::iota(prims.begin(), prims.end(), 0u);
    return buildKdTree(s, prims, toDouble(s.bounds()), p);
}

} // namespace

// Case 16: closed spheres of radius 10 and 100 centred at (148376, 1234, -223423),
// where a float ulp is 1/64, shot from inside: random origins within half the radius,
// random directions, and rays aimed exactly at every vertex and at edge midpoints.
// Expected: zero leaks (every ray hits, in brute force and both schemes) and equal hits.
TEST(HardScenes, FarOffsetClosedSphereHasNoLeaksFromInside)
{
    const glm::vec3 centre(148376.0f, 1234.0f, -223423.0f);
    for (const auto& [radius, rings, segments] : {std::tuple<float, int, int>{10.0f, 16, 32}, {100.0f, 30, 60}}) {
        const Scene s = uvSphere(centre, radius, rings, segments);
        test::Rng rng(16 + uint64_t(radius));
        std::vector<Ray> rays;
        auto origin = [&] { return centre + 0.5f * radius * rng.uniform() * randomUnit(rng); };
        for (int k = 0; k < 300; ++k) rays.push_back(makeRay(origin(), randomUnit(rng)));
        for (size_t v = 0; v < s.positions.size(); v += 3) {
            const glm::vec3 o = origin();
            rays.push_back(makeRay(o, s.positions[v] - o));
        }
        for (size_t t = 0; t < s.triangles.size(); t += 9) {
            const glm::vec3 o = origin();
            const glm::vec3 mid = 0.5f * (s.positions[s.triangles[t][0]] + s.positions[s.triangles[t][1]]);
            rays.push_back(makeRay(o, mid - o));
        }
        const BruteRef ref = bruteRef(s, rays);
        size_t leaks = 0;
        for (const Hit& h : ref.closest) leaks += !h.valid();
        EXPECT_EQ(leaks, 0u) << "brute force leaks through the radius " << radius << " sphere";
        std::vector<GridCase> grids = standardGrids();
        if (radius == 100.0f) grids.push_back({9, 32, Threshold::Sah, 8});
        const std::string tag = "16 far sphere r=" + std::to_string(int(radius));
        const Summary kd = expectMatchesBruteForce(tag, s, *buildKdImage(s), rays, &ref);
        EXPECT_EQ(kd.bruteHits, rays.size());
        for (const GridCase& gc : grids) {
            const Summary g = expectMatchesBruteForce(tag, s, *buildGrugImage(s, gc), rays, &ref, &gc == &grids[0]);
            EXPECT_EQ(g.mismatches, 0u) << "no leak and equal hits: " << gc.name();
        }
    }
}

// Case 17: at 1e6 (ulp 1/16): triangles whose vertex offsets are below half an ulp (they
// collapse to one point), exactly collinear triangles (diagonal and axis-aligned) and
// triangles with a repeated vertex, next to one ordinary triangle. Rays aim at their
// vertices, along the collinear lines and across them. Expected: the build does not
// crash, no degenerate triangle is ever hit (brute force or either scheme), and hits
// (on the ordinary triangle) equal brute force.
TEST(HardScenes, SubUlpCollinearAndZeroAreaTrianglesMissAndDoNotCrash)
{
    Scene s = test::emptyScene("degenerate at 1e6");
    const float b = 1e6f;
    test::addTriangle(s, {b, b, b}, {b + 10, b, b + 1}, {b, b + 10, b + 5});       // ordinary: index 0
    test::addTriangle(s, {b + 0.01f, b, b}, {b, b + 0.02f, b}, {b, b, b + 0.03f}); // sub-ulp
    test::addTriangle(s, {b + 3.01f, b + 4, b + 4}, {b + 3, b + 4.02f, b + 4}, {b + 3, b + 4, b + 4.03f});
    test::addTriangle(s, {b + 1, b + 2, b + 3}, {b + 2, b + 4, b + 6}, {b + 3, b + 6, b + 9}); // collinear
    test::addTriangle(s, {b + 1, b + 5, b + 5}, {b + 3, b + 5, b + 5}, {b + 8, b + 5, b + 5}); // on an axis line
    test::addTriangle(s, {b + 2, b + 2, b + 8}, {b + 2, b + 2, b + 8}, {b + 6, b + 3, b + 2}); // repeated vertex
    test::addTriangle(s, {b + 4, b + 4, b + 4}, {b + 4, b + 4, b + 4}, {b + 4, b + 4, b + 4}); // a point
    for (size_t t = 1; t < s.triangles.size(); ++t) {
        const glm::vec3 p0 = s.positions[s.triangles[t][0]], p1 = s.positions[s.triangles[t][1]],
                        p2 = s.positions[s.triangles[t][2]];
        EXPECT_EQ(glm::length(glm::cross(glm::dvec3(p1) - glm::dvec3(p0), glm::dvec3(p2) - glm::dvec3(p0))), 0.0)
            << "triangle " << t << " must be degenerate in float";
    }
    test::Rng rng(17);
    std::vector<Ray> rays;
    for (size_t v = 3; v < s.positions.size(); ++v)
        for (int k = 0; k < 12; ++k) {
            const glm::vec3 o = glm::vec3(b + 4) + 20.0f * randomUnit(rng);
            rays.push_back(makeRay(o, s.positions[v] - o));
        }
    rays.push_back(makeRay({b, b, b}, {1, 2, 3})); // along the collinear line
    rays.push_back(makeRay({b + 4, b + 8, b + 12}, {-1, -2, -3}));
    rays.push_back(makeRay({b, b + 5, b + 5}, {1, 0, 0}));       // along the axis line
    rays.push_back(makeRay({b + 2, b + 4, b + 6}, {0, 0, -1}));  // across the collinear line at a vertex
    rays.push_back(makeRay({b + 2, b + 5, b + 20}, {0, 0, -1})); // across the axis line
    for (int k = 0; k < 100; ++k) {
        const glm::vec3 o = glm::vec3(b + 4) + 30.0f * randomUnit(rng);
        rays.push_back(makeRay(o, glm::vec3(b + rng.range(0, 10), b + rng.range(0, 10), b + rng.range(0, 10)) - o));
    }
    for (const Ray& r : rays) {
        const Hit h = bruteForce(s, r);
        EXPECT_LE(h.prim, 0) << "case 17: a degenerate triangle was hit by " << describeRay(r) << ": "
                             << describeHit(h);
    }
    std::vector<GridCase> grids = standardGrids();
    grids.push_back({9, 32, Threshold::Prims, 1});
    expectAllMatch("17 degenerate at 1e6", s, rays, grids);
}

// Case 18: 10^4 copies of one triangle (indices 2..10001) between two anchors. Expected:
// the builds terminate, every ray at the copies hits, and the closest hit is the lowest
// copy (index 2), the brute-force tie-break, in both schemes; any-hit hits.
TEST(HardScenes, TenThousandDuplicatesBuildAndReturnTheLowestIndex)
{
    Scene s = test::emptyScene("duplicates");
    test::addTriangle(s, {0, 0.3f, 0}, {0, 0.32f, 0}, {0, 0.3f, 0.02f});
    test::addTriangle(s, {1, 0.7f, 1}, {1, 0.68f, 1}, {1, 0.7f, 0.98f});
    const uint32_t base = uint32_t(s.positions.size());
    s.positions.insert(s.positions.end(), {{0.4f, 0.4f, 0.5f}, {0.6f, 0.4f, 0.5f}, {0.5f, 0.6f, 0.55f}});
    for (int k = 0; k < 10000; ++k) {
        s.triangles.push_back({base, base + 1, base + 2});
        s.triMaterial.push_back(0);
    }
    test::Rng rng(18);
    std::vector<Ray> rays;
    for (int k = 0; k < 60; ++k) {
        const float u = rng.uniform(), v = rng.uniform() * (1.0f - u);
        const glm::vec3 target =
            (1 - u - v) * s.positions[base] + u * s.positions[base + 1] + v * s.positions[base + 2];
        const glm::vec3 o(rng.range(0, 1), rng.range(0, 1), k % 2 ? 1.0f : 0.0f);
        const Ray r = makeRay(o, target - o);
        EXPECT_EQ(bruteForce(s, r).prim, 2) << describeRay(r);
        rays.push_back(r);
    }
    const std::vector<GridCase> grids = {{0, 16, Threshold::Cells, 1},
                                         {3, 24, Threshold::Cells, 1},
                                         {3, 32, Threshold::Prims, 1},
                                         {6, 32, Threshold::Sah, 8},
                                         {6, 16, Threshold::Sah, 1}};
    expectAllMatch("18 duplicates", s, rays, grids);
}

// Case 19: planar scenes (one axis of zero extent): an 8 x 8 quad grid in z = 0, random
// triangles in the plane x = -2.7 and in z = 0.3. Expected: the grid is finite (the flat
// axis borrows the largest extent: no division by zero), and rays from both sides, in
// the plane (they see it edge-on: no hit) and grazing it equal brute force.
TEST(HardScenes, PlanarScenesMatchWithoutDivisionByZero)
{
    std::vector<Scene> scenes;
    scenes.push_back(test::quadGrid(8, 8));
    for (const auto& [axis, at] : {std::pair<int, float>{0, -2.7f}, {2, 0.3f}}) {
        Scene s = test::emptyScene("plane");
        test::Rng rng(19 + uint64_t(axis));
        for (int k = 0; k < 60; ++k) {
            glm::vec3 p[3];
            const glm::vec3 c(rng.range(0, 4), rng.range(0, 4), rng.range(0, 4));
            for (auto& q : p) {
                q = c + 0.5f * randomUnit(rng);
                q[axis] = at;
            }
            test::addTriangle(s, p[0], p[1], p[2]);
        }
        scenes.push_back(s);
    }
    for (const Scene& s : scenes) {
        const Aabb box = s.bounds();
        int flat = -1;
        for (int a = 0; a < 3; ++a)
            if (box.lo[a] == box.hi[a]) flat = a;
        ASSERT_GE(flat, 0) << "the scene is planar";
        const float p = box.lo[flat];
        const GridSpace g = GridSpace::fit(box, 6, 24);
        for (int a = 0; a < 3; ++a) {
            EXPECT_TRUE(std::isfinite(g.cellSize(a)) && g.cellSize(a) > 0) << "axis " << a;
            EXPECT_LE(g.worldBox().lo[a], double(box.lo[a]));
            EXPECT_GE(g.worldBox().hi[a], double(box.hi[a]));
        }
        test::Rng rng(190);
        std::vector<Ray> rays;
        const glm::vec3 mid = 0.5f * (box.lo + box.hi), ext = box.extent();
        for (int k = 0; k < 300; ++k) {
            glm::vec3 target = mid + 0.5f * ext * glm::vec3(rng.range(-1, 1), rng.range(-1, 1), rng.range(-1, 1));
            target[flat] = p;
            glm::vec3 o = target + 3.0f * randomUnit(rng);
            switch (k % 4) {
            case 0:
                o[flat] = p + 2.0f;
                break;
            case 1:
                o[flat] = p - 2.0f;
                break;
            case 2:
                o[flat] = p;
                break; // in the plane
            default:
                o[flat] = p + (rng.below(2) ? 1e-4f : -1e-4f) * (1 + ext.x); // grazing
            }
            Ray r = makeRay(o, target - o);
            if (k % 4 == 2) r.d[flat] = rng.below(2) ? 0.0f : -0.0f;
            if (r.d == glm::vec3(0)) continue;
            if (k % 4 == 2) {
                EXPECT_FALSE(bruteForce(s, r).valid()) << "edge-on: " << describeRay(r);
            }
            rays.push_back(r);
        }
        expectAllMatch(std::string("19 planar ") + s.name, s, rays);
    }
}

// Case 24: a spiral of 80 triangles, each on the next face of a box shrinking by 0.76 per
// step, so the SAH peels one per level: with an explicit depth limit of 1000 (clamped to
// kMaxKdDepth) the kd tree and the GrUG subtrees reach the cap. Expected: the cap is
// below the stack depth (so overflow is impossible by construction), the built depths
// (KdBuildStats and the manifest) are <= kMaxKdDepth, and traversal of the deepest
// leaves succeeds (no stack overflow) with hits equal to brute force.
TEST(HardScenes, DeepestPossibleSubtreeCannotOverflowTheStack)
{
    static_assert(kMaxKdDepth < kKdStackDepth, "a leaf at the depth cap must fit the traversal stack");
    Scene s = test::emptyScene("spiral");
    for (int i = 0; i < 80; ++i) {
        const float r = std::pow(0.76f, float(i)), w = 0.45f * r, sg = (i / 3) % 2 ? -1.0f : 1.0f;
        const int a = i % 3;
        glm::vec3 c(0), e1(0), e2(0);
        c[a] = sg * r;
        e1[(a + 1) % 3] = w;
        e2[(a + 2) % 3] = w;
        test::addTriangle(s, c - e1 - e2, c + e1 - e2, c + e2);
    }
    KdBuildParams deep;
    deep.maxDepth = 1000;
    EXPECT_EQ(kdEffectiveMaxDepth(deep, s.triangles.size()), kMaxKdDepth) << "explicit depths are clamped";
    for (size_t n : {size_t(1), size_t(1000), size_t(1) << 30})
        EXPECT_LE(kdEffectiveMaxDepth(KdBuildParams{}, n), kMaxKdDepth);
    const KdTree tree = buildWholeKd(s, deep);
    EXPECT_LE(tree.stats.maxDepth, kMaxKdDepth);
    EXPECT_GE(tree.stats.maxDepth, kMaxKdDepth - 4) << "the scene must be pathological enough to reach the cap";

    test::Rng rng(24);
    std::vector<Ray> rays;
    for (const glm::vec3& v : s.positions) // at every vertex, the innermost (deepest) included
        for (int k = 0; k < 3; ++k) {
            const glm::vec3 o = 2.0f * randomUnit(rng);
            rays.push_back(makeRay(o, v - o));
        }
    for (int k = 0; k < 200; ++k) rays.push_back(makeRay(1.5f * randomUnit(rng), -randomUnit(rng)));

    ImageBuildParams p;
    p.kd = deep;
    p.grug.subtree = deep;
    for (const GridCase& gc : {GridCase{0, 24, Threshold::Cells, 1}, GridCase{3, 32, Threshold::Sah, 8}}) {
        p.grug.log2Cells = gc.log2Cells;
        p.grug.fixedBits = gc.bits;
        p.grug.threshold = gc.threshold;
        p.grug.thresholdValue = gc.thresholdValue;
        Built kd, grug;
        kd.img = buildImage(s, p);
        grug.scheme = Scheme::Grug;
        grug.grid = gc;
        grug.img = kd.img;
        const int kdDepth = kd.img.manifest["kd_build"]["max_depth"].get<int>();
        const int subDepth = kd.img.manifest["grug_build"]["max_subtree_depth"].get<int>();
        EXPECT_LE(kdDepth, kMaxKdDepth);
        EXPECT_LE(subDepth, kMaxKdDepth);
        if (gc.log2Cells == 0) {
            EXPECT_GE(subDepth, kMaxKdDepth - 4) << "the single group's subtree is as deep as the kd tree";
        }
        const BruteRef ref = bruteRef(s, rays);
        expectMatchesBruteForce("24 deep tree", s, kd, rays, &ref);
        expectMatchesBruteForce("24 deep tree", s, grug, rays, &ref);
    }
}

// Case 19': rays grazing a floor that lies on the grid's min face (the 8 x 8 quad grid in
// z = 0), descending with slopes from 1e-2 to 1e-7 and hitting it 0.5 to 4 units away,
// on the default configuration (2^6, N = 24, sah:8) and others. Expected: equal to brute
// force. (The start point is floored to whole units, so the quantised ray reaches the
// face up to 1 unit early, 1/slope units before the real ray; after that exit, cells the
// real ray still crosses inside the grid would not be visited.)
TEST(HardScenes, RaysGrazingAFloorOnTheGridFace)
{
    const Scene s = test::quadGrid(8, 8);
    test::Rng rng(191);
    std::vector<Ray> rays;
    for (float slope : {1e-2f, 1e-3f, 1e-4f, 1e-5f, 1e-6f, 1e-7f})
        for (int i = 0; i < 60; ++i) {
            const glm::vec3 target(rng.range(0.5f, 7.5f), rng.range(0.5f, 7.5f), 0);
            glm::vec3 dir = randomUnit(rng);
            dir.z = 0;
            if (glm::length(dir) < 0.1f) continue;
            dir = glm::normalize(dir);
            const float len = rng.range(0.5f, 4.0f);
            glm::vec3 o = target - len * dir;
            o.z = slope * len;
            rays.push_back(makeRay(o, target - o));
        }
    expectAllMatch("19 grazing the grid face", s, rays,
                   {{6, 24, Threshold::Sah, 8},
                    {3, 24, Threshold::Cells, 1},
                    {6, 32, Threshold::Cells, 1},
                    {3, 16, Threshold::Prims, 1}});
}
