// `grugsim cache list|prune`: what the memory-image cache folder holds (scene, build
// parameters, size and last use of each image; the total against the cap) and LRU
// eviction down to the cap or to --max. The folder is the one `run` uses.
#pragma once

#include <string>

namespace grug {

struct CacheOptions {
    std::string action;      // "list" or "prune"
    std::string cacheDir;    // "" = defaultCacheDir()
    std::string max;         // prune: "" = the cap ($GRUG_CACHE_MAX_BYTES or 4 GiB)
    bool longFormat = false; // list: also each image's full build parameters
};

// Returns the exit code; InputError (bad size, no folder) propagates to main (exit 2).
int cacheCommand(const CacheOptions& opt);

// The memory-image cache folder of `run` and `cache`: --cache-dir when given, else
// defaultCacheDir(); "" when there is none ("none", or no GRUG_CACHE_DIR and no HOME).
// Throws InputError naming the flag or the variable that set it when the path is not
// a folder (a regular file) or cannot be created (part of it is a file): a cache that
// could never be used must not be silently skipped.
std::string resolveCacheDir(const std::string& flagValue);
// The check alone: `what` names where the path came from (e.g. "--cache-dir").
void checkCacheFolder(const std::string& dir, const std::string& what);

} // namespace grug
