// DIR/results.csv of a sweep: one row per point, its axes' values and each scheme's
// figures read from the point's stats.json (an absent figure is an empty cell;
// golden_sweep_determinism fails on one).
#pragma once

#include <filesystem>
#include <vector>

#include "SweepSpec.h"

namespace grug::sweep {

void writeResults(const SweepSpec& spec, const std::vector<SweepPoint>& points, const std::filesystem::path& dir);

} // namespace grug::sweep
