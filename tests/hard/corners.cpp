// Geometry on the grid's corners, edges and planes: the exact corner diagonal through a
// shared vertex (case 9), a shared edge on a group boundary plane (case 10), and an
// axis-aligned floor on a group boundary (case 11). Every ray is checked against
// brute force for both schemes.
#include "HardCases.h"

using namespace grug;
using namespace grug::hard;

namespace {

bool hasPlane(const std::vector<float>& planes, float p)
{
    for (float x : planes)
        if (x == p) return true;
    return false;
}

} // namespace

// Case 9: closed fans whose shared centre vertex is a grid corner: (0.5, 0.5, 0.5) (a
// corner of 8 cells from 2^1), (0.25, 0.25, 0.25) and (0.75, 0.25, 0.5) (from 2^2),
// in a tilted plane, in the grid plane x = 0.25 and in another tilted plane. The rays
// are the 8 exact diagonals through each centre (o = V - s d with s = 1/4 or 1: exact,
// so the ray passes exactly through V; s = 1 enters the grid exactly at its corner
// (0,0,0) for V = (0.5,0.5,0.5)). Expected: every one hits the fan (watertight at the
// shared vertex), and equals brute force.
TEST(Corners, ExactCornerDiagonalThroughASharedVertexAtAGridCorner)
{
    Scene s = test::emptyScene("corner fans");
    addUnitBounds(s);
    const size_t firstFan = s.triangles.size();
    const float r = 0.1f;
    addFan(s, {0.5f, 0.5f, 0.5f}, r * glm::normalize(glm::vec3(1, -1, 0)), r * glm::normalize(glm::vec3(1, 1, -2)), 6);
    addFan(s, {0.25f, 0.25f, 0.25f}, {0, r, 0}, {0, 0, r}, 5);
    addFan(s, {0.75f, 0.25f, 0.5f}, r * glm::normalize(glm::vec3(1, 1, 0)), r * glm::normalize(glm::vec3(-1, 1, 2)), 7);
    const glm::vec3 centres[] = {{0.5f, 0.5f, 0.5f}, {0.25f, 0.25f, 0.25f}, {0.75f, 0.25f, 0.5f}};
    std::vector<Ray> rays;
    for (const glm::vec3& v : centres)
        for (int m = 0; m < 8; ++m) {
            const glm::vec3 d(m & 1 ? -1.0f : 1.0f, m & 2 ? -1.0f : 1.0f, m & 4 ? -1.0f : 1.0f);
            for (float step : {0.25f, 1.0f}) {
                const Ray ray = makeRay(v - step * d, d);
                EXPECT_EQ(ray.o + step * ray.d, v) << "the diagonal passes exactly through the vertex";
                const Hit h = bruteForce(s, ray);
                EXPECT_GE(h.prim, int32_t(firstFan)) << "case 9: " << describeRay(ray) << " must hit a fan";
                rays.push_back(ray);
            }
            // And the diagonal from the vertex itself, tmin = 0: hit at t = 0.
            rays.push_back(makeRay(v, d));
        }
    // Diagonals through the grid box's own corners.
    for (int m = 0; m < 8; ++m) {
        const glm::vec3 c(m & 1 ? 1.0f : 0.0f, m & 2 ? 1.0f : 0.0f, m & 4 ? 1.0f : 0.0f);
        const glm::vec3 d = glm::vec3(0.5f) - c;
        rays.push_back(makeRay(c - d, d));
        rays.push_back(makeRay(c, d));
    }
    std::vector<GridCase> grids = standardGrids();
    grids.push_back({9, 32, Threshold::Cells, 1});
    expectAllMatch("9 corner diagonal", s, rays, grids);
}

