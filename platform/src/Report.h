// Turning run statistics into stats.json sections and a table a person can read.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "FunctionalRun.h"

namespace grug {

struct Distribution {
    double mean = 0;
    uint32_t p50 = 0, p90 = 0, p99 = 0, max = 0;
};
Distribution distribution(const std::vector<uint32_t>& v);

// Deterministic figures only: the same inputs give a bit-identical stats.json.
nlohmann::json schemeStatsJson(const SchemeStats& st);
// Wall-clock figures, which go to timing.json.
nlohmann::json schemeTimingJson(const SchemeStats& st);
std::string summaryTable(const nlohmann::json& stats, const std::vector<SchemeStats>& schemes);

} // namespace grug
