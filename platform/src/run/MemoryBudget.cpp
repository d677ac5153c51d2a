#include "MemoryBudget.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "FunctionalStream.h"
#include "Params.h"
#include "geometry/Error.h"
#include "rays/RayJobs.h"

namespace grug {

namespace {

// A limit file of cgroup v2 (memory.max) or v1 (memory.limit_in_bytes); 0 = none.
uint64_t cgroupLimit(const char* path)
{
    std::ifstream f(path);
    std::string s;
    if (!(f >> s) || s == "max") return 0;
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
    return end && *end == '\0' ? uint64_t(v) : 0;
}

// Per pixel of a camera frame: colour (3 floats), depth, primitive id, normal (3 floats),
// a reads layer per scheme (and a cycles layer per scheme when timed), and the PNG
// writers' buffers (a float copy for the scale, 3 bytes of RGB), one at a time.
uint64_t bytesPerPixel(const RunShape& s)
{
    const uint64_t layers = 3 * 4 + 4 + 4 + 3 * 4 + uint64_t(s.schemes) * 4 * (s.timed ? 2 : 1);
    return layers + 4 + 3;
}

// Per primary ray of a timed run, held for the whole simulation: the ray, its job, and
// in every machine a copy of the job and its result; after the run each scheme's hit,
// cycles and read counts, the hash map that matches schemes ray by ray (a node of
// about 56 bytes) and the shading's colour and normal.
uint64_t bytesPerTimedRay(const RunShape& s)
{
    const uint64_t perScheme = sizeof(RayJob) + kTimedResultBytes + sizeof(Hit) + 4 + 8;
    return sizeof(Ray) + sizeof(RayJob) + uint64_t(s.schemes) * perScheme + 56 + 24;
}

} // namespace

uint64_t physicalMemoryBytes()
{
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    uint64_t bytes = pages > 0 && page > 0 ? uint64_t(pages) * uint64_t(page) : 0;
    for (const char* p : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
        const uint64_t lim = cgroupLimit(p);
        if (lim > 0 && (bytes == 0 || lim < bytes)) bytes = lim;
    }
    return bytes;
}

MemoryBound memoryBound(int64_t maxMemoryMb, uint64_t physicalBytes)
{
    MemoryBound b;
    if (maxMemoryMb > 0) {
        b.bytes = uint64_t(maxMemoryMb) * 1000000;
        b.why = "run.max_memory_mb = " + std::to_string(maxMemoryMb);
    } else if (physicalBytes > 0) {
        b.bytes = physicalBytes / 4 * 3;
        b.why = "run.max_memory_mb = 0 (auto: 3/4 of the " + bytesText(physicalBytes) + " of physical memory, " +
                bytesText(b.bytes) + ")";
    } else {
        b.bytes = UINT64_MAX;
        b.why = "run.max_memory_mb = 0 (auto: physical memory unknown, no bound)";
    }
    return b;
}

uint64_t tableEstimateBytes(const GrugBuildCfg& g, const uint32_t cells[3], int buildThreads)
{
    const uint64_t n[3] = {cells[0], cells[1], cells[2]};
    if (g.table == TableEncoding::Direct) return n[0] * n[1] * n[2] * kHashEntryBytes;
    const uint64_t b = g.tableBrick;
    const uint64_t bricks = ((n[0] + b - 1) / b) * ((n[1] + b - 1) / b) * ((n[2] + b - 1) / b);
    const uint64_t slabs = uint64_t(std::max(1, buildThreads)) * std::min(b, n[0]) * n[1] * n[2];
    const uint64_t entry = g.table == TableEncoding::BrickKd ? kBrickKdEntryBytes : kTableEntryBytes;
    return bricks * entry + slabs * kTableEntryBytes;
}

MemoryEstimate estimateRunMemory(const RunShape& s, uint64_t tableBytes)
{
    MemoryEstimate e;
    if (s.cameraRays) {
        e.bytesPerPixel = bytesPerPixel(s);
        e.frameBytes = s.pixels * e.bytesPerPixel;
    }
    const uint64_t rays = s.cameraRays ? s.pixels : s.fileRays;
    if (s.timed) {
        e.bytesPerRay = bytesPerTimedRay(s);
        e.rayBytes = rays * e.bytesPerRay;
    } else {
        e.bufferBytes = kStreamChunkRays * kStreamBytesPerJob * uint64_t(s.schemes);
    }
    if (s.grug) e.tableBytes = tableBytes;
    return e;
}

uint64_t cacheTagBytes(const Params& p, int schemes)
{
    uint64_t lines = 0;
    if (p.l1.enabled) lines += uint64_t(p.l1.sizeKib) * 1024 / p.l1.lineBytes * uint64_t(p.core.count);
    if (p.l2.enabled) lines += uint64_t(p.l2.sizeKib) * 1024 / p.l2.lineBytes;
    if (p.table.inDram && p.table.cacheKib > 0) lines += uint64_t(p.table.cacheKib) * 1024 / p.table.cacheLineBytes;
    return lines * kCacheTagBytesPerLine * uint64_t(schemes);
}

void checkRunMemory(const Params& p, const RunShape& s, const MemoryBound& bound)
{
    const GrugBuildCfg& g = p.grugBuild;
    uint32_t cells[3] = {s.cells[0], s.cells[1], s.cells[2]};
    if (!cells[0] && g.gridFit == GridFit::Pow2) cells[0] = cells[1] = cells[2] = g.gridCells;
    const uint64_t tableBytes = cells[0] ? tableEstimateBytes(g, cells, s.buildThreads) : 0; // bounds: once loaded
    MemoryEstimate e = estimateRunMemory(s, tableBytes);
    if (s.timed) e.cacheBytes = cacheTagBytes(p, s.schemes);
    if (e.total() <= bound.bytes) return;
    std::ostringstream m;
    m << "the run needs an estimated " << bytesText(e.total()) << ", more than " << bound.why << " allows: ";
    std::string fix;
    const uint64_t rays = e.frameBytes + e.rayBytes;
    if (e.cacheBytes >= rays && e.cacheBytes >= e.tableBytes && e.cacheBytes >= e.bufferBytes) {
        m << "the cache tags take " << bytesText(e.cacheBytes)
          << " (cache.l1.size_kib x core.count, cache.l2.size_kib, "
          << "table_memory.cache_kib; " << kCacheTagBytesPerLine << " B a line)";
        fix = "smaller caches";
    } else if (rays >= e.tableBytes && rays >= e.bufferBytes && s.cameraRays) {
        m << "workload.width x workload.height = " << p.workload.width << " x " << p.workload.height << " = "
          << s.pixels << " pixels at " << e.bytesPerPixel + e.bytesPerRay << " B each"
          << (s.timed ? " (a timed run holds every ray)" : "");
        fix = "a smaller workload.width and workload.height";
    } else if (rays >= e.tableBytes && rays >= e.bufferBytes) {
        m << "workload.rays_file " << p.workload.raysFile << " holds " << s.fileRays << " rays, at " << e.bytesPerRay
          << " B each in a timed run (run.mode = " << modeName(p.run.mode)
          << " holds every ray for the whole simulation)";
        fix = "fewer rays, or run.mode = \"functional\" (which streams the rays file)";
    } else if (e.tableBytes >= e.bufferBytes) {
        m << "the GrUG hash table of build.grug.grid_cells = " << g.gridCells;
        if (g.gridFit == GridFit::Bounds)
            m << " (grid_fit = \"bounds\": " << cells[0] << " x " << cells[1] << " x " << cells[2] << " cells)";
        m << ", build.grug.table = \"" << tableEncodingName(g.table) << "\", takes " << bytesText(e.tableBytes);
        fix = g.table == TableEncoding::Direct ? "a smaller build.grug.grid_cells, build.grug.table = \"brick\""
                                               : "a smaller build.grug.grid_cells";
    } else {
        m << "the functional run's ray buffers take " << bytesText(e.bufferBytes);
    }
    if (e.tableBytes * 10 > e.total() && fix.find("grid_cells") == std::string::npos)
        m << ", plus " << bytesText(e.tableBytes) << " of GrUG hash table";
    m << (fix.empty() ? "; raise run.max_memory_mb" : "; use " + fix + ", or raise run.max_memory_mb");
    throw InputError(m.str());
}

std::string bytesText(uint64_t bytes)
{
    char buf[32];
    const double b = double(bytes);
    if (b >= 1e9)
        std::snprintf(buf, sizeof buf, "%.2f GB", b / 1e9);
    else if (b >= 1e6)
        std::snprintf(buf, sizeof buf, "%.1f MB", b / 1e6);
    else if (b >= 1e3)
        std::snprintf(buf, sizeof buf, "%.0f kB", b / 1e3);
    else
        std::snprintf(buf, sizeof buf, "%llu B", static_cast<unsigned long long>(bytes));
    return buf;
}

} // namespace grug
