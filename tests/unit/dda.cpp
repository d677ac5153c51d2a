// The integer DDA: exact cell walks of the quantised ray, checked against the
// float reference and against brute-force enumeration of the cells.
#include <cmath>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

#include "Dda.h"
#include "RayGenerators.h"

using namespace grug;

namespace {

using Cell = std::tuple<int64_t, int64_t, int64_t>;

// Cells whose closed box the ray segment from p (parameter 0 .. far) crosses with a
// positive length, by slab tests in double on every cell of a small grid.
std::set<Cell> bruteCells(const GridSpace& g, const double p[3], const float d[3], double minLen)
{
    std::set<Cell> cells;
    for (int64_t x = 0; x < int64_t(g.cells[0]); ++x)
        for (int64_t y = 0; y < int64_t(g.cells[1]); ++y)
            for (int64_t z = 0; z < int64_t(g.cells[2]); ++z) {
                const int64_t c[3] = {x, y, z};
                double t0 = 0, t1 = 1e300;
                bool ok = true;
                for (int a = 0; a < 3 && ok; ++a) {
                    const double lo = g.cellPlane(a, c[a]), hi = g.cellPlane(a, c[a] + 1);
                    if (d[a] == 0.0f) {
                        ok = p[a] >= lo && p[a] <= hi;
                        continue;
                    }
                    double ta = (lo - p[a]) / double(d[a]), tb = (hi - p[a]) / double(d[a]);
                    if (ta > tb) std::swap(ta, tb);
                    t0 = std::max(t0, ta);
                    t1 = std::min(t1, tb);
                }
                if (ok && t1 - t0 > minLen) cells.insert({x, y, z});
            }
    return cells;
}

std::vector<Cell> walk(const GridSpace& g, const uint32_t q[3], const float d[3])
{
    IntegerDda dda;
    dda.init(g, q, d);
    std::vector<Cell> cells;
    const uint32_t lo[3] = {0, 0, 0};
    const uint32_t hi[3] = {g.cells[0] - 1, g.cells[1] - 1, g.cells[2] - 1};
    cells.push_back({dda.cell()[0], dda.cell()[1], dda.cell()[2]});
    for (int guard = 0; guard < 100000; ++guard) {
        const int a = dda.step();
        if (a < 0) break;
        const uint32_t* c = dda.cell();
        if (c[a] < lo[a] || c[a] > hi[a]) break;
        cells.push_back({c[0], c[1], c[2]});
    }
    return cells;
}

} // namespace

TEST(Dda, WalkIsFaceConnectedAndMatchesBruteForceCells)
{
    const GridSpace g = GridSpace::fit(Aabb{{-1, -1, -1}, {1, 1, 1}}, 3, 24);
    test::Rng r(5);
    int extraCells = 0, checked = 0;
    for (int i = 0; i < 400; ++i) {
        double p[3];
        uint32_t q[3];
        float d[3];
        for (int a = 0; a < 3; ++a) {
            q[a] = uint32_t(r.next() & g.maxUnit());
            p[a] = g.worldOfUnits(a, q[a]); // the start point is exactly representable
            d[a] = r.range(-1, 1);
        }
        const auto cells = walk(g, q, d);
        for (size_t k = 1; k < cells.size(); ++k) {
            const auto [x0, y0, z0] = cells[k - 1];
            const auto [x1, y1, z1] = cells[k];
            EXPECT_EQ(std::abs(x1 - x0) + std::abs(y1 - y0) + std::abs(z1 - z0), 1) << "face neighbours only";
        }
        // Every cell the real ray crosses by more than the quantisation error is walked,
        // and the walk adds at most cells grazed within that error.
        const std::set<Cell> walked(cells.begin(), cells.end());
        EXPECT_EQ(walked.size(), cells.size()) << "no cell twice";
        const double tol = 1e-5;
        for (const Cell& c : bruteCells(g, p, d, tol)) EXPECT_TRUE(walked.count(c)) << "missed a crossed cell";
        const auto loose = bruteCells(g, p, d, -tol);
        for (const Cell& c : walked) {
            if (!loose.count(c)) ++extraCells;
        }
        ++checked;
    }
    EXPECT_EQ(extraCells, 0) << "over " << checked << " rays";
}

TEST(Dda, IntegerWalkAgreesWithFloatReference)
{
    const GridSpace g = GridSpace::fit(Aabb{{0, 0, 0}, {3, 1, 2}}, 5, 28);
    test::Rng r(9);
    int differing = 0;
    const int rays = 2000;
    for (int i = 0; i < rays; ++i) {
        uint32_t q[3];
        double p[3];
        float d[3];
        for (int a = 0; a < 3; ++a) {
            q[a] = uint32_t(r.next() & g.maxUnit());
            p[a] = g.worldOfUnits(a, q[a]);
            d[a] = r.range(-1, 1);
        }
        IntegerDda id;
        FloatDda fd;
        id.init(g, q, d);
        fd.init(g, p, d);
        for (int s = 0; s < 200; ++s) {
            const bool same =
                id.cell()[0] == fd.cell()[0] && id.cell()[1] == fd.cell()[1] && id.cell()[2] == fd.cell()[2];
            if (!same) {
                ++differing;
                break;
            }
            const int a = id.step();
            fd.step();
            if (id.cell()[a] >= g.cells[a]) break;
        }
    }
    // The two differ only where the ray passes within rounding of a cell edge.
    EXPECT_LE(differing, rays / 200) << differing << " of " << rays;
}

