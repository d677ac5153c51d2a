// Shared machinery of the hard-case suite: the grid/bits/threshold sweep, a capped
// kernel driver (so a ray that never ends fails instead of hanging), the brute-force
// comparison with a full report of the first disagreements, and views into the built
// structures (group records, group triangle lists, kd split planes). The scenes and
// ray families shared by the functional and timed files are in HardCases.h.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "BruteForce.h"
#include "FunctionalRun.h"
#include "GrugTraversal.h"
#include "Intersect.h"
#include "Oracle.h"
#include "RayGenerators.h"
#include "SceneFixtures.h"
#include "image/ImageBuilder.h"

namespace grug::hard {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// No ray of these small scenes needs anywhere near this many reads; reaching it means
// the kernel loops (ping-pong between groups, a stuck DDA, a stack that never empties).
constexpr uint32_t kMaxReads = 1u << 20;

inline float up(float x)
{
    return std::nextafter(x, kInf);
}
inline float down(float x)
{
    return std::nextafter(x, -kInf);
}

inline Ray makeRay(glm::vec3 o, glm::vec3 d, float tmin = 0.0f, float tmax = kInf)
{
    Ray r;
    r.o = o;
    r.d = d;
    r.tmin = tmin;
    r.tmax = tmax;
    return r;
}

// One GrUG configuration of the sweep: grid 2^log2Cells per axis, N fixed-point bits,
// and the threshold criterion (cells:1 makes every non-empty cell its own group, so
// group boundaries sit on every cell plane near geometry; prims:1 puts them around
// single triangles; sah is the default).
struct GridCase {
    int log2Cells = 3;
    int bits = 24;
    Threshold threshold = Threshold::Cells;
    uint32_t thresholdValue = 1;
    uint32_t marginUnits = 0;                    // 0: the default margin
    GridFit fit = GridFit::Pow2;                 // bounds: n_a <= 2^log2Cells cells fitted to the scene (GridSpace.h)
    TableEncoding table = TableEncoding::Direct; // brick: the two-level table (TableEncoding.h)
    int brickLog2 = 1;                           // brick: 2^b cells per brick edge