// Case 10: pairs of triangles sharing an edge that lies on the group boundary x = 0.5
// (one triangle each side): a flat pair in z = 0.3 and a tilted pair. Rays cross the
// shared edge: vertical, oblique from both sides, in the plane x = 0.5 itself, and
// aimed at the edge's end points. Expected: x = 0.5 is a group boundary of every
// cells:1 grid from 2^1; every ray aimed at the edge hits (it never passes between the
// two triangles), and equals brute force.
TEST(Corners, SharedEdgeOnAGroupBoundaryIsNeverPassedBetween)
{
    Scene s = test::emptyScene("shared edges");
    addUnitBounds(s);
    const size_t first = s.triangles.size();
    auto addPair = [&](glm::vec3 e0, glm::vec3 e1, glm::vec3 left, glm::vec3 right) {
        const uint32_t i = uint32_t(s.positions.size());
        s.positions.insert(s.positions.end(), {e0, e1, left, right});
        s.triangles.push_back({i, i + 1, i + 2});
        s.triangles.push_back({i + 1, i, i + 3});
        s.triMaterial.insert(s.triMaterial.end(), {0, 0});
    };
    addPair({0.5f, 0.2f, 0.3f}, {0.5f, 0.8f, 0.3f}, {0.1f, 0.5f, 0.3f}, {0.9f, 0.5f, 0.3f});
    // Tilted, coplanar (right = e0 + e1 - left): seen from any side the two triangles lie
    // on both sides of the edge. (A fold would have a silhouette there, which a ray may
    // rightly pass beside.)
    addPair({0.5f, 0.2f, 0.6f}, {0.5f, 0.8f, 0.8f}, {0.1f, 0.5f, 0.55f}, {0.9f, 0.5f, 0.85f});

    test::Rng rng(10);
    std::vector<Ray> rays;
    for (int k = 0; k < 200; ++k) {
        const bool flat = k % 2 == 0;
        const float f = rng.range(0.02f, 0.98f);
        // A point on the shared edge: x = 0.5 exactly, y and z on the segment.
        const glm::vec3 target =
            flat ? glm::vec3(0.5f, 0.2f + 0.6f * f, 0.3f) : glm::vec3(0.5f, 0.2f + 0.6f * f, 0.6f + 0.2f * f);
        glm::vec3 o;
        switch (k % 5) {
        case 0:
            o = {0.5f, target.y, 1.0f};
            break; // vertical
        case 1:
            o = {rng.range(-0.2f, 0.45f), rng.range(0, 1), rng.range(0, 1)};
            break; // from the low side
        case 2:
            o = {rng.range(0.55f, 1.2f), rng.range(0, 1), rng.range(0, 1)};
            break; // from the high side
        case 3:
            o = {0.5f, rng.range(-0.2f, 1.2f), rng.range(-0.2f, 1.2f)};
            break; // in the plane x = 0.5
        default:
            o = {rng.range(-1, 2), rng.range(-1, 2), 2.0f};
            break; // from outside
        }
        if (std::abs(o.z - target.z) < 0.05f) o.z += 0.3f; // not grazing the pair's own plane
        const Ray r = makeRay(o, target - o);
        EXPECT_GE(bruteForce(s, r).prim, int32_t(first)) << "case 10: " << describeRay(r) << " must hit the pair";
        rays.push_back(r);
    }
    for (const glm::vec3& end : {glm::vec3(0.5f, 0.2f, 0.3f), glm::vec3(0.5f, 0.8f, 0.8f)})
        for (int k = 0; k < 8; ++k) {
            const glm::vec3 o(rng.range(-0.2f, 1.2f), rng.range(-0.2f, 1.2f), 1.5f);
            rays.push_back(makeRay(o, end - o));
        }
    for (const GridCase& gc : standardGrids()) {
        const auto b = buildGrugImage(s, gc);
        if (gc.threshold == Threshold::Cells && gc.log2Cells >= 1) {
            EXPECT_TRUE(hasPlane(groupPlanes(b->img, 0), 0.5f)) << gc.name() << ": x = 0.5 must be a group boundary";
        }
        expectMatchesBruteForce("10 shared edge on boundary", s, *b, rays);
    }
    expectMatchesBruteForce("10 shared edge on boundary", s, *buildKdImage(s), rays);
}