TEST(Dda, AxisAlignedAndZeroComponents)
{
    const GridSpace g = GridSpace::fit(Aabb{{0, 0, 0}, {1, 1, 1}}, 4, 16);
    const uint32_t q[3] = {100, 2000, 40000};
    for (float sz : {1.0f, -1.0f}) {
        const float d[3] = {0.0f, -0.0f, sz};
        const auto cells = walk(g, q, d);
        for (const auto& [x, y, z] : cells) {
            EXPECT_EQ(x, g.cellOfUnits(q[0]));
            EXPECT_EQ(y, g.cellOfUnits(q[1]));
        }
        EXPECT_EQ(cells.size(), sz > 0 ? 16u - g.cellOfUnits(q[2]) : g.cellOfUnits(q[2]) + 1);
    }
}

TEST(Dda, StartOnBoundaryMovingDownBeginsInTheLowerCell)
{
    const GridSpace g = GridSpace::fit(Aabb{{0, 0, 0}, {1, 1, 1}}, 4, 16);
    const uint32_t q[3] = {uint32_t(5 * g.unitsPerCell()), 7, 7};
    const float down[3] = {-1.0f, 0.1f, 0.1f};
    const float up[3] = {1.0f, 0.1f, 0.1f};
    IntegerDda a, b;
    a.init(g, q, down);
    b.init(g, q, up);
    EXPECT_EQ(a.cell()[0], 4u);
    EXPECT_EQ(b.cell()[0], 5u);
}

TEST(Dda, FullDiagonalOf512GridTakesAtMost3x512Steps)
{
    const GridSpace g = GridSpace::fit(Aabb{{0, 0, 0}, {1, 1, 1}}, 9, 24);
    const uint32_t q[3] = {0, 0, 0};
    const float d[3] = {1.0f, 1.0f, 1.0f};
    IntegerDda dda;
    dda.init(g, q, d);
    const uint32_t lo[3] = {0, 0, 0}, hi[3] = {511, 511, 511};
    const DdaExit e = dda.runToExit(lo, hi);
    EXPECT_TRUE(e.leftGrid);
    EXPECT_LE(e.steps, 3u * 512u);
    EXPECT_GE(e.steps, 511u);
}

TEST(Dda, ClosedFormExitEqualsStepping)
{
    test::Rng r(21);
    for (int k : {0, 1, 3, 6, 9}) {
        const GridSpace g = GridSpace::fit(Aabb{{-2, 0, 1}, {3, 1, 9}}, k, 24);
        for (int i = 0; i < 3000; ++i) {
            uint32_t q[3], lo[3], hi[3];
            float d[3];
            for (int a = 0; a < 3; ++a) {
                q[a] = uint32_t(r.next() & g.maxUnit());
                // Some rays exactly on cell boundaries and some axis-aligned.
                if (r.below(4) == 0) q[a] &= ~uint32_t(g.unitsPerCell() - 1);
                d[a] = r.below(5) == 0 ? 0.0f : r.range(-1, 1);
                if (r.below(8) == 0) d[a] = d[(a + 1) % 3]; // exact diagonals
            }
            IntegerDda a, b;
            a.init(g, q, d);
            b.init(g, q, d);
            for (int ax = 0; ax < 3; ++ax) {
                const uint32_t c = a.cell()[ax];
                lo[ax] = c - std::min<uint32_t>(c, r.below(4));
                hi[ax] = std::min(g.cells[ax] - 1, c + r.below(4));
            }
            for (int hop = 0; hop < 4; ++hop) {
                const DdaExit ea = a.runToExit(lo, hi);
                const DdaExit eb = b.runToExitStepwise(lo, hi);
                ASSERT_EQ(ea.steps, eb.steps);
                ASSERT_EQ(ea.leftGrid, eb.leftGrid);
                if (ea.leftGrid) break;
                ASSERT_EQ(ea.axis, eb.axis);
                ASSERT_EQ(ea.plane, eb.plane);
                for (int ax = 0; ax < 3; ++ax) ASSERT_EQ(ea.cell[ax], eb.cell[ax]);
                // Next group: a box around the new cell.
                for (int ax = 0; ax < 3; ++ax) {
                    const uint32_t c = ea.cell[ax];
                    lo[ax] = c - std::min<uint32_t>(c, r.below(3));
                    hi[ax] = std::min(g.cells[ax] - 1, c + r.below(3));
                }
            }
        }
    }
}
