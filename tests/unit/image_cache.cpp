// The image cache folder: sizes, least-recently-used eviction under a cap, last-use
// recording on hits, never evicting the image in use, and concurrent pruners.
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <fcntl.h>
#include <sys/stat.h>

#include <gtest/gtest.h>

#include "CacheCommand.h"
#include "SceneFixtures.h"
#include "TestSupport.h"
#include "geometry/Error.h"
#include "image/ImageBuilder.h"
#include "image/ImageCache.h"

using namespace grug;
namespace fs = std::filesystem;

namespace {

// Sets a file's mtime to `seconds` after the epoch.
void setMtime(const std::string& path, int64_t seconds)
{
    struct timespec ts[2];
    ts[0].tv_sec = ts[1].tv_sec = time_t(seconds);
    ts[0].tv_nsec = ts[1].tv_nsec = 0;
    ASSERT_EQ(0, ::utimensat(AT_FDCWD, path.c_str(), ts, 0)) << path;
}

std::set<std::string> keys(const std::vector<CacheEntry>& es)
{
    std::set<std::string> k;
    for (const auto& e : es) k.insert(e.key);
    return k;
}

// A fake image file of `bytes` bytes under key `key` (pruning reads only names and sizes).
std::string fakeImage(const std::string& dir, const std::string& key, size_t bytes, int64_t mtime)
{
    const std::string p = dir + "/img-" + key + ".grugimg";
    std::ofstream(p, std::ios::binary) << std::string(bytes, 'x');
    std::ofstream(dir + "/img-" + key + ".json") << "{}";
    setMtime(p, mtime);
    return p;
}

struct EnvGuard {
    explicit EnvGuard(const char* value)
    {
        if (value)
            ::setenv(kCacheCapVariable, value, 1);
        else
            ::unsetenv(kCacheCapVariable);
    }
    ~EnvGuard() { ::unsetenv(kCacheCapVariable); }
};

} // namespace

TEST(ImageCache, ByteSizesParseWithBinarySuffixes)
{
    EXPECT_EQ(parseByteSize("0", "x"), 0u);
    EXPECT_EQ(parseByteSize("12345", "x"), 12345u);
    EXPECT_EQ(parseByteSize("4G", "x"), uint64_t(4) << 30);
    EXPECT_EQ(parseByteSize("4g", "x"), uint64_t(4) << 30);
    EXPECT_EQ(parseByteSize("4GiB", "x"), uint64_t(4) << 30);
    EXPECT_EQ(parseByteSize("4GB", "x"), uint64_t(4) << 30);
    EXPECT_EQ(parseByteSize("512M", "x"), uint64_t(512) << 20);
    EXPECT_EQ(parseByteSize("1.5K", "x"), 1536u);
    EXPECT_EQ(parseByteSize("2T", "x"), uint64_t(2) << 40);
    EXPECT_EQ(parseByteSize("100B", "x"), 100u);
    EXPECT_EQ(parseByteSize("3 M", "x"), uint64_t(3) << 20);
    for (const char* bad :
         {"", "G", "-1", "4Q", "4GG", "1.2.3", ".5G", "4 GiBs", "99999999999999999999", "20000000T"}) {
        try {
            parseByteSize(bad, "GRUG_CACHE_MAX_BYTES");
            ADD_FAILURE() << "accepted '" << bad << "'";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(std::string("GRUG_CACHE_MAX_BYTES=") + bad), std::string::npos)
                << e.what();
        }
    }
    EnvGuard g("1K");
    EXPECT_EQ(cacheCapBytes(), 1024u);
    ::unsetenv(kCacheCapVariable);
    EXPECT_EQ(cacheCapBytes(), kDefaultCacheCapBytes);
}

TEST(ImageCache, PruneEvictsLeastRecentlyUsedDownToTheCapButNeverTheKeptOne)
{
    const std::string dir = test::makeTempDir("cache");
    fakeImage(dir, "000000000000000a", 1000, 1000); // oldest
    fakeImage(dir, "000000000000000b", 1000, 2000);
    fakeImage(dir, "000000000000000c", 1000, 3000);
    fakeImage(dir, "000000000000000d", 1000, 4000); // newest
    std::ofstream(dir + "/unrelated.txt") << "kept";
    const auto listed = listCache(dir);
    ASSERT_EQ(listed.size(), 4u);
    EXPECT_EQ(listed.front().key, "000000000000000a");
    EXPECT_EQ(listed.back().key, "000000000000000d");
    EXPECT_EQ(listed.front().bytes, 1002u) << "the image and its .json";

    // Room for two: the two least recently used go, except the kept one (the oldest).
    const PruneResult r = pruneCache(dir, 2100, "000000000000000a");
    EXPECT_EQ(keys(r.evicted), (std::set<std::string>{"000000000000000b", "000000000000000c"}));
    EXPECT_EQ(keys(listCache(dir)), (std::set<std::string>{"000000000000000a", "000000000000000d"}));
    EXPECT_FALSE(fs::exists(dir + "/img-000000000000000b.json")) << "the .json goes with its image";
    EXPECT_TRUE(fs::exists(dir + "/unrelated.txt"));
    EXPECT_EQ(r.bytesBefore, 4008u);
    EXPECT_EQ(r.bytesAfter, 2004u);

    // Under the cap: nothing happens. Cap 0 with a kept image: everything else goes.
    EXPECT_TRUE(pruneCache(dir, 1u << 20).evicted.empty());
    EXPECT_EQ(keys(pruneCache(dir, 0, "000000000000000d").evicted), (std::set<std::string>{"000000000000000a"}));
    EXPECT_EQ(keys(listCache(dir)), (std::set<std::string>{"000000000000000d"}));
}

