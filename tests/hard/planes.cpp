// Rays lying in split and grid planes (case 4), running along grid edge lines (case 5),
// and the sign of zero direction components (case 6). Every ray is checked against
// brute force for both schemes.
#include "HardCases.h"

using namespace grug;
using namespace grug::hard;

namespace {

// Two triangles folded along a shared edge lying in the plane x_a = p, one on each side
// of it (an indexed pair: the edge's vertices are shared bit for bit).
void addFold(Scene& s, int a, float p, glm::vec2 e0, glm::vec2 e1, float reach)
{
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    auto at = [&](float along, glm::vec2 uv) {
        glm::vec3 x;
        x[a] = along;
        x[b] = uv.x;
        x[c] = uv.y;
        return x;
    };
    const glm::vec2 mid = 0.5f * (e0 + e1) + glm::vec2(0.05f, 0.05f);
    const uint32_t i = uint32_t(s.positions.size());
    s.positions.insert(s.positions.end(), {at(p, e0), at(p, e1), at(p + reach, mid), at(p - reach, mid)});
    s.triangles.push_back({i, i + 1, i + 2});
    s.triangles.push_back({i + 1, i, i + 3});
    s.triMaterial.insert(s.triMaterial.end(), {0, 0});
}

// The hard scene plus folds on planes of every grid from 2^3 (x = 0.5, y = 0.25,
// z = 0.125, z = 0.5) and a vertex touching z = 0.625 from each side.
Scene planeScene()
{
    Scene s = hardScene(150, 41);
    addFold(s, 1, 0.25f, {0.6f, 0.2f}, {0.9f, 0.4f}, 0.1f);
    addFold(s, 2, 0.125f, {0.2f, 0.6f}, {0.6f, 0.9f}, 0.1f);
    addFold(s, 2, 0.5f, {0.05f, 0.05f}, {0.2f, 0.15f}, 0.1f);
    test::addTriangle(s, {0.3f, 0.3f, 0.625f}, {0.4f, 0.3f, 0.7f}, {0.3f, 0.4f, 0.7f});
    test::addTriangle(s, {0.3f, 0.3f, 0.625f}, {0.4f, 0.3f, 0.55f}, {0.3f, 0.4f, 0.55f});
    return s;
}

// Axis-aligned rays through every scene vertex that lies on a plane used by the
// cases: both the ray and the vertex are then exactly in the plane.
std::vector<Ray> axisRaysThroughPlaneVertices(const Scene& s)
{
    std::vector<Ray> out;
    for (const glm::vec3& v : s.positions)
        for (int a = 0; a < 3; ++a) {
            const int b = (a + 1) % 3;
            if (v[b] != 0.5f && v[b] != 0.25f && v[b] != 0.125f && v[b] != 0.625f) continue;
            glm::vec3 o = v, d(0);
            o[a] = -0.25f;
            d[a] = 1.0f;
            out.push_back(makeRay(o, d));
            o[a] = 1.25f;
            d[a] = -1.0f;
            out.push_back(makeRay(o, d));
        }
    return out;
}

// The planes of one image: all cell planes up to 16 per axis, then a sample; group
// boundary planes; and, from the kd image, the baseline's split planes.
std::vector<std::pair<int, float>> planesOf(const MemoryImage& grugImg, const MemoryImage& kdImg)
{
    const GridSpace g = grugImg.constants.grid();
    std::vector<std::pair<int, float>> out;
    for (int a = 0; a < 3; ++a) {
        auto add = [&](const std::vector<float>& v, size_t most) {
            for (size_t i = 0; i < v.size(); i += 1 + v.size() / most) out.push_back({a, v[i]});
        };
        add(gridPlanes(g, a, true), 16);
        add(groupPlanes(grugImg, a), 16);
        add(kdSplitPlanes(kdImg, a), 16);
    }
    return out;
}

// Rays along grid edge lines of g, plus rays along the lines through the fan at
// (0.8, 0.75, 0.75) (hits its shared centre vertex) with every sign of zero.
std::vector<Ray> edgeRays(const GridSpace& g, uint64_t seed)
{
    std::vector<Ray> out = edgeLineRays(g, 300, seed);
    for (const Ray& r : signedZeroVariants(makeRay({-0.5f, 0.75f, 0.75f}, {1, 0, 0}))) out.push_back(r);
    for (const Ray& r : signedZeroVariants(makeRay({1.5f, 0.75f, 0.75f}, {-1, 0, 0}))) out.push_back(r);
    for (const Ray& r : signedZeroVariants(makeRay({0.5f, 0.5f, -1.0f}, {0, 0, 1}))) out.push_back(r);
    for (const Ray& r : signedZeroVariants(makeRay({1.0f, 1.0f, 2.0f}, {0, 0, -1}))) out.push_back(r);
    return out;
}

} // namespace

