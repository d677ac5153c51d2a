// width_study: what numerical accuracy costs in hardware. For each fixed-point width N
// (build.grug.fixed_bits), grid size and group margin it builds the GrUG image, runs
// seeded rays through the functional GrUG traversal and compares every hit with the
// brute-force oracle, and separately walks the integer DDA against the float reference
// DDA over the whole grid. Beside the accuracy it reports the work per ray and a
// hardware-cost proxy (datapath widths, comparators, adders, table index width), so a
// width can be chosen by what it costs and what it breaks.
//
//   width_study --scene SPEC [--label NAME] [--bits 10,12,...] [--grids 8,64,512]
//               [--margins 1,8 | --margin M] [--rays N] [--seed S] [--examples K]
//               [--threads T] --csv OUT.csv
//
// One CSV row per (bits, grid, margin) with bits >= log2(grid); columns are described in
// docs/width-study.md. Rays (tmin 0, tmax inf), by class:
//   random       1/2: origins in the scene box grown by 20 %, directions uniform on the sphere;
//   adversarial  1/6: aimed at vertices, edge midpoints and edge points of random
//                triangles, a quarter of them axis-aligned;
//   plane/corner 1/6: built on each point's own grid: in a cell plane (one direction
//                component exactly zero), along a cell edge line (two zero), or through
//                a cell corner (class "corner");
//   grazing      1/6: almost parallel to a face of the grid, towards a vertex within 2
//                units of that face (grazingRays).
// Only random and adversarial rays are the same for every point, so their brute-force
// hits are computed once. Closest hits are compared with sameHit(); any-hit queries by
// hit/miss. Mismatched rays are printed to stderr as "mismatch:" lines in %.9g (at most
// --examples per point, and "dda-mismatch:", "dda-stray:", "dda-tail:" lines for the DDA)
// so that they can be replayed.
//
// The DDA comparison walks both DDAs over the whole grid from the traversal's own start
// point and reports, besides the count of rays whose cell sequences differ and the step
// difference, two distances in grid units: the stray (how far a point of the real ray
// in a skipped cell lies from every visited cell, while the quantised ray is inside the
// grid: the group margin must cover it) and the tail (how far the real ray runs inside
// the grid after the quantised ray has left it: nothing covers that).
//
// Not a Google Benchmark: it is linked with benchmark like every bench/ file, but
// measures accuracy, not time, and has its own main().
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "AtomicFile.h"
#include "BruteForce.h"
#include "Dda.h"
#include "FunctionalRun.h"
#include "GrugTraversal.h"
#include "Intersect.h"
#include "SceneSource.h"
#include "accel/GridSpace.h"
#include "geometry/Error.h"
#include "image/ImageBuilder.h"

namespace {

using grug::InputError;

// splitmix64: seedable and identical on every platform (no std:: distributions).
class SplitMix64 {
public:
    explicit SplitMix64(uint64_t seed) : m_state(seed) {}
    uint64_t next()
    {
        uint64_t z = (m_state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    float uniform() { return float(next() >> 40) * (1.0f / 16777216.0f); } // [0, 1), exact floats
    float range(float a, float b) { return a + (b - a) * uniform(); }
    uint32_t below(uint32_t n) { return uint32_t(next() % n); }

private:
    uint64_t m_state;
};

struct Options {
    std::string scene, label, csv;
    std::vector<int> bits{10, 12, 14, 16, 20, 24, 28, 32};
    std::vector<int> grids{8, 64, 512};
    std::vector<int> margins{1, 8};
    uint64_t rays = 5000, seed = 1, examples = 3;
    int threads = 1; // build threads: the study shares its cores, and the output does not depend on it
};

uint64_t parseUnsigned(const std::string& flag, const std::string& s)
{
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || s[0] == '-')
        throw InputError(flag + ": '" + s + "' is not a non-negative integer");
    return v;
}

std::vector<int> parseList(const std::string& flag, const std::string& s)
{
    std::vector<int> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(int(parseUnsigned(flag, item)));
    if (out.empty()) throw InputError(flag + ": empty list");
    return out;
}

void usage()
{
    std::cerr << "usage: width_study --scene SPEC [--label NAME] [--bits 10,12,14,16,20,24,28,32]\n"
                 "                   [--grids 8,64,512] [--margins 1,8 | --margin M] [--rays N] [--seed S]\n"
                 "                   [--examples K] [--threads T] --csv OUT.csv\n";
}

Options parseArgs(int argc, char** argv)
{
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "-h" || a == "--help") {
            usage();
            std::exit(0);
        }
        if (i + 1 >= argc) throw InputError(a + ": missing value (or unknown flag)");
        const std::string v = argv[++i];
        if (a == "--scene")
            o.scene = v;
        else if (a == "--label")
            o.label = v;
        else if (a == "--csv")
            o.csv = v;
        else if (a == "--bits")
            o.bits = parseList(a, v);
        else if (a == "--grids")
            o.grids = parseList(a, v);
        else if (a == "--margins")
            o.margins = parseList(a, v);
        else if (a == "--margin")
            o.margins = {int(parseUnsigned(a, v))};
        else if (a == "--rays")
            o.rays = parseUnsigned(a, v);
        else if (a == "--seed")
            o.seed = parseUnsigned(a, v);
        else if (a == "--examples")
            o.examples = parseUnsigned(a, v);
        else if (a == "--threads")
            o.threads = int(parseUnsigned(a, v));
        else
            throw InputError("unknown flag '" + a + "'");
    }
    if (o.scene.empty()) throw InputError("--scene is required");
    if (o.csv.empty()) throw InputError("--csv is required");
    if (o.rays < 4 || o.rays > 10000000) throw InputError("--rays: 4..10000000");
    for (int g : o.grids)
        if (g < 1 || (g & (g - 1)) != 0 || g > (1 << grug::kMaxGridLog2))
            throw InputError("--grids: " + std::to_string(g) + " is not a power of two in 1.." +
                             std::to_string(1 << grug::kMaxGridLog2));
    for (int b : o.bits)
        if (b < grug::kMinFixedBits || b > grug::kMaxFixedBits)
            throw InputError("--bits: " + std::to_string(b) + " is outside " + std::to_string(grug::kMinFixedBits) +
                             ".." + std::to_string(grug::kMaxFixedBits));
    for (int m : o.margins)
        if (m < 1) throw InputError("--margins: margins are at least 1 unit (0 would select the default, 8)");
    if (o.label.empty()) {
        o.label = o.scene;
        const size_t slash = o.label.find_last_of('/');
        if (slash != std::string::npos) o.label = o.label.substr(slash + 1);
    }
    return o;
}

