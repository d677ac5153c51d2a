// Shared machinery of the hard-case suite: the grid/bits/threshold sweep, a capped
// kernel driver (so a ray that never ends fails instead of hanging), the brute-force
// comparison with a full report of the first disagreements, views into the built
// structures (group records, group triangle lists, kd split planes), the adversarial
// unit-cube scene and the ray families that the functional and timed files share.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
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

inline float up(float x) { return std::nextafter(x, kInf); }
inline float down(float x) { return std::nextafter(x, -kInf); }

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
    uint32_t marginUnits = 0; // 0: the default margin

    std::string name() const
    {
        return "grid 2^" + std::to_string(log2Cells) + " N=" + std::to_string(bits) + " " +
               thresholdName(threshold) + ":" + std::to_string(thresholdValue) +
               (marginUnits ? " margin=" + std::to_string(marginUnits) : std::string());
    }
    GrugBuildParams params() const
    {
        GrugBuildParams p;
        p.log2Cells = log2Cells;
        p.fixedBits = bits;
        p.threshold = threshold;
        p.thresholdValue = thresholdValue;
        p.marginUnits = marginUnits;
        return p;
    }
};

// The standard sweep: 2^0, 2^3, 2^6 at 16, 24 and 32 bits, under all three thresholds.
inline std::vector<GridCase> standardGrids()
{
    return {{0, 16, Threshold::Cells, 1}, {3, 16, Threshold::Cells, 1}, {3, 24, Threshold::Prims, 1},
            {3, 32, Threshold::Sah, 8},   {6, 16, Threshold::Prims, 1}, {6, 24, Threshold::Cells, 1},
            {6, 32, Threshold::Sah, 1}};
}
// The standard sweep plus 2^9 (512^3, a 512 MiB table): only for scenes whose aligned
// build stays small.
inline std::vector<GridCase> gridsWith512()
{
    auto g = standardGrids();
    g.push_back({9, 24, Threshold::Sah, 1});
    g.push_back({9, 32, Threshold::Prims, 1});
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
                if (rq.region == Region::HashTable) ++out.tableReads;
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
    if (s == Scheme::Kd)
        return uint32_t(2 * img.elements(Region::KdNodes) + 2 * img.elements(Region::KdLeafLists) + 1);
    return uint32_t(2 * img.elements(Region::GrugRecords) + 2 * img.elements(Region::GrugNodes) +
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

// Checks every ray on one image against brute force, closest-hit (bit for bit) and
// any-hit (hit/miss equal, the reported triangle really hit). Every ray must finish
// within the read cap, and an invalid ray must cost no read at all. The first few
// disagreements are reported in full; then the official oracle is run as well.
inline Summary expectMatchesBruteForce(const std::string& tag, const Scene& s, const Built& b,
                                       const std::vector<Ray>& rays)
{
    Summary sum;
    sum.rays = rays.size();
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
        const Hit want = bruteForce(s, r, Query::Closest);
        if (want.valid()) ++sum.bruteHits;
        const RayRun got = drv.run(r, Query::Closest, bound);
        if (!got.error.empty()) {
            report(rayText + ": closest: " + got.error);
            continue;
        }
        if (!got.finished) {
            report(rayText + ": closest: not finished after " + std::to_string(got.reads) + " reads");
            continue;
        }
        if (!rayIsValid(r) && got.reads != 0)
            report(rayText + ": invalid ray made " + std::to_string(got.reads) + " reads");
        if (!identicalHit(want, got.hit))
            report(rayText + ": closest: brute " + describeHit(want) + ", " + schemeName(b.scheme) + " " +
                   describeHit(got.hit));
        const Hit wantAny = bruteForce(s, r, Query::Any);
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
    if (sum.mismatches == 0) {
        // The shared oracle of tests/support, through runFunctional itself.
        for (Query q : {Query::Closest, Query::Any}) {
            const auto o = test::compareWithBruteForce(s, b.img, b.scheme, rays, q);
            EXPECT_EQ(o.mismatches, 0u) << "case " << tag << ", " << b.label() << ": " << o.firstMismatch;
            sum.mismatches += o.mismatches;
        }
    }
    return sum;
}

// The kd baseline once, and GrUG at every grid case.
inline void expectAllMatch(const std::string& tag, const Scene& s, const std::vector<Ray>& rays,
                           const std::vector<GridCase>& grids = standardGrids())
{
    expectMatchesBruteForce(tag, s, *buildKdImage(s), rays);
    for (const GridCase& g : grids) expectMatchesBruteForce(tag, s, *buildGrugImage(s, g), rays);
}

// ---- Views into a built image ---------------------------------------------------

inline std::vector<GroupRecord> groupRecords(const MemoryImage& img)
{
    const uint64_t n = img.elements(Region::GrugRecords);
    std::vector<GroupRecord> out(n);
    if (n) std::memcpy(out.data(), img.at(Region::GrugRecords, img.base(Region::GrugRecords), uint32_t(n * 16)), n * 16);
    return out;
}

inline uint32_t tableEntry(const MemoryImage& img, const uint32_t cell[3])
{
    const GridSpace g = img.constants.grid();
    const uint64_t addr = img.base(Region::HashTable) + g.hash(cell[0], cell[1], cell[2]) * kHashEntryBytes;
    return loadU32(img.at(Region::HashTable, addr, 4));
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
    const uint32_t n = g.cellsPerAxis();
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
            if (c == 0 || c >= g.cellsPerAxis()) continue;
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

// ---- Scenes ----------------------------------------------------------------------

// A closed fan: `ring` vertices around `center` in the plane spanned by e1, e2, every
// triangle sharing the center and its two ring edges with its neighbours (an indexed
// mesh, so shared vertices are bit-identical, which is what watertightness needs).
inline void addFan(Scene& s, glm::vec3 center, glm::vec3 e1, glm::vec3 e2, int ring)
{
    const uint32_t c = uint32_t(s.positions.size());
    s.positions.push_back(center);
    for (int i = 0; i < ring; ++i) {
        const float a = 6.2831853f * float(i) / float(ring);
        s.positions.push_back(center + std::cos(a) * e1 + std::sin(a) * e2);
    }
    for (int i = 0; i < ring; ++i) {
        s.triangles.push_back({c, c + 1 + uint32_t(i), c + 1 + uint32_t((i + 1) % ring)});
        s.triMaterial.push_back(0);
    }
}

inline void addQuad(Scene& s, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d)
{
    const uint32_t i = uint32_t(s.positions.size());
    s.positions.insert(s.positions.end(), {a, b, c, d});
    s.triangles.push_back({i, i + 1, i + 2});
    s.triangles.push_back({i, i + 2, i + 3});
    s.triMaterial.insert(s.triMaterial.end(), {0, 0});
}

// The adversarial scene, bounds exactly [0,1]^3 so that the grid is the unit cube
// and every cell plane c / 2^k is an exact float: a floor on the grid's min face,
// triangles on the three max faces meeting at the max corner, a floor on the plane
// z = 0.5, a fold whose shared edge lies in x = 0.5 (one face each side), a triangle
// lying in x = 0.5, closed fans around the grid corner (0.25, 0.75, 0.25) and the
// grid edge point (0.8, 0.75, 0.75), and a small seeded soup.
inline Scene hardScene(size_t soup = 200, uint64_t seed = 7)
{
    Scene s = test::emptyScene("hard");
    addQuad(s, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    test::addTriangle(s, {0, 0, 0}, {0, 0.5f, 0}, {0, 0, 0.5f});
    test::addTriangle(s, {1, 0.5f, 0.5f}, {1, 1, 0.5f}, {1, 1, 1});
    test::addTriangle(s, {0.5f, 1, 0.5f}, {1, 1, 1}, {0.5f, 1, 1});
    test::addTriangle(s, {0.5f, 0.5f, 1}, {1, 0.5f, 1}, {1, 1, 1});
    addQuad(s, {0.25f, 0.25f, 0.5f}, {0.75f, 0.25f, 0.5f}, {0.75f, 0.75f, 0.5f}, {0.25f, 0.75f, 0.5f});
    {
        const uint32_t i = uint32_t(s.positions.size());
        s.positions.insert(s.positions.end(),
                           {{0.5f, 0.1f, 0.7f}, {0.5f, 0.4f, 0.7f}, {0.3f, 0.25f, 0.9f}, {0.7f, 0.25f, 0.9f}});
        s.triangles.push_back({i, i + 1, i + 2});
        s.triangles.push_back({i + 1, i, i + 3});
        s.triMaterial.insert(s.triMaterial.end(), {0, 0});
    }
    test::addTriangle(s, {0.5f, 0.6f, 0.6f}, {0.5f, 0.9f, 0.6f}, {0.5f, 0.75f, 0.9f});
    addFan(s, {0.25f, 0.75f, 0.25f}, glm::vec3(0.08f, -0.08f, 0) * 0.7071f, glm::vec3(0.04f, 0.04f, -0.08f) * 0.8165f,
           6);
    addFan(s, {0.8f, 0.75f, 0.75f}, {0, 0.1f, 0}, {0, 0, 0.1f}, 4);
    test::Rng r(seed);
    for (size_t k = 0; k < soup; ++k) {
        const glm::vec3 c(r.range(0.1f, 0.9f), r.range(0.1f, 0.9f), r.range(0.1f, 0.9f));
        auto j = [&] { return c + 0.05f * glm::vec3(r.range(-1, 1), r.range(-1, 1), r.range(-1, 1)); };
        test::addTriangle(s, j(), j(), j());
    }
    return s;
}

// ---- Ray families ----------------------------------------------------------------

inline glm::vec3 randomUnit(test::Rng& r)
{
    for (;;) {
        const glm::vec3 d(r.range(-1, 1), r.range(-1, 1), r.range(-1, 1));
        const float l = glm::length(d);
        if (l > 0.1f && l <= 1.0f) return d / l;
    }
}

// Rays lying in planes (a, p): origin in the plane, direction component a exactly +0 or
// -0; half random, half aimed at scene vertices that lie in the plane.
inline std::vector<Ray> planeRays(const Scene& s, const std::vector<std::pair<int, float>>& planes, size_t n,
                                  uint64_t seed)
{
    std::vector<Ray> out = test::inPlaneRays(s, planes, n / 2, seed);
    test::Rng r(seed + 1);
    for (size_t k = 0; k < 4 * n && out.size() < n && !planes.empty(); ++k) {
        const auto& [a, p] = planes[r.below(uint32_t(planes.size()))];
        const glm::vec3 v = s.positions[r.below(uint32_t(s.positions.size()))];
        if (v[a] != p) continue;
        Ray ray;
        ray.o = glm::vec3(r.range(-0.2f, 1.2f), r.range(-0.2f, 1.2f), r.range(-0.2f, 1.2f));
        ray.o[a] = p;
        ray.d = v - ray.o;
        ray.d[a] = r.below(2) ? 0.0f : -0.0f;
        if (ray.d == glm::vec3(0)) continue;
        out.push_back(ray);
    }
    return out;
}

// Rays along grid edge lines: two components exactly (+/-)0, the origin on the line.
inline std::vector<Ray> edgeLineRays(const GridSpace& g, size_t n, uint64_t seed)
{
    std::vector<Ray> out;
    test::Rng r(seed);
    std::vector<float> planes[3];
    for (int a = 0; a < 3; ++a) planes[a] = gridPlanes(g, a, true);
    for (size_t k = 0; k < n; ++k) {
        const int a = int(r.below(3)), b = (a + 1) % 3, c = (a + 2) % 3;
        Ray ray;
        ray.o[a] = r.range(-0.5f, 1.5f);
        ray.o[b] = planes[b][r.below(uint32_t(planes[b].size()))];
        ray.o[c] = planes[c][r.below(uint32_t(planes[c].size()))];
        ray.d = glm::vec3(r.below(2) ? 0.0f : -0.0f, r.below(2) ? 0.0f : -0.0f, r.below(2) ? 0.0f : -0.0f);
        ray.d[a] = r.below(2) ? 1.0f : -1.0f;
        out.push_back(ray);
    }
    return out;
}

// Every +0/-0 sign combination of the zero direction components of a ray.
inline std::vector<Ray> signedZeroVariants(const Ray& r)
{
    std::vector<int> zeros;
    for (int a = 0; a < 3; ++a)
        if (r.d[a] == 0.0f) zeros.push_back(a);
    std::vector<Ray> out;
    for (uint32_t m = 0; m < (1u << zeros.size()); ++m) {
        Ray v = r;
        for (size_t i = 0; i < zeros.size(); ++i) v.d[zeros[i]] = (m >> i) & 1u ? -0.0f : 0.0f;
        out.push_back(v);
    }
    return out;
}

// Directions with denormal components (+/-1e-40), from origins on cell planes and edges.
inline std::vector<Ray> denormalRays(size_t n, uint64_t seed)
{
    const float dn = 1e-40f;
    const glm::vec3 dirs[] = {{1, dn, 0},   {dn, -dn, 1},    {-1, dn, -dn}, {dn, dn, dn},
                              {-dn, dn, -dn}, {0.6f, -0.8f, dn}, {dn, 1, 0},  {-dn, -1, dn}};
    test::Rng r(seed);
    std::vector<Ray> out;
    const float planes[] = {0.0f, 0.25f, 0.5f, 0.75f, 1.0f};
    for (size_t k = 0; k < n; ++k) {
        Ray ray;
        for (int a = 0; a < 3; ++a) ray.o[a] = r.below(2) ? planes[r.below(5)] : r.range(-0.2f, 1.2f);
        ray.d = dirs[k % (sizeof dirs / sizeof dirs[0])];
        out.push_back(ray);
    }
    return out;
}

// Rays with NaN or infinity somewhere (invalid: a clean miss without reads), the zero
// direction, tmin > tmax, and the valid but extreme intervals [-inf, inf], [inf, inf],
// [-inf, -inf] (these must agree with brute force and end).
inline std::vector<Ray> nonFiniteRays()
{
    std::vector<Ray> out;
    Ray base;
    base.o = {0.3f, 0.4f, -0.5f};
    base.d = {0.1f, 0.2f, 1.0f};
    for (int a = 0; a < 3; ++a)
        for (float bad : {kNaN, kInf, -kInf}) {
            Ray r = base;
            r.o[a] = bad;
            out.push_back(r);
            r = base;
            r.d[a] = bad;
            out.push_back(r);
        }
    const std::pair<float, float> intervals[] = {{kNaN, kInf}, {0.0f, kNaN}, {kNaN, kNaN}, {2.0f, 1.0f},
                                                 {0.0f, -kInf}, {kInf, -kInf}, {-kInf, kInf}, {kInf, kInf},
                                                 {-kInf, -kInf}, {-kInf, 0.5f}, {0.7f, kInf}};
    for (const auto& [t0, t1] : intervals) {
        Ray r = base;
        r.tmin = t0;
        r.tmax = t1;
        out.push_back(r);
        r.o = {0.5f, 0.5f, 0.5f}; // inside, on cell planes of every grid
        out.push_back(r);
    }
    for (glm::vec3 z : {glm::vec3(0.0f), glm::vec3(-0.0f), glm::vec3(0.0f, -0.0f, 0.0f)}) {
        Ray r = base;
        r.d = z;
        out.push_back(r);
    }
    return out;
}

// Rays that miss the grid box [0,1]^3 entirely (no lookup), including rays parallel to
// a face one ulp outside it, and rays touching the box only at a corner or lying in a face.
inline std::vector<Ray> boxEdgeRays()
{
    std::vector<Ray> out;
    auto add = [&](glm::vec3 o, glm::vec3 d) {
        Ray r;
        r.o = o;
        r.d = d;
        out.push_back(r);
    };
    add({2, 2, 2}, {1, 0.1f, 0.2f});                      // pointing away
    add({-1, 0.5f, 0.5f}, {0, 1, 0});                     // parallel, beside the box
    add({up(1.0f), 0.5f, -1}, {0, 0, 1});                 // parallel to the x = 1 face, 1 ulp outside
    add({down(0.0f), 0.5f, -1}, {0, 0.2f, 1});            // parallel to the x = 0 face, 1 ulp outside
    add({0.5f, up(1.0f), up(1.0f)}, {1, 0, 0});           // beside the max edge
    add({2, 2, 0.5f}, {1, -1, 0});                        // passes by, beyond the corner
    add({-1, -1, 3}, {-0.1f, -0.1f, 1});                  // away again
    add({2, 2, 2}, {-1, -1, -1});                         // enters exactly at the corner (1,1,1)
    add({-1, -1, -1}, {1, 1, 1});                         // enters exactly at the corner (0,0,0)
    add({2, 0, 2}, {-1, 0, -1});                          // along the diagonal of the y = 0 face, from its corner
    add({3, 2, 1}, {-1, -1, 0});                          // touches the box only at the edge x = y = 1
    add({2, 1, 0}, {-1, 0, 1});                           // tangent: in the y = 1 face plane, crosses it
    add({1, -1, 0.75f}, {0, 1, 0});                       // in the x = 1 face plane, along the face
    add({-1, 1, 1}, {1, 0, 0});                           // along the max edge y = z = 1
    add({1.5f, 0.5f, 0.5f}, {-1, 0, 0});                  // enters at the max face x = 1
    add({1.5f, 1.5f, 0.25f}, {-1, -1, 0});                // enters at the max edge x = y = 1
    return out;
}

// Spawned rays from brute-force hit points of `primaries`: (a) continuations along the
// same ray with tmin just past the hit (the start cell is at o + tmin d); (b) new
// directions from the hit point itself with tmin a few ulps of the point's magnitude
// per unit direction; (c) the same from the point offset along the normal (robust
// origins). Returns the spawned rays and, per ray, the triangle spawned from.
inline std::vector<Ray> spawnedRays(const Scene& s, const std::vector<Ray>& primaries, uint64_t seed,
                                    std::vector<int32_t>* from = nullptr)
{
    std::vector<Ray> out;
    test::Rng r(seed);
    for (const Ray& p : primaries) {
        const Hit h = bruteForce(s, p);
        if (!h.valid()) continue;
        const auto& tri = s.triangles[size_t(h.prim)];
        const glm::vec3 v0 = s.positions[tri[0]], v1 = s.positions[tri[1]], v2 = s.positions[tri[2]];
        glm::vec3 n = glm::cross(v1 - v0, v2 - v0);
        if (!(glm::length(n) > 0.0f)) continue;
        n = glm::normalize(n);
        if (glm::dot(n, p.d) > 0.0f) n = -n; // the side the primary came from
        const glm::vec3 x = (1.0f - h.u - h.v) * v0 + h.u * v1 + h.v * v2;
        const float mag = std::max(std::max(std::abs(x.x), std::abs(x.y)), std::max(std::abs(x.z), 1e-3f));
        const float eps = 64.0f * mag * std::numeric_limits<float>::epsilon();

        Ray c = p; // (a)
        c.tmin = h.t + std::max(8.0f * std::numeric_limits<float>::epsilon() * h.t, eps / glm::length(p.d));
        out.push_back(c);
        if (from) from->push_back(h.prim);

        glm::vec3 d = randomUnit(r); // (b): leave on the incoming side
        if (glm::dot(d, n) < 0.2f) d = glm::normalize(d + (0.2f - glm::dot(d, n) + 0.3f) * n);
        Ray b;
        b.o = x;
        b.d = d;
        b.tmin = eps / glm::dot(d, n); // enough to clear the plane the point may be a few ulps behind
        out.push_back(b);
        if (from) from->push_back(h.prim);

        Ray o; // (c)
        o.o = x + eps * n;
        o.d = d;
        out.push_back(o);
        if (from) from->push_back(h.prim);
    }
    return out;
}

} // namespace grug::hard
