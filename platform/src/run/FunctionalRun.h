// The functional mode: no timing, only counts. Each kernel request is answered at
// once from the memory image. This is the paper's own kind of simulator, and the
// reference every timed mode must match hit for hit and read for read.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "Kernel.h"
#include "Progress.h"
#include "image/MemoryImage.h"
#include "rays/RayJobs.h"

namespace grug {

enum class Scheme : uint8_t { Kd, Grug };
const char* schemeName(Scheme s);

// Kernels read through the memory image only; the image's constants are their registers.
std::unique_ptr<Kernel> makeKernel(Scheme s, const MemoryImage& img);

// Figures of one ray type (primary, shadow, ...). Only types that occur are reported.
struct TypeStats {
    uint64_t rays = 0, hits = 0, reads = 0, traversalReads = 0, bytes = 0, triTests = 0;
    uint64_t cycles = 0; // timed modes: summed ray latencies in core cycles
};

// How often each value occurred: exact percentiles of per-ray counts without keeping
// one entry per ray (a run of any length holds a few kilobytes here).
class CountHistogram {
public:
    void add(uint32_t v)
    {
        if (v < kDense) {
            if (v >= m_dense.size()) m_dense.resize(size_t(v) + 1, 0);
            ++m_dense[v];
        } else {
            ++m_sparse[v];
        }
        ++m_count;
        m_sum += v;
    }
    uint64_t count() const { return m_count; }
    uint64_t sum() const { return m_sum; }
    // The value at position `rank` (0-based) of the sorted values; rank < count().
    uint32_t atRank(uint64_t rank) const;
    uint32_t max() const;

private:
    static constexpr uint32_t kDense = 1u << 16;
    std::vector<uint64_t> m_dense;
    std::map<uint32_t, uint64_t> m_sparse;
    uint64_t m_count = 0, m_sum = 0;
};

struct SchemeStats {
    Scheme scheme = Scheme::Kd;
    uint64_t rays = 0, validRays = 0, hits = 0;
    std::array<uint64_t, kRegionCount> reads{};
    std::array<uint64_t, kRegionCount> bytes{};
    // Functional runs: DRAM bursts of burstBytes each that the reads cover, as the DRAM
    // model splits them (for the read-burst energy); burstBytes 0 = not counted.
    std::array<uint64_t, kRegionCount> bursts{};
    uint32_t burstBytes = 0; // a power of two
    OpCounts ops;
    std::vector<uint32_t> traversalReadsPerRay;   // excludes triangle reads, as the paper counts (not in streamed runs)
    std::vector<uint32_t> readsPerRay;            // every read (not in streamed runs)
    CountHistogram traversalReadsHist, readsHist; // the same counts, of every run: stats.json's distributions
    std::array<TypeStats, kRayTypeCount> byType{};
    double wallSeconds = 0.0;

    uint64_t traversalReads() const;
    uint64_t totalReads() const;
};

// Runs every ray to completion. `hits` (optional) receives one hit per ray.
SchemeStats runFunctional(const MemoryImage& img, Scheme scheme, const std::vector<Ray>& rays, Query q,
                          std::vector<Hit>* hits);
// Runs ray jobs to completion, in queue order; with `secondary`, each finished job's
// children are appended to `jobs` and run too. Per-job vectors follow `jobs`.
// `progress` (optional) is ticked once per job.
SchemeStats runFunctionalJobs(const MemoryImage& img, Scheme scheme, std::vector<RayJob>& jobs,
                              const SecondaryRays* secondary, std::vector<Hit>* hits, Progress* progress = nullptr);
// The loop of runFunctionalJobs on a kernel of the caller's: traces jobs and their
// children, adds reads, hits, valid rays, per-type figures and the histograms to `st`
// (not st.rays, st.ops or the time), and appends each job's hit and read counts to
// `hits` and to the optional per-job vectors; `progress` (optional) ticks once per job.
void traceJobs(Kernel& kernel, const MemoryImage& img, std::vector<RayJob>& jobs, const SecondaryRays* secondary,
               SchemeStats& st, std::vector<Hit>& hits, std::vector<uint32_t>* traversalReads,
               std::vector<uint32_t>* reads, Progress* progress = nullptr);

} // namespace grug
