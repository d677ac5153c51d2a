// Passes over a finished kd tree: node visiting with boxes, leaf decoding and the
// build statistics. Kept apart from the builder so the statistics describe the tree as
// encoded, not the builder's intentions.
#include <algorithm>
#include <utility>

#include "accel/KdBuilder.h"
#include "geometry/Error.h"

namespace grug {

void forEachKdNode(const KdTree& tree, const std::function<void(uint32_t index, const AabbD& box, int depth)>& fn)
{
    if (tree.nodes.empty()) return;
    struct Item {
        uint32_t index;
        AabbD box;
        int depth;
    };
    std::vector<Item> stack{{0, tree.box, 0}};
    while (!stack.empty()) {
        Item it = stack.back();
        stack.pop_back();
        GRUG_CHECK(it.index < tree.nodes.size(), "kd tree: node index " << it.index << " out of range");
        fn(it.index, it.box, it.depth);
        const KdNode& n = tree.nodes[it.index];
        if (n.isLeaf()) continue;
        GRUG_CHECK(n.aboveChild() > it.index + 1 && n.aboveChild() < tree.nodes.size(),
                   "kd tree: node " << it.index << " has a bad above child " << n.aboveChild());
        int a = n.axis();
        double s = double(n.split());
        Item below{it.index + 1, it.box, it.depth + 1};
        Item above{n.aboveChild(), it.box, it.depth + 1};
        below.box.hi[a] = s;
        above.box.lo[a] = s;
        stack.push_back(above); // popped after the below subtree: below child first
        stack.push_back(below);
    }
}

std::vector<uint32_t> kdLeafPrims(const KdTree& tree, const KdNode& leaf)
{
    uint32_t n = leaf.primCount();
    if (n == 0) return {};
    if (n == 1) return {leaf.primOrOffset()};
    size_t off = leaf.primOrOffset();
    GRUG_CHECK(off + n <= tree.leafIndices.size(), "kd tree: leaf list out of range");
    return {tree.leafIndices.begin() + std::ptrdiff_t(off), tree.leafIndices.begin() + std::ptrdiff_t(off + n)};
}

KdBuildStats computeKdStats(const KdTree& tree, const KdBuildParams& p)
{
    KdBuildStats st;
    st.leafHistogram.assign(kKdHistogramBuckets, 0);
    double rootMeasure = kdBoxMeasure(tree.box);
    // A point-sized root has no meaningful area: count every node with probability 1.
    double inv = rootMeasure > 0 ? 1.0 / rootMeasure : 0.0;
    double depthSum = 0;
    forEachKdNode(tree, [&](uint32_t index, const AabbD& box, int depth) {
        const KdNode& n = tree.nodes[index];
        ++st.nodes;
        double prob = inv > 0 ? kdBoxMeasure(box) * inv : 1.0;
        if (!n.isLeaf()) {
            ++st.interiorNodes;
            st.sahCost += p.traversalCost * prob;
            return;
        }
        uint32_t c = n.primCount();
        ++st.leaves;
        if (c == 0) ++st.emptyLeaves;
        st.leafRefs += c;
        st.leafHistogram[std::min<size_t>(c, kKdHistogramBuckets - 1)]++;
        st.maxDepth = std::max(st.maxDepth, depth);
        depthSum += depth;
        st.sahCost += p.intersectCost * double(c) * prob;
    });
    GRUG_CHECK(st.nodes == tree.nodes.size(),
               "kd tree: " << tree.nodes.size() << " nodes but " << st.nodes << " reachable");
    st.avgLeafDepth = st.leaves ? depthSum / double(st.leaves) : 0.0;
    return st;
}

} // namespace grug