    std::string name() const
    {
        return "grid 2^" + std::to_string(log2Cells) + " N=" + std::to_string(bits) + " " + thresholdName(threshold) +
               ":" + std::to_string(thresholdValue) +
               (marginUnits ? " margin=" + std::to_string(marginUnits) : std::string()) +
               (fit == GridFit::Bounds ? " fit=bounds" : "") + tableName();
    }
    // GRUG_HARD_TABLE=brick[B] or brick_kd[B] (B cells per brick edge, default 2 for
    // brick, 4 for brick_kd: both inline and block bricks) runs every case of the suite
    // on that table encoding.
    static bool envTable(TableEncoding& e, int& log2)
    {
        const char* v = std::getenv("GRUG_HARD_TABLE");
        if (!v || std::string(v).rfind("brick", 0) != 0) return false;
        const bool kd = std::string(v).rfind("brick_kd", 0) == 0;
        e = kd ? TableEncoding::BrickKd : TableEncoding::Brick;
        const size_t skip = kd ? 8 : 5;
        const int edge = std::string(v).size() > skip ? std::atoi(v + skip) : (kd ? 4 : 2);
        log2 = 0;
        while ((2 << log2) <= edge) ++log2;
        log2 = std::max(kMinBrickLog2, std::min(kMaxBrickLog2, log2));
        return true;
    }
    std::string tableName() const
    {
        TableEncoding e = table;
        int b = brickLog2;
        envTable(e, b);
        return e == TableEncoding::Direct ? std::string()
                                          : std::string(" table=") + tableEncodingName(e) + std::to_string(1 << b);
    }
    GrugBuildParams params() const
    {
        GrugBuildParams p;
        p.log2Cells = log2Cells;
        p.fixedBits = bits;
        p.threshold = threshold;
        p.thresholdValue = thresholdValue;
        p.marginUnits = marginUnits;
        p.gridFit = fit;
        // GRUG_HARD_FIT=bounds runs every case of the suite on the bounds fit.
        if (const char* e = std::getenv("GRUG_HARD_FIT"); e && std::string(e) == "bounds") p.gridFit = GridFit::Bounds;
        p.table = table;
        p.tableBrickLog2 = brickLog2;
        envTable(p.table, p.tableBrickLog2);
        return p;
    }
};

// The standard sweep: 2^0, 2^3, 2^6 at 16, 24 and 32 bits, under all three thresholds,
// for the pow2 fit, and four of them again for the bounds fit (on the unit-cube scenes
// the two fits give the same grid; on the others the bounds grid has n_a < 2^k cells),
// two on the brick table (2-cell bricks on 2^3 cells; 4-cell bricks on a bounds 2^6
// grid, whose max-face bricks are partial) and one on brick_kd (4-cell bricks, cells:1
// groups: inline trees and blocks).
inline std::vector<GridCase> standardGrids()
{
    const GridFit b = GridFit::Bounds, p2 = GridFit::Pow2;
    const TableEncoding brick = TableEncoding::Brick;
    return {{0, 16, Threshold::Cells, 1},
            {3, 16, Threshold::Cells, 1},
            {3, 24, Threshold::Prims, 1},
            {3, 32, Threshold::Sah, 8},
            {6, 16, Threshold::Prims, 1},
            {6, 24, Threshold::Cells, 1},
            {6, 32, Threshold::Sah, 1},
            {0, 24, Threshold::Cells, 1, 0, b},
            {3, 16, Threshold::Cells, 1, 0, b},
            {6, 24, Threshold::Prims, 1, 0, b},
            {6, 32, Threshold::Sah, 1, 0, b},
            {3, 24, Threshold::Cells, 1, 0, p2, brick, 1},
            {6, 24, Threshold::Prims, 1, 0, b, brick, 2},
            {6, 24, Threshold::Cells, 1, 0, b, TableEncoding::BrickKd, 2}};
}
// The standard sweep plus 2^9 (512^3, a 512 MiB table): only for scenes whose aligned
// build stays small.
inline std::vector<GridCase> gridsWith512()
{
    auto g = standardGrids();
    g.push_back({9, 24, Threshold::Sah, 1});
    g.push_back({9, 32, Threshold::Prims, 1});
    g.push_back({9, 24, Threshold::Sah, 1, 0, GridFit::Bounds});
    g.push_back({9, 24, Threshold::Sah, 1, 0, GridFit::Bounds, TableEncoding::Brick, 3});
    g.push_back({9, 24, Threshold::Sah, 1, 0, GridFit::Bounds, TableEncoding::BrickKd, 2});
    return g;
}

// A built image and what it is for: the kd baseline (grid unused) or one GrUG case.
struct Built {
    Scheme scheme = Scheme::Kd;
    GridCase grid;
    MemoryImage img;
    std::string label() const { return scheme == Scheme::Kd ? std::string("kd") : "grug " + grid.name(); }
};

inline std::unique_ptr<Built> buildKdImage(const Scene& s)
{
    auto b = std::make_unique<Built>();
    ImageBuildParams p;
    p.buildGrug = false;
    b->img = buildImage(s, p);
    return b;
}

inline std::unique_ptr<Built> buildGrugImage(const Scene& s, const GridCase& g)
{
    auto b = std::make_unique<Built>();
    b->scheme = Scheme::Grug;
    b->grid = g;
    ImageBuildParams p;
    p.buildKd = false;
    p.grug = g.params();
    b->img = buildImage(s, p);
    return b;
}

// The result of one ray, with this ray's own operation counts.
struct RayRun {
    Hit hit;
    bool finished = false;
    uint32_t reads = 0, tableReads = 0;
    OpCounts ops;
    std::vector<uint32_t> records; // GrUG: group records read, in order
    std::string error;             // a GRUG_CHECK that fired
};

// Drives one kernel over an image, answering each read at once (as runFunctional
// does) but with a read cap, per-ray counts and the sequence of groups visited.
class Driver {
public:
    Driver(const MemoryImage& img, Scheme s) : m_img(img), m_kernel(makeKernel(s, img)) {}
    Kernel& kernel() { return *m_kernel; }

