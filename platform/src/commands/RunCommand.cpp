#include "RunCommand.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include <sched.h>

#include <nlohmann/json.hpp>

#include "AtomicFile.h"
#include "CacheCommand.h"
#include "Config.h"
#include "Energy.h"
#include "FunctionalRun.h"
#include "FunctionalStream.h"
#include "ImageOutput.h"
#include "InputChecks.h"
#include "MemoryBudget.h"
#include "Params.h"
#include "Report.h"
#include "SceneInfo.h"
#include "SceneSource.h"
#include "Shading.h"
#include "TimedRun.h"
#include "geometry/Error.h"
#include "geometry/Hash.h"
#include "image/ImageBuilder.h"
#include "rays/RayGen.h"

namespace fs = std::filesystem;

namespace grug {

namespace {

constexpr int kStatsSchemaVersion = 1;

ImageBuildParams buildParamsFrom(const Params& p, bool kd, bool grug)
{
    ImageBuildParams bp;
    bp.kd = p.kd.buildParams();
    bp.grug = p.grugBuild.buildParams(p.kd);
    bp.buildKd = kd;
    bp.buildGrug = grug;
    return bp;
}

// Keys for parts of the model that do not exist yet are refused, never ignored.
void rejectUnmodelled(const Params& p, Config& cfg, bool timed)
{
    for (const auto& [key, path] : {std::pair<const char*, const std::string&>{"trace.vcd", p.trace.vcd},
                                    {"trace.chrome", p.trace.chrome},
                                    {"trace.dram", p.trace.dram}})
        if (!timed && !path.empty()) cfg.fail(key, "traces need a timed mode (run.mode = lt or at)");
    if (!p.trace.dram.empty() && p.dram.model == DramModelKind::Fixed)
        cfg.fail("trace.dram", "needs dram.model = \"banked\" (a fixed-latency DRAM has no bursts to trace)");
}

TimedSpec timedSpecFrom(const Params& p)
{
    TimedSpec t;
    t.mode = p.run.mode == RunParams::Mode::Lt ? TimedMode::Lt : TimedMode::At;
    t.quantumPs = uint64_t(p.lt.quantumNs * 1000.0 + 0.5);
    t.ltContention = p.lt.contention;
    t.cores = uint32_t(p.core.count);
    const uint64_t period = p.core.periodPs();
    t.windowPs = p.stats.windowPs();
    t.maxWindows = uint64_t(p.stats.maxWindows);
    static_cast<CoreConfig&>(t.timing) = p.core; // the core's and its GrUG unit's own configs
    static_cast<GrugUnitConfig&>(t.timing) = p.grugUnit;
    t.timing.corePeriodPs = period;
    t.noc = p.noc;     // the interconnect's and the table memory's own configs,
    t.table = p.table; // clock and window included (Params::fromConfig)
    const auto cache = [period](const CacheParams& cp) {
        CacheSpec s;
        s.enabled = cp.enabled;
        s.geometry = CacheGeometry::fromCapacity(uint64_t(cp.sizeKib) * 1024, cp.lineBytes, uint32_t(cp.ways),
                                                 uint32_t(cp.mshrs), uint64_t(cp.hitCycles) * period);
        return s;
    };
    t.l1 = cache(p.l1);
    t.l2 = cache(p.l2);
    t.tableCache.enabled = t.table.inDram && p.table.cacheKib > 0;
    t.tableCache.geometry = CacheGeometry::fromCapacity(uint64_t(p.table.cacheKib) * 1024, p.table.cacheLineBytes,
                                                        uint32_t(p.table.cacheWays), uint32_t(p.table.cacheMshrs),
                                                        uint64_t(p.table.cacheHitCycles) * period);
    t.dram = p.dram.toConfig();
    t.trace.chromePath = p.trace.chrome;
    t.trace.rayBegin = p.trace.rayBegin;
    t.trace.rayEnd = p.trace.effectiveRayEnd();
    t.trace.timeBeginPs = uint64_t(p.trace.timeBeginNs * 1000.0);
    t.trace.timeEndPs = p.trace.timeEndNs > 0 ? uint64_t(p.trace.timeEndNs * 1000.0) : UINT64_MAX;
    t.vcdPath = p.trace.vcd;
    t.vcdMaxBytes = uint64_t(p.trace.vcdMaxMb * 1e6);
    t.vcdMaxMb = p.trace.vcdMaxMb;
    t.dramTracePath = p.trace.dram;
    t.dramTraceMaxBytes = uint64_t(p.trace.maxMb * 1e6);
    return t;
}

// The files `grugsim run --out DIR` owns there (and only those are ever removed).
const std::vector<std::string>& outputNames()
{
    static const std::vector<std::string> names = {
        "config.resolved.toml", "stats.json", "timing.json", "frame.exr", "color.png", "reads.png", "cycles.png"};
    return names;
}

bool samePath(const std::string& a, const std::string& b)
{
    std::error_code ec;
    const fs::path ca = fs::weakly_canonical(a, ec);
    if (ec) return false;
    const fs::path cb = fs::weakly_canonical(b, ec);
    if (ec) return false;
    if (ca == cb) return true;
    return fs::exists(ca, ec) && fs::exists(cb, ec) && fs::equivalent(ca, cb, ec); // hard links
}

std::vector<Scheme> runSchemes(const Params& p)
{
    std::vector<Scheme> schemes;
    if (p.run.scheme != RunParams::Scheme::Grug) schemes.push_back(Scheme::Kd);
    if (p.run.scheme != RunParams::Scheme::Kd) schemes.push_back(Scheme::Grug);
    return schemes;
}

// Before any work: every output can be written, and none of them is an input (or
// another output). A run that could only fail at the end fails here instead.
void checkOutputs(const RunOptions& opt, const Params& p, const Config& cfg)
{
    std::vector<std::pair<std::string, std::string>> inputs, outputs; // (what, path)
    for (const std::string& f : cfg.loadedFiles()) inputs.emplace_back("config file", f);
    if (!p.workload.scene.empty() && p.workload.scene.rfind("proc:", 0) != 0)
        inputs.emplace_back("--scene", p.workload.scene);
    if (!p.workload.raysFile.empty()) inputs.emplace_back("--rays", p.workload.raysFile);

    if (!opt.outDir.empty()) {
        checkFolderWritable(opt.outDir, "--out");
        for (const std::string& n : outputNames())
            outputs.emplace_back("--out file", (fs::path(opt.outDir) / n).string());
    }
    if (!opt.hitsFile.empty()) outputs.emplace_back("--hits", opt.hitsFile);
    if (!p.trace.vcd.empty()) outputs.emplace_back("trace.vcd", p.trace.vcd);
    if (!p.trace.chrome.empty()) outputs.emplace_back("trace.chrome", p.trace.chrome);
    if (!p.trace.dram.empty())
        for (Scheme s : runSchemes(p)) {
            const std::string f = dramTracePathFor(p.trace.dram, s, runSchemes(p).size());
            outputs.emplace_back("trace.dram", f);
            outputs.emplace_back("trace.dram sidecar", f + ".json");
        }
    for (size_t i = 0; i < outputs.size(); ++i) {
        const auto& [what, path] = outputs[i];
        for (const auto& [inWhat, inPath] : inputs)
            if (samePath(path, inPath))
                throw InputError(what + " " + path + " is the " + inWhat + " " + inPath +
                                 ": writing it would overwrite an input; choose another path");
        for (size_t k = 0; k < i; ++k)
            if (samePath(path, outputs[k].second))
                throw InputError(what + " " + path + " is also the " + outputs[k].first + " " + outputs[k].second +
                                 ": two results cannot share a file; choose another path");
        if (what == "--out file") continue;
        // A file directly in --out: that folder is created before the run (and checked above).
        if (!opt.outDir.empty() && samePath(fs::path(path).parent_path().string(), opt.outDir)) continue;
        checkFileWritable(path, what);
    }
}

// A reused --out folder must not keep results of an earlier run that this one does
// not write (cycles.png of a timed run beside a functional run's stats.json).
void removeStaleOutputs(const std::string& outDir, const std::vector<std::string>& written)
{
    for (const std::string& n : outputNames()) {
        if (std::find(written.begin(), written.end(), n) != written.end()) continue;
        const fs::path f = fs::path(outDir) / n;
        std::error_code ec;
        if (!fs::is_regular_file(fs::symlink_status(f, ec))) continue;
        if (!fs::remove(f, ec) && ec)
            throw InputError("--out " + outDir + ": cannot remove stale " + f.string() +
                             " of an earlier run: " + ec.message());
    }
}

// The timed results, each scheme's wallSeconds its own: with several schemes each is
// simulated alone (runTimedApart). A trace (VCD or Chrome) holds every scheme in one
// file, so it keeps them side by side in one kernel; then `shared` is set and every
// scheme's wallSeconds is that kernel's. `total` is the wall time of all simulation.
// Apart, `atOnce` children simulate at a time; `elapsed` is the wall time of all of it.
std::vector<TimedSchemeResult> simulate(const MemoryImage& img, const std::vector<Scheme>& schemes,
                                        const std::vector<RayJob>& primaries, const SecondaryRays* secondary,
                                        const TimedSpec& spec, int atOnce, double* total, double* elapsed,
                                        bool* shared, std::vector<std::string>* warnings)
{
    *shared = schemes.size() > 1 && (!spec.vcdPath.empty() || !spec.trace.chromePath.empty());
    std::vector<TimedSchemeResult> results;
    const auto t0 = std::chrono::steady_clock::now();
    const auto since = [&t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
    if (schemes.size() > 1 && !*shared) {
        std::vector<double> walls;
        results = runTimedApart(img, schemes, primaries, secondary, spec, &walls, atOnce);
        *elapsed = since();
        *total = 0;
        for (double w : walls) *total += w;
        return results;
    }
    results = runTimed(img, schemes, primaries, secondary, spec, total, warnings);
    *elapsed = since();
    for (TimedSchemeResult& r : results) r.functional.wallSeconds = *total;
    return results;
}

// The schemes a timed run simulates at once: --jobs, or one per scheme up to the
// CPUs this process may run on.
int schemesAtOnce(const RunOptions& opt, size_t schemes)
{
    if (schemes < 2) return 1;
    int cpus = 1;
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0) cpus = std::max(1, CPU_COUNT(&set));
    const int want = opt.jobs > 0 ? opt.jobs : cpus;
    return int(std::min<size_t>(size_t(want), schemes));
}

// The rays of a rays file, counted without parsing; 0 (unknown) for a pipe or device,
// which can be read only once: by the run.
uint64_t raysInFile(const std::string& path)
{
    std::error_code ec;
    return fs::is_regular_file(path, ec) ? countRaysCsv(path) : 0;
}

// Before any work: the frame, the rays a timed run holds and the GrUG table must fit
// run.max_memory_mb (MemoryBudget.h). A bounds grid's cells are known only from the
// scene: called again with it once it is loaded, before the image is built.
void checkMemory(const RunOptions& opt, const Params& p, size_t schemes, bool timed, const Scene* scene = nullptr)
{
    RunShape shape;
    shape.timed = timed;
    shape.schemes = int(schemes);
    shape.grug = p.run.scheme != RunParams::Scheme::Kd;
    shape.cameraRays = p.workload.raysFile.empty();
    // A frame is held only for the --out images; a timed run holds its rays in any case.
    shape.pixels = shape.cameraRays && (timed || !opt.outDir.empty())
                       ? uint64_t(p.workload.width) * uint64_t(p.workload.height)
                       : 0;
    if (!shape.cameraRays && timed) shape.fileRays = raysInFile(p.workload.raysFile);
    shape.buildThreads = imageThreads();
    if (scene && shape.grug) {
        const GridSpace g =
            GridSpace::fit(scene->bounds(), p.grugBuild.log2Cells, p.grugBuild.fixedBits, p.grugBuild.gridFit);
        for (int a = 0; a < 3; ++a) shape.cells[a] = g.cells[a];
    }
    checkRunMemory(p, shape, memoryBound(p.run.maxMemoryMb, physicalMemoryBytes()));
}

// The explicit camera (workload.eye), the scene's, or an automatic frame.
Camera runCamera(const Params& p, const Scene& scene)
{
    if (p.workload.eye.empty())
        return chooseCamera(scene, p.workload.camera, float(p.workload.width) / float(p.workload.height));
    Camera cam;
    cam.name = "explicit";
    cam.eye = {p.workload.eyeXyz[0], p.workload.eyeXyz[1], p.workload.eyeXyz[2]};
    const glm::vec3 at{p.workload.lookAtXyz[0], p.workload.lookAtXyz[1], p.workload.lookAtXyz[2]};
    cam.forward = glm::normalize(at - cam.eye);
    glm::vec3 up(0, 1, 0);
    if (std::abs(glm::dot(up, cam.forward)) > 0.999f) up = glm::vec3(0, 0, 1);
    cam.up = glm::normalize(up - cam.forward * glm::dot(cam.forward, up));
    cam.yfov = float(p.workload.fovDeg * 3.14159265358979 / 180.0);
    return cam;
}

// What every mode works from.
struct RunInputs {
    const RunOptions& opt;
    const Params& p;
    const Scene& scene;
    const MemoryImage& img;
    std::vector<Scheme> schemes;
    Query query = Query::Closest;
    const SecondaryRays* secondary = nullptr;
    bool cameraRays = true;
    Camera cam;
    PrimaryRays* stream = nullptr;         // functional: the rays, read as they are traced
    std::vector<Ray>* timedRays = nullptr; // timed: every primary ray (freed once they are jobs)
    bool frame() const { return cameraRays && !opt.outDir.empty(); } // the --out images
};

// What a run produced, whichever mode ran it.
struct RunResults {
    std::vector<SchemeStats> stats;
    std::vector<TimedReport> timedReports;
    double timedWall = 0;    // the sum of the schemes' simulation wall times
    double timedElapsed = 0; // the wall time of the timed simulation, start to end
    int atOnce = 1;          // schemes simulated at once (each in its own process)
    uint64_t primaries = 0, mismatches = 0;
    bool sharedKernel = false; // timed: the schemes ran side by side in one kernel (a trace holds both)
    InvalidRays invalid;       // the primary rays by fault
    FrameLayers frame;         // camera rays with --out: colour, depth, ids, normals, reads (and cycles) per scheme
    std::vector<std::string> warnings; // of the simulation (a VCD stopped at its bound)
};

// The frame's layers, with a reads layer per scheme (and a cycles layer, when timed) in
// the order the EXR lists them.
void startFrame(const RunInputs& in, bool timed, FrameLayers& f)
{
    f.resize(in.p.workload.width, in.p.workload.height);
    for (Scheme s : in.schemes) {
        f.addScalar(std::string("reads_") + schemeName(s));
        if (timed) f.addScalar(std::string("cycles_") + schemeName(s));
    }
}

void writeHitLines(AtomicStreamFile& out, uint64_t firstRay, const std::vector<Hit>& hits, size_t count)
{
    char buf[64];
    for (size_t i = 0; i < count; ++i) out.write(buf, size_t(hitsCsvLine(buf, firstRay + i, hits[i])));
}

// Functional: the rays are streamed a chunk at a time (FunctionalStream.h), so the
// memory held does not grow with their number; hits and frame layers are filled as
// chunks finish.
RunResults runFunctionalMode(const RunInputs& in)
{
    RunResults r;
    std::unique_ptr<AtomicStreamFile> hits;
    if (!in.opt.hitsFile.empty()) {
        hits = std::make_unique<AtomicStreamFile>(in.opt.hitsFile);
        hits->write("ray,prim,t\n", 11);
    }
    if (in.frame()) startFrame(in, false, r.frame);
    StreamOptions so;
    so.schemes = in.schemes;
    so.query = in.query;
    so.secondary = in.secondary;
    so.burstBytes = in.p.dram.burstBytes; // for the read-burst energy
    // Progress over every scheme's rays: the primaries (counted in a rays file without
    // parsing it), then the secondary rays as they spawn.
    std::string label = "tracing ";
    for (size_t i = 0; i < in.schemes.size(); ++i) label += (i ? "+" : "") + std::string(schemeName(in.schemes[i]));
    so.expectedPrimaries = in.cameraRays ? uint64_t(in.p.workload.width) * uint64_t(in.p.workload.height)
                                         : raysInFile(in.p.workload.raysFile);
    Progress progress(so.expectedPrimaries * in.schemes.size(), label, in.opt.quiet, in.p.run.progressIntervalS);
    so.progress = &progress;
    StreamOutcome o = runFunctionalStream(in.img, *in.stream, so, [&](const ChunkResults& c) {
        for (size_t i = 0; i < c.primaries; ++i) r.invalid.add(c.jobs[0][i].ray);
        if (hits) writeHitLines(*hits, c.firstRay, c.hits[0], c.primaries); // the primary rays, in ray order
        if (!in.frame()) return;
        shadeRays(r.frame, in.scene, c.jobs[0], c.hits[0], c.firstRay, c.primaries);
        for (size_t s = 0; s < in.schemes.size(); ++s)
            for (size_t i = 0; i < c.primaries; ++i)
                r.frame.scalars[s].second[size_t(c.firstRay + i)] = float(c.traversalReads[s][i]);
    });
    if (hits) hits->commit();
    r.stats = std::move(o.stats);
    r.primaries = o.primaries;
    r.mismatches = o.mismatches;
    return r;
}

// Timed: every ray is held for the whole simulation (checkMemory counted them).
RunResults runTimedMode(const RunInputs& in, const TimedSpec& spec)
{
    RunResults r;
    std::vector<RayJob> primaries = primaryJobs(*in.timedRays, in.query);
    *in.timedRays = {};
    r.atOnce = schemesAtOnce(in.opt, in.schemes.size());
    auto results = simulate(in.img, in.schemes, primaries, in.secondary, spec, r.atOnce, &r.timedWall,
                            &r.timedElapsed, &r.sharedKernel, &r.warnings);
    if (r.sharedKernel) r.atOnce = 1;
    r.primaries = primaries.size();
    primaries = {};
    std::vector<std::vector<RayJob>> jobs;
    std::vector<std::vector<Hit>> hits;
    for (TimedSchemeResult& t : results) {
        r.stats.push_back(std::move(t.functional));
        r.timedReports.push_back(std::move(t.report));
        jobs.push_back(std::move(t.jobs));
        hits.push_back(std::move(t.hits));
    }
    HitComparison compare(in.schemes);
    compare.add(jobs, hits);
    r.mismatches = compare.mismatches();
    if (!in.opt.hitsFile.empty()) { // the primary rays: the first jobs, in ray order
        AtomicStreamFile out(in.opt.hitsFile);
        out.write("ray,prim,t\n", 11);
        writeHitLines(out, 0, hits[0], size_t(r.primaries));
        out.commit();
    }
    if (!in.frame()) return r;
    startFrame(in, true, r.frame);
    shadeRays(r.frame, in.scene, jobs[0], hits[0], 0, size_t(r.primaries));
    for (size_t s = 0; s < in.schemes.size(); ++s) {
        const auto& reads = r.stats[s].traversalReadsPerRay;
        const auto& cycles = results[s].cyclesPerRay;
        for (size_t i = 0; i < size_t(r.primaries); ++i) {
            r.frame.scalars[2 * s].second[i] = float(reads[i]);
            r.frame.scalars[2 * s + 1].second[i] = float(cycles[i]);
        }
    }
    return r;
}

nlohmann::json statsJson(const RunInputs& in, const Config& cfg, const CacheResult& img, const RunResults& r,
                         const EffectReport& fx, const std::vector<std::string>& warnings, nlohmann::json& timing)
{
    const Params& p = in.p;
    const bool timed = p.run.mode != RunParams::Mode::Functional;
    const std::string sceneName = p.workload.scene.empty() ? "proc:default" : p.workload.scene;
    nlohmann::json j;
    j["schema_version"] = kStatsSchemaVersion;
    j["grugsim_version"] = GRUGSIM_VERSION;
    j["config"] = cfg.resolvedJson();
    j["warnings"] =
        warnings; // of the run: configuration, scene range, input rays, traces (the loader's are under scene)
    const Aabb sb = in.scene.bounds();
    j["scene"] = {{"source", sceneName},
                  {"name", in.scene.name},
                  {"content_hash", hex64(in.scene.contentHash())},
                  {"triangles", in.scene.triangles.size()},
                  {"bounds", {{sb.lo.x, sb.lo.y, sb.lo.z}, {sb.hi.x, sb.hi.y, sb.hi.z}}},
                  {"warnings", in.scene.warnings}};
    j["image"] = img.image.describe();
    j["image"]["cache_key"] = img.key;
    j["memory_mb"] = stats::toJson(figure5Report(img.image));
    timing["image"] = {{"from_cache", img.fromCache}, {"seconds", img.buildSeconds}};
    j["workload"] = {{"kind", in.cameraRays ? "camera" : "file"},
                     {"camera", in.cameraRays ? in.cam.name : ""},
                     {"rays", r.primaries},
                     {"invalid_rays", r.invalid.json()},
                     {"query", queryName(p.run.query)},
                     {"mode", modeName(p.run.mode)}};
    for (size_t s = 0; s < r.stats.size(); ++s) {
        const auto& st = r.stats[s];
        SchemeReport sr;
        static_cast<FunctionalReport&>(sr) = functionalReport(st);
        if (timed) sr.timed = r.timedReports[s];
        const uint64_t tableBytes = img.image.tableBytes();
        sr.energy = energyReport(p, st, tableBytes, timed ? &r.timedReports[s] : nullptr);
        sr.area = areaReport(p, st, tableBytes);
        j["schemes"][schemeName(st.scheme)] = stats::toJson(sr);
        timing["schemes"][schemeName(st.scheme)] = schemeTimingJson(st);
    }
    if (timed) {
        timing["simulation_wall_seconds"] = r.timedWall; // every scheme's simulation, summed
        // With schemes simulated at once (grugsim run --jobs) their times overlap:
        // elapsed_seconds is the timed simulation's wall time, start to end.
        timing["schemes_at_once"] = r.atOnce;
        timing["elapsed_seconds"] = r.timedElapsed;
        // Each scheme's wall_seconds is its own simulation's, unless a trace made the
        // schemes share one kernel: then it is that kernel's, one figure for all.
        timing["shared_kernel"] = r.sharedKernel;
        for (size_t s = 0; s < r.stats.size() && in.schemes.size() > 1; ++s)
            timing["schemes"][schemeName(r.stats[s].scheme)]["shared_kernel"] = r.sharedKernel;
    }
    j["effects"] = effectReportJson(fx);
    j["hits_agree"] = r.mismatches == 0;
    j["hit_mismatches"] = r.mismatches;
    return j;
}

void writeOutputs(const RunInputs& in, const Config& cfg, const nlohmann::json& j, const nlohmann::json& timing,
                  const RunResults& r)
{
    const std::string& outDir = in.opt.outDir;
    const bool timed = in.p.run.mode != RunParams::Mode::Functional;
    std::vector<std::string> written = {"config.resolved.toml", "stats.json", "timing.json"};
    if (in.cameraRays) {
        written.insert(written.end(), {"frame.exr", "color.png", "reads.png"});
        if (timed) written.push_back("cycles.png");
    }
    removeStaleOutputs(outDir, written);
    writeFileAtomic((fs::path(outDir) / "config.resolved.toml").string(), cfg.resolvedToml());
    writeFileAtomic((fs::path(outDir) / "stats.json").string(), j.dump(2) + "\n");
    writeFileAtomic((fs::path(outDir) / "timing.json").string(), timing.dump(2) + "\n");
    if (!in.cameraRays) return;
    const FrameLayers& f = r.frame;
    const int width = in.p.workload.width, height = in.p.workload.height;
    writeExr((fs::path(outDir) / "frame.exr").string(), f);
    writePngColor((fs::path(outDir) / "color.png").string(), f);
    writePngFalseColor((fs::path(outDir) / "reads.png").string(), width, height, f.scalars.front().second);
    if (timed) writePngFalseColor((fs::path(outDir) / "cycles.png").string(), width, height, f.scalars[1].second);
}

// The primary rays, opened before the image is built: a stream for a functional run;
// for a timed run every ray, read at once, and their faults.
struct Primaries {
    std::unique_ptr<PrimaryRays> stream;
    std::vector<Ray> timed;
    InvalidRays timedInvalid;
};

Primaries openPrimaries(const Params& p, const Camera& cam, bool timed)
{
    Primaries r;
    const bool cameraRays = p.workload.raysFile.empty();
    if (timed) {
        r.timed = cameraRays ? primaryRays(cam, p.workload.width, p.workload.height) : readRaysCsv(p.workload.raysFile);
        for (const Ray& ray : r.timed) r.timedInvalid.add(ray);
    } else if (cameraRays) {
        r.stream = std::make_unique<CameraPrimaries>(cam, p.workload.width, p.workload.height);
    } else {
        r.stream = std::make_unique<FilePrimaries>(p.workload.raysFile);
    }
    return r;
}

std::string raySource(const Params& p)
{
    return p.workload.raysFile.empty() ? "the camera" : p.workload.raysFile;
}

// The configuration of `grugsim run`, validated: --config, flags, --set.
Params loadParams(const RunOptions& opt, Config& cfg)
{
    if (!opt.configFile.empty()) cfg.load(opt.configFile);
    for (const FlagOverride& f : opt.flagOverrides) cfg.set(f.key, f.value, f.flag);
    for (const auto& s : opt.sets) cfg.setAssignment(s);
    Params p = Params::fromConfig(cfg);
    cfg.checkAllRead();
    return p;
}

// The --out folder, made before the image is built (its outputs come later).
void makeOutDir(const RunOptions& opt)
{
    if (opt.outDir.empty()) return;
    std::error_code ec;
    fs::create_directories(opt.outDir, ec);
    if (ec) throw InputError("--out " + opt.outDir + ": cannot create folder: " + ec.message());
}

// The summary on stdout: the schemes, the ray types and, timed, the machine's figures.
void printSummary(const RunOptions& opt, const nlohmann::json& j, const RunResults& r, const CacheResult& img,
                  bool timed)
{
    std::cout << summaryTable(j, r.stats, r.sharedKernel);
    const std::map<std::string, SchemeReport> reports = schemeReports(j);
    std::cout << rayTypeTable(reports);
    if (timed) std::cout << timedSummary(j["workload"]["mode"].get<std::string>(), reports);
    if (timed && r.stats.size() > 1) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "  simulated in %.3g s: %s (%.3g s of simulation in all)\n", r.timedElapsed,
                      r.sharedKernel ? "the schemes side by side in one kernel"
                      : r.atOnce > 1 ? "the schemes at once, each in its own process"
                                     : "the schemes one after the other, each in its own process",
                      r.timedWall);
        std::cout << buf;
    }
    std::cout << "  image " << (img.fromCache ? "loaded from cache" : "built") << " in " << img.buildSeconds << " s"
              << (opt.outDir.empty() ? "" : "; results in " + opt.outDir) << "\n";
}

} // namespace