// Case 11: an axis-aligned floor (two triangles over [0,1]^2) exactly on the group
// boundary z = 0.5. Expected: z = 0.5 is a group boundary of every cells:1 grid from
// 2^1; rays from above and from below hit the floor; rays starting on the floor hit it
// at t = 0; rays lying in its plane miss it (determinant 0); near-grazing rays (|d.z|
// down to 1e-7) hit it exactly where brute force does.
TEST(Corners, AxisAlignedFloorOnAGroupBoundary)
{
    Scene s = test::emptyScene("floor");
    addUnitBounds(s);
    const uint32_t i = uint32_t(s.positions.size());
    s.positions.insert(s.positions.end(), {{0, 0, 0.5f}, {1, 0, 0.5f}, {1, 1, 0.5f}, {0, 1, 0.5f}});
    s.triangles.push_back({i, i + 1, i + 2});
    s.triangles.push_back({i, i + 2, i + 3});
    s.triMaterial.insert(s.triMaterial.end(), {0, 0});
    auto isFloor = [](int32_t p) { return p == 4 || p == 5; };

    test::Rng rng(11);
    std::vector<Ray> rays;
    for (int k = 0; k < 400; ++k) {
        const glm::vec3 target(rng.range(0.05f, 0.95f), rng.range(0.05f, 0.95f), 0.5f);
        glm::vec3 o(rng.range(-0.5f, 1.5f), rng.range(-0.5f, 1.5f), 0);
        Ray r;
        switch (k % 6) {
        case 0:
            o.z = rng.range(0.6f, 2.0f);
            r = makeRay(o, target - o);
            break; // from above
        case 1:
            o.z = rng.range(-1.0f, 0.4f);
            r = makeRay(o, target - o);
            break; // from below
        case 2: {  // starts on the floor, mostly vertical: t = 0 exactly (closed at tmin)
            glm::vec3 d = randomUnit(rng);
            d.z = d.z < 0.0f ? d.z - 1.5f : d.z + 1.5f; // the largest component, so the
            r = makeRay(target, d);                     // test's depth axis is z: T = 0
            const Hit h = bruteForce(s, r);
            EXPECT_TRUE(isFloor(h.prim) && h.t == 0.0f) << describeRay(r) << ": " << describeHit(h);
            break;
        }
        case 3: { // in the floor's plane: sees it edge-on
            glm::vec3 d = randomUnit(rng);
            d.z = rng.below(2) ? 0.0f : -0.0f;
            r = makeRay({o.x, o.y, 0.5f}, d);
            EXPECT_FALSE(isFloor(bruteForce(s, r).prim)) << "an in-plane ray never hits the floor";
            break;
        }
        default: { // near-grazing: |d.z| from 1e-3 down to 1e-7, just above or below
            const float dz = std::ldexp(1.0f, -10 - int(rng.below(14)));
            const bool above = k % 2 == 0;
            o.z = above ? 0.5f + 0.5f * dz : 0.5f - 0.5f * dz;
            glm::vec3 d = target - glm::vec3(o.x, o.y, 0.5f);
            d.z = above ? -dz : dz;
            r = makeRay(o, d);
        }
        }
        if (k % 6 < 2) {
            EXPECT_TRUE(isFloor(bruteForce(s, r).prim)) << "case 11: " << describeRay(r) << " must hit the floor";
        }
        rays.push_back(r);
    }
    std::vector<GridCase> grids = standardGrids();
    grids.push_back({9, 16, Threshold::Sah, 8});
    for (const GridCase& gc : grids) {
        const auto b = buildGrugImage(s, gc);
        if (gc.threshold == Threshold::Cells && gc.log2Cells >= 1) {
            EXPECT_TRUE(hasPlane(groupPlanes(b->img, 2), 0.5f)) << gc.name() << ": z = 0.5 must be a group boundary";
        }
        expectMatchesBruteForce("11 floor on boundary", s, *b, rays);
    }
    expectMatchesBruteForce("11 floor on boundary", s, *buildKdImage(s), rays);
}
