// `grugsim run`: one workload, one or more schemes, in the functional mode.
#pragma once

#include <string>
#include <vector>

namespace grug {

struct RunOptions {
    std::string scene;      // file, proc: spec, or empty for the embedded default
    std::string camera;     // camera name; empty: first, or auto-framed
    int width = 256, height = 256;
    std::string raysFile;   // RAYS.csv instead of camera rays
    std::string hitsFile;   // HITS.csv output (for the first scheme; per scheme with "both")
    std::string scheme = "kd";
    std::string query = "closest";
    std::string outDir;     // stats.json and images
    std::string cacheDir;   // memory-image cache; "" = default, "none" = off
    int gridCells = 64;          // GrUG cells per axis (power of two)
    int fixedBits = 24;          // N
    std::string threshold = "sah"; // sah | prims | cells | depth
    uint32_t thresholdValue = 8;
    uint32_t marginUnits = 0;    // 0: default
    bool quiet = false;
};

// Returns the process exit code. InputError propagates to main (exit 2).
int runCommand(const RunOptions& opt);

} // namespace grug
