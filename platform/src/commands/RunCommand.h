// `grugsim run`: one workload, one or more schemes, in one fidelity mode.
// Every experiment setting is a config key: --config FILE, then the convenience
// flags (each is shorthand for one key), then --set key=value, in that order.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "Config.h"

namespace grug {

struct RunOptions {
    std::string configFile;
    // Convenience flags (each shorthand for one config key), in command-line order.
    std::vector<FlagOverride> flagOverrides;
    std::vector<std::string> sets; // --set key=value
    // Outputs (not part of the experiment).
    std::string hitsFile;
    std::string outDir;
    std::string cacheDir; // "" = default, "none" = off
    bool quiet = false;
    bool printConfig = false; // print the resolved config (validated) and run nothing
    // Timed runs of several schemes: how many simulate at once, each in its own
    // process (0 = one per scheme, up to the CPUs this process may use). Not a config
    // key: it changes no figure, only how soon they come.
    int jobs = 0;
};

// Returns the process exit code. InputError propagates to main (exit 2).
int runCommand(const RunOptions& opt);

} // namespace grug
