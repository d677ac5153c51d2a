// The one integer space in which every GrUG cell and group decision is made: the
// build's forced splits, the hash of a ray's start point, the DDA and the group
// bounds all use these definitions, so their boundaries are bit-identical.
//
// Along each axis a the grid spans 2^exp[a] world units starting at origin[a], and
// is divided into 2^bits integer units (N-bit fixed point) and 2^log2Cells cells.
// Both the extent and the unit are powers of two, and the origin is a whole number
// of units. That makes world -> integer conversion exact:
//     q = floor(x * 2^(bits - exp)) - originUnits      (clamped to [0, 2^bits - 1])
// is the true floor of the real-valued position, with no rounding, and a cell
// boundary's world position originUnits + c * 2^(bits - log2Cells) units is an exact
// double. A point lies in cell c exactly when plane(c) <= x < plane(c + 1); the
// upper bound of the grid (x == max) maps into the last cell.
//
// The price of exactness: each axis's extent is rounded up to a power of two, so the
// grid may cover up to twice the scene along an axis (fewer useful cells).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "geometry/Aabb.h"

namespace grug {

// x * 2^k, exactly as std::ldexp(x, k) (one correctly rounded multiplication by an
// exact power of two) but without the library call, which the per-ray paths felt.
inline double scale2(double x, int k)
{
    if (k < -1022 || k > 1023) return std::ldexp(x, k); // 2^k not a normal double
    const uint64_t bits = uint64_t(k + 1023) << 52;
    double p;
    std::memcpy(&p, &bits, sizeof p);
    return x * p;
}

constexpr int kMaxGridLog2 = 10; // 1024^3 cells; the table would be 4 GiB
constexpr int kMinFixedBits = 8;
constexpr int kMaxFixedBits = 32;

struct GridSpace {
    int log2Cells = 6;           // k
    int bits = 24;               // N
    int exp[3] = {0, 0, 0};      // extent along a is 2^exp[a]
    int64_t originUnits[3] = {0, 0, 0};

    // Fits a grid around a box. Throws InputError for k/N out of range, or when the
    // box is so far from the origin relative to its size that N bits cannot place it.
    static GridSpace fit(const Aabb& box, int log2Cells, int bits);

    uint32_t cellsPerAxis() const { return 1u << log2Cells; }
    uint64_t cellCount() const { return uint64_t(1) << (3 * log2Cells); }
    int cellShift() const { return bits - log2Cells; }
    uint64_t unitsPerCell() const { return uint64_t(1) << cellShift(); }
    uint64_t maxUnit() const { return (uint64_t(1) << bits) - 1; }

    double unit(int a) const { return scale2(1.0, exp[a] - bits); }
    double cellSize(int a) const { return scale2(1.0, exp[a] - log2Cells); }
    // World position of integer coordinate u (may lie outside [0, 2^bits]). Exact.
    double worldOfUnits(int a, int64_t u) const { return scale2(double(originUnits[a] + u), exp[a] - bits); }
    double cellPlane(int a, int64_t c) const { return worldOfUnits(a, c << cellShift()); }

    // Exact floor conversion of a world coordinate; NaN maps to 0.
    uint32_t quantize(int a, double x) const;
    uint32_t cellOfUnits(uint32_t q) const { return uint32_t(uint64_t(q) >> cellShift()); } // shift may be 32
    // Concatenation of the top log2Cells bits of each axis: x is most significant.
    uint64_t hash(uint32_t cx, uint32_t cy, uint32_t cz) const
    {
        return (uint64_t(cx) << (2 * log2Cells)) | (uint64_t(cy) << log2Cells) | uint64_t(cz);
    }

    AabbD worldBox() const;   // exact
    Aabb worldBoxFloat() const; // rounded outwards, contains worldBox()
    // World box of cells [lo, hi] (inclusive), grown by `margin` units on every side.
    AabbD cellBox(const uint32_t lo[3], const uint32_t hi[3], int64_t margin) const;
};

// Rounds a double box outwards to float.
Aabb roundOut(const AabbD& b);

} // namespace grug
