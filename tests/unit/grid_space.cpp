// The one integer space: exact world -> grid conversion, cell planes that agree
// with the hash bit for bit, and clear errors for grids that cannot exist.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "RayGenerators.h"
#include "accel/GridSpace.h"
#include "geometry/Error.h"

using namespace grug;

TEST(GridSpace, CoversTheBoxWithPowerOfTwoExtents)
{
    const Aabb box{{-1.3f, 0.25f, 7.0f}, {2.9f, 0.26f, 1000.0f}};
    const GridSpace g = GridSpace::fit(box, 6, 24);
    const AabbD w = g.worldBox();
    for (int a = 0; a < 3; ++a) {
        EXPECT_LE(w.lo[a], double(box.lo[a]));
        EXPECT_GE(w.hi[a], double(box.hi[a]));
        const double ext = w.hi[a] - w.lo[a];
        EXPECT_EQ(ext, std::ldexp(1.0, g.exp[a]));
        EXPECT_LT(ext, 4.0 * (double(box.hi[a]) - double(box.lo[a]))) << "extent should be tight";
    }
}

TEST(GridSpace, QuantizeIsTheExactFloor)
{
    const Aabb box{{-3.7f, 148376.0f, -223423.5f}, {5.1f, 148390.0f, -223400.0f}};
    for (int bits : {12, 16, 24, 32}) {
        const GridSpace g = GridSpace::fit(box, 4, bits);
        test::Rng r{uint64_t(bits)};
        for (int i = 0; i < 20000; ++i) {
            const int a = int(r.below(3));
            const float x = r.range(box.lo[a], box.hi[a]);
            const uint32_t q = g.quantize(a, x);
            EXPECT_LE(g.worldOfUnits(a, q), double(x));
            if (q < g.maxUnit()) {
                EXPECT_GT(g.worldOfUnits(a, int64_t(q) + 1), double(x));
            }
        }
    }
}

TEST(GridSpace, CellPlanesAgreeWithTheHash)
{
    const Aabb box{{0.1f, -2.0f, 3.0f}, {1.7f, 5.0f, 3.5f}};
    const GridSpace g = GridSpace::fit(box, 5, 20);
    for (int a = 0; a < 3; ++a)
        for (uint32_t c = 1; c < g.cells[a]; ++c) {
            const double plane = g.cellPlane(a, c);
            EXPECT_EQ(g.cellOfUnits(g.quantize(a, plane)), c) << "a point on plane c is in cell c";
            const double below = std::nextafter(plane, -1e300);
            EXPECT_EQ(g.cellOfUnits(g.quantize(a, below)), c - 1) << "one ulp below is in cell c-1";
            const float fb = std::nextafter(float(plane), -1e30f);
            if (double(fb) < plane) {
                EXPECT_EQ(g.cellOfUnits(g.quantize(a, fb)), c - 1);
            }
        }
}

TEST(GridSpace, UpperBoundMapsIntoTheLastCell)
{
    const Aabb box{{0, 0, 0}, {1, 2, 4}}; // extents are already powers of two
    const GridSpace g = GridSpace::fit(box, 3, 16);
    for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(g.worldBox().hi[a], double(box.hi[a]));
        EXPECT_EQ(g.cellOfUnits(g.quantize(a, box.hi[a])), g.cells[a] - 1);
        EXPECT_EQ(g.quantize(a, 1e30), g.maxUnit());
        EXPECT_EQ(g.quantize(a, -1e30), 0u);
        EXPECT_EQ(g.quantize(a, std::numeric_limits<double>::quiet_NaN()), 0u);
    }
    EXPECT_EQ(g.hash(7, 7, 7), g.cellCount() - 1);
    EXPECT_EQ(g.hash(1, 0, 0), 64u);
    EXPECT_EQ(g.hash(0, 1, 0), 8u);
    EXPECT_EQ(g.hash(0, 0, 1), 1u);
}

TEST(GridSpace, PlanarAndPointBoxesHaveNoZeroExtent)
{
    const GridSpace planar = GridSpace::fit(Aabb{{0, 5, 0}, {10, 5, 3}}, 4, 24);
    const GridSpace point = GridSpace::fit(Aabb{{2, 2, 2}, {2, 2, 2}}, 4, 24);
    for (int a = 0; a < 3; ++a) {
        EXPECT_GT(planar.cellSize(a), 0.0);
        EXPECT_GT(point.cellSize(a), 0.0);
    }
    EXPECT_EQ(planar.cellSize(1), planar.cellSize(0)) << "a flat axis borrows the largest extent";
}

TEST(GridSpace, BadGridsAreInputErrors)
{
    const Aabb box{{0, 0, 0}, {1, 1, 1}};
    EXPECT_THROW(GridSpace::fit(box, -1, 24), InputError);
    EXPECT_THROW(GridSpace::fit(box, kMaxGridLog2 + 1, 24), InputError);
    EXPECT_THROW(GridSpace::fit(box, 6, 4), InputError);
    EXPECT_THROW(GridSpace::fit(box, 9, 8), InputError) << "fewer bits than cells";
    EXPECT_THROW(GridSpace::fit(box, 6, 33), InputError);
    try {
        GridSpace::fit(Aabb{{1e30f, 0, 0}, {1e30f, 1e-3f, 1e-3f}}, 6, 32); // flat x borrows 1e-3
        FAIL() << "a tiny scene far from the origin cannot be placed with 32 bits";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("too far from the origin"), std::string::npos);
    }
}
