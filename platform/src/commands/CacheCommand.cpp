#include "CacheCommand.h"

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "geometry/Error.h"
#include "image/ImageBuilder.h"
#include "image/ImageCache.h"
#include "image/MemoryImage.h"

namespace grug {

namespace {

std::string utc(int64_t ns)
{
    const std::time_t t = std::time_t(ns / 1000000000);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
    return buf;
}

struct Described {
    std::string scene = "?", triangles = "", build = "", params = "";
};

// What an image's header says, in a few words; never throws.
Described describeEntry(const CacheEntry& e)
{
    Described d;
    try {
        const ImageFileInfo info = MemoryImage::peek(e.path);
        if (info.version != kImageFormatVersion) {
            d.build = "(file format " + std::to_string(info.version) + ": another grugsim's)";
            return d;
        }
        const nlohmann::json& m = info.manifest;
        if (m.contains("scene")) {
            d.scene = m["scene"].value("name", "?");
            if (m["scene"].contains("triangles")) d.triangles = std::to_string(m["scene"]["triangles"].get<uint64_t>());
        }
        std::string b;
        if (m.contains("kd_build")) b = "kd";
        if (m.contains("grug_build")) {
            const auto& g = m["grug_build"];
            std::ostringstream os;
            os << (b.empty() ? "" : " + ") << "grug ";
            // The grid's real cells, from the header's constants (a bounds grid has fewer
            // than cells_per_axis along some axes), and the table's encoding.
            const GridSpace grid = info.constants.grid();
            if (info.constants.hasGrug && grid.fitMode == GridFit::Bounds)
                os << grid.cells[0] << "x" << grid.cells[1] << "x" << grid.cells[2];
            else
                os << g.value("cells_per_axis", 0) << "^3";
            os << " N" << g.value("fixed_bits", 0) << " " << g.value("threshold", std::string("?")) << ":"
               << g.value("threshold_value", 0);
            if (info.constants.hasGrug && info.constants.tableEncoding != 0)
                os << " " << info.constants.tableLayout().name();
            b += os.str();
        }
        d.build = b.empty() ? "-" : b;
        d.params = m.value("build_params", std::string());
    } catch (const std::exception& ex) {
        d.build = std::string("(unreadable: ") + ex.what() + ")";
    }
    return d;
}

std::string capText(uint64_t cap, const std::string& source)
{
    return formatBytes(cap) + " cap (" + source + ")";
}

std::string capSource()
{
    const char* e = std::getenv(kCacheCapVariable);
    if (e && *e) return std::string(kCacheCapVariable) + "=" + e;
    return std::string("default; set ") + kCacheCapVariable + " to change it";
}

std::string plural(size_t n, const char* word)
{
    return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

// What set the default cache folder, for messages (defaultCacheDir's order).
std::string defaultCacheSource()
{
    for (const char* v : {"GRUG_CACHE_DIR", "XDG_CACHE_HOME", "HOME"})
        if (const char* e = std::getenv(v); e && *e) return std::string("$") + v + " (the default cache folder)";
    return "the default cache folder";
}

} // namespace

void checkCacheFolder(const std::string& dir, const std::string& what)
{
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(dir, ec);
    if (fs::exists(st)) {
        if (!fs::is_directory(st))
            throw InputError(what + " " + dir + ": is " + (fs::is_regular_file(st) ? "a file" : "not a folder") +
                             ", not a folder; give a folder (it is created when missing) or none");
        return;
    }
    // Missing: it is created when an image is saved, which needs a folder above it.
    for (fs::path p = fs::absolute(dir, ec).parent_path(); !p.empty(); p = p.parent_path()) {
        if (fs::exists(p, ec)) {
            if (!fs::is_directory(p, ec))
                throw InputError(what + " " + dir + ": cannot be created: " + p.string() + " is a file");
            return;
        }
        if (p == p.parent_path()) return;
    }
}

std::string resolveCacheDir(const std::string& flagValue)
{
    if (flagValue == "none") return "";
    const std::string dir = flagValue.empty() ? defaultCacheDir() : flagValue;
    if (!dir.empty()) checkCacheFolder(dir, flagValue.empty() ? defaultCacheSource() : "--cache-dir");
    return dir;
}

int cacheCommand(const CacheOptions& opt)
{
    const std::string dir = opt.cacheDir == "none" ? opt.cacheDir : resolveCacheDir(opt.cacheDir);
    if (dir.empty() || dir == "none")
        throw InputError("--cache-dir " + (dir.empty() ? std::string("(default)") : dir) +
                         ": no cache folder (set GRUG_CACHE_DIR or HOME, or give --cache-dir DIR)");
    const uint64_t envCap = cacheCapBytes();

    if (opt.action == "list") {
        const std::vector<CacheEntry> entries = listCache(dir);
        std::printf("memory-image cache %s (least recently used first)\n", dir.c_str());
        if (!entries.empty())
            std::printf("  %-19s  %10s  %-24s %10s  %-28s %s\n", "last use (UTC)", "size", "scene", "triangles",
                        "build", "key");
        for (const CacheEntry& e : entries) {
            const Described d = describeEntry(e);
            std::printf("  %-19s  %10s  %-24s %10s  %-28s %s\n", utc(e.lastUseNs).c_str(), formatBytes(e.bytes).c_str(),
                        d.scene.substr(0, 24).c_str(), d.triangles.c_str(), d.build.c_str(), e.key.c_str());
            if (opt.longFormat && !d.params.empty()) std::printf("      build_params %s\n", d.params.c_str());
        }
        const uint64_t total = cacheBytes(entries);
        std::printf("  %s, %s of the %s%s\n", plural(entries.size(), "image").c_str(), formatBytes(total).c_str(),
                    capText(envCap, capSource()).c_str(),
                    total > envCap ? "; over it: `grugsim cache prune` trims it" : "");
        return 0;
    }

    // prune
    const uint64_t cap = opt.max.empty() ? envCap : parseByteSize(opt.max, "--max");
    const PruneResult r = pruneCache(dir, cap);
    for (const CacheEntry& e : r.evicted) {
        const Described d = describeEntry(e);
        std::printf("  evicted %s  %s  %s (last used %s UTC)\n", e.key.c_str(), formatBytes(e.bytes).c_str(),
                    d.scene.c_str(), utc(e.lastUseNs).c_str());
    }
    if (r.staleTemporaries)
        std::printf("  removed %s left by writers that died\n", plural(r.staleTemporaries, "temporary file").c_str());
    const std::vector<CacheEntry> left = listCache(dir);
    std::printf("memory-image cache %s: %s, %s of the %s; evicted %s (%s)\n", dir.c_str(),
                plural(left.size(), "image").c_str(), formatBytes(cacheBytes(left)).c_str(),
                capText(cap, opt.max.empty() ? capSource() : "--max " + opt.max).c_str(),
                plural(r.evicted.size(), "image").c_str(), formatBytes(r.bytesBefore - r.bytesAfter).c_str());
    return 0;
}

} // namespace grug
