// SAH kd-tree construction with perfect splits. See KdBuilder.h for the cost model, the
// split search and the classification rules; this file is the mechanics.
//
// Memory: all references live in one arena used as a stack. A node owns the top segment
// [begin, size()); partitioning leaves the above child's references at [begin, w) and the
// below child's on top at [w, size()), so the below child (emitted next, as the layout
// requires) is built first and then pops itself off. No per-node allocation.
#include "build/KdBuilder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdlib>
#include <limits>

#include "build/Clip.h"
#include "geometry/Error.h"

namespace grug {

namespace {

// Classification margin relative to the largest coordinate of the build: far above the
// clip tolerance (1e-12) and rounding (1e-16), far below anything geometric.
constexpr double kMarginRel = 1e-9;

// Nodes up to this size count candidates by brute force instead of sorting.
constexpr size_t kTinyNode = 64;
static size_t gTiny = std::getenv("KD_TINY") ? size_t(std::atoi(std::getenv("KD_TINY"))) : 16;
static size_t gExact = std::getenv("KD_EXACT") ? size_t(std::atoi(std::getenv("KD_EXACT"))) : 256;

struct Ref {
    AabbD b; // clipTriangleBounds(triangle, box of the node that holds the ref)
    uint32_t tri;
};

struct Split {
    int axis = -1;
    double pos = 0; // a float value
    double cost = std::numeric_limits<double>::infinity();
};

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

// Largest float <= x (as double). x is finite and within float range in practice; an
// overflow gives +-inf, which no node interval contains, so the candidate is dropped.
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

class Builder {
public:
    Builder(const Scene& scene, const KdBuildParams& p, KdTree& tree)
        : m_scene(scene), m_p(p), m_tree(tree)
    {
    }

    void run(const std::vector<uint32_t>& prims, const AabbD& rootBox)
    {
        m_tree.box = rootBox;
        m_maxDepth = kdEffectiveMaxDepth(m_p, prims.size());

        std::vector<uint8_t> seen(m_scene.triangles.size(), 0);
        double scale = rootBox.empty() ? 0.0 : std::max(maxAbs(rootBox.lo), maxAbs(rootBox.hi));
        m_arena.reserve(prims.size() * 2 + 16);
        for (uint32_t t : prims) {
            GRUG_CHECK(t < m_scene.triangles.size(),
                       "kd build: prim " << t << " out of range (" << m_scene.triangles.size() << ")");
            GRUG_CHECK(!seen[t], "kd build: prim " << t << " listed twice");
            seen[t] = 1;
            if (rootBox.empty()) continue;
            glm::dvec3 v[3];
            vertices(t, v);
            scale = std::max(scale, std::max(maxAbs(v[0]), std::max(maxAbs(v[1]), maxAbs(v[2]))));
            AabbD b = clipTriangleBounds(v[0], v[1], v[2], rootBox);
            if (!b.empty()) m_arena.push_back({b, t});
        }
        GRUG_CHECK(std::isfinite(scale), "kd build: non-finite root box or vertex");
        m_margin = kMarginRel * scale;
        if (rootBox.empty()) {
            emitLeaf(0);
            return;
        }
        build(rootBox, 0, 0);
    }

private:
    void vertices(uint32_t t, glm::dvec3 v[3]) const
    {
        const glm::uvec3& tri = m_scene.triangles[t];
        for (int k = 0; k < 3; ++k) v[k] = glm::dvec3(m_scene.positions[tri[k]]);
    }

    uint32_t newNode()
    {
        GRUG_CHECK(m_tree.nodes.size() <= kMaxNodeIndex,
                   "kd build: more than 2^30 nodes do not fit the node encoding");
        m_tree.nodes.emplace_back();
        return uint32_t(m_tree.nodes.size() - 1);
    }

    // Turns the references [begin, size()) into a leaf and pops them.
    __attribute__((noinline)) void emitLeaf(size_t begin)
    {
        uint32_t idx = newNode();
        size_t n = m_arena.size() - begin;
        GRUG_CHECK(n <= kMaxNodeIndex, "kd build: leaf with " << n << " prims does not fit");
        if (n == 0) {
            m_tree.nodes[idx] = KdNode::leaf(0, 0);
        } else if (n == 1) {
            m_tree.nodes[idx] = KdNode::leaf(1, m_arena[begin].tri);
        } else {
            size_t off = m_tree.leafIndices.size();
            GRUG_CHECK(off + n <= std::numeric_limits<uint32_t>::max(),
                       "kd build: leaf lists exceed 2^32 entries");
            for (size_t i = begin; i < m_arena.size(); ++i) m_tree.leafIndices.push_back(m_arena[i].tri);
            std::sort(m_tree.leafIndices.begin() + std::ptrdiff_t(off), m_tree.leafIndices.end());
            m_tree.nodes[idx] = KdNode::leaf(uint32_t(n), uint32_t(off));
        }
        m_arena.resize(begin);
    }