int runCommand(const RunOptions& opt)
{
    Config cfg;
    const Params p = loadParams(opt, cfg);
    // Every warning of the run: printed when found, and listed in stats.json.
    std::vector<std::string> warnings;
    auto warn = [&warnings](const std::string& w) {
        std::fprintf(stderr, "grugsim: warning: %s\n", w.c_str());
        warnings.push_back(w);
    };
    for (const std::string& w : p.dram.warnings) warn(w);
    const std::vector<Scheme> schemes = runSchemes(p);
    const bool timed = p.run.mode != RunParams::Mode::Functional;
    const ImageBuildParams bp =
        buildParamsFrom(p, p.run.scheme != RunParams::Scheme::Grug, p.run.scheme != RunParams::Scheme::Kd);
    rejectUnmodelled(p, cfg, timed);
    if (opt.printConfig) {
        std::cout << cfg.resolvedToml(); // every key, checked, as config.resolved.toml would hold it
        return 0;
    }
    checkOutputs(opt, p, cfg);
    const std::string cacheDir = resolveCacheDir(opt.cacheDir); // before any work, like the outputs
    checkMemory(opt, p, schemes.size(), timed);
    TimedSpec spec;
    if (timed) spec = timedSpecFrom(p);
    spec.quiet = opt.quiet;
    spec.progressIntervalS = p.run.progressIntervalS;

    const std::string sceneName = p.workload.scene.empty() ? "proc:default" : p.workload.scene;
    const Scene scene = loadSceneSpec(p.workload.scene, p.workload.camera);
    scene.validate(sceneName);
    for (const std::string& w : sceneWarnings(scene, sceneName)) warn(w);
    if (p.grugBuild.gridFit == GridFit::Bounds) checkMemory(opt, p, schemes.size(), timed, &scene); // its table, now
    const bool cameraRays = p.workload.raysFile.empty();
    const Camera cam = cameraRays ? runCamera(p, scene) : Camera{};
    Primaries rays = openPrimaries(p, cam, timed);
    if (timed)
        if (const std::string w = rays.timedInvalid.warning(raySource(p)); !w.empty()) warn(w);

    // Only the effects the scene calls for (and the config allows) make rays.
    const EffectPolicy policy = effectPolicyFrom(p.effects);
    const EffectReport fx = analyseEffects(scene, policy);
    const SecondaryRays generator(scene, fx, policy, p.run.seed);

    makeOutDir(opt);
    const CacheResult img = buildOrLoadImage(scene, bp, cacheDir);

    const Query query = p.run.query;
    const RunInputs in{opt,
                       p,
                       scene,
                       img.image,
                       schemes,
                       query,
                       generator.any() ? &generator : nullptr,
                       cameraRays,
                       cam,
                       rays.stream.get(),
                       &rays.timed};
    RunResults r = timed ? runTimedMode(in, spec) : runFunctionalMode(in);
    if (timed)
        r.invalid = rays.timedInvalid;
    else if (const std::string w = r.invalid.warning(raySource(p)); !w.empty())
        warn(w); // a streamed run knows its rays only once they are traced
    for (const std::string& w : r.warnings) warn(w);
    nlohmann::json timing;
    const nlohmann::json j = statsJson(in, cfg, img, r, fx, warnings, timing);
    if (!opt.outDir.empty()) writeOutputs(in, cfg, j, timing, r);

    if (!opt.quiet) printSummary(opt, j, r, img, timed);
    if (r.mismatches) {
        std::cerr << "grugsim: " << r.mismatches << " rays got different hits from different schemes (model bug)\n";
        return 3;
    }
    return 0;
}

} // namespace grug
