#include "GrugTraversal.h"

#include <cmath>
#include <limits>

#include "TraversalMath.h"
#include "geometry/Error.h"

namespace grug {

GrugTraversal::GrugTraversal(const GrugKernelConfig& cfg) : m_cfg(cfg)
{
    m_gridBox = cfg.grid.worldBoxFloat();
    m_worldBox = cfg.grid.worldBox();
    for (int a = 0; a < 3; ++a) m_marginWorld = std::max(m_marginWorld, double(cfg.marginUnits) * cfg.grid.unit(a));
}

const MemRequest& GrugTraversal::request() const
{
    return m_state == State::Walk ? m_walker.request() : m_req;
}

void GrugTraversal::start(const Ray& given, Query q)
{
    const Ray ray = canonicalRay(given); // the ray the triangle test sees
    m_best = Hit{};
    m_state = State::Done;
    if (!rayIsValid(ray)) return;
    m_ray.init(ray, q, m_cfg.sceneBox);
    float t0 = ray.tmin, t1 = ray.tmax;
    if (!clipToBox(ray.o, ray.d, m_ray.invD, m_gridBox, m_ray.boxSlack, t0, t1)) return; // a miss costs no lookup
    m_tGridExit = t1;

    // Hash init: the start point, in double so that it lies on the ray. Outside the
    // grid it is the entry point, with the entry axis set exactly to the grid face.
    const GridSpace& g = m_cfg.grid;
    const AabbD& wb = m_worldBox;
    double p[3];
    int entryAxis = -1;
    double entryT = double(ray.tmin);
    for (int a = 0; a < 3; ++a) {
        if (ray.d[a] == 0.0f) continue;
        const double face = ray.d[a] > 0.0f ? wb.lo[a] : wb.hi[a];
        const double s = (face - double(ray.o[a])) / double(ray.d[a]);
        if (s > entryT) {
            entryT = s;
            entryAxis = a;
        }
    }
    for (int a = 0; a < 3; ++a) p[a] = double(ray.o[a]) + entryT * double(ray.d[a]);
    if (entryAxis >= 0) p[entryAxis] = ray.d[entryAxis] > 0.0f ? wb.lo[entryAxis] : wb.hi[entryAxis];
    for (int a = 0; a < 3; ++a) m_q[a] = g.quantize(a, p[a]);

    const float d[3] = {ray.d.x, ray.d.y, ray.d.z};
    m_dda.init(g, m_q, d);
    requestTable(m_dda.cell());
}

void GrugTraversal::requestTable(const uint32_t cell[3])
{
    ++m_ops.hashLookups;
    m_state = State::TableRead;
    if (m_cfg.table.encoding == TableEncoding::Direct) {
        m_req = {m_cfg.tableBase + m_cfg.grid.hash(cell[0], cell[1], cell[2]) * kHashEntryBytes, kHashEntryBytes,
                 Region::HashTable};
        return;
    }
    for (int a = 0; a < 3; ++a) m_cell[a] = cell[a];
    const uint32_t bytes = m_cfg.table.level1Bytes();
    m_req = {m_cfg.tableBase + m_cfg.table.brickIndex(cell[0], cell[1], cell[2]) * bytes, bytes, Region::TableBricks};
}

void GrugTraversal::requestRecord(uint32_t record)
{
    m_state = State::RecordRead;
    m_req = {m_cfg.recordBase + uint64_t(record) * kGroupRecordBytes, kGroupRecordBytes, Region::GrugRecords};
}

void GrugTraversal::supply(const uint8_t* data)
{
    switch (m_state) {
    case State::TableRead: {
        const uint32_t entry = loadU32(data);
        const TableLayout& t = m_cfg.table;
        if (t.encoding == TableEncoding::Direct) return requestRecord(entry);
        uint32_t block = entry;
        if (t.encoding == TableEncoding::BrickKd) {
            if (entry & 1u) { // the brick's groups inline: the cell's low bits walk its tree
                const uint32_t mask = t.brickEdge() - 1;
                const uint32_t local[3] = {m_cell[0] & mask, m_cell[1] & mask, m_cell[2] & mask};
                return requestRecord(decodeBrickTree(data, t.brickLog2, t.recordBits, local));
            }
            block = loadU32(data + 4);
        } else if (entry & kBrickUniform) {
            return requestRecord(entry & ~kBrickUniform); // a uniform brick: one read
        }
        // The brick's block: the cell's low bits select its entry (a dependent read).
        m_state = State::CellRead;
        m_req = {m_cfg.cellsBase + t.blockEntry(block, m_cell[0], m_cell[1], m_cell[2]) * kTableEntryBytes,
                 kTableEntryBytes, Region::TableCells};
        return;
    }
    case State::CellRead: {
        const uint32_t record = loadU32(data);
        GRUG_CHECK(record != kNoRecordEntry, "brick table: a cell outside the grid was looked up");
        return requestRecord(record);
    }
    case State::RecordRead: {
        ++m_ops.groupsVisited;
        uint32_t lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            lo[a] = uint32_t(data[2 * a]) | uint32_t(data[2 * a + 1]) << 8;
            hi[a] = uint32_t(data[6 + 2 * a]) | uint32_t(data[6 + 2 * a + 1]) << 8;
        }
        const uint32_t root = loadU32(data + 12);
        // The DDA runs to the group's exit; in hardware this overlaps the subtree walk.
        runDda(lo, hi);
        const Ray& r = m_ray.ray;
        if (root != kNoSubtree) {
            const Aabb box = roundOut(m_cfg.grid.cellBox(lo, hi, int64_t(m_cfg.marginUnits)));
            float tn = r.tmin, tf = r.tmax;
            if (clipToBox(r.o, r.d, m_ray.invD, box, m_ray.boxSlack, tn, tf)) {
                m_walker.begin(m_cfg.refs, root, tn, tf);
                m_state = State::Walk;
                return;
            }
        }
        return afterGroup();
    }
    case State::Walk:
        m_walker.supply(data, m_ray, m_best, m_ops);
        if (m_walker.finished()) afterGroup();
        return;
    case State::Done:
        GRUG_CHECK(false, "supply() on a finished GrUG traversal");
    }
}

