#include "Dda.h"

#include <cmath>
#include <limits>

namespace grug {

void quantiseDirection(const GridSpace& g, const float d[3], int64_t out[3])
{
    // Direction in grid units per unit t: d_a * 2^(bits - exp_a). Normalise so the
    // largest magnitude is 2^bits - 1 (exact power-of-two scaling before rounding).
    double v[3];
    double maxAbs = 0.0;
    for (int a = 0; a < 3; ++a) {
        v[a] = scale2(double(d[a]), -g.exp[a]);
        maxAbs = std::max(maxAbs, std::abs(v[a]));
    }
    const double full = scale2(1.0, g.bits) - 1.0;
    for (int a = 0; a < 3; ++a) out[a] = maxAbs > 0.0 ? int64_t(std::llround(v[a] / maxAbs * full)) : 0;
}

void IntegerDda::init(const GridSpace& g, const uint32_t q[3], const float d[3])
{
    int64_t dq[3];
    quantiseDirection(g, d, dq);
    const uint64_t cellUnits = g.unitsPerCell();
    for (int a = 0; a < 3; ++a) m_cells[a] = g.cells[a];
    DdaWord mag[3];
    for (int a = 0; a < 3; ++a) {
        m_dir[a] = dq[a] > 0 ? 1 : (dq[a] < 0 ? -1 : 0);
        mag[a] = DdaWord(dq[a] < 0 ? -dq[a] : dq[a]);
        m_cell[a] = g.cellOfUnits(q[a]);
        if (m_dir[a] < 0 && m_cell[a] > 0 && (uint64_t(q[a]) % cellUnits) == 0) --m_cell[a];
    }
    m_stuck = m_dir[0] == 0 && m_dir[1] == 0 && m_dir[2] == 0;
    for (int a = 0; a < 3; ++a) {
        if (m_dir[a] == 0) continue;
        const uint64_t base = uint64_t(m_cell[a]) * cellUnits;
        const uint64_t n = m_dir[a] > 0 ? base + cellUnits - q[a] : q[a] - base;
        DdaWord others = 1;
        for (int b = 0; b < 3; ++b)
            if (b != a && m_dir[b] != 0) others *= mag[b];
        m_tmax[a] = DdaWord(n) * others;
        m_delta[a] = DdaWord(cellUnits) * others;
    }
}

void IntegerDda::freezeAxis(int a)
{
    if (m_dir[a] == 0) return;
    m_cell[a] = uint32_t(int64_t(m_cell[a]) - m_dir[a]);
    m_dir[a] = 0;
    m_stuck = m_dir[0] == 0 && m_dir[1] == 0 && m_dir[2] == 0;
}

int IntegerDda::step()
{
    if (m_stuck) return -1;
    int best = -1;
    for (int a = 0; a < 3; ++a) {
        if (m_dir[a] == 0) continue;
        if (best < 0 || m_tmax[a] < m_tmax[best]) best = a;
    }
    m_cell[best] = uint32_t(int64_t(m_cell[best]) + m_dir[best]); // may wrap below 0: checked by caller
    m_tmax[best] += m_delta[best];
    return best;
}

DdaExit IntegerDda::runToExit(const uint32_t lo[3], const uint32_t hi[3])
{
    DdaExit e;
    if (m_stuck) {
        e.leftGrid = true;
        return e;
    }
    // Crossings needed to leave the group along each axis, and the parameter of the last one.
    uint64_t k[3] = {0, 0, 0};
    int exitAxis = -1;
    DdaWord exitT = 0;
    for (int a = 0; a < 3; ++a) {
        if (m_dir[a] == 0) continue;
        k[a] = m_dir[a] > 0 ? uint64_t(hi[a]) - m_cell[a] + 1 : uint64_t(m_cell[a]) - lo[a] + 1;
        const DdaWord t = m_tmax[a] + DdaWord(k[a] - 1) * m_delta[a];
        if (exitAxis < 0 || t < exitT) { // ties: the lower axis steps first, so it exits first
            exitAxis = a;
            exitT = t;
        }
    }
    uint64_t steps = k[exitAxis];
    for (int b = 0; b < 3; ++b) {
        if (b == exitAxis || m_dir[b] == 0) continue;
        // Crossings of b that come before the exit: parameter < exitT, or == exitT when b < exitAxis.
        uint64_t n = 0;
        if (m_tmax[b] < exitT || (m_tmax[b] == exitT && b < exitAxis)) {
            const DdaWord span = exitT - m_tmax[b];
            n = uint64_t(b < exitAxis ? span / m_delta[b] + 1 : (span - 1) / m_delta[b] + 1);
        }
        m_cell[b] = uint32_t(int64_t(m_cell[b]) + m_dir[b] * int64_t(n));
        m_tmax[b] += DdaWord(n) * m_delta[b];
        steps += n;
    }
    const uint32_t from = uint32_t(int64_t(m_cell[exitAxis]) + m_dir[exitAxis] * int64_t(k[exitAxis] - 1));
    m_cell[exitAxis] = uint32_t(int64_t(m_cell[exitAxis]) + m_dir[exitAxis] * int64_t(k[exitAxis]));
    m_tmax[exitAxis] += DdaWord(k[exitAxis]) * m_delta[exitAxis];
    e.steps = uint32_t(steps);
    e.axis = exitAxis;
    e.plane = m_dir[exitAxis] > 0 ? int64_t(from) + 1 : int64_t(from);
    e.leftGrid = m_cell[exitAxis] >= m_cells[exitAxis];
    for (int b = 0; b < 3; ++b) e.cell[b] = m_cell[b];
    return e;
}

DdaExit IntegerDda::runToExitStepwise(const uint32_t lo[3], const uint32_t hi[3])
{
    DdaExit e;
    for (;;) {
        const uint32_t from[3] = {m_cell[0], m_cell[1], m_cell[2]};
        const int a = step();
        if (a < 0) {
            e.leftGrid = true; // a zero direction never leaves its cell: nothing further to visit
            return e;
        }
        ++e.steps;
        // Unsigned wrap-around turns a step below cell 0 into a huge index.
        const bool outsideGrid = m_cell[a] >= m_cells[a];
        if (outsideGrid || m_cell[a] < lo[a] || m_cell[a] > hi[a]) {
            e.axis = a;
            e.plane = m_dir[a] > 0 ? int64_t(from[a]) + 1 : int64_t(from[a]);
            e.leftGrid = outsideGrid;
            for (int b = 0; b < 3; ++b) e.cell[b] = m_cell[b];
            return e;
        }
    }
}

void FloatDda::init(const GridSpace& g, const double p[3], const float d[3])
{
    for (int a = 0; a < 3; ++a) {
        const double cs = g.cellSize(a);
        const double rel = (p[a] - g.worldOfUnits(a, 0)) / cs;
        m_cell[a] = int64_t(std::floor(rel));
        m_cell[a] = std::max<int64_t>(0, std::min<int64_t>(m_cell[a], int64_t(g.cells[a]) - 1));
        m_dir[a] = d[a] > 0 ? 1 : (d[a] < 0 ? -1 : 0);
        if (m_dir[a] < 0 && m_cell[a] > 0 && g.cellPlane(a, m_cell[a]) == p[a]) --m_cell[a];
        if (m_dir[a] == 0) {
            m_tmax[a] = std::numeric_limits<double>::infinity();
            continue;
        }
        const double next = g.cellPlane(a, m_dir[a] > 0 ? m_cell[a] + 1 : m_cell[a]);
        m_tmax[a] = (next - p[a]) / double(d[a]);
        m_delta[a] = cs / std::abs(double(d[a]));
    }
}

int FloatDda::step()
{
    int best = -1;
    for (int a = 0; a < 3; ++a) {
        if (m_dir[a] == 0) continue;
        if (best < 0 || m_tmax[a] < m_tmax[best]) best = a;
    }
    if (best < 0) return -1;
    m_cell[best] += m_dir[best];
    m_tmax[best] += m_delta[best];
    return best;
}

double FloatDda::tNext() const
{
    double t = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a)
        if (m_dir[a] != 0) t = std::min(t, m_tmax[a]);
    return t;
}

} // namespace grug