int log2Exact(int v)
{
    int k = 0;
    while ((1 << k) < v) ++k;
    return k;
}

// Uniform on the sphere (Archimedes), so no direction is favoured.
glm::vec3 sphereDir(SplitMix64& r)
{
    const float z = 2.0f * r.uniform() - 1.0f;
    const float phi = 6.28318530717958647692f * r.uniform();
    const float s = std::sqrt(std::max(0.0f, 1.0f - z * z));
    glm::vec3 d{s * std::cos(phi), s * std::sin(phi), z};
    if (d == glm::vec3(0.0f)) d = {0.0f, 0.0f, 1.0f};
    return d;
}

glm::vec3 grownOrigin(SplitMix64& r, const grug::Aabb& b)
{
    const glm::vec3 e = b.extent();
    const glm::vec3 lo = b.lo - 0.2f * e, hi = b.hi + 0.2f * e;
    return {r.range(lo.x, hi.x), r.range(lo.y, hi.y), r.range(lo.z, hi.z)};
}

// Corner rays get their own class: a ray exactly through a cell corner is an exact tie
// that the integer DDA breaks by axis order and the float reference by rounding, so
// their walks may differ by which corner-touching cell is visited, whatever N is.
// Grazing rays run almost parallel to a face of the grid towards a vertex lying within a
// few units of that face: where the walk leaves the grid, a start-point error of a unit
// becomes an error of a unit divided by the slope along the ray (see grazingRays).
enum RayClass : uint8_t { kRandom, kAdversarial, kPlane, kCorner, kGrazing, kClassCount };
const char* const kClassNames[kClassCount] = {"random", "adversarial", "plane", "corner", "grazing"};

std::vector<grug::Ray> randomRays(const grug::Scene& s, size_t n, SplitMix64& r)
{
    const grug::Aabb b = s.bounds();
    std::vector<grug::Ray> rays(n);
    for (auto& ray : rays) {
        ray.o = grownOrigin(r, b);
        ray.d = sphereDir(r);
    }
    return rays;
}

// Aimed exactly at vertices and edges, where a traversal that drops a neighbouring
// cell or group would lose the hit to a triangle that only touches it.
std::vector<grug::Ray> adversarialRays(const grug::Scene& s, size_t n, SplitMix64& r)
{
    const grug::Aabb b = s.bounds();
    std::vector<grug::Ray> rays;
    rays.reserve(n);
    while (rays.size() < n && !s.triangles.empty()) {
        const glm::uvec3 tri = s.triangles[r.below(uint32_t(s.triangles.size()))];
        const glm::vec3 v0 = s.positions[tri[0]], v1 = s.positions[tri[1]], v2 = s.positions[tri[2]];
        glm::vec3 target;
        switch (r.below(3)) {
        case 0:
            target = r.below(3) == 0 ? v0 : (r.below(2) ? v1 : v2);
            break;
        case 1:
            target = 0.5f * (v0 + v1);
            break;
        default:
            target = v1 + r.uniform() * (v2 - v1);
            break;
        }
        grug::Ray ray;
        if (r.below(4) == 0) { // axis-aligned: direction components exactly zero
            const int a = int(r.below(3));
            ray.d = glm::vec3(0.0f);
            ray.d[a] = r.below(2) ? 1.0f : -1.0f;
            ray.o = target - ray.d * (b.extent()[a] + 1.0f);
        } else {
            ray.o = grownOrigin(r, b);
            ray.d = target - ray.o;
            if (ray.d == glm::vec3(0.0f)) ray.d = {0.0f, 0.0f, 1.0f};
        }
        rays.push_back(ray);
    }
    return rays;
}