void GrugTraversal::runDda(const uint32_t lo[3], const uint32_t hi[3])
{
    const Ray& r = m_ray.ray;
    const GridSpace& g = m_cfg.grid;
    for (int slides = 0;; ++slides) {
        m_exit = m_dda.runToExit(lo, hi);
        m_ops.ddaSteps += m_exit.steps;
        if (m_dda.stuck()) {
            m_tExit = std::numeric_limits<float>::infinity();
            return;
        }
        const int a = m_exit.axis;
        const double plane = g.cellPlane(a, m_exit.plane);
        const double t = (plane - double(r.o[a])) / double(r.d[a]);
        m_tExit = float(t);
        if (!m_exit.leftGrid || slides >= 3) return;
        // A grazing ray within a unit of a grid face: its quantised twin may reach
        // the face long before the real ray does. Where the real ray crosses the face
        // tells: if that is another cell of the layer, slide along the face there.
        bool early = false;
        for (int b = 0; b < 3; ++b) {
            if (b == a) continue;
            const uint32_t cb = g.cellOfUnits(g.quantize(b, double(r.o[b]) + t * double(r.d[b])));
            if (cb != m_dda.cell()[b]) early = true;
        }
        if (!early) return;
        m_dda.freezeAxis(a);
        if (m_dda.stuck()) {
            m_exit.leftGrid = true;
            return;
        }
    }
}

// The done buffer: retire the ray, or re-hash the DDA's exit cell.
void GrugTraversal::afterGroup()
{
    const Ray& r = m_ray.ray;
    if (m_best.valid()) {
        if (m_ray.query == Query::Any) {
            m_state = State::Done;
            return;
        }
        const float marginT =
            float(m_marginWorld) / std::max(std::abs(r.d.x), std::max(std::abs(r.d.y), std::abs(r.d.z)));
        if (certainlyBefore(m_best.t + marginT, m_tExit, m_ray.tScale)) {
            m_state = State::Done;
            return;
        }
    }
    if (m_dda.stuck() || m_exit.leftGrid || widenDown(m_tExit) > r.tmax || widenDown(m_tExit) > m_tGridExit) {
        m_state = State::Done;
        return;
    }
    requestTable(m_exit.cell);
}

} // namespace grug
