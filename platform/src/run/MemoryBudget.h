// The memory a run will hold, estimated before any work from the frame size, the
// number of rays a timed run keeps and the GrUG hash table, against the bound
// run.max_memory_mb (0 = auto: 3/4 of the machine's physical memory, or of a lower
// cgroup limit). A run over the bound stops at once with an InputError (exit 2)
// that names the keys to change, instead of failing with std::bad_alloc later.
//
// What is counted (bytes per unit; the constants are the sizes of the structures the
// run holds, see MemoryBudget.cpp):
//  * camera rays: the frame's layers (colour, depth, id, normal, reads and cycles per
//    scheme) and the PNG buffers, per pixel;
//  * a timed run: every primary ray, its job and its result in each machine, for the
//    whole simulation (secondary rays add to this as they are spawned);
//  * a functional run streams its rays in chunks: a fixed buffer, whatever the count;
//  * GrUG: the hash table (tableEstimateBytes): direct, nx * ny * nz entries of 4 bytes
//    (grid_cells^3 for the pow2 fit; for the bounds fit the counts are known only from
//    the scene's box, so the table is checked once the scene is loaded, before the
//    image is built); brick, its first level and the build's slabs (its second level
//    grows with the group boundaries and is known only once built, like the forest);
//  * a timed run with caches: their tags, 24 bytes a line (cacheTagBytes).
// The scene and the rest of its memory image are not known before loading and are
// not counted; nor are the rays of a rays file that is a pipe (read once, by the run).
#pragma once

#include <cstdint>
#include <string>

namespace grug {

struct Params;
struct GrugBuildCfg;

// Bytes of a timed run's result per ray (RayResult in modules/core/engine/CoreEngine.h;
// TimedRun.cpp checks the size at compile time).
constexpr uint64_t kTimedResultBytes = 48;

// Physical memory of the machine, or the cgroup limit when lower; 0 when unknown.
uint64_t physicalMemoryBytes();

// The bound in bytes of run.max_memory_mb (0 = auto), and how it was chosen.
struct MemoryBound {
    uint64_t bytes = 0;
    std::string why; // "run.max_memory_mb = 512" or "run.max_memory_mb = 0 (auto: 3/4 of 23.5 GB ...)"
};
MemoryBound memoryBound(int64_t maxMemoryMb, uint64_t physicalBytes);

struct RunShape {
    bool timed = false;
    int schemes = 1;
    bool grug = false; // the hash table is built and held
    bool cameraRays = true;
    uint64_t pixels = 0;   // camera rays: width * height
    uint64_t fileRays = 0; // a timed run from a rays file: rays in it
    // The grid's cells per axis when known: always for the pow2 fit (grid_cells each,
    // filled by checkRunMemory when 0), for the bounds fit once the scene is loaded
    // (GridSpace::fit); {0, 0, 0} for a bounds grid before that: no table counted yet.
    uint32_t cells[3] = {0, 0, 0};
    int buildThreads = 1; // image build threads (the brick encoder's slabs)
};

struct MemoryEstimate {
    uint64_t frameBytes = 0, rayBytes = 0, tableBytes = 0, bufferBytes = 0;
    uint64_t cacheBytes = 0; // tags of the caches a timed run models (cacheTagBytes)
    uint64_t bytesPerPixel = 0, bytesPerRay = 0;
    uint64_t total() const { return frameBytes + rayBytes + tableBytes + bufferBytes + cacheBytes; }
};
// Bytes of cache tags per line (CacheModel's Way: line, LRU stamp, valid).
constexpr uint64_t kCacheTagBytesPerLine = 24;
// The tags of every enabled cache of one machine (L1 per core, L2, table cache) times
// `schemes` machines.
uint64_t cacheTagBytes(const Params& p, int schemes);
// The GrUG table of a grid of cells[3] cells per axis, in build.grug.table's encoding:
// direct, 4 bytes a cell; brick, 4 bytes a brick (b_a = ceil(n_a / table_brick)) plus
// the build's slabs, buildThreads x table_brick x ny x nz entries (the second level,
// a block per non-uniform brick, is not known before the build and is not counted).
uint64_t tableEstimateBytes(const GrugBuildCfg& g, const uint32_t cells[3], int buildThreads);
MemoryEstimate estimateRunMemory(const RunShape& shape, uint64_t tableBytes);

// Throws InputError when the estimate exceeds the bound, naming what to change:
// workload.width/height for a frame, workload.rays_file (and run.mode) for a timed
// run's rays, build.grug.grid_cells (or build.grug.table) for the table, and always
// run.max_memory_mb.
void checkRunMemory(const Params& p, const RunShape& shape, const MemoryBound& bound);

// "1.50 GB" (10^9 bytes), "12.0 MB", "800 kB", "12 B".
std::string bytesText(uint64_t bytes);

} // namespace grug