// The float nearest the cell plane of the grid closest to x. Planes are exact doubles;
// most are exact floats too, and where they are not the ray still lies within rounding
// of the plane, which is just as adversarial for the DDA's tie rule.
float snapToPlane(const grug::GridSpace& g, int a, float x)
{
    const double rel = (double(x) - g.worldOfUnits(a, 0)) / g.cellSize(a);
    const int64_t c = std::max<int64_t>(0, std::min<int64_t>(int64_t(std::llround(rel)), int64_t(g.cells[a])));
    return float(g.cellPlane(a, c));
}

// Rays built on this grid's cell planes: in a plane (direction exactly 0 on that axis),
// along a cell edge line (two components 0), and through a cell corner (any direction).
std::vector<grug::Ray> planeRays(const grug::Scene& s, const grug::GridSpace& g, size_t n, SplitMix64& r,
                                 std::vector<uint8_t>& cls)
{
    const grug::Aabb b = s.bounds();
    std::vector<grug::Ray> rays;
    rays.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        grug::Ray ray;
        const glm::vec3 inside{r.range(b.lo.x, b.hi.x), r.range(b.lo.y, b.hi.y), r.range(b.lo.z, b.hi.z)};
        const int a = int(r.below(3));
        const int a2 = (a + 1 + int(r.below(2))) % 3;
        const uint32_t kind = r.below(4);
        cls.push_back(kind == 3 ? kCorner : kPlane);
        switch (kind) {
        case 0:
        case 1: // in a cell plane
            ray.o = grownOrigin(r, b);
            ray.o[a] = snapToPlane(g, a, inside[a]);
            ray.d = sphereDir(r);
            ray.d[a] = r.below(2) ? 0.0f : -0.0f;
            if (ray.d == glm::vec3(0.0f)) ray.d[(a + 1) % 3] = 1.0f;
            break;
        case 2: { // along a cell edge line
            ray.o = grownOrigin(r, b);
            ray.o[a] = snapToPlane(g, a, inside[a]);
            ray.o[a2] = snapToPlane(g, a2, inside[a2]);
            const int free = 3 - a - a2;
            ray.d = glm::vec3(0.0f);
            ray.d[free] = r.below(2) ? 1.0f : -1.0f;
            break;
        }
        default: { // through a cell corner, from anywhere
            glm::vec3 corner;
            for (int k = 0; k < 3; ++k) corner[k] = snapToPlane(g, k, inside[k]);
            ray.o = grownOrigin(r, b);
            ray.d = corner - ray.o;
            if (ray.d == glm::vec3(0.0f)) ray.d = {0.0f, 0.0f, 1.0f};
            break;
        }
        }
        rays.push_back(ray);
    }
    return rays;
}

// Rays towards vertices that lie within 2 units of a face of the grid, almost parallel to
// that face: the tangential part is a random unit vector in the face, the part towards
// the face a slope of 10^-7 .. 10^-1, and the origin lies 5 .. 50 % of the grid's extent
// back along the ray. Inside the grid a start point floored by up to one unit only
// shifts where each cell boundary is crossed; at the grid's face the integer walk may
// leave up to (1.5 units / slope) before the real ray does, and nothing is visited
// after that. These rays probe that tail. Where no vertex is that close to a face the
// class falls back to the nearest vertex of each face.
std::vector<grug::Ray> grazingRays(const grug::Scene& s, const grug::GridSpace& g, size_t n, SplitMix64& r)
{
    std::vector<grug::Ray> rays;
    if (s.positions.empty() || n == 0) return rays;
    const grug::AabbD wb = g.worldBox();
    struct Near {
        uint32_t vertex;
        int axis, side; // side 0: the lo face (the ray moves towards -axis), 1: the hi face
    };
    std::vector<Near> near;
    for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side) {
            const double face = side ? wb.hi[a] : wb.lo[a];
            uint32_t best = 0;
            double bestGap = std::numeric_limits<double>::infinity();
            for (uint32_t v = 0; v < s.positions.size(); ++v) {
                const double gap = std::abs(double(s.positions[v][a]) - face) / g.unit(a);
                if (gap <= 2.0) near.push_back({v, a, side});
                if (gap < bestGap) {
                    bestGap = gap;
                    best = v;
                }
            }
            // The bounding face the scene touches always has a vertex on it; a face the
            // scene does not reach (the extent is rounded up) still gets its nearest vertex.
            if (bestGap > 2.0) near.push_back({best, a, side});
        }
    double extent = 0.0;
    for (int a = 0; a < 3; ++a) extent = std::max(extent, wb.hi[a] - wb.lo[a]);
    for (size_t i = 0; i < n; ++i) {
        const Near& t = near[r.below(uint32_t(near.size()))];
        const glm::vec3 v = s.positions[t.vertex];
        const int b = (t.axis + 1) % 3, c = (t.axis + 2) % 3;
        const float phi = 6.28318530717958647692f * r.uniform();
        const float slope = std::pow(10.0f, r.range(-7.0f, -1.0f));
        grug::Ray ray;
        ray.d[b] = std::cos(phi);
        ray.d[c] = std::sin(phi);
        ray.d[t.axis] = t.side ? slope : -slope;
        const float back = float(extent) * r.range(0.05f, 0.5f);
        ray.o = v - back * ray.d;
        rays.push_back(ray);
    }
    return rays;
}

