// Image outputs: EXR round trip of every layer, the EXR header as written (parsed
// here byte by byte, independently of OpenEXR), PNG signature and IHDR, the
// false-colour scale on degenerate input, and atomic writes.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "AtomicFile.h"
#include "ImageOutput.h"
#include "TestSupport.h"
#include "geometry/Error.h"

namespace fs = std::filesystem;
using namespace grug;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

std::string readBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

std::vector<std::string> listDir(const std::string& dir)
{
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    return names;
}

bool hasTempFile(const std::string& dir)
{
    for (const auto& name : listDir(dir))
        if (name.find(".tmp.") != std::string::npos) return true;
    return false;
}

// Bitwise equality: exact, and NaN compares equal to itself.
template <class T> bool sameBits(const std::vector<T>& a, const std::vector<T>& b)
{
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

uint32_t le32(const std::string& s, size_t at)
{
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | uint8_t(s.at(at + size_t(i)));
    return v;
}

uint32_t be32(const std::string& s, size_t at)
{
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | uint8_t(s.at(at + size_t(i)));
    return v;
}

std::string cstr(const std::string& s, size_t& at)
{
    const size_t end = s.find('\0', at);
    EXPECT_NE(end, std::string::npos);
    std::string out = s.substr(at, end - at);
    at = end + 1;
    return out;
}

// The parts of an EXR header the tests look at, read from the file format spec:
// magic, version, then (name, type, size, value) attributes up to an empty name.
struct ExrHeaderInfo {
    std::map<std::string, int> channels; // name -> pixel type (0 UINT, 1 HALF, 2 FLOAT)
    int compression = -1;
    int lineOrder = -1;
};

ExrHeaderInfo parseExrHeader(const std::string& bytes)
{
    ExrHeaderInfo info;
    EXPECT_EQ(le32(bytes, 0), 20000630u) << "EXR magic";
    size_t at = 8;
    for (;;) {
        const std::string name = cstr(bytes, at);
        if (name.empty()) break;
        const std::string type = cstr(bytes, at);
        const uint32_t size = le32(bytes, at);
        at += 4;
        const size_t valueEnd = at + size;
        if (type == "chlist") {
            size_t p = at;
            for (;;) {
                const std::string ch = cstr(bytes, p);
                if (ch.empty()) break;
                info.channels[ch] = int(le32(bytes, p));
                p += 16; // pixel type, pLinear + 3 reserved, xSampling, ySampling
            }
        } else if (name == "compression") {
            info.compression = uint8_t(bytes.at(at));
        } else if (name == "lineOrder") {
            info.lineOrder = uint8_t(bytes.at(at));
        }
        at = valueEnd;
    }
    return info;
}

struct PngIhdr {
    bool signatureOk = false;
    uint32_t width = 0, height = 0;
    int bitDepth = -1, colorType = -1;
};

PngIhdr parsePngIhdr(const std::string& bytes)
{
    static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    PngIhdr h;
    if (bytes.size() < 33) return h;
    h.signatureOk = std::memcmp(bytes.data(), kSig, 8) == 0 && be32(bytes, 8) == 13 && bytes.substr(12, 4) == "IHDR";
    h.width = be32(bytes, 16);
    h.height = be32(bytes, 20);
    h.bitDepth = uint8_t(bytes[24]);
    h.colorType = uint8_t(bytes[25]);
    return h;
}

// A 7x5 frame with every layer filled with awkward values, and misses in the last column.
FrameLayers makeFrame()
{
    FrameLayers f;
    f.resize(7, 5);
    // Deliberately not alphabetical. Add all first: adding moves the layers vector.
    for (const char* name : {"reads_kd", "reads_grug", "cycles"}) f.addScalar(name);
    auto& reads = f.addScalar("reads_kd");
    auto& grug = f.addScalar("reads_grug");
    auto& cycles = f.addScalar("cycles");
    for (int y = 0; y < f.height; ++y) {
        for (int x = 0; x < f.width; ++x) {
            const size_t i = size_t(y) * size_t(f.width) + size_t(x);
            reads[i] = float(x * 10 + y);
            grug[i] = 1.0f / float(1 + x + y); // not representable in HALF
            cycles[i] = float(1000003 * (x + 1)) + 0.5f;
            if (x == f.width - 1) continue; // miss: defaults from resize
            f.color[3 * i + 0] = 0.1f * float(x);
            f.color[3 * i + 1] = -0.25f * float(y); // negative survives FLOAT
            f.color[3 * i + 2] = 1e-40f;            // denormal
            f.depth[i] = 3.14159265f + float(i);
            f.primId[i] = uint32_t(i) * 123457u + 0x80000000u;
            f.normal[3 * i + 0] = 0.6f;
            f.normal[3 * i + 1] = -0.8f;
            f.normal[3 * i + 2] = 1.0f / 3.0f;
        }
    }
    f.primId[1] = 0xFFFFFFFEu; // largest real triangle index
    cycles[2] = std::numeric_limits<float>::quiet_NaN();
    return f;
}

void expectThrowsNaming(const std::function<void()>& fn, const std::string& path)
{
    try {
        fn();
        ADD_FAILURE() << "no InputError for " << path;
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
}

} // namespace

TEST(FrameLayers, ResizeAllocatesMissDefaults)
{
    FrameLayers f;
    f.addScalar("cycles");
    f.resize(4, 3);
    EXPECT_EQ(f.pixelCount(), 12u);
    EXPECT_EQ(f.color.size(), 36u);
    EXPECT_EQ(f.normal.size(), 36u);
    ASSERT_EQ(f.depth.size(), 12u);
    ASSERT_EQ(f.primId.size(), 12u);
    EXPECT_TRUE(std::isinf(f.depth[5]) && f.depth[5] > 0);
    EXPECT_EQ(f.primId[5], kMissPrimId);
    EXPECT_EQ(kMissPrimId, 0xFFFFFFFFu);
    ASSERT_NE(f.findScalar("cycles"), nullptr);
    EXPECT_EQ(f.findScalar("cycles")->size(), 12u);
    EXPECT_EQ(f.addScalar("reads_kd").size(), 12u);
    EXPECT_EQ(&f.addScalar("cycles"), f.findScalar("cycles"));
    EXPECT_EQ(f.findScalar("nope"), nullptr);
}

TEST(Exr, RoundTripIsExact)
{
    const std::string dir = test::makeTempDir("exr");
    const std::string path = dir + "/frame.exr";
    const FrameLayers f = makeFrame();
    writeExr(path, f);
    EXPECT_FALSE(hasTempFile(dir));

    const FrameLayers g = readExr(path);
    EXPECT_EQ(g.width, 7);
    EXPECT_EQ(g.height, 5);
    EXPECT_TRUE(sameBits(g.color, f.color));
    EXPECT_TRUE(sameBits(g.depth, f.depth));
    EXPECT_TRUE(sameBits(g.primId, f.primId));
    EXPECT_TRUE(sameBits(g.normal, f.normal));
    ASSERT_EQ(g.scalars.size(), 3u);
    for (size_t k = 0; k < 3; ++k) {
        EXPECT_EQ(g.scalars[k].first, f.scalars[k].first) << "scalar layer order is kept";
        EXPECT_TRUE(sameBits(g.scalars[k].second, f.scalars[k].second)) << f.scalars[k].first;
    }

    // A few pixels by hand: (1, 2) is a hit, the last column misses, (1, 0) has the largest id.
    const size_t hit = 2 * 7 + 1, miss = 3 * 7 + 6;
    EXPECT_EQ(g.color[3 * hit + 0], 0.1f);
    EXPECT_EQ(g.color[3 * hit + 1], -0.5f);
    EXPECT_EQ(g.color[3 * hit + 2], 1e-40f);
    EXPECT_EQ(g.depth[hit], 3.14159265f + float(hit));
    EXPECT_EQ(g.primId[hit], uint32_t(hit) * 123457u + 0x80000000u);
    EXPECT_EQ(g.normal[3 * hit + 2], 1.0f / 3.0f);
    EXPECT_EQ(g.primId[1], 0xFFFFFFFEu);
    EXPECT_EQ(g.primId[miss], kMissPrimId);
    EXPECT_TRUE(std::isinf(g.depth[miss]) && g.depth[miss] > 0);
    EXPECT_EQ(g.findScalar("reads_grug")->at(hit), 1.0f / 4.0f);
    EXPECT_EQ(g.findScalar("cycles")->at(hit), float(1000003 * 2) + 0.5f);
    EXPECT_TRUE(std::isnan(g.findScalar("cycles")->at(2)));
}

TEST(Exr, HeaderHasTheChannelsTypesAndZip)
{
    const std::string dir = test::makeTempDir("exr");
    const std::string path = dir + "/frame.exr";
    writeExr(path, makeFrame());
    const ExrHeaderInfo h = parseExrHeader(readBytes(path));
    const std::map<std::string, int> want = {
        {"R", 2},        {"G", 2},        {"B", 2},        {"depth.Z", 2},    {"primid.id", 0},    {"normal.X", 2},
        {"normal.Y", 2}, {"normal.Z", 2}, {"cycles.Y", 2}, {"reads_kd.Y", 2}, {"reads_grug.Y", 2},
    };
    EXPECT_EQ(h.channels, want);
    EXPECT_EQ(h.compression, 3) << "ZIP_COMPRESSION";
    EXPECT_EQ(h.lineOrder, 0) << "INCREASING_Y: the first scanline is the top row";
}

TEST(Exr, EmptyLayersAreLeftOut)
{
    const std::string dir = test::makeTempDir("exr");
    const std::string path = dir + "/scalar_only.exr";
    FrameLayers f;
    f.width = 3;
    f.height = 2;
    f.addScalar("reads_kd") = {0, 1, 2, 3, 4, 5};
    writeExr(path, f);
    EXPECT_EQ(parseExrHeader(readBytes(path)).channels, (std::map<std::string, int>{{"reads_kd.Y", 2}}));
    const FrameLayers g = readExr(path);
    EXPECT_TRUE(g.color.empty() && g.depth.empty() && g.primId.empty() && g.normal.empty());
    ASSERT_EQ(g.scalars.size(), 1u);
    EXPECT_EQ(g.scalars[0].second, (std::vector<float>{0, 1, 2, 3, 4, 5}));
}

TEST(Exr, BadLayersAreBugs)
{
    const std::string dir = test::makeTempDir("exr");
    FrameLayers f = makeFrame();
    f.color.pop_back();
    EXPECT_THROW(writeExr(dir + "/a.exr", f), std::logic_error);
    FrameLayers g = makeFrame();
    g.scalars.push_back(g.scalars.front()); // duplicate name
    EXPECT_THROW(writeExr(dir + "/b.exr", g), std::logic_error);
    FrameLayers h = makeFrame();
    h.addScalar("normal"); // would collide with normal.Y
    EXPECT_THROW(writeExr(dir + "/c.exr", h), std::logic_error);
    EXPECT_TRUE(listDir(dir).empty());
}

TEST(Exr, IoErrorsAreInputErrorsNamingThePath)
{
    const std::string dir = test::makeTempDir("exr");
    const std::string missingDir = dir + "/no_such_dir/frame.exr";
    expectThrowsNaming([&] { writeExr(missingDir, makeFrame()); }, missingDir);
    expectThrowsNaming([&] { readExr(dir + "/absent.exr"); }, dir + "/absent.exr");
    const std::string garbage = dir + "/garbage.exr";
    writeFileAtomic(garbage, "this is not an EXR file at all");
    expectThrowsNaming([&] { readExr(garbage); }, garbage);
    FrameLayers empty;
    expectThrowsNaming([&] { writeExr(dir + "/empty.exr", empty); }, dir + "/empty.exr");
    EXPECT_FALSE(hasTempFile(dir));
}

TEST(Png, ColorHasSignatureAndIhdr)
{
    const std::string dir = test::makeTempDir("png");
    const std::string path = dir + "/color.png";
    writePngColor(path, makeFrame());
    const PngIhdr h = parsePngIhdr(readBytes(path));
    EXPECT_TRUE(h.signatureOk);
    EXPECT_EQ(h.width, 7u);
    EXPECT_EQ(h.height, 5u);
    EXPECT_EQ(h.bitDepth, 8);
    EXPECT_EQ(h.colorType, 2) << "8-bit RGB";
    EXPECT_FALSE(hasTempFile(dir));
}

TEST(Png, FalseColorHasSignatureAndIhdr)
{
    const std::string dir = test::makeTempDir("png");
    const std::string path = dir + "/reads.png";
    const FrameLayers f = makeFrame();
    writePngFalseColor(path, f.width, f.height, *f.findScalar("reads_kd"));
    const PngIhdr h = parsePngIhdr(readBytes(path));
    EXPECT_TRUE(h.signatureOk);
    EXPECT_EQ(h.width, 7u);
    EXPECT_EQ(h.height, 5u);
    EXPECT_EQ(h.bitDepth, 8);
    EXPECT_EQ(h.colorType, 2);
    EXPECT_FALSE(hasTempFile(dir));
}

TEST(Png, ToneMapClampsAndEncodesSrgb)
{
    FrameLayers f;
    f.resize(2, 1);
    f.color = {0.0f, 1.0f, 0.5f, 2.0f, -1.0f, std::numeric_limits<float>::quiet_NaN()};
    const std::vector<uint8_t> px = toneMappedPixels(f);
    ASSERT_EQ(px.size(), 6u);
    EXPECT_EQ(px[0], 0);
    EXPECT_EQ(px[1], 255);
    EXPECT_NEAR(px[2], 188, 1); // sRGB(0.5) = 0.7354
    EXPECT_EQ(px[3], 255);
    EXPECT_EQ(px[4], 0);
    EXPECT_EQ(px[5], 0);
}

TEST(Png, FalseColorDegenerateInputDoesNotDivideByZero)
{
    const std::string dir = test::makeTempDir("png");
    const std::vector<float> zeros(12, 0.0f), equal(12, 5.0f), negative(12, -3.0f), infinite(12, kInf);
    EXPECT_EQ(falseColorMax(zeros), 1.0f);
    EXPECT_EQ(falseColorMax(equal), 5.0f);
    EXPECT_EQ(falseColorMax(negative), 1.0f);
    EXPECT_EQ(falseColorMax(infinite), 1.0f);
    EXPECT_EQ(falseColorMax({}), 1.0f);

    const std::vector<uint8_t> bottom = {68, 1, 84}, top = {253, 231, 37}; // viridis ends
    auto pixel = [](const std::vector<uint8_t>& px, size_t i) {
        return std::vector<uint8_t>(px.begin() + std::ptrdiff_t(3 * i), px.begin() + std::ptrdiff_t(3 * i + 3));
    };
    const auto z = falseColorPixels(zeros), e = falseColorPixels(equal), n = falseColorPixels(negative);
    for (size_t i = 0; i < 12; ++i) {
        EXPECT_EQ(pixel(z, i), bottom);
        EXPECT_EQ(pixel(e, i), top);
        EXPECT_EQ(pixel(n, i), bottom);
    }
    const auto special = falseColorPixels({std::numeric_limits<float>::quiet_NaN(), kInf});
    EXPECT_EQ(pixel(special, 0), (std::vector<uint8_t>{0, 0, 0})) << "NaN is black";
    EXPECT_EQ(pixel(special, 1), top);

    writePngFalseColor(dir + "/zeros.png", 4, 3, zeros);
    writePngFalseColor(dir + "/equal.png", 4, 3, equal);
    EXPECT_TRUE(parsePngIhdr(readBytes(dir + "/zeros.png")).signatureOk);
    EXPECT_TRUE(parsePngIhdr(readBytes(dir + "/equal.png")).signatureOk);
}

TEST(Png, FalseColorScalesToThe99thPercentile)
{
    std::vector<float> v;
    for (int i = 0; i < 100; ++i) v.push_back(float(i));
    v.push_back(1e9f); // one hot pixel must not flatten the rest
    EXPECT_EQ(falseColorMax(v), 99.0f);
    EXPECT_EQ(falseColorMax(v, 10.0f), 10.0f);
    EXPECT_EQ(falseColorMax(v, -1.0f), 99.0f);
    const auto px = falseColorPixels(v);
    EXPECT_EQ(px[0], 68);                      // 0 -> bottom
    EXPECT_EQ(px[3 * 99 + 0], 253);            // the percentile -> top
    EXPECT_EQ(px[3 * 100 + 0], 253);           // the outlier clamps to top
    EXPECT_NE(px[3 * 50 + 1], px[3 * 10 + 1]); // a real ramp in between
    EXPECT_EQ(falseColorPixels(v, 10.0f)[3 * 10], 253);
}

TEST(Png, IoErrorsAreInputErrorsNamingThePath)
{
    const std::string dir = test::makeTempDir("png");
    const std::string a = dir + "/no_such_dir/color.png", b = dir + "/no_such_dir/reads.png";
    const FrameLayers f = makeFrame();
    expectThrowsNaming([&] { writePngColor(a, f); }, a);
    expectThrowsNaming([&] { writePngFalseColor(b, f.width, f.height, *f.findScalar("cycles")); }, b);
    expectThrowsNaming([&] { writePngFalseColor(dir + "/empty.png", 0, 5, {}); }, dir + "/empty.png");
    EXPECT_THROW(writePngFalseColor(dir + "/short.png", 4, 4, std::vector<float>(15)), std::logic_error);
    EXPECT_TRUE(listDir(dir).empty());
}

TEST(Png, LibpngErrorsBecomeInputErrors)
{
    // libpng refuses rows wider than its default user limit of 1e6 pixels: png_error
    // longjmps, which must come back as an InputError, not a crash or abort.
    const std::string dir = test::makeTempDir("png");
    const std::string path = dir + "/too_wide.png";
    expectThrowsNaming([&] { writePngFalseColor(path, 1000001, 1, std::vector<float>(1000001, 1.0f)); }, path);
    EXPECT_TRUE(listDir(dir).empty());
}

TEST(AtomicFile, WritesFullContentsAndLeavesNoTemp)
{
    const std::string dir = test::makeTempDir("atomic");
    const std::string path = dir + "/result.bin";
    std::string big(1 << 20, '\0');
    for (size_t i = 0; i < big.size(); ++i) big[i] = char(i * 7 + (i >> 9));
    writeFileAtomic(path, big);
    EXPECT_EQ(readBytes(path), big);
    EXPECT_EQ(listDir(dir), (std::vector<std::string>{"result.bin"}));

    writeFileAtomic(path, "short"); // replaces, never appends or leaves a tail
    EXPECT_EQ(readBytes(path), "short");
    writeFileAtomic(path, "");
    EXPECT_EQ(readBytes(path), "");
    EXPECT_TRUE(fs::exists(path));
    EXPECT_FALSE(hasTempFile(dir));
}

TEST(AtomicFile, TempNameIsPathDotTmpDotPid)
{
    EXPECT_EQ(tempPathFor("out/a.json"), "out/a.json.tmp." + std::to_string(::getpid()));
}

TEST(AtomicFile, CommitRenamesTheTempFile)
{
    const std::string dir = test::makeTempDir("atomic");
    const std::string path = dir + "/image.exr";
    const std::string tmp = tempPathFor(path);
    std::ofstream(tmp, std::ios::binary) << "payload";
    commitFileAtomic(tmp, path);
    EXPECT_EQ(readBytes(path), "payload");
    EXPECT_FALSE(fs::exists(tmp));
    expectThrowsNaming([&] { commitFileAtomic(tmp, dir + "/other.exr"); }, dir + "/other.exr");
}

TEST(AtomicFile, MissingDirectoryThrowsNamingThePath)
{
    const std::string dir = test::makeTempDir("atomic");
    const std::string path = dir + "/missing/sub/result.json";
    expectThrowsNaming([&] { writeFileAtomic(path, "{}"); }, path);
    EXPECT_FALSE(fs::exists(dir + "/missing"));
    EXPECT_TRUE(listDir(dir).empty());
}

TEST(AtomicFile, StreamFileAppearsOnlyWhenCommitted)
{
    const std::string dir = test::makeTempDir("atomic");
    const std::string path = dir + "/hits.csv";
    std::ofstream(path) << "old";
    std::string want;
    {
        AtomicStreamFile f(path);
        for (int i = 0; i < 200000; ++i) { // past the 1 MiB buffer, so it is written in pieces
            const std::string line = std::to_string(i) + ",1,2.5\n";
            f.write(line.data(), line.size());
            want += line;
        }
        EXPECT_EQ(readBytes(path), "old") << "the old result stays until commit";
        f.commit();
    }
    EXPECT_EQ(readBytes(path), want);
    EXPECT_FALSE(hasTempFile(dir));
    {
        AtomicStreamFile f(path); // a run that fails before committing
        f.write("partial", 7);
    }
    EXPECT_EQ(readBytes(path), want) << "an uncommitted stream leaves the old file";
    EXPECT_FALSE(hasTempFile(dir)) << "and removes its temp file";
    expectThrowsNaming([&] { AtomicStreamFile f(dir + "/missing/h.csv"); }, dir + "/missing/h.csv");
}