    void build(const AabbD& box, int depth, size_t begin)
    {
        const size_t n = m_arena.size() - begin;
        if (n == 0 || depth >= m_maxDepth) {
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
        uint32_t aboveIdx = uint32_t(m_tree.nodes.size());
        m_tree.nodes[idx] = KdNode::interior(a, float(s), aboveIdx);
        build(above, depth + 1, begin);
    }

    // Splits [begin, end) into above refs at [begin, w) and below refs at [w, size()).
    __attribute__((noinline)) size_t partition(size_t begin, int a, double s, const AabbD& below, const AabbD& above)
    {
        const size_t end = m_arena.size();
        size_t w = begin;
        for (size_t i = begin; i < end; ++i) {
            Ref r = m_arena[i]; // by value: push_back may reallocate
            if (r.b.hi[a] < s - m_margin) {
                m_arena.push_back(r);
            } else if (r.b.lo[a] > s + m_margin) {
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
        size_t n;
        Split best;     // cheapest candidate
        Split progress; // cheapest candidate with fewer than n refs on each side
    };

    // Per-axis constants: a child's measure is cap + side * (its length along the axis).
    struct Axis {
        int a;
        double lo, hi;
        double cap, side, invMeasure;
    };

    Axis axisOf(const AabbD& box, int a) const
    {
        glm::dvec3 e = box.hi - box.lo;
        double eb = e[(a + 1) % 3], ec = e[(a + 2) % 3];
        double sa = kdBoxMeasure(box);
        Axis ax{a, box.lo[a], box.hi[a], 0, 1, 1.0 / sa};
        // Same measure as kdBoxMeasure: area while the box has any, else length (then eb = ec = 0).
        if (2.0 * (e.x * e.y + e.y * e.z + e.z * e.x) > 0) {
            ax.cap = 2.0 * eb * ec;
            ax.side = 2.0 * (eb + ec);
        }
        return ax;
    }

    void evaluate(Search& S, const Axis& ax, double s, size_t nL, size_t nR) const
    {
        if (!(ax.lo < s && s < ax.hi)) return;
        double pL = (ax.cap + ax.side * (s - ax.lo)) * ax.invMeasure;
        double pR = (ax.cap + ax.side * (ax.hi - s)) * ax.invMeasure;
        double cost = m_p.traversalCost + m_p.intersectCost * (pL * double(nL) + pR * double(nR));
        if (nL == 0 || nR == 0) cost *= 1.0 - m_p.emptyBonus;
        if (better(cost, ax.a, s, S.best)) S.best = {ax.a, s, cost};
        if (nL < S.n && nR < S.n && better(cost, ax.a, s, S.progress)) S.progress = {ax.a, s, cost};
    }

    // Total order on candidates (cost, axis, position), so the choice does not depend on the
    // order candidates are visited in (nor on the order of the prims list).
    static bool better(double cost, int a, double s, const Split& cur)
    {
        if (cost != cur.cost) return cost < cur.cost;
        if (a != cur.axis) return a < cur.axis;
        return s < cur.pos;
    }

    Split findSplit(const AabbD& box, size_t begin)
    {
        const size_t end = m_arena.size();
        Search S;
        S.n = end - begin;
        if (!(kdBoxMeasure(box) > 0)) return {}; // a point: nothing to split

        if (S.n > gExact) {
            AabbD u;
            for (size_t i = begin; i < end; ++i) u.extend(m_arena[i].b);
            for (int a = 0; a < 3; ++a)
                if (box.hi[a] > box.lo[a]) binnedAxis(S, axisOf(box, a), begin, u.lo[a], u.hi[a]);
        } else if (S.n <= gTiny) {
            exactTiny(S, box, begin);
        } else {
            for (int k = 0; k < 6; ++k) m_ev[k].resize(S.n);
            for (size_t i = 0; i < S.n; ++i) {
                const AabbD& b = m_arena[begin + i].b;
                for (int a = 0; a < 3; ++a) {
                    m_ev[2 * a][i] = b.lo[a];
                    m_ev[2 * a + 1][i] = b.hi[a];
                }
            }
            for (int a = 0; a < 3; ++a)
                if (box.hi[a] > box.lo[a]) exactAxis(S, axisOf(box, a));
        }

        const double leafCost = m_p.intersectCost * double(S.n);
        if (S.best.cost < leafCost) return S.best;
        if (m_p.maxLeafPrims > 0 && S.n > m_p.maxLeafPrims) return S.progress;
        return {};
    }

    // Exact counts for tiny nodes without sorting: the O(n^2) branch-free counting beats
    // sorting small random arrays, which is dominated by mispredicted branches.
    __attribute__((noinline)) void exactTiny(Search& S, const AabbD& box, size_t begin)
    {
        const size_t n = S.n;
        const size_t np = (n + 3) & ~size_t(3); // padded with values that never count
        const double gap = 2.0 * m_margin;
        const double inf = std::numeric_limits<double>::infinity();
        alignas(32) double lo[kTinyNode], hi[kTinyNode];
        double cand[2 * kTinyNode], cost[2 * kTinyNode];
        bool prog[2 * kTinyNode];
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
            // Costs of all candidates first (straight-line code), then one pass picks the best.
            const double kT = m_p.traversalCost, kI = m_p.intersectCost * ax.invMeasure;
            const double bonus = 1.0 - m_p.emptyBonus;
            for (size_t k = 0; k < m; ++k) {
                const double s = cand[k];
                uint32_t nL = 0, nR = 0;
                for (size_t j = 0; j < np; j += 4) {
                    nL += uint32_t(lo[j] <= s) + uint32_t(lo[j + 1] <= s) + uint32_t(lo[j + 2] <= s) +
                          uint32_t(lo[j + 3] <= s);
                    nR += uint32_t(hi[j] >= s) + uint32_t(hi[j + 1] >= s) + uint32_t(hi[j + 2] >= s) +
                          uint32_t(hi[j + 3] >= s);
                }
                double aL = ax.cap + ax.side * (s - ax.lo);
                double aR = ax.cap + ax.side * (ax.hi - s);
                double c = kT + kI * (aL * double(nL) + aR * double(nR));
                cost[k] = (nL == 0 || nR == 0) ? c * bonus : c;
                prog[k] = nL < n && nR < n;
            }
            for (size_t k = 0; k < m; ++k) {
                if (better(cost[k], a, cand[k], S.best)) S.best = {a, cand[k], cost[k]};
                if (prog[k] && better(cost[k], a, cand[k], S.progress)) S.progress = {a, cand[k], cost[k]};
            }
        }
    }

    // Exact sweep over m_ev[2a] (lo values) and m_ev[2a+1] (hi values):
    // N_L(s) = #(lo <= s), N_R(s) = #(hi >= s) at every event candidate.
    __attribute__((noinline)) void exactAxis(Search& S, const Axis& ax)
    {
        const size_t n = S.n;
        std::vector<double>& los = m_ev[2 * ax.a];
        std::vector<double>& his = m_ev[2 * ax.a + 1];
        std::sort(los.begin(), los.end());
        std::sort(his.begin(), his.end());
        const double gap = 2.0 * m_margin;
        // Both candidate sequences are non-decreasing, so the counting pointers only advance.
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

    // Binned SAH over [L, H], the references' union on this axis. Edge 0 lies just below L
    // and edge kKdBins just above H (empty-space cuts); the inner edges are float-rounded
    // uniform positions. Counts are exact with respect to the rounded edges.
    __attribute__((noinline)) void binnedAxis(Search& S, const Axis& ax, size_t begin, double L, double H)
    {
        const int a = ax.a;
        const double gap = 2.0 * m_margin;
        const size_t end = m_arena.size();
        if (!(H > L)) {
            evaluate(S, ax, floatAtOrBelow(L - gap), 0, S.n);
            evaluate(S, ax, floatAtOrAbove(H + gap), S.n, 0);
            return;
        }
        constexpr int B = kKdBins;
        double e[B + 1];
        const double w = (H - L) / B;
        const double invW = 1.0 / w;
        e[0] = floatAtOrBelow(L - gap);
        e[B] = floatAtOrAbove(H + gap);
        for (int k = 1; k < B; ++k) e[k] = double(float(L + k * w));
        // e is non-decreasing: rounding is monotone, e[0] < L <= e[k] <= H < e[B] up to rounding.
        uint32_t startAt[B + 1] = {}; // refs whose smallest k with lo <= e[k] is this k
        uint32_t endAt[B + 1] = {};   // refs whose largest k with e[k] <= hi is this k
        for (size_t i = begin; i < end; ++i) {
            const double lo = m_arena[i].b.lo[a];
            const double hi = m_arena[i].b.hi[a];
            int kl = std::clamp(int(std::ceil((lo - L) * invW)), 1, B);
            while (kl > 1 && e[kl - 1] >= lo) --kl;
            while (kl < B && e[kl] < lo) ++kl;
            int kh = std::clamp(int(std::floor((hi - L) * invW)), 0, B - 1);
            while (kh < B - 1 && e[kh + 1] <= hi) ++kh;
            while (kh > 0 && e[kh] > hi) --kh;
            ++startAt[kl];
            ++endAt[kh];
        }
        size_t nR[B + 1];
        size_t acc = 0;
        for (int k = B; k >= 0; --k) {
            acc += endAt[k];
            nR[k] = acc;
        }
        size_t nL = 0;
        for (int k = 0; k <= B; ++k) {
            nL += startAt[k];
            if (k > 0 && e[k] == e[k - 1]) continue; // same plane as the previous edge
            evaluate(S, ax, e[k], nL, nR[k]);
        }
    }

    const Scene& m_scene;
    const KdBuildParams& m_p;
    KdTree& m_tree;
    std::vector<Ref> m_arena;
    std::vector<double> m_ev[6]; // exact-sweep scratch: lo and hi values per axis
    int m_maxDepth = 0;
    double m_margin = 0;
};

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
    Builder(scene, p, tree).run(prims, rootBox);
    tree.nodes.shrink_to_fit();
    tree.leafIndices.shrink_to_fit();
    auto t1 = std::chrono::steady_clock::now();
    tree.stats = computeKdStats(tree, p);
    tree.stats.buildSeconds = std::chrono::duration<double>(t1 - t0).count();
    return tree;
}

} // namespace grug
