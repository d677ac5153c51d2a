// `grugsim dram replay TRACE --out DIR`: the DRAM model alone, open loop, on a
// request trace in DRAMsim3's format (a grugsim `trace.dram`, or one from another
// tool). Reports latency (mean, p50, p99, max; cycles and ns), bandwidth over the
// busy interval and as a share of peak, row-hit rate, per channel and per bank, in
// DIR/stats.json; with --mode lt the loosely-timed figures beside AT's and their
// errors, as the ladder shows them. docs/DRAM.md has the details.
#pragma once

#include <string>
#include <vector>

namespace grug {

struct DramReplayOptions {
    std::string trace;
    std::string outDir;
    std::string configFile;        // "" = the defaults (configs/base.toml's values)
    std::vector<std::string> sets; // --set key=value
    std::string mode = "at";       // at | lt
    bool perLine = false;          // one request per line, never joined (DRAMsim3's reading)
    bool quiet = false;
};

// Returns the exit code; InputError propagates to main (exit 2).
int dramReplayCommand(const DramReplayOptions& opt);

} // namespace grug
