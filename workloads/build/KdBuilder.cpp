// SAH kd-tree construction with perfect splits. See KdBuilder.h for the cost model, the
// split search and the classification rules; this file is the mechanics.
//
// Memory: all references of a build live in one arena used as a stack. A node owns the
// top segment [begin, size()); partitioning leaves the above child's references at
// [begin, w) and the below child's on top at [w, size()), so the below child (emitted
// next, as the layout requires) is built first and then pops itself off. No per-node
// allocation.
//
// Threads: the top of the tree is built first; subtrees below kParallelGrain references are
// deferred as tasks, built independently (each into its own node and leaf arrays) and then
// spliced in preorder. Node indices and leaf-list offsets are relocated so the result is
// bit-identical to a sequential build, whatever the thread count.
#include "build/KdBuilder.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <thread>

#include "build/Clip.h"
#include "geometry/Error.h"

namespace grug {

namespace {

// Classification margin relative to the largest coordinate of the build: far above the
// clip tolerance (1e-12) and rounding (1e-16), far below anything geometric.
constexpr double kMarginRel = 1e-9;

// Nodes up to this size count candidates by brute force (O(n^2), branch-free) instead of
// sorting: sorting tiny random arrays is dominated by mispredicted branches.
constexpr size_t kTinyNode = 32;

// Builds of at least kParallelMinRefs references defer subtrees of at most 1/64 of them
// (but at least kParallelMinGrain) to parallel tasks: enough tasks to balance two to eight
// threads, each large enough to amortise its set-up.
constexpr size_t kParallelMinRefs = 16384;
constexpr size_t kParallelMinGrain = 4096;

struct Ref {
    AabbD b; // clipTriangleBounds(triangle, box of the node that holds the ref)
    uint32_t tri;
};

struct Split {
    int axis = -1;
    double pos = 0; // a float value
    double cost = std::numeric_limits<double>::infinity();
};

// Total order on candidates (cost, axis, position): the choice does not depend on the order
// candidates are visited in, nor on the order of the prims list.
bool better(double cost, int a, double s, const Split& cur)
{
    if (cost != cur.cost) return cost < cur.cost;
    if (a != cur.axis) return a < cur.axis;
    return s < cur.pos;
}

// Neighbouring floats by bit stepping (IEEE order is the integer order of the magnitude).
float nextFloatDown(float f)
{
    if (f == 0.0f) return -std::numeric_limits<float>::denorm_min();
    uint32_t u;
    std::memcpy(&u, &f, 4);
    u = f > 0.0f ? u - 1 : u + 1;
    std::memcpy(&f, &u, 4);
    return f;
}

float nextFloatUp(float f)
{
    if (f == 0.0f) return std::numeric_limits<float>::denorm_min();
    uint32_t u;
    std::memcpy(&u, &f, 4);
    u = f > 0.0f ? u + 1 : u - 1;
    std::memcpy(&f, &u, 4);
    return f;
}

// Largest float <= x (as double). Beyond the float range this gives +-inf, which no node
// interval contains, so such a candidate is dropped.
double floatAtOrBelow(double x)
{
    float f = float(x);
    if (double(f) > x) f = nextFloatDown(f);
    return double(f);
}

// Smallest float >= x (as double).
double floatAtOrAbove(double x)
{
    float f = float(x);
    if (double(f) < x) f = nextFloatUp(f);
    return double(f);
}

double maxAbs(const glm::dvec3& p)
{
    return std::max(std::fabs(p.x), std::max(std::fabs(p.y), std::fabs(p.z)));
}

// What every (sub)build of one tree shares. Read-only while tasks run.
struct Shared {
    const Scene& scene;
    const KdBuildParams& p;
    int maxDepth = 0;
    double margin = 0;
};

struct Fragment {
    std::vector<KdNode> nodes;
    std::vector<uint32_t> leafIndices;
};

// A subtree deferred to a parallel task; `node` is its placeholder in the top fragment.
struct Task {
    uint32_t node = 0;
    AabbD box;
    int depth = 0;
    std::vector<Ref> refs;
};

class Builder {
public:
    // deferAt > 0: subtrees with at most that many references are deferred into `tasks`.
    Builder(const Shared& sh, Fragment& out, size_t deferAt = 0, std::vector<Task>* tasks = nullptr)
        : m_sh(sh), m_p(sh.p), m_out(out), m_deferAt(deferAt), m_tasks(tasks)
    {
    }

    std::vector<Ref>& arena() { return m_arena; }

