// Memory images: the file round trip (mapped, not copied), damage detection, the stored
// content hash, the file checksum, and the build cache.
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "SceneFixtures.h"
#include "TestSupport.h"
#include "geometry/Hash.h"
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
    EXPECT_EQ(img.contentHash(), back.contentHash());
    EXPECT_EQ(img.describe(), back.describe());
    EXPECT_FALSE(img.mapped());
    EXPECT_TRUE(back.mapped()) << "a loaded image is served from the mapped file";
    // The checksum is the file's trailer, and the payloads sit on page boundaries.
    const std::string file = readAll(path);
    uint64_t trailer;
    std::memcpy(&trailer, file.data() + file.size() - 8, 8);
    EXPECT_EQ(trailer, img.checksum());
    for (int r = 0; r < kRegionCount; ++r) {
        if (!back.size(Region(r))) continue;
        EXPECT_EQ(reinterpret_cast<uintptr_t>(back.at(Region(r), back.base(Region(r)), 1)) % kRegionAlign, 0u)
            << regionName(Region(r));
    }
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

    // A short file is refused from its header, before it is mapped (no SIGBUS).
    writeAll(dir + "/short.grugimg", bytes.substr(0, bytes.size() / 3));
    expectInputError(dir + "/short.grugimg", "truncated");
    writeAll(dir + "/headonly.grugimg", bytes.substr(0, 100));
    expectInputError(dir + "/headonly.grugimg", "truncated");
    writeAll(dir + "/long.grugimg", bytes + std::string(4096, '\0'));
    expectInputError(dir + "/long.grugimg", "truncated or damaged");
    writeAll(dir + "/empty.grugimg", "");
    expectInputError(dir + "/empty.grugimg", "bad magic");

    // A region table entry pointing past the end of the file: caught before mapping.
    // Entry 6 (hash table) offset field: header 24 + constants, entry 48 bytes, offset at +32.
    std::string badOffset = bytes;
    const size_t entry6 = 24 + sizeof(ImageConstants) + 6 * 48 + 32;
    const uint64_t far = uint64_t(1) << 40;
    std::memcpy(&badOffset[entry6], &far, 8);
    writeAll(dir + "/offset.grugimg", badOffset);
    expectInputError(dir + "/offset.grugimg", "bad region table entry 6");

    // The manifest and the trailer are covered too.
    std::string manifest = bytes;
    manifest[manifest.size() - 10] ^= 0x01;
    writeAll(dir + "/manifest.grugimg", manifest);
    expectInputError(dir + "/manifest.grugimg", "checksum");
    std::string trailer = bytes;
    trailer[trailer.size() - 1] ^= 0x80;
    writeAll(dir + "/trailer.grugimg", trailer);
    expectInputError(dir + "/trailer.grugimg", "checksum");

    writeAll(dir + "/tiny.grugimg", bytes.substr(0, 5));
    expectInputError(dir + "/tiny.grugimg", "bad magic");

    std::string version = bytes;
    version[8] = 99;
    writeAll(dir + "/version.grugimg", version);
    expectInputError(dir + "/version.grugimg", "version 99");

    std::string old = bytes;
    old[8] = 2;
    writeAll(dir + "/old.grugimg", old);
    expectInputError(dir + "/old.grugimg",
                     "memory image version 2, this grugsim reads version " + std::to_string(kImageFormatVersion));

    expectInputError(dir + "/missing.grugimg", "cannot open");
}

