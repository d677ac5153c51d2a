#include "build/GrugBuilder.h"

#include <algorithm>
#include <string>

#include "build/Clip.h"
#include "geometry/Error.h"

namespace grug {

const char* thresholdName(Threshold t)
{
    switch (t) {
    case Threshold::Sah: return "sah";
    case Threshold::Prims: return "prims";
    case Threshold::Cells: return "cells";
    case Threshold::Depth: return "depth";
    }
    return "?";
}

bool parseThreshold(const std::string& s, Threshold& out)
{
    for (Threshold t : {Threshold::Sah, Threshold::Prims, Threshold::Cells, Threshold::Depth})
        if (s == thresholdName(t)) {
            out = t;
            return true;
        }
    return false;
}

uint32_t GrugBuildParams::effectiveMargin() const { return marginUnits ? marginUnits : kDefaultMarginUnits; }

namespace {

struct CellRange {
    uint32_t lo[3];
    uint32_t hi[3]; // inclusive
    uint64_t cells() const
    {
        return uint64_t(hi[0] - lo[0] + 1) * uint64_t(hi[1] - lo[1] + 1) * uint64_t(hi[2] - lo[2] + 1);
    }
};

class Builder {
public:
    Builder(const Scene& s, const GrugBuildParams& p, GrugForest& f) : m_scene(s), m_p(p), m_f(f) {}

    void node(const CellRange& r, std::vector<uint32_t> prims, int depth)
    {
        ++m_f.stats.alignedNodes;
        m_f.stats.maxAlignedDepth = std::max(m_f.stats.maxAlignedDepth, depth);
        const uint64_t cells = r.cells();
        const size_t n = prims.size();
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
            bestAlignedSplit(r, prims, axis, plane, cost);
            if (axis < 0) threshold = true;
            else if (m_p.threshold == Threshold::Sah && cost >= m_p.subtree.intersectCost * double(n))
                threshold = true;
        }
        if (threshold) return group(r, prims);

        CellRange left = r, right = r;
        left.hi[axis] = plane - 1;
        right.lo[axis] = plane;
        std::vector<uint32_t> lp, rp;
        const AabbD lb = box(left), rb = box(right);
        for (uint32_t t : prims) {
            if (!clip(t, lb).empty()) lp.push_back(t);
            if (!clip(t, rb).empty()) rp.push_back(t);
        }
        prims.clear();
        prims.shrink_to_fit();
        node(left, std::move(lp), depth + 1);
        node(right, std::move(rp), depth + 1);
    }

private:
    AabbD box(const CellRange& r) const { return m_f.grid.cellBox(r.lo, r.hi, int64_t(m_f.marginUnits)); }

    AabbD clip(uint32_t t, const AabbD& b) const
    {
        const auto& tri = m_scene.triangles[t];
        return clipTriangleBounds(glm::dvec3(m_scene.positions[tri[0]]), glm::dvec3(m_scene.positions[tri[1]]),
                                  glm::dvec3(m_scene.positions[tri[2]]), b);
    }

    // SAH over every interior cell boundary of the node. Counts follow the closed,
    // margin-grown child boxes: left holds clipped lo <= plane + margin, right holds
    // clipped hi >= plane - margin.
    void bestAlignedSplit(const CellRange& r, const std::vector<uint32_t>& prims, int& bestAxis, uint32_t& bestPlane,
                          double& bestCost) const
    {
        const AabbD nb = box(r);
        std::vector<AabbD> cb(prims.size());
        for (size_t i = 0; i < prims.size(); ++i) cb[i] = clip(prims[i], nb);
        const GridSpace& g = m_f.grid;
        const double area = m_f.grid.cellBox(r.lo, r.hi, 0).surfaceArea();
        bestAxis = -1;
        bestCost = 0;
        std::vector<double> los(prims.size()), his(prims.size());
        for (int a = 0; a < 3; ++a) {
            if (r.hi[a] == r.lo[a]) continue;
            for (size_t i = 0; i < prims.size(); ++i) {
                los[i] = cb[i].lo[a];
                his[i] = cb[i].hi[a];
            }
            std::sort(los.begin(), los.end());
            std::sort(his.begin(), his.end());
            const double m = double(m_f.marginUnits) * g.unit(a);
            for (uint32_t c = r.lo[a] + 1; c <= r.hi[a]; ++c) {
                const double pl = g.cellPlane(a, c);
                const size_t nl = size_t(std::upper_bound(los.begin(), los.end(), pl + m) - los.begin());
                const size_t nr = size_t(his.end() - std::lower_bound(his.begin(), his.end(), pl - m));
                CellRange left = r, right = r;
                left.hi[a] = c - 1;
                right.lo[a] = c;
                const double al = g.cellBox(left.lo, left.hi, 0).surfaceArea() / area;
                const double ar = g.cellBox(right.lo, right.hi, 0).surfaceArea() / area;
                double cost = m_p.subtree.traversalCost +
                              m_p.subtree.intersectCost * (al * double(nl) + ar * double(nr));
                if (nl == 0 || nr == 0) cost *= 1.0 - m_p.subtree.emptyBonus;
                if (bestAxis < 0 || cost < bestCost) {
                    bestAxis = a;
                    bestPlane = c;
                    bestCost = cost;
                }
            }
        }
    }