    // Builds the subtree of the references [begin, size()) and pops them.
    void build(const AabbD& box, int depth, size_t begin)
    {
        const size_t n = m_arena.size() - begin;
        if (m_deferAt > 0 && n <= m_deferAt && n > 0 && depth < m_sh.maxDepth) {
            Task t;
            t.node = newNode();
            t.box = box;
            t.depth = depth;
            t.refs.assign(m_arena.begin() + std::ptrdiff_t(begin), m_arena.end());
            m_arena.resize(begin);
            m_tasks->push_back(std::move(t));
            return;
        }
        if (n == 0 || depth >= m_sh.maxDepth) {
            emitLeaf(begin);
            return;
        }
        Split split = findSplit(box, begin);
        if (split.axis < 0) {
            emitLeaf(begin);
            return;
        }
        const int a = split.axis;
        const double s = split.pos;
        AabbD below = box, above = box;
        below.hi[a] = s;
        above.lo[a] = s;

        size_t w = partition(begin, a, s, below, above);

        uint32_t idx = newNode();
        build(below, depth + 1, w);
        uint32_t aboveIdx = uint32_t(m_out.nodes.size());
        m_out.nodes[idx] = KdNode::interior(a, float(s), aboveIdx);
        build(above, depth + 1, begin);
    }

private:
    void vertices(uint32_t t, glm::dvec3 v[3]) const
    {
        const glm::uvec3& tri = m_sh.scene.triangles[t];
        for (int k = 0; k < 3; ++k) v[k] = glm::dvec3(m_sh.scene.positions[tri[k]]);
    }

    uint32_t newNode()
    {
        GRUG_CHECK(m_out.nodes.size() <= kMaxNodeIndex,
                   "kd build: more than 2^30 nodes do not fit the node encoding");
        m_out.nodes.emplace_back();
        return uint32_t(m_out.nodes.size() - 1);
    }

    // Turns the references [begin, size()) into a leaf and pops them.
    void emitLeaf(size_t begin)
    {
        uint32_t idx = newNode();
        size_t n = m_arena.size() - begin;
        GRUG_CHECK(n <= kMaxNodeIndex, "kd build: leaf with " << n << " prims does not fit");
        if (n == 0) {
            m_out.nodes[idx] = KdNode::leaf(0, 0);
        } else if (n == 1) {
            m_out.nodes[idx] = KdNode::leaf(1, m_arena[begin].tri);
        } else {
            size_t off = m_out.leafIndices.size();
            GRUG_CHECK(off + n <= std::numeric_limits<uint32_t>::max(),
                       "kd build: leaf lists exceed 2^32 entries");
            for (size_t i = begin; i < m_arena.size(); ++i) m_out.leafIndices.push_back(m_arena[i].tri);
            std::sort(m_out.leafIndices.begin() + std::ptrdiff_t(off), m_out.leafIndices.end());
            // Fragment-relative offset; the splice relocates and re-checks it.
            m_out.nodes[idx] = KdNode::leaf(uint32_t(n), uint32_t(off));
        }
        m_arena.resize(begin);
    }

    // Splits [begin, end) into above refs at [begin, w) and below refs at [w, size()).
    size_t partition(size_t begin, int a, double s, const AabbD& below, const AabbD& above)
    {
        const size_t end = m_arena.size();
        const double m = m_sh.margin;
        size_t w = begin;
        for (size_t i = begin; i < end; ++i) {
            Ref r = m_arena[i]; // by value: push_back may reallocate
            if (r.b.hi[a] < s - m) {
                m_arena.push_back(r);
            } else if (r.b.lo[a] > s + m) {
                m_arena[w++] = r; // w <= i: never overwrites an unread ref
            } else {
                glm::dvec3 v[3];
                vertices(r.tri, v);
                AabbD cb = clipTriangleBounds(v[0], v[1], v[2], below);
                AabbD ca = clipTriangleBounds(v[0], v[1], v[2], above);
                if (!cb.empty()) m_arena.push_back({cb, r.tri});
                if (!ca.empty()) m_arena[w++] = {ca, r.tri};
            }
        }
        size_t nBelow = m_arena.size() - end;
        std::copy(m_arena.begin() + std::ptrdiff_t(end), m_arena.end(),
                  m_arena.begin() + std::ptrdiff_t(w)); // dest <= source: forward copy is safe
        m_arena.resize(w + nBelow);
        return w;
    }

    // --- split search -------------------------------------------------------------

    struct Search {
        size_t n = 0;
        Split best;     // cheapest candidate
        Split progress; // cheapest candidate with fewer than n refs on each side
    };

