// The GrUG unit's 3-D DDA (Amanatides & Woo) in integer arithmetic, and a float
// reference for tests.
//
// The ray is quantised once: its start point to N-bit grid units Q (exact floor,
// GridSpace::quantize) and its direction to N-bit integers D (rounded, the largest
// component scaled to 2^N - 1; per axis in units of that axis). Per axis the DDA
// keeps, as the paper describes, tmax (the parameter of the next cell boundary) and
// delta (the parameter step of one cell), here as exact integers on a common
// denominator: tmax_a = n_a * prod_{b != a} |D_b|, delta_a = L * prod_{b != a} |D_b|,
// with n_a the distance in units to the next boundary and L the units per cell. The
// axis with the smallest tmax steps (ties: lowest axis first). The walk is therefore
// the exact cell sequence of the quantised ray, never a rounding artefact; datapath
// width N + 2N bits (held in 128 bits here).
#pragma once

#include <cstdint>

#include "accel/GridSpace.h"

namespace grug {

__extension__ typedef unsigned __int128 DdaWord;

struct DdaExit {
    bool leftGrid = false;        // the ray left the grid: nothing follows
    int axis = 0;                 // axis of the boundary crossed
    int64_t plane = 0;            // cell index of the boundary crossed (plane between cells plane-1 and plane)
    uint32_t cell[3] = {0, 0, 0}; // the first cell outside the group (when !leftGrid)
    uint32_t steps = 0;           // cells stepped
};

class IntegerDda {
public:
    // Starts at grid-unit position q (each < 2^bits) with float direction d. A start
    // exactly on a cell boundary while moving in -axis begins in the lower cell.
    void init(const GridSpace& g, const uint32_t q[3], const float d[3]);
    const uint32_t* cell() const { return m_cell; }
    // Steps until the current cell leaves [lo, hi] (inclusive cell bounds). Computed in
    // closed form (the exit axis is the one whose last crossing inside the group comes
    // first; the other axes' crossings before it are counted by division), with the
    // same result, steps and final state as stepping one cell at a time.
    DdaExit runToExit(const uint32_t lo[3], const uint32_t hi[3]);
    // The same walk, one step at a time: the reference for runToExit.
    DdaExit runToExitStepwise(const uint32_t lo[3], const uint32_t hi[3]);
    // One step; returns the axis stepped, or -1 when the direction is all zero after quantisation.
    int step();
    bool stuck() const { return m_stuck; }
    // After an exit through axis a's grid face: step back into the grid and stop
    // moving along a (the walk then slides along that face, in its cell layer).
    // tmax of the other axes share the factor |D_a|, so their order is unchanged.
    void freezeAxis(int a);

private:
    uint32_t m_cell[3] = {0, 0, 0};
    int m_dir[3] = {0, 0, 0};
    DdaWord m_tmax[3] = {0, 0, 0};
    DdaWord m_delta[3] = {0, 0, 0};
    uint32_t m_cells[3] = {0, 0, 0}; // the grid's cells per axis: a cell index >= it is outside
    bool m_stuck = false;
};

// Float reference: the classic Amanatides-Woo walk on the unquantised ray, in
// double, from world point p. For tests of the integer DDA.
class FloatDda {
public:
    void init(const GridSpace& g, const double p[3], const float d[3]);
    const int64_t* cell() const { return m_cell; }
    int step();           // -1 when the direction is zero
    double tNext() const; // parameter of the next boundary crossing

private:
    int64_t m_cell[3] = {0, 0, 0};
    int m_dir[3] = {0, 0, 0};
    double m_tmax[3] = {0, 0, 0};
    double m_delta[3] = {0, 0, 0};
};

// Quantises a float direction to integers with `bits` bits, per axis in that
// axis's grid units (so anisotropic grids step correctly).
void quantiseDirection(const GridSpace& g, const float d[3], int64_t out[3]);

} // namespace grug
