// embree_check: an independent check of HITS.csv against Intel Embree.
//
//   embree_check --scene FILE --rays RAYS.csv --hits HITS.csv [--report OUT.json] [--show N]
//
// Embree shares no code with grugsim (its own BVH, its own triangle test), so agreement
// with it catches bugs that an oracle built from our own intersection test cannot.
// Because the triangle tests differ, a ray through a shared edge or overlapping faces can
// legitimately get a different triangle at (nearly) the same distance; such a disagreement
// is "explained" when both triangles are hit within a relative 1e-4 in t (a tie). A hit on
// one side and a miss on the other is explained only as an edge graze: the triangle that
// one test hit and the other missed passes within 1e-6 (in exact-ish double barycentrics)
// of the ray, AND our answer equals the brute-force oracle's, so the kd traversal is not
// at fault, only the two triangle tests' rounding at an unshared (silhouette) edge.
// Every disagreement is also checked against the brute-force oracle (our own test over
// all triangles): a tie or graze excuses the triangle tests, never a traversal that
// differs from the oracle. Everything else is "unexplained" and printed with the
// brute-force answer beside it.
//
// Exit codes: 0 when nothing is unexplained, 1 otherwise, 2 on bad input, 70 on an
// internal failure (Embree refused the scene).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "AtomicFile.h"
#include "BruteForce.h"
#include "Intersect.h"
#include "SceneSource.h"
#include "geometry/Error.h"
#include "rays/RayGen.h"

#if GRUG_HAVE_EMBREE
#include <embree3/rtcore.h>
#endif

namespace {

using grug::InputError;

constexpr float kTieRelTol = 1e-4f;
constexpr double kGrazeTol = 1e-6; // on barycentrics, which are already scale-free
constexpr float kInf = std::numeric_limits<float>::infinity();

struct Options {
    std::string scene, rays, hits, report;
    int show = 10;
};

void usage()
{
    std::cerr << "usage: embree_check --scene FILE --rays RAYS.csv --hits HITS.csv [--report OUT.json] "
                 "[--show N]\n";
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
        else if (a == "--rays")
            o.rays = v;
        else if (a == "--hits")
            o.hits = v;
        else if (a == "--report")
            o.report = v;
        else if (a == "--show") {
            char* end = nullptr;
            const long n = std::strtol(v.c_str(), &end, 10);
            if (v.empty() || *end != '\0' || n < 0 || n > 1000000) throw InputError("--show: bad count '" + v + "'");
            o.show = int(n);
        } else
            throw InputError("unknown flag '" + a + "'");
    }
    if (o.scene.empty() || o.rays.empty() || o.hits.empty())
        throw InputError("--scene, --rays and --hits are required");
    return o;
}

#if GRUG_HAVE_EMBREE

// HITS.csv as grugsim writes it: "ray,prim,t", rays in order, a miss is "-1,inf".
std::vector<grug::Hit> readHitsCsv(const std::string& path)
{
    std::ifstream f(path);
    if (!f) throw InputError(path + ": cannot open hits file");
    std::string line;
    if (!std::getline(f, line)) throw InputError(path + ":1: empty hits file (expected a header)");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line != "ray,prim,t") throw InputError(path + ":1: header must be 'ray,prim,t', got '" + line + "'");
    std::vector<grug::Hit> hits;
    size_t lineNo = 1;
    while (std::getline(f, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        const std::string where = path + ":" + std::to_string(lineNo) + ": ";
        const char* p = line.c_str();
        char* end = nullptr;
        const long long ray = std::strtoll(p, &end, 10);
        if (end == p || *end != ',') throw InputError(where + "bad ray index: '" + line + "'");
        if (ray != (long long)hits.size()) throw InputError(where + "rays must be listed in order, 0, 1, 2, ...");
        p = end + 1;
        const long long prim = std::strtoll(p, &end, 10);
        if (end == p || *end != ',' || prim < -1 || prim > std::numeric_limits<int32_t>::max())
            throw InputError(where + "bad prim: '" + line + "'");
        p = end + 1;
        const float t = std::strtof(p, &end);
        if (end == p || *end != '\0') throw InputError(where + "bad t: '" + line + "'");
        grug::Hit h;
        h.prim = int32_t(prim);
        h.t = prim < 0 ? kInf : t;
        hits.push_back(h);
    }
    return hits;
}