    void group(const CellRange& r, const std::vector<uint32_t>& prims)
    {
        GrugBuildStats& st = m_f.stats;
        const uint32_t index = uint32_t(m_f.records.size());
        GRUG_CHECK(index != kNoSubtree, "too many groups");
        GroupRecord rec{};
        for (int a = 0; a < 3; ++a) {
            rec.lo[a] = uint16_t(r.lo[a]);
            rec.hi[a] = uint16_t(r.hi[a]);
        }
        rec.root = kNoSubtree;
        ++st.groups;
        st.groupTriangleRefs += prims.size();
        if (prims.empty()) {
            ++st.emptyGroups;
        } else {
            const KdTree t = buildKdTree(m_scene, prims, box(r), m_p.subtree);
            const uint32_t nodeBase = uint32_t(m_f.nodes.size());
            const uint32_t leafBase = uint32_t(m_f.leafIndices.size());
            GRUG_CHECK(uint64_t(nodeBase) + t.nodes.size() < kMaxNodeIndex, "GrUG forest too large");
            for (KdNode nd : t.nodes) {
                if (!nd.isLeaf()) nd = KdNode::interior(nd.axis(), nd.split(), nd.aboveChild() + nodeBase);
                else if (nd.primCount() >= 2) nd = KdNode::leaf(nd.primCount(), nd.primOrOffset() + leafBase);
                m_f.nodes.push_back(nd);
            }
            m_f.leafIndices.insert(m_f.leafIndices.end(), t.leafIndices.begin(), t.leafIndices.end());
            rec.root = nodeBase;
            st.subtreeNodes += t.stats.nodes;
            st.subtreeLeafRefs += t.stats.leafRefs;
            st.maxSubtreeDepth = std::max(st.maxSubtreeDepth, t.stats.maxDepth);
        }
        m_f.records.push_back(rec);
        const GridSpace& g = m_f.grid;
        for (uint32_t x = r.lo[0]; x <= r.hi[0]; ++x)
            for (uint32_t y = r.lo[1]; y <= r.hi[1]; ++y)
                for (uint32_t z = r.lo[2]; z <= r.hi[2]; ++z) m_f.table[g.hash(x, y, z)] = index;
    }

    const Scene& m_scene;
    const GrugBuildParams& m_p;
    GrugForest& m_f;
};

} // namespace

GrugForest buildGrug(const Scene& scene, const GrugBuildParams& p)
{
    GrugForest f;
    f.grid = GridSpace::fit(scene.bounds(), p.log2Cells, p.fixedBits);
    const uint64_t tableBytes = f.grid.cellCount() * kHashEntryBytes;
    if (tableBytes > p.maxTableBytes)
        throw InputError("GrUG hash table of " + std::to_string(tableBytes >> 20) + " MiB (" +
                         std::to_string(f.grid.cellsPerAxis()) + "^3 cells) exceeds the limit of " +
                         std::to_string(p.maxTableBytes >> 20) + " MiB (grug.max_table_mib)");
    f.marginUnits = p.effectiveMargin();
    f.table.assign(f.grid.cellCount(), kNoSubtree);
    // The grid covers the scene bounds, so every triangle starts in the root.
    std::vector<uint32_t> prims(scene.triangles.size());
    for (uint32_t t = 0; t < uint32_t(prims.size()); ++t) prims[t] = t;
    Builder b(scene, p, f);
    CellRange all{};
    for (int a = 0; a < 3; ++a) {
        all.lo[a] = 0;
        all.hi[a] = f.grid.cellsPerAxis() - 1;
    }
    b.node(all, std::move(prims), 0);
    for (uint32_t v : f.table) GRUG_CHECK(v != kNoSubtree, "a cell maps to no group");
    GrugBuildStats& st = f.stats;
    st.meanCellsPerGroup = double(f.grid.cellCount()) / double(std::max<uint64_t>(1, st.groups));
    st.meanTrianglesPerGroup = double(st.groupTriangleRefs) / double(std::max<uint64_t>(1, st.groups));
    return f;
}

} // namespace grug
