// Degenerate and extreme rays: denormal and zero directions (case 7), NaN and infinity
// anywhere in the ray (case 8), and rays that miss, touch or graze the box (case 14).
// Each is checked against brute force for both schemes, and every ray must finish
// within a read bound (never more than the whole structure once).
#include "HardCases.h"

using namespace grug;
using namespace grug::hard;

namespace {

// Both schemes, both queries, on every image: the ray is a miss that reads nothing and
// looks nothing up.
void expectFreeMiss(const std::vector<std::unique_ptr<Built>>& images, const Ray& r, const std::string& why)
{
    for (const auto& b : images) {
        Driver drv(b->img, b->scheme);
        for (Query q : {Query::Closest, Query::Any}) {
            const RayRun run = drv.run(r, q);
            EXPECT_TRUE(run.error.empty()) << run.error;
            EXPECT_TRUE(run.finished);
            EXPECT_FALSE(run.hit.valid()) << why << ", " << b->label() << ": " << describeRay(r);
            EXPECT_EQ(run.reads, 0u) << why << ", " << b->label() << ": " << describeRay(r);
            EXPECT_EQ(run.ops.hashLookups, 0u) << why << ", " << b->label() << ": " << describeRay(r);
        }
    }
}

std::vector<std::unique_ptr<Built>> allImages(const Scene& s, const std::vector<GridCase>& grids)
{
    std::vector<std::unique_ptr<Built>> out;
    out.push_back(buildKdImage(s));
    for (const GridCase& g : grids) out.push_back(buildGrugImage(s, g));
    return out;
}

// Exact (double) closed-slab test of the ray's interval against [0,1]^3, with a
// clear margin: true only when the ray misses the box by more than rounding could hide.
bool clearlyMissesUnitBox(const Ray& r)
{
    double t0 = r.tmin, t1 = r.tmax;
    for (int a = 0; a < 3; ++a) {
        const double o = r.o[a], d = r.d[a];
        if (d == 0.0) {
            if (o < -1e-3 || o > 1.0 + 1e-3) return true;
            continue;
        }
        double tn = (0.0 - o) / d, tf = (1.0 - o) / d;
        if (tn > tf) std::swap(tn, tf);
        t0 = std::max(t0, tn);
        t1 = std::min(t1, tf);
    }
    return t0 > t1 + 1e-3;
}

} // namespace

// Case 7a: direction components of +/-1e-40 (denormal floats), alone or with normal
// ones, from origins on cell planes, edges and corners of every grid, and through
// vertices (origins a normal distance from every plane). Expected: no crash, a bounded
// walk, hits equal brute force.
TEST(DegenerateRays, DenormalDirectionComponents)
{
    const Scene s = hardScene();
    std::vector<Ray> rays = denormalRays(400, 7);
    const float dn = 1e-40f;
    ASSERT_GT(dn, 0.0f);
    ASSERT_LT(dn, std::numeric_limits<float>::min()) << "1e-40 must be a denormal";
    for (size_t i = 0; i < s.positions.size(); i += 3) {
        const glm::vec3 v = s.positions[i];
        if (v.x == 0.0f || v.y == 0.0f || v.z == 0.0f) continue; // see the next test
        for (const glm::vec3& d : {glm::vec3(1, dn, -dn), glm::vec3(-dn, -1, dn), glm::vec3(dn, dn, -1)}) {
            rays.push_back(makeRay(v - 0.5f * d, d)); // straight through the vertex
            rays.push_back(makeRay(v, d));
        }
    }
    expectAllMatch("7 denormal direction", s, rays);
}