// The start point as GrugTraversal computes it (GrugTraversal.cpp: the origin at tmin,
// or the entry into the grid with the entry axis set exactly on the face), unquantised.
void startPoint(const grug::GridSpace& g, const grug::Ray& ray, double p[3])
{
    const grug::AabbD wb = g.worldBox();
    int entryAxis = -1;
    double entryT = double(ray.tmin);
    for (int a = 0; a < 3; ++a) {
        if (ray.d[a] == 0.0f) continue;
        const double face = ray.d[a] > 0.0f ? wb.lo[a] : wb.hi[a];
        const double s = (face - double(ray.o[a])) / double(ray.d[a]);
        if (s > entryT) {
            entryT = s;
            entryAxis = a;
        }
    }
    for (int a = 0; a < 3; ++a) p[a] = double(ray.o[a]) + entryT * double(ray.d[a]);
    if (entryAxis >= 0) p[entryAxis] = ray.d[entryAxis] > 0.0f ? wb.lo[entryAxis] : wb.hi[entryAxis];
}

struct Cell {
    int64_t c[3];
    bool operator==(const Cell& o) const { return c[0] == o.c[0] && c[1] == o.c[1] && c[2] == o.c[2]; }
};

// Where the integer walk left the grid: the axis of the last step and the boundary
// crossed, in grid units.
struct IntExit {
    int axis = -1;
    int64_t planeUnits = 0;
};

// Both walks run from the start cell until they leave the grid; the guard only stops a
// walk that could never end (it cannot: every step moves one cell along its axis).
IntExit walkInteger(const grug::GridSpace& g, const uint32_t q[3], const float d[3], std::vector<Cell>& out)
{
    out.clear();
    grug::IntegerDda dda;
    dda.init(g, q, d);
    const uint32_t n = g.maxCellsPerAxis();
    out.push_back({{dda.cell()[0], dda.cell()[1], dda.cell()[2]}});
    IntExit e;
    for (uint64_t guard = 0; guard < 4ull * n + 8; ++guard) {
        const int a = dda.step();
        if (a < 0) break;
        if (dda.cell()[a] >= g.cells[a]) { // unsigned wrap: a step below 0 is huge
            e.axis = a;
            e.planeUnits = dda.cell()[a] == g.cells[a] ? int64_t(g.cells[a]) << g.cellShift() : 0;
            break;
        }
        out.push_back({{dda.cell()[0], dda.cell()[1], dda.cell()[2]}});
    }
    return e;
}

// tExit[i] receives the parameter at which the real ray leaves cell i.
void walkFloat(const grug::GridSpace& g, const double p[3], const float d[3], std::vector<Cell>& out,
               std::vector<double>& tExit)
{
    out.clear();
    tExit.clear();
    grug::FloatDda dda;
    dda.init(g, p, d);
    const int64_t n = g.maxCellsPerAxis();
    out.push_back({{dda.cell()[0], dda.cell()[1], dda.cell()[2]}});
    for (uint64_t guard = 0; guard < 4ull * uint64_t(n) + 8; ++guard) {
        tExit.push_back(dda.tNext());
        const int a = dda.step();
        if (a < 0 || dda.cell()[a] < 0 || dda.cell()[a] >= int64_t(g.cells[a])) break;
        out.push_back({{dda.cell()[0], dda.cell()[1], dda.cell()[2]}});
    }
    tExit.resize(out.size(), tExit.empty() ? 0.0 : tExit.back());
}

// The ray in grid units: x(t) = rel + t * du (real ray, from the start point p).
struct UnitRay {
    double rel[3], du[3];
    UnitRay(const grug::GridSpace& g, const double p[3], const float d[3])
    {
        for (int a = 0; a < 3; ++a) {
            rel[a] = (p[a] - g.worldOfUnits(a, 0)) / g.unit(a); // exact scalings by powers of two
            du[a] = double(d[a]) / g.unit(a);
        }
    }
    double speed() const { return std::max(std::abs(du[0]), std::max(std::abs(du[1]), std::abs(du[2]))); }
};

// The real-ray parameter at which the quantised ray (start q, direction D of
// quantiseDirection) crosses the integer walk's exit boundary. D is the real direction
// in units per t scaled by s = (2^N - 1) / (2^N * max_a |d_a 2^-exp_a|), so a quantised
// parameter tau corresponds to real t = tau * s.
double quantisedExitT(const grug::GridSpace& g, const uint32_t q[3], const float d[3], const IntExit& e)
{
    int64_t dq[3];
    grug::quantiseDirection(g, d, dq);
    double maxAbs = 0.0;
    for (int a = 0; a < 3; ++a) maxAbs = std::max(maxAbs, std::abs(std::ldexp(double(d[a]), -g.exp[a])));
    if (e.axis < 0 || dq[e.axis] == 0 || maxAbs == 0.0) return 0.0;
    const double tau = double(e.planeUnits - int64_t(q[e.axis])) / double(dq[e.axis]);
    return tau * (std::ldexp(1.0, g.bits) - 1.0) / (std::ldexp(1.0, g.bits) * maxAbs);
}

uint32_t packCell(const Cell& c)
{
    return uint32_t(c.c[0] << 20 | c.c[1] << 10 | c.c[2]);
} // cells < 1024

