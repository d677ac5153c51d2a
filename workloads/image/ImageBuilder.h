// Scene -> memory image: builds the structures a run needs and lays them out,
// and caches the result keyed by the scene's content hash plus every build
// parameter, so runs that differ only in timing reuse one image.
#pragma once

#include <string>

#include "accel/GrugBuilder.h"
#include "accel/KdBuilder.h"
#include "geometry/Scene.h"
#include "image/MemoryImage.h"

namespace grug {

struct ImageBuildParams {
    KdBuildParams kd;
    bool buildKd = true;
    GrugBuildParams grug;
    bool buildGrug = true;
    int threads = 0; // build threads; 0: imageThreads(). Not part of the key: the bytes do not depend on it

    // Canonical text of every parameter that changes the image's bytes.
    std::string canonical() const;
};

// Builds the image; the bytes are the same at any thread count.
MemoryImage buildImage(const Scene& scene, const ImageBuildParams& p);

// Threads for image builds and checks: $GRUG_THREADS (1..1024; anything else is an
// InputError naming it), else the hardware's concurrency.
int imageThreads();

struct CacheResult {
    MemoryImage image;
    std::string key; // hex cache key
    bool fromCache = false;
    double buildSeconds = 0.0;
    size_t evicted = 0; // images evicted to stay under the cap after this one was added
};

// Builds, or loads (maps) from cacheDir when a valid cached image exists. An empty cacheDir
// disables the cache. Concurrent processes may race safely: files are renamed into place.
// A hit records the image's use; a new image is saved and the folder is then pruned to
// cacheCapBytes() ($GRUG_CACHE_MAX_BYTES, default 4 GiB), least recently used first,
// never evicting this image (ImageCache.h).
CacheResult buildOrLoadImage(const Scene& scene, const ImageBuildParams& p, const std::string& cacheDir);

// Default cache folder: $GRUG_CACHE_DIR, else $XDG_CACHE_HOME/grugsim, else ~/.cache/grugsim.
std::string defaultCacheDir();

} // namespace grug