// Case 7a': the same through vertices on the planes x, y or z = 0 (the grid's min
// faces): o = v - d/2 then lies a denormal distance (5e-41) from the plane, and the ray
// reaches the vertex exactly at t = 0.5. Expected: hits equal brute force. (Here 1/d
// overflows to infinity, so a distance (p - o) * (1/d) comes out infinite, not 0.5.)
TEST(DegenerateRays, DenormalDirectionFromADenormalDistanceToAPlane)
{
    const Scene s = hardScene();
    const float dn = 1e-40f;
    std::vector<Ray> rays;
    for (const glm::vec3& v : s.positions) {
        if (v.x != 0.0f && v.y != 0.0f && v.z != 0.0f) continue;
        for (const glm::vec3& d : {glm::vec3(1, dn, -dn), glm::vec3(-dn, -1, dn), glm::vec3(dn, dn, -1),
                                   glm::vec3(0.6f, 0.8f, dn), glm::vec3(dn, 0.8f, 0.6f)})
            rays.push_back(makeRay(v - 0.5f * d, d));
    }
    ASSERT_GT(rays.size(), 10u);
    expectAllMatch("7 denormal direction, denormal offset", s, rays);
}

// Case 7b: the zero direction vector, with every sign of zero, from inside, outside and
// on planes. Expected: invalid (rayIsValid false), a miss, no read, no lookup.
TEST(DegenerateRays, ZeroDirectionIsACleanMissWithoutReads)
{
    const Scene s = hardScene();
    const auto images = allImages(s, standardGrids());
    for (const glm::vec3& o : {glm::vec3(0.5f), glm::vec3(0.3f, 0.4f, 0.6f), glm::vec3(-1), glm::vec3(1), glm::vec3(0)})
        for (const Ray& r : signedZeroVariants(makeRay(o, glm::vec3(0)))) {
            EXPECT_FALSE(rayIsValid(r));
            expectFreeMiss(images, r, "case 7 zero direction");
        }
    EXPECT_TRUE(rayIsValid(makeRay({0, 0, 0}, {1e-40f, 0, 0}))) << "a denormal direction is not zero";
}

// Case 8: NaN or infinity in the origin, the direction, tmin or tmax, tmin > tmax,
// tmin < 0 (rays go forwards: Intersect.h), a zero direction. Expected: exactly these
// rays are invalid (rayIsValid), and each is a clean miss with no read and no lookup
// in both schemes, both queries.
TEST(DegenerateRays, NonFiniteRaysMissCleanlyWithoutReads)
{
    const Scene s = hardScene();
    const auto images = allImages(s, standardGrids());
    size_t invalid = 0;
    for (const Ray& r : nonFiniteRays()) {
        const bool nonFinite = !std::isfinite(r.o.x) || !std::isfinite(r.o.y) || !std::isfinite(r.o.z) ||
                               !std::isfinite(r.d.x) || !std::isfinite(r.d.y) || !std::isfinite(r.d.z);
        const bool badInterval = std::isnan(r.tmin) || std::isnan(r.tmax) || r.tmin > r.tmax || r.tmin < 0.0f;
        const bool zero = r.d == glm::vec3(0);
        EXPECT_EQ(rayIsValid(r), !(nonFinite || badInterval || zero)) << describeRay(r);
        if (rayIsValid(r)) continue;
        ++invalid;
        EXPECT_FALSE(bruteForce(s, r).valid());
        expectFreeMiss(images, r, "case 8 invalid ray");
    }
    EXPECT_GE(invalid, 20u);
}

// Case 8': the valid rays with an infinite end ([0.7, inf], [inf, inf], from outside
// and from a point inside the scene). Expected: each ends within the read bound and
// equals brute force.
TEST(DegenerateRays, InfiniteIntervalEndsMatchBruteForceWithinBoundedSteps)
{
    const Scene s = hardScene();
    std::vector<Ray> rays;
    for (const Ray& r : nonFiniteRays())
        if (rayIsValid(r)) rays.push_back(r);
    EXPECT_GE(rays.size(), 4u);
    expectAllMatch("8 infinite interval", s, rays);
}

// Case 8'': finite negative tmin (the interval reaching behind the origin). Such rays
// are invalid (rays go forwards); expected: brute force and both schemes miss them.
TEST(DegenerateRays, NegativeTminMatchesBruteForce)
{
    const Scene s = hardScene();
    test::Rng rng(88);
    std::vector<Ray> rays;
    for (int k = 0; k < 200; ++k)
        rays.push_back(makeRay({rng.range(0.1f, 0.9f), rng.range(0.1f, 0.9f), rng.range(0.1f, 0.9f)}, randomUnit(rng),
                               -rng.range(0.05f, 2.0f)));
    expectAllMatch("8 negative tmin", s, rays);
}

