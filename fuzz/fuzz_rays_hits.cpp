// libFuzzer target: kd and GrUG traversal against the brute-force oracle.
//
// The input bytes are decoded (Decoder below; short inputs read as zeros) into a small
// scene (3..64 vertices, 1..64 triangles indexing them, so edges and vertices are
// shared), build parameters (1..16 cells per axis, 8..32 fixed-point bits, each
// threshold criterion) and 1..8 rays. Coordinates come from a palette of small exact
// values (grid-like, so triangles share planes, edges and vertices with the cells) or
// from raw float bits made finite: huge, denormal and negative-zero values all occur.
// Ray components are raw float bits as they are (NaN and infinities included), small
// palette values, or aimed exactly at a vertex or edge point of the scene.
//
// Checked for every ray: closest hits of kd and GrUG equal bruteForce (sameHit: same
// triangle and the same t), and any-hit queries agree with it on hit or miss. An
// InputError from the build (e.g. a scene too far from the origin for N bits) is an
// accepted outcome. On a mismatch the scene and the ray are printed in %.9g and the
// target aborts, so libFuzzer saves the input.
//
// GRUG_FUZZ_SKIP_KNOWN=inf,subnormal,tail,far,tiny skips findings already reported
// (fuzz/README.md), so that a long run looks for new ones. Fixed in 0b61906, kept for
// older trees:
//   inf        a hit with a non-finite t on either side (intersectTriangle accepted
//              t = inf when its determinant was subnormal);
//   subnormal  a mismatch on a ray with a subnormal direction component (1/d overflowed
//              to infinity in the box and plane distances);
//   tail       a GrUG mismatch whose brute-force hit lies within 2 grid units of the
//              grid's boundary (the quantised ray left the grid before the real ray).
// Fixed in this session's commits (F5: canonical ray; F6: signed sub-float edge
// functions; F7: absolute slack in box clips), kept for older trees:
//   tiny       a mismatch when the ray origin or any vertex has a subnormal coordinate.
// Outside the contract (fuzz/README.md, "Far origins"):
//   far        a mismatch on a ray whose origin is more than 2^20 times the scene's
//              coordinate scale away: the triangle test's own error (an ulp of |o|)
//              is then larger than the grid's margin, and brute force reports hits
//              the real ray misses.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "BruteForce.h"
#include "FunctionalRun.h"
#include "accel/GridSpace.h"
#include "geometry/Error.h"
#include "geometry/Scene.h"
#include "image/ImageBuilder.h"

