// FNV-1a 64-bit: content hashes (scenes, images, cache keys). LaneHash64: the fast
// integrity checksum of memory-image files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace grug {

class Fnv1a {
public:
    void addBytes(const void* data, size_t n)
    {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) {
            m_h ^= p[i];
            m_h *= 0x100000001b3ull;
        }
    }
    template <typename T> void add(const T& v) { addBytes(&v, sizeof(T)); }
    void add(const std::string& s)
    {
        add(uint64_t(s.size()));
        addBytes(s.data(), s.size());
    }
    // Exactly addBytes(p, n), faster where the bytes repeat a 4-byte word many times
    // (the GrUG hash table is runs of one record index): see addRepeatedWord.
    void addWordRuns(const void* p, size_t n);
    // Exactly `count` times addBytes(&w, 4). FNV-1a's low byte evolves on its own (xor
    // and multiplication carry only upwards), so once it returns to its value at the
    // start of the run (after q <= 256 words), every further q words map the state by
    // the same affine function h -> h * P^(4q) + K; whole cycles are then applied by
    // squaring. Cost: about q + (count mod q) words instead of count.
    void addRepeatedWord(uint32_t w, uint64_t count);
    uint64_t value() const { return m_h; }

private:
    uint64_t m_h = 0xcbf29ce484222325ull;
};

// A fast checksum for big files (memory images are ~600 MB at 512^3): the input is cut
// into 1 MiB blocks; each block is read as little-endian 64-bit words by 8 independent
// lanes (each lane round is xxHash64's: acc = rotl(acc + w * P2, 31) * P1), so a block
// costs about a cycle per 2-4 bytes and blocks can be hashed on several threads. The
// lanes are merged and avalanched per block, and the block hashes are folded in order
// with the total length. It detects damage (any changed bit changes the value with
// probability ~1 - 2^-64); it is not a cryptographic hash.
//
// Streaming (add() in any pieces) and one-shot parallel (laneHash64) give the same value.
class LaneHash64 {
public:
    static constexpr size_t kBlockBytes = size_t(1) << 20;

    void add(const void* data, size_t n);
    uint64_t value() const; // of everything added so far (does not finish the stream)

    // The hash of one block (at most kBlockBytes; only the last block may be shorter).
    static uint64_t block(const void* data, size_t n, uint64_t index);
    // Folds block hashes (in order) and the total length into the final value.
    static uint64_t fold(uint64_t acc, uint64_t blockHash);
    static uint64_t finish(uint64_t acc, uint64_t totalBytes);
    static constexpr uint64_t kFoldSeed = 0x27d4eb2f165667c5ull;

private:
    void startBlock();
    uint64_t m_acc = kFoldSeed;
    uint64_t m_total = 0;
    uint64_t m_blockIndex = 0;
    size_t m_inBlock = 0; // bytes of the current block consumed (whole stripes only)
    uint64_t m_lane[8] = {};
    bool m_started = false;
    unsigned char m_stripe[64] = {};
    size_t m_stripeFill = 0;
};

// LaneHash64 of [data, data + n) on up to `threads` threads (0: hardware concurrency).
uint64_t laneHash64(const void* data, size_t n, int threads = 0);

std::string hex64(uint64_t v);

} // namespace grug