    // Per-axis constants: a child's measure is cap + side * (its length along the axis).
    struct Axis {
        int a;
        double lo, hi;
        double cap, side, invMeasure;
    };

    static Axis axisOf(const AabbD& box, int a)
    {
        glm::dvec3 e = box.hi - box.lo;
        double eb = e[(a + 1) % 3], ec = e[(a + 2) % 3];
        Axis ax{a, box.lo[a], box.hi[a], 0, 1, 1.0 / kdBoxMeasure(box)};
        // Same measure as kdBoxMeasure: area while the box has any, else length (eb = ec = 0).
        if (2.0 * (e.x * e.y + e.y * e.z + e.z * e.x) > 0) {
            ax.cap = 2.0 * eb * ec;
            ax.side = 2.0 * (eb + ec);
        }
        return ax;
    }

    double cost(const Axis& ax, double s, size_t nL, size_t nR) const
    {
        double aL = ax.cap + ax.side * (s - ax.lo);
        double aR = ax.cap + ax.side * (ax.hi - s);
        double c = m_p.traversalCost +
                   m_p.intersectCost * ax.invMeasure * (aL * double(nL) + aR * double(nR));
        return (nL == 0 || nR == 0) ? c * (1.0 - m_p.emptyBonus) : c;
    }

    void consider(Search& S, int a, double s, double c, size_t nL, size_t nR) const
    {
        if (better(c, a, s, S.best)) S.best = {a, s, c};
        if (nL < S.n && nR < S.n && better(c, a, s, S.progress)) S.progress = {a, s, c};
    }

    void evaluate(Search& S, const Axis& ax, double s, size_t nL, size_t nR) const
    {
        if (!(ax.lo < s && s < ax.hi)) return;
        consider(S, ax.a, s, cost(ax, s, nL, nR), nL, nR);
    }

    Split findSplit(const AabbD& box, size_t begin)
    {
        Search S;
        S.n = m_arena.size() - begin;
        if (!(kdBoxMeasure(box) > 0)) return {}; // a point: nothing to split

        if (S.n > kKdExactThreshold)
            binned(S, box, begin);
        else if (S.n <= kTinyNode)
            exactTiny(S, box, begin);
        else
            exactSorted(S, box, begin);

        const double leafCost = m_p.intersectCost * double(S.n);
        if (S.best.cost < leafCost) return S.best;
        if (m_p.maxLeafPrims > 0 && S.n > m_p.maxLeafPrims) return S.progress;
        return {};
    }

    // Exact SAH for tiny nodes: every event candidate, counts by brute force.
    void exactTiny(Search& S, const AabbD& box, size_t begin)
    {
        const size_t n = S.n;
        const size_t np = (n + 3) & ~size_t(3); // padded with values that never count
        const double gap = 2.0 * m_sh.margin;
        const double inf = std::numeric_limits<double>::infinity();
        double lo[kTinyNode], hi[kTinyNode], cand[2 * kTinyNode];
        for (int a = 0; a < 3; ++a) {
            if (!(box.hi[a] > box.lo[a])) continue;
            const Axis ax = axisOf(box, a);
            for (size_t i = 0; i < n; ++i) {
                lo[i] = m_arena[begin + i].b.lo[a];
                hi[i] = m_arena[begin + i].b.hi[a];
            }
            for (size_t i = n; i < np; ++i) {
                lo[i] = inf;
                hi[i] = -inf;
            }
            size_t m = 0;
            for (size_t i = 0; i < n; ++i) {
                double s0 = floatAtOrBelow(lo[i] - gap);
                cand[m] = s0;
                m += (ax.lo < s0) & (s0 < ax.hi);
                double s1 = floatAtOrAbove(hi[i] + gap);
                cand[m] = s1;
                m += (ax.lo < s1) & (s1 < ax.hi);
            }
            for (size_t k = 0; k < m; ++k) {
                const double s = cand[k];
                uint32_t nL = 0, nR = 0;
                for (size_t j = 0; j < np; j += 4) {
                    nL += uint32_t(lo[j] <= s) + uint32_t(lo[j + 1] <= s) + uint32_t(lo[j + 2] <= s) +
                          uint32_t(lo[j + 3] <= s);
                    nR += uint32_t(hi[j] >= s) + uint32_t(hi[j + 1] >= s) + uint32_t(hi[j + 2] >= s) +
                          uint32_t(hi[j + 3] >= s);
                }
                consider(S, a, s, cost(ax, s, nL, nR), nL, nR);
            }
        }
    }

