// kd build entry point: clips the prims to the root box, builds the top of the tree, builds
// the deferred subtrees on worker threads and splices them back.
//
// Threads: subtrees below the grain are built independently (each into its own node and
// leaf arrays) and spliced in preorder, relocating node indices and leaf-list offsets, so
// the result is bit-identical to a sequential build whatever the thread count.
#include "accel/KdBuilder.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <system_error>
#include <thread>

#include "accel/Clip.h"
#include "accel/KdBuildDetail.h"
#include "geometry/Error.h"

namespace grug {

using kddetail::Fragment;
using kddetail::Ref;
using kddetail::Shared;
using kddetail::Task;

namespace {

// Classification margin relative to the largest coordinate of the build: far above the
// clip tolerance (1e-12) and rounding (1e-16), far below anything geometric.
constexpr double kMarginRel = 1e-9;

// Builds of at least kParallelMinRefs references defer subtrees of at most 1/64 of them
// (but at least kParallelMinGrain) to parallel tasks: enough tasks to balance two to eight
// threads, each large enough to amortise its set-up.
constexpr size_t kParallelMinRefs = 16384;
constexpr size_t kParallelMinGrain = 4096;

double maxAbs(const glm::dvec3& p)
{
    return std::max(std::fabs(p.x), std::max(std::fabs(p.y), std::fabs(p.z)));
}

bool isFinite(const glm::dvec3& p)
{
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

// Every prim indexes a triangle, at most once. Small subsets of big scenes (many builds over
// a few prims each) must not pay for a scene-sized bitmap, so they sort a copy instead.
void checkPrims(const Scene& scene, const std::vector<uint32_t>& prims)
{
    const size_t nTris = scene.triangles.size();
    for (uint32_t t : prims) GRUG_CHECK(t < nTris, "kd build: prim " << t << " out of range (" << nTris << ")");
    if (prims.size() * 16 >= nTris) {
        std::vector<uint8_t> seen(nTris, 0);
        for (uint32_t t : prims) {
            GRUG_CHECK(!seen[t], "kd build: prim " << t << " listed twice");
            seen[t] = 1;
        }
    } else {
        std::vector<uint32_t> sorted = prims;
        std::sort(sorted.begin(), sorted.end());
        auto dup = std::adjacent_find(sorted.begin(), sorted.end());
        GRUG_CHECK(dup == sorted.end(), "kd build: prim " << *dup << " listed twice");
    }
}

// Runs the tasks on `threads` threads; each fills frags[i]. Rethrows the first failure.
void runTasks(const Shared& sh, std::vector<Task>& tasks, std::vector<Fragment>& frags, int threads)
{
    frags.resize(tasks.size());
    std::vector<size_t> order(tasks.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    // Largest first balances the threads; the order does not affect the output.
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t x, size_t y) { return tasks[x].refs.size() > tasks[y].refs.size(); });
    std::atomic<size_t> next{0};
    std::vector<std::exception_ptr> errors(tasks.size());
    auto worker = [&]() {
        for (;;) {
            size_t k = next.fetch_add(1);
            if (k >= order.size()) return;
            size_t i = order[k];
            try {
                buildSubtree(sh, frags[i], tasks[i].refs, tasks[i].box, tasks[i].depth);
            } catch (...) {
                errors[i] = std::current_exception();
            }
        }
    };
    int nThreads = std::max(1, std::min<int>(threads, int(tasks.size())));
    std::vector<std::thread> pool;
    for (int t = 1; t < nThreads; ++t) {
        try {
            pool.emplace_back(worker);
        } catch (const std::system_error&) {
            break; // no more threads available: the others (and this one) do the work
        }
    }
    worker();
    for (auto& th : pool) th.join();
    for (auto& e : errors)
        if (e) std::rethrow_exception(e);
}

// Replaces each task's placeholder in `top` by its fragment, in preorder, relocating node
// indices and leaf offsets: exactly the arrays a sequential build writes.
void splice(const Fragment& top, const std::vector<Task>& tasks, const std::vector<Fragment>& frags, KdTree& tree)
{
    const size_t nTop = top.nodes.size();
    std::vector<int64_t> taskAt(nTop, -1);
    size_t total = nTop;
    for (size_t t = 0; t < tasks.size(); ++t) {
        taskAt[tasks[t].node] = int64_t(t);
        total += frags[t].nodes.size() - 1;
    }
    GRUG_CHECK(total <= size_t(kMaxNodeIndex) + 1,
               "kd build: " << total << " nodes do not fit the node encoding (2^30)");
    std::vector<uint32_t> newIndex(nTop);
    size_t at = 0;
    for (size_t i = 0; i < nTop; ++i) {
        newIndex[i] = uint32_t(at);
        at += taskAt[i] >= 0 ? frags[size_t(taskAt[i])].nodes.size() : 1;
    }
    tree.nodes.clear();
    tree.nodes.reserve(total);
    tree.leafIndices.clear();
    auto leafOffset = [&](size_t off) {
        GRUG_CHECK(off <= std::numeric_limits<uint32_t>::max(), "kd build: leaf lists exceed 2^32 entries");
        return uint32_t(off);
    };
    for (size_t i = 0; i < nTop; ++i) {
        const KdNode& n = top.nodes[i];
        if (taskAt[i] >= 0) {
            const Fragment& f = frags[size_t(taskAt[i])];
            const uint32_t base = uint32_t(tree.nodes.size());
            const size_t leafBase = tree.leafIndices.size();
            for (const KdNode& fn : f.nodes) {
                if (!fn.isLeaf())
                    tree.nodes.push_back(KdNode::interior(fn.axis(), fn.split(), fn.aboveChild() + base));
                else if (fn.primCount() >= 2)
                    tree.nodes.push_back(KdNode::leaf(fn.primCount(), leafOffset(fn.primOrOffset() + leafBase)));
                else
                    tree.nodes.push_back(fn);
            }
            tree.leafIndices.insert(tree.leafIndices.end(), f.leafIndices.begin(), f.leafIndices.end());
        } else if (!n.isLeaf()) {
            tree.nodes.push_back(KdNode::interior(n.axis(), n.split(), newIndex[n.aboveChild()]));
        } else if (n.primCount() >= 2) {
            const size_t off = tree.leafIndices.size();
            const auto first = top.leafIndices.begin() + std::ptrdiff_t(n.primOrOffset());
            tree.leafIndices.insert(tree.leafIndices.end(), first, first + std::ptrdiff_t(n.primCount()));
            tree.nodes.push_back(KdNode::leaf(n.primCount(), leafOffset(off)));
        } else {
            tree.nodes.push_back(n);
        }
    }
    leafOffset(tree.leafIndices.size());
}

} // namespace

int kdEffectiveMaxDepth(const KdBuildParams& p, size_t n)
{
    if (p.maxDepth > 0) return std::min(p.maxDepth, kMaxKdDepth);
    double d = 8.0 + 1.3 * std::log2(double(std::max<size_t>(n, 1)));
    return std::min(int(std::lround(d)), kMaxKdDepth);
}

namespace {

// The build proper, from the root's references (already clipped to rootBox, empty ones
// dropped). nPrims (the prims list's length) sets the depth limit, scale the margin.
KdTree buildFromRefs(const Scene& scene, std::vector<Ref> refs, size_t nPrims, double scale, const AabbD& rootBox,
                     const KdBuildParams& p, std::chrono::steady_clock::time_point t0)
{
    KdTree tree;
    tree.box = rootBox;
    Shared sh{scene, p};
    sh.maxDepth = kdEffectiveMaxDepth(p, nPrims);
    sh.margin = kMarginRel * scale;

    const size_t deferAt = refs.size() >= kParallelMinRefs ? std::max(refs.size() / 64, kParallelMinGrain) : 0;
    Fragment top;
    std::vector<Task> tasks;
    buildSubtree(sh, top, refs, rootBox.empty() ? AabbD{} : rootBox, 0, deferAt, &tasks);
    if (tasks.empty()) {
        GRUG_CHECK(top.leafIndices.size() <= std::numeric_limits<uint32_t>::max(),
                   "kd build: leaf lists exceed 2^32 entries");
        tree.nodes = std::move(top.nodes);
        tree.leafIndices = std::move(top.leafIndices);
    } else {
        int threads = p.threads > 0 ? p.threads : int(std::thread::hardware_concurrency());
        std::vector<Fragment> frags;
        runTasks(sh, tasks, frags, threads);
        splice(top, tasks, frags, tree);
    }
    tree.nodes.shrink_to_fit();
    tree.leafIndices.shrink_to_fit();
    auto t1 = std::chrono::steady_clock::now();
    tree.stats = computeKdStats(tree, p);
    tree.stats.buildSeconds = std::chrono::duration<double>(t1 - t0).count();
    return tree;
}

} // namespace

KdTree buildKdTree(const Scene& scene, const std::vector<uint32_t>& prims, const AabbD& rootBox, const KdBuildParams& p)
{
    auto t0 = std::chrono::steady_clock::now();
    checkPrims(scene, prims);
    GRUG_CHECK(rootBox.empty() || (isFinite(rootBox.lo) && isFinite(rootBox.hi)), "kd build: non-finite root box");
    double scale = rootBox.empty() ? 0.0 : std::max(maxAbs(rootBox.lo), maxAbs(rootBox.hi));
    std::vector<Ref> refs;
    refs.reserve(rootBox.empty() ? 0 : prims.size() * 2 + 16);
    for (uint32_t t : prims) {
        if (rootBox.empty()) break;
        glm::dvec3 v[3];
        for (int k = 0; k < 3; ++k) v[k] = glm::dvec3(scene.positions[scene.triangles[t][k]]);
        GRUG_CHECK(isFinite(v[0]) && isFinite(v[1]) && isFinite(v[2]),
                   "kd build: triangle " << t << " has a non-finite vertex");
        scale = std::max(scale, std::max(maxAbs(v[0]), std::max(maxAbs(v[1]), maxAbs(v[2]))));
        AabbD b = clipTriangleBounds(v[0], v[1], v[2], rootBox);
        if (!b.empty()) refs.push_back({b, t});
    }
    return buildFromRefs(scene, std::move(refs), prims.size(), scale, rootBox, p, t0);
}

KdTree buildKdTreeClipped(const Scene& scene, std::vector<KdRef> refs, const AabbD& rootBox, const KdBuildParams& p)
{
    auto t0 = std::chrono::steady_clock::now();
    const size_t nPrims = refs.size();
    for (const KdRef& r : refs)
        GRUG_CHECK(r.tri < scene.triangles.size(), "kd build: prim " << r.tri << " out of range");
    GRUG_CHECK(rootBox.empty() || (isFinite(rootBox.lo) && isFinite(rootBox.hi)), "kd build: non-finite root box");
    double scale = rootBox.empty() ? 0.0 : std::max(maxAbs(rootBox.lo), maxAbs(rootBox.hi));
    size_t kept = 0;
    for (const KdRef& r : refs) {
        if (rootBox.empty()) break;
        glm::dvec3 v[3];
        for (int k = 0; k < 3; ++k) v[k] = glm::dvec3(scene.positions[scene.triangles[r.tri][k]]);
        GRUG_CHECK(isFinite(v[0]) && isFinite(v[1]) && isFinite(v[2]),
                   "kd build: triangle " << r.tri << " has a non-finite vertex");
        scale = std::max(scale, std::max(maxAbs(v[0]), std::max(maxAbs(v[1]), maxAbs(v[2]))));
        if (!r.b.empty()) refs[kept++] = r;
    }
    refs.resize(rootBox.empty() ? 0 : kept);
    // The partitions push up to one reference per straddling triangle: room as buildKdTree gives.
    refs.reserve(nPrims * 2 + 16);
    return buildFromRefs(scene, std::move(refs), nPrims, scale, rootBox, p, t0);
}

} // namespace grug
