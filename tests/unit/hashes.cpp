// The hashes: FNV-1a's run shortcut (addRepeatedWord / addWordRuns) gives exactly the
// byte-wise value; LaneHash64 is the same streamed or parallel, and sees every change.
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "geometry/Hash.h"

using namespace grug;

namespace {
uint64_t fnvBytes(uint64_t start, const void* p, size_t n)
{
    // A plain byte loop, independent of the class under test (FNV-1a 64).
    uint64_t h = start;
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull;
    return h;
}
} // namespace

TEST(Fnv1a, MatchesTheReferenceValues)
{
    // Published FNV-1a 64 test vectors.
    Fnv1a e;
    EXPECT_EQ(e.value(), 0xcbf29ce484222325ull);
    Fnv1a a;
    a.addBytes("a", 1);
    EXPECT_EQ(a.value(), 0xaf63dc4c8601ec8cull);
    Fnv1a f;
    f.addBytes("foobar", 6);
    EXPECT_EQ(f.value(), 0x85944171f73967e8ull);
}

TEST(Fnv1a, RepeatedWordEqualsByteByByteForEveryCountAndStart)
{
    std::mt19937_64 rng(21);
    for (int trial = 0; trial < 300; ++trial) {
        const uint32_t w = trial % 3 == 0 ? uint32_t(rng() % 40000) : uint32_t(rng());
        const uint64_t count = trial < 100 ? uint64_t(trial) : trial < 250 ? rng() % 2000 : rng() % 3000000;
        std::vector<uint32_t> words(count, w);
        const uint64_t prefix = rng(); // start from any state
        Fnv1a h;
        h.addBytes(&prefix, 8);
        const uint64_t start = h.value();
        h.addRepeatedWord(w, count);
        EXPECT_EQ(h.value(), fnvBytes(start, words.data(), words.size() * 4)) << "w=" << w << " count=" << count;
    }
}

TEST(Fnv1a, WordRunsEqualsAddBytesOnAnyMix)
{
    std::mt19937_64 rng(22);
    for (int trial = 0; trial < 60; ++trial) {
        std::vector<uint8_t> bytes;
        while (bytes.size() < 200000) {
            const uint32_t w = uint32_t(rng() % 50);
            const size_t run = rng() % 4 == 0 ? rng() % 700 : rng() % 5;
            for (size_t k = 0; k < run; ++k)
                for (int b = 0; b < 4; ++b) bytes.push_back(uint8_t(w >> (8 * b)));
            if (rng() % 7 == 0) bytes.push_back(uint8_t(rng())); // misalign what follows
        }
        const size_t n = bytes.size() - size_t(trial % 4); // any length, not only whole words
        Fnv1a a, b;
        a.addBytes(bytes.data(), n);
        b.addWordRuns(bytes.data(), n);
        EXPECT_EQ(a.value(), b.value()) << "trial " << trial;
    }
    Fnv1a a, b;
    b.addWordRuns(nullptr, 0);
    EXPECT_EQ(a.value(), b.value());
}

TEST(LaneHash64, StreamingInAnyPiecesEqualsOneShotAtAnyThreadCount)
{
    std::mt19937_64 rng(11);
    const size_t block = LaneHash64::kBlockBytes;
    for (size_t n : {size_t(0), size_t(1), size_t(7), size_t(8), size_t(63), size_t(64), size_t(65), size_t(1000),
                     block - 1, block, block + 1, 3 * block + 4097}) {
        std::string data(n, '\0');
        for (auto& c : data) c = char(rng());
        const uint64_t one = laneHash64(data.data(), n, 1);
        EXPECT_EQ(laneHash64(data.data(), n, 3), one) << n;
        for (size_t piece : {size_t(1), size_t(5), size_t(64), size_t(100), size_t(70000), block + 3}) {
            if (piece == 1 && n > 5000) continue; // slow and adds nothing
            LaneHash64 h;
            for (size_t at = 0; at < n; at += piece) h.add(data.data() + at, std::min(piece, n - at));
            EXPECT_EQ(h.value(), one) << "n=" << n << " piece=" << piece;
        }
    }
}

TEST(LaneHash64, EveryChangedBitOrLengthChangesTheValue)
{
    std::mt19937_64 rng(12);
    const size_t n = 2 * LaneHash64::kBlockBytes + 100;
    std::string data(n, '\0');
    for (auto& c : data) c = char(rng());
    const uint64_t h0 = laneHash64(data.data(), n);
    for (int k = 0; k < 200; ++k) {
        const size_t at = size_t(rng() % n);
        const int bit = int(rng() % 8);
        data[at] = char(data[at] ^ (1 << bit));
        EXPECT_NE(laneHash64(data.data(), n), h0) << "byte " << at << " bit " << bit;
        data[at] = char(data[at] ^ (1 << bit));
    }
    // Two flips of the same bit in one lane (64 bytes apart) do not cancel.
    data[10] ^= 1;
    data[74] ^= 1;
    EXPECT_NE(laneHash64(data.data(), n), h0);
    data[10] ^= 1;
    data[74] ^= 1;
    // Trailing zeros are not padding: the length counts.
    std::string z(100, '\0');
    EXPECT_NE(laneHash64(z.data(), 99), laneHash64(z.data(), 100));
    // Swapping two blocks changes it.
    std::string swapped = data.substr(LaneHash64::kBlockBytes, LaneHash64::kBlockBytes) +
                          data.substr(0, LaneHash64::kBlockBytes) + data.substr(2 * LaneHash64::kBlockBytes);
    EXPECT_NE(laneHash64(swapped.data(), n), h0);
}
