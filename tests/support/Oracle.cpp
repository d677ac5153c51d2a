#include "Oracle.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "BruteForce.h"
#include "Intersect.h"

namespace grug::test {

OracleResult compareWithBruteForce(const Scene& s, const MemoryImage& img, Scheme scheme, const std::vector<Ray>& rays,
                                   Query q)
{
    OracleResult res;
    res.rays = rays.size();
    std::vector<Hit> got;
    runFunctional(img, scheme, rays, q, &got);
    for (size_t i = 0; i < rays.size(); ++i) {
        const Hit want = bruteForce(s, rays[i], q);
        bool ok;
        if (q == Query::Closest)
            ok = sameHit(want, got[i]);
        else
            ok = want.valid() == got[i].valid();
        if (ok && q == Query::Any && got[i].valid()) {
            const auto& tri = s.triangles[size_t(got[i].prim)];
            float t, u, v;
            ok = intersectTriangle(precompute(rays[i]), s.positions[tri[0]], s.positions[tri[1]], s.positions[tri[2]],
                                   rays[i].tmin, rays[i].tmax, t, u, v);
        }
        if (want.valid()) ++res.hits;
        if (!ok) {
            if (res.mismatches == 0) {
                char buf[512];
                std::snprintf(buf, sizeof buf,
                              "ray %zu o=(%.9g,%.9g,%.9g) d=(%.9g,%.9g,%.9g) [%g,%g]: brute prim %d t=%.9g, "
                              "%s prim %d t=%.9g",
                              i, double(rays[i].o.x), double(rays[i].o.y), double(rays[i].o.z), double(rays[i].d.x),
                              double(rays[i].d.y), double(rays[i].d.z), double(rays[i].tmin), double(rays[i].tmax),
                              want.prim, double(want.t), schemeName(scheme), got[i].prim, double(got[i].t));
                res.firstMismatch = buf;
            }
            ++res.mismatches;
        }
    }
    return res;
}

void expectGrugMatchesOracleAndKd(const Scene& s, const MemoryImage& img, const std::vector<Ray>& rays,
                                  const std::string& what)
{
    const OracleResult cl = compareWithBruteForce(s, img, Scheme::Grug, rays, Query::Closest);
    EXPECT_EQ(cl.mismatches, 0u) << what << ": " << cl.firstMismatch;
    EXPECT_GT(cl.hits, rays.size() / 20) << what;
    const OracleResult any = compareWithBruteForce(s, img, Scheme::Grug, rays, Query::Any);
    EXPECT_EQ(any.mismatches, 0u) << what << " (any hit): " << any.firstMismatch;
    std::vector<Hit> kd, gr;
    runFunctional(img, Scheme::Kd, rays, Query::Closest, &kd);
    runFunctional(img, Scheme::Grug, rays, Query::Closest, &gr);
    size_t differ = 0;
    for (size_t i = 0; i < rays.size(); ++i) differ += !sameHit(kd[i], gr[i]);
    EXPECT_EQ(differ, 0u) << what << ": GrUG and kd must return identical hits";
}

} // namespace grug::test