// Case 4: rays lying in grid, group and kd split planes (a +/-0 direction component),
// with folds whose shared edge lies in the plane (one triangle each side), triangles
// lying in the plane, and vertices touching it from either side. Expected: rays aimed
// in the plane at a fold's edge hit it (watertight); every ray equals brute force.
TEST(InPlane, RaysInSplitAndGridPlanesWithTrianglesTouchingFromBothSides)
{
    const Scene s = planeScene();
    const auto kd = buildKdImage(s);
    // In-plane rays through fold edges: the edge is hit, by one triangle or the other.
    const std::pair<glm::vec3, glm::vec3> folds[] = {
        {{0.5f, 0.25f, 0.3f}, {0.5f, 0.25f, 0.7f}},    // in x = 0.5 (and y = 0.25), at the x = 0.5 fold
        {{0.5f, 0.0f, 0.5f}, {0.5f, 0.3f, 0.7f}},      // in x = 0.5, oblique
        {{0.2f, 0.0f, 0.5f}, {0.125f, 0.1f, 0.5f}},    // in z = 0.5, at the z = 0.5 fold
        {{0.3f, 0.25f, 0.0f}, {0.3f, 0.25f, 0.75f}},   // in y = 0.25, at the y = 0.25 fold
        {{0.0f, 0.25f, 0.5f}, {0.3f, 0.25f, 0.75f}},   // in y = 0.25, oblique
        {{0.4f, 0.0f, 0.125f}, {0.4f, 0.75f, 0.125f}}, // in z = 0.125, at the z = 0.125 fold
    };
    std::vector<Ray> foldRays;
    for (const auto& [o, target] : folds) {
        const Ray r = makeRay(o, target - o);
        EXPECT_GE(bruteForce(s, r).prim, 0) << "in-plane ray through a fold edge: " << describeRay(r);
        foldRays.push_back(r);
    }
    std::vector<Ray> kdRays = foldRays;
    const std::vector<Ray> vertexRays = axisRaysThroughPlaneVertices(s);
    kdRays.insert(kdRays.end(), vertexRays.begin(), vertexRays.end());
    for (const GridCase& gc : standardGrids()) {
        const auto b = buildGrugImage(s, gc);
        std::vector<Ray> rays = planeRays(s, planesOf(b->img, kd->img), 500, 40 + uint64_t(gc.log2Cells));
        rays.insert(rays.end(), foldRays.begin(), foldRays.end());
        rays.insert(rays.end(), vertexRays.begin(), vertexRays.end());
        expectMatchesBruteForce("4 in-plane", s, *b, rays);
        kdRays.insert(kdRays.end(), rays.begin(), rays.begin() + 250);
    }
    expectMatchesBruteForce("4 in-plane", s, *kd, kdRays);
}

// Case 5: rays along grid edge lines (two direction components exactly 0, the origin on
// the intersection of two cell planes), through the closed fan around (0.8, 0.75, 0.75)
// and along the grid box's own edges. Expected: the fan's shared vertex is hit from both
// directions; every ray equals brute force.
TEST(InPlane, RaysAlongGridEdgeLines)
{
    const Scene s = planeScene();
    for (float dx : {1.0f, -1.0f}) {
        const Ray r = makeRay({dx > 0 ? 0.6f : 0.9f, 0.75f, 0.75f}, {dx, 0, 0}); // between x = 0.5 and x = 1
        const Hit h = bruteForce(s, r);
        EXPECT_GE(h.prim, 0) << "the fan centre lies on the line";
        EXPECT_EQ(r.o.x + h.t * r.d.x, 0.8f);
    }
    std::vector<Ray> kdRays;
    for (const GridCase& gc : standardGrids()) {
        const auto b = buildGrugImage(s, gc);
        const std::vector<Ray> rays = edgeRays(b->img.constants.grid(), 50 + uint64_t(gc.bits));
        expectMatchesBruteForce("5 edge line", s, *b, rays);
        kdRays.insert(kdRays.end(), rays.begin(), rays.end());
    }
    expectMatchesBruteForce("5 edge line", s, *buildKdImage(s), kdRays);
}

// Case 6: every +0/-0 combination of the zero direction components of in-plane,
// edge-line and axis-aligned rays (origins on planes, edges and vertices). Expected:
// every variant returns the identical hit (triangle, t, u, v bit for bit), in brute
// force and in both schemes, and that hit is brute force's.
TEST(InPlane, AllSignedZeroCombinationsGiveIdenticalResults)
{
    const Scene s = planeScene();
    const auto kd = buildKdImage(s);
    std::vector<std::unique_ptr<Built>> images;
    images.push_back(buildKdImage(s));
    for (const GridCase& gc : standardGrids()) images.push_back(buildGrugImage(s, gc));

    std::vector<Ray> seeds = axisRaysThroughPlaneVertices(s);
    const auto edge = edgeRays(images.back()->img.constants.grid(), 60);
    seeds.insert(seeds.end(), edge.begin(), edge.begin() + 120);
    const auto inPlane = planeRays(s, planesOf(images.back()->img, kd->img), 200, 61);
    seeds.insert(seeds.end(), inPlane.begin(), inPlane.end());

    std::vector<Ray> all;
    size_t groups = 0;
    for (const Ray& seed : seeds) {
        const std::vector<Ray> vs = signedZeroVariants(seed);
        if (vs.size() < 2) continue;
        ++groups;
        const Hit ref = bruteForce(s, vs[0]);
        for (const Ray& v : vs)
            EXPECT_TRUE(identicalHit(bruteForce(s, v), ref))
                << "brute force: " << describeRay(v) << " vs " << describeRay(vs[0]);
        for (const auto& b : images) {
            Driver drv(b->img, b->scheme);
            for (Query q : {Query::Closest, Query::Any}) {
                const Hit first = drv.run(vs[0], q).hit;
                for (const Ray& v : vs) {
                    const Hit h = drv.run(v, q).hit;
                    if (q == Query::Closest) {
                        EXPECT_TRUE(identicalHit(h, first))
                            << "case 6, " << b->label() << ": " << describeRay(v) << " gives " << describeHit(h) << ", "
                            << describeRay(vs[0]) << " gives " << describeHit(first);
                    } else {
                        EXPECT_EQ(h.valid(), first.valid())
                            << "case 6 any-hit, " << b->label() << ": " << describeRay(v);
                    }
                }
            }
        }
        all.insert(all.end(), vs.begin(), vs.end());
    }
    EXPECT_GT(groups, 250u);
    const BruteRef ref = bruteRef(s, all);
    for (const auto& b : images) expectMatchesBruteForce("6 signed zeros", s, *b, all, &ref, &b - images.data() < 2);
}
