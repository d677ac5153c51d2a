// The watertight triangle test: closed intervals, shared edges never leak,
// invalid rays miss.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "Intersect.h"
#include "RayGenerators.h"

using namespace grug;

namespace {
bool hits(const Ray& r, glm::vec3 a, glm::vec3 b, glm::vec3 c, float* tOut = nullptr)
{
    float t, u, v;
    const bool h = rayIsValid(r) && intersectTriangle(precompute(r), a, b, c, r.tmin, r.tmax, t, u, v);
    if (h && tOut) *tOut = t;
    return h;
}
} // namespace

TEST(Intersect, HitsFrontAndBack)
{
    Ray r;
    r.o = {0.25f, 0.25f, -1.0f};
    r.d = {0, 0, 1};
    float t = 0;
    EXPECT_TRUE(hits(r, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, &t));
    EXPECT_EQ(t, 1.0f);
    EXPECT_TRUE(hits(r, {0, 0, 0}, {0, 1, 0}, {1, 0, 0})); // reversed winding
    r.d = {0, 0, -1};
    EXPECT_FALSE(hits(r, {0, 0, 0}, {1, 0, 0}, {0, 1, 0})); // behind
}

TEST(Intersect, IntervalIsClosedAtBothEnds)
{
    Ray r;
    r.o = {0.25f, 0.25f, -1.0f};
    r.d = {0, 0, 1};
    r.tmin = 1.0f;
    r.tmax = 1.0f;
    EXPECT_TRUE(hits(r, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
    r.tmax = std::nextafter(1.0f, 0.0f);
    r.tmin = 0.0f;
    EXPECT_FALSE(hits(r, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
}

TEST(Intersect, SharedEdgeNeverLeaks)
{
    // A quad split along its diagonal; rays through points exactly on the diagonal
    // must hit at least one of the two triangles, from any direction.
    const glm::vec3 a(-1.3f, -0.7f, 0.1f), b(1.1f, -0.9f, 0.3f), c(1.2f, 1.05f, -0.2f), d(-0.8f, 1.3f, 0.05f);
    test::Rng rng(7);
    int leaks = 0;
    for (int i = 0; i < 20000; ++i) {
        const float f = rng.uniform();
        const glm::vec3 target = a + f * (c - a);
        Ray r;
        r.o = {rng.range(-3, 3), rng.range(-3, 3), rng.range(2, 4) * (rng.below(2) ? 1.0f : -1.0f)};
        r.d = target - r.o;
        if (!hits(r, a, b, c) && !hits(r, a, c, d)) ++leaks;
    }
    EXPECT_EQ(leaks, 0);
}

TEST(Intersect, SharedVertexOfFanNeverLeaks)
{
    const glm::vec3 centre(0.1f, 0.2f, 0.0f);
    std::vector<glm::vec3> ring;
    for (int i = 0; i < 7; ++i) {
        const float ang = float(i) * 6.2831853f / 7.0f;
        ring.push_back(centre + glm::vec3(std::cos(ang), std::sin(ang), 0.05f * float(i % 2)));
    }
    test::Rng rng(11);
    int leaks = 0;
    for (int k = 0; k < 2000; ++k) {
        Ray r;
        r.o = {rng.range(-2, 2), rng.range(-2, 2), rng.range(1, 3)};
        r.d = centre - r.o;
        bool any = false;
        for (int i = 0; i < 7; ++i) any |= hits(r, centre, ring[size_t(i)], ring[size_t((i + 1) % 7)]);
        if (!any) ++leaks;
    }
    EXPECT_EQ(leaks, 0);
}

TEST(Intersect, InvalidRaysMissWithoutNaN)
{
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    Ray good;
    good.o = {0.25f, 0.25f, -1.0f};
    good.d = {0, 0, 1};
    EXPECT_TRUE(rayIsValid(good));
    for (int field = 0; field < 6; ++field) {
        Ray r = good;
        if (field == 0) r.o.x = nan;
        if (field == 1) r.d.y = nan;
        if (field == 2) r.o.z = inf;
        if (field == 3) r.d = glm::vec3(0.0f);
        if (field == 4) r.tmin = nan;
        if (field == 5) r.tmax = nan;
        EXPECT_FALSE(rayIsValid(r)) << field;
        EXPECT_FALSE(hits(r, {0, 0, 0}, {1, 0, 0}, {0, 1, 0})) << field;
    }
    Ray unbounded = good;
    unbounded.tmax = inf;
    EXPECT_TRUE(hits(unbounded, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
}

TEST(Intersect, DegenerateTrianglesMiss)
{
    Ray r;
    r.o = {0.5f, 0.0f, -1.0f};
    r.d = {0, 0, 1};
    EXPECT_FALSE(hits(r, {0, 0, 0}, {1, 0, 0}, {2, 0, 0}));          // collinear
    EXPECT_FALSE(hits(r, {0.5f, 0, 0}, {0.5f, 0, 0}, {0.5f, 0, 0})); // a point
}
