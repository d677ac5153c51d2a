// Runs the timed modes: elaborates one machine per scheme, runs the SystemC
// kernel to completion, and gathers hits, functional counts and timing reports.
// SystemC allows one elaboration per process: call this at most once.
#pragma once

#include <string>
#include <vector>

#include "Platform.h"

namespace grug {

// trace.dram's file for one scheme: the path itself when one scheme runs, else the
// scheme's name before the extension (dram.trace -> dram.kd.trace, dram.grug.trace).
// The sidecar is that path + ".json".
std::string dramTracePathFor(const std::string& path, Scheme s, size_t schemeCount);

struct TimedSchemeResult {
    SchemeStats functional;             // same figures the functional mode reports
    std::vector<RayJob> jobs;           // every ray traced, primaries first, in completion order after
    std::vector<Hit> hits;              // per job
    std::vector<uint32_t> cyclesPerRay; // for the EXR layer
    TimedReport report;                 // bandwidth, contention, overlap, ...
};

// `warnings` (optional) receives what the run had to say (a VCD stopped at its bound).
std::vector<TimedSchemeResult> runTimed(const MemoryImage& img, const std::vector<Scheme>& schemes,
                                        const std::vector<RayJob>& jobs, const SecondaryRays* secondary,
                                        const TimedSpec& spec, double* wallSeconds = nullptr,
                                        std::vector<std::string>* warnings = nullptr);
// The same results, each scheme simulated alone in a child process of its own
// (SystemC allows one simulation per process), up to `atOnce` of them at a time, so
// that each has its own wall time (`wallSeconds`, per scheme). The models share
// nothing, so every figure equals the side-by-side run's, at any `atOnce`. Errors of
// a child are rethrown (InputError: exit 2), in scheme order; the children still
// running then are stopped.
std::vector<TimedSchemeResult> runTimedApart(const MemoryImage& img, const std::vector<Scheme>& schemes,
                                             const std::vector<RayJob>& jobs, const SecondaryRays* secondary,
                                             const TimedSpec& spec, std::vector<double>* wallSeconds,
                                             int atOnce = 1);
// Primary rays only.
std::vector<TimedSchemeResult> runTimed(const MemoryImage& img, const std::vector<Scheme>& schemes,
                                        const std::vector<Ray>& rays, Query q, const TimedSpec& spec,
                                        double* wallSeconds = nullptr);

} // namespace grug