    // Exact SAH sweep: per axis the lo and hi values are sorted; N_L(s) = #(lo <= s) and
    // N_R(s) = #(hi >= s) are tracked by two pointers over non-decreasing candidates.
    void exactSorted(Search& S, const AabbD& box, size_t begin)
    {
        const size_t n = S.n;
        const double gap = 2.0 * m_sh.margin;
        for (int k = 0; k < 6; ++k) m_ev[k].resize(n);
        for (size_t i = 0; i < n; ++i) {
            const AabbD& b = m_arena[begin + i].b;
            for (int a = 0; a < 3; ++a) {
                m_ev[2 * a][i] = b.lo[a];
                m_ev[2 * a + 1][i] = b.hi[a];
            }
        }
        for (int a = 0; a < 3; ++a) {
            if (!(box.hi[a] > box.lo[a])) continue;
            const Axis ax = axisOf(box, a);
            std::vector<double>& los = m_ev[2 * a];
            std::vector<double>& his = m_ev[2 * a + 1];
            std::sort(los.begin(), los.end());
            std::sort(his.begin(), his.end());
            for (int pass = 0; pass < 2; ++pass) {
                const std::vector<double>& src = pass == 0 ? los : his;
                size_t iL = 0, iH = 0;
                double prev = std::numeric_limits<double>::quiet_NaN();
                for (size_t i = 0; i < n; ++i) {
                    double s = pass == 0 ? floatAtOrBelow(src[i] - gap) : floatAtOrAbove(src[i] + gap);
                    if (s == prev) continue;
                    prev = s;
                    while (iL < n && los[iL] <= s) ++iL;
                    while (iH < n && his[iH] < s) ++iH;
                    evaluate(S, ax, s, iL, n - iH);
                }
            }
        }
    }

    // Binned SAH, all three axes in one pass over the references. Per axis the bins span
    // [L, H], the references' union; edge 0 lies just below L and edge kKdBins just above H
    // (empty-space cuts), inner edges are float-rounded uniform positions. Counts are exact
    // with respect to the rounded edges.
    void binned(Search& S, const AabbD& box, size_t begin)
    {
        constexpr int B = kKdBins;
        struct Bins {
            double L, invW;
            double e[B + 1];
            uint32_t startAt[B + 1]; // refs whose smallest k with lo <= e[k] is this k
            uint32_t endAt[B + 1];   // refs whose largest k with e[k] <= hi is this k
        };
        const size_t end = m_arena.size();
        const double gap = 2.0 * m_sh.margin;
        AabbD u;
        for (size_t i = begin; i < end; ++i) u.extend(m_arena[i].b);

        Bins bins[3];
        int act[3];
        int nAct = 0;
        for (int a = 0; a < 3; ++a) {
            if (!(box.hi[a] > box.lo[a])) continue;
            const double L = u.lo[a], H = u.hi[a];
            if (!(H > L)) { // everything flat at one value: only the empty-space cuts
                const Axis ax = axisOf(box, a);
                evaluate(S, ax, floatAtOrBelow(L - gap), 0, S.n);
                evaluate(S, ax, floatAtOrAbove(H + gap), S.n, 0);
                continue;
            }
            Bins& bn = bins[a];
            const double w = (H - L) / B;
            bn.L = L;
            bn.invW = 1.0 / w;
            bn.e[0] = floatAtOrBelow(L - gap);
            bn.e[B] = floatAtOrAbove(H + gap);
            for (int k = 1; k < B; ++k) bn.e[k] = double(float(L + k * w));
            // e is non-decreasing: rounding is monotone and e[0] < L, H < e[B].
            std::fill(std::begin(bn.startAt), std::end(bn.startAt), 0u);
            std::fill(std::begin(bn.endAt), std::end(bn.endAt), 0u);
            act[nAct++] = a;
        }
        for (size_t i = begin; i < end; ++i) {
            const AabbD& rb = m_arena[i].b;
            for (int j = 0; j < nAct; ++j) {
                const int a = act[j];
                Bins& bn = bins[a];
                const double lo = rb.lo[a], hi = rb.hi[a];
                // Both scaled values are >= 0 (lo, hi >= L): truncation is floor.
                const double xl = (lo - bn.L) * bn.invW, xh = (hi - bn.L) * bn.invW;
                int tl = int(std::min(xl, double(B)));
                int kl = std::clamp(tl + int(double(tl) < xl), 1, B);
                while (kl > 1 && bn.e[kl - 1] >= lo) --kl;
                while (kl < B && bn.e[kl] < lo) ++kl;
                int kh = std::clamp(int(std::min(xh, double(B))), 0, B - 1);
                while (kh < B - 1 && bn.e[kh + 1] <= hi) ++kh;
                while (kh > 0 && bn.e[kh] > hi) --kh;
                ++bn.startAt[kl];
                ++bn.endAt[kh];
            }
        }
        for (int j = 0; j < nAct; ++j) {
            const int a = act[j];
            const Bins& bn = bins[a];
            const Axis ax = axisOf(box, a);
            size_t nR[B + 1];
            size_t acc = 0;
            for (int k = B; k >= 0; --k) {
                acc += bn.endAt[k];
                nR[k] = acc;
            }
            size_t nL = 0;
            for (int k = 0; k <= B; ++k) {
                nL += bn.startAt[k];
                if (k > 0 && bn.e[k] == bn.e[k - 1]) continue; // same plane as the previous edge
                evaluate(S, ax, bn.e[k], nL, nR[k]);
            }
        }
    }