// Case 14: origins outside the scene. Rays that miss the grid box (pointing away,
// passing beside it, parallel to a face one ulp outside it) cost nothing: no table
// lookup and no read in either scheme (SchemeStats.ops.hashLookups == 0, reads == 0).
// Rays entering exactly at a box corner or edge, lying in a face plane, and tangent to
// the box are checked against brute force.
TEST(DegenerateRays, MissesCostNoLookupAndBoxTouchingRaysMatch)
{
    const Scene s = hardScene();
    const auto images = allImages(s, standardGrids());
    const std::vector<Ray> edge = boxEdgeRays();
    // The first seven rays of boxEdgeRays() miss the closed box [0,1]^3.
    for (size_t i = 0; i < 7; ++i) {
        if (i == 3) continue; // 1 ulp (a denormal) outside x = 0: see the next test
        EXPECT_FALSE(bruteForce(s, edge[i]).valid());
        expectFreeMiss(images, edge[i], "case 14 miss");
    }
    test::Rng rng(14);
    std::vector<Ray> misses, outside;
    while (misses.size() < 300) {
        glm::vec3 o(rng.range(-3, 4), rng.range(-3, 4), rng.range(-3, 4));
        if (o.x >= -0.01f && o.x <= 1.01f && o.y >= -0.01f && o.y <= 1.01f && o.z >= -0.01f && o.z <= 1.01f) continue;
        const Ray r = makeRay(o, randomUnit(rng));
        if (clearlyMissesUnitBox(r))
            misses.push_back(r);
        else if (outside.size() < 300)
            outside.push_back(r);
    }
    for (const auto& b : images) {
        const SchemeStats st = runFunctional(b->img, b->scheme, misses, Query::Closest, nullptr);
        EXPECT_EQ(st.ops.hashLookups, 0u) << "case 14, " << b->label() << ": misses cost no lookup";
        EXPECT_EQ(st.totalReads(), 0u) << "case 14, " << b->label() << ": misses cost no read";
        EXPECT_EQ(st.hits, 0u);
        const SchemeStats any = runFunctional(b->img, b->scheme, misses, Query::Any, nullptr);
        EXPECT_EQ(any.ops.hashLookups + any.totalReads() + any.hits, 0u) << b->label();
    }
    std::vector<Ray> rays = edge;
    rays.erase(rays.begin() + 3); // checked by the next test
    rays.insert(rays.end(), outside.begin(), outside.end());
    // Aimed at vertices from far outside: entries on every face.
    for (size_t i = 0; i < s.positions.size(); i += 2) {
        const glm::vec3 o = glm::vec3(0.5f) + 3.0f * randomUnit(rng);
        rays.push_back(makeRay(o, s.positions[i] - o));
    }
    const BruteRef ref = bruteRef(s, rays);
    for (const auto& b : images)
        expectMatchesBruteForce("14 outside / box edge", s, *b, rays, &ref, &b - images.data() < 2);
}

// Case 14': the ray parallel to the face x = 0 one ulp outside it (o.x = -1.4e-45, the
// smallest denormal), beside the triangle lying in that face. Expected: a miss in brute
// force and both schemes, with no lookup and no read. Every hit the watertight test
// reports has a finite t (its contract), so a determinant whose reciprocal overflows
// must not turn into a hit at t = inf.
TEST(DegenerateRays, ParallelOneDenormalOutsideAFaceIsACleanMiss)
{
    const Scene s = hardScene();
    const Ray r = boxEdgeRays()[3];
    ASSERT_EQ(r.o.x, down(0.0f));
    const Hit h = bruteForce(s, r);
    EXPECT_FALSE(h.valid()) << "case 14: " << describeRay(r) << ": brute " << describeHit(h);
    if (h.valid()) {
        EXPECT_TRUE(std::isfinite(h.t)) << "a reported hit must have a finite t";
    }
    expectFreeMiss(allImages(s, standardGrids()), r, "case 14 one denormal outside x = 0");
}