TEST(ImageCache, PruneRemovesOnlyStaleTemporaries)
{
    const std::string dir = test::makeTempDir("cache");
    const std::string stale = dir + "/img-000000000000000a.grugimg.tmp.12345";
    const std::string fresh = dir + "/img-000000000000000b.grugimg.tmp.12346";
    std::ofstream(stale) << "half";
    std::ofstream(fresh) << "half";
    setMtime(stale, 1000);
    const PruneResult r = pruneCache(dir, 1u << 30);
    EXPECT_EQ(r.staleTemporaries, 1u);
    EXPECT_FALSE(fs::exists(stale));
    EXPECT_TRUE(fs::exists(fresh)) << "a writer may still be writing it";
}

// Pruners that share the folder take turns: together they evict exactly what one would.
TEST(ImageCache, ConcurrentPrunersEvictExactlyTheOldestOnes)
{
    for (int round = 0; round < 5; ++round) {
        const std::string dir = test::makeTempDir("cache");
        for (int i = 0; i < 40; ++i) {
            char key[17];
            std::snprintf(key, sizeof key, "%016x", i);
            fakeImage(dir, key, 1000, 1000 + i);
        }
        std::atomic<size_t> evicted{0};
        std::vector<std::thread> ts;
        for (int t = 0; t < 4; ++t) ts.emplace_back([&]() { evicted += pruneCache(dir, 10 * 1002).evicted.size(); });
        for (auto& t : ts) t.join();
        EXPECT_EQ(evicted.load(), 30u);
        const auto left = listCache(dir);
        ASSERT_EQ(left.size(), 10u);
        EXPECT_EQ(left.front().key, "000000000000001e") << "the 10 most recently used stay";
    }
}

// Through buildOrLoadImage: a hit records the use, a new image prunes the folder to the
// cap, and the image being used is never the one evicted.
TEST(ImageCache, RunsRecordUseAndEvictTheLeastRecentlyUsed)
{
    const std::string dir = test::makeTempDir("cache");
    const Scene a = test::randomSoup(100, 1), b = test::randomSoup(100, 2), c = test::randomSoup(100, 3);
    const CacheResult ra = buildOrLoadImage(a, ImageBuildParams{}, dir);
    const CacheResult rb = buildOrLoadImage(b, ImageBuildParams{}, dir);
    const uint64_t one = listCache(dir).front().bytes;
    setMtime(dir + "/img-" + ra.key + ".grugimg", 1000);
    setMtime(dir + "/img-" + rb.key + ".grugimg", 2000);
    // Using a makes b the least recently used.
    const CacheResult ra2 = buildOrLoadImage(a, ImageBuildParams{}, dir);
    ASSERT_TRUE(ra2.fromCache);
    EXPECT_EQ(listCache(dir).front().key, rb.key) << "a hit must record the use";

    // Room for two images (they are all about the same size): adding c evicts b.
    EnvGuard g(std::to_string(2 * one + one / 2).c_str());
    const CacheResult rc = buildOrLoadImage(c, ImageBuildParams{}, dir);
    EXPECT_FALSE(rc.fromCache);
    EXPECT_EQ(rc.evicted, 1u);
    EXPECT_EQ(keys(listCache(dir)), (std::set<std::string>{ra.key, rc.key}));

    // A cap below one image: the new image stays (it is in use), every other goes.
    EnvGuard tiny("1");
    const CacheResult rb2 = buildOrLoadImage(b, ImageBuildParams{}, dir);
    EXPECT_EQ(keys(listCache(dir)), (std::set<std::string>{rb2.key}));
    EXPECT_TRUE(buildOrLoadImage(b, ImageBuildParams{}, dir).fromCache);
}

TEST(ImageCache, ABadCapIsAnInputErrorBeforeAnyBuild)
{
    const std::string dir = test::makeTempDir("cache");
    EnvGuard g("lots");
    try {
        buildOrLoadImage(test::randomSoup(10, 1), ImageBuildParams{}, dir);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("GRUG_CACHE_MAX_BYTES=lots"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(listCache(dir).empty());
    // Without a cache folder the cap is not read.
    EXPECT_NO_THROW(buildOrLoadImage(test::randomSoup(10, 1), ImageBuildParams{}, ""));
}

TEST(ImageCache, ACacheFolderThatIsAFileIsAnInputErrorNamingIt)
{
    const fs::path dir = test::makeTempDir("cache_file");
    const std::string file = (dir / "plain").string();
    std::ofstream(file) << "x";
    auto message = [](const std::string& flag) {
        try {
            resolveCacheDir(flag);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_EQ(message(file), "--cache-dir " + file +
                                 ": is a file, not a folder; give a folder (it is created when "
                                 "missing) or none");
    EXPECT_EQ(message(file + "/sub"), "--cache-dir " + file + "/sub: cannot be created: " + file + " is a file");
    // A folder, or one that can be created, or none: no error.
    EXPECT_EQ(resolveCacheDir(dir.string()), dir.string());
    EXPECT_EQ(resolveCacheDir((dir / "new" / "deeper").string()), (dir / "new" / "deeper").string());
    EXPECT_EQ(resolveCacheDir("none"), "");
    // The default folder names the variable that set it.
    const char* old = std::getenv("GRUG_CACHE_DIR");
    const std::string saved = old ? old : "";
    ::setenv("GRUG_CACHE_DIR", file.c_str(), 1);
    const std::string m = message("");
    if (old)
        ::setenv("GRUG_CACHE_DIR", saved.c_str(), 1);
    else
        ::unsetenv("GRUG_CACHE_DIR");
    EXPECT_EQ(m.rfind("$GRUG_CACHE_DIR (the default cache folder) " + file + ": is a file", 0), 0u) << m;
}
