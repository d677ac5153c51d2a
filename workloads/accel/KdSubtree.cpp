// The kd builder's recursion: split search, perfect-split partitioning and node emission
// for one subtree. See KdBuilder.h for the cost model and the classification rules.
//
// Memory: all references of a subtree build live in one arena used as a stack. A node owns
// the top segment [begin, size()); partitioning leaves the above child's references at
// [begin, w) and the below child's on top at [w, size()), so the below child (emitted
// next, as the layout requires) is built first and then pops itself off. No per-node
// allocation.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "accel/Clip.h"
#include "accel/KdBuildDetail.h"
#include "geometry/Error.h"

namespace grug::kddetail {

// Counts for exactTiny: for each candidate s = cand[k], nL[k] = #(lo <= s) and
// nR[k] = #(hi >= s) over the np padded values. Integer counts: every version below gives
// the same numbers; the AVX2 one (4 lanes, chosen at run time where the CPU has it) is
// about twice as fast as the baseline SSE2 one.
void countTinyBaseline(const double* lo, const double* hi, size_t np, const double* cand, size_t m, uint32_t* nL,
                       uint32_t* nR)
{
    typedef double V2 __attribute__((vector_size(16)));
    typedef long long M2 __attribute__((vector_size(16)));
    for (size_t k = 0; k < m; ++k) {
        const double s = cand[k];
        const V2 sv = {s, s};
        M2 accL = {0, 0}, accR = {0, 0};
        for (size_t j = 0; j < np; j += 2) {
            V2 l, h;
            std::memcpy(&l, lo + j, sizeof l);
            std::memcpy(&h, hi + j, sizeof h);
            accL += (l <= sv); // lanes are -1 where true
            accR += (h >= sv);
        }
        nL[k] = uint32_t(-(accL[0] + accL[1]));
        nR[k] = uint32_t(-(accR[0] + accR[1]));
    }
}

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
typedef double V4 __attribute__((vector_size(32)));
typedef long long M4 __attribute__((vector_size(32)));

bool countTinyAvx2Available()
{
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2");
}

__attribute__((target("avx2"))) void countTinyAvx2(const double* lo, const double* hi, size_t np, const double* cand,
                                                   size_t m, uint32_t* nL, uint32_t* nR)
{
    for (size_t k = 0; k < m; ++k) {
        const double s = cand[k];
        const V4 sv = {s, s, s, s};
        M4 accL = {0, 0, 0, 0}, accR = {0, 0, 0, 0};
        for (size_t j = 0; j < np; j += 4) { // np is a multiple of 4
            V4 l, h;
            std::memcpy(&l, lo + j, sizeof l);
            std::memcpy(&h, hi + j, sizeof h);
            accL += (l <= sv);
            accR += (h >= sv);
        }
        nL[k] = uint32_t(-(accL[0] + accL[1] + accL[2] + accL[3]));
        nR[k] = uint32_t(-(accR[0] + accR[1] + accR[2] + accR[3]));
    }
}

using CountTinyFn = void (*)(const double*, const double*, size_t, const double*, size_t, uint32_t*, uint32_t*);
void countTiny(const double* lo, const double* hi, size_t np, const double* cand, size_t m, uint32_t* nL, uint32_t* nR)
{
    static const CountTinyFn fn = countTinyAvx2Available() ? countTinyAvx2 : countTinyBaseline; // once, on first use
    fn(lo, hi, np, cand, m, nL, nR);
}
#else
bool countTinyAvx2Available()
{
    return false;
}
void countTinyAvx2(const double* lo, const double* hi, size_t np, const double* cand, size_t m, uint32_t* nL,
                   uint32_t* nR)
{
    countTinyBaseline(lo, hi, np, cand, m, nL, nR);
}
void countTiny(const double* lo, const double* hi, size_t np, const double* cand, size_t m, uint32_t* nL, uint32_t* nR)
{
    countTinyBaseline(lo, hi, np, cand, m, nL, nR);
}
#endif

namespace {

// Nodes up to this size count candidates by brute force (O(n^2), branch-free) instead of
// sorting: sorting tiny random arrays is dominated by mispredicted branches.
constexpr size_t kTinyNode = 32;

// Two-lane vectors (GCC/Clang vector extension) for the brute-force counting; comparisons
// give -1 in the lanes where they hold.
typedef double V2 __attribute__((vector_size(16)));
typedef long long M2 __attribute__((vector_size(16)));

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

// Floats as integers that sort like the floats; -0 and +0 both map to 0x80000000.
uint32_t floatKey(float f)
{
    uint32_t u;
    std::memcpy(&u, &f, 4);
    return (u & 0x80000000u) ? ~u + 1 : (u | 0x80000000u);
}

float keyFloat(uint32_t k)
{
    uint32_t u = (k & 0x80000000u) ? (k & 0x7fffffffu) : ~(k - 1);
    float f;
    std::memcpy(&f, &u, 4);
    return f;
}

// Largest float <= x (as double). Beyond the float range this gives +-inf, which no node
// interval contains, so such a candidate is dropped. Branch-free: the comparison is a coin
// flip for arbitrary x and would mispredict half the time.
double floatAtOrBelow(double x)
{
    float f = float(x);
    uint32_t k = floatKey(f) - uint32_t(double(f) > x);
    return double(keyFloat(k));
}

// Smallest float >= x (as double).
double floatAtOrAbove(double x)
{
    float f = float(x);
    uint32_t k = floatKey(f) + uint32_t(double(f) < x);
    return double(keyFloat(k));
}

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
        GRUG_CHECK(m_out.nodes.size() <= kMaxNodeIndex, "kd build: more than 2^30 nodes do not fit the node encoding");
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
            GRUG_CHECK(off + n <= std::numeric_limits<uint32_t>::max(), "kd build: leaf lists exceed 2^32 entries");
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
        double c = m_p.traversalCost + m_p.intersectCost * ax.invMeasure * (aL * double(nL) + aR * double(nR));
        return (nL == 0 || nR == 0) ? c * (1.0 - m_p.emptyBonus) : c;
    }

    void consider(Search& S, int a, double s, double c, size_t nL, size_t nR) const
    {
        if (better(c, a, s, S.best)) S.best = {a, s, c};
        if (m_p.maxLeafPrims > 0 && nL < S.n && nR < S.n && better(c, a, s, S.progress)) S.progress = {a, s, c};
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
            uint32_t nLs[2 * kTinyNode], nRs[2 * kTinyNode];
            countTiny(lo, hi, np, cand, m, nLs, nRs);
            for (size_t k = 0; k < m; ++k) {
                const double s = cand[k];
                const size_t nL = nLs[k], nR = nRs[k];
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

} // namespace

void buildSubtree(const Shared& sh, Fragment& out, std::vector<Ref>& refs, const AabbD& box, int depth, size_t deferAt,
                  std::vector<Task>* tasks)
{
    Builder b(sh, out, deferAt, tasks);
    b.arena().swap(refs);
    b.build(box, depth, 0);
}

} // namespace grug::kddetail
