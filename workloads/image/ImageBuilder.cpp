#include "image/ImageBuilder.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <system_error>
#include <thread>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "geometry/Hash.h"
#include "image/ImageCache.h"

#include <unistd.h>

namespace fs = std::filesystem;

namespace grug {

namespace {

std::vector<uint8_t> triangleBytes(const Scene& s)
{
    std::vector<uint8_t> out(s.triangles.size() * kTriangleBytes);
    uint8_t* p = out.data();
    for (const auto& t : s.triangles)
        for (int k = 0; k < 3; ++k) {
            std::memcpy(p, &s.positions[t[k]], 12);
            p += 12;
        }
    return out;
}

nlohmann::json kdStatsJson(const KdBuildStats& s)
{
    return {{"nodes", s.nodes},
            {"interior_nodes", s.interiorNodes},
            {"leaves", s.leaves},
            {"empty_leaves", s.emptyLeaves},
            {"leaf_refs", s.leafRefs},
            {"max_depth", s.maxDepth},
            {"avg_leaf_depth", s.avgLeafDepth},
            {"sah_cost", s.sahCost},
            {"leaf_histogram", s.leafHistogram}};
    // Build wall time is not part of the manifest: an image's bytes are deterministic.
}

} // namespace

std::string ImageBuildParams::canonical() const
{
    std::ostringstream os;
    os.precision(17);
    os << "format=" << kImageLayoutVersion << ";kd=" << buildKd << ";kt=" << kd.traversalCost
       << ";ki=" << kd.intersectCost << ";eb=" << kd.emptyBonus << ";md=" << kd.maxDepth << ";mlp=" << kd.maxLeafPrims
       << ";grug=" << buildGrug;
    if (buildGrug) {
        const KdBuildParams& st = grug.subtree;
        os << ";k=" << grug.log2Cells << ";n=" << grug.fixedBits;
        if (grug.gridFit != GridFit::Pow2) os << ";fit=" << gridFitName(grug.gridFit); // pow2 keys stay as they were
        if (grug.table != TableEncoding::Direct)                                       // direct keys stay as they were
            os << ";table=" << tableEncodingName(grug.table) << ";tb=" << grug.tableBrickLog2;
        os << ";th=" << thresholdName(grug.threshold) << ";thv=" << grug.thresholdValue
           << ";margin=" << grug.effectiveMargin() << ";skt=" << st.traversalCost << ";ski=" << st.intersectCost
           << ";seb=" << st.emptyBonus << ";smd=" << st.maxDepth << ";smlp=" << st.maxLeafPrims;
    }
    return os.str();
}

int imageThreads()
{
    const char* e = std::getenv("GRUG_THREADS");
    if (e && *e) {
        char* end = nullptr;
        errno = 0;
        const long v = std::strtol(e, &end, 10);
        if (errno != 0 || end == e || *end != '\0' || v < 1 || v > 1024)
            throw InputError(std::string("GRUG_THREADS=") + e + ": expected a whole number of threads from 1 to 1024");
        return int(v);
    }
    return int(std::max(1u, std::thread::hardware_concurrency()));
}

MemoryImage buildImage(const Scene& scene, const ImageBuildParams& pIn)
{
    ImageBuildParams p = pIn;
    const int threads = p.threads > 0 ? p.threads : imageThreads();
    p.kd.threads = threads;
    p.grug.threads = threads;
    p.grug.subtree.threads = threads;
    MemoryImage img;
    const Aabb box = scene.bounds();
    for (int a = 0; a < 3; ++a) {
        img.constants.sceneLo[a] = box.empty() ? 0.0f : box.lo[a];
        img.constants.sceneHi[a] = box.empty() ? 0.0f : box.hi[a];
    }
    img.setRegion(Region::Triangles, triangleBytes(scene), kTriangleBytes);
    img.manifest["scene"] = {
        {"name", scene.name}, {"triangles", scene.triangles.size()}, {"content_hash", hex64(scene.contentHash())}};
    img.manifest["build_params"] = p.canonical();
    // The kd tree and the GrUG forest are independent: with threads to spare they are
    // built at the same time (each also uses threads inside). Their bytes do not depend on it.
    KdTree tree;
    std::exception_ptr kdError;
    auto kdBuild = [&]() {
        try {
            std::vector<uint32_t> prims(scene.triangles.size());
            std::iota(prims.begin(), prims.end(), 0u);
            tree = buildKdTree(scene, prims, toDouble(img.constants.sceneBox()), p.kd);
        } catch (...) {
            kdError = std::current_exception();
        }
    };
    std::thread kdThread;
    if (p.buildKd) {
        if (threads > 1 && p.buildGrug) {
            try {
                kdThread = std::thread(kdBuild);
            } catch (const std::system_error&) {
                kdBuild(); // no thread to be had: one after the other
            }
        } else {
            kdBuild();
        }
    }
    GrugForest f;
    std::exception_ptr grugError;
    if (p.buildGrug) {
        try {
            f = buildGrug(scene, p.grug);
        } catch (...) {
            grugError = std::current_exception();
        }
    }
    if (kdThread.joinable()) kdThread.join();
    if (kdError) std::rethrow_exception(kdError);
    if (grugError) std::rethrow_exception(grugError);
    if (p.buildKd) {
        img.setRegion(Region::KdNodes, std::move(tree.nodes), kKdNodeBytes);
        img.setRegion(Region::KdLeafLists, std::move(tree.leafIndices), kLeafIndexBytes);
        img.constants.hasKd = 1;
        img.constants.kdRoot = 0;
        img.manifest["kd_build"] = kdStatsJson(tree.stats);
    }
    if (p.buildGrug) {
        img.setRegion(Region::GrugNodes, std::move(f.nodes), kKdNodeBytes);
        img.setRegion(Region::GrugLeafLists, std::move(f.leafIndices), kLeafIndexBytes);
        img.setRegion(Region::GrugRecords, std::move(f.records), kGroupRecordBytes);
        if (f.tableLayout.encoding == TableEncoding::Direct) {
            img.setRegion(Region::HashTable, std::move(f.table), kHashEntryBytes);
        } else {
            img.setRegion(Region::TableBricks, std::move(f.tableBricks), f.tableLayout.level1Bytes());
            img.setRegion(Region::TableCells, std::move(f.tableCells), kTableEntryBytes);
        }
        ImageConstants& c = img.constants;
        c.tableEncoding = f.tableLayout.word();
        c.hasGrug = 1;
        c.setGrid(f.grid);
        c.marginUnits = f.marginUnits;
        c.grugRecords = uint32_t(img.elements(Region::GrugRecords));
        const GrugBuildStats& g = f.stats;
        img.manifest["grug_build"] = {{"cells_per_axis", f.grid.maxCellsPerAxis()},
                                      {"fixed_bits", f.grid.bits},
                                      {"margin_units", f.marginUnits},
                                      {"threshold", thresholdName(p.grug.threshold)},
                                      {"threshold_value", p.grug.thresholdValue},
                                      {"groups", g.groups},
                                      {"empty_groups", g.emptyGroups},
                                      {"aligned_nodes", g.alignedNodes},
                                      {"max_aligned_depth", g.maxAlignedDepth},
                                      {"subtree_nodes", g.subtreeNodes},
                                      {"subtree_leaf_refs", g.subtreeLeafRefs},
                                      {"max_subtree_depth", g.maxSubtreeDepth},
                                      {"mean_cells_per_group", g.meanCellsPerGroup},
                                      {"mean_triangles_per_group", g.meanTrianglesPerGroup}};
    }
    img.layout();
    return img;
}

std::string defaultCacheDir()
{
    if (const char* e = std::getenv("GRUG_CACHE_DIR"); e && *e) return e;
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/grugsim";
    if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/grugsim";
    return "";
}

CacheResult buildOrLoadImage(const Scene& scene, const ImageBuildParams& p, const std::string& cacheDir)
{
    CacheResult r;
    // Bad settings are reported before any work.
    const int threads = p.threads > 0 ? p.threads : imageThreads();
    const uint64_t cap = cacheDir.empty() ? 0 : cacheCapBytes();
    Fnv1a h;
    h.add(scene.contentHash());
    h.add(p.canonical());
    // The file format too: grugsims of different formats can share a folder without
    // rebuilding each other's images (each evicts the other's like any image, by age).
    h.add(std::string(";file=") + std::to_string(kImageFormatVersion));
    r.key = hex64(h.value());
    const auto t0 = std::chrono::steady_clock::now();
    fs::path file;
    if (!cacheDir.empty()) {
        file = fs::path(cacheDir) / ("img-" + r.key + ".grugimg");
        std::error_code ec;
        if (fs::exists(file, ec)) {
            try {
                r.image = MemoryImage::load(file.string(), threads);
                r.fromCache = true;
                touchCacheEntry(file.string()); // last use, for eviction
            } catch (const InputError&) {
                // A stale (other format version) or damaged entry is rebuilt, never trusted.
                r.fromCache = false;
            }
        }
    }
    if (!r.fromCache) {
        ImageBuildParams bp = p;
        bp.threads = threads;
        r.image = buildImage(scene, bp);
        if (!cacheDir.empty()) {
            std::error_code ec;
            fs::create_directories(cacheDir, ec);
            try {
                r.image.save(file.string());
                // The manifest beside the image, for people and scripts.
                const std::string man = r.image.describe().dump(2) + "\n";
                const fs::path mpath = fs::path(cacheDir) / ("img-" + r.key + ".json");
                const fs::path tmp = mpath.string() + ".tmp." + std::to_string(::getpid());
                {
                    std::ofstream f(tmp, std::ios::trunc);
                    f << man;
                }
                fs::rename(tmp, mpath, ec);
                // The cache grew: back under the cap, least recently used first, never this image.
                r.evicted = pruneCache(cacheDir, cap, r.key).evicted.size();
            } catch (const InputError&) {
                // The cache is an optimisation: failing to write it is not an error.
            } catch (const fs::filesystem_error&) {
            }
        }
    }
    r.buildSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
}

} // namespace grug