// Case 7c (fuzzer finding F5): a direction whose minor components are normal floats
// but whose ratio to the major one (8.9e-75) is below the smallest subnormal. The
// triangle test's shear sees those components as zero, i.e. a ray at constant
// y = 2.37e-38 that meets the triangle; the real ray reaches y = 0 at t = 1, 7.3e-40
// below the scene box, where an exact box clip rejects it. Expected: every scheme
// traces the canonical ray (canonicalRay: such components set to a signed zero) and
// agrees with brute force bit for bit, and canonicalising changes no hit.
TEST(DegenerateRays, MinorDirectionRatiosBelowTheSmallestSubnormal)
{
    Scene s = test::emptyScene("f5");
    test::addTriangle(s, {0, 7.34683969e-40f, 0}, {0, 0.625f, 0.375f}, {0.875f, 0.5f, 14.375f});
    const glm::vec3 o(-2.65894309e+36f, 2.36961728e-38f, 2.31425534e-38f);
    std::vector<Ray> rays{makeRay(o, -o)};
    // The same construction along every axis and with every sign.
    for (int axis = 0; axis < 3; ++axis)
        for (float sign : {1.0f, -1.0f}) {
            glm::vec3 oo(2.36961728e-38f), dd(-2.36961728e-38f);
            oo[axis] = -sign * 2.65894309e+36f;
            dd[axis] = sign * 2.65894309e+36f;
            rays.push_back(makeRay(oo + glm::vec3(0.1f, 0.3f, 0.2f) * glm::vec3(axis != 0, axis != 1, axis != 2), dd));
        }
    const Ray c = canonicalRay(rays[0]);
    EXPECT_EQ(c.d.x, rays[0].d.x);
    EXPECT_EQ(c.d.y, 0.0f);
    EXPECT_TRUE(std::signbit(c.d.y)) << "the zero keeps the component's sign";
    EXPECT_EQ(c.d.z, 0.0f);
    for (const Ray& r : rays) {
        const Hit a = bruteForce(s, r), b = bruteForce(s, canonicalRay(r));
        EXPECT_TRUE(identicalHit(a, b)) << describeRay(r) << ": " << describeHit(a) << " vs " << describeHit(b);
    }
    ASSERT_TRUE(bruteForce(s, rays[0]).valid()) << "the reproducer hits in brute force";
    expectAllMatch("7c sub-subnormal direction ratios", s, rays);
}

// Case 19' (fuzzer finding F7): a planar scene (y = 0) and a ray starting a subnormal
// distance (4.6e-44) above it, moving away. The triangle test's t error is relative to
// the coordinates (0.375 .. 15), so it reports a hit at t = 2.3e-42, i.e. at the origin;
// a box clip widened only relative to t rejected the ray before any read. Expected:
// box clips carry an absolute slack (kPlaneEps * tScale), so both schemes return the
// hit brute force returns, bit for bit, and rays clearly off the plane still miss.
TEST(DegenerateRays, SubnormalOffsetFromAFlatSceneMovingAway)
{
    Scene s = test::emptyScene("f7");
    test::addTriangle(s, {0, 0, 0}, {0.375f, 0, 0}, {-4.375f, 0, 15.125f});
    test::addTriangle(s, {0.375f, 0, 0}, {0.375f, 0, 2}, {-4.375f, 0, 15.125f});
    std::vector<Ray> rays{makeRay({9.62965317e-35f, 4.62428493e-44f, 2.48965083e-35f}, {2, 2, 0})};
    for (float y : {1.4e-45f, -1.4e-45f, 4.6e-44f, -4.6e-44f, 1e-38f, 0.01f, -0.01f})
        for (const glm::vec3& d : {glm::vec3(2, 2, 0), glm::vec3(-1, -2, 1), glm::vec3(0.3f, 1, 0.2f)})
            rays.push_back(makeRay({0.1f, y, 0.5f}, y > 0 ? d : -d));
    ASSERT_TRUE(bruteForce(s, rays[0]).valid()) << "the reproducer hits in brute force";
    EXPECT_FALSE(bruteForce(s, rays.back()).valid()) << "0.01 off the plane, moving away: a miss";
    expectAllMatch("19' subnormal offset from a flat scene", s, rays);
}
