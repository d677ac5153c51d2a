#include "geometry/Hash.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <system_error>
#include <thread>
#include <vector>

namespace grug {

namespace {

constexpr uint64_t P1 = 0x9E3779B185EBCA87ull;
constexpr uint64_t P2 = 0xC2B2AE3D27D4EB4Full;
constexpr uint64_t P3 = 0x165667B19E3779F9ull;
constexpr uint64_t P4 = 0x85EBCA77C2B2AE63ull;

inline uint64_t rotl(uint64_t x, int r)
{
    return (x << r) | (x >> (64 - r));
}
inline uint64_t round64(uint64_t acc, uint64_t w)
{
    return rotl(acc + w * P2, 31) * P1;
}
inline uint64_t avalanche(uint64_t h)
{
    h ^= h >> 33;
    h *= P2;
    h ^= h >> 29;
    h *= P3;
    h ^= h >> 32;
    return h;
}
inline uint64_t load64(const unsigned char* p)
{
    uint64_t w;
    std::memcpy(&w, p, 8); // the project targets little-endian hosts
    return w;
}

void initLanes(uint64_t lane[8], uint64_t index)
{
    for (int i = 0; i < 8; ++i) lane[i] = uint64_t(i + 1) * P1 + index * P4;
}

inline void stripe(uint64_t lane[8], const unsigned char* p)
{
    for (int i = 0; i < 8; ++i) lane[i] = round64(lane[i], load64(p + 8 * i));
}

// The words of a final partial stripe (< 64 bytes): whole words, then the rest
// zero-padded; the block length (mixed in by merge) tells the padding apart.
void tail(uint64_t lane[8], const unsigned char* p, size_t n)
{
    for (int i = 0; n > 0; ++i) {
        unsigned char w[8] = {};
        const size_t k = std::min<size_t>(n, 8);
        std::memcpy(w, p, k);
        lane[i] = round64(lane[i], load64(w));
        p += k;
        n -= k;
    }
}

uint64_t merge(const uint64_t lane[8], uint64_t blockBytes)
{
    static constexpr int kRot[8] = {1, 7, 12, 18, 23, 29, 35, 41};
    uint64_t h = blockBytes * P3;
    for (int i = 0; i < 8; ++i) h += rotl(lane[i], kRot[i]);
    for (int i = 0; i < 8; ++i) h = (h ^ round64(0, lane[i])) * P1 + P4;
    return avalanche(h);
}

} // namespace

namespace {
constexpr uint64_t kFnvPrime = 0x100000001b3ull;
inline uint64_t fnvWord(uint64_t h, uint32_t w)
{
    for (int k = 0; k < 4; ++k) {
        h ^= (w >> (8 * k)) & 0xffu;
        h *= kFnvPrime;
    }
    return h;
}
} // namespace

void Fnv1a::addRepeatedWord(uint32_t w, uint64_t count)
{
    if (count == 0) return;
    const uint64_t h0 = m_h;
    uint64_t h = h0, q = 0;
    do {
        h = fnvWord(h, w);
        ++q;
    } while (q < count && (h & 0xffu) != (h0 & 0xffu));
    if (q < count) {
        // h = h0 * M + K after each q words, for M = P^(4q).
        uint64_t m = 1, b = kFnvPrime;
        for (uint64_t e = 4 * q; e; e >>= 1, b *= b)
            if (e & 1) m *= b;
        const uint64_t k = h - h0 * m;
        uint64_t cycles = (count - q) / q;
        const uint64_t rest = (count - q) % q;
        uint64_t rm = 1, rk = 0, bm = m, bk = k; // (rm, rk): the first `cycles` powers of (m, k)
        for (; cycles; cycles >>= 1) {
            if (cycles & 1) {
                rk = rk * bm + bk;
                rm *= bm;
            }
            bk = bk * bm + bk;
            bm *= bm;
        }
        h = h * rm + rk;
        for (uint64_t i = 0; i < rest; ++i) h = fnvWord(h, w);
    }
    m_h = h;
}

void Fnv1a::addWordRuns(const void* data, size_t n)
{
    // Runs shorter than this are cheaper word by word than finding their cycle.
    constexpr size_t kMinRun = 32;
    const auto* p = static_cast<const unsigned char*>(data);
    const size_t words = n / 4;
    size_t i = 0;
    uint32_t cur = 0, next = 0;
    if (words) std::memcpy(&cur, p, 4);
    while (i < words) {
        size_t j = i + 1;
        while (j < words && (std::memcpy(&next, p + 4 * j, 4), next == cur)) ++j;
        if (j - i >= kMinRun) {
            addRepeatedWord(cur, j - i);
        } else {
            m_h = fnvWord(m_h, cur);
            for (size_t k = i + 1; k < j; ++k) m_h = fnvWord(m_h, cur);
        }
        i = j;
        cur = next;
    }
    addBytes(p + 4 * words, n - 4 * words);
}

uint64_t LaneHash64::block(const void* data, size_t n, uint64_t index)
{
    const auto* p = static_cast<const unsigned char*>(data);
    uint64_t lane[8];
    initLanes(lane, index);
    const size_t whole = n / 64 * 64;
    for (size_t i = 0; i < whole; i += 64) stripe(lane, p + i);
    tail(lane, p + whole, n - whole);
    return merge(lane, n);
}

uint64_t LaneHash64::fold(uint64_t acc, uint64_t blockHash)
{
    return rotl(acc ^ round64(0, blockHash), 27) * P1 + P4;
}

uint64_t LaneHash64::finish(uint64_t acc, uint64_t totalBytes)
{
    return avalanche(acc ^ (totalBytes * P2));
}

void LaneHash64::startBlock()
{
    initLanes(m_lane, m_blockIndex);
    m_inBlock = 0;
    m_started = true;
}

void LaneHash64::add(const void* data, size_t n)
{
    const auto* p = static_cast<const unsigned char*>(data);
    m_total += n;
    while (n > 0) {
        if (!m_started) startBlock();
        if (m_stripeFill > 0 || n < 64) { // complete a buffered stripe
            const size_t take = std::min(n, size_t(64) - m_stripeFill);
            std::memcpy(m_stripe + m_stripeFill, p, take);
            m_stripeFill += take;
            p += take;
            n -= take;
            if (m_stripeFill < 64) return;
            stripe(m_lane, m_stripe);
            m_stripeFill = 0;
            m_inBlock += 64;
        } else { // whole stripes straight from the input, up to the block's end
            const size_t room = kBlockBytes - m_inBlock;
            const size_t take = std::min(n / 64 * 64, room);
            for (size_t i = 0; i < take; i += 64) stripe(m_lane, p + i);
            m_inBlock += take;
            p += take;
            n -= take;
        }
        if (m_inBlock == kBlockBytes) {
            m_acc = fold(m_acc, merge(m_lane, kBlockBytes));
            ++m_blockIndex;
            m_started = false;
        }
    }
}

uint64_t LaneHash64::value() const
{
    uint64_t acc = m_acc;
    if (m_started || m_stripeFill > 0) {
        uint64_t lane[8];
        if (m_started)
            std::memcpy(lane, m_lane, sizeof lane);
        else
            initLanes(lane, m_blockIndex);
        tail(lane, m_stripe, m_stripeFill);
        acc = fold(acc, merge(lane, (m_started ? m_inBlock : 0) + m_stripeFill));
    }
    return finish(acc, m_total);
}

uint64_t laneHash64(const void* data, size_t n, int threads)
{
    const auto* p = static_cast<const unsigned char*>(data);
    const size_t blocks = (n + LaneHash64::kBlockBytes - 1) / LaneHash64::kBlockBytes;
    std::vector<uint64_t> bh(blocks);
    auto blockAt = [&](size_t b) {
        const size_t off = b * LaneHash64::kBlockBytes;
        bh[b] = LaneHash64::block(p + off, std::min(LaneHash64::kBlockBytes, n - off), b);
    };
    if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
    const size_t nThreads = std::min<size_t>(size_t(threads), blocks);
    if (nThreads <= 1) {
        for (size_t b = 0; b < blocks; ++b) blockAt(b);
    } else {
        std::atomic<size_t> next{0};
        auto worker = [&]() {
            for (size_t b; (b = next.fetch_add(1)) < blocks;) blockAt(b);
        };
        std::vector<std::thread> pool;
        for (size_t t = 1; t < nThreads; ++t) {
            try {
                pool.emplace_back(worker);
            } catch (const std::system_error&) {
                break; // fewer threads: this one does the rest
            }
        }
        worker();
        for (auto& th : pool) th.join();
    }
    uint64_t acc = LaneHash64::kFoldSeed;
    for (uint64_t h : bh) acc = LaneHash64::fold(acc, h);
    return LaneHash64::finish(acc, n);
}

std::string hex64(uint64_t v)
{
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
    return buf;
}

} // namespace grug
