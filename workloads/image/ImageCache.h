// The memory-image cache folder: img-<key>.grugimg files (and img-<key>.json beside
// them, for people), a size cap, and least-recently-used eviction.
//
// Last use is the image file's modification time: a cache hit sets it to now (atime is
// often not kept). Eviction takes an exclusive flock on <dir>/.lock, so processes that
// share the folder (a sweep's points) evict one at a time, each from a fresh listing;
// readers take no lock: an image that is evicted while another process has it mapped
// stays readable to that process (Linux keeps an unlinked file until it is unmapped),
// and one evicted before it is opened is simply rebuilt.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace grug {

constexpr uint64_t kDefaultCacheCapBytes = uint64_t(4) << 30; // 4 GiB
constexpr const char* kCacheCapVariable = "GRUG_CACHE_MAX_BYTES";

// "4G", "512M", "1.5G", "4GiB", "100000" (K, M, G, T: powers of 1024; B and iB optional,
// any case). InputError naming `what` and the text otherwise.
uint64_t parseByteSize(const std::string& text, const std::string& what);
// The cap: $GRUG_CACHE_MAX_BYTES (parseByteSize), else kDefaultCacheCapBytes.
uint64_t cacheCapBytes();
// "576.1 MiB"
std::string formatBytes(uint64_t bytes);

struct CacheEntry {
    std::string key;       // 16 hex digits
    std::string path;      // the image file
    uint64_t bytes = 0;    // the image and its .json
    int64_t lastUseNs = 0; // the image's mtime, ns since the epoch
};

// The folder's images, least recently used first (ties: by key). A missing folder is empty.
std::vector<CacheEntry> listCache(const std::string& dir);
uint64_t cacheBytes(const std::vector<CacheEntry>& entries);

// Records a use of an image (its mtime becomes now). Failures are ignored.
void touchCacheEntry(const std::string& imagePath);

struct PruneResult {
    std::vector<CacheEntry> evicted;
    uint64_t bytesBefore = 0, bytesAfter = 0;
    size_t staleTemporaries = 0; // *.tmp.<pid> files older than an hour, removed
};

// Evicts least recently used images until the images take at most `capBytes`, never the
// one named `keepKey` (the image the current run uses; may be empty), under the folder's
// lock. Also removes temporary files left by processes that died while writing.
PruneResult pruneCache(const std::string& dir, uint64_t capBytes, const std::string& keepKey = "");

} // namespace grug
