// bench_functional: how fast the functional model builds and traces, with Embree's
// rtcIntersect1 on the same rays as a yardstick for "fast enough to be useful".
//
//   BM_Build/<scene>       kd memory-image build (buildImage); counters: triangles, s_per_Mtri
//   BM_Functional/<scene>  runFunctional(kd) over 1920x1080 primary rays; counters: Mrays_per_s
//   BM_Embree/<scene>      rtcIntersect1 over the same rays; counters: Mrays_per_s
//
// Scenes: proc:room at 100k and 1M triangles, and the shared stanford_bunny.glb and
// conference.glb when present. The shared folder is $GRUG_SCENES_DIR, else ../shared/scenes
// next to the repository (found from this file's path, as this target has no compile
// definition for it). $GRUG_BENCH_RES=WxH changes the ray resolution for quick runs.
// Select with --benchmark_filter, e.g. --benchmark_filter='BM_(Functional|Embree)/conference'.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "FunctionalRun.h"
#include "SceneSource.h"
#include "image/ImageBuilder.h"
#include "rays/RayGen.h"

#if GRUG_HAVE_EMBREE
#include <embree3/rtcore.h>
#endif

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

std::string scenesDir()
{
    if (const char* env = std::getenv("GRUG_SCENES_DIR"); env && *env) return env;
    // bench/ -> repository root -> its sibling shared/scenes.
    return (fs::absolute(fs::path(__FILE__)).parent_path().parent_path().parent_path() / "shared" / "scenes")
        .lexically_normal()
        .string();
}

void rayResolution(int& w, int& h)
{
    w = 1920;
    h = 1080;
    if (const char* env = std::getenv("GRUG_BENCH_RES"); env && *env) {
        int a = 0, b = 0;
        if (std::sscanf(env, "%dx%d", &a, &b) == 2 && a > 0 && b > 0 && a <= 16384 && b <= 16384) {
            w = a;
            h = b;
        } else {
            std::cerr << "bench_functional: ignoring GRUG_BENCH_RES='" << env << "' (want WxH)\n";
        }
    }
}

// Everything a benchmark needs for one scene, made once outside the timed loops.
struct Workload {
    std::string spec;
    grug::Scene scene;
    std::unique_ptr<grug::MemoryImage> image; // built on first use by a trace benchmark
    std::vector<grug::Ray> rays;
};

Workload& workload(const std::string& spec)
{
    static std::map<std::string, std::unique_ptr<Workload>> cache;
    auto& w = cache[spec];
    if (!w) {
        w = std::make_unique<Workload>();
        w->spec = spec;
        w->scene = grug::loadSceneSpec(spec);
        w->scene.validate(spec);
    }
    return *w;
}

Workload& traceWorkload(const std::string& spec)
{
    Workload& w = workload(spec);
    if (!w.image) {
        w.image = std::make_unique<grug::MemoryImage>(grug::buildImage(w.scene, grug::ImageBuildParams{}));
        int width, height;
        rayResolution(width, height);
        w.rays = grug::primaryRays(grug::chooseCamera(w.scene, "", float(width) / float(height)), width, height);
    }
    return w;
}

void bmBuild(benchmark::State& state, const std::string& spec)
{
    const Workload& w = workload(spec);
    double seconds = 0.0;
    for (auto _ : state) {
        const auto t0 = Clock::now();
        grug::MemoryImage img = grug::buildImage(w.scene, grug::ImageBuildParams{});
        seconds += std::chrono::duration<double>(Clock::now() - t0).count();
        benchmark::DoNotOptimize(img);
    }
    const double mtri = double(w.scene.triangles.size()) * 1e-6;
    state.counters["triangles"] = double(w.scene.triangles.size());
    state.counters["s_per_Mtri"] =
        benchmark::Counter(mtri > 0 ? seconds / mtri : 0.0, benchmark::Counter::kAvgIterations);
}