// The margin this ray needs inside the grid: the largest L-infinity distance, in grid
// units, from a point of the real ray inside a cell the integer walk skips to the
// nearest cell the integer walk visits, over real-ray parameters up to tCut (where the
// quantised ray leaves the grid: beyond it lies the tail, measured separately). Groups
// are unions of cells, so this bounds the distance to the nearest visited group's box
// from above: a group margin at least this large keeps every triangle the real ray meets
// there in some visited group's list. Sampled at 9 points per skipped cell; integer
// cells are searched near the same walk position first.
double strayUnits(const grug::GridSpace& g, const UnitRay& u, const std::vector<Cell>& ci, const std::vector<Cell>& cf,
                  const std::vector<double>& tExit, double tCut, std::vector<uint32_t>& sortedInt)
{
    sortedInt.clear();
    for (const Cell& c : ci) sortedInt.push_back(packCell(c));
    std::sort(sortedInt.begin(), sortedInt.end());
    const double cellUnits = double(g.unitsPerCell());
    auto distToCell = [&](const double x[3], const Cell& c) {
        double m = 0.0;
        for (int a = 0; a < 3; ++a) {
            const double lo = double(c.c[a]) * cellUnits, hi = lo + cellUnits;
            m = std::max(m, std::max(lo - x[a], x[a] - hi));
        }
        return m;
    };
    double worst = 0.0;
    const int64_t window = 16 + std::abs(int64_t(ci.size()) - int64_t(cf.size()));
    for (size_t i = 0; i < cf.size(); ++i) {
        if (std::binary_search(sortedInt.begin(), sortedInt.end(), packCell(cf[i]))) continue;
        // A start point just outside the grid (the float clip is widened) can give the
        // first cell a negative exit parameter: the ray spends no length inside it.
        const double t0 = i == 0 ? 0.0 : tExit[i - 1], t1 = std::max(t0, tExit[i]);
        for (int s = 0; s <= 8; ++s) {
            const double t = t0 + (t1 - t0) * double(s) / 8.0;
            if (t > tCut) break;
            const double x[3] = {u.rel[0] + t * u.du[0], u.rel[1] + t * u.du[1], u.rel[2] + t * u.du[2]};
            double best = std::numeric_limits<double>::infinity();
            const size_t lo = size_t(std::max<int64_t>(0, int64_t(i) - window));
            const size_t hi = std::min(ci.size(), i + size_t(window) + 1);
            for (size_t j = lo; j < hi; ++j) best = std::min(best, distToCell(x, ci[j]));
            if (best > 4.0) // far from the window: search the whole walk before believing it
                for (const Cell& c : ci) best = std::min(best, distToCell(x, c));
            worst = std::max(worst, best);
        }
    }
    return worst;
}

std::string rayText(const grug::Ray& r);
std::string fmt(double v);

std::string cellText(const std::vector<Cell>& cells, size_t k)
{
    if (k >= cells.size()) return "(left the grid)";
    const Cell& c = cells[k];
    return "(" + std::to_string(c.c[0]) + "," + std::to_string(c.c[1]) + "," + std::to_string(c.c[2]) + ")";
}

struct DdaResult {
    uint64_t rays = 0, mismatchRays = 0, startMismatch = 0;
    uint64_t startOutside = 0; // walks started from a point just outside the grid (no stray or tail)
    uint64_t mismatchByClass[kClassCount] = {};
    uint64_t intSteps = 0, floatSteps = 0;
    int64_t extraSteps = 0;
    uint64_t maxAbsExtra = 0;
    double maxStray = 0.0;   // units inside the grid (strayUnits)
    uint64_t strayOver1 = 0; // rays whose walk needs a margin above 1 unit
    double maxTail = 0.0;    // units the real ray runs inside the grid after the quantised ray left
    uint64_t tailOver8 = 0;  // rays whose tail is longer than the default margin
    size_t worstStrayRay = 0, worstTailRay = 0;
};

