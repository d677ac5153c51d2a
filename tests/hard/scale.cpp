// Both ends of the supported coordinate range (Intersect.h kMaxSceneCoordinate and
// kMinSceneExtent; docs/ARCHITECTURE.md, "Scene limits"). A box room with triangles
// inside is scaled by a power of two so that its largest coordinate is exactly 2^39,
// or its longest side exactly 2^-30, with the rays' origins scaled alike. Scaling by a
// power of two is exact in float, and so is every step of the triangle test as long as
// nothing overflows or leaves the normal range: so at both ends each ray must hit the
// same triangle as in the unscaled scene, at t scaled exactly, in kd and GrUG (and
// equal brute force, with every ray within the read bound). Beyond the ends this
// breaks down (docs): hits are lost above 2^41, t drifts below 2^-35.
#include <cmath>

#include "HardCases.h"

using namespace grug;
using namespace grug::hard;

namespace {

// The box [-1, 1]^3 (12 triangles, seen from inside and outside) and 150 small random
// triangles inside it.
Scene boxRoom()
{
    Scene s = test::emptyScene("box_room");
    const glm::vec3 v[8] = {{-1, -1, -1}, {-1, -1, 1}, {-1, 1, -1}, {-1, 1, 1},
                            {1, -1, -1},  {1, -1, 1},  {1, 1, -1},  {1, 1, 1}};
    const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    for (const auto& f : faces) {
        test::addTriangle(s, v[f[0]], v[f[1]], v[f[2]]);
        test::addTriangle(s, v[f[0]], v[f[2]], v[f[3]]);
    }
    const Scene soup = test::randomSoup(150, 11, 0.15f);
    for (const auto& t : soup.triangles)
        test::addTriangle(s, soup.positions[t[0]] * 1.6f - 0.8f, soup.positions[t[1]] * 1.6f - 0.8f,
                          soup.positions[t[2]] * 1.6f - 0.8f);
    return s;
}

// Rays from inside (as secondary rays start) and from outside (as a camera's), unit directions.
std::vector<Ray> boxRays()
{
    test::Rng rng(3);
    std::vector<Ray> rays;
    auto dir = [&] {
        glm::vec3 d(rng.range(-1, 1), rng.range(-1, 1), rng.range(-1, 1));
        return glm::length(d) > 0.1f ? glm::normalize(d) : glm::vec3(0, 0, 1);
    };
    for (int i = 0; i < 600; ++i)
        rays.push_back(makeRay({rng.range(-0.9f, 0.9f), rng.range(-0.9f, 0.9f), rng.range(-0.9f, 0.9f)}, dir()));
    for (int i = 0; i < 300; ++i) {
        const glm::vec3 eye(0.3f, 0.2f, 3.5f), at(rng.range(-1, 1), rng.range(-1, 1), rng.range(-1, 1));
        rays.push_back(makeRay(eye, glm::normalize(at - eye)));
    }
    return rays;
}

Scene scaled(const Scene& s, float k)
{
    Scene out = s;
    for (glm::vec3& p : out.positions) p *= k;
    return out;
}

std::vector<Ray> scaled(std::vector<Ray> rays, float k)
{
    for (Ray& r : rays) r.o *= k;
    return rays;
}

// Every ray of `rays` on the scene scaled by k hits what it hits unscaled, at t * k.
void expectScaleInvariant(float k)
{
    const Scene base = boxRoom();
    const std::vector<Ray> rays = boxRays();
    const Scene s = scaled(base, k);
    const std::vector<Ray> sr = scaled(rays, k);
    const GridCase grid{6, 24, Threshold::Sah, 8};
    for (Scheme scheme : {Scheme::Kd, Scheme::Grug}) {
        const auto ref = scheme == Scheme::Kd ? buildKdImage(base) : buildGrugImage(base, grid);
        const auto img = scheme == Scheme::Kd ? buildKdImage(s) : buildGrugImage(s, grid);
        std::vector<Hit> want, got;
        runFunctional(ref->img, scheme, rays, Query::Closest, &want);
        runFunctional(img->img, scheme, sr, Query::Closest, &got);
        size_t hits = 0, bad = 0;
        for (size_t i = 0; i < rays.size(); ++i) {
            hits += want[i].valid();
            if (got[i].prim == want[i].prim && (!want[i].valid() || got[i].t == want[i].t * k)) continue;
            if (bad++ < 5)
                ADD_FAILURE() << schemeName(scheme) << " at scale " << k << ", ray " << i << ": prim " << got[i].prim
                              << " t " << got[i].t << ", unscaled prim " << want[i].prim << " t * k " << want[i].t * k;
        }
        EXPECT_EQ(bad, 0u) << schemeName(scheme) << " at scale " << k;
        EXPECT_EQ(hits, rays.size()) << "every ray hits the closed box";
        expectMatchesBruteForce("scale " + std::to_string(k), s, *img, sr);
    }
}

} // namespace

TEST(SceneRange, LargestSupportedCoordinateGivesTheUnscaledHits)
{
    const float k = kMaxSceneCoordinate; // the box's corners are at +-2^39
    ASSERT_EQ(scaled(boxRoom(), k).bounds().hi.x, kMaxSceneCoordinate);
    expectScaleInvariant(k);
}

TEST(SceneRange, SmallestSupportedExtentGivesTheUnscaledHits)
{
    const float k = kMinSceneExtent / 2; // the box's side is 2 * k = 2^-30
    const Aabb b = scaled(boxRoom(), k).bounds();
    ASSERT_EQ(b.hi.x - b.lo.x, kMinSceneExtent);
    expectScaleInvariant(k);
}