void bmFunctional(benchmark::State& state, const std::string& spec)
{
    const Workload& w = traceWorkload(spec);
    std::vector<grug::Hit> hits;
    double seconds = 0.0;
    uint64_t nHits = 0, travReads = 0;
    for (auto _ : state) {
        const auto t0 = Clock::now();
        const grug::SchemeStats st =
            grug::runFunctional(*w.image, grug::Scheme::Kd, w.rays, grug::Query::Closest, &hits);
        seconds += std::chrono::duration<double>(Clock::now() - t0).count();
        nHits = st.hits;
        travReads = st.traversalReads();
    }
    const double rays = double(w.rays.size());
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(w.rays.size()));
    state.counters["rays"] = rays;
    state.counters["hits"] = double(nHits);
    state.counters["trav_reads_per_ray"] = rays > 0 ? double(travReads) / rays : 0.0;
    state.counters["Mrays_per_s"] = seconds > 0 ? rays * double(state.iterations()) / seconds * 1e-6 : 0.0;
}

#if GRUG_HAVE_EMBREE

// One geometry with every triangle in the global order, robust mode, as embree_check builds it.
struct EmbreeScene {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;

    explicit EmbreeScene(const grug::Scene& s)
    {
        device = rtcNewDevice("threads=1");
        scene = rtcNewScene(device);
        rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_HIGH);
        // Embree-owned buffers: Embree may read past the last vertex of a shared buffer.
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
    }
    ~EmbreeScene()
    {
        rtcReleaseScene(scene);
        rtcReleaseDevice(device);
    }
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;
};

void bmEmbree(benchmark::State& state, const std::string& spec)
{
    const Workload& w = traceWorkload(spec);
    static std::map<std::string, std::unique_ptr<EmbreeScene>> scenes;
    auto& es = scenes[spec];
    if (!es) es = std::make_unique<EmbreeScene>(w.scene);
    double seconds = 0.0;
    uint64_t nHits = 0;
    for (auto _ : state) {
        const auto t0 = Clock::now();
        nHits = 0;
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        for (const grug::Ray& r : w.rays) {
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
            rtcIntersect1(es->scene, &ctx, &rh);
            nHits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
        seconds += std::chrono::duration<double>(Clock::now() - t0).count();
        benchmark::DoNotOptimize(nHits);
    }
    const double rays = double(w.rays.size());
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(w.rays.size()));
    state.counters["rays"] = rays;
    state.counters["hits"] = double(nHits);
    state.counters["Mrays_per_s"] = seconds > 0 ? rays * double(state.iterations()) / seconds * 1e-6 : 0.0;
}

#endif

} // namespace

int main(int argc, char** argv)
{
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

    struct Entry {
        std::string label, spec;
        bool trace; // also benchmark tracing (camera rays) on it
    };
    std::vector<Entry> entries = {{"room_100k", "proc:room:100000:1", false},
                                  {"room_1M", "proc:room:1000000:1", false}};
    const std::string dir = scenesDir();
    for (const char* stem : {"stanford_bunny", "conference"}) {
        const std::string path = dir + "/" + stem + ".glb";
        if (fs::is_regular_file(path))
            entries.push_back({stem, path, true});
        else
            std::cerr << "bench_functional: " << path << " not found; skipping " << stem << "\n";
    }

    for (const auto& e : entries) {
        const std::string spec = e.spec;
        benchmark::RegisterBenchmark(("BM_Build/" + e.label).c_str(), [spec](benchmark::State& s) { bmBuild(s, spec); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
    }
    for (const auto& e : entries) {
        if (!e.trace) continue;
        const std::string spec = e.spec;
        benchmark::RegisterBenchmark(("BM_Functional/" + e.label).c_str(),
                                     [spec](benchmark::State& s) { bmFunctional(s, spec); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
#if GRUG_HAVE_EMBREE
        benchmark::RegisterBenchmark(("BM_Embree/" + e.label).c_str(),
                                     [spec](benchmark::State& s) { bmEmbree(s, spec); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
#endif
    }

    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