// Walks the integer DDA from the kernel's own quantised start (GrugTraversal::startUnits,
// so the study measures exactly what the traversal walks) against the float reference on
// the unquantised ray. Rays that miss the grid start no walk and are not counted.
DdaResult compareDda(const grug::MemoryImage& img, const std::vector<grug::Ray>& rays, const std::vector<uint8_t>& cls,
                     const std::string& tag, uint64_t examples)
{
    DdaResult r;
    const grug::GridSpace g = img.constants.grid();
    auto kernel = grug::makeKernel(grug::Scheme::Grug, img);
    auto* grugKernel = dynamic_cast<grug::GrugTraversal*>(kernel.get());
    GRUG_CHECK(grugKernel, "the GrUG kernel is not a GrugTraversal");
    std::vector<Cell> ci, cf;
    std::vector<double> tExit;
    std::vector<uint32_t> scratch;
    for (size_t i = 0; i < rays.size(); ++i) {
        const grug::Ray& ray = rays[i];
        kernel->start(ray, grug::Query::Closest);
        if (kernel->done()) continue; // missed the grid: no table lookup, no DDA
        const uint32_t* q = grugKernel->startUnits();
        double p[3];
        startPoint(g, ray, p);
        // Our copy of the start-point rule must agree with the kernel's, or the float
        // reference would be walked from a different point.
        if (g.quantize(0, p[0]) != q[0] || g.quantize(1, p[1]) != q[1] || g.quantize(2, p[2]) != q[2])
            ++r.startMismatch;
        const float d[3] = {ray.d.x, ray.d.y, ray.d.z};
        const IntExit ie = walkInteger(g, q, d, ci);
        walkFloat(g, p, d, cf, tExit);
        ++r.rays;
        const UnitRay u(g, p, d);
        // The float clip is widened, so a ray passing just outside the grid may start a
        // walk from a point outside it; the real ray is in no cell, so it needs no margin.
        bool outside = false;
        for (int a = 0; a < 3; ++a) outside |= u.rel[a] < 0.0 || u.rel[a] > std::ldexp(1.0, g.bits);
        if (outside) ++r.startOutside;
        const double tq = outside ? std::numeric_limits<double>::infinity() : quantisedExitT(g, q, d, ie);
        const double tail = outside ? 0.0 : std::max(0.0, tExit.back() - tq) * u.speed();
        if (tail > r.maxTail) {
            r.maxTail = tail;
            r.worstTailRay = i;
        }
        if (tail > double(grug::kDefaultMarginUnits)) ++r.tailOver8;
        if (ci != cf) {
            const double stray = outside ? 0.0 : strayUnits(g, u, ci, cf, tExit, tq, scratch);
            if (stray > r.maxStray) {
                r.maxStray = stray;
                r.worstStrayRay = i;
            }
            if (stray > 1.0) ++r.strayOver1;
            ++r.mismatchRays;
            ++r.mismatchByClass[cls[i]];
            if (r.mismatchRays <= examples) {
                size_t k = 0;
                while (k < ci.size() && k < cf.size() && ci[k] == cf[k]) ++k;
                std::cerr << "dda-mismatch: " << tag << " class=" << kClassNames[cls[i]] << " ray " << rayText(ray)
                          << " q=(" << q[0] << "," << q[1] << "," << q[2] << ") differ at step " << k << ": int "
                          << cellText(ci, k) << " float " << cellText(cf, k) << "\n";
            }
        }
        // Steps taken = cells walked minus the start cell.
        r.intSteps += ci.size() - 1;
        r.floatSteps += cf.size() - 1;
        const int64_t extra = int64_t(ci.size()) - int64_t(cf.size());
        r.extraSteps += extra;
        r.maxAbsExtra = std::max<uint64_t>(r.maxAbsExtra, uint64_t(extra < 0 ? -extra : extra));
    }
    if (examples > 0 && r.maxStray > 0.0)
        std::cerr << "dda-stray: " << tag << " worst " << fmt(r.maxStray)
                  << " units, class=" << kClassNames[cls[r.worstStrayRay]] << " ray " << rayText(rays[r.worstStrayRay])
                  << "\n";
    if (examples > 0 && r.maxTail > 0.0)
        std::cerr << "dda-tail: " << tag << " worst " << fmt(r.maxTail)
                  << " units, class=" << kClassNames[cls[r.worstTailRay]] << " ray " << rayText(rays[r.worstTailRay])
                  << "\n";
    return r;
}

