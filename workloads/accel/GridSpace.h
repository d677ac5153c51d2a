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
// Two fits (build.grug.grid_fit):
//   pow2   (default) every axis has 2^log2Cells cells: its extent is rounded up to a
//          power of two, so the grid may cover up to twice the scene along an axis
//          (on real scenes only about a third of the cells touch the scene's box);
//   bounds the same cell size, origin and integer space, but axis a keeps only the
//          n_a = cells[a] <= 2^log2Cells cells that cover the scene's min..max: less
//          than one unit of slack below min and less than one cell above max. The
//          hash indexes nx * ny * nz cells, (cx * ny + cy) * nz + cz, and the grid ends
//          at n_a along a (worldBox, maxUnit(a), the DDA's exit). The cell size per
//          axis is the same power of two as pow2's: already the smallest power of two
//          whose 2^log2Cells cells cover the axis from a unit-aligned origin.
// For a pow2 grid cells[a] == 2^log2Cells and the hash is the concatenation of the
// top log2Cells bits of each axis, so both fits are one code path.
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

enum class GridFit : uint8_t { Pow2, Bounds };
const char* gridFitName(GridFit f);

struct GridSpace {
    int log2Cells = 6;      // k
    int bits = 24;          // N
    int exp[3] = {0, 0, 0}; // 2^exp[a] = 2^k cells of axis a (the N-bit space's extent)
    int64_t originUnits[3] = {0, 0, 0};
    uint32_t cells[3] = {64, 64, 64}; // n_a: cells along a, 1..2^k (2^k for pow2)
    GridFit fitMode = GridFit::Pow2;

    // Fits a grid around a box. Throws InputError for k/N out of range, or when the
    // box is so far from the origin relative to its size that N bits cannot place it.
    static GridSpace fit(const Aabb& box, int log2Cells, int bits, GridFit fit = GridFit::Pow2);

    uint32_t maxCellsPerAxis() const { return 1u << log2Cells; } // 2^k
    uint64_t cellCount() const { return uint64_t(cells[0]) * cells[1] * cells[2]; }
    int cellShift() const { return bits - log2Cells; }
    uint64_t unitsPerCell() const { return uint64_t(1) << cellShift(); }
    // The top unit of the N-bit space (2^N - 1); the grid along a ends below gridUnits(a).
    uint64_t maxUnit() const { return (uint64_t(1) << bits) - 1; }
    uint64_t gridUnits(int a) const { return uint64_t(cells[a]) << cellShift(); } // <= 2^N
    uint64_t maxUnit(int a) const { return gridUnits(a) - 1; }                    // the last cell's top unit

    double unit(int a) const { return scale2(1.0, exp[a] - bits); }
    double cellSize(int a) const { return scale2(1.0, exp[a] - log2Cells); }
    // World position of integer coordinate u (may lie outside [0, 2^bits]). Exact.
    double worldOfUnits(int a, int64_t u) const { return scale2(double(originUnits[a] + u), exp[a] - bits); }
    double cellPlane(int a, int64_t c) const { return worldOfUnits(a, c << cellShift()); }

    // Exact floor conversion of a world coordinate, clamped to [0, maxUnit(a)]; NaN maps to 0.
    uint32_t quantize(int a, double x) const;
    uint32_t cellOfUnits(uint32_t q) const { return uint32_t(uint64_t(q) >> cellShift()); } // shift may be 32
    // Table index of a cell, (cx * ny + cy) * nz + cz, in [0, cellCount()). For a pow2
    // grid it is the concatenation of the top log2Cells bits of each axis (x most significant).
    uint64_t hash(uint32_t cx, uint32_t cy, uint32_t cz) const
    {
        return (uint64_t(cx) * cells[1] + cy) * cells[2] + cz;
    }
    // Cells along each axis whose (half-open; the last one closed) interval holds a
    // point of box [lo, hi]; 0 for an empty box. cellCount() of them overlap the box.
    void cellsOverlapping(const Aabb& box, uint32_t out[3]) const;
    // Share of the grid's cells that overlap the box.
    double cellsInsideFraction(const Aabb& box) const;

    AabbD worldBox() const;     // exact: [origin, origin + n_a cells] per axis
    Aabb worldBoxFloat() const; // rounded outwards, contains worldBox()
    // World box of cells [lo, hi] (inclusive), grown by `margin` units on every side.
    AabbD cellBox(const uint32_t lo[3], const uint32_t hi[3], int64_t margin) const;
};

// Rounds a double box outwards to float.
Aabb roundOut(const AabbD& b);

} // namespace grug
