// `grugsim cache list|prune`: what the memory-image cache folder holds (scene, build
// parameters, size and last use of each image; the total against the cap) and LRU
// eviction down to the cap or to --max. The folder is the one `run` uses.
#pragma once

#include <string>

namespace grug {

struct CacheOptions {
    std::string action;   // "list" or "prune"
    std::string cacheDir; // "" = defaultCacheDir()
    std::string max;      // prune: "" = the cap ($GRUG_CACHE_MAX_BYTES or 4 GiB)
    bool longFormat = false; // list: also each image's full build parameters
};

// Returns the exit code; InputError (bad size, no folder) propagates to main (exit 2).
int cacheCommand(const CacheOptions& opt);

} // namespace grug