    RayRun run(const Ray& r, Query q, uint32_t maxReads = kMaxReads)
    {
        RayRun out;
        const OpCounts before = m_kernel->ops();
        try {
            m_kernel->start(r, q);
            while (!m_kernel->done() && out.reads < maxReads) {
                const MemRequest& rq = m_kernel->request();
                if (rq.region == Region::GrugRecords)
                    out.records.push_back(uint32_t((rq.addr - m_img.base(rq.region)) / kGroupRecordBytes));
                if (isTableRegion(rq.region)) ++out.tableReads;
                const uint8_t* data = m_img.at(rq.region, rq.addr, rq.bytes);
                ++out.reads;
                m_kernel->supply(data);
            }
            out.finished = m_kernel->done();
            if (out.finished) out.hit = m_kernel->hit();
        } catch (const std::exception& e) {
            out.error = e.what();
        }
        const OpCounts& a = m_kernel->ops();
        out.ops.nodeVisits = a.nodeVisits - before.nodeVisits;
        out.ops.leafVisits = a.leafVisits - before.leafVisits;
        out.ops.triTests = a.triTests - before.triTests;
        out.ops.pushes = a.pushes - before.pushes;
        out.ops.pops = a.pops - before.pops;
        out.ops.hashLookups = a.hashLookups - before.hashLookups;
        out.ops.groupsVisited = a.groupsVisited - before.groupsVisited;
        out.ops.ddaSteps = a.ddaSteps - before.ddaSteps;
        return out;
    }

private:
    const MemoryImage& m_img;
    std::unique_ptr<Kernel> m_kernel;
};

// No ray may read more than the whole structure once: each group is visited at most
// once (the DDA is monotone per axis, so no ping-pong), each subtree node at most once
// per walk, each listed triangle at most once per leaf (2 x records: table + record
// reads; nodes; leaf-list chunks and the triangles they name; single-triangle leaves).
inline uint32_t structureReadBound(const MemoryImage& img, Scheme s)
{
    if (s == Scheme::Kd) return uint32_t(2 * img.elements(Region::KdNodes) + 2 * img.elements(Region::KdLeafLists) + 1);
    // A brick table's lookup may take a second table read.
    const uint32_t perGroup = img.constants.tableEncoding ? 3 : 2;
    return uint32_t(perGroup * img.elements(Region::GrugRecords) + 2 * img.elements(Region::GrugNodes) +
                    2 * img.elements(Region::GrugLeafLists) + 1);
}

inline std::string describeRay(const Ray& r)
{
    char buf[256];
    std::snprintf(buf, sizeof buf, "o=(%.9g, %.9g, %.9g) d=(%.9g, %.9g, %.9g) tmin=%.9g tmax=%.9g", double(r.o.x),
                  double(r.o.y), double(r.o.z), double(r.d.x), double(r.d.y), double(r.d.z), double(r.tmin),
                  double(r.tmax));
    return buf;
}

inline std::string describeHit(const Hit& h)
{
    char buf[96];
    std::snprintf(buf, sizeof buf, "prim %d t=%.9g", h.prim, double(h.t));
    return buf;
}

// Bit-for-bit: same triangle, same t, same barycentrics.
inline bool identicalHit(const Hit& a, const Hit& b)
{
    if (a.prim != b.prim) return false;
    if (a.prim < 0) return true;
    return std::memcmp(&a.t, &b.t, 4) == 0 && std::memcmp(&a.u, &b.u, 4) == 0 && std::memcmp(&a.v, &b.v, 4) == 0;
}

struct Summary {
    size_t rays = 0, bruteHits = 0, mismatches = 0;
};

// Brute-force answers for a ray set, computed once and shared by every image.
struct BruteRef {
    std::vector<Hit> closest, any;
};

inline BruteRef bruteRef(const Scene& s, const std::vector<Ray>& rays)
{
    BruteRef ref;
    ref.closest.reserve(rays.size());
    ref.any.reserve(rays.size());
    for (const Ray& r : rays) {
        ref.closest.push_back(bruteForce(s, r, Query::Closest));
        ref.any.push_back(bruteForce(s, r, Query::Any));
    }
    return ref;
}

// Checks every ray on one image against brute force, closest-hit (bit for bit) and
// any-hit (hit/miss equal, the reported triangle really hit). Every ray must finish
// within the structure read bound, and an invalid ray must cost no read at all. The
// first few disagreements are reported in full. With `oracle`, the shared oracle of
// tests/support (compareWithBruteForce, through runFunctional) is run as well.
inline Summary expectMatchesBruteForce(const std::string& tag, const Scene& s, const Built& b,
                                       const std::vector<Ray>& rays, const BruteRef* given = nullptr,
                                       bool oracle = true)
{
    Summary sum;
    sum.rays = rays.size();
    const BruteRef local = given ? BruteRef{} : bruteRef(s, rays);
    const BruteRef& ref = given ? *given : local;
    Driver drv(b.img, b.scheme);
    const uint32_t bound = std::min(kMaxReads, structureReadBound(b.img, b.scheme));
    size_t reported = 0;
    auto report = [&](const std::string& what) {
        ++sum.mismatches;
        if (reported++ < 6) ADD_FAILURE() << "case " << tag << ", " << b.label() << ": " << what;
    };
    for (size_t i = 0; i < rays.size(); ++i) {
        const Ray& r = rays[i];
        const std::string rayText = "ray " + std::to_string(i) + " " + describeRay(r);
        const Hit& want = ref.closest[i];
        if (want.valid()) ++sum.bruteHits;
        const RayRun got = drv.run(r, Query::Closest, bound);
        if (!got.error.empty()) {
            report(rayText + ": closest: " + got.error);
            continue;
        }
        if (!got.finished) {
            report(rayText + ": closest: not finished within the bound of " + std::to_string(bound) + " reads");
            continue;
        }
        if (!rayIsValid(r) && got.reads != 0)
            report(rayText + ": invalid ray made " + std::to_string(got.reads) + " reads");
        if (!identicalHit(want, got.hit))
            report(rayText + ": closest: brute " + describeHit(want) + ", " + schemeName(b.scheme) + " " +
                   describeHit(got.hit));
        const Hit& wantAny = ref.any[i];
        const RayRun any = drv.run(r, Query::Any, bound);
        if (!any.error.empty() || !any.finished) {
            report(rayText + ": any: " + (any.error.empty() ? std::string("not finished") : any.error));
            continue;
        }
        bool ok = wantAny.valid() == any.hit.valid();
        if (ok && any.hit.valid()) {
            const auto& tri = s.triangles[size_t(any.hit.prim)];
            float t, u, v;
            ok = intersectTriangle(precompute(r), s.positions[tri[0]], s.positions[tri[1]], s.positions[tri[2]], r.tmin,
                                   r.tmax, t, u, v);
        }
        if (!ok)
            report(rayText + ": any: brute " + describeHit(wantAny) + ", " + schemeName(b.scheme) + " " +
                   describeHit(any.hit));
    }
    if (oracle && sum.mismatches == 0) {
        for (Query q : {Query::Closest, Query::Any}) {
            const auto o = test::compareWithBruteForce(s, b.img, b.scheme, rays, q);
            EXPECT_EQ(o.mismatches, 0u) << "case " << tag << ", " << b.label() << ": " << o.firstMismatch;
            sum.mismatches += o.mismatches;
        }
    }
    return sum;
}

// The kd baseline once, and GrUG at every grid case; brute force is computed once, and
// the shared oracle runs on the kd image and the first GrUG image.
inline void expectAllMatch(const std::string& tag, const Scene& s, const std::vector<Ray>& rays,
                           const std::vector<GridCase>& grids = standardGrids())
{
    const BruteRef ref = bruteRef(s, rays);
    expectMatchesBruteForce(tag, s, *buildKdImage(s), rays, &ref);
    for (size_t i = 0; i < grids.size(); ++i)
        expectMatchesBruteForce(tag, s, *buildGrugImage(s, grids[i]), rays, &ref, i == 0);
}

// ---- Views into a built image ---------------------------------------------------

inline std::vector<GroupRecord> groupRecords(const MemoryImage& img)
{
    const uint64_t n = img.elements(Region::GrugRecords);
    std::vector<GroupRecord> out(n);
    if (n)
        std::memcpy(out.data(), img.at(Region::GrugRecords, img.base(Region::GrugRecords), uint32_t(n * 16)), n * 16);
    return out;
}

inline uint32_t tableEntry(const MemoryImage& img, const uint32_t cell[3])
{
    return img.tableRecord(cell);
}

// Every triangle a group's subtree lists (the union of its leaves).
inline std::set<uint32_t> groupTriangles(const MemoryImage& img, const GroupRecord& rec)
{
    std::set<uint32_t> out;
    if (rec.root == kNoSubtree) return out;
    auto node = [&](uint32_t i) {
        const uint8_t* p = img.at(Region::GrugNodes, img.base(Region::GrugNodes) + uint64_t(i) * kKdNodeBytes, 8);
        KdNode n;
        n.word0 = loadU32(p);
        n.word1 = loadU32(p + 4);
        return n;
    };
    std::vector<uint32_t> stack{rec.root};
    while (!stack.empty()) {
        const uint32_t i = stack.back();
        stack.pop_back();
        const KdNode n = node(i);
        if (!n.isLeaf()) {
            stack.push_back(i + 1);
            stack.push_back(n.aboveChild());
        } else if (n.primCount() == 1) {
            out.insert(n.primOrOffset());
        } else {
            for (uint32_t k = 0; k < n.primCount(); ++k)
                out.insert(loadU32(img.at(Region::GrugLeafLists,
                                          img.base(Region::GrugLeafLists) + uint64_t(n.primOrOffset() + k) * 4, 4)));
        }
    }
    return out;
}

// Cell planes of an axis that are exact floats (all of them for the power-of-two
// scenes used here), interior ones only unless faces is set.
inline std::vector<float> gridPlanes(const GridSpace& g, int a, bool faces = false)
{
    std::vector<float> out;
    const uint32_t n = g.cells[a];
    for (uint32_t c = faces ? 0 : 1; c <= (faces ? n : n - 1); ++c) {
        const double w = g.cellPlane(a, c);
        if (double(float(w)) == w) out.push_back(float(w));
    }
    return out;
}

// Interior group boundary planes of an axis (exact floats).
inline std::vector<float> groupPlanes(const MemoryImage& img, int a)
{
    const GridSpace g = img.constants.grid();
    std::set<float> out;
    for (const GroupRecord& r : groupRecords(img))
        for (uint32_t c : {uint32_t(r.lo[a]), uint32_t(r.hi[a]) + 1}) {
            if (c == 0 || c >= g.cells[a]) continue;
            const double w = g.cellPlane(a, c);
            if (double(float(w)) == w) out.insert(float(w));
        }
    return {out.begin(), out.end()};
}

// Split planes of the kd baseline on one axis.
inline std::vector<float> kdSplitPlanes(const MemoryImage& img, int a)
{
    std::set<float> out;
    const uint64_t n = img.elements(Region::KdNodes);
    for (uint64_t i = 0; i < n; ++i) {
        const uint8_t* p = img.at(Region::KdNodes, img.base(Region::KdNodes) + i * kKdNodeBytes, 8);
        KdNode k;
        k.word0 = loadU32(p);
        k.word1 = loadU32(p + 4);
        if (!k.isLeaf() && k.axis() == a) out.insert(k.split());
    }
    return {out.begin(), out.end()};
}

} // namespace grug::hard