bool tieInT(float a, float b)
{
    if (!std::isfinite(a) || !std::isfinite(b)) return false;
    return std::abs(a - b) <= kTieRelTol * std::max(std::abs(a), std::abs(b));
}

// Our own test on one triangle over a widened interval (up to infinity), so that a
// triangle another test found slightly beyond tmax still reports its t.
float ourT(const grug::Scene& s, const grug::Ray& r, int32_t prim)
{
    if (prim < 0 || size_t(prim) >= s.triangles.size()) return kInf;
    const auto& tri = s.triangles[size_t(prim)];
    const grug::RayPre pre = grug::precompute(r);
    float t, u, v;
    const float lo = r.tmin - kTieRelTol * std::abs(r.tmin);
    if (grug::intersectTriangle(pre, s.positions[tri[0]], s.positions[tri[1]], s.positions[tri[2]], lo, kInf, t, u, v))
        return t;
    return kInf;
}

// The smallest barycentric of the ray's crossing with the triangle's plane, in double
// (Moller-Trumbore on the float inputs): negative outside, near 0 at an edge. NaN when
// the ray is parallel to the plane or the triangle is degenerate.
double edgeMargin(const grug::Scene& s, const grug::Ray& r, int32_t prim)
{
    const auto& tri = s.triangles[size_t(prim)];
    const glm::dvec3 v0(s.positions[tri[0]]), v1(s.positions[tri[1]]), v2(s.positions[tri[2]]);
    const glm::dvec3 o(r.o), d(r.d);
    const glm::dvec3 e1 = v1 - v0, e2 = v2 - v0;
    const glm::dvec3 p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (det == 0.0) return std::nan("");
    const glm::dvec3 sv = o - v0;
    const double u = glm::dot(sv, p) / det;
    const double v = glm::dot(d, glm::cross(sv, e1)) / det;
    return std::min({u, v, 1.0 - u - v});
}

std::string fmt(float x)
{
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", double(x));
    return b;
}

void embreeError(void*, RTCError code, const char* msg)
{
    std::cerr << "embree_check: Embree error " << int(code) << ": " << (msg ? msg : "") << "\n";
}

// One geometry holding every triangle in the global order, so primID is our prim index.
struct EmbreeScene {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;

    explicit EmbreeScene(const grug::Scene& s)
    {
        // One build thread: the machine is shared, and the build is not what is measured.
        device = rtcNewDevice("threads=1");
        if (!device) throw std::runtime_error("rtcNewDevice failed");
        rtcSetDeviceErrorFunction(device, embreeError, nullptr);
        scene = rtcNewScene(device);
        // ROBUST: no accuracy-reducing shortcuts, and watertight traversal of shared edges.
        rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_HIGH);
        // New (Embree-owned) buffers: Embree may read 16 bytes past the last vertex,
        // which a shared std::vector<glm::vec3> does not allow.
        auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), s.positions.size()));
        for (size_t i = 0; i < s.positions.size(); ++i)
            for (int k = 0; k < 3; ++k) vb[3 * i + size_t(k)] = s.positions[i][k];
        auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                  3 * sizeof(unsigned), s.triangles.size()));
        for (size_t i = 0; i < s.triangles.size(); ++i)
            for (int k = 0; k < 3; ++k) ib[3 * i + size_t(k)] = s.triangles[i][k];
        rtcCommitGeometry(g);
        rtcAttachGeometry(scene, g);
        rtcReleaseGeometry(g);
        rtcCommitScene(scene);
        if (rtcGetDeviceError(device) != RTC_ERROR_NONE) throw std::runtime_error("Embree scene build failed");
    }
    ~EmbreeScene()
    {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    grug::Hit trace(const grug::Ray& r) const
    {
        grug::Hit h;
        // Invalid rays miss everything in grugsim; Embree's behaviour on them is undefined.
        if (!grug::rayIsValid(r)) return h;
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRayHit rh;
        rh.ray.org_x = r.o.x;
        rh.ray.org_y = r.o.y;
        rh.ray.org_z = r.o.z;
        rh.ray.dir_x = r.d.x;
        rh.ray.dir_y = r.d.y;
        rh.ray.dir_z = r.d.z;
        rh.ray.tnear = r.tmin;
        rh.ray.tfar = r.tmax;
        rh.ray.time = 0.0f;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
        h.prim = int32_t(rh.hit.primID);
        h.t = rh.ray.tfar;
        h.u = rh.hit.u;
        h.v = rh.hit.v;
        return h;
    }
};

