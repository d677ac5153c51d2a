// A kernel's answer for a ray must not depend on the rays it traced before: the
// timed cores reuse one kernel per slot in an order the functional mode never sees.
#include <algorithm>

#include <gtest/gtest.h>

#include "FunctionalRun.h"
#include "RayGenerators.h"
#include "image/ImageBuilder.h"
#include "procedural/Procedural.h"
#include "rays/RayGen.h"

using namespace grug;

namespace {
Hit trace(Kernel& k, const MemoryImage& img, const Ray& r, Query q)
{
    k.start(r, q);
    while (!k.done()) {
        const MemRequest& rq = k.request();
        k.supply(img.at(rq.region, rq.addr, rq.bytes));
    }
    return k.hit();
}
} // namespace

TEST(KernelReuse, AnswersDoNotDependOnThePreviousRays)
{
    const Scene s = makeProcedural("proc:room:20000:1");
    ImageBuildParams bp;
    const MemoryImage img = buildImage(s, bp);
    std::vector<Ray> rays = primaryRays(chooseCamera(s, "", 1.0f), 32, 32);
    const auto more = test::randomRays(s, 2000, 3);
    rays.insert(rays.end(), more.begin(), more.end());
    const auto adv = test::adversarialRays(s, 2000, 4);
    rays.insert(rays.end(), adv.begin(), adv.end());
    for (Scheme scheme : {Scheme::Kd, Scheme::Grug})
        for (Query q : {Query::Closest, Query::Any}) {
            std::vector<Hit> fresh;
            for (const Ray& r : rays) {
                auto k = makeKernel(scheme, img);
                fresh.push_back(trace(*k, img, r, q));
            }
            auto shared = makeKernel(scheme, img);
            std::vector<size_t> order(rays.size());
            for (size_t i = 0; i < order.size(); ++i) order[i] = (i * 7919) % rays.size();
            size_t differ = 0;
            for (size_t i : order) {
                const Hit h = trace(*shared, img, rays[i], q);
                differ += q == Query::Closest ? !sameHit(h, fresh[i]) : h.valid() != fresh[i].valid();
            }
            EXPECT_EQ(differ, 0u) << schemeName(scheme) << (q == Query::Any ? " any" : " closest");
        }
}