double nowSeconds()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string fmt(double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string rayText(const grug::Ray& r)
{
    char buf[256];
    std::snprintf(buf, sizeof buf, "o=(%.9g,%.9g,%.9g) d=(%.9g,%.9g,%.9g) tmin=%.9g tmax=%.9g", double(r.o.x),
                  double(r.o.y), double(r.o.z), double(r.d.x), double(r.d.y), double(r.d.z), double(r.tmin),
                  double(r.tmax));
    return buf;
}

std::string hitText(const grug::Hit& h)
{
    char buf[96];
    if (!h.valid()) return "miss";
    std::snprintf(buf, sizeof buf, "prim %d t=%.9g", h.prim, double(h.t));
    return buf;
}

const char* const kCsvHeader =
    "scene,triangles,bits,grid,log2_grid,margin,margin_cells,rays,rays_in_grid,"
    "mismatches,mismatch_random,mismatch_adversarial,mismatch_plane,mismatch_corner,mismatch_grazing,"
    "anyhit_mismatches,"
    "kd_mismatches,dda_rays,dda_mismatch_rays,dda_mismatch_random,dda_mismatch_adversarial,dda_mismatch_plane,"
    "dda_mismatch_corner,dda_mismatch_grazing,"
    "dda_start_disagree,dda_start_outside,dda_int_steps,dda_float_steps,"
    "dda_extra_steps,dda_extra_steps_mean,dda_extra_steps_max_abs,dda_max_stray_units,dda_stray_over_1,"
    "dda_max_tail_units,dda_tail_over_8,"
    "groups_per_ray,hash_lookups_per_ray,dda_steps_per_ray,trav_reads_per_ray,reads_per_ray,"
    "tri_tests_per_ray,kd_trav_reads_per_ray,kd_reads_per_ray,"
    "groups,mean_tris_per_group,table_bytes,grug_bytes,"
    "pos_bits,dir_bits,acc_bits,cmp_count,cmp_bits,add_count,add_bits,index_bits,datapath_bits,"
    "build_s,run_s\n";

constexpr size_t countColumns(const char* h)
{
    return *h == '\0' ? 0 : (*h == ',' ? 1 : 0) + countColumns(h + 1);
}
const size_t kCsvColumns = countColumns(kCsvHeader) + 1;

int run(const Options& o)
{
    const grug::Scene scene = grug::loadSceneSpec(o.scene);
    scene.validate(o.scene);
    const uint64_t tris = scene.triangleCount();
    std::cerr << "width_study: " << o.label << ": " << tris << " triangles, " << o.rays << " rays per point\n";

    // The rays every point shares (random and adversarial), and their oracle hits.
    SplitMix64 rng(o.seed);
    const size_t nRandom = size_t(o.rays / 2), nAdv = size_t(o.rays / 6), nGrazing = size_t(o.rays / 6);
    const size_t nPlane = size_t(o.rays) - nRandom - nAdv - nGrazing;
    std::vector<grug::Ray> shared = randomRays(scene, nRandom, rng);
    {
        const std::vector<grug::Ray> adv = adversarialRays(scene, nAdv, rng);
        shared.insert(shared.end(), adv.begin(), adv.end());
    }
    std::vector<uint8_t> sharedClass(nRandom, kRandom);
    sharedClass.resize(shared.size(), kAdversarial);
    std::vector<grug::Hit> sharedBrute;
    sharedBrute.reserve(shared.size());
    for (const auto& r : shared) sharedBrute.push_back(grug::bruteForce(scene, r, grug::Query::Closest));

    // The kd baseline is independent of the GrUG parameters: one image for every point.
    grug::ImageBuildParams kdParams;
    kdParams.buildGrug = false;
    kdParams.kd.threads = o.threads;
    const grug::MemoryImage kdImage = grug::buildImage(scene, kdParams);

    std::string csv = kCsvHeader;
    for (int grid : o.grids) {
        const int k = log2Exact(grid);
        for (int bits : o.bits) {
            if (bits < k) continue; // a cell must be at least one unit
            // The plane rays are built on this point's own grid, so fit it as the builder does.
            const grug::GridSpace g = grug::GridSpace::fit(scene.bounds(), k, bits);
            SplitMix64 prng(o.seed ^ (uint64_t(bits) << 32) ^ (uint64_t(k) << 48) ^ 0x5eedull);
            std::vector<grug::Ray> rays = shared;
            std::vector<uint8_t> cls = sharedClass;
            std::vector<grug::Hit> brute = sharedBrute;
            for (const auto& r : planeRays(scene, g, nPlane, prng, cls)) {
                rays.push_back(r);
                brute.push_back(grug::bruteForce(scene, r, grug::Query::Closest));
            }
            for (const auto& r : grazingRays(scene, g, nGrazing, prng)) {
                rays.push_back(r);
                cls.push_back(kGrazing);
                brute.push_back(grug::bruteForce(scene, r, grug::Query::Closest));
            }
            std::vector<grug::Hit> kdHits;
            const grug::SchemeStats kd =
                grug::runFunctional(kdImage, grug::Scheme::Kd, rays, grug::Query::Closest, &kdHits);
            uint64_t kdMismatch = 0;
            for (size_t i = 0; i < rays.size(); ++i) kdMismatch += grug::sameHit(kdHits[i], brute[i]) ? 0 : 1;

            std::optional<DdaResult> ddaOnce;
            for (int margin : o.margins) {
                grug::ImageBuildParams p;
                p.buildKd = false; // the kd baseline above serves every point
                p.grug.log2Cells = k;
                p.grug.fixedBits = bits;
                p.grug.marginUnits = uint32_t(margin);
                p.grug.subtree.threads = o.threads;
                const double tb = nowSeconds();
                const grug::MemoryImage img = grug::buildImage(scene, p);
                const double buildS = nowSeconds() - tb;
                const grug::GridSpace ig = img.constants.grid();
                GRUG_CHECK(ig.exp[0] == g.exp[0] && ig.originUnits[2] == g.originUnits[2],
                           "the image's grid differs from GridSpace::fit");

                const double tr = nowSeconds();
                std::vector<grug::Hit> hits, anyHits;
                const grug::SchemeStats st =
                    grug::runFunctional(img, grug::Scheme::Grug, rays, grug::Query::Closest, &hits);
                grug::runFunctional(img, grug::Scheme::Grug, rays, grug::Query::Any, &anyHits);
                uint64_t mism[kClassCount] = {}, anyMism = 0, inGrid = 0, shown = 0;
                for (size_t i = 0; i < rays.size(); ++i) {
                    inGrid += st.readsPerRay[i] > 0 ? 1 : 0;
                    if (anyHits[i].valid() != brute[i].valid()) ++anyMism;
                    if (grug::sameHit(hits[i], brute[i])) continue;
                    ++mism[cls[i]];
                    if (shown++ < o.examples)
                        std::cerr << "mismatch: " << o.label << " bits=" << bits << " grid=" << grid
                                  << " margin=" << margin << " class=" << kClassNames[cls[i]] << " ray "
                                  << rayText(rays[i]) << " grug " << hitText(hits[i]) << " brute " << hitText(brute[i])
                                  << "\n";
                }
                // The DDA does not depend on the margin: walk it once per (bits, grid).
                if (!ddaOnce)
                    ddaOnce = compareDda(img, rays, cls,
                                         o.label + " bits=" + std::to_string(bits) + " grid=" + std::to_string(grid),
                                         o.examples);
                const DdaResult& dda = *ddaOnce;
                const double runS = nowSeconds() - tr;

                const double nr = double(rays.size());
                uint64_t grugBytes = 0;
                for (grug::Region rg : {grug::Region::GrugNodes, grug::Region::GrugLeafLists, grug::Region::GrugRecords,
                                        grug::Region::HashTable})
                    grugBytes += img.size(rg);
                const uint64_t tableBytes = img.size(grug::Region::HashTable);
                const auto& gb = img.manifest["grug_build"];
                // Hardware proxy (Dda.h): positions and direction N bits; tmax/delta
                // accumulators N + 2N bits; per step a 3-way minimum of tmax (2
                // comparators of 3N bits) and 3 accumulator adders of 3N bits; the hash
                // concatenates the top k bits of each axis. datapath_bits sums the
                // registers (3 positions, 3 directions, 3 tmax, 3 delta) and the
                // comparator and adder widths: 39N, a first-order area proxy.
                const int pos = bits, dir = bits, acc = 3 * bits, cmpN = 2, addN = 3, idx = 3 * k;
                const int datapath = 3 * pos + 3 * dir + 6 * acc + cmpN * acc + addN * acc;
                const uint64_t mismatches = mism[0] + mism[1] + mism[2] + mism[3] + mism[4];
                // One field per header column, in order (checked below).
                auto u = [](uint64_t v) { return std::to_string(v); };
                const std::vector<std::string> f = {o.label,
                                                    u(tris),
                                                    u(uint64_t(bits)),
                                                    u(uint64_t(grid)),
                                                    u(uint64_t(k)),
                                                    u(uint64_t(margin)),
                                                    fmt(double(margin) / double(ig.unitsPerCell())),
                                                    u(rays.size()),
                                                    u(inGrid),
                                                    u(mismatches),
                                                    u(mism[kRandom]),
                                                    u(mism[kAdversarial]),
                                                    u(mism[kPlane]),
                                                    u(mism[kCorner]),
                                                    u(mism[kGrazing]),
                                                    u(anyMism),
                                                    u(kdMismatch),
                                                    u(dda.rays),
                                                    u(dda.mismatchRays),
                                                    u(dda.mismatchByClass[kRandom]),
                                                    u(dda.mismatchByClass[kAdversarial]),
                                                    u(dda.mismatchByClass[kPlane]),
                                                    u(dda.mismatchByClass[kCorner]),
                                                    u(dda.mismatchByClass[kGrazing]),
                                                    u(dda.startMismatch),
                                                    u(dda.startOutside),
                                                    u(dda.intSteps),
                                                    u(dda.floatSteps),
                                                    std::to_string(dda.extraSteps),
                                                    fmt(dda.rays ? double(dda.extraSteps) / double(dda.rays) : 0.0),
                                                    u(dda.maxAbsExtra),
                                                    fmt(dda.maxStray),
                                                    u(dda.strayOver1),
                                                    fmt(dda.maxTail),
                                                    u(dda.tailOver8),
                                                    fmt(double(st.ops.groupsVisited) / nr),
                                                    fmt(double(st.ops.hashLookups) / nr),
                                                    fmt(double(st.ops.ddaSteps) / nr),
                                                    fmt(double(st.traversalReads()) / nr),
                                                    fmt(double(st.totalReads()) / nr),
                                                    fmt(double(st.ops.triTests) / nr),
                                                    fmt(double(kd.traversalReads()) / nr),
                                                    fmt(double(kd.totalReads()) / nr),
                                                    u(gb.value("groups", uint64_t(0))),
                                                    fmt(gb.value("mean_triangles_per_group", 0.0)),
                                                    u(tableBytes),
                                                    u(grugBytes),
                                                    u(uint64_t(pos)),
                                                    u(uint64_t(dir)),
                                                    u(uint64_t(acc)),
                                                    u(uint64_t(cmpN)),
                                                    u(uint64_t(cmpN * acc)),
                                                    u(uint64_t(addN)),
                                                    u(uint64_t(addN * acc)),
                                                    u(uint64_t(idx)),
                                                    u(uint64_t(datapath)),
                                                    fmt(buildS),
                                                    fmt(runS)};
                GRUG_CHECK(f.size() == kCsvColumns,
                           "CSV row has " << f.size() << " fields for " << kCsvColumns << " columns");
                for (size_t i = 0; i < f.size(); ++i) csv += f[i] + (i + 1 < f.size() ? "," : "\n");
                std::cerr << "width_study: " << o.label << " bits=" << bits << " grid=" << grid << " margin=" << margin
                          << ": mismatches " << mismatches << " (any-hit " << anyMism << "), dda " << dda.mismatchRays
                          << "/" << dda.rays << " (max stray " << fmt(dda.maxStray) << " units, tail "
                          << fmt(dda.maxTail) << "), build " << fmt(buildS) << " s, run " << fmt(runS) << " s\n";
            }
        }
    }
    grug::writeFileAtomic(o.csv, csv);
    return 0;
}

} // namespace

int main(int argc, char** argv)
{
    try {
        return run(parseArgs(argc, argv));
    } catch (const grug::InputError& e) {
        std::cerr << "width_study: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "width_study: " << e.what() << "\n";
        return 70;
    }
}
