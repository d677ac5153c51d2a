#include <chrono>
#include "HardSupport.h"
using namespace grug;
using namespace grug::hard;
TEST(Probe, X)
{
    const Scene s = hardScene();
    auto kd = buildKdImage(s);
    auto g = buildGrugImage(s, {3, 24, Threshold::Cells, 1});
    std::vector<Ray> rays = {
        makeRay({0.5f, 0.5f, 0.5f}, {0.1f, 0.2f, 1}, -1.0f),
        makeRay({0.5f, 0.5f, 0.3f}, {0.1f, 0.2f, 1}, -1.0f),
        makeRay({0.4f, 0.45f, 0.3f}, {0.1f, 0.2f, 1}, -0.4f),
        makeRay({-0.5f, 1e-41f, 0.25f}, {1, -1e-40f, 0}),
        makeRay({-0.5f, 0.25f, 0.25f}, {1, 1e-40f, 0}),
        makeRay({0.4f, 0.3f, -1e-41f}, {0, 1e-40f, 1e-40f}),
        makeRay({0.4f, 0.3f, -1e-41f}, {0.2f, 0.1f, 1e-40f}),
    };
    for (auto& r : rays) {
        Hit b = bruteForce(s, r);
        Driver dk(kd->img, Scheme::Kd), dg(g->img, Scheme::Grug);
        printf("%s\n  brute %s kd %s grug %s\n", describeRay(r).c_str(), describeHit(b).c_str(), describeHit(dk.run(r, Query::Closest).hit).c_str(), describeHit(dg.run(r, Query::Closest).hit).c_str());
    }
}