// The content hash is FNV-1a 64 over the constants, then each region's base, size and
// bytes: the same value as before it was stored, so images can be compared across versions.
// Regions added after layout 2 (the compact tables') count only when they hold bytes, so
// a direct image's hash is what it was before they existed; a brick image's covers them.
TEST(MemoryImage, ContentHashIsFnvOverConstantsAndRegions)
{
    ImageBuildParams brick;
    brick.grug.table = TableEncoding::Brick;
    brick.grug.tableBrickLog2 = 2;
    for (const ImageBuildParams& bp : {ImageBuildParams{}, brick}) {
        const MemoryImage img = buildImage(test::randomSoup(120, 6), bp);
        Fnv1a h;
        h.add(img.constants);
        for (int r = 0; r < kRegionCount; ++r) {
            const Region reg = Region(r);
            if (r >= int(kFirstLaterRegion) && img.size(reg) == 0) continue;
            h.add(img.base(reg));
            h.add(img.size(reg));
            for (uint64_t a = 0; a < img.size(reg); ++a) h.add(*img.at(reg, img.base(reg) + a, 1));
        }
        EXPECT_EQ(img.contentHash(), h.value());
        EXPECT_EQ(img.describe()["content_hash"], hex64(h.value()));
        // Changing the constants changes it (the remembered value is not reused).
        MemoryImage other = img;
        other.constants.kdRoot = 7;
        EXPECT_NE(other.contentHash(), img.contentHash());
    }
}

// A loaded image reports the content hash its header stores; it does not recompute it.
// Proof: a file whose stored hash was replaced (and its checksum re-sealed) reports the
// replacement.
TEST(MemoryImage, LoadReadsTheStoredContentHash)
{
    const MemoryImage img = buildImage(test::randomSoup(80, 7), ImageBuildParams{});
    const std::string dir = test::makeTempDir("img");
    img.save(dir + "/a.grugimg");
    std::string bytes = readAll(dir + "/a.grugimg");
    const size_t at = 24 + sizeof(ImageConstants) + size_t(kRegionCount) * 48;
    uint64_t stored;
    std::memcpy(&stored, &bytes[at], 8);
    ASSERT_EQ(stored, img.contentHash());
    const uint64_t fake = 0x0123456789abcdefull;
    std::memcpy(&bytes[at], &fake, 8);
    const uint64_t seal = laneHash64(bytes.data(), bytes.size() - 8, 1);
    std::memcpy(&bytes[bytes.size() - 8], &seal, 8);
    writeAll(dir + "/b.grugimg", bytes);
    const MemoryImage back = MemoryImage::load(dir + "/b.grugimg");
    EXPECT_EQ(back.contentHash(), fake);
    EXPECT_EQ(back.describe()["content_hash"], "0123456789abcdef");
    // peek() reads the header and manifest only.
    const ImageFileInfo info = MemoryImage::peek(dir + "/b.grugimg");
    EXPECT_EQ(info.version, kImageFormatVersion);
    EXPECT_EQ(info.contentHash, fake);
    EXPECT_EQ(info.fileBytes, bytes.size());
    EXPECT_EQ(info.manifest, img.manifest);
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

// A cache entry written by an older grugsim (another file-format version) under the same
// key is rebuilt and replaced, never misread.
TEST(MemoryImage, CacheRebuildsAnImageOfTheOldFormatVersion)
{
    const Scene s = test::randomSoup(200, 8);
    const std::string dir = test::makeTempDir("cache");
    const CacheResult first = buildOrLoadImage(s, ImageBuildParams{}, dir);
    ASSERT_FALSE(first.fromCache);
    const std::string file = dir + "/img-" + first.key + ".grugimg";
    ASSERT_TRUE(fs::exists(file));
    std::string bytes = readAll(file);
    const uint32_t oldVersion = 2;
    std::memcpy(&bytes[8], &oldVersion, 4);
    writeAll(file, bytes);
    EXPECT_EQ(MemoryImage::peek(file).version, 2u);

    const CacheResult second = buildOrLoadImage(s, ImageBuildParams{}, dir);
    EXPECT_FALSE(second.fromCache) << "an old-format file must be rebuilt";
    EXPECT_EQ(second.image.contentHash(), first.image.contentHash());
    EXPECT_EQ(MemoryImage::peek(file).version, kImageFormatVersion) << "the old file is replaced";
    const CacheResult third = buildOrLoadImage(s, ImageBuildParams{}, dir);
    EXPECT_TRUE(third.fromCache);
    EXPECT_TRUE(third.image.mapped());
}
