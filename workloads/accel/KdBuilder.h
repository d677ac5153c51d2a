// SAH kd-tree builder with perfect splits: the stack kd-tree baseline's acceleration
// structure, emitted directly in the 8-byte KdNode encoding of image/Layout.h.
//
// Cost model (Wald & Havran 2006, "On building fast kd-trees for ray tracing, and on
// doing that in O(N log N)"): splitting a node V at plane p costs
//     C(p) = lambda(p) * (K_T + K_I * (P_L * N_L + P_R * N_R)),
// P_{L,R} = SA(child) / SA(V), lambda = 1 - emptyBonus when N_L == 0 or N_R == 0, else 1.
// Defaults K_T = 15, K_I = 20, emptyBonus = 0.2. When a box has zero surface area (all
// geometry on a line) its length is used as the measure instead (kdBoxMeasure).
//
// Split search (O(N log N) overall: O(n) per node for binning, and the exact search is only
// used on nodes of bounded size):
//   * nodes with more than kKdExactThreshold (256) references: binned SAH, kKdBins (64)
//     bins per axis over the union of the references' clipped bounds, plus the two planes
//     just outside that union (they cut off empty space); one pass bins all three axes;
//   * smaller nodes: exact SAH over every event candidate, "just below" each reference's
//     clipped lo and "just above" each hi (W-H's event planes). From 33 references the lo
//     and hi values are sorted per axis and swept with two monotone pointers; up to 32 the
//     counts are taken by brute force, which is faster than sorting tiny arrays.
// Every candidate is a float (the traversal decodes splits as float) that lies strictly
// inside the node's open interval on its axis; candidates that do not are rejected. "Just
// below x" is the largest float <= x - 2m, where m = 1e-9 * (largest |coordinate| in the
// build) is the classification margin below, so the reference really lands on one side only.
//
// Classification (closed boxes, perfect splits): the children are the node box cut at
// exactly the float split s. A reference whose clipped bounds end before s - m goes below,
// one starting after s + m goes above; everything else is re-clipped in double from the
// original triangle against each child box (clipTriangleBounds) and goes to every child
// where the clip is non-empty. So a triangle touching the plane is in both children, and a
// triangle lying in the plane is in both children too ("both" for flat cells): this is what
// the closed-box containment invariant below demands. The SAH counts match this:
// N_L = #(lo <= s), N_R = #(hi >= s). The candidates just outside each reference let the
// SAH put planar triangles on one side only, as W-H's planar events do.
//
// Termination: a node becomes a leaf when it has no references, when its depth reaches
// maxDepth (auto: min(round(8 + 1.3 log2 N), kMaxKdDepth); explicit values are clamped to
// kMaxKdDepth), or when no candidate beats the leaf cost K_I * N. With maxLeafPrims > 0 a node
// above that size splits anyway at its cheapest candidate that sends fewer than N references
// to each side (if one exists).
//
// Threads: in builds of at least 16384 references, subtrees of at most max(N/64, 4096)
// references are built as parallel tasks (KdBuildParams::threads) and spliced back in
// preorder; the nodes and leaf lists are bit-identical to a single-threaded build.
//
// Invariant (tested): for every leaf, every triangle whose clipTriangleBounds against the
// leaf's closed box is non-empty is in the leaf's list; and every listed triangle touches the
// box (up to the clip tolerance). Leaf lists are in ascending triangle index. The build is
// deterministic and independent of the order of the prims list. Leaf depth never exceeds
// kMaxKdDepth, so the 64-entry traversal stack cannot overflow.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "geometry/Aabb.h"
#include "geometry/Scene.h"
#include "image/Layout.h"

namespace grug {

struct KdBuildParams {
    double traversalCost = 15.0; // K_T (Wald & Havran 2006)
    double intersectCost = 20.0; // K_I
    double emptyBonus = 0.2;     // cost factor (1 - emptyBonus) when one side is empty
    int maxDepth = 0;            // 0: auto = min(round(8 + 1.3 log2 N), kMaxKdDepth)
    uint32_t maxLeafPrims = 0;   // 0: leaves are decided by SAH alone; >0 also forces a split attempt above this
    int threads = 0;             // subtree build threads; 0: hardware concurrency. The output does not depend on it
};
constexpr int kMaxKdDepth = 60;             // the traversal stack has 64 entries; this makes overflow impossible
constexpr uint32_t kKdExactThreshold = 256; // nodes up to this many references use the exact sweep
constexpr int kKdBins = 64;                 // bins per axis for larger nodes
constexpr int kKdHistogramBuckets = 17;     // 0..15 prims, then 16 and more

struct KdBuildStats {
    uint64_t nodes = 0, interiorNodes = 0, leaves = 0, emptyLeaves = 0, leafRefs = 0;
    int maxDepth = 0;                    // deepest leaf (root = depth 0)
    double avgLeafDepth = 0;             // over all leaves, empty ones included
    double sahCost = 0;                  // SAH cost of the finished tree, normalised by root area
    std::vector<uint64_t> leafHistogram; // index i = leaves with exactly i prims for i < 16; last bucket = 16 and more
    double buildSeconds = 0;
};

// A triangle and its clipTriangleBounds against the box of the node that holds it.
struct KdRef {
    AabbD b;
    uint32_t tri;
};

struct KdTree {
    AabbD box;                         // root box (closed)
    std::vector<KdNode> nodes;         // nodes[0] is the root
    std::vector<uint32_t> leafIndices; // leaf lists (global triangle indices)
    KdBuildStats stats;
};

// Builds over triangles `prims` (indices into scene.triangles, each at most once; the values
// are what the leaves store), inside `rootBox` (triangles are clipped to it: only the part
// inside counts). For the whole scene pass all indices and toDouble(scene.bounds()). An
// empty prims list or an empty rootBox gives a single empty leaf.
KdTree buildKdTree(const Scene& scene, const std::vector<uint32_t>& prims, const AabbD& rootBox,
                   const KdBuildParams& p);

// The same tree as buildKdTree(scene, prims, rootBox, p), for a caller that has already
// clipped every prim against rootBox: refs[i] = {clipTriangleBounds(prims[i], rootBox),
// prims[i]} (refs with an empty box are dropped here, as buildKdTree drops them).
KdTree buildKdTreeClipped(const Scene& scene, std::vector<KdRef> refs, const AabbD& rootBox, const KdBuildParams& p);

// Separate pass over the finished tree (buildSeconds is left 0; buildKdTree fills it in).
KdBuildStats computeKdStats(const KdTree& tree, const KdBuildParams& p);

// The depth limit a build with these parameters over n triangles uses.
int kdEffectiveMaxDepth(const KdBuildParams& p, size_t n);

// The SAH's probability measure of a box: surface area, or length when the area is 0.
inline double kdBoxMeasure(const AabbD& b)
{
    if (b.empty()) return 0;
    glm::dvec3 e = b.hi - b.lo;
    double sa = 2.0 * (e.x * e.y + e.y * e.z + e.z * e.x);
    return sa > 0 ? sa : e.x + e.y + e.z;
}

// Visits every node depth-first (below child first) with its closed box (the parent's box
// cut at double(split)) and depth (root = 0).
void forEachKdNode(const KdTree& tree, const std::function<void(uint32_t index, const AabbD& box, int depth)>& fn);

// The triangle indices of a leaf node (inline single prim or a slice of leafIndices).
std::vector<uint32_t> kdLeafPrims(const KdTree& tree, const KdNode& leaf);

} // namespace grug
