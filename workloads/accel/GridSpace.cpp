#include "accel/GridSpace.h"

#include <algorithm>
#include <limits>
#include <string>

#include "geometry/Error.h"

namespace grug {

const char* gridFitName(GridFit f)
{
    switch (f) {
    case GridFit::Pow2:
        return "pow2";
    case GridFit::Bounds:
        return "bounds";
    }
    return "?";
}

GridSpace GridSpace::fit(const Aabb& box, int log2Cells, int bits, GridFit fitMode)
{
    if (log2Cells < 0 || log2Cells > kMaxGridLog2)
        throw InputError("grid log2 cells " + std::to_string(log2Cells) + " is outside 0.." +
                         std::to_string(kMaxGridLog2) + " (the grid must be a power of two per axis)");
    if (bits < kMinFixedBits || bits > kMaxFixedBits || bits < log2Cells)
        throw InputError("fixed-point bits " + std::to_string(bits) + " must be in " + std::to_string(kMinFixedBits) +
                         ".." + std::to_string(kMaxFixedBits) + " and at least the grid's log2 cells (" +
                         std::to_string(log2Cells) + ")");
    GridSpace g;
    g.log2Cells = log2Cells;
    g.bits = bits;
    g.fitMode = fitMode;
    const AabbD b = box.empty() ? AabbD{glm::dvec3(0), glm::dvec3(0)} : toDouble(box);
    const glm::dvec3 ext = b.hi - b.lo;
    double maxExt = std::max(std::max(ext.x, ext.y), ext.z);
    if (!(maxExt > 0.0)) maxExt = 1.0; // a single point: any size works
    for (int a = 0; a < 3; ++a) {
        // A flat axis borrows the largest extent, so cells stay roughly cubic.
        const double e = ext[a] > 0.0 ? ext[a] : maxExt;
        int ex = std::ilogb(e);
        if (std::ldexp(1.0, ex) < e) ++ex;
        for (;; ++ex) {
            const double u = std::ldexp(1.0, ex - bits);
            const double ou = std::floor(b.lo[a] / u); // exact: division by a power of two
            if (std::abs(ou) + std::ldexp(1.0, bits) >=
                std::ldexp(1.0, 53)) // unit coordinates must stay exact in double
                throw InputError("scene is too far from the origin relative to its size for " + std::to_string(bits) +
                                 "-bit grid coordinates (axis " + std::to_string(a) + ")");
            if (ou * u + std::ldexp(1.0, ex) >= b.hi[a]) {
                g.exp[a] = ex;
                g.originUnits[a] = int64_t(ou);
                g.cells[a] = g.maxCellsPerAxis();
                if (fitMode == GridFit::Bounds) {
                    // The cells up to the one holding max (max on a plane: the cell below,
                    // by the clamp, as for pow2). ceil(hi / u) - ou <= 2^bits: exact integers.
                    const double span = std::ceil(b.hi[a] / u) - ou; // units from the origin to max, rounded up
                    const double n = std::ceil(std::ldexp(span, log2Cells - bits));
                    g.cells[a] = uint32_t(std::max(1.0, std::min(n, double(g.maxCellsPerAxis()))));
                }
                break;
            }
        }
    }
    return g;
}

uint32_t GridSpace::quantize(int a, double x) const
{
    const double xs = std::floor(scale2(x, bits - exp[a])); // exact scaling, exact floor
    const double o = double(originUnits[a]);
    if (!(xs > o)) return 0;   // also NaN
    const double rel = xs - o; // exact: both are integers below 2^53
    if (rel >= double(gridUnits(a))) return uint32_t(maxUnit(a));
    return uint32_t(rel);
}

void GridSpace::cellsOverlapping(const Aabb& box, uint32_t out[3]) const
{
    for (int a = 0; a < 3; ++a) {
        if (box.empty()) {
            out[a] = 0;
            continue;
        }
        const double lo = double(box.lo[a]), hi = double(box.hi[a]);
        const AabbD w = worldBox();
        if (hi < w.lo[a] || lo > w.hi[a]) {
            out[a] = 0;
            continue;
        }
        out[a] = cellOfUnits(quantize(a, hi)) - cellOfUnits(quantize(a, lo)) + 1;
    }
}

double GridSpace::cellsInsideFraction(const Aabb& box) const
{
    uint32_t n[3];
    cellsOverlapping(box, n);
    return double(uint64_t(n[0]) * n[1] * n[2]) / double(cellCount());
}

AabbD GridSpace::worldBox() const
{
    AabbD b;
    for (int a = 0; a < 3; ++a) {
        b.lo[a] = worldOfUnits(a, 0);
        b.hi[a] = worldOfUnits(a, int64_t(gridUnits(a)));
    }
    return b;
}

Aabb roundOut(const AabbD& b)
{
    Aabb f;
    for (int a = 0; a < 3; ++a) {
        float lo = float(b.lo[a]), hi = float(b.hi[a]);
        if (double(lo) > b.lo[a]) lo = std::nextafter(lo, -std::numeric_limits<float>::infinity());
        if (double(hi) < b.hi[a]) hi = std::nextafter(hi, std::numeric_limits<float>::infinity());
        f.lo[a] = lo;
        f.hi[a] = hi;
    }
    return f;
}

Aabb GridSpace::worldBoxFloat() const
{
    return roundOut(worldBox());
}

AabbD GridSpace::cellBox(const uint32_t lo[3], const uint32_t hi[3], int64_t margin) const
{
    AabbD b;
    for (int a = 0; a < 3; ++a) {
        b.lo[a] = worldOfUnits(a, (int64_t(lo[a]) << cellShift()) - margin);
        b.hi[a] = worldOfUnits(a, (int64_t(hi[a] + 1) << cellShift()) + margin);
    }
    return b;
}

} // namespace grug
