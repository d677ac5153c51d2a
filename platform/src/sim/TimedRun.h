// Runs the timed modes: elaborates one machine per scheme, runs the SystemC
// kernel to completion, and gathers hits, functional counts and timing reports.
// SystemC allows one elaboration per process: call this at most once.
#pragma once

#include <string>
#include <vector>

#include "Platform.h"

namespace grug {

struct TimedSchemeResult {
    SchemeStats functional;              // same figures the functional mode reports
    std::vector<RayJob> jobs;            // every ray traced, primaries first, in completion order after
    std::vector<Hit> hits;               // per job
    std::vector<uint32_t> cyclesPerRay;  // for the EXR layer
    nlohmann::json report;               // bandwidth, contention, overlap, ...
};

// `warnings` (optional) receives what the run had to say (a VCD stopped at its bound).
std::vector<TimedSchemeResult> runTimed(const MemoryImage& img, const std::vector<Scheme>& schemes,
                                        const std::vector<RayJob>& jobs, const SecondaryRays* secondary,
                                        const TimedSpec& spec, double* wallSeconds = nullptr,
                                        std::vector<std::string>* warnings = nullptr);
// Primary rays only.
std::vector<TimedSchemeResult> runTimed(const MemoryImage& img, const std::vector<Scheme>& schemes,
                                        const std::vector<Ray>& rays, Query q, const TimedSpec& spec,
                                        double* wallSeconds = nullptr);

} // namespace grug
