#include "RunCommand.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "AtomicFile.h"
#include "FunctionalRun.h"
#include "ImageOutput.h"
#include "Report.h"
#include "SceneSource.h"
#include "geometry/Error.h"
#include "geometry/Hash.h"
#include "image/ImageBuilder.h"
#include "rays/RayGen.h"

namespace fs = std::filesystem;

namespace grug {

namespace {

constexpr int kStatsSchemaVersion = 1;

nlohmann::json optionsJson(const RunOptions& o, const std::string& sceneResolved, const ImageBuildParams& bp)
{
    return {{"scene", sceneResolved},
            {"camera", o.camera},
            {"width", o.width},
            {"height", o.height},
            {"rays", o.raysFile},
            {"scheme", o.scheme},
            {"query", o.query},
            {"mode", "functional"},
            {"grug",
             {{"grid_cells", o.gridCells},
              {"fixed_bits", o.fixedBits},
              {"threshold", o.threshold},
              {"threshold_value", o.thresholdValue},
              {"margin_units", bp.grug.effectiveMargin()}}}};
}

ImageBuildParams buildParamsFrom(const RunOptions& o)
{
    ImageBuildParams bp;
    if (o.gridCells <= 0 || (o.gridCells & (o.gridCells - 1)) != 0 || o.gridCells > (1 << kMaxGridLog2))
        throw InputError("--grid: " + std::to_string(o.gridCells) + " is not a power of two in 1.." +
                         std::to_string(1 << kMaxGridLog2));
    int k = 0;
    while ((1 << k) < o.gridCells) ++k;
    bp.grug.log2Cells = k;
    if (o.fixedBits < kMinFixedBits || o.fixedBits > kMaxFixedBits || o.fixedBits < k)
        throw InputError("--fixed-bits: " + std::to_string(o.fixedBits) + " must be in " +
                         std::to_string(kMinFixedBits) + ".." + std::to_string(kMaxFixedBits) +
                         " and at least log2 of --grid (" + std::to_string(k) + ")");
    bp.grug.fixedBits = o.fixedBits;
    if (!parseThreshold(o.threshold, bp.grug.threshold))
        throw InputError("--threshold: '" + o.threshold + "' is not one of sah, prims, cells, depth");
    bp.grug.thresholdValue = o.thresholdValue;
    bp.grug.marginUnits = o.marginUnits;
    // Build only what the run needs.
    bp.buildKd = o.scheme != "grug";
    bp.buildGrug = o.scheme != "kd";
    return bp;
}

FrameLayers shade(const Scene& scene, const std::vector<Ray>& rays, const std::vector<Hit>& hits, int w, int h)
{
    FrameLayers f;
    f.resize(w, h);
    for (size_t i = 0; i < hits.size(); ++i) {
        const Hit& hit = hits[i];
        if (!hit.valid()) {
            for (int k = 0; k < 3; ++k) f.color[3 * i + size_t(k)] = 0.05f;
            continue;
        }
        const auto& tri = scene.triangles[size_t(hit.prim)];
        const glm::vec3 a = scene.positions[tri[0]], b = scene.positions[tri[1]], c = scene.positions[tri[2]];
        glm::vec3 n = glm::cross(b - a, c - a);
        const float len = glm::length(n);
        n = len > 0.0f ? n / len : glm::vec3(0, 1, 0);
        const Material& m = scene.materials[scene.triMaterial[size_t(hit.prim)]];
        const float cosine = std::abs(glm::dot(n, glm::normalize(rays[i].d)));
        const glm::vec3 col = m.baseColor * (0.15f + 0.85f * cosine) + m.emissive * m.emissiveStrength;
        for (int k = 0; k < 3; ++k) {
            f.color[3 * i + size_t(k)] = col[k];
            f.normal[3 * i + size_t(k)] = n[k];
        }
        f.depth[i] = hit.t;
        f.primId[i] = uint32_t(hit.prim);
    }
    return f;
}

} // namespace

int runCommand(const RunOptions& opt)
{
    std::vector<Scheme> schemes;
    if (opt.scheme == "both") schemes = {Scheme::Kd, Scheme::Grug};
    else {
        Scheme s;
        if (!parseScheme(opt.scheme, s))
            throw InputError("--scheme: '" + opt.scheme + "' is not one of kd, grug, both");
        schemes = {s};
    }
    Query query;
    if (opt.query == "closest") query = Query::Closest;
    else if (opt.query == "any") query = Query::Any;
    else throw InputError("--query: '" + opt.query + "' is not one of closest, any");
    if (opt.raysFile.empty() && (opt.width <= 0 || opt.height <= 0 || opt.width > 16384 || opt.height > 16384))
        throw InputError("--width/--height: " + std::to_string(opt.width) + "x" + std::to_string(opt.height) +
                         " is outside 1..16384");

    const ImageBuildParams bp = buildParamsFrom(opt);
    const Scene scene = loadSceneSpec(opt.scene, opt.camera);
    scene.validate(opt.scene.empty() ? "proc:default" : opt.scene);
    const std::string sceneName = opt.scene.empty() ? "proc:default" : opt.scene;

    std::vector<Ray> rays;
    Camera cam;
    const bool cameraRays = opt.raysFile.empty();
    if (cameraRays) {
        cam = chooseCamera(scene, opt.camera, float(opt.width) / float(opt.height));
        rays = primaryRays(cam, opt.width, opt.height);
    } else {
        rays = readRaysCsv(opt.raysFile);
    }

    if (!opt.outDir.empty()) {
        std::error_code ec;
        fs::create_directories(opt.outDir, ec);
        if (ec) throw InputError("--out " + opt.outDir + ": cannot create folder: " + ec.message());
    }

    const std::string cacheDir = opt.cacheDir == "none" ? "" : (opt.cacheDir.empty() ? defaultCacheDir() : opt.cacheDir);
    const CacheResult img = buildOrLoadImage(scene, bp, cacheDir);

    std::vector<SchemeStats> stats;
    std::vector<std::vector<Hit>> hits(schemes.size());
    for (size_t s = 0; s < schemes.size(); ++s)
        stats.push_back(runFunctional(img.image, schemes[s], rays, query, &hits[s]));

    // Every scheme must agree with the first, hit for hit (any-hit: hit or miss).
    uint64_t mismatches = 0;
    for (size_t s = 1; s < schemes.size(); ++s)
        for (size_t i = 0; i < rays.size(); ++i) {
            const bool same = query == Query::Closest ? sameHit(hits[0][i], hits[s][i])
                                                      : hits[0][i].valid() == hits[s][i].valid();
            if (!same) ++mismatches;
        }

    if (!opt.hitsFile.empty()) writeFileAtomic(opt.hitsFile, hitsCsv(hits[0]));

    nlohmann::json j;
    j["schema_version"] = kStatsSchemaVersion;
    j["grugsim_version"] = GRUGSIM_VERSION;
    j["config"] = optionsJson(opt, sceneName, bp);
    const Aabb sb = scene.bounds();
    j["scene"] = {{"source", sceneName},
                  {"name", scene.name},
                  {"content_hash", hex64(scene.contentHash())},
                  {"triangles", scene.triangles.size()},
                  {"bounds", {{sb.lo.x, sb.lo.y, sb.lo.z}, {sb.hi.x, sb.hi.y, sb.hi.z}}},
                  {"warnings", scene.warnings}};
    j["image"] = img.image.describe();
    j["image"]["cache_key"] = img.key;
    j["memory_mb"] = figure5Json(img.image);
    nlohmann::json timing;
    timing["image"] = {{"from_cache", img.fromCache}, {"seconds", img.buildSeconds}};
    j["workload"] = {{"kind", cameraRays ? "camera" : "file"},
                     {"camera", cameraRays ? cam.name : ""},
                     {"rays", rays.size()},
                     {"query", opt.query}};
    for (const auto& st : stats) {
        j["schemes"][schemeName(st.scheme)] = schemeStatsJson(st);
        timing["schemes"][schemeName(st.scheme)] = schemeTimingJson(st);
    }
    j["hits_agree"] = mismatches == 0;
    j["hit_mismatches"] = mismatches;

    if (!opt.outDir.empty()) {
        writeFileAtomic((fs::path(opt.outDir) / "stats.json").string(), j.dump(2) + "\n");
        writeFileAtomic((fs::path(opt.outDir) / "timing.json").string(), timing.dump(2) + "\n");
        if (cameraRays) {
            FrameLayers f = shade(scene, rays, hits[0], opt.width, opt.height);
            for (const auto& st : stats) {
                std::vector<float> v(st.traversalReadsPerRay.begin(), st.traversalReadsPerRay.end());
                f.scalars.push_back({std::string("reads_") + schemeName(st.scheme), v});
            }
            writeExr((fs::path(opt.outDir) / "frame.exr").string(), f);
            writePngColor((fs::path(opt.outDir) / "color.png").string(), f);
            writePngFalseColor((fs::path(opt.outDir) / "reads.png").string(), opt.width, opt.height,
                               f.scalars.front().second);
        }
    }

    if (!opt.quiet) {
        std::cout << summaryTable(j, stats);
        std::cout << "  image " << (img.fromCache ? "loaded from cache" : "built") << " in " << img.buildSeconds
                  << " s" << (opt.outDir.empty() ? "" : "; results in " + opt.outDir) << "\n";
    }
    if (mismatches) {
        std::cerr << "grugsim: " << mismatches << " rays got different hits from different schemes (model bug)\n";
        return 3;
    }
    return 0;
}

} // namespace grug
