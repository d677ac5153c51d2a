// Turning run statistics into stats.json sections and a table a person can read.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "FunctionalRun.h"
#include "SchemeReport.h"

namespace grug {

struct Distribution {
    double mean = 0;
    uint32_t p50 = 0, p90 = 0, p99 = 0, max = 0;
};
Distribution distribution(const std::vector<uint32_t>& v);
Distribution distribution(const CountHistogram& h); // the same figures from counts per value

// Deterministic figures only: the same inputs give a bit-identical stats.json.
FunctionalReport functionalReport(const SchemeStats& st);
// Wall-clock figures, which go to timing.json.
nlohmann::json schemeTimingJson(const SchemeStats& st);
// Region sizes in the form of the paper's Figure 5 (MB = 2^20 bytes, as the paper's
// 512 MB table for 512^3 cells implies): kd-tree (nodes + leaf lists), GrUG tree
// (nodes + leaf lists), boundary (group records), hash table, and the GrUG total.
MemoryReport figure5Report(const MemoryImage& img);
std::string figure5Table(const std::string& scene, uint64_t triangles, const MemoryReport& f5);

// Rays per type (primary, shadow, ...) for each scheme, when a run has more than primary rays.
std::string rayTypeTable(const std::map<std::string, SchemeReport>& schemes);

// The timed figures of every scheme (mode: stats.json workload.mode).
std::string timedSummary(const std::string& mode, const std::map<std::string, SchemeReport>& schemes);
// A ray rate with a unit that fits: "812 rays/s", "45.2 krays/s", "3.41 Mrays/s".
std::string rateText(double raysPerSecond);

// sharedWall: the schemes' wall times are one figure (timed, side by side in one kernel).
std::string summaryTable(const nlohmann::json& stats, const std::vector<SchemeStats>& schemes, bool sharedWall = false);

} // namespace grug