struct Case {
    size_t ray;
    grug::Hit ours, embree, brute;
    float oursTestOnEmbreePrim;
    double marginOurs, marginEmbree; // edgeMargin of each side's triangle (NaN: none)
};

int run(const Options& o)
{
    const grug::Scene scene = grug::loadSceneSpec(o.scene);
    scene.validate(o.scene);
    const std::vector<grug::Ray> rays = grug::readRaysCsv(o.rays);
    const std::vector<grug::Hit> ours = readHitsCsv(o.hits);
    if (ours.size() != rays.size())
        throw InputError(o.hits + ": " + std::to_string(ours.size()) + " hits for " + std::to_string(rays.size()) +
                         " rays in " + o.rays);
    for (size_t i = 0; i < ours.size(); ++i)
        if (ours[i].prim >= 0 && size_t(ours[i].prim) >= scene.triangles.size())
            throw InputError(o.hits + ": ray " + std::to_string(i) + " names triangle " + std::to_string(ours[i].prim) +
                             ", but the scene has " + std::to_string(scene.triangles.size()));

    const auto t0 = std::chrono::steady_clock::now();
    const EmbreeScene es(scene);
    const auto t1 = std::chrono::steady_clock::now();

    uint64_t valid = 0, agree = 0, oursOnly = 0, embreeOnly = 0, primDiff = 0, ties = 0, tiesConfirmed = 0, grazes = 0,
             oursNotOracle = 0, oursHits = 0, embreeHits = 0;
    std::vector<Case> unexplained;
    uint64_t unexplainedCount = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        const grug::Ray& r = rays[i];
        if (grug::rayIsValid(r)) ++valid;
        const grug::Hit e = es.trace(r);
        const grug::Hit& h = ours[i];
        oursHits += h.valid();
        embreeHits += e.valid();
        if (h.prim == e.prim) {
            ++agree;
            continue;
        }
        // Disagreements are rare, so each one also gets the brute-force oracle (a full scan):
        // a tie or graze only excuses the triangle tests, never a traversal that strays from
        // our own oracle.
        const grug::Hit brute = grug::bruteForce(scene, r, grug::Query::Closest);
        const bool oursIsOracle = grug::sameHit(brute, h);
        if (!oursIsOracle) ++oursNotOracle;
        bool explained = false;
        const float ourOnE = e.valid() ? ourT(scene, r, e.prim) : kInf;
        if (h.valid() && e.valid()) {
            ++primDiff;
            // Embree's t for its triangle, or our own test's t for that triangle: either
            // within the tolerance of our t means the two triangles tie at this ray.
            if (oursIsOracle && (tieInT(h.t, e.t) || tieInT(h.t, ourOnE))) {
                explained = true;
                ++ties;
                if (tieInT(h.t, ourOnE)) ++tiesConfirmed;
            }
        } else {
            ++(h.valid() ? oursOnly : embreeOnly);
            const int32_t lone = h.valid() ? h.prim : e.prim;
            if (oursIsOracle && std::abs(edgeMargin(scene, r, lone)) <= kGrazeTol) {
                explained = true;
                ++grazes;
            }
        }
        if (!explained) {
            ++unexplainedCount;
            if (unexplained.size() < size_t(o.show)) {
                const double nan = std::nan("");
                unexplained.push_back({i, h, e, brute, ourOnE, h.valid() ? edgeMargin(scene, r, h.prim) : nan,
                                       e.valid() ? edgeMargin(scene, r, e.prim) : nan});
            }
        }
    }
    const auto t2 = std::chrono::steady_clock::now();

    const double buildS = std::chrono::duration<double>(t1 - t0).count();
    const double traceS = std::chrono::duration<double>(t2 - t1).count();
    std::printf("embree_check: %s (%zu triangles), Embree build %.3f s, trace+compare %.3f s\n", o.scene.c_str(),
                scene.triangles.size(), buildS, traceS);
    std::printf("  rays %zu (valid %llu), hits: ours %llu, embree %llu\n", rays.size(), (unsigned long long)valid,
                (unsigned long long)oursHits, (unsigned long long)embreeHits);
    std::printf("  agree %llu, prim disagreements %llu, hit/miss disagreements %llu (ours only %llu, embree only "
                "%llu)\n",
                (unsigned long long)agree, (unsigned long long)primDiff, (unsigned long long)(oursOnly + embreeOnly),
                (unsigned long long)oursOnly, (unsigned long long)embreeOnly);
    std::printf("  explained: ties %llu (confirmed by our own test %llu), edge grazes %llu; unexplained %llu\n",
                (unsigned long long)ties, (unsigned long long)tiesConfirmed, (unsigned long long)grazes,
                (unsigned long long)unexplainedCount);
    std::printf("  of the disagreements, ours differs from the brute-force oracle on %llu\n",
                (unsigned long long)oursNotOracle);

    nlohmann::json cases = nlohmann::json::array();
    for (const auto& c : unexplained) {
        const grug::Ray& r = rays[c.ray];
        std::printf("  UNEXPLAINED ray %zu: o=(%s,%s,%s) d=(%s,%s,%s) [%s,%s]\n", c.ray, fmt(r.o.x).c_str(),
                    fmt(r.o.y).c_str(), fmt(r.o.z).c_str(), fmt(r.d.x).c_str(), fmt(r.d.y).c_str(), fmt(r.d.z).c_str(),
                    fmt(r.tmin).c_str(), fmt(r.tmax).c_str());
        std::printf("      ours prim %d t %s | embree prim %d t %s (our test on it: t %s) | brute prim %d t %s\n",
                    c.ours.prim, fmt(c.ours.t).c_str(), c.embree.prim, fmt(c.embree.t).c_str(),
                    fmt(c.oursTestOnEmbreePrim).c_str(), c.brute.prim, fmt(c.brute.t).c_str());
        std::printf("      min barycentric (double): ours' triangle %.3g, embree's triangle %.3g\n", c.marginOurs,
                    c.marginEmbree);
        // JSON has no inf or NaN: null stands for "no hit" / "no value".
        auto tj = [](float t) { return std::isfinite(t) ? nlohmann::json(t) : nlohmann::json(nullptr); };
        auto mj = [](double m) { return std::isnan(m) ? nlohmann::json(nullptr) : nlohmann::json(m); };
        cases.push_back({{"ray", c.ray},
                         {"ours", {{"prim", c.ours.prim}, {"t", tj(c.ours.t)}}},
                         {"embree", {{"prim", c.embree.prim}, {"t", tj(c.embree.t)}}},
                         {"our_test_on_embree_prim_t", tj(c.oursTestOnEmbreePrim)},
                         {"brute", {{"prim", c.brute.prim}, {"t", tj(c.brute.t)}}},
                         {"min_barycentric_ours", mj(c.marginOurs)},
                         {"min_barycentric_embree", mj(c.marginEmbree)}});
    }

    if (!o.report.empty()) {
        const nlohmann::json j = {{"scene", o.scene},
                                  {"triangles", scene.triangles.size()},
                                  {"rays", rays.size()},
                                  {"valid_rays", valid},
                                  {"hits_ours", oursHits},
                                  {"hits_embree", embreeHits},
                                  {"agree", agree},
                                  {"prim_disagreements", primDiff},
                                  {"hit_miss_disagreements", oursOnly + embreeOnly},
                                  {"ours_only_hits", oursOnly},
                                  {"embree_only_hits", embreeOnly},
                                  {"explained_ties", ties},
                                  {"ties_confirmed_by_our_test", tiesConfirmed},
                                  {"explained_edge_grazes", grazes},
                                  {"disagreements_where_ours_differs_from_oracle", oursNotOracle},
                                  {"graze_barycentric_tolerance", kGrazeTol},
                                  {"unexplained", unexplainedCount},
                                  {"tie_rel_tolerance", kTieRelTol},
                                  {"unexplained_cases", cases}};
        grug::writeFileAtomic(o.report, j.dump(2) + "\n");
    }
    return unexplainedCount == 0 ? 0 : 1;
}

#else

int run(const Options&)
{
    std::cerr << "embree_check: built without Embree (GRUG_HAVE_EMBREE unset)\n";
    return 2;
}

#endif

} // namespace

int main(int argc, char** argv)
{
    try {
        return run(parseArgs(argc, argv));
    } catch (const grug::InputError& e) {
        std::cerr << "embree_check: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "embree_check: " << e.what() << "\n";
        return 70;
    }
}
