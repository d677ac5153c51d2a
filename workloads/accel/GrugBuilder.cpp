#include "accel/GrugBuilder.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <exception>
#include <string>
#include <system_error>
#include <thread>

#include "accel/Clip.h"
#include "geometry/Error.h"

namespace grug {

const char* thresholdName(Threshold t)
{
    switch (t) {
    case Threshold::Sah:
        return "sah";
    case Threshold::Prims:
        return "prims";
    case Threshold::Cells:
        return "cells";
    case Threshold::Depth:
        return "depth";
    }
    return "?";
}

uint32_t GrugBuildParams::effectiveMargin() const
{
    return marginUnits ? marginUnits : kDefaultMarginUnits;
}

namespace {

struct CellRange {
    uint32_t lo[3];
    uint32_t hi[3]; // inclusive
    uint64_t cells() const
    {
        return uint64_t(hi[0] - lo[0] + 1) * uint64_t(hi[1] - lo[1] + 1) * uint64_t(hi[2] - lo[2] + 1);
    }
};

// An aligned node's references are its triangles with their bounds clipped to the node's
// margin-grown box: what the parent's partition computed, so neither the node nor the
// group's subtree build clips them again.
using ARef = KdRef;

// A threshold node, waiting for its subtree: its cells and its references (in the order
// the aligned phase leaves them; the subtree build does not depend on it).
struct PendingGroup {
    CellRange r;
    size_t prims = 0;
    std::vector<ARef> refs;
};

int threadCount(int requested)
{
    return requested > 0 ? requested : int(std::max(1u, std::thread::hardware_concurrency()));
}

// Runs fn(i) for i in [0, n) on up to `threads` threads, in the order `order` gives
// (largest first balances the threads). Rethrows the first failure in index order.
template <typename Fn> void parallelFor(size_t n, int threads, const std::vector<size_t>& order, Fn fn)
{
    std::atomic<size_t> next{0};
    std::vector<std::exception_ptr> errors(n);
    auto worker = [&]() {
        for (size_t k; (k = next.fetch_add(1)) < n;) {
            const size_t i = order.empty() ? k : order[k];
            try {
                fn(i);
            } catch (...) {
                errors[i] = std::current_exception();
            }
        }
    };
    std::vector<std::thread> pool;
    const size_t nThreads = std::min<size_t>(size_t(std::max(1, threads)), n);
    for (size_t t = 1; t < nThreads; ++t) {
        try {
            pool.emplace_back(worker);
        } catch (const std::system_error&) {
            break; // fewer threads: the others (and this one) do the work
        }
    }
    worker();
    for (auto& th : pool) th.join();
    for (auto& e : errors)
        if (e) std::rethrow_exception(e);
}

// The aligned phase: forced splits on cell boundaries down to threshold nodes, which
// become PendingGroups in depth-first order (below child first): the record order.
class AlignedBuilder {
public:
    AlignedBuilder(const Scene& s, const GrugBuildParams& p, GrugForest& f, std::vector<PendingGroup>& groups)
        : m_scene(s), m_p(p), m_f(f), m_groups(groups)
    {
    }

    AabbD box(const CellRange& r) const { return m_f.grid.cellBox(r.lo, r.hi, int64_t(m_f.marginUnits)); }

    AabbD clip(uint32_t t, const AabbD& b) const
    {
        const auto& tri = m_scene.triangles[t];
        return clipTriangleBounds(glm::dvec3(m_scene.positions[tri[0]]), glm::dvec3(m_scene.positions[tri[1]]),
                                  glm::dvec3(m_scene.positions[tri[2]]), b);
    }

    // The references of every pending node live in one arena used as a stack (as in the kd
    // builder): a node owns [begin, size()); no per-node allocation.
    std::vector<ARef>& arena() { return m_arena; }