    const Shared& m_sh;
    const KdBuildParams& m_p;
    Fragment& m_out;
    size_t m_deferAt;
    std::vector<Task>* m_tasks;
    std::vector<Ref> m_arena;
    std::vector<double> m_ev[6]; // exactSorted scratch: lo and hi values per axis
};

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
                Builder b(sh, frags[i]);
                b.arena().swap(tasks[i].refs);
                b.build(tasks[i].box, tasks[i].depth, 0);
            } catch (...) {
                errors[i] = std::current_exception();
            }
        }
    };
    int nThreads = std::max(1, std::min<int>(threads, int(tasks.size())));
    std::vector<std::thread> pool;
    for (int t = 1; t < nThreads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& th : pool) th.join();
    for (auto& e : errors)
        if (e) std::rethrow_exception(e);
}

// Replaces each task's placeholder in `top` by its fragment, in preorder, relocating node
// indices and leaf offsets: exactly the arrays a sequential build writes.
void splice(const Fragment& top, const std::vector<Task>& tasks, const std::vector<Fragment>& frags,
            KdTree& tree)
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
            tree.leafIndices.insert(tree.leafIndices.end(), top.leafIndices.begin() + std::ptrdiff_t(n.primOrOffset()),
                                    top.leafIndices.begin() + std::ptrdiff_t(n.primOrOffset() + n.primCount()));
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

KdTree buildKdTree(const Scene& scene, const std::vector<uint32_t>& prims, const AabbD& rootBox,
                   const KdBuildParams& p)
{
    auto t0 = std::chrono::steady_clock::now();
    KdTree tree;
    tree.box = rootBox;

    Shared sh{scene, p};
    sh.maxDepth = kdEffectiveMaxDepth(p, prims.size());
    std::vector<uint8_t> seen(scene.triangles.size(), 0);
    double scale = rootBox.empty() ? 0.0 : std::max(maxAbs(rootBox.lo), maxAbs(rootBox.hi));
    std::vector<Ref> refs;
    refs.reserve(rootBox.empty() ? 0 : prims.size() * 2 + 16);
    for (uint32_t t : prims) {
        GRUG_CHECK(t < scene.triangles.size(),
                   "kd build: prim " << t << " out of range (" << scene.triangles.size() << ")");
        GRUG_CHECK(!seen[t], "kd build: prim " << t << " listed twice");
        seen[t] = 1;
        if (rootBox.empty()) continue;
        glm::dvec3 v[3];
        for (int k = 0; k < 3; ++k) v[k] = glm::dvec3(scene.positions[scene.triangles[t][k]]);
        scale = std::max(scale, std::max(maxAbs(v[0]), std::max(maxAbs(v[1]), maxAbs(v[2]))));
        AabbD b = clipTriangleBounds(v[0], v[1], v[2], rootBox);
        if (!b.empty()) refs.push_back({b, t});
    }
    GRUG_CHECK(std::isfinite(scale), "kd build: non-finite root box or vertex");
    sh.margin = kMarginRel * scale;

    const size_t deferAt =
        refs.size() >= kParallelMinRefs ? std::max(refs.size() / 64, kParallelMinGrain) : 0;
    Fragment top;
    std::vector<Task> tasks;
    {
        Builder b(sh, top, deferAt, &tasks);
        b.arena().swap(refs);
        b.build(rootBox.empty() ? AabbD{} : rootBox, 0, 0);
    }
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

} // namespace grug