namespace {

class Decoder {
public:
    Decoder(const uint8_t* d, size_t n) : m_d(d), m_n(n) {}
    uint8_t byte() { return m_i < m_n ? m_d[m_i++] : 0; }
    uint32_t u32()
    {
        uint32_t v = 0;
        for (int k = 0; k < 4; ++k) v |= uint32_t(byte()) << (8 * k);
        return v;
    }
    float rawFloat()
    {
        const uint32_t b = u32();
        float f;
        std::memcpy(&f, &b, 4);
        return f;
    }
    // A scene coordinate: mostly small exact values (multiples of 1/8 in [-16, 16)), so
    // that triangles and cell planes coincide; sometimes special values or raw bits.
    float coord()
    {
        const uint8_t sel = byte();
        if (sel < 160) return float(int8_t(byte())) / 8.0f;
        if (sel < 176) {
            static const float special[] = {0.0f,  -0.0f,    1e-45f, -1e-45f, 1.17549435e-38f, 1e-30f,
                                            1e30f, -1e30f,   3e38f,  -3e38f,  16777216.0f,     16777217.0f,
                                            0.1f,  1.0f / 3, 1e-7f,  65536.0f};
            return special[byte() % 16];
        }
        float f = rawFloat();
        if (!std::isfinite(f)) f = std::copysign(3.40282347e38f, f); // the scene must be finite
        return f;
    }
    bool exhausted() const { return m_i >= m_n; }

private:
    const uint8_t* m_d;
    size_t m_n, m_i = 0;
};

void printScene(const grug::Scene& s)
{
    std::fprintf(stderr, "scene: %zu vertices, %zu triangles\n", s.positions.size(), s.triangles.size());
    for (size_t i = 0; i < s.triangles.size(); ++i) {
        std::fprintf(stderr, "  tri %zu:", i);
        for (int k = 0; k < 3; ++k) {
            const glm::vec3 p = s.positions[s.triangles[i][k]];
            std::fprintf(stderr, " (%.9g, %.9g, %.9g)", double(p.x), double(p.y), double(p.z));
        }
        std::fprintf(stderr, "\n");
    }
}

void printRay(const grug::Ray& r)
{
    std::fprintf(stderr, "ray: o=(%.9g, %.9g, %.9g) d=(%.9g, %.9g, %.9g) tmin=%.9g tmax=%.9g\n", double(r.o.x),
                 double(r.o.y), double(r.o.z), double(r.d.x), double(r.d.y), double(r.d.z), double(r.tmin),
                 double(r.tmax));
}

void printHit(const char* who, const grug::Hit& h)
{
    std::fprintf(stderr, "  %s: prim %d t=%.9g u=%.9g v=%.9g\n", who, h.prim, double(h.t), double(h.u), double(h.v));
}

bool skipKnown(const char* what)
{
    const char* e = std::getenv("GRUG_FUZZ_SKIP_KNOWN");
    return e && std::strstr(e, what);
}

bool hasSubnormal(const glm::vec3& d)
{
    for (int a = 0; a < 3; ++a)
        if (std::fpclassify(d[a]) == FP_SUBNORMAL) return true;
    return false;
}

bool farOrigin(const grug::Scene& s, const grug::Ray& r)
{
    const grug::Aabb b = s.bounds();
    float scale = 0.0f, o = 0.0f;
    for (int a = 0; a < 3; ++a) {
        scale = std::max(scale, std::max(std::abs(b.lo[a]), std::abs(b.hi[a])));
        o = std::max(o, std::abs(r.o[a]));
    }
    return double(o) > std::ldexp(double(scale), 20);
}

bool tinyCoordinates(const grug::Scene& s, const grug::Ray& r)
{
    auto sub = [](float x) { return std::fpclassify(x) == FP_SUBNORMAL; };
    for (int a = 0; a < 3; ++a)
        if (sub(r.o[a])) return true;
    for (const glm::vec3& p : s.positions)
        if (sub(p.x) || sub(p.y) || sub(p.z)) return true;
    return false;
}

// Known finding "tail": the brute-force hit is within 2 grid units of a face of the grid.
bool nearGridFace(const grug::GridSpace& g, const grug::Ray& r, const grug::Hit& h)
{
    if (!h.valid()) return false;
    const grug::AabbD b = g.worldBox();
    for (int a = 0; a < 3; ++a) {
        const double x = double(r.o[a]) + double(h.t) * double(r.d[a]);
        if (std::min(std::abs(x - b.lo[a]), std::abs(b.hi[a] - x)) <= 2.0 * g.unit(a)) return true;
    }
    return false;
}

} // namespace