    // Builds the aligned subtree of the references [begin, size()) and pops them.
    void node(const CellRange& r, size_t begin, int depth)
    {
        ++m_f.stats.alignedNodes;
        m_f.stats.maxAlignedDepth = std::max(m_f.stats.maxAlignedDepth, depth);
        const uint64_t cells = r.cells();
        const size_t n = m_arena.size() - begin;
        bool threshold = n == 0 || cells == 1;
        if (!threshold) {
            if (m_p.threshold == Threshold::Prims) threshold = n <= m_p.thresholdValue;
            if (m_p.threshold == Threshold::Cells) threshold = cells <= m_p.thresholdValue;
            if (m_p.threshold == Threshold::Depth) threshold = depth >= int(m_p.thresholdValue);
            if (m_p.threshold == Threshold::Sah) threshold = n <= m_p.thresholdValue;
        }
        int axis = -1;
        uint32_t plane = 0;
        if (!threshold) {
            double cost = 0;
            bestAlignedSplit(r, m_arena.data() + begin, n, axis, plane, cost);
            if (axis < 0)
                threshold = true;
            else if (m_p.threshold == Threshold::Sah && cost >= m_p.subtree.intersectCost * double(n))
                threshold = true;
        }
        if (threshold) {
            PendingGroup g;
            g.r = r;
            g.prims = n;
            g.refs.assign(m_arena.begin() + std::ptrdiff_t(begin), m_arena.end());
            m_arena.resize(begin);
            m_groups.push_back(std::move(g));
            return;
        }

        CellRange left = r, right = r;
        left.hi[axis] = plane - 1;
        right.lo[axis] = plane;
        const AabbD lb = box(left), rb = box(right);
        // Right (above) references stay in place at [begin, w), left ones are pushed on top;
        // both keep their order.
        const size_t end = m_arena.size();
        size_t w = begin;
        for (size_t i = begin; i < end; ++i) {
            const ARef x = m_arena[i]; // by value: push_back may reallocate
            const AabbD cl = clip(x.tri, lb), cr = clip(x.tri, rb);
            if (!cl.empty()) m_arena.push_back({cl, x.tri});
            if (!cr.empty()) m_arena[w++] = {cr, x.tri}; // w <= i: never an unread reference
        }
        const size_t nLeft = m_arena.size() - end;
        std::copy(m_arena.begin() + std::ptrdiff_t(end), m_arena.end(),
                  m_arena.begin() + std::ptrdiff_t(w)); // dest <= source: a forward copy is safe
        m_arena.resize(w + nLeft);
        node(left, w, depth + 1);      // the left child first: record order
        node(right, begin, depth + 1); // then [begin, w)
    }

private:
    // SAH over every interior cell boundary c of the node. Counts follow the closed,
    // margin-grown child boxes: left holds clipped lo <= plane(c) + margin, right holds
    // clipped hi >= plane(c) - margin. The thresholds rise with c, so each reference's
    // first (last) boundary is found from an estimate and a few exact comparisons, and
    // the counts are prefix sums: O(n + cells) per axis, the same counts as sorting.
    void bestAlignedSplit(const CellRange& r, const ARef* refs, size_t n, int& bestAxis, uint32_t& bestPlane,
                          double& bestCost)
    {
        const GridSpace& g = m_f.grid;
        const double area = g.cellBox(r.lo, r.hi, 0).surfaceArea();
        bestAxis = -1;
        bestCost = 0;
        for (int a = 0; a < 3; ++a) {
            if (r.hi[a] == r.lo[a]) continue;
            const double m = double(m_f.marginUnits) * g.unit(a);
            const int64_t c0 = int64_t(r.lo[a]) + 1, c1 = r.hi[a]; // candidate boundaries
            const size_t nc = size_t(c1 - c0 + 1);
            m_tl.resize(nc);
            m_tr.resize(nc);
            for (size_t k = 0; k < nc; ++k) {
                const double pl = g.cellPlane(a, c0 + int64_t(k));
                m_tl[k] = pl + m;
                m_tr[k] = pl - m;
            }
            // nl[k]: refs whose first boundary with lo <= tl is k (k == nc: none);
            // nr[k + 1]: refs whose last boundary with hi >= tr is k (k == -1: none).
            m_nl.assign(nc + 1, 0);
            m_nr.assign(nc + 1, 0);
            const double invW = 1.0 / g.cellSize(a); // a power of two: exact
            const double tl0 = m_tl[0], tr0 = m_tr[0];
            const int64_t last = int64_t(nc) - 1;
            for (size_t i = 0; i < n; ++i) {
                const double lo = refs[i].b.lo[a], hi = refs[i].b.hi[a];
                const double el = (lo - tl0) * invW;
                int64_t k = !(el > 0) ? 0 : el >= double(nc) ? int64_t(nc) : int64_t(std::ceil(el));
                while (k > 0 && lo <= m_tl[size_t(k - 1)]) --k;
                while (k <= last && !(lo <= m_tl[size_t(k)])) ++k;
                ++m_nl[size_t(k)];
                const double eh = (hi - tr0) * invW;
                int64_t j = !(eh >= 0) ? -1 : eh >= double(nc) ? last : int64_t(eh);
                while (j < last && hi >= m_tr[size_t(j + 1)]) ++j;
                while (j >= 0 && !(hi >= m_tr[size_t(j)])) --j;
                ++m_nr[size_t(j + 1)];
            }
            // Prefix sums: nl(k) = refs with first boundary <= k; nr(k) = refs with last boundary >= k.
            size_t accR = 0;
            for (size_t k = nc; k >= 1; --k) {
                accR += m_nr[k];
                m_nr[k] = accR;
            }
            size_t accL = 0;
            for (size_t k = 0; k < nc; ++k) {
                accL += m_nl[k];
                const size_t nl = accL, nr = m_nr[k + 1];
                const uint32_t c = uint32_t(c0 + int64_t(k));
                CellRange left = r, right = r;
                left.hi[a] = c - 1;
                right.lo[a] = c;
                const double al = g.cellBox(left.lo, left.hi, 0).surfaceArea() / area;
                const double ar = g.cellBox(right.lo, right.hi, 0).surfaceArea() / area;
                double cost =
                    m_p.subtree.traversalCost + m_p.subtree.intersectCost * (al * double(nl) + ar * double(nr));
                if (nl == 0 || nr == 0) cost *= 1.0 - m_p.subtree.emptyBonus;
                if (bestAxis < 0 || cost < bestCost) {
                    bestAxis = a;
                    bestPlane = c;
                    bestCost = cost;
                }
            }
        }
    }

