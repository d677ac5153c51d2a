// `grugsim sweep SPEC --out DIR`: expands a sweep spec (SweepSpec.h), runs
// every point as its own `grugsim run` process (SystemC allows one simulation
// per process), N at a time, resumably, and aggregates DIR/results.csv.
#pragma once

#include <string>

namespace grug {

struct SweepOptions {
    std::string self;     // this executable, for the child runs
    std::string specFile;
    std::string outDir;
    int jobs = 1;
    bool dryRun = false;
};

// Returns the process exit code: 0 all points finished, 1 some failed.
// InputError (bad spec or invalid points) propagates to main (exit 2).
int sweepCommand(const SweepOptions& opt);

} // namespace grug