// ASan's defaults for this target (ASAN_OPTIONS, parsed after these, still overrides
// them). ASan records the allocation and the free stack of every heap block, up to
// malloc_context_size frames (default 30), in its stack depot, which is append-only: it
// is never freed during the process. The builders recurse through two call sites per
// node (KdSubtree.cpp Builder::build: below/above; GrugBuilder.cpp node: left/right, and
// every GrUG group runs a kd build), so a 30-frame stack of an allocation inside the
// recursion encodes the node's path from the root, and nearly every new tree shape adds
// new stacks: one pass over a 1096-input corpus left 1.37 M stacks (325 MB) in the depot,
// and a libFuzzer run grew ~150-200 KB per execution until the 2 GB RSS limit. 12 frames
// still show the allocating function and its callers a few levels up (the stack of the
// bad access itself is always complete) and keep the depot at a few MB.
extern "C" const char* __asan_default_options()
{
    return "malloc_context_size=12";
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    Decoder in(data, size);

    grug::ImageBuildParams p;
    p.grug.log2Cells = in.byte() % 5; // 1..16 cells per axis
    p.grug.fixedBits = 8 + in.byte() % 25;
    if (p.grug.fixedBits < p.grug.log2Cells) p.grug.fixedBits = p.grug.log2Cells;
    const uint8_t th = in.byte();
    p.grug.threshold = grug::Threshold(th % 4);
    p.grug.thresholdValue = 1 + (th >> 2) % 8;
    // One build thread: the output does not depend on it, and the fuzzer stays on one core.
    p.kd.threads = 1;
    p.grug.subtree.threads = 1;

    grug::Scene s;
    s.name = "fuzz";
    s.materials.resize(1);
    const uint32_t nv = 3 + in.byte() % 62;
    for (uint32_t i = 0; i < nv; ++i) s.positions.push_back({in.coord(), in.coord(), in.coord()});
    const uint32_t nt = 1 + in.byte() % 64;
    for (uint32_t i = 0; i < nt; ++i) {
        s.triangles.push_back({in.byte() % nv, in.byte() % nv, in.byte() % nv});
        s.triMaterial.push_back(0);
    }

    std::vector<grug::Ray> rays;
    const uint32_t nr = 1 + in.byte() % 8;
    for (uint32_t i = 0; i < nr; ++i) {
        grug::Ray r;
        const uint8_t mode = in.byte();
        for (int a = 0; a < 3; ++a) r.o[a] = (mode & 1) ? in.rawFloat() : in.coord();
        switch ((mode >> 1) % 4) {
        case 0: // aimed at a vertex
            r.d = s.positions[in.byte() % nv] - r.o;
            break;
        case 1: { // aimed at a point on an edge (the exact midpoint or 1/4 along it)
            const glm::uvec3 t = s.triangles[in.byte() % nt];
            const int e = in.byte() % 3;
            const float f = (in.byte() & 1) ? 0.5f : 0.25f;
            const glm::vec3 a = s.positions[t[e]], b = s.positions[t[(e + 1) % 3]];
            r.d = a + f * (b - a) - r.o;
            break;
        }
        case 2: // raw bits: NaN, infinities, denormals, zero components
            for (int a = 0; a < 3; ++a) r.d[a] = in.rawFloat();
            break;
        default: // palette (many zero components: axis-aligned and in-plane rays)
            for (int a = 0; a < 3; ++a) r.d[a] = float(int8_t(in.byte()) % 3);
            break;
        }
        if (mode & 0x10) r.tmin = in.rawFloat();
        if (mode & 0x20) r.tmax = in.rawFloat();
        rays.push_back(r);
    }

    grug::MemoryImage img;
    try {
        s.validate("fuzz");
        img = grug::buildImage(s, p);
    } catch (const grug::InputError&) {
        return 0; // a scene the build refuses with a message is a valid outcome
    }

    for (grug::Query q : {grug::Query::Closest, grug::Query::Any}) {
        for (grug::Scheme scheme : {grug::Scheme::Kd, grug::Scheme::Grug}) {
            std::vector<grug::Hit> hits;
            grug::runFunctional(img, scheme, rays, q, &hits);
            for (size_t i = 0; i < rays.size(); ++i) {
                const grug::Hit brute = grug::bruteForce(s, rays[i], grug::Query::Closest);
                const bool ok =
                    q == grug::Query::Closest ? grug::sameHit(hits[i], brute) : hits[i].valid() == brute.valid();
                if (ok) continue;
                if (skipKnown("inf") &&
                    ((hits[i].valid() && !std::isfinite(hits[i].t)) || (brute.valid() && !std::isfinite(brute.t))))
                    continue;
                if (skipKnown("subnormal") && hasSubnormal(rays[i].d)) continue;
                if (skipKnown("far") && farOrigin(s, rays[i])) continue;
                if (skipKnown("tiny") && tinyCoordinates(s, rays[i])) continue;
                if (skipKnown("tail") && scheme == grug::Scheme::Grug &&
                    nearGridFace(img.constants.grid(), rays[i], brute))
                    continue;
                std::fprintf(stderr, "fuzz_rays_hits: MISMATCH: %s %s query, grid %u cells, %d bits, threshold %s %u\n",
                             grug::schemeName(scheme), q == grug::Query::Closest ? "closest" : "any",
                             1u << p.grug.log2Cells, p.grug.fixedBits, grug::thresholdName(p.grug.threshold),
                             p.grug.thresholdValue);
                printScene(s);
                printRay(rays[i]);
                printHit(grug::schemeName(scheme), hits[i]);
                printHit("brute", brute);
                std::abort();
            }
        }
    }
    return 0;
}
