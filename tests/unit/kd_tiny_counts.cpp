// The kd builder's tiny-node counts: the AVX2 version (used where the CPU has it) gives
// exactly the baseline's counts, on values with ties, signed zeros, infinities (the
// padding) and candidates between, on and beside them.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "accel/KdBuildDetail.h"

using namespace grug::kddetail;

TEST(KdTinyCounts, Avx2CountsEqualTheBaselineAndABruteForceLoop)
{
    std::mt19937_64 rng(31);
    const double inf = std::numeric_limits<double>::infinity();
    for (int trial = 0; trial < 2000; ++trial) {
        const size_t n = 1 + rng() % 32, np = (n + 3) & ~size_t(3);
        std::vector<double> lo(np), hi(np), cand;
        for (size_t i = 0; i < n; ++i) {
            const double a = double(int64_t(rng() % 9) - 4) * 0.25, b = a + double(rng() % 5) * 0.25;
            lo[i] = (rng() % 7 == 0) ? -0.0 : a;
            hi[i] = b;
            cand.push_back(lo[i]);
            cand.push_back(std::nextafter(hi[i], inf));
            cand.push_back(std::nextafter(lo[i], -inf));
        }
        for (size_t i = n; i < np; ++i) {
            lo[i] = inf; // padding: never counts
            hi[i] = -inf;
        }
        cand.push_back(0.0);
        const size_t m = cand.size();
        std::vector<uint32_t> l0(m), r0(m), l1(m), r1(m), l2(m), r2(m);
        countTinyBaseline(lo.data(), hi.data(), np, cand.data(), m, l0.data(), r0.data());
        countTiny(lo.data(), hi.data(), np, cand.data(), m, l2.data(), r2.data());
        if (countTinyAvx2Available()) countTinyAvx2(lo.data(), hi.data(), np, cand.data(), m, l1.data(), r1.data());
        for (size_t k = 0; k < m; ++k) {
            uint32_t nl = 0, nr = 0;
            for (size_t j = 0; j < np; ++j) {
                nl += lo[j] <= cand[k];
                nr += hi[j] >= cand[k];
            }
            ASSERT_EQ(l0[k], nl) << "trial " << trial << " candidate " << k;
            ASSERT_EQ(r0[k], nr) << "trial " << trial << " candidate " << k;
            ASSERT_EQ(l2[k], nl);
            ASSERT_EQ(r2[k], nr);
            if (countTinyAvx2Available()) {
                ASSERT_EQ(l1[k], nl) << "AVX2, trial " << trial;
                ASSERT_EQ(r1[k], nr) << "AVX2, trial " << trial;
            }
        }
    }
    if (!countTinyAvx2Available()) GTEST_SKIP() << "no AVX2 here: only the baseline was checked";
}
