// Memory images: the file round trip, damage detection, and the build cache.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "SceneFixtures.h"
#include "TestSupport.h"
#include "image/ImageBuilder.h"

using namespace grug;
namespace fs = std::filesystem;

namespace {
std::string readAll(const std::string& p)
{
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
void writeAll(const std::string& p, const std::string& s)
{
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f.write(s.data(), std::streamsize(s.size()));
}
void expectInputError(const std::string& path, const std::string& phrase)
{
    try {
        MemoryImage::load(path);
        FAIL() << "expected InputError containing '" << phrase << "'";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(phrase), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
}
} // namespace

TEST(MemoryImage, RoundTripIsByteExact)
{
    const Scene s = test::randomSoup(400, 3);
    const MemoryImage img = buildImage(s, ImageBuildParams{});
    const std::string dir = test::makeTempDir("img");
    const std::string path = dir + "/a.grugimg";
    img.save(path);
    const MemoryImage back = MemoryImage::load(path);
    for (int r = 0; r < kRegionCount; ++r) {
        const Region reg = Region(r);
        ASSERT_EQ(img.size(reg), back.size(reg)) << regionName(reg);
        EXPECT_EQ(img.base(reg), back.base(reg));
        if (img.size(reg)) {
            EXPECT_EQ(0, std::memcmp(img.at(reg, img.base(reg), uint32_t(img.size(reg))),
                                     back.at(reg, back.base(reg), uint32_t(back.size(reg))), img.size(reg)));
        }
    }
    EXPECT_EQ(0, std::memcmp(&img.constants, &back.constants, sizeof(ImageConstants)));
    EXPECT_EQ(img.manifest, back.manifest);
    EXPECT_EQ(img.checksum(), back.checksum());
    EXPECT_EQ(img.size(Region::Triangles), 400u * kTriangleBytes);
    EXPECT_GT(img.size(Region::KdNodes), 0u);
    // Regions do not overlap and are aligned.
    for (int r = 1; r < kRegionCount; ++r) {
        EXPECT_GE(img.base(Region(r)), img.base(Region(r - 1)) + img.size(Region(r - 1)));
        EXPECT_EQ(img.base(Region(r)) % kRegionAlign, 0u);
    }
}

TEST(MemoryImage, DamageIsDetected)
{
    const Scene s = test::randomSoup(50, 4);
    const std::string dir = test::makeTempDir("img");
    const std::string good = dir + "/good.grugimg";
    buildImage(s, ImageBuildParams{}).save(good);
    const std::string bytes = readAll(good);

    std::string flipped = bytes;
    flipped[flipped.size() / 2] ^= 0x40;
    writeAll(dir + "/flipped.grugimg", flipped);
    expectInputError(dir + "/flipped.grugimg", "checksum");

    writeAll(dir + "/short.grugimg", bytes.substr(0, bytes.size() / 3));
    expectInputError(dir + "/short.grugimg", "checksum");

    writeAll(dir + "/tiny.grugimg", bytes.substr(0, 5));
    expectInputError(dir + "/tiny.grugimg", "bad magic");

    std::string version = bytes;
    version[8] = 99;
    writeAll(dir + "/version.grugimg", version);
    expectInputError(dir + "/version.grugimg", "version 99");

    expectInputError(dir + "/missing.grugimg", "cannot open");
}

TEST(MemoryImage, CacheReusesAndRebuildsDamagedEntries)
{
    const Scene s = test::randomSoup(300, 5);
    const std::string dir = test::makeTempDir("cache");
    const CacheResult first = buildOrLoadImage(s, ImageBuildParams{}, dir);
    EXPECT_FALSE(first.fromCache);
    const CacheResult second = buildOrLoadImage(s, ImageBuildParams{}, dir);
    EXPECT_TRUE(second.fromCache);
    EXPECT_EQ(first.key, second.key);
    EXPECT_EQ(first.image.checksum(), second.image.checksum());
    EXPECT_EQ(first.image.contentHash(), second.image.contentHash());

    ImageBuildParams other;
    other.kd.intersectCost = 40.0;
    const CacheResult third = buildOrLoadImage(s, other, dir);
    EXPECT_NE(third.key, first.key) << "build parameters must be part of the key";

    // Damage the cached file: it is rebuilt, not trusted.
    for (const auto& e : fs::directory_iterator(dir)) {
        if (e.path().string().find(first.key) == std::string::npos) continue;
        std::string b = readAll(e.path().string());
        b[b.size() / 2] ^= 1;
        writeAll(e.path().string(), b);
    }
    const CacheResult fourth = buildOrLoadImage(s, ImageBuildParams{}, dir);
    EXPECT_FALSE(fourth.fromCache);
    EXPECT_EQ(fourth.image.contentHash(), first.image.contentHash());
    EXPECT_EQ(fourth.image.checksum(), first.image.checksum()) << "the manifest must be deterministic too";
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << "temporary file left behind";
}
