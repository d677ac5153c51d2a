// The functional mode on any number of rays in bounded memory: primary rays are read
// (from the rays file) or made (for a camera frame) a chunk at a time; each chunk is
// traced by every scheme with its secondary rays, compared scheme against scheme,
// handed to the caller (hits file, frame layers), and dropped. Results are those of
// runFunctionalJobs on all rays at once: every figure is a sum over rays, the
// distributions are histograms, and a ray's children depend only on it and its hit.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "FunctionalRun.h"
#include "rays/RayGen.h"

namespace grug {

// Primary rays per chunk, and the bytes a chunk's buffers take per job and scheme (job,
// hit, read count, the maps that match schemes and shade pixels, and room for a few
// children per primary): the whole buffer of a run is about their product.
constexpr size_t kStreamChunkRays = 16384;
constexpr uint64_t kStreamBytesPerJob = 512;

// Primary rays, a chunk at a time.
class PrimaryRays {
public:
    virtual ~PrimaryRays() = default;
    // Replaces `out` with the next rays (at most `max`); false when there are none left.
    virtual bool next(std::vector<Ray>& out, size_t max) = 0;
};

// A camera frame's rays, row-major, as primaryRays() makes them.
class CameraPrimaries final : public PrimaryRays {
public:
    CameraPrimaries(const Camera& cam, int width, int height) : m_cam(cam), m_width(width), m_height(height) {}
    bool next(std::vector<Ray>& out, size_t max) override;

private:
    Camera m_cam;
    int m_width, m_height;
    uint64_t m_next = 0;
};

// The rays of a RAYS.csv file, read as they are traced.
class FilePrimaries final : public PrimaryRays {
public:
    explicit FilePrimaries(const std::string& path) : m_reader(path) {}
    bool next(std::vector<Ray>& out, size_t max) override;

private:
    RaysCsvReader m_reader;
};

// Whether the schemes agree ray for ray, matched by the rays' names (pixel, path):
// secondary rays finish in different orders in different machines. Fed whole ray
// trees at a time (a chunk, or a whole timed run); prints the first disagreement.
class HitComparison {
public:
    explicit HitComparison(std::vector<Scheme> schemes);
    void add(const std::vector<std::vector<RayJob>>& jobs, const std::vector<std::vector<Hit>>& hits);
    // Hits that differ or rays one scheme lacks, plus one per scheme whose ray count differs.
    uint64_t mismatches() const;

private:
    std::vector<Scheme> m_schemes;
    std::vector<bool> m_countDiffers;
    uint64_t m_mismatches = 0;
    bool m_reported = false;
};

// One chunk: primary i of it is ray (and pixel) firstRay + i; jobs[s] holds scheme s's
// jobs, the chunk's primaries first, then their children in spawn order.
struct ChunkResults {
    uint64_t firstRay = 0;
    size_t primaries = 0;
    std::vector<std::vector<RayJob>> jobs;
    std::vector<std::vector<Hit>> hits;                // per scheme, per job
    std::vector<std::vector<uint32_t>> traversalReads; // per scheme, per job
};

struct StreamOptions {
    std::vector<Scheme> schemes;
    Query query = Query::Closest;
    const SecondaryRays* secondary = nullptr;
    size_t chunkRays = kStreamChunkRays;
    uint32_t burstBytes = 0; // DRAM burst size for SchemeStats::bursts; 0 = not counted
    // Optional: ticks once per job traced; its total is expectedPrimaries per scheme plus
    // the secondary rays spawned so far (0 = unknown: the jobs traced so far). It is
    // finished when the stream ends.
    Progress* progress = nullptr;
    uint64_t expectedPrimaries = 0;
};

struct StreamOutcome {
    std::vector<SchemeStats> stats; // per scheme, without per-ray vectors (histograms instead)
    uint64_t primaries = 0;
    uint64_t mismatches = 0;
};

// Runs every ray of `rays`; `onChunk` (optional) sees each chunk before it is dropped.
StreamOutcome runFunctionalStream(const MemoryImage& img, PrimaryRays& rays, const StreamOptions& opt,
                                  const std::function<void(const ChunkResults&)>& onChunk);

} // namespace grug
