// `grugsim ladder`: what accuracy costs in time. Runs one workload on every rung
// of the fidelity ladder, each rung in its own process (SystemC allows one kernel
// per process): functional; lt at several quanta with contention approximation on
// and off; at with the fixed-latency DRAM; at with the bank/row DRAM (the
// reference). Reports each rung's wall time, simulated rays per wall-second,
// speed-up against the reference, and the relative error of every timed figure
// against the reference; checks that hits and read counts are identical on every
// rung. Writes ladder.csv, ladder.json and (with matplotlib) ladder.png.
#pragma once

#include <string>
#include <vector>

#include "Config.h"

namespace grug {

struct LadderOptions {
    std::string configFile;
    std::vector<FlagOverride> flagOverrides; // passed on to each rung's `run` as the same flags
    std::vector<std::string> sets;
    std::vector<double> quantaNs{1, 10, 100, 1000, 10000};
    std::string outDir = "ladder";
    std::string cacheDir;
    std::string self; // path of this executable
    bool quiet = false;
};

int ladderCommand(const LadderOptions& opt);

} // namespace grug
