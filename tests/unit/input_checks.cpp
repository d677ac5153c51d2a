// Input checks that warn: invalid input rays counted by reason (rayFault agrees with
// rayIsValid), a scene without triangles, and both ends of the supported coordinate
// range (no warning at the end, a warning one float step beyond it).
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "InputChecks.h"
#include "SceneFixtures.h"

using namespace grug;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

Ray ray(glm::vec3 o, glm::vec3 d, float tmin = 0.0f, float tmax = kInf)
{
    Ray r;
    r.o = o;
    r.d = d;
    r.tmin = tmin;
    r.tmax = tmax;
    return r;
}

// One triangle spanning [lo, hi] on every axis (two corners of its box).
Scene spanning(float lo, float hi)
{
    Scene s = test::emptyScene("span");
    test::addTriangle(s, {lo, lo, lo}, {hi, lo, hi}, {lo, hi, hi});
    return s;
}

bool mentions(const std::vector<std::string>& w, const std::string& text)
{
    for (const std::string& s : w)
        if (s.find(text) != std::string::npos) return true;
    return false;
}

} // namespace

TEST(InputChecks, EveryInvalidRayHasOneReasonAndOnlyInvalidRaysHaveOne)
{
    const glm::vec3 o(0), d(0, 0, 1);
    const std::vector<std::pair<Ray, RayFault>> cases = {
        {ray(o, d), RayFault::None},
        {ray(o, d, 0.0f, 0.0f), RayFault::None}, // an empty-length interval is still valid
        {ray({kNaN, 0, 0}, d), RayFault::Nan},
        {ray(o, {0, kNaN, 1}), RayFault::Nan},
        {ray(o, d, kNaN), RayFault::Nan},
        {ray(o, d, 0.0f, kNaN), RayFault::Nan},
        {ray({kNaN, kInf, 0}, {0, 0, 0}, -1.0f), RayFault::Nan}, // the first reason wins
        {ray({kInf, 0, 0}, d), RayFault::Infinite},
        {ray(o, {0, -kInf, 1}), RayFault::Infinite},
        {ray(o, {0, 0, 0}), RayFault::ZeroDirection},
        {ray(o, {-0.0f, 0, -0.0f}), RayFault::ZeroDirection},
        {ray(o, d, -1e-30f), RayFault::NegativeTmin},
        {ray(o, d, -kInf), RayFault::NegativeTmin},
        {ray(o, d, 2.0f, 1.0f), RayFault::TminAboveTmax},
        {ray(o, d, 0.0f, -kInf), RayFault::TminAboveTmax},
    };
    InvalidRays counts;
    for (const auto& [r, want] : cases) {
        EXPECT_EQ(rayFault(r), want) << rayFaultName(want);
        EXPECT_EQ(rayIsValid(r), want == RayFault::None) << rayFaultName(want);
        counts.add(r);
    }
    EXPECT_EQ(counts.total(), 13u);
    EXPECT_EQ(counts.json(),
              nlohmann::json(
                  {{"nan", 5}, {"infinite", 2}, {"zero_direction", 2}, {"negative_tmin", 2}, {"tmin_above_tmax", 2}}));
    EXPECT_EQ(counts.text(), "5 nan, 2 infinite, 2 zero_direction, 2 negative_tmin, 2 tmin_above_tmax");
    const std::string w = counts.warning("rays.csv");
    EXPECT_EQ(w.rfind("13 input rays of rays.csv are not valid and traced as misses: 5 nan, 2 infinite", 0), 0u) << w;

    InvalidRays none;
    none.add(ray(o, d));
    EXPECT_EQ(none.total(), 0u);
    EXPECT_EQ(none.warning("x"), "");
    EXPECT_EQ(none.json()["nan"], 0); // every reason is listed, with 0
}

TEST(InputChecks, ASceneWithoutTrianglesWarns)
{
    const auto w = sceneWarnings(test::emptyScene("empty"), "empty.gltf");
    ASSERT_EQ(w.size(), 1u);
    EXPECT_EQ(w[0], "scene empty.gltf has no triangles: every ray misses");
    EXPECT_TRUE(sceneWarnings(spanning(0.0f, 1.0f), "unit").empty());
}

TEST(InputChecks, BothEndsOfTheCoordinateRange)
{
    // The largest coordinate: 2^39 is in range, the next float above it is not, on either side.
    EXPECT_EQ(kMaxSceneCoordinate, std::ldexp(1.0f, 39));
    EXPECT_TRUE(sceneWarnings(spanning(-kMaxSceneCoordinate, kMaxSceneCoordinate), "s").empty());
    const float beyond = std::nextafter(kMaxSceneCoordinate, kInf);
    for (const Scene& s : {spanning(0.0f, beyond), spanning(-beyond, 0.0f), spanning(-3e38f, 3e38f)}) {
        const auto w = sceneWarnings(s, "big.glb");
        ASSERT_EQ(w.size(), 1u);
        EXPECT_NE(w[0].find("scene big.glb has coordinates up to"), std::string::npos) << w[0];
        EXPECT_NE(w[0].find("|coordinate| <= 2^39 (5.5e+11)"), std::string::npos) << w[0];
        EXPECT_NE(w[0].find("at least 2^-30 (9.31e-10)"), std::string::npos) << w[0];
    }
    // The smallest extent: a box 2^-30 on its longest side is in range, a smaller one is
    // not (wherever it lies).
    EXPECT_EQ(kMinSceneExtent, std::ldexp(1.0f, -30));
    EXPECT_TRUE(sceneWarnings(spanning(0.0f, kMinSceneExtent), "s").empty());
    EXPECT_TRUE(sceneWarnings(spanning(-kMinSceneExtent / 2, kMinSceneExtent / 2), "s").empty());
    const float below = std::nextafter(kMinSceneExtent, 0.0f);
    for (const Scene& s : {spanning(0.0f, below), spanning(1e-20f, 2e-20f), spanning(1.0f, 1.0f)}) {
        const auto w = sceneWarnings(s, "small.glb");
        ASSERT_EQ(w.size(), 1u);
        EXPECT_TRUE(mentions(w, "scene small.glb spans only")) << w[0];
        EXPECT_TRUE(mentions(w, "docs/ARCHITECTURE.md, Scene limits")) << w[0];
    }
}