    const Scene& m_scene;
    const GrugBuildParams& m_p;
    GrugForest& m_f;
    std::vector<PendingGroup>& m_groups;
    std::vector<ARef> m_arena;
    std::vector<double> m_tl, m_tr; // scratch: per-boundary thresholds
    std::vector<size_t> m_nl, m_nr; // scratch: counts
};

// The records' cells with x in [x0, x1), as direct entries: slab[((x - x0) * ny + y) * nz + z].
void fillSlab(const GrugForest& f, uint32_t x0, uint32_t x1, uint32_t* slab)
{
    const GridSpace& g = f.grid;
    const uint64_t plane = uint64_t(g.cells[1]) * g.cells[2];
    for (size_t i = 0; i < f.records.size(); ++i) {
        const GroupRecord& rec = f.records[i];
        const uint32_t lo = std::max<uint32_t>(rec.lo[0], x0), hi = std::min<uint32_t>(rec.hi[0] + 1u, x1);
        for (uint32_t x = lo; x < hi; ++x)
            for (uint32_t y = rec.lo[1]; y <= rec.hi[1]; ++y) {
                uint32_t* row = slab + (x - x0) * plane + uint64_t(y) * g.cells[2] + rec.lo[2];
                std::fill(row, row + (rec.hi[2] - rec.lo[2] + 1), uint32_t(i));
            }
    }
}

// The brick encoding (TableEncoding.h), one slab of bricks along x per task: the slab's
// direct entries (B x ny x nz, never the whole grid), then per brick either the uniform
// entry or a block. Blocks are numbered in brick order (slab by slab), so the bytes do
// not depend on the threads.
void encodeBrickTable(GrugForest& f, int threads)
{
    const GridSpace& g = f.grid;
    const TableLayout& t = f.tableLayout;
    GRUG_CHECK(f.records.size() < kBrickUniform, "too many groups for the brick table");
    const uint32_t B = t.brickEdge();
    const uint64_t perSlab = uint64_t(t.bricks[1]) * t.bricks[2];
    const bool kd = t.encoding == TableEncoding::BrickKd;
    const uint32_t words = t.level1Bytes() / 4; // level-1 words per brick
    f.tableBricks.assign(t.brickCount() * words, 0);
    std::vector<std::vector<uint32_t>> blocks(t.bricks[0]);
    std::vector<uint64_t> uniform(t.bricks[0], 0);
    parallelFor(t.bricks[0], threads, {}, [&](size_t s) {
        const uint32_t x0 = uint32_t(s) * B, x1 = std::min<uint32_t>(x0 + B, g.cells[0]);
        std::vector<uint32_t> slab(uint64_t(x1 - x0) * g.cells[1] * g.cells[2]);
        fillSlab(f, x0, x1, slab.data());
        std::vector<uint32_t>& out = blocks[s];
        uint32_t* entries = &f.tableBricks[s * perSlab * words];
        std::vector<BrickBox> boxes;
        auto direct = [&](uint32_t x, uint32_t y, uint32_t z) {
            return slab[(uint64_t(x - x0) * g.cells[1] + y) * g.cells[2] + z];
        };
        for (uint32_t by = 0; by < t.bricks[1]; ++by)
            for (uint32_t bz = 0; bz < t.bricks[2]; ++bz) {
                const uint32_t y0 = by * B, y1 = std::min<uint32_t>(y0 + B, g.cells[1]);
                const uint32_t z0 = bz * B, z1 = std::min<uint32_t>(z0 + B, g.cells[2]);
                const uint32_t first = direct(x0, y0, z0);
                bool same = true;
                for (uint32_t x = x0; x < x1 && same; ++x)
                    for (uint32_t y = y0; y < y1 && same; ++y)
                        for (uint32_t z = z0; z < z1; ++z)
                            if (direct(x, y, z) != first) {
                                same = false;
                                break;
                            }
                uint32_t* e = &entries[(uint64_t(by) * t.bricks[2] + bz) * words];
                if (same) ++uniform[s];
                if (same && !kd) {
                    *e = first | kBrickUniform;
                    continue;
                }
                if (kd) {
                    // The groups meeting the brick, as boxes in its local cells (clipped to
                    // the brick and the grid): inline when their kd tree fits.
                    boxes.clear();
                    for (uint32_t x = x0; x < x1; ++x)
                        for (uint32_t y = y0; y < y1; ++y)
                            for (uint32_t z = z0; z < z1; ++z) {
                                const uint32_t r = direct(x, y, z);
                                bool known = false;
                                for (const BrickBox& bb : boxes) known = known || bb.record == r;
                                if (known) continue;
                                const GroupRecord& rec = f.records[r];
                                const uint32_t o[3] = {x0, y0, z0}, end[3] = {x1, y1, z1};
                                BrickBox bb;
                                bb.record = r;
                                for (int a = 0; a < 3; ++a) {
                                    bb.lo[a] = std::max<uint32_t>(rec.lo[a], o[a]) - o[a];
                                    bb.hi[a] = std::min<uint32_t>(rec.hi[a], end[a] - 1) - o[a];
                                }
                                boxes.push_back(bb);
                            }
                    uint8_t bytes[16];
                    if (encodeBrickTree(boxes.data(), boxes.size(), t.brickLog2, t.recordBits, bytes)) {
                        std::memcpy(e, bytes, 16);
                        continue;
                    }
                }
                const uint64_t block = out.size() >> (3 * t.brickLog2); // local to the slab for now
                // brick: the entry is the block index; brick_kd: word 0 = 0 (a block), word 1 the index
                e[kd ? 1 : 0] = uint32_t(block);
                out.resize(out.size() + t.cellsPerBrick(), kNoRecordEntry);
                for (uint32_t x = x0; x < x1; ++x)
                    for (uint32_t y = y0; y < y1; ++y)
                        for (uint32_t z = z0; z < z1; ++z)
                            out[t.blockEntry(uint32_t(block), x, y, z)] = direct(x, y, z);
            }
    });
    uint64_t nBlocks = 0, cells = 0;
    for (const auto& b : blocks) cells += b.size();
    f.tableCells.reserve(cells);
    for (size_t s = 0; s < blocks.size(); ++s) {
        GRUG_CHECK(nBlocks + (blocks[s].size() >> (3 * t.brickLog2)) < kBrickUniform, "too many table blocks");
        for (uint64_t i = s * perSlab; i < (s + 1) * perSlab; ++i) {
            uint32_t* e = &f.tableBricks[i * words];
            if (!kd && !(e[0] & kBrickUniform)) e[0] += uint32_t(nBlocks);
            if (kd && !(e[0] & 1u)) e[1] += uint32_t(nBlocks);
        }
        nBlocks += blocks[s].size() >> (3 * t.brickLog2);
        f.tableCells.insert(f.tableCells.end(), blocks[s].begin(), blocks[s].end());
        std::vector<uint32_t>().swap(blocks[s]);
        f.uniformBricks += uniform[s];
    }
}

} // namespace

GrugForest buildGrug(const Scene& scene, const GrugBuildParams& p)
{
    GrugForest f;
    f.grid = GridSpace::fit(scene.bounds(), p.log2Cells, p.fixedBits, p.gridFit);
    f.tableLayout = TableLayout::of(f.grid, p.table, p.tableBrickLog2);
    const bool direct = p.table == TableEncoding::Direct;
    // Direct: the whole table; brick: its first level (the second is checked once built).
    const uint64_t tableBytes =
        direct ? f.grid.cellCount() * kHashEntryBytes : f.tableLayout.brickCount() * f.tableLayout.level1Bytes();
    if (tableBytes > p.maxTableBytes)
        throw InputError("GrUG hash table of " + std::to_string(tableBytes >> 20) + " MiB (" +
                         std::to_string(f.grid.cells[0]) + " x " + std::to_string(f.grid.cells[1]) + " x " +
                         std::to_string(f.grid.cells[2]) + " cells" + (direct ? "" : ", first level") +
                         ") exceeds the limit of " + std::to_string(p.maxTableBytes >> 20) +
                         " MiB (grug.max_table_mib)");
    f.marginUnits = p.effectiveMargin();
    const int threads = threadCount(p.threads);

    // 1. The aligned top, serially: it decides the groups and their order.
    std::vector<PendingGroup> groups;
    {
        AlignedBuilder b(scene, p, f, groups);
        CellRange all{};
        for (int a = 0; a < 3; ++a) {
            all.lo[a] = 0;
            all.hi[a] = f.grid.cells[a] - 1;
        }
        // The grid covers the scene bounds, so every triangle starts in the root.
        const AabbD rootBox = b.box(all);
        std::vector<ARef>& refs = b.arena();
        refs.reserve(scene.triangles.size() * 3 + 16); // partitions push; address space only
        for (uint32_t t = 0; t < uint32_t(scene.triangles.size()); ++t) refs.push_back({b.clip(t, rootBox), t});
        b.node(all, 0, 0);
    }
    GRUG_CHECK(groups.size() < kNoSubtree, "too many groups");

    // 2. The groups' subtrees are independent: built in parallel, largest first, then
    //    spliced in record order exactly as a serial build appends them.
    std::vector<KdTree> trees(groups.size());
    {
        std::vector<size_t> order;
        for (size_t i = 0; i < groups.size(); ++i)
            if (groups[i].prims) order.push_back(i);
        std::stable_sort(order.begin(), order.end(),
                         [&](size_t x, size_t y) { return groups[x].prims > groups[y].prims; });
        KdBuildParams sub = p.subtree;
        sub.threads = threads > 1 && order.size() > 1 ? 1 : threads; // the parallelism is across groups
        parallelFor(order.size(), threads, order, [&](size_t i) {
            const AabbD b = f.grid.cellBox(groups[i].r.lo, groups[i].r.hi, int64_t(f.marginUnits));
            trees[i] = buildKdTreeClipped(scene, std::move(groups[i].refs), b, sub);
        });
    }
    GrugBuildStats& st = f.stats;
    size_t totalNodes = 0, totalLeaves = 0;
    for (const KdTree& t : trees) {
        totalNodes += t.nodes.size();
        totalLeaves += t.leafIndices.size();
    }
    GRUG_CHECK(totalNodes < kMaxNodeIndex, "GrUG forest too large");
    f.nodes.reserve(totalNodes);
    f.leafIndices.reserve(totalLeaves);
    f.records.reserve(groups.size());
    uint64_t coveredCells = 0;
    for (size_t i = 0; i < groups.size(); ++i) {
        const PendingGroup& g = groups[i];
        GroupRecord rec{};
        for (int a = 0; a < 3; ++a) {
            rec.lo[a] = uint16_t(g.r.lo[a]);
            rec.hi[a] = uint16_t(g.r.hi[a]);
        }
        rec.root = kNoSubtree;
        ++st.groups;
        st.groupTriangleRefs += g.prims;
        coveredCells += g.r.cells();
        if (g.prims == 0) {
            ++st.emptyGroups;
        } else {
            const KdTree& t = trees[i];
            const uint32_t nodeBase = uint32_t(f.nodes.size());
            const uint32_t leafBase = uint32_t(f.leafIndices.size());
            for (KdNode nd : t.nodes) {
                if (!nd.isLeaf())
                    nd = KdNode::interior(nd.axis(), nd.split(), nd.aboveChild() + nodeBase);
                else if (nd.primCount() >= 2)
                    nd = KdNode::leaf(nd.primCount(), nd.primOrOffset() + leafBase);
                f.nodes.push_back(nd);
            }
            f.leafIndices.insert(f.leafIndices.end(), t.leafIndices.begin(), t.leafIndices.end());
            rec.root = nodeBase;
            st.subtreeNodes += t.stats.nodes;
            st.subtreeLeafRefs += t.stats.leafRefs;
            st.maxSubtreeDepth = std::max(st.maxSubtreeDepth, t.stats.maxDepth);
        }
        f.records.push_back(rec);
    }
    trees.clear();
    // The groups tile the grid (the aligned phase only ever halves a range), so covering
    // every cell once is the same as their volumes adding up to the grid's.
    GRUG_CHECK(coveredCells == f.grid.cellCount(),
               "groups cover " << coveredCells << " of " << f.grid.cellCount() << " cells");

    // 3. The hash table, in slabs of x on every thread (each cell is written once, by the
    //    thread that owns its slab, so the first touch of each page is spread too).
    if (!direct) {
        f.tableLayout = TableLayout::of(f.grid, p.table, p.tableBrickLog2, f.records.size()); // brick_kd: W
        encodeBrickTable(f, threads);
        const uint64_t bytes = (f.tableBricks.size() + f.tableCells.size()) * kTableEntryBytes;
        if (bytes > p.maxTableBytes)
            throw InputError("GrUG hash table (" + f.tableLayout.name() + ") of " + std::to_string(bytes >> 20) +
                             " MiB exceeds the limit of " + std::to_string(p.maxTableBytes >> 20) +
                             " MiB (grug.max_table_mib)");
    } else {
        f.table.resize(f.grid.cellCount()); // default-initialised: every entry is written below
        const uint32_t n = f.grid.cells[0];
        const int slabs = int(std::min<uint32_t>(n, uint32_t(threads) * 4));
        const GridSpace& g = f.grid;
        parallelFor(size_t(slabs), threads, {}, [&](size_t s) {
            const uint32_t x0 = uint32_t(uint64_t(n) * s / uint64_t(slabs));
            const uint32_t x1 = uint32_t(uint64_t(n) * (s + 1) / uint64_t(slabs)); // exclusive
            for (size_t i = 0; i < f.records.size(); ++i) {
                const GroupRecord& rec = f.records[i];
                const uint32_t lo = std::max<uint32_t>(rec.lo[0], x0), hi = std::min<uint32_t>(rec.hi[0] + 1u, x1);
                for (uint32_t x = lo; x < hi; ++x)
                    for (uint32_t y = rec.lo[1]; y <= rec.hi[1]; ++y) {
                        uint32_t* row = &f.table[g.hash(x, y, rec.lo[2])];
                        std::fill(row, row + (rec.hi[2] - rec.lo[2] + 1), uint32_t(i));
                    }
            }
        });
    }
    st.meanCellsPerGroup = double(f.grid.cellCount()) / double(std::max<uint64_t>(1, st.groups));
    st.meanTrianglesPerGroup = double(st.groupTriangleRefs) / double(std::max<uint64_t>(1, st.groups));
    return f;
}

} // namespace grug
