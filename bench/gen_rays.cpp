// gen_rays: writes RAYS.csv workloads for tests and cross-checks, and (with
// --brute-hits) the brute-force HITS.csv of a ray file, which is where golden
// hit files come from: the oracle, never the traversal being tested.
//
//   gen_rays --scene FILE --out RAYS.csv [--n N] [--seed S] [--kind camera|random|mixed]
//            [--width W --height H] [--camera NAME]
//   gen_rays --brute-hits HITS.csv --scene FILE --rays RAYS.csv
//
// Kinds: camera = a W x H grid of primary rays from the scene's camera (--camera, else
// the first, else an automatic frame fitted to the W:H aspect, as grugsim does), sized
// to about n pixels at 4:3 unless --width and --height are given; random = n rays with
// origins uniform in the scene box and directions uniform on the sphere; mixed (default)
// = a camera grid of about n/2, then random rays up to n in all. Defaults: n = 20000,
// seed = 1, tmin = 0, tmax = inf.
//
// Output depends only on the arguments: the generator is its own splitmix64, not
// std:: distributions, and floats are printed with %.9g (exact float round trip).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "AtomicFile.h"
#include "BruteForce.h"
#include "SceneSource.h"
#include "geometry/Error.h"
#include "rays/RayGen.h"

namespace {

using grug::InputError;

// splitmix64 (Steele, Lea & Flood 2014): tiny, seedable, and the same on every platform.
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
    // [0, 1) with 24 bits: every value is exactly representable as a float.
    float uniform() { return float(next() >> 40) * (1.0f / 16777216.0f); }

private:
    uint64_t m_state;
};

struct Options {
    std::string scene, out, rays, bruteHits, camera;
    std::string kind = "mixed";
    uint64_t n = 20000, seed = 1;
    int width = 0, height = 0;
};

uint64_t parseUnsigned(const std::string& flag, const std::string& s)
{
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || s[0] == '-')
        throw InputError(flag + ": '" + s + "' is not a non-negative integer");
    return v;
}

void usage()
{
    std::cerr << "usage: gen_rays --scene FILE --out RAYS.csv [--n N] [--seed S] [--kind camera|random|mixed]\n"
                 "                [--width W --height H] [--camera NAME]\n"
                 "       gen_rays --brute-hits HITS.csv --scene FILE --rays RAYS.csv\n";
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
        else if (a == "--out")
            o.out = v;
        else if (a == "--rays")
            o.rays = v;
        else if (a == "--brute-hits")
            o.bruteHits = v;
        else if (a == "--camera")
            o.camera = v;
        else if (a == "--kind")
            o.kind = v;
        else if (a == "--n")
            o.n = parseUnsigned(a, v);
        else if (a == "--seed")
            o.seed = parseUnsigned(a, v);
        else if (a == "--width")
            o.width = int(parseUnsigned(a, v));
        else if (a == "--height")
            o.height = int(parseUnsigned(a, v));
        else
            throw InputError("unknown flag '" + a + "'");
    }
    if (o.scene.empty()) throw InputError("--scene is required");
    if (o.bruteHits.empty()) {
        if (o.out.empty()) throw InputError("--out is required");
        if (o.kind != "camera" && o.kind != "random" && o.kind != "mixed")
            throw InputError("--kind: '" + o.kind + "' is not one of camera, random, mixed");
        if ((o.width > 0) != (o.height > 0)) throw InputError("--width and --height go together");
        if (o.width > 16384 || o.height > 16384) throw InputError("--width/--height: at most 16384");
        if (o.n > 100000000) throw InputError("--n: at most 100000000");
    } else if (o.rays.empty()) {
        throw InputError("--brute-hits needs --rays");
    }
    return o;
}

// Camera rays for about `count` pixels at 4:3 when no size is given.
std::vector<grug::Ray> cameraRays(const grug::Scene& scene, const Options& o, uint64_t count)
{
    int w = o.width, h = o.height;
    if (w == 0) {
        if (count == 0) return {};
        h = std::max(1, int(std::lround(std::sqrt(double(count) * 3.0 / 4.0))));
        w = std::max(1, int(std::lround(double(count) / double(h))));
    }
    return grug::primaryRays(grug::chooseCamera(scene, o.camera, float(w) / float(h)), w, h);
}

// Origins uniform in the scene box, directions uniform on the sphere (Archimedes:
// z uniform in [-1, 1], azimuth uniform), so no direction is favoured.
std::vector<grug::Ray> randomRays(const grug::Scene& scene, uint64_t count, SplitMix64& rng)
{
    grug::Aabb b = scene.bounds();
    if (b.empty()) b = {glm::vec3(-1.0f), glm::vec3(1.0f)};
    std::vector<grug::Ray> rays;
    rays.reserve(count);
    for (uint64_t i = 0; i < count; ++i) {
        grug::Ray r;
        for (int k = 0; k < 3; ++k) r.o[k] = b.lo[k] + (b.hi[k] - b.lo[k]) * rng.uniform();
        const float z = 2.0f * rng.uniform() - 1.0f;
        const float phi = 6.28318530717958647692f * rng.uniform();
        const float s = std::sqrt(std::max(0.0f, 1.0f - z * z));
        r.d = {s * std::cos(phi), s * std::sin(phi), z};
        if (r.d == glm::vec3(0.0f)) r.d = {0.0f, 0.0f, 1.0f};
        rays.push_back(r);
    }
    return rays;
}

std::string raysCsv(const std::vector<grug::Ray>& rays)
{
    std::string out = "ox,oy,oz,dx,dy,dz,tmin,tmax\n";
    char buf[256];
    for (const auto& r : rays) {
        std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", double(r.o.x), double(r.o.y),
                      double(r.o.z), double(r.d.x), double(r.d.y), double(r.d.z), double(r.tmin), double(r.tmax));
        out += buf;
    }
    return out;
}

int run(const Options& o)
{
    const grug::Scene scene = grug::loadSceneSpec(o.scene, o.camera);
    scene.validate(o.scene);

    if (!o.bruteHits.empty()) {
        const std::vector<grug::Ray> rays = grug::readRaysCsv(o.rays);
        std::vector<grug::Hit> hits;
        hits.reserve(rays.size());
        for (const auto& r : rays) hits.push_back(grug::bruteForce(scene, r, grug::Query::Closest));
        grug::writeFileAtomic(o.bruteHits, grug::hitsCsv(hits));
        std::cout << "gen_rays: " << rays.size() << " brute-force hits -> " << o.bruteHits << "\n";
        return 0;
    }

    SplitMix64 rng(o.seed);
    std::vector<grug::Ray> rays;
    if (o.kind == "camera") {
        rays = cameraRays(scene, o, o.n);
    } else if (o.kind == "random") {
        rays = randomRays(scene, o.n, rng);
    } else {
        // The random half fills up to n exactly (the camera grid only approximates n/2).
        rays = cameraRays(scene, o, o.n / 2);
        const std::vector<grug::Ray> more = randomRays(scene, o.n > rays.size() ? o.n - rays.size() : 0, rng);
        rays.insert(rays.end(), more.begin(), more.end());
    }
    grug::writeFileAtomic(o.out, raysCsv(rays));
    std::cout << "gen_rays: " << rays.size() << " " << o.kind << " rays for " << o.scene << " -> " << o.out << "\n";
    return 0;
}

} // namespace

int main(int argc, char** argv)
{
    try {
        return run(parseArgs(argc, argv));
    } catch (const grug::InputError& e) {
        std::cerr << "gen_rays: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "gen_rays: " << e.what() << "\n";
        return 70;
    }
}
